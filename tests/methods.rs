//! Every inversion method's defining property on seeded random models, eq. 17 for each
//! of them (with its own `G·G†`), and the convergence of the series methods.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Dd, DdPoly, Models, dd_filter, difference, hcl_times, max_rel_diff, peak, to_dd};
use seekbench::{
    inverse::{Arch, DEFAULT_UNINVERTIBLE_RADIUS, Design, DesignOptions, Method, Partition},
    lti::{Complex64, Zpk},
    seek::{self, Horizon, Loop, Profile, Trajectory},
};

const FREQS: usize = 100;

fn on_circle(i: usize) -> Complex64 {
    let f = 0.4999 * (i as f64 + 0.5) / FREQS as f64;
    Complex64::from_polar(1.0, std::f64::consts::TAU * f)
}

fn designs(models: &mut Models, nmp: usize, method: Method) -> (common::RandomBench, Design) {
    loop {
        let b = models.bench(nmp);
        let o = DesignOptions {
            uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
            method,
        };
        if let Ok(d) = Design::new(&b.nominal, &b.compensator, o) {
            return (b, d);
        }
    }
}

#[test]
fn zmetc_has_unit_magnitude() {
    let mut m = Models::new(0x3e7c_0001);
    for case in 0..200 {
        let (b, d) = designs(&mut m, 1 + case % 3, Method::Zmetc);
        for i in 0..FREQS {
            let z = on_circle(i);
            let gg = b.nominal.eval_z(z) * d.inverse().filter.eval_z(z);
            assert!(
                (gg.norm() - 1.0).abs() < 1e-9,
                "case {case}: |G G†| = {}",
                gg.norm()
            );
        }
    }
}

#[test]
fn npz_ignore_tracks_as_q_d_bu_over_bu1() {
    let mut m = Models::new(0x3e7c_0002);
    for case in 0..200 {
        let (b, d) = designs(&mut m, case % 4, Method::NpzIgnore);
        let part = d.partition();
        let bu = part.bu();
        let bu1 = part.bu_at_one();
        for i in 0..FREQS {
            let z = on_circle(i);
            let gg = b.nominal.eval_z(z) * d.inverse().filter.eval_z(z);
            let want = z.powu(part.d() as u32).inv() * bu.eval_complex(z.inv()) / bu1;
            assert!(
                (gg - want).norm() < 1e-9 * want.norm().max(1e-9),
                "case {case}"
            );
        }
        assert_eq!(d.preview(), part.d());
    }
}

/// max over the circle of |G·G† − q^preview|.
fn tracking_error(g: &Zpk, d: &Design) -> f64 {
    (0..FREQS)
        .map(|i| {
            let z = on_circle(i);
            let gg = g.eval_z(z) * d.inverse().filter.eval_z(z);
            (gg - z.powu(d.preview() as u32).inv()).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn series_and_preview_converge_to_exact_tracking() {
    let mut m = Models::new(0x3e7c_0003);
    for case in 0..100 {
        let b = m.bench(1 + case % 3);
        let opts = |method| DesignOptions {
            uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
            method,
        };
        for make in [
            (|n| Method::TruncatedSeries { terms: n }) as fn(usize) -> Method,
            |n| Method::Preview { samples: n },
        ] {
            let errs: Vec<f64> = [16usize, 64, 256, 1000]
                .iter()
                .map(|&n| {
                    let d = Design::new(&b.nominal, &b.compensator, opts(make(n))).unwrap();
                    tracking_error(&b.nominal, &d)
                })
                .collect();
            assert!(
                errs.windows(2).all(|w| w[1] <= w[0] * 1.000_001 + 1e-12),
                "case {case} {:?}: error does not shrink: {errs:?}",
                make(1)
            );
            assert!(
                errs[3] < 0.05 * errs[0].max(1e-12) || errs[3] < 1e-6,
                "case {case}: {errs:?}"
            );
        }
    }
}

#[test]
fn every_method_keeps_eq_17() {
    // y_PI − y_CLI = HCL · (q^preview − G·G†) · yd, the right-hand side in double-double.
    let mut m = Models::new(0x3e7c_0004);
    for case in 0..60 {
        let b = m.bench(1 + case % 3);
        for method in Method::ALL {
            let o = DesignOptions {
                uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
                method,
            };
            let d = Design::new(&b.nominal, &b.compensator, o).unwrap();
            let traj = Trajectory {
                profile: Profile::BangBang,
                distance: 1.0,
                duration: 12.5,
            };
            let horizon = Horizon {
                samples: 1500,
                rho: 0.0,
                decay_samples: 0,
                capped: false,
            };
            let l = Loop::new(&b.truth, &b.compensator);
            let pi = seek::run(&d, &l, Arch::Pi, &traj, 0.05, &horizon);
            let cli = seek::run(&d, &l, Arch::Cli, &traj, 0.05, &horizon);
            let (rn, rd) = DdPoly::of(&d.inverse().residual.zpk);
            let fir = DdPoly(
                d.inverse()
                    .residual
                    .fir
                    .coeffs()
                    .iter()
                    .map(|&c| Dd::from(c))
                    .collect(),
            );
            let yd = to_dd(&pi.signals.yd);
            let res_yd = dd_filter(&rn.mul(&fir), &rd, &yd);
            let shifted = dd_filter(&DdPoly::one().shift(d.preview()), &DdPoly::one(), &yd);
            let w: Vec<Dd> = shifted
                .iter()
                .zip(&res_yd)
                .map(|(a, b)| a.sub(*b))
                .collect();
            let rhs = hcl_times(&b.truth, &b.compensator, &w);
            let lhs = difference(&pi.signals.y, &cli.signals.y);
            let scale = peak(&pi.signals.y).max(peak(&cli.signals.y));
            let err = max_rel_diff(&lhs, &rhs, scale);
            assert!(
                err < 1e-9,
                "case {case} {}: eq. 17 off by {err:e}",
                method.name()
            );
        }
    }
}

#[test]
fn undefined_methods_are_errors_not_results() {
    // A ZOH double integrator's sampling zero sits on the circle at z = −1.
    let g = seekbench::lti::ModalModel::sum(vec![seekbench::lti::ModalTerm::Rigid { gain: 1.0 }])
        .zoh(1e-3, 0)
        .unwrap();
    let c = Zpk::new(
        vec![Complex64::new(0.95, 0.0)],
        vec![Complex64::new(0.3, 0.0)],
        20_000.0,
        0,
    );
    for method in [
        Method::Zmetc,
        Method::TruncatedSeries { terms: 8 },
        Method::Preview { samples: 8 },
    ] {
        let o = DesignOptions {
            uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
            method,
        };
        let e = Design::new(&g, &c, o).unwrap_err().to_string();
        assert!(
            e.contains("undefined") && e.contains("on the unit circle"),
            "{e}"
        );
    }
    for method in [Method::Zpetc, Method::NpzIgnore] {
        let o = DesignOptions {
            uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
            method,
        };
        assert!(
            Design::new(&g, &c, o).is_ok(),
            "{} is defined here",
            method.name()
        );
    }
    let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
    assert_eq!(p.n(), 1);
}
