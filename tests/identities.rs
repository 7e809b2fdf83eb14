#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The paper's exact identities (DESIGN §1), on hundreds of seeded random benches, with
//! every right-hand side computed independently of the simulator: polynomials multiplied
//! out from the roots and filtered by direct-form difference equations in double-double
//! arithmetic.
//!
//! 1. Minimum-phase `Po` (n = 0): `y_PI = y_CLI` for any true `P` (eq. 14).
//! 2. `P = Po`: `y_CLI = q^d Bu Bu*/Bu(1)² · yd`, an FIR that reaches the target exactly
//!    `d + 2n` samples after `yd` does (eq. 16).
//! 3. Any `P`: `y_PI = y_CLI + HCL · q^d · (q^n − Bu Bu*/Bu(1)²) · yd` (eq. 17).

mod common;

use common::{
    Dd, DdPoly, Models, RandomBench, dd_filter, dd_loop, difference, from_dd, hcl_times,
    max_rel_diff, peak, to_dd,
};
use seekbench::{
    inverse::{Arch, Design, DesignOptions},
    lti::Complex64,
    seek::{self, Horizon, Loop, Profile, Trajectory},
};

/// Identities must hold to this, relative to the signals' peak.
const TOL: f64 = 1e-9;
/// Cases per identity.
const CASES: usize = 240;
/// Samples simulated per seek (the horizon rule, capped for test time).
const MAX_SAMPLES: usize = 3000;

struct Run {
    design: Design,
    bench: RandomBench,
    traj: Trajectory,
    horizon: Horizon,
}

fn setup(models: &mut Models, nmp: usize) -> Run {
    use rand::Rng;
    let bench = models.bench(nmp);
    let design = Design::new(&bench.nominal, &bench.compensator, DesignOptions::default())
        .expect("random benches are designable");
    let traj = Trajectory {
        profile: Profile::BANG_BANG,
        distance: models.rng.random_range(0.1..10.0),
        duration: models.rng.random_range(3.0..40.0),
    };
    let mut poles = Loop::poles(&bench.truth, &bench.compensator).unwrap();
    poles.extend(design.feedforward_poles(Arch::Pi));
    poles.extend(design.feedforward_poles(Arch::Cli));
    let mut horizon = Horizon::new(
        &poles,
        traj.length(),
        design.preview(),
        design.n(),
        design.d(),
    );
    horizon.samples = horizon.samples.min(MAX_SAMPLES);
    Run {
        design,
        bench,
        traj,
        horizon,
    }
}

fn seek_y(run: &Run, plant: &seekbench::lti::Zpk, arch: Arch) -> seek::Seek {
    let l = Loop::new(plant, &run.bench.compensator);
    seek::run(&run.design, &l, arch, &run.traj, 0.05, &run.horizon)
}

/// `Bu`, `Bu*` and `Bu(1)` in double-double, from the uninvertible zeros.
fn bu_dd(run: &Run) -> (DdPoly, DdPoly, Dd) {
    let bu = DdPoly::from_reciprocal_roots(&run.design.partition().uninvertible);
    let mut star = bu.0.clone();
    star.reverse();
    let bu1 = bu.0.iter().fold(Dd::ZERO, |a, c| a.add(*c));
    (bu, DdPoly(star), bu1)
}

#[test]
fn identity_1_minimum_phase_pi_equals_cli_for_any_plant() {
    let mut models = Models::new(0x5eed_0001);
    for case in 0..CASES {
        let run = setup(&mut models, 0);
        assert_eq!(run.design.n(), 0);
        let pi = seek_y(&run, &run.bench.truth, Arch::Pi);
        let cli = seek_y(&run, &run.bench.truth, Arch::Cli);
        let scale = peak(&pi.signals.y).max(peak(&cli.signals.y));
        let err = max_rel_diff(&pi.signals.y, &cli.signals.y, scale);
        assert!(
            err <= TOL,
            "case {case}: |y_PI − y_CLI| = {err:e} of peak\n{:?}",
            run.bench
        );
    }
}

#[test]
fn identity_2_nominal_cli_is_the_fir_and_arrives_exactly() {
    let mut models = Models::new(0x5eed_0002);
    for case in 0..CASES {
        let run = setup(&mut models, 1 + case % 3);
        let cli = seek_y(&run, &run.bench.nominal, Arch::Cli);
        let (bu, star, bu1) = bu_dd(&run);
        let fir = bu
            .mul(&star)
            .scale(Dd::from(1.0).div(bu1.mul(bu1)))
            .shift(run.design.d());
        let want = from_dd(&dd_filter(&fir, &DdPoly::one(), &to_dd(&cli.signals.yd)));
        let scale = peak(&want);
        let err = max_rel_diff(&cli.signals.y, &want, scale);
        assert!(
            err <= TOL,
            "case {case}: |y_CLI − FIR·yd| = {err:e}\n{:?}",
            run.bench
        );
        // The FIR has 2n + 1 taps after the delay d: y = D from L + d + 2n on.
        let arrive = run.traj.length() + run.design.d() + 2 * run.design.n();
        let d = run.traj.distance;
        for (k, y) in cli.signals.y.iter().enumerate().skip(arrive) {
            assert!((y - d).abs() <= TOL * d, "case {case}: y({k}) = {y} ≠ {d}");
        }
        // ... and not before, unless yd itself was already (almost) there.
        let before = cli.signals.y[arrive - 1];
        let yd_gap = d - cli.signals.yd[run.traj.length() - 1];
        assert!(
            yd_gap < 1e-6 * d || (before - d).abs() > TOL * d,
            "case {case}: arrives before L + d + 2n ({before} at {})",
            arrive - 1
        );
    }
}

#[test]
fn identity_3_pi_and_cli_differ_by_hcl_times_the_inverse_error() {
    let mut models = Models::new(0x5eed_0003);
    for case in 0..CASES {
        let run = setup(&mut models, case % 4);
        let truth = &run.bench.truth;
        let pi = seek_y(&run, truth, Arch::Pi);
        let cli = seek_y(&run, truth, Arch::Cli);
        // Independent right-hand side: HCL multiplied out from the roots in Dd.
        let (bu, star, bu1) = bu_dd(&run);
        let n = run.design.n();
        let d = run.design.d();
        let fir = bu.mul(&star).scale(Dd::from(1.0).div(bu1.mul(bu1)));
        let w_poly = DdPoly::one()
            .shift(n)
            .add(&fir.scale(Dd::from(-1.0)))
            .shift(d);
        let w = dd_filter(&w_poly, &DdPoly::one(), &to_dd(&pi.signals.yd));
        let rhs = hcl_times(truth, &run.bench.compensator, &w);
        let lhs = difference(&pi.signals.y, &cli.signals.y);
        let scale = peak(&pi.signals.y).max(peak(&cli.signals.y));
        let err = max_rel_diff(&lhs, &rhs, scale);
        // The difference itself is often small next to the signals: hold it to its own
        // scale as well, so the test cannot pass on a wrong but small right-hand side.
        let diff_scale = peak(&lhs);
        if diff_scale > 1e-4 * scale {
            let own = max_rel_diff(&lhs, &rhs, diff_scale);
            assert!(
                own <= 1e-6,
                "case {case}: eq. 17 off by {own:e} of the difference itself"
            );
        }
        assert!(
            err <= TOL,
            "case {case}: eq. 17 off by {err:e} of peak\n{:?}",
            run.bench
        );
    }
}

#[test]
fn simulator_matches_the_double_double_reference_loop() {
    let mut models = Models::new(0x5eed_0004);
    for case in 0..120 {
        let run = setup(&mut models, case % 4);
        for arch in Arch::ALL {
            let s = seek_y(&run, &run.bench.truth, arch);
            let (y, u) = dd_loop(
                &run.bench.truth,
                &run.bench.compensator,
                &s.signals.r,
                &s.signals.u_ff,
            );
            let ey = max_rel_diff(&s.signals.y, &y, peak(&y));
            let eu = max_rel_diff(&s.signals.u, &u, peak(&u));
            if std::env::var("SHOW").is_ok() {
                eprintln!(
                    "simref {case} {arch:?} ey={ey:e} eu={eu:e} rho={:.5}",
                    run.horizon.rho
                );
            }
            assert!(
                ey <= TOL && eu <= TOL,
                "case {case} {arch:?}: y {ey:e}, u {eu:e}"
            );
        }
    }
}

#[test]
fn zpetc_is_zero_phase_with_unit_dc_gain_on_random_models() {
    let mut models = Models::new(0x5eed_0005);
    for case in 0..200 {
        let run = setup(&mut models, case % 4);
        let po = &run.bench.nominal;
        let inv = &run.design.inverse();
        let fs = 1.0;
        let preview = run.design.preview() as u32;
        for i in 0..100 {
            let f = 0.4999 * (f64::from(i) + 0.5) / 100.0;
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs);
            let gg = po.eval_z(z) * inv.filter.eval_z(z) * z.powu(preview);
            assert!(
                gg.im.abs() <= 1e-9 * gg.norm().max(1e-6),
                "case {case}: G·G† has phase at f = {f}: {gg}"
            );
            assert!(
                gg.re >= -1e-12,
                "case {case}: ZPETC gain |Bu|²/Bu(1)² is ≥ 0"
            );
        }
        let dc = po.dc_gain() * inv.filter.dc_gain();
        assert!((dc - 1.0).abs() <= 1e-9, "case {case}: DC gain {dc}");
    }
}

#[test]
fn cli_filter_well_conditioned_form_matches_the_general_form() {
    // HCLo† in its general, multiplied-out ZPETC form (A·CD + q^d·B·CN)·Bu*/(Bc·CN·Bu(1)²),
    // built and run in double-double, against the f64 well-conditioned form
    // C⁻¹·Po† + q^d·Bu·Bu*/Bu(1)² that the bench uses.
    let mut models = Models::new(0x5eed_0006);
    for case in 0..200 {
        let run = setup(&mut models, case % 4);
        let cli = seek_y(&run, &run.bench.nominal, Arch::Cli);
        let part = run.design.partition();
        let (a_num, a) = DdPoly::of(&run.bench.nominal);
        let (cn, cd) = DdPoly::of(&run.bench.compensator);
        let (_, star, bu1) = bu_dd(&run);
        let bc = DdPoly::from_reciprocal_roots(&part.invertible).scale(Dd::from(part.gain));
        let num = a.mul(&cd).add(&a_num.mul(&cn)).mul(&star);
        let den = bc.mul(&cn).scale(bu1.mul(bu1));
        let want = from_dd(&dd_filter(&num, &den, &to_dd(&cli.signals.yd)));
        let err = max_rel_diff(&cli.signals.r, &want, peak(&want));
        assert!(
            err <= TOL,
            "case {case}: r_CLI off the general form by {err:e}"
        );
    }
}

#[test]
fn multiplied_out_cli_filter_in_f64_agrees_where_well_conditioned() {
    // The same general form multiplied out in f64 (what DESIGN warns against) agrees with
    // the well-conditioned form on these moderately conditioned benches to about 1e-6
    // only: the digits it loses are the reason the bench never simulates with it.
    let mut models = Models::new(0x5eed_0006);
    let mut worst = 0.0_f64;
    for case in 0..200 {
        let run = setup(&mut models, case % 4);
        let general = run.design.cli_filter_multiplied_out().unwrap();
        for i in 0..50 {
            let f = 0.4999 * (f64::from(i) + 0.5) / 50.0;
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f);
            let c = run.design.compensator().expect("a loop").eval_z(z);
            let well =
                run.design.inverse().filter.eval_z(z) / c + run.design.inverse().residual.eval_z(z);
            let gen_form = general.eval_z(z);
            let rel = (well - gen_form).norm() / well.norm().max(gen_form.norm()).max(1e-12);
            worst = worst.max(rel);
        }
    }
    assert!(worst <= 1e-5, "multiplied-out form off by {worst:e}");
}

#[test]
fn double_double_arithmetic_is_exact_where_f64_is_not() {
    let a = Dd::from(1.0).add(Dd::from(1e-20));
    assert_eq!(a.hi(), 1.0);
    assert_eq!(a.lo(), 1e-20);
    let third = Dd::from(1.0).div(Dd::from(3.0));
    let back = third.mul(Dd::from(3.0)).sub(Dd::from(1.0));
    assert!(
        back.to_f64().abs() < 1e-30,
        "{back:?} = {:e}",
        back.to_f64()
    );
}
