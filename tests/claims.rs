//! Every claim the README and docs make about a shipped preset, each checked here with an
//! independent computation (the double-double direct-form loop of `common`, or the
//! paper's own identity), so that no golden can bless a regression of one unseen.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use seekbench::{
    inverse::Arch,
    preset::{self, BUILTIN},
    seek::{SettleTime, settle_time},
    study::Study,
};

fn load(id: &str) -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == id).unwrap();
    preset::load_str(text).unwrap()
}

/// The settle time of case `case`, `arch` at sweep value `v`, simulated by the reference
/// loop (its own realization, double-double) from the design's exogenous inputs.
fn reference_settle(s: &Study, case: usize, arch: Arch, v: f64) -> SettleTime {
    let seek = s.seek(case, arch, v).unwrap();
    let (y, _) = common::dd_loop(
        &s.cases()[case].plant,
        s.design().compensator().expect("a loop"),
        &seek.signals.r,
        &seek.signals.u_ff,
    );
    settle_time(&y, s.distance(), s.band())
}

/// "minimum-phase: no uninvertible zeros, PI and CLI coincide for every true plant (eq. 14)":
/// `y_PI = y_CLI` sample for sample, for every case and every sweep value.
#[test]
fn the_minimum_phase_stage_has_pi_equal_to_cli_for_every_plant() {
    let s = load("minimum-phase");
    assert_eq!(s.design().n(), 0, "no uninvertible zeros");
    for case in 0..s.cases().len() {
        for &v in s.sweep_values() {
            let (pi, cli) = (
                s.seek(case, Arch::Pi, v).unwrap(),
                s.seek(case, Arch::Cli, v).unwrap(),
            );
            let scale = common::peak(&pi.signals.y).max(1.0);
            let d = common::max_rel_diff(&pi.signals.y, &cli.signals.y, scale);
            assert!(
                d < 1e-9,
                "{} at {v}: y_PI − y_CLI = {d:e}",
                s.cases()[case].name
            );
            assert_eq!(pi.settle, cli.settle);
        }
    }
}

/// "fast-sampling: PI beats CLI under a gain error": on the +20 % gain case PI's minimum
/// settle time is shorter than CLI's, and the reference loop gives the same settle times
/// at both minima.
#[test]
fn the_fast_sampled_stage_under_a_gain_error_favours_pi() {
    let s = load("fast-sampling");
    let case = s.case_index("gain +20 %").unwrap();
    let sweep = s.sweep().unwrap();
    let min = |a: Arch| sweep.cases[case].arch[a].minimum.clone().unwrap();
    let (pi, cli) = (min(Arch::Pi), min(Arch::Cli));
    assert!(
        pi.samples < cli.samples,
        "PI {} vs CLI {}",
        pi.samples,
        cli.samples
    );
    for (arch, m) in [(Arch::Pi, &pi), (Arch::Cli, &cli)] {
        for &v in &m.at {
            assert_eq!(
                reference_settle(&s, case, arch, v),
                SettleTime::Settled(m.samples),
                "{arch:?} at {v}"
            );
        }
    }
    // Its uninvertible zero is the sampling zero z ≈ −3.59 (the rigid body behind a lag).
    let z = &s.design().partition().uninvertible;
    assert_eq!(z.len(), 1);
    assert!((z[0].re - -3.59).abs() < 0.01 && z[0].im == 0.0, "{z:?}");
}

/// "flexible-arm: the right-half-plane zero becomes a real NMP zero at z ≈ 1.10".
#[test]
fn the_flexible_arm_has_a_real_nmp_zero_near_1_10() {
    let s = load("flexible-arm");
    let z = &s.design().partition().uninvertible;
    assert!(
        z.iter().any(|z| z.im == 0.0 && (z.re - 1.10).abs() < 0.01),
        "{z:?}"
    );
}

/// The disk drive's population (docs/populations.md): CLI's minimum beats
/// PI's for most drives and its median is lower, but its 95th percentile and worst member
/// are higher; every member stable and settling with both.
#[test]
fn the_disk_drive_population_favours_cli_at_the_median_and_pi_at_the_tail() {
    let s = load("disk-drive");
    let pop = s.population().cloned().unwrap();
    let r = seekbench::population::PopulationRun::new(&s, &pop)
        .run(pop.count, s.sweep_values().len() - 1);
    let (pi, cli) = (r.min_stats.pi, r.min_stats.cli);
    assert!(r.cli_vs_pi.better * 2 > pop.count, "{:?}", r.cli_vs_pi);
    assert!(cli.median < pi.median);
    assert!(cli.p95 > pi.p95 && cli.worst > pi.worst);
    assert!(r.troubled().is_empty());
    // A member the summary counts, checked against the reference loop: the worst PI one.
    let worst = r.worst(Arch::Pi).unwrap();
    let case = s.population_case(worst.index).unwrap();
    let with = s.with_case(case).unwrap();
    let last = with.cases().len() - 1;
    let best = with
        .sweep_values()
        .iter()
        .map(|&v| reference_settle(&with, last, Arch::Pi, v))
        .min()
        .unwrap();
    assert_eq!(best, worst.min.pi);
}
