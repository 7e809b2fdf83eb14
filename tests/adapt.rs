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
fn model_td_reports_the_td_of_every_seek_in_json_csv_and_the_table() {
    let args = |format: &str| {
        let o = seekbench(&[
            "--batch",
            "disk-drive",
            "--adapt",
            "low-frequency error",
            "--seeks",
            "4",
            "--td",
            "2",
            "--learner",
            "model-td",
            "--format",
            format,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let json: serde_json::Value = serde_json::from_str(&args("json")).unwrap();
    let runs = json["runs"][0]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "PI and CLI");
    let mut tds = Vec::new();
    for run in runs {
        assert_eq!(run["learner"], "model-td");
        let values: Vec<f64> = run["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(values.len(), 4);
        assert_eq!(values[0], 2.0, "the first seek at the run's td");
        tds.extend(values);
    }
    let csv = args("csv");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2 * 4);
    for (row, td) in rows.iter().zip(&tds) {
        assert!(row.ends_with(&format!(";sweep_value={td}")), "{row}");
    }
    let table = args("table");
    assert!(
        table.contains("PI model-td") && table.contains("at 2 90.000000"),
        "{table}"
    );
    // The population's table compares the learners at one td: refused, and why.
    let o = seekbench(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "population",
        "--learner",
        "model-td",
        "--members",
        "2",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs on a case or member:I"));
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

/// The wafer stage with seeks that learn its 700 Hz mode, judged between the samples.
fn wafer_between() -> Study {
    let text = std::fs::read_to_string("tests/fixtures/adapt-between.ron").unwrap();
    preset::load_str(&text).unwrap()
}

#[test]
fn seeks_that_learn_are_judged_between_the_samples_on_the_true_head() {
    use seekbench::seek::settle_time::settle_on_grid;
    let study = wafer_between();
    let m = study.intersample();
    assert_eq!(m, 10);
    let case = study.case_index("700 Hz mode at 630 Hz").unwrap();
    let plant = study.cases()[case].plant.clone();
    let grid = study.case_grid(case).cloned().unwrap().unwrap();
    let value = 3.0;
    let o = AdaptOptions {
        value,
        ..opts(3, 0.0, vec![Learner::Model, Learner::Ilc])
    };
    let r = adapt::Adaptation::new(&study)
        .unwrap()
        .run_judged(&plant, Some(Ok(grid.clone())), None, &o)
        .unwrap();
    assert_eq!(r.between, Some(adapt::AdaptBetween::Judged(m)));
    // Independently: the nominal design's and the oracle's seek simulated through the
    // case's loop and integrated on its continuous model.
    let cl = study.case_loop(case).unwrap();
    let traj = study.trajectory(value, study.sweep_of());
    let horizon = study.horizon(&cl, study.longest_trajectory().max(traj.length()));
    let oracle = study.design_for(&plant).unwrap();
    let (d, half) = (study.distance(), study.band_width());
    let mut fractional = false;
    for a in Arch::ALL {
        let fixed = study.seek_on(&cl, a, value);
        let fixed_grid = settle_on_grid(&grid.output(&fixed.signals.u), m, d, half);
        assert!(r.fixed_between[a].iter().all(|&t| t == fixed_grid), "{a:?}");
        let os = seekbench::seek::run(&oracle, &cl.sim, a, &traj, study.band(), &horizon);
        let oracle_grid = settle_on_grid(&grid.output(&os.signals.u), m, d, half);
        for run in r.runs.iter().filter(|x| x.arch == a) {
            for s in &run.seeks {
                assert_eq!(s.oracle_between, oracle_grid, "{a:?} {:?}", run.learner);
                // Never settled sooner on the grid than its samples allow.
                if let (Some(k), Some(t)) = (s.ta.samples(), s.ta_between)
                    && k > 0
                {
                    assert!(t >= k as f64 - 1.0 + 1.0 / m as f64 - 1e-12, "{k} {t}");
                }
            }
        }
        fractional |= fixed_grid.is_some_and(|t| t.fract() != 0.0);
        // The generalization row at the run's value: the same seeks without noise.
        let row = r.generalization.iter().find(|g| g.value == value).unwrap();
        let b = row.between.as_ref().unwrap();
        assert_eq!(b.fixed[a], fixed_grid);
        assert_eq!(b.oracle[a], oracle_grid);
    }
    assert!(fractional, "the grid judged between the samples");

    // A case known by its samples only says why, and is judged there.
    let discrete = study.case_index("unmodeled 2.5 kHz mode").unwrap();
    let why = study.case_grid(discrete).cloned().unwrap().unwrap_err();
    let r = adapt::Adaptation::new(&study)
        .unwrap()
        .run_judged(
            &study.cases()[discrete].plant,
            Some(Err(why.clone())),
            None,
            &o,
        )
        .unwrap();
    assert_eq!(r.between, Some(adapt::AdaptBetween::AtSamplesOnly(why)));
    assert!(
        r.runs
            .iter()
            .flat_map(|x| &x.seeks)
            .all(|s| s.ta_between.is_none())
    );
}

#[test]
fn the_batch_adaptation_between_the_samples_says_so_in_table_and_json() {
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
            .args(args)
            .output()
            .unwrap()
    };
    let base = [
        "--batch",
        "tests/fixtures/adapt-between.ron",
        "--adapt",
        "700 Hz mode at 630 Hz",
        "--td",
        "3",
        "--seeks",
        "2",
    ];
    let table = run(&base);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(table.status.success(), "{text}");
    assert!(
        text.contains("judged between the samples too, 10 points per sample"),
        "{text}"
    );
    assert!(text.contains("the same between the samples"), "{text}");
    let mut args = base.to_vec();
    args.extend(["--format", "json"]);
    let json = run(&args);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let rep = &v["runs"][0];
    assert_eq!(rep["intersample"], 10, "{rep}");
    assert_eq!(
        rep["runs"][0]["ta_between_samples"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    // At the samples (--intersample 1) none of it.
    args.extend(["--intersample", "1"]);
    let plain = run(&args);
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(v["runs"][0].get("intersample").is_none());
    // A case known by its samples only is named so.
    let mut args = base.to_vec();
    args[3] = "unmodeled 2.5 kHz mode";
    let discrete = run(&args);
    let text = String::from_utf8_lossy(&discrete.stdout);
    assert!(text.contains("judged at the samples only"), "{text}");
}

#[test]
fn every_member_and_every_seek_draws_its_own_noise_reproducibly() {
    // The members' seeds differ, are reproducible, and a member run alone with its seed
    // is that member's population run.
    let seeds: Vec<u64> = (0..50).map(|i| adapt::member_seed(1, i)).collect();
    let mut unique = seeds.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), seeds.len());
    assert_eq!(seeds[7], adapt::member_seed(1, 7));
    assert_ne!(adapt::member_seed(1, 7), adapt::member_seed(2, 7));

    let study = disk_drive();
    let ctx = adapt::Adaptation::new(&study).unwrap();
    let o = opts(4, 0.001, vec![Learner::Model]);
    // The same plant under two members' noise: different measurements.
    let plant = study.cases()[0].plant.clone();
    let under = |seed: u64| {
        ctx.run(&plant, None, &AdaptOptions { seed, ..o.clone() })
            .unwrap()
    };
    let (a, b) = (under(seeds[0]), under(seeds[1]));
    let norms = |r: &adapt::AdaptResult| -> Vec<f64> {
        r.runs[0].seeks.iter().map(|s| s.error_norm).collect()
    };
    assert_ne!(norms(&a), norms(&b));
    assert_eq!(under(seeds[0]), a, "reproducible bit for bit");

    // Member 3 alone, with its seed, is member 3 of the population run.
    let gaps = ctx.population(4, &o);
    let pop = study.population().unwrap();
    let m = pop.member(3, study.family(), study.fs());
    let truth = ctx.values_of(&m.params);
    let alone = ctx
        .run(
            &m.plant.unwrap(),
            truth,
            &AdaptOptions {
                seed: adapt::member_seed(o.seed, 3),
                ..o.clone()
            },
        )
        .unwrap();
    for a in Arch::ALL {
        let run = alone
            .runs
            .iter()
            .find(|r| r.arch == a && r.learner == Learner::Model)
            .unwrap();
        let last = run.seeks.last().unwrap();
        let gap = last.ta.samples().unwrap() as i64 - last.oracle.samples().unwrap() as i64;
        assert_eq!(gaps[3].at_value[a][1], Some(gap), "{a:?}");
    }
}

/// After its first seek, no seek of the model learner is slower than the fixed design's
/// by more than one sample.
fn never_worse_than_fixed(r: &adapt::AdaptResult, what: &str) {
    for run in r.runs.iter().filter(|x| x.learner == Learner::Model) {
        for (k, s) in run.seeks.iter().enumerate().skip(1) {
            let fixed = r.fixed[run.arch][k].samples().unwrap_or(usize::MAX);
            let ta = s.ta.samples().unwrap_or(usize::MAX);
            assert!(
                ta <= fixed.saturating_add(1),
                "{what} {:?} seek {}: {ta} against the fixed design's {fixed}",
                run.arch,
                k + 1
            );
        }
    }
}

#[test]
fn the_model_learner_keeps_out_what_its_class_cannot_explain() {
    // The unmodeled 3.5 kHz mode: the fit goes to ≈ 63 Hz, whose design makes every seek
    // slower; the fit's residual stands far above the noise floor, so the estimate is
    // kept out, each seek says why, and the seeks stay the fixed design's.
    let s = disk_drive();
    let case = s.case_index("unmodeled 3.5 kHz mode").unwrap();
    for noise in [0.0, 1e-3] {
        let r = adapt::run(
            &s,
            &s.cases()[case].plant,
            None,
            &opts(6, noise, vec![Learner::Model]),
        )
        .unwrap();
        never_worse_than_fixed(&r, "unmodeled mode");
        for run in &r.runs {
            assert!(
                (run.final_params[0] - 63.5).abs() < 2.0,
                "{:?}",
                run.final_params
            );
            assert_eq!(run.kept, vec![90.0], "the nominal is kept");
            assert!(
                run.seeks[1..].iter().all(|x| x
                    .note
                    .as_deref()
                    .is_some_and(|n| n.contains("does not explain"))),
                "{:?}",
                run.seeks
            );
        }
    }
}

#[test]
fn the_model_learner_never_trades_a_faster_design_for_the_truths() {
    // Inside the class, on members whose design from the true plant is slower than the
    // nominal design at td = 1 (member 0 among them), the learner compares the two on
    // its estimate and on what it measured before it uses one, and keeps the nominal;
    // where the truth's design is faster it converges to it. On 200 members at σ = 0.1 %
    // of the move: the design it ends with is, on the true plant without noise, never
    // slower than the nominal design by more than one sample at the run's td, and over
    // the seeks after the first it is on average no slower than the fixed design by more
    // than one sample. Seek by seek, a fixed design whose settle time the noise moves
    // between 10 and 16 samples can be luckier than the learned one on a single seek;
    // those seeks are counted and bounded (docs/adapt.md gives the figure).
    let s = disk_drive();
    let ctx = adapt::Adaptation::new(&s).unwrap();
    let pop = s.population().unwrap();
    let o = opts(6, 1e-3, vec![Learner::Model]);
    let (mut kept_nominal, mut learned, mut unlucky, mut seeks) = (0, 0, 0, 0);
    for i in 0..200 {
        let m = pop.member(i, s.family(), s.fs());
        let truth = ctx.values_of(&m.params);
        let r = ctx
            .run(
                &m.plant.unwrap(),
                truth,
                &AdaptOptions {
                    seed: adapt::member_seed(o.seed, i),
                    ..o.clone()
                },
            )
            .unwrap();
        let row = r
            .generalization
            .iter()
            .find(|g| g.value == o.value)
            .unwrap();
        for run in &r.runs {
            let a = run.arch;
            let (model, fixed) = (row.model[a].samples(), row.fixed[a].samples());
            assert!(
                model.unwrap_or(usize::MAX) <= fixed.unwrap_or(usize::MAX).saturating_add(1),
                "member {i} {a:?}: the kept design settles in {model:?} against {fixed:?}"
            );
            let after_first = |v: &mut dyn Iterator<Item = usize>| -> f64 {
                let v: Vec<usize> = v.collect();
                v.iter().sum::<usize>() as f64 / v.len() as f64
            };
            let learner = after_first(&mut run.seeks[1..].iter().filter_map(|x| x.ta.samples()));
            let nominal = after_first(&mut r.fixed[a][1..].iter().filter_map(|t| t.samples()));
            assert!(
                learner <= nominal + 1.0,
                "member {i} {a:?}: {learner} against {nominal}"
            );
            for (x, f) in run.seeks[1..].iter().zip(&r.fixed[a][1..]) {
                seeks += 1;
                unlucky += usize::from(x.ta.samples() > f.samples().map(|k| k + 1));
            }
            if run.kept == r.nominal {
                kept_nominal += 1;
            } else {
                learned += 1;
            }
        }
    }
    // Both branches are exercised, and the single-seek losses are rare.
    assert!(kept_nominal > 0 && learned > 0, "{kept_nominal} {learned}");
    eprintln!("{unlucky} of {seeks} seeks slower than the fixed design's by more than one sample");
    assert!(unlucky * 200 <= seeks, "{unlucky} of {seeks}");
}

#[test]
fn the_population_adaptation_is_judged_between_the_samples_member_by_member() {
    let text = std::fs::read_to_string("tests/fixtures/adapt-between.ron").unwrap();
    let draws = "[ModeHz(mode: 1, hz: Uniform(lo: 560.0, hi: 840.0))]";
    let pop_text = text.replace(
        &format!("    adapt: (params: {draws}),"),
        &format!("    population: (count: 3, seed: 1, draws: {draws}),"),
    );
    assert_ne!(pop_text, text);
    let study = preset::load_str(&pop_text).unwrap();
    let o = AdaptOptions {
        value: 3.0,
        ..opts(3, 0.0, vec![Learner::Model, Learner::Ilc])
    };
    let gaps = adapt::Adaptation::new(&study).unwrap().population(3, &o);
    assert_eq!(gaps.len(), 3);
    let d = |x: Option<f64>, y: Option<f64>| Some(x? - y?);
    let last_seek = |r: &adapt::AdaptResult, a: Arch, l: Option<Learner>| {
        r.runs
            .iter()
            .find(|x| x.arch == a && l.is_none_or(|l| x.learner == l))
            .and_then(|x| x.seeks.last())
            .cloned()
            .unwrap()
    };
    for g in &gaps {
        let b = g.between.clone().unwrap().unwrap();
        // The member as the one case of a bench of its own: its plant and its grid come
        // from the case's continuous model, not the population's.
        let hz = g.truth[0];
        let own = text.replace(
            r#"(name: "nominal", plant: Nominal),"#,
            &format!(r#"(name: "member", plant: NominalWithMode(mode: 1, hz: {hz:?})),"#),
        );
        let s1 = preset::load_str(&own).unwrap();
        let case = s1.case_index("member").unwrap();
        let grid = s1.case_grid(case).cloned().unwrap().unwrap();
        let r = adapt::Adaptation::new(&s1)
            .unwrap()
            .run_judged(&s1.cases()[case].plant, Some(Ok(grid)), Some(vec![hz]), &o)
            .unwrap();
        for a in Arch::ALL {
            let oracle = last_seek(&r, a, None).oracle_between;
            let fixed = r.fixed_between[a].last().copied().flatten();
            assert_eq!(
                b.at_value[a][0],
                d(fixed, oracle),
                "member {} {a:?}",
                g.index
            );
            for (w, l) in [(1, Learner::Model), (2, Learner::Ilc)] {
                let s = last_seek(&r, a, Some(l));
                assert_eq!(b.at_value[a][w], d(s.ta_between, s.oracle_between));
            }
            // The fixed design's minimum over the sweep on the grid, and the oracle's.
            let rows: Vec<_> = r
                .generalization
                .iter()
                .map(|x| x.between.clone().unwrap())
                .collect();
            let min = |f: &dyn Fn(&adapt::GeneralizationBetween) -> Option<f64>| {
                rows.iter().filter_map(f).reduce(f64::min)
            };
            let expect = d(min(&|x| x.fixed[a]), min(&|x| x.oracle[a]));
            assert_eq!(b.at_minimum[a][0], expect, "member {} {a:?}", g.index);
            assert!(expect.is_some());
        }
    }
    // The report's rows are those gaps' statistics.
    let rep = seekbench::report::adapt::PopulationAdaptReport::new(&gaps, &["model", "ilc"], 10);
    let between = rep.between.unwrap();
    assert_eq!(between.per_sample, 10);
    assert!(between.at_samples_only.is_empty());
    let row = &between.at_value[0];
    assert_eq!((row.arch.as_str(), row.learner.as_str()), ("pi", "none"));
    let worst = gaps
        .iter()
        .filter_map(|g| g.between.clone().unwrap().unwrap().at_value.pi[0])
        .reduce(f64::max);
    assert_eq!(row.worst, worst);
}

/// `--adapt population` lists every member seek by seek, in JSON and CSV, with the fields
/// of a case's run; each member's rows are the rows `--adapt member:I` prints for it (the
/// same true plant and the same noise), and its JSON entry that run's.
#[test]
fn the_population_adaptation_lists_every_member_as_a_case_run() {
    let args = |target: &str, format: &str| {
        [
            "--batch",
            "disk-drive",
            "--adapt",
            target,
            "--seeks",
            "3",
            "--noise",
            "0.001",
            "--members",
            "6",
            "--format",
            format,
        ]
        .map(str::to_string)
    };
    let run = |a: &[String]| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = seekbench(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let csv = run(&args("population", "csv"));
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert_eq!(
        header,
        "preset,target,noise,seed,learner,arch,seek,ta_samples,oracle_samples,fixed_samples,params"
    );
    let rows: Vec<&str> = lines.collect();
    // 6 members × 2 learners × 2 architectures × 3 seeks.
    assert_eq!(rows.len(), 6 * 2 * 2 * 3);
    let json: serde_json::Value = serde_json::from_str(&run(&args("population", "json"))).unwrap();
    let members = json["members"].as_array().unwrap();
    assert_eq!(members.len(), 6);
    for i in [0usize, 3, 5] {
        let target = format!("member:{i}");
        let own = run(&args(&target, "csv"));
        let mine: Vec<&str> = rows
            .iter()
            .copied()
            .filter(|r| r.split(',').nth(1) == Some(target.as_str()))
            .collect();
        assert_eq!(mine, own.lines().skip(1).collect::<Vec<_>>(), "{target}");
        // The JSON entry: the case run's fields and values (its generalization table is
        // the population's report, not repeated per member).
        let case: serde_json::Value = serde_json::from_str(&run(&args(&target, "json"))).unwrap();
        let case = &case["runs"][0];
        let m = &members[i];
        assert_eq!(m["member"], i);
        for field in [
            "noise",
            "names",
            "nominal",
            "truth",
            "fixed_ta_samples",
            "runs",
        ] {
            assert_eq!(m[field], case[field], "{target}: {field}");
        }
        assert!(m.get("generalization").is_none());
    }
}

/// The NSS benchmark's population is a table of measured variants: seeks that learn are
/// refused with that reason (not as if its draws were resonances or delays).
#[test]
fn a_variant_table_has_no_parameter_to_learn_and_says_so() {
    let o = seekbench(&["--batch", "nss-hdd@10", "--adapt", "member:5"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the population is a table of 54 variants, not draws of a mode or gain")
            && err.contains("adapt: (params:"),
        "{err}"
    );
}

/// ILC never runs away: on the NSS benchmark's 10-track seek with a model learner's
/// `adapt:` block added, ILC learns from the rigid-body nominal while the true plant is a
/// full-order variant, and its plain update diverges (its error norm grew from 11 to
/// 16 600 in four seeks). A seek whose error is worse than the best input's by more than
/// the noise explains is rolled back, the step halved, and after three rollbacks the
/// best input is kept: every later seek is that input's, and every rollback is a note.
#[test]
fn ilc_rolls_back_a_seek_that_got_worse_and_stops_after_three() {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "nss-hdd").unwrap();
    let text = text
        .replace("    moves: [1.0, 10.0],", "")
        .replace("BangBang(distance: 1.0)", "BangBang(distance: 10.0)")
        .replace(
            "    population: (",
            "    adapt: (params: [Gain(Uniform(lo: 0.9, hi: 1.1))]),\n    population: (",
        );
    let study = preset::load_str(&text).unwrap();
    let plant = study.population_member(5).unwrap().plant.unwrap();
    let o = AdaptOptions {
        value: 6.0,
        ..opts(8, 0.001, vec![Learner::Ilc])
    };
    let r = adapt::run(&study, &plant, None, &o).unwrap();
    for run in &r.runs {
        let first = run.seeks[0].error_norm;
        let notes: Vec<&str> = run.seeks.iter().filter_map(|s| s.note.as_deref()).collect();
        assert_eq!(notes.len(), 3, "{:?}: {notes:?}", run.arch);
        assert!(
            notes
                .iter()
                .all(|n| n.starts_with("ILC's input rolled back"))
        );
        assert!(notes[2].ends_with("(learning stopped)"), "{notes:?}");
        let norms: Vec<f64> = run.seeks.iter().map(|s| s.error_norm).collect();
        assert!(norms.iter().all(|&e| e < 10.0 * first), "{norms:?}");
        // From the seek after the last rollback: the best input, the first seek's (its
        // error and settle time differ from the first's by this seek's noise only).
        for s in &run.seeks[4..] {
            assert!((s.error_norm - first).abs() < 0.01 * first, "{norms:?}");
            let (a, b) = (s.ta.samples().unwrap(), run.seeks[0].ta.samples().unwrap());
            assert!(a.abs_diff(b) <= 1, "{a} against {b}");
        }
    }
}

#[test]
fn ilc_under_noise_stays_within_a_sample_of_the_oracle_in_every_seed() {
    // The issue's goal, as docs/adapt.md states it: members 0, 65 and 640, σ = 0.1 % and
    // 1 % of the move, noise seeds 1 to 5 (each member's own stream, as --adapt member:I
    // draws it): ILC's last seek settles no later than one sample after the oracle's.
    // Before its error window had the loop's tail and λ came from the noise, member 0 at
    // 1 % settled hundreds of samples late.
    let s = disk_drive();
    let ctx = adapt::Adaptation::new(&s).unwrap();
    let pop = s.population().unwrap();
    for i in [0, 65, 640] {
        let m = pop.member(i, s.family(), s.fs());
        let plant = m.plant.unwrap();
        for noise in [1e-3, 1e-2] {
            for seed in 1..=5 {
                let o = AdaptOptions {
                    seed: adapt::member_seed(seed, i),
                    ..opts(10, noise, vec![Learner::Ilc])
                };
                let r = ctx.run(&plant, ctx.values_of(&m.params), &o).unwrap();
                for run in &r.runs {
                    let last = run.seeks.last().unwrap();
                    let (ta, oracle) = (last.ta.samples(), last.oracle.samples());
                    assert!(
                        ta.unwrap_or(usize::MAX) <= oracle.unwrap().saturating_add(1),
                        "member {i} σ {noise} seed {seed} {:?}: {ta:?} against {oracle:?}",
                        run.arch
                    );
                    let t = run.ilc.unwrap();
                    assert!(
                        t.noise_on_y.hypot(t.loop_noise) <= s.band_width() / 6.0 * (1.0 + 1e-9)
                    );
                }
            }
        }
    }
}
