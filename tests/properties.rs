//! Seeded property tests (proptest): the DESIGN identities on generated models, settle
//! time monotone in the band, linearity in the move, and the nominal CLI response's
//! time-reversal symmetry.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Dd, DdPoly, dd_filter, from_dd, max_rel_diff, peak, to_dd};
use proptest::{prelude::*, test_runner::Config};
use seekbench::{
    inverse::{Arch, DEFAULT_UNINVERTIBLE_RADIUS, Design, DesignOptions},
    lti::{Complex64, Zpk},
    seek::{self, Horizon, Loop, Profile, SettleTime, Trajectory, settle_time},
};

fn config() -> Config {
    Config {
        cases: 96,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0007),
        ..Config::default()
    }
}

/// A plant: two pole pairs (radius, angle), up to two NMP zeros, a delay; unit DC gain.
fn plant() -> impl Strategy<Value = Zpk> {
    (
        (0.3f64..0.995, 0.05f64..2.0),
        (0.2f64..0.95, 0.3f64..2.5),
        prop::collection::vec(prop_oneof![(-3.0f64..-1.05), (1.05f64..3.0)], 0..=2),
        prop::option::of((1.1f64..2.5, 0.4f64..2.6)),
        1usize..=3,
    )
        .prop_map(|((r1, a1), (r2, a2), real_nmp, cplx, delay)| {
            let p1 = Complex64::from_polar(r1, a1);
            let p2 = Complex64::from_polar(r2, a2);
            let mut zeros: Vec<Complex64> = real_nmp
                .into_iter()
                .map(|z| Complex64::new(z, 0.0))
                .collect();
            if let Some((r, a)) = cplx {
                let z = Complex64::from_polar(r, a);
                zeros.push(z);
                zeros.push(z.conj());
            }
            let mut g = Zpk::new(zeros, vec![p1, p1.conj(), p2, p2.conj()], 1.0, delay);
            g.gain = 1.0 / g.dc_gain();
            g
        })
}

/// A PI controller `K (1 − c q)/(1 − q)`.
fn compensator() -> impl Strategy<Value = Zpk> {
    (0.01f64..0.3, 0.5f64..0.97).prop_map(|(k, c)| {
        Zpk::new(
            vec![Complex64::new(c, 0.0)],
            vec![Complex64::new(1.0, 0.0)],
            k,
            0,
        )
    })
}

fn horizon(n: usize) -> Horizon {
    Horizon {
        samples: n,
        rho: 0.0,
        decay_samples: 0,
        capped: false,
    }
}

fn design(po: &Zpk, c: &Zpk) -> Option<Design> {
    let o = DesignOptions {
        uninvertible_radius: DEFAULT_UNINVERTIBLE_RADIUS,
        method: seekbench::inverse::Method::Zpetc,
    };
    let d = Design::new(po, c, o).ok()?;
    let cl = Loop::poles(po, c).ok()?;
    cl.iter().all(|p| p.norm() < 0.995).then_some(d)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn eq_17_holds_for_any_true_plant(po in plant(), c in compensator(), gain in 0.8f64..1.25, dur in 3.0f64..30.0) {
        let d = design(&po, &c);
        prop_assume!(d.is_some());
        let d = d.unwrap();
        let truth = po.scaled(gain);
        let cl = Loop::poles(&truth, &c).unwrap();
        prop_assume!(cl.iter().all(|p| p.norm() < 0.995));
        let t = Trajectory { profile: Profile::BANG_BANG, distance: 1.0, duration: dur };
        let l = Loop::new(&truth, &c);
        let h = horizon(800);
        let pi = seek::run(&d, &l, Arch::Pi, &t, 0.05, &h);
        let cli = seek::run(&d, &l, Arch::Cli, &t, 0.05, &h);
        // RHS in double-double: HCL · q^d (q^n − Bu Bu*/Bu(1)²) · yd.
        let part = d.partition();
        let bu = DdPoly::from_reciprocal_roots(&part.uninvertible);
        let mut star = bu.0.clone();
        star.reverse();
        let bu1 = bu.0.iter().fold(Dd::ZERO, |a, x| a.add(*x));
        let fir = bu.mul(&DdPoly(star)).scale(Dd::from(1.0).div(bu1.mul(bu1)));
        let w_poly = DdPoly::one().shift(part.n()).add(&fir.scale(Dd::from(-1.0))).shift(part.d());
        let (pn, pd) = DdPoly::of(&truth);
        let (cn, cd) = DdPoly::of(&c);
        let num = pn.mul(&cn);
        let den = pd.mul(&cd).add(&num);
        let w = dd_filter(&w_poly, &DdPoly::one(), &to_dd(&pi.signals.yd));
        let rhs = from_dd(&dd_filter(&num, &den, &w));
        let lhs: Vec<f64> = pi.signals.y.iter().zip(&cli.signals.y).map(|(a, b)| a - b).collect();
        let err = max_rel_diff(&lhs, &rhs, peak(&pi.signals.y).max(peak(&cli.signals.y)));
        prop_assert!(err < 1e-9, "eq. 17 off by {err:e}");
    }

    #[test]
    fn settle_time_is_monotone_in_the_band(y in prop::collection::vec(-0.5f64..2.0, 1..200), b1 in 0.001f64..0.5, b2 in 0.001f64..0.5) {
        let (tight, wide) = if b1 <= b2 { (b1, b2) } else { (b2, b1) };
        let t = settle_time(&y, 1.0, tight);
        let w = settle_time(&y, 1.0, wide);
        // A wider band settles no later (not settled sorts last).
        prop_assert!(w <= t, "wide {w:?} after tight {t:?}");
        if let SettleTime::Settled(k) = t {
            prop_assert!(y[k..].iter().all(|v| (v - 1.0).abs() <= tight * (1.0 + 1e-9)));
        }
    }

    #[test]
    fn scaling_the_move_scales_every_signal(po in plant(), c in compensator(), scale in -50.0f64..50.0, dur in 3.0f64..30.0) {
        prop_assume!(scale.abs() > 1e-3);
        let d = design(&po, &c);
        prop_assume!(d.is_some());
        let d = d.unwrap();
        let l = Loop::new(&po, &c);
        let h = horizon(400);
        let t1 = Trajectory { profile: Profile::BANG_BANG, distance: 1.0, duration: dur };
        let t2 = Trajectory { distance: scale, ..t1 };
        for arch in Arch::ALL {
            let a = seek::run(&d, &l, arch, &t1, 0.05, &h);
            let b = seek::run(&d, &l, arch, &t2, 0.05, &h);
            for (sa, sb) in [(&a.signals.yd, &b.signals.yd), (&a.signals.r, &b.signals.r), (&a.signals.u_ff, &b.signals.u_ff), (&a.signals.u, &b.signals.u), (&a.signals.y, &b.signals.y)] {
                let scaled: Vec<f64> = sa.iter().map(|v| v * scale).collect();
                let err = max_rel_diff(&scaled, sb, peak(sb).max(1e-300));
                prop_assert!(err < 1e-12, "{arch:?}: {err:e}");
            }
            // The settle time is a property of the shape, not the size.
            prop_assert_eq!(a.settle, b.settle);
        }
    }

    #[test]
    fn nominal_cli_is_a_time_symmetric_fir(po in plant(), c in compensator()) {
        let d = design(&po, &c);
        prop_assume!(d.is_some());
        let d = d.unwrap();
        let (n, dl) = (d.n(), d.d());
        let len = 60;
        let mut imp = vec![0.0; len];
        imp[0] = 1.0;
        let (mut r, mut u_ff, mut u, mut y) = (vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        d.feedforward(Arch::Cli, &imp, &mut r, &mut u_ff, &mut Vec::new());
        Loop::new(&po, &c).simulate(&r, &u_ff, &mut u, &mut y);
        let scale = peak(&y);
        // y = q^d Bu Bu*/Bu(1)² · δ: 2n + 1 taps after d samples, palindromic, then nothing.
        for v in &y[..dl] {
            prop_assert!(v.abs() <= 1e-9 * scale);
        }
        for j in 0..=2 * n {
            prop_assert!((y[dl + j] - y[dl + 2 * n - j]).abs() <= 1e-9 * scale, "tap {j}");
        }
        for v in &y[dl + 2 * n + 1..] {
            prop_assert!(v.abs() <= 1e-9 * scale);
        }
        let sum: f64 = y.iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-9, "unit DC gain: {sum}");
    }
}
