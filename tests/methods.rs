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
            (|n| Method::TruncatedSeries { terms: Some(n) }) as fn(usize) -> Method,
            |n| Method::Preview { samples: Some(n) },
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
                profile: Profile::BANG_BANG,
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
        Method::TruncatedSeries { terms: Some(8) },
        Method::Preview { samples: Some(8) },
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

/// `max_ω |G(e^{jω}) G†(e^{jω}) e^{jω·preview} − 1|` from the plant and the filter
/// themselves (not the design's own `G·G†`), on `points + 1` frequencies `0 … π`.
fn independent_tracking_error(g: &Zpk, d: &Design, points: usize) -> f64 {
    (0..=points)
        .map(|i| {
            let w = std::f64::consts::PI * i as f64 / points as f64;
            let z = Complex64::from_polar(1.0, w);
            let gg = g.eval_z(z) * d.inverse().filter.eval_z(z);
            (gg * z.powi(d.preview() as i32) - 1.0).norm()
        })
        .fold(0.0, f64::max)
}

fn auto_methods() -> [Method; 2] {
    [
        Method::TruncatedSeries { terms: None },
        Method::Preview { samples: None },
    ]
}

fn with_length(m: Method, n: usize) -> Method {
    match m {
        Method::TruncatedSeries { .. } => Method::TruncatedSeries { terms: Some(n) },
        _ => Method::Preview { samples: Some(n) },
    }
}

fn length(m: Method) -> usize {
    match m {
        Method::TruncatedSeries { terms: Some(n) } | Method::Preview { samples: Some(n) } => n,
        other => panic!("no length: {other:?}"),
    }
}

/// The default N and P are the shortest whose guaranteed bound meets 1e-3, and the
/// tracking error an independent evaluation measures meets it too: on every shipped
/// preset where the methods are defined, and on zeros 1 % outside the unit circle.
#[test]
fn default_series_lengths_meet_the_stated_accuracy() {
    use seekbench::inverse::methods::SERIES_ACCURACY;
    let mut designs: Vec<(String, Zpk, Design)> = Vec::new();
    for (id, text) in seekbench::preset::BUILTIN {
        let s = seekbench::preset::load_str(text).unwrap();
        for m in auto_methods() {
            if let Ok(s) = s.with_method(m) {
                let g = s.design().nominal().clone();
                designs.push(((*id).to_string(), g, s.design().clone()));
            }
        }
    }
    assert!(
        designs.len() >= 8,
        "the methods are defined on most presets"
    );
    // A small static gain keeps every loop below stable (|C·G| < 0.1 on the circle).
    let c = Zpk::new(Vec::new(), Vec::new(), 0.1, 0);
    for (r, th) in [(1.01, 2.0), (1.01, 0.5), (1.01, 0.0)] {
        let z = Complex64::from_polar(r, th);
        let zeros = if th == 0.0 {
            vec![z]
        } else {
            vec![z, z.conj()]
        };
        let dc: f64 = zeros.iter().map(|z| 1.0 - z).product::<Complex64>().re;
        let g = Zpk::new(zeros, vec![Complex64::new(0.5, 0.0)], 0.01 * dc.signum(), 1);
        for m in auto_methods() {
            let o = DesignOptions {
                uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
                method: m,
            };
            let d = Design::new(&g, &c, o).unwrap();
            designs.push((format!("zeros at radius {r}, angle {th}"), g.clone(), d));
        }
    }
    for (what, g, d) in &designs {
        let inv = d.inverse();
        let bound = inv.error_bound().unwrap();
        assert!(
            bound <= SERIES_ACCURACY,
            "{what} {}: bound {bound:e}",
            inv.name()
        );
        let measured = independent_tracking_error(g, d, 8192);
        // The bound is exact arithmetic; the evaluation itself rounds at about 1e-15.
        assert!(
            measured <= bound + 1e-12,
            "{what} {}: {measured:e} > {bound:e}",
            inv.name()
        );
        // The shortest: one term less does not carry the guarantee.
        let n = length(inv.method);
        if n > 1 {
            let shorter = d.with_method(with_length(inv.method, n - 1)).unwrap();
            let b = shorter.inverse().error_bound().unwrap();
            assert!(
                b > SERIES_ACCURACY,
                "{what}: {n} is not the shortest ({b:e})"
            );
        }
    }
}

/// The figure printed next to a series method (and its warning) is the peak tracking
/// error an independent evaluation finds.
#[test]
fn the_printed_tracking_error_is_the_independent_one() {
    let (_, text) = seekbench::preset::BUILTIN[0];
    let s = seekbench::preset::load_str(text).unwrap();
    for m in [
        Method::TruncatedSeries { terms: Some(16) },
        Method::TruncatedSeries { terms: None },
        Method::Preview { samples: Some(16) },
        Method::Preview { samples: None },
    ] {
        let d = s.with_method(m).unwrap().design().clone();
        let printed = d.inverse().tracking_error();
        let independent = independent_tracking_error(d.nominal(), &d, 4096);
        assert!(
            (printed - independent).abs() <= 1e-9 * independent.max(1e-6),
            "{}: {printed:e} against {independent:e}",
            d.inverse().name()
        );
    }
    // 16 terms on the disk drive: 171 % off a pure delay.
    let d = s
        .with_method(Method::TruncatedSeries { terms: Some(16) })
        .unwrap();
    let e = d.design().inverse().tracking_error();
    assert!((e - 1.713).abs() < 5e-3, "{e}");
}

#[test]
fn an_explicit_length_short_of_the_accuracy_is_warned_about() {
    let (_, text) = seekbench::preset::BUILTIN[0];
    let s = seekbench::preset::load_str(text).unwrap();
    let short = s
        .with_method(Method::TruncatedSeries { terms: Some(16) })
        .unwrap();
    let w = short.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("inversion: series N=16 leaves G·G† up to 171.3 % from a pure delay"),
        "{}",
        w[0]
    );
    assert!(w[0].contains("the default length, 174,"), "{}", w[0]);
    let short = s
        .with_method(Method::Preview { samples: Some(16) })
        .unwrap();
    assert!(short.warnings()[0].starts_with("inversion: preview P=16 leaves"));
    for m in auto_methods() {
        assert!(s.with_method(m).unwrap().warnings().is_empty());
    }
    let long = s
        .with_method(Method::TruncatedSeries { terms: Some(400) })
        .unwrap();
    assert!(long.warnings().is_empty(), "{:?}", long.warnings());
}

/// The series' error is not monotone in its length: the figures an independent
/// implementation measured on the disk drive (N = 2 … 256).
#[test]
fn the_series_error_on_the_disk_drive_is_not_monotone_in_n() {
    let (_, text) = seekbench::preset::BUILTIN[0];
    let s = seekbench::preset::load_str(text).unwrap();
    for (n, want) in [
        (2, 2.69),
        (4, 4.71),
        (8, 1.35),
        (16, 1.71),
        (32, 0.553),
        (64, 0.0763),
        (128, 1.66e-3),
        (256, 2.99e-7),
    ] {
        let d = s
            .with_method(Method::TruncatedSeries { terms: Some(n) })
            .unwrap();
        let e = d.design().inverse().tracking_error();
        assert!(
            (e / want - 1.0).abs() < 0.01,
            "N = {n}: {e:e}, want {want:e}"
        );
    }
}
