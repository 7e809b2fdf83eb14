//! Numerical edge cases: each gets an accurate answer or a named error, never NaN or inf
//! in any output, and the fast sweep still equals direct simulation sample for sample.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seekbench::{
    inverse::Arch,
    preset,
    report::{Analysis, PresetReport},
    seek::SettleTime,
    study::Study,
};

fn bench(body: &str) -> Result<Study, String> {
    preset::load_str(body).map_err(|e| e.to_string())
}

/// Every number in a JSON report is finite.
fn walk(v: &serde_json::Value) {
    match v {
        serde_json::Value::Number(n) => assert!(n.as_f64().unwrap().is_finite()),
        serde_json::Value::Array(a) => a.iter().for_each(walk),
        serde_json::Value::Object(o) => o.values().for_each(walk),
        _ => {}
    }
}

/// Every settle time of the sweep equals direct simulation, every reported number is
/// finite, and every seek's signals are finite on stable loops.
fn check_consistent(s: &Study) -> seekbench::study::SweepResult {
    let sweep = s.sweep().unwrap();
    for (ci, cs) in sweep.cases.iter().enumerate() {
        let cl = s.case_loop(ci).unwrap();
        for (arch, a) in cs.arch.iter() {
            for (j, &v) in s.sweep_values().iter().enumerate() {
                let seek = s.seek_on(&cl, arch, v);
                assert_eq!(seek.settle, a.ta[j], "{} / {arch:?} / {v}", cs.case);
                if cl.is_stable() {
                    let sig = &seek.signals;
                    for x in sig
                        .yd
                        .iter()
                        .chain(&sig.r)
                        .chain(&sig.u_ff)
                        .chain(&sig.u)
                        .chain(&sig.y)
                    {
                        assert!(x.is_finite(), "{}: non-finite signal", cs.case);
                    }
                }
            }
        }
    }
    let analysis = Analysis::of(s).unwrap();
    assert_eq!(analysis.sweep, sweep);
    let rep = PresetReport::new("edge", s, &analysis);
    let json = serde_json::to_value(&rep).unwrap();
    walk(&json);
    for i in 0..s.cases().len() {
        let m = s.margins(i);
        for c in m.gain_crossovers.iter().chain(&m.phase_crossovers) {
            assert!(c.hz.is_finite() && c.margin.is_finite());
        }
    }
    sweep
}

fn min(sweep: &seekbench::study::SweepResult, case: usize, arch: Arch) -> Option<usize> {
    sweep.cases[case].arch[arch]
        .minimum
        .as_ref()
        .map(|m| m.samples)
}

#[test]
fn a_10_hz_mode_sampled_at_100_khz() {
    // The ZOH sampling zero sits a hair inside z = −1; a 0.99 radius keeps it uninverted.
    let s = bench(
        r#"Bench(name: "slow mode, fast sampling", sample_rate_hz: 100000.0, time_unit_ms: 10.0,
            nominal: Modal(modes: [Mode(hz: 10.0, zeta: 0.05)], dc_gain: 1.0),
            compensator: Corners(gain: 8.0, integrator: true, zeros_hz: [3.0, 8.0], poles_hz: [200.0]),
            trajectory: BangBang(distance: 1.0), settle_band: 0.02,
            sweep: (from: 8.0, to: 1.0, step: 0.5),
            inversion: (uninvertible_radius: 0.99),
            cases: [(name: "nominal", plant: Nominal), (name: "mode at 12 Hz", plant: NominalWithMode(mode: 0, hz: 12.0))])"#,
    )
    .unwrap();
    assert_eq!(s.design().n(), 1);
    let sweep = check_consistent(&s);
    // Nominally PI and CLI track: 1 unit (1000 samples) plus a few samples of delay.
    assert_eq!(min(&sweep, 0, Arch::Pi), Some(1003));
    assert_eq!(min(&sweep, 0, Arch::Cli), Some(1003));
    // The shifted, lightly damped mode rings past the 20,000-sample cap: honestly not
    // settled (or unconfirmed where it is in the band at the cap: the tail bound past it
    // cannot confirm a ring that slow).
    assert!(sweep.cases[1].horizon.capped);
    assert_eq!(min(&sweep, 1, Arch::Pi), None);
}

#[test]
fn a_20th_order_plant() {
    let modes: Vec<String> = (0..9)
        .map(|i| format!("Mode(hz: {}.0, zeta: 0.{})", 200 + 350 * i, 2 + i % 5))
        .collect();
    let s = bench(&format!(
        r#"Bench(name: "order 20", sample_rate_hz: 20000.0, time_unit_samples: 5.0,
            nominal: ZerosModes(delay: 1, zeros: [(-1.3, 0.4), (0.5, 0.0), (-0.2, 0.0)],
                modes: [Mode(hz: 60.0, zeta: 0.4), {}], dc_gain: 1.0),
            compensator: Corners(gain: 0.5, integrator: true, zeros_hz: [30.0], poles_hz: [3000.0]),
            trajectory: BangBang(distance: 1.0), settle_band: 0.05,
            sweep: (from: 20.0, to: 2.0, step: 1.0),
            cases: [(name: "nominal", plant: Nominal), (name: "gain", plant: NominalTimes(Gain(1.2)))])"#,
        modes.join(", ")
    ))
    .unwrap();
    assert_eq!(s.design().nominal().poles.len(), 20);
    assert_eq!(s.design().n(), 2);
    let sweep = check_consistent(&s);
    assert!(min(&sweep, 0, Arch::Cli).is_some());
}

#[test]
fn zeros_within_1e9_of_the_unit_circle() {
    let case = |z: &str| {
        bench(&format!(
            r#"Bench(name: "near the circle", sample_rate_hz: 1000.0, time_unit_samples: 4.0,
                nominal: ZerosPoles(delay: 1, zeros: [({z}, 0.0)], poles: [(0.8, 0.2)], dc_gain: 1.0),
                compensator: Corners(gain: 0.2, integrator: true, zeros_hz: [20.0], poles_hz: []),
                trajectory: BangBang(distance: 1.0), settle_band: 0.05,
                sweep: (from: 8.0, to: 1.0, step: 1.0),
                cases: [(name: "nominal", plant: Nominal)])"#
        ))
    };
    // On the circle within rounding (inside by 5e-10, outside by 5e-10): uninvertible.
    for z in ["-0.9999999995", "-1.0000000005", "-1.0"] {
        let s = case(z).unwrap();
        assert_eq!(s.design().n(), 1, "z = {z}");
        let sweep = check_consistent(&s);
        assert!(min(&sweep, 0, Arch::Cli).is_some(), "z = {z}");
    }
    // Inside by 2e-9: invertible; Po† gets a pole at z ≈ −1 that rings for ever — the
    // bench says so (not settled within the capped horizon), with finite numbers.
    let s = case("-0.999999998").unwrap();
    assert_eq!(s.design().n(), 0);
    check_consistent(&s);
    // At z = +1 (within 1e-9) ZPETC is undefined, and says why.
    let e = case("0.9999999999").unwrap_err();
    assert!(
        e.contains("zero at z = 1") && e.contains("undefined"),
        "{e}"
    );
}

#[test]
fn repeated_roots() {
    // A triple pole at 0.9 and a double zero at -0.5, as coefficients.
    let s = bench(
        r#"Bench(name: "repeated", sample_rate_hz: 1000.0, time_unit_samples: 4.0,
            nominal: Discrete(num: [0.0, 0.001, 0.001, 0.00025], den: [1.0, -2.7, 2.43, -0.729]),
            compensator: ZerosPoles(zeros: [(0.9, 0.0), (0.9, 0.0)], poles: [(1.0, 0.0), (0.2, 0.0)], gain: 0.8),
            trajectory: BangBang(distance: 1.0), settle_band: 0.05,
            sweep: (from: 10.0, to: 1.0, step: 0.5),
            cases: [(name: "nominal", plant: Nominal), (name: "slower", plant: NominalTimes(Gain(0.8)))])"#,
    )
    .unwrap();
    // The triple pole comes back within the cluster's conditioning (≈ eps^(1/3)).
    for p in &s.design().nominal().poles {
        assert!((p - 0.9).norm() < 1e-4, "{p}");
    }
    let sweep = check_consistent(&s);
    assert!(min(&sweep, 0, Arch::Pi).is_some());
}

#[test]
fn coefficients_spanning_1e_minus_12_to_1e12() {
    let make = |num_scale: f64, gain_scale: f64| {
        bench(&format!(
            r#"Bench(name: "scaled", sample_rate_hz: 10000.0, time_unit_samples: 10.0,
                nominal: Discrete(num: [0.0, {}, {}], den: [1.0, -1.6, 0.68]),
                compensator: Corners(gain: {}, integrator: true, zeros_hz: [40.0, 300.0], poles_hz: [2000.0]),
                trajectory: BangBang(distance: {}), settle_band: 0.05,
                sweep: (from: 8.0, to: 1.0, step: 0.5),
                cases: [(name: "nominal", plant: Nominal), (name: "gain", plant: NominalTimes(Gain(1.3)))])"#,
            0.05 * num_scale,
            0.03 * num_scale,
            0.5 * gain_scale,
            1.0 / num_scale.sqrt()
        ))
        .unwrap()
    };
    let plain = check_consistent(&make(1.0, 1.0));
    let scaled = check_consistent(&make(1e-12, 1e12));
    for (a, b) in plain.cases.iter().zip(&scaled.cases) {
        for (x, y) in a.arch.values().zip(b.arch.values()) {
            assert_eq!(
                x.ta, y.ta,
                "{}: a loop scaled by 1e±12 settles the same",
                a.case
            );
        }
    }
}

#[test]
fn a_destabilizing_true_plant_is_shown_unstable_and_the_others_still_run() {
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap().replace(
        "(name: \"nominal\", plant: Nominal),",
        "(name: \"nominal\", plant: Nominal), (name: \"gain x10\", plant: NominalTimes(Gain(10.0))),",
    );
    let s = bench(&text).unwrap();
    let sweep = check_consistent(&s);
    assert!(sweep.cases[1].unstable);
    assert!(
        sweep.cases[1]
            .arch
            .values()
            .all(|a| a.ta.iter().all(|t| *t == SettleTime::NotSettled))
    );
    assert_eq!(min(&sweep, 0, Arch::Cli), Some(9));
    assert_eq!(min(&sweep, 2, Arch::Cli), Some(15));
}

#[test]
fn a_sweep_where_nothing_settles() {
    // Two mismatched plants (the nominal one would track exactly) on a loop whose slowest
    // pole (≈ 0.9997) cannot decay into a ±1e-8 band within the 20,000-sample cap:
    // nothing settles, and every output says so.
    let s = bench(
        r#"Bench(name: "nothing settles", sample_rate_hz: 1000.0, time_unit_samples: 2.0,
            nominal: ZerosPoles(delay: 1, poles: [(0.9998, 0.0)], gain: 0.0005),
            compensator: ZerosPoles(gain: 0.2),
            trajectory: BangBang(distance: 1.0), settle_band: 0.00000001,
            sweep: (from: 2.0, to: 0.5, step: 0.5),
            cases: [(name: "gain 1.5", plant: NominalTimes(Gain(1.5))), (name: "gain 0.7", plant: NominalTimes(Gain(0.7)))])"#,
    )
    .unwrap();
    let sweep = check_consistent(&s);
    for c in &sweep.cases {
        assert!(c.horizon.capped && !c.unstable, "{}", c.case);
        for a in c.arch.values() {
            assert!(
                a.ta.iter().all(|t| *t == SettleTime::NotSettled),
                "{}",
                c.case
            );
            assert!(a.minimum.is_none());
        }
    }
    let rep = PresetReport::new("edge", &s, &Analysis::of(&s).unwrap());
    let table = seekbench::report::text::render(&rep);
    assert!(table.contains("not settled anywhere in the sweep"));
}
