//! The sweep judged between the samples (`intersample: M`): the continuous output at the
//! samples is the loop's own output (the case's ZOH discretization, simulated
//! independently), its settle time there is the sweep's, and between the samples the
//! head can only be out of the band as long or longer.

use seekbench::{
    inverse::Arch,
    preset,
    seek::settle_time::settle_on_grid,
    study::{BetweenSamples, CaseBetween},
};

/// The presets whose nominal is a continuous model.
const CONTINUOUS: [&str; 4] = ["fast-sampling", "flexible-arm", "wafer-stage", "nss-hdd@10"];

#[test]
fn between_the_samples_the_head_is_the_loops_output_at_them_and_settles_no_sooner() {
    let m = 5;
    for id in CONTINUOUS {
        let study = preset::load_builtin(id)
            .unwrap_or_else(|e| panic!("{id}: {e:?}"))
            .with_intersample(m)
            .unwrap_or_else(|e| panic!("{id}: {e}"));
        let sweep = study.sweep().unwrap_or_else(|e| panic!("{id}: {e}"));
        let between = study
            .between_samples(&sweep)
            .unwrap_or_else(|e| panic!("{id}: {e}"))
            .unwrap_or_else(|| panic!("{id}: judged at {m} points"));
        assert_eq!(between.per_sample, m);
        let mut judged = 0;
        for (i, (case, verdict)) in study.cases().iter().zip(&between.cases).enumerate() {
            let CaseBetween::Judged(t) = verdict else {
                continue;
            };
            let family = case
                .family
                .as_ref()
                .unwrap_or_else(|| panic!("{id}: a judged case has a model"));
            let grid = family
                .sampled(study.fs())
                .and_then(|s| s.intersample(m))
                .unwrap_or_else(|e| panic!("{e}"));
            for arch in Arch::ALL {
                let ta = &sweep.cases[i].arch[arch].ta;
                for (j, &v) in study.sweep_values().iter().enumerate().step_by(7) {
                    let seek = study.seek(i, arch, v).unwrap_or_else(|e| panic!("{e}"));
                    let y = grid.output(&seek.signals.u);
                    let scale = study.distance().abs();
                    for (k, yk) in seek.signals.y.iter().enumerate() {
                        assert!(
                            (y[k * m] - yk).abs() <= 1e-9 * scale,
                            "{id} {} {arch:?} v {v} k {k}: {} against {yk}",
                            case.name,
                            y[k * m]
                        );
                    }
                    let samples: Vec<f64> = y.iter().step_by(m).copied().collect();
                    let at = settle_on_grid(&samples, 1, study.distance(), study.band_width());
                    assert_eq!(at.map(|k| k as usize), ta[j].samples(), "{id} {arch:?} {v}");
                    if let (Some(fine), Some(k)) = (t[arch][j], ta[j].samples()) {
                        assert!(fine.ceil() >= k as f64 - 1e-9, "{id}: {fine} against {k}");
                    }
                }
                judged += 1;
            }
        }
        assert!(judged > 0, "{id} judges a case between the samples");
    }
}

#[test]
fn one_point_per_sample_is_the_sweep_and_a_discrete_bench_says_why_it_is_not_judged() {
    let study = preset::load_builtin("wafer-stage").unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(study.intersample(), 1);
    let sweep = study.sweep().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(study.between_samples(&sweep).ok().flatten(), None);
    let discrete = preset::load_builtin("disk-drive")
        .unwrap_or_else(|e| panic!("{e:?}"))
        .with_intersample(10)
        .unwrap_or_else(|e| panic!("{e}"));
    let sweep = discrete.sweep().unwrap_or_else(|e| panic!("{e}"));
    let b = discrete
        .between_samples(&sweep)
        .unwrap_or_else(|e| panic!("{e}"))
        .unwrap_or_else(|| panic!("asked for 10 points"));
    for c in &b.cases {
        match c {
            CaseBetween::AtSamplesOnly(why) => assert!(
                why.contains("given in discrete time") || why.contains("by its samples only"),
                "{why}"
            ),
            CaseBetween::Judged(_) => panic!("disk-drive is given in discrete time"),
        }
    }
    assert!(BetweenSamples::differs(Some(3), Some(3.2)));
    assert!(!BetweenSamples::differs(Some(4), Some(3.2)));
    assert!(BetweenSamples::differs(Some(4), None));
    assert!(
        discrete.with_intersample(0).is_err() && discrete.with_intersample(101).is_err(),
        "the limits table's range"
    );
}

#[test]
fn a_bench_file_sets_intersample_and_a_bad_value_names_the_field() {
    let text = preset::BUILTIN
        .iter()
        .find(|(id, _)| *id == "wafer-stage")
        .map_or_else(|| panic!("wafer-stage ships"), |(_, t)| *t);
    let with = |m: &str| {
        let i = text.rfind(')').unwrap_or_else(|| panic!("a bench closes"));
        format!("{}    intersample: {m},\n{}", &text[..i], &text[i..])
    };
    let s = preset::load_str(&with("8")).unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(s.intersample(), 8);
    let e = preset::load_str(&with("0")).map(|_| ()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("intersample"), "{msg}");
    assert!(msg.contains("1 to 100"), "{msg}");
}

#[test]
fn a_continuous_model_that_is_not_the_cases_plant_is_not_used_between_the_samples() {
    let study = preset::load_builtin("wafer-stage")
        .unwrap_or_else(|e| panic!("{e:?}"))
        .with_intersample(10)
        .unwrap_or_else(|e| panic!("{e}"));
    // The 630 Hz case's plant with the nominal's continuous model: the grid would judge
    // another plant than the loop runs.
    let wrong = seekbench::study::Case {
        name: "mismatched".into(),
        plant: study.cases()[1].plant.clone(),
        family: study.cases()[0].family.clone(),
    };
    let study = study.with_case(wrong).unwrap_or_else(|e| panic!("{e}"));
    let sweep = study.sweep().unwrap_or_else(|e| panic!("{e}"));
    let b = study
        .between_samples(&sweep)
        .unwrap_or_else(|e| panic!("{e}"))
        .unwrap_or_else(|| panic!("judged at 10 points"));
    match b.cases.last() {
        Some(CaseBetween::AtSamplesOnly(why)) => {
            assert!(why.contains("does not reproduce its samples"), "{why}");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(b.cases[1], CaseBetween::Judged(_)));
}

/// `seekbench ARGS` as a user runs it: its standard output (the run must succeed).
/// Population member `i`'s loop and its grid of `m` points per sample, built here from
/// its drawn model (independently of the population run).
fn member_loop(
    study: &seekbench::Study,
    i: usize,
    m: usize,
) -> (seekbench::study::CaseLoop, seekbench::lti::Intersample) {
    let pop = study.population().unwrap_or_else(|| panic!("a population"));
    let plant = pop
        .member(i, study.family(), study.fs())
        .plant
        .unwrap_or_else(|e| panic!("{e}"));
    let comp = study
        .design()
        .compensator()
        .unwrap_or_else(|| panic!("a loop"));
    let cl = seekbench::study::CaseLoop::new(&plant, comp).unwrap_or_else(|e| panic!("{e}"));
    let grid = pop
        .member_family(i, study.family(), study.fs())
        .and_then(|f| f.sampled(study.fs()))
        .and_then(|s| s.intersample(m))
        .unwrap_or_else(|e| panic!("{e}"));
    (cl, grid)
}

fn batch(args: &[&str]) -> String {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn loops_judged_between_the_samples_agree_with_the_final_state_tables_pi_rows() {
    // `--loops --intersample 10` judges every NSS loop at PI's robust td on the head
    // between the samples; `--final-state` through the loop runs PI at every td on the
    // same 54 members by its own simulation and grid. At that td the worst over the
    // members must be the same, and no loop settles more than a sample sooner than at
    // the samples (the samples are points of the grid).
    let table = batch(&["--batch", "nss-hdd@10", "--loops", "--intersample", "10"]);
    assert!(
        table.contains("judged between the samples, 10 points per sample"),
        "{table}"
    );
    let td: f64 = table
        .lines()
        .find_map(|l| l.trim().strip_prefix("PI at td "))
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{table}"));
    let header = table
        .lines()
        .find(|l| l.trim_start().starts_with("loop "))
        .unwrap_or_else(|| panic!("{table}"));
    let pi_col = header.find("PI ta").unwrap_or_else(|| panic!("{header}")) + "PI ta".len();
    let pi_ta = |l: &str| -> f64 {
        l[..pi_col]
            .split_whitespace()
            .last()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{l}"))
    };
    let members: Vec<f64> = table
        .lines()
        .filter(|l| l.trim_start().starts_with("variant #"))
        .map(pi_ta)
        .collect();
    assert_eq!(members.len(), 54);
    let worst = members.iter().fold(0.0_f64, |a, v| a.max(*v));

    let json: serde_json::Value = serde_json::from_str(&batch(&[
        "--batch",
        "nss-hdd@10",
        "--final-state",
        "--format",
        "json",
    ]))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(json[0]["open_loop"], false);
    assert_eq!(json[0]["members"].as_array().map(Vec::len), Some(54));
    let row = json[0]["rows"]
        .as_array()
        .and_then(|rows| {
            rows.iter()
                .find(|r| r["method"] == "PI" && r["value"].as_f64() == Some(td))
        })
        .unwrap_or_else(|| panic!("no PI row at td {td}"));
    let reference = row["worst"].as_f64().unwrap_or_else(|| panic!("{row}"));
    assert!(
        (worst - reference).abs() < 1e-9,
        "{worst} vs {reference} at td {td}"
    );

    // At the samples, at the same td, no loop settles later than between them.
    let sampled = batch(&["--batch", "nss-hdd@10", "--loops"]);
    if sampled.contains(&format!("PI at td {td} ")) {
        let at: Vec<f64> = sampled
            .lines()
            .filter(|l| l.trim_start().starts_with("variant #"))
            .map(pi_ta)
            .collect();
        for (k, (b, s)) in members.iter().zip(&at).enumerate() {
            // Settled at sample s: out of the band at s − 1, so on the grid no sooner
            // than a point past it.
            assert!(
                *b >= s - 1.0 + 0.1 - 1e-9,
                "variant #{k}: {b} between vs {s} at the samples"
            );
        }
    }
}

#[test]
fn population_members_judged_between_the_samples_are_their_seeks_on_the_grid() {
    // Each member's verdicts on the grid, as the population run gives them, against its
    // seeks simulated one by one and integrated on its own continuous model.
    let m = 10;
    let study = preset::load_builtin("nss-hdd@10")
        .unwrap_or_else(|e| panic!("{e:?}"))
        .with_intersample(m)
        .unwrap_or_else(|e| panic!("{e}"));
    let pop = study.population().unwrap_or_else(|| panic!("a population"));
    let values = study.sweep_values();
    let at = values.len() - 1;
    let run = seekbench::PopulationRun::new(&study, pop);
    let members = run.members(0..54, at);
    let mut judged = 0;
    for (i, r) in members.iter().enumerate().step_by(7) {
        let b = r
            .between
            .as_deref()
            .unwrap_or_else(|| panic!("member {i} judged"))
            .as_ref()
            .unwrap_or_else(|why| panic!("member {i}: {why}"));
        let (cl, grid) = member_loop(&study, i, m);
        for a in Arch::ALL {
            let direct: Vec<Option<f64>> = values
                .iter()
                .map(|&v| {
                    let s = study.seek_on(&cl, a, v);
                    settle_on_grid(
                        &grid.output(&s.signals.u),
                        m,
                        study.distance(),
                        study.band_width(),
                    )
                })
                .collect();
            let min = direct.iter().flatten().copied().reduce(f64::min);
            assert_eq!(b.min[a], min, "member {i} {a:?}");
            assert_eq!(b.at_value[a], direct[at], "member {i} {a:?}");
            judged += 1;
        }
    }
    assert_eq!(judged, 16);
    let summary = seekbench::PopulationResult::from_members(values[at], members);
    let between = summary.between.unwrap_or_else(|| panic!("judged"));
    assert_eq!(between.per_sample, Some(m));
    assert_eq!(between.min_stats.pi.count, 54);
}

#[test]
fn a_robust_design_between_the_samples_is_its_members_seeks_on_the_grid() {
    // The design's statistics at M = 10, against each member's seek simulated along the
    // point's trajectory and integrated on its own continuous model, for the optimum and
    // the best of every family of both architectures.
    let m = 10;
    let study = preset::load_builtin("nss-hdd@10")
        .unwrap_or_else(|e| panic!("{e:?}"))
        .with_intersample(m)
        .unwrap_or_else(|e| panic!("{e}"));
    let design = seekbench::RobustSearch::new(&study).run(54);
    let between = design.between.as_ref().unwrap_or_else(|| panic!("judged"));
    assert_eq!((between.per_sample, between.judged), (m, 54));
    assert_eq!(between.at_samples, 0);
    let members: Vec<_> = (0..54).map(|i| member_loop(&study, i, m)).collect();
    let (mut checked, mut fractional) = (0, false);
    for a in Arch::ALL {
        let d = &design.arch[a];
        let best = d.optimum.unwrap_or_else(|| panic!("{a:?} has an optimum"));
        let mut points: Vec<usize> = d.families.clone();
        points.push(best);
        for p in points {
            let point = &d.points[p];
            let profile = point
                .candidate
                .profile()
                .unwrap_or_else(|| panic!("this space has profiles only"));
            let traj = study.trajectory_with(profile, point.value);
            let mut ta: Vec<f64> = members
                .iter()
                .map(|(cl, grid)| {
                    let s = study.seek_along(cl, a, &traj);
                    settle_on_grid(
                        &grid.output(&s.signals.u),
                        m,
                        study.distance(),
                        study.band_width(),
                    )
                    .unwrap_or(f64::INFINITY)
                })
                .collect();
            ta.sort_by(f64::total_cmp);
            // p95 of 54: the 52nd smallest.
            let p95 = ta[51];
            let got = point.objective.unwrap_or(f64::INFINITY);
            assert!(
                (got - p95).abs() < 1e-9,
                "{a:?} {} at {}: design {got}, direct {p95}",
                point.candidate.name(),
                point.value
            );
            // The grid's verdicts are not whole samples (it judged between them).
            fractional |= p95.fract() != 0.0;
            checked += 1;
        }
    }
    assert!(checked >= 4 && fractional, "{checked} {fractional}");
    // At one point per sample the same search gives whole samples.
    let sampled =
        seekbench::RobustSearch::new(&study.with_intersample(1).unwrap_or_else(|e| panic!("{e}")))
            .run(54);
    assert!(sampled.between.is_none());
    let pi = sampled.arch.pi.best().and_then(|p| p.objective);
    assert!(pi.is_some_and(|v| v.fract() == 0.0), "{pi:?}");
}

#[test]
fn the_population_listing_gives_each_members_verdicts_between_the_samples() {
    // `--population --intersample 10`: every member's grid figures in JSON and CSV are
    // the population run's (checked against direct integration above); shards, which
    // record the samples only, refuse such a bench.
    let json: serde_json::Value = serde_json::from_str(&batch(&[
        "--batch",
        "nss-hdd@10",
        "--population",
        "--intersample",
        "10",
        "--format",
        "json",
    ]))
    .unwrap_or_else(|e| panic!("{e}"));
    let members = json["presets"][0]["population"]["members"]
        .as_array()
        .unwrap_or_else(|| panic!("{json}"));
    assert_eq!(members.len(), 54);
    let study = preset::load_builtin("nss-hdd@10")
        .unwrap_or_else(|e| panic!("{e:?}"))
        .with_intersample(10)
        .unwrap_or_else(|e| panic!("{e}"));
    let pop = study.population().unwrap_or_else(|| panic!("a population"));
    let at = study.sweep_values().len() - 1;
    let core = seekbench::PopulationRun::new(&study, pop).members(0..54, at);
    for (j, c) in members.iter().zip(&core) {
        let b = c
            .between
            .as_deref()
            .and_then(|b| b.as_ref().ok())
            .unwrap_or_else(|| panic!("member {} judged", c.index));
        // PI then CLI, as every per-architecture pair in JSON.
        for (key, a) in Arch::ALL.into_iter().enumerate() {
            assert_eq!(
                j["between"]["min_samples"][key].as_f64(),
                b.min[a],
                "member {} {a:?}",
                c.index
            );
            assert_eq!(j["between"]["at_td_samples"][key].as_f64(), b.at_value[a]);
        }
    }
    let csv = batch(&[
        "--batch",
        "nss-hdd@10",
        "--population",
        "--intersample",
        "10",
        "--format",
        "csv",
    ]);
    let mut lines = csv.lines();
    let head = lines.next().unwrap_or_default();
    assert!(head.ends_with("pi_at_td_between_samples,cli_at_td_between_samples"));
    assert_eq!(lines.count(), 54);
    let shard = std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args([
            "--batch",
            "nss-hdd@10",
            "--population",
            "--intersample",
            "10",
            "--shard",
            "1/2",
        ])
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(shard.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&shard.stderr).contains("judge at the samples"));
}
