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
fn feedback_false_on_a_plant_known_by_its_samples_names_the_field() {
    let text = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replacen("Bench(", "Bench(\n    feedback: false,", 1);
    let e = seekbench::preset::load_str(&text).unwrap_err().to_string();
    assert!(e.contains("feedback"), "{e}");
    assert!(e.contains("continuous model"), "{e}");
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
