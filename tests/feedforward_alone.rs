//! A bench with `feedback: false` (a stage axis, not the NSS preset), end to end in batch:
//! its seeks run feedforward alone in every output, its traces are the plant driven by
//! the input alone (checked against the plant's own transfer function), and the jobs
//! that study the loop refuse it in plain words.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};

use seekbench::{inverse::Arch, lti::Sections, seek::settle_time::settle_time};

const BENCH: &str = "tests/fixtures/feedforward-alone.ron";

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn refused(args: &[&str]) -> String {
    let o = run(args);
    assert_eq!(o.status.code(), Some(2), "{args:?} should be refused");
    assert!(o.stdout.is_empty(), "{args:?} printed before refusing");
    String::from_utf8(o.stderr).unwrap()
}

fn study() -> seekbench::Study {
    seekbench::preset::load_str(&std::fs::read_to_string(BENCH).unwrap()).unwrap()
}

/// `(t, y, u)` rows of a trace's CSV.
fn trace_rows(csv: &str) -> Vec<[f64; 3]> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn its_batch_job_is_the_final_state_table_feedforward_alone_in_every_format() {
    let s = study();
    assert!(!s.feedback());
    // The default job is the final-state table, feedforward alone, at the bench's grid.
    let table = ok(&["--batch", BENCH]);
    assert_eq!(
        table,
        ok(&["--batch", BENCH, "--final-state", "--open-loop"])
    );
    assert_eq!(table, ok(&["--batch", BENCH, "--final-state"]));
    let first = table.lines().next().unwrap();
    assert!(
        first.contains("feedforward alone on 3 plants, judged at 10 points per sample"),
        "{first}"
    );
    assert!(table.contains("CLI: not run: CLI shapes only r"), "{table}");

    let json: serde_json::Value =
        serde_json::from_str(&ok(&["--batch", BENCH, "--format", "json"])).unwrap();
    let r = &json[0];
    assert_eq!(r["open_loop"], true);
    assert_eq!(r["intersample"], 10);
    // Without a population the judged plants are the bench's cases.
    let members: Vec<&str> = r["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    let cases: Vec<&str> = s.cases().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(members, cases);
    assert!(r["best"].as_array().unwrap().len() >= 4);

    let csv = ok(&["--batch", BENCH, "--format", "csv"]);
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("preset,open_loop,intersample,method")
    );
    let rows: Vec<&str> = lines.collect();
    assert!(!rows.is_empty());
    assert!(
        rows.iter()
            .all(|l| l.starts_with("feedforward-alone,true,10,"))
    );
}

#[test]
fn its_pi_trace_is_the_plant_driven_by_the_inverse_alone() {
    let s = study();
    let m = 10;
    let rows = trace_rows(&ok(&[
        "--batch",
        BENCH,
        "--trace",
        "700 Hz mode at 630 Hz",
        "--arch",
        "pi",
        "--td",
        "14",
        "--format",
        "csv",
    ]));
    // At the samples: y is the case's own ZOH transfer function driven by u, and u is
    // PI's u_ff of the bench's design at td = 14 (r plays no part without the loop).
    let at: Vec<[f64; 3]> = rows.iter().step_by(m).copied().collect();
    let u: Vec<f64> = at.iter().map(|r| r[2]).collect();
    let len = u.len();
    let yd = s.trajectory(14.0, s.sweep_of()).samples(len);
    let (mut r, mut u_ff, mut scratch) = (vec![0.0; len], vec![0.0; len], Vec::new());
    s.design()
        .feedforward(Arch::Pi, &yd, &mut r, &mut u_ff, &mut scratch);
    let scale = u.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    for (k, (a, b)) in u.iter().zip(&u_ff).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "u at sample {k}: {a} vs {b}"
        );
    }
    let case = &s.cases()[1];
    assert_eq!(case.name, "700 Hz mode at 630 Hz");
    let y = Sections::from_zpk(&case.plant).filter(&u);
    for (k, (row, y)) in at.iter().zip(&y).enumerate() {
        assert_eq!(row[0], k as f64);
        assert!(
            (row[1] - y).abs() <= 1e-9,
            "y at sample {k}: {} vs {y}",
            row[1]
        );
    }
    // The detuned mode rings on: the head settles later than the input ends.
    let settled = settle_time(&y, s.distance(), s.band_width())
        .samples()
        .unwrap();
    assert!(settled > 14, "{settled}");
}

#[test]
fn its_fsc_trace_brings_the_nominal_case_to_rest_at_n() {
    let s = study();
    let n = 18;
    let rows = trace_rows(&ok(&[
        "--batch",
        BENCH,
        "--trace",
        "nominal",
        "--arch",
        "pi",
        "--method",
        "fsc",
        "--td",
        &n.to_string(),
        "--format",
        "csv",
    ]));
    let u: Vec<f64> = rows.iter().step_by(10).map(|r| r[2]).collect();
    // Zero after the N steps: the input is a final-state input.
    assert!(u[n..].iter().all(|v| *v == 0.0));
    // The nominal's own transfer function, driven by it, is at D from N + its delay on,
    // between the samples too (the trace's grid).
    let y = Sections::from_zpk(&s.cases()[0].plant).filter(&u);
    let lag = 2; // one sample of computation delay and the ZOH's
    for (k, y) in y.iter().enumerate().skip(n + lag) {
        assert!((y - s.distance()).abs() < 1e-9, "sample {k}: {y}");
    }
    for row in rows.iter().skip(10 * (n + lag)) {
        assert!(
            (row[1] - s.distance()).abs() < 1e-9,
            "t {}: {}",
            row[0],
            row[1]
        );
    }
}

#[test]
fn the_jobs_that_study_the_loop_refuse_it_in_plain_words() {
    for job in [
        &["--loops"][..],
        &["--design"],
        &["--population"],
        &["--golden", "tests/golden"],
        &["--freq", "nominal"],
        &["--adapt", "nominal"],
    ] {
        let mut args = vec!["--batch", BENCH];
        args.extend_from_slice(job);
        let err = refused(&args);
        assert!(
            err.contains("feedforward-alone runs its seeks feedforward alone (feedback: false)")
                && err.contains(job[0]),
            "{job:?}: {err}"
        );
    }
    let err = refused(&["--batch", BENCH, "presets/wafer-stage.ron"]);
    assert!(err.contains("run them apart"), "{err}");
    let err = refused(&[
        "--batch", BENCH, "--trace", "nominal", "--arch", "cli", "--td", "14",
    ]);
    assert!(err.contains("CLI shapes only r"), "{err}");
}

#[test]
fn feedback_false_on_a_plant_given_in_discrete_time_steers_its_z_model_at_the_samples() {
    // The disk drive is given by z-plane roots: feedforward alone, its inputs steer its
    // z-model and its seeks are judged at the samples (it has nothing between them).
    let text = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replacen("Bench(", "Bench(\n    feedback: false,", 1);
    let s = seekbench::preset::load_str(&text).unwrap();
    assert!(!s.feedback() && !s.family().is_continuous());
    let o = seekbench::feedforward::Options::for_study(&s, None, false);
    assert!(o.open_loop);
    assert_eq!(o.intersample, 1);
}

#[test]
fn its_residual_spectrum_is_the_traced_seeks_own() {
    // --residual gives each best row's worst member's spectrum, every bin; the bin at its
    // largest peak, recomputed here from the traced seek by the DFT's definition, agrees.
    let csv = ok(&[
        "--batch",
        BENCH,
        "--final-state",
        "--residual",
        "--format",
        "csv",
    ]);
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .filter(|r: &Vec<String>| r[2] == "fsc-robust")
        .collect();
    assert!(!rows.is_empty(), "{csv}");
    let (n, member, from) = (
        &rows[0][3],
        rows[0][4].clone(),
        rows[0][5].parse::<f64>().unwrap(),
    );
    let peak = rows
        .iter()
        .skip(1)
        .max_by(|a, b| {
            a[7].parse::<f64>()
                .unwrap()
                .total_cmp(&b[7].parse().unwrap())
        })
        .unwrap();
    let (hz, amp): (f64, f64) = (peak[6].parse().unwrap(), peak[7].parse().unwrap());
    assert!(amp > 0.0);
    let trace = trace_rows(&ok(&[
        "--batch",
        BENCH,
        "--trace",
        &member,
        "--arch",
        "pi",
        "--method",
        "fsc-robust",
        "--td",
        n,
        "--format",
        "csv",
    ]));
    let s = study();
    let m = 10.0;
    let dt = 1.0 / (s.fs() * m);
    let start = (from * m).round() as usize;
    let len = (0.01 * s.fs() * m).round() as usize;
    let e: Vec<f64> = trace[start..start + len]
        .iter()
        .map(|r| r[1] - s.distance())
        .collect();
    let (mut re, mut im) = (0.0, 0.0);
    for (i, v) in e.iter().enumerate() {
        let w = std::f64::consts::TAU * hz * i as f64 * dt;
        re += v * w.cos();
        im -= v * w.sin();
    }
    let direct = 2.0 * re.hypot(im) / len as f64;
    assert!(
        (direct - amp).abs() <= 1e-9 * amp.max(1e-12),
        "{direct} vs {amp} at {hz} Hz"
    );
}

const NO_COMPENSATOR: &str = "tests/fixtures/no-compensator.ron";

/// `text` with the other bench's name and id in place of the no-compensator bench's.
fn as_with_compensator(text: &str) -> String {
    text.replace(
        "Stage axis, no compensator",
        "Stage axis, feedforward alone",
    )
    .replace("no-compensator", "feedforward-alone")
}

#[test]
fn without_a_compensator_the_seeks_are_the_same_in_every_output() {
    // Feedforward alone never uses C: the bench without one gives the same table, JSON,
    // CSV, residual spectra and traces as the bench with one, to the byte.
    let s = seekbench::preset::load_str(&std::fs::read_to_string(NO_COMPENSATOR).unwrap()).unwrap();
    assert!(!s.feedback() && !s.design().has_loop());
    assert_eq!(s.design().preview(), study().design().preview());
    for job in [
        &[][..],
        &["--format", "json"],
        &["--format", "csv"],
        &["--final-state", "--residual", "--format", "json"],
        &["--trace", "nominal", "--arch", "pi", "--td", "23"],
        &[
            "--trace",
            "700 Hz mode at 630 Hz",
            "--method",
            "fsc-robust",
            "--arch",
            "pi",
            "--td",
            "18",
            "--format",
            "csv",
        ],
    ] {
        let mut without = vec!["--batch", NO_COMPENSATOR];
        without.extend_from_slice(job);
        let mut with = vec!["--batch", BENCH];
        with.extend_from_slice(job);
        let out = ok(&without);
        assert!(out.len() > 200, "{job:?}: {out}");
        assert_eq!(as_with_compensator(&out), ok(&with), "{job:?}");
    }
}

#[test]
fn without_a_compensator_what_needs_the_loop_says_there_is_none() {
    for job in [
        &["--loops"][..],
        &["--design"],
        &["--population"],
        &["--freq", "nominal"],
        &["--adapt", "nominal"],
    ] {
        let mut args = vec!["--batch", NO_COMPENSATOR];
        args.extend_from_slice(job);
        let err = refused(&args);
        assert!(
            err.contains("needs the loop") && err.contains(job[0]),
            "{job:?}: {err}"
        );
    }
    // The core says so too, for every part that would close the loop.
    let s = seekbench::preset::load_str(&std::fs::read_to_string(NO_COMPENSATOR).unwrap()).unwrap();
    let e = s.case_loop(0).unwrap_err().to_string();
    assert!(
        e.contains("no loop") && e.contains("names no compensator"),
        "{e}"
    );
    assert!(s.sweep().unwrap_err().to_string().contains("no loop"));
    let through = seekbench::FeedforwardRun::new(
        &s,
        seekbench::feedforward::Options {
            intersample: 10,
            open_loop: false,
        },
    );
    let e = through.err().unwrap().to_string();
    assert!(
        e.contains("through the loop") && e.contains("no loop"),
        "{e}"
    );
    // Without a loop L = 0: no crossover, and the tracking response is P·Po† itself.
    assert_eq!(s.margins(0), seekbench::lti::Margins::default());
    let hz = [10.0, 500.0, 2000.0];
    let fr = s.frequency_responses(0, &hz);
    assert!(fr.loop_gain.iter().all(|l| l.norm() == 0.0));
    let d = s.design();
    for (i, &f) in hz.iter().enumerate() {
        let z = seekbench::lti::Complex64::from_polar(1.0, std::f64::consts::TAU * f / s.fs());
        let direct = s.cases()[0].plant.eval_z(z) * d.inverse().filter.eval_z(z);
        let shifted = d.tracking_at(Arch::Pi, &s.cases()[0].plant, z);
        assert!((direct - shifted).norm() <= 1e-12 * direct.norm(), "{f} Hz");
        assert!(fr.tracking[Arch::Pi][i].norm() > 0.0);
        assert_eq!(d.tracking_at(Arch::Cli, &s.cases()[0].plant, z).norm(), 0.0);
    }
}

#[test]
fn a_bench_with_its_loop_and_no_compensator_names_the_missing_field() {
    let text = std::fs::read_to_string(NO_COMPENSATOR)
        .unwrap()
        .replace("    feedback: false,\n", "");
    let e = seekbench::preset::load_str(&text).unwrap_err().to_string();
    assert!(
        e.contains("compensator") && e.contains("missing") && e.contains("feedback: false"),
        "{e}"
    );
}
