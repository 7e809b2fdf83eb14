//! Seeks that learn: the model learner recovers the true parameters when the plant is in
//! its class, does nothing when the plant is the model, ILC's error falls monotonically on
//! the nominal plant, and a seeded run is reproducible bit for bit.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seekbench::{
    adapt::{self, AdaptOptions, Learner},
    inverse::Arch,
    preset::{self, BUILTIN},
    study::Study,
};

fn disk_drive() -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    preset::load_str(text).unwrap()
}

fn opts(seeks: usize, noise: f64, learners: Vec<Learner>) -> AdaptOptions {
    AdaptOptions {
        seeks,
        noise,
        seed: 7,
        learners,
        value: 1.0,
        keep_signals: false,
    }
}

#[test]
fn without_noise_the_estimate_converges_to_the_true_parameters() {
    let s = disk_drive();
    let case = s.case_index("low-frequency error").unwrap();
    let plant = s.cases()[case].plant.clone();
    let r = adapt::run(
        &s,
        &plant,
        Some(vec![40.0]),
        &opts(3, 0.0, vec![Learner::Model]),
    )
    .unwrap();
    assert_eq!(
        r.names.iter().map(|p| p.key()).collect::<Vec<_>>(),
        ["mode0.hz"]
    );
    assert_eq!(r.nominal, vec![90.0]);
    for run in &r.runs {
        let hz = run.final_params[0];
        assert!((hz - 40.0).abs() <= 1e-6 * 40.0, "{:?}: {hz}", run.arch);
        // From the second seek on, the design is the true plant's: the oracle's time.
        for s in &run.seeks[1..] {
            assert_eq!(s.ta, s.oracle, "{:?}", run.arch);
        }
    }
}

#[test]
fn with_the_true_plant_equal_to_the_model_nothing_moves() {
    let s = disk_drive();
    let plant = s.cases()[s.case_index("nominal").unwrap()].plant.clone();
    let r = adapt::run(&s, &plant, None, &opts(3, 0.0, vec![Learner::Model])).unwrap();
    for run in &r.runs {
        assert!(
            (run.final_params[0] - 90.0).abs() <= 1e-9 * 90.0,
            "{:?}: {}",
            run.arch,
            run.final_params[0]
        );
        let fixed = &r.fixed[run.arch];
        for (k, seek) in run.seeks.iter().enumerate() {
            assert_eq!(seek.ta, fixed[k]);
            assert_eq!(seek.ta, seek.oracle);
        }
    }
}

#[test]
fn ilc_error_falls_monotonically_on_the_nominal_plant() {
    let s = disk_drive();
    let plant = s.cases()[s.case_index("nominal").unwrap()].plant.clone();
    let r = adapt::run(&s, &plant, None, &opts(8, 0.0, vec![Learner::Ilc])).unwrap();
    for run in &r.runs {
        let norms: Vec<f64> = run.seeks.iter().map(|s| s.error_norm).collect();
        assert!(norms[0] > 0.0, "{:?}: nothing to learn", run.arch);
        // Never up (beyond the last digits once it has converged), and far down.
        for w in norms.windows(2) {
            assert!(w[1] <= w[0] * (1.0 + 1e-12), "{:?}: {norms:?}", run.arch);
        }
        assert!(norms[7] < 0.1 * norms[0], "{:?}: {norms:?}", run.arch);
    }
}

#[test]
fn a_seeded_run_is_reproducible_bit_for_bit() {
    let s = disk_drive();
    let plant = s.cases()[s.case_index("low-frequency error").unwrap()]
        .plant
        .clone();
    let o = opts(3, 1e-3, vec![Learner::Model, Learner::Ilc]);
    let a = adapt::run(&s, &plant, Some(vec![40.0]), &o).unwrap();
    let b = adapt::run(&s, &plant, Some(vec![40.0]), &o).unwrap();
    assert_eq!(a, b);
    let c = adapt::run(&s, &plant, Some(vec![40.0]), &AdaptOptions { seed: 8, ..o }).unwrap();
    assert_ne!(a, c, "another seed, other noise");
    assert_eq!(a.runs.len(), 4);
    assert!(
        a.runs
            .iter()
            .any(|r| r.arch == Arch::Cli && r.learner == Learner::Ilc)
    );
}

fn seekbench(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn batch_json_holds_every_seek_and_the_oracle() {
    let o = seekbench(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "member:3",
        "--seeks",
        "3",
        "--noise",
        "0.001",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema"], "seekbench.adapt/1");
    let run = &v["runs"][0];
    assert_eq!(run["noise"], 0.001);
    let runs = run["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "model and ILC on PI and CLI");
    for r in runs {
        assert_eq!(r["ta_samples"].as_array().unwrap().len(), 3);
        assert_eq!(r["oracle_samples"].as_array().unwrap().len(), 3);
        if r["learner"] == "model" {
            // Seek 1 is designed from the nominal's 90 Hz.
            assert_eq!(r["params"][0][0], 90.0);
        }
    }
    // The truth of a member is its drawn parameter.
    let s = disk_drive();
    let m = s.population_member(3).unwrap();
    assert_eq!(run["truth"][0].as_f64().unwrap(), m.params[0].1);
}

#[test]
fn adapt_mistakes_are_named() {
    let e = |args: &[&str]| {
        let o = seekbench(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        String::from_utf8(o.stderr).unwrap()
    };
    let m = e(&["--batch", "disk-drive", "--adapt", "no such case"]);
    assert!(m.contains("has no such case"), "{m}");
    let m = e(&["--batch", "minimum-phase", "--adapt", "nominal"]);
    assert!(m.contains("declares no population"), "{m}");
    let m = e(&["--batch", "disk-drive", "--td", "1"]);
    assert!(m.contains("--td goes with --trace or --adapt"), "{m}");
    let m = e(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "nominal",
        "--noise",
        "-1",
    ]);
    assert!(m.contains("noise level"), "{m}");
    let m = e(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "nominal",
        "--td",
        "0.01",
    ]);
    assert!(m.contains("sweep value"), "{m}");
}

#[test]
fn an_adapt_block_names_what_a_bench_without_a_population_estimates() {
    let text = std::fs::read_to_string("presets/minimum-phase.ron").unwrap();
    let end = text.rfind(')').unwrap();
    let with = format!(
        "{}    adapt: (params: [ModeHz(mode: 0, hz: Uniform(lo: 80.0, hi: 250.0))]),\n{}",
        &text[..end],
        &text[end..]
    );
    let s = preset::load_str(&with).unwrap();
    assert!(s.population().is_none());
    let plant = s.cases()[s.case_index("150 Hz mode at 100 Hz").unwrap()]
        .plant
        .clone();
    let r = adapt::run(
        &s,
        &plant,
        Some(vec![100.0]),
        &opts(2, 0.0, vec![Learner::Model]),
    )
    .unwrap();
    for run in &r.runs {
        assert!((run.final_params[0] - 100.0).abs() <= 1e-6 * 100.0);
    }
    // Without the block the same bench is refused, saying what to add.
    let e = adapt::run(
        &preset::load_str(&text).unwrap(),
        &plant,
        None,
        &opts(1, 0.0, vec![Learner::Model]),
    )
    .unwrap_err();
    assert!(e.to_string().contains("add adapt:"), "{e}");
    // A mistake in the block is named by its field.
    let bad = with.replace("lo: 80.0, hi: 250.0", "lo: 250.0, hi: 80.0");
    let e = preset::load_str(&bad).unwrap_err();
    assert!(
        e.path
            .as_deref()
            .is_some_and(|p| p.starts_with("adapt.params[0]")),
        "{e}"
    );
}

#[test]
fn batch_csv_has_a_row_per_seek() {
    let o = seekbench(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "low-frequency error",
        "--seeks",
        "4",
        "--noise",
        "0,0.001",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("preset,target,noise,seed,learner,arch,seek"));
    // 2 levels × 8 realizations × 2 learners × 2 architectures × 4 seeks.
    assert_eq!(lines.len() - 1, 2 * 8 * 2 * 2 * 4);
}

#[test]
fn shaping_searches_profiles_and_td_from_measured_settle_times() {
    let s = disk_drive();
    let plant = s.cases()[s.case_index("unmodeled 3.5 kHz mode").unwrap()]
        .plant
        .clone();
    let r = adapt::run(&s, &plant, None, &opts(8, 1e-3, vec![Learner::Shaping])).unwrap();
    for run in &r.runs {
        let tried: Vec<(f64, f64)> = run
            .seeks
            .iter()
            .map(|k| (k.params[0], k.params[1]))
            .collect();
        // It starts at the run's td with the bench's own profile, and leaves both.
        assert_eq!(tried[0], (1.0, 0.0));
        assert!(tried.iter().any(|t| t.0 != 1.0), "{tried:?}");
        assert!(tried.iter().any(|t| t.1 != 0.0), "{tried:?}");
        // It ends on the candidate it settled at.
        let last = *tried.last().unwrap();
        assert_eq!((run.final_params[0], run.final_params[1]), last);
    }
}
