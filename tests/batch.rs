//! `seekbench --batch` end to end: every format, the goldens, traces, exit codes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::{
    path::{Path, PathBuf},
    process::{Command, Output},
};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seekbench-batch-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of the disk-drive preset with an extra case that destabilizes the loop.
fn with_unstable_case(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap();
    let text = text.replace(
        "(name: \"nominal\", plant: Nominal),",
        "(name: \"nominal\", plant: Nominal),\n        (name: \"gain x10\", plant: NominalTimes(Gain(10.0))),",
    );
    let p = dir.join("dd-unstable.ron");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn table_json_and_csv_agree() {
    let table = run(&["--batch", "disk-drive"]);
    assert_eq!(table.status.code(), Some(0), "{}", stderr(&table));
    let t = stdout(&table);
    assert!(!t.contains('\u{1b}'), "no terminal escape codes off a TTY");
    assert!(t.contains("n = 2, d = 2, preview 4 samples"));
    assert!(t.contains("45.00 deg @ 600.0"));
    assert!(t.contains("CLI 2.25 (9 samples, 0.600 ms) at td = 1.00"));
    assert!(t.contains("CLI 3.75 (15 samples, 1.000 ms) at td = 2.75"));

    let json = run(&["--batch", "disk-drive", "--format", "json"]);
    assert_eq!(json.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    assert_eq!(v["schema"], "seekbench.batch/1");
    let cases = v["presets"][0]["cases"].as_array().unwrap();
    assert_eq!(cases[0]["name"], "nominal");
    // Every minimum in the JSON appears, with its td list, in the table.
    for c in cases {
        for a in c["arch"].as_array().unwrap() {
            let m = &a["minimum"];
            let at: Vec<String> = m["at"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| format!("{:.2}", x.as_f64().unwrap()))
                .collect();
            let line = format!(
                "{:<3} {:.2} ({} samples",
                a["arch"].as_str().unwrap().to_uppercase(),
                m["ta"].as_f64().unwrap(),
                m["samples"]
            );
            assert!(t.contains(&line), "table lacks {line}");
            assert!(t.contains(&format!("at td = {}", at.join(", "))));
        }
        let l = &c["loop"];
        assert!(l["phase_margin_deg"].is_array() && l["gain_crossover_hz"].is_array());
        assert!(l["gain_margin_db"].is_array() && l["phase_crossover_hz"].is_array());
    }
    // The low-frequency-error loop lists all its phase crossovers, ascending.
    let pc: Vec<f64> = cases[1]["loop"]["phase_crossover_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        pc.len() >= 3 && pc.windows(2).all(|w| w[0] < w[1]),
        "{pc:?}"
    );

    let csv = run(&["--batch", "disk-drive", "--format", "csv"]);
    let c = stdout(&csv);
    let mut lines = c.lines();
    assert_eq!(
        lines.next().unwrap(),
        "preset,case,arch,sweep_of,td,ta_samples,ta_ms,ta,stable,status,band_edge,\
         rise_samples,peak,peak_samples,overshoot_pct,undershoot_pct,settling_min,settling_max"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3 * 2 * 29);
    let cli = rows
        .iter()
        .find(|r| {
            r.starts_with("disk-drive,nominal,cli,td,1.0000,9,0.600000,2.2500,true,settled,false,")
        })
        .unwrap();
    // The step metrics: the closed-loop inverse on its own model rises in 4 samples,
    // arrives at the target (peak 1 at sample 11, within rounding) and never dips.
    let f: Vec<&str> = cli.split(',').collect();
    assert_eq!(f.len(), 18);
    assert_eq!((f[11], f[13], f[15]), ("4", "11", "0"), "{cli}");
    assert!((f[12].parse::<f64>().unwrap() - 1.0).abs() < 1e-12, "{cli}");
    assert!(rows.iter().all(|r| r.split(',').count() == 18));
}

#[test]
fn not_settled_is_a_value_of_its_own_in_every_format() {
    let d = scratch("unstable");
    let p = with_unstable_case(&d);
    let p = p.to_str().unwrap();
    let t = stdout(&run(&["--batch", p]));
    assert!(t.contains("gain x10  (UNSTABLE closed loop)"));
    assert!(t.contains("not settled"));
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&run(&["--batch", p, "--format", "json"]))).unwrap();
    let case = &v["presets"][0]["cases"][1];
    assert_eq!(case["stable"], false);
    assert!(case["arch"][0]["ta"][0].is_null());
    assert!(case["arch"][0]["minimum"].is_null());
    let c = stdout(&run(&["--batch", p, "--format", "csv"]));
    assert!(c.contains("dd-unstable,gain x10,pi,td,8.0000,,,,false"));
}

#[test]
fn goldens_match_and_drift_is_named() {
    let ok = run(&["--batch", "presets", "--golden", "tests/golden"]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert!(stderr(&ok).contains("match"));

    // Perturb a copy: one settle time and one margin.
    let d = scratch("golden");
    for e in std::fs::read_dir("tests/golden").unwrap() {
        let e = e.unwrap().path();
        std::fs::copy(&e, d.join(e.file_name().unwrap())).unwrap();
    }
    let gp = d.join("disk-drive.json");
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&gp).unwrap()).unwrap();
    let was = g["cases"][0]["arch"][1]["ta_samples"][28].as_u64().unwrap();
    g["cases"][0]["arch"][1]["ta_samples"][28] = serde_json::json!(was + 1);
    g["cases"][1]["loop"]["phase_margin_deg"][0] = serde_json::json!(40.0);
    // Fields the old hand-written comparison never looked at: every field is compared.
    g["trajectory"] = serde_json::json!("s-curve");
    g["cases"][2]["horizon_capped"] = serde_json::json!(true);
    g["warnings"] = serde_json::json!(["a doctored warning"]);
    std::fs::write(&gp, serde_json::to_string_pretty(&g).unwrap()).unwrap();
    let bad = run(&["--batch", "presets", "--golden", d.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(1));
    let e = stderr(&bad);
    assert!(e.contains("golden: 5 difference(s)"), "{e}");
    for line in [
        format!(
            r#"disk-drive: cases["nominal"].arch["cli"].ta_samples[28] (td 1): {} → {was}"#,
            was + 1
        ),
        r#"disk-drive: cases["low-frequency error"].loop.phase_margin_deg[0]: 40.0 → "#.into(),
        r#"disk-drive: trajectory: "s-curve" → "bang-bang""#.into(),
        r#"disk-drive: cases["unmodeled 3.5 kHz mode"].horizon_capped: true → false"#.into(),
        "disk-drive: warnings: removed (was [1 item(s)])".into(),
    ] {
        assert!(e.contains(&line), "{line:?} not in {e}");
    }

    // --bless records, after which the comparison passes again.
    let bless = run(&[
        "--batch",
        "presets",
        "--golden",
        d.to_str().unwrap(),
        "--bless",
    ]);
    assert_eq!(bless.status.code(), Some(0));
    let again = run(&["--batch", "presets", "--golden", d.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(0));
}

#[test]
fn trace_prints_every_signal_on_and_off_the_grid() {
    let o = run(&[
        "--batch",
        "disk-drive",
        "--trace",
        "nominal",
        "--arch",
        "cli",
        "--td",
        "1.0",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = stdout(&o);
    // The header names everything the numbers depend on.
    let header: Vec<&str> = s.lines().take_while(|l| l.starts_with('#')).collect();
    let h = header.join("\n");
    for want in [
        "preset: disk-drive",
        "case: nominal",
        "architecture: CLI",
        "inversion: ZPETC",
        "band: 0.05",
        "td: 1 units",
        "settle: 9 samples",
    ] {
        assert!(h.contains(want), "{want} not in\n{h}");
    }
    let mut lines = s.lines().skip(header.len());
    assert_eq!(lines.next().unwrap(), "k,t_ms,yd,r,u_ff,u,y");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 900);
    // Nominal CLI is the FIR: y reaches 1 at L + d + 2n = 5 + 2 + 4 = 11 exactly.
    assert!((rows[11][6] - 1.0).abs() < 1e-12);
    assert!((rows[10][6] - 1.0).abs() > 1e-3);
    assert!(rows.iter().all(|r| r[4] == 0.0), "CLI has no u_ff");
    // Off the grid, and as JSON.
    let j = run(&[
        "--batch",
        "disk-drive",
        "--trace",
        "low-frequency error",
        "--arch",
        "pi",
        "--td",
        "1.1",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&j)).unwrap();
    assert_eq!(v["arch"], "pi");
    assert_eq!(v["value"], 1.1);
    assert_eq!(
        v["y"].as_array().unwrap().len(),
        v["horizon_samples"].as_u64().unwrap() as usize
    );
    // A trace at a grid point has the sweep's settle time.
    let j = run(&[
        "--batch",
        "disk-drive",
        "--trace",
        "low-frequency error",
        "--arch",
        "cli",
        "--td",
        "2.75",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&j)).unwrap();
    assert_eq!(v["settle_samples"], 15);
}

#[test]
fn frequency_responses_as_csv() {
    let o = run(&["--batch", "disk-drive", "--freq", "low-frequency error"]);
    assert_eq!(o.status.code(), Some(0));
    let s = stdout(&o);
    assert!(s.starts_with("# seekbench frequency responses"), "{s}");
    assert!(s.lines().nth(1).unwrap().contains("inversion: ZPETC"));
    let rows: Vec<&str> = s.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(
        rows[0],
        "hz,loop_mag_db,loop_phase_deg,pi_mag_db,pi_phase_deg,cli_mag_db,cli_phase_deg,\
         s_mag_db,t_mag_db"
    );
    assert_eq!(rows.len(), 401);
}

#[test]
fn bad_input_exits_2_with_a_plain_message() {
    let o = run(&[
        "--batch",
        "disk-drive",
        "--trace",
        "nope",
        "--arch",
        "pi",
        "--td",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("no case named \"nope\""), "{e}");
    assert!(e.contains("\"low-frequency error\""), "{e}");
    let o = run(&["--batch", "no-such-preset"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no such file, directory or built-in preset"));
    let o = run(&[
        "--batch",
        "disk-drive",
        "--trace",
        "nominal",
        "--arch",
        "pi",
        "--td",
        "-1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["--batch", "--format", "yaml"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "clap rejects bad arguments with 2"
    );
}

#[test]
fn help_documents_every_flag_with_examples() {
    let h = stdout(&run(&["--help"]));
    for flag in [
        "--batch", "--format", "--golden", "--bless", "--trace", "--arch", "--td", "--freq",
        "--ascii",
    ] {
        assert!(h.contains(flag), "--help lacks {flag}");
    }
    assert!(h.contains("Examples:") && h.contains("Exit codes"));
}

#[test]
fn populations_in_every_format() {
    let t = stdout(&run(&["--batch", "disk-drive"]));
    assert!(t.contains("population of 1000 members (seed 2006)"), "{t}");
    assert!(t.contains("CLI against PI (minimum ta): better"));
    let v: serde_json::Value = serde_json::from_str(&stdout(&run(&[
        "--batch",
        "disk-drive",
        "--format",
        "json",
    ])))
    .unwrap();
    let p = &v["presets"][0]["population"];
    assert_eq!(p["count"], 1000);
    assert_eq!(p["min_ta"][0]["arch"], "pi");
    let sum = p["cli_better"].as_f64().unwrap()
        + p["cli_equal"].as_f64().unwrap()
        + p["cli_worse"].as_f64().unwrap();
    assert!((sum - 1.0).abs() < 1e-12);
    assert!(p.get("members").is_none(), "members only with --population");
    // --population alone, with the count overridden; every member listed.
    let c = stdout(&run(&[
        "--batch",
        "disk-drive",
        "--population",
        "--members",
        "50",
        "--format",
        "csv",
    ]));
    let mut lines = c.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("preset,method,member,params,status,pi_min_samples")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 50);
    assert!(
        rows[0].starts_with("disk-drive,ZPETC,0,mode0.hz=119.2208"),
        "{}",
        rows[0]
    );
    let j: serde_json::Value = serde_json::from_str(&stdout(&run(&[
        "--batch",
        "disk-drive",
        "--population",
        "--members",
        "20",
        "--format",
        "json",
    ])))
    .unwrap();
    assert_eq!(j["schema"], "seekbench.population/1");
    assert_eq!(
        j["presets"][0]["population"]["members"]
            .as_array()
            .unwrap()
            .len(),
        20
    );
    let o = run(&["--batch", "minimum-phase", "--population"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("declares a population"));
}

#[test]
fn every_inversion_method_in_one_table() {
    let o = run(&["--batch", "disk-drive", "--method", "all"]);
    assert_eq!(o.status.code(), Some(0));
    let t = stdout(&o);
    for m in [
        "ZPETC",
        "NPZ-Ignore",
        "ZMETC",
        "series N=174 (auto)",
        "preview P=183 (auto)",
    ] {
        assert!(t.contains(m), "{m}\n{t}");
    }
    assert!(
        t.contains("nominal                   PI  2.50 @ 1.25,1"),
        "{t}"
    );
    // A method undefined for a preset is said so, not dropped.
    let t = stdout(&run(&["--batch", "TEMPLATE", "--method", "all"]));
    assert!(
        !t.contains("undefined"),
        "the template's NMP zero at -1.5 suits every method"
    );
    let c = stdout(&run(&[
        "--batch",
        "disk-drive",
        "--method",
        "all",
        "--format",
        "csv",
    ]));
    assert!(c.starts_with("preset,case,arch,method,"));
    assert!(c.contains("disk-drive,nominal,cli,ZMETC,td,"));
    let o = run(&["--batch", "disk-drive", "--method", "nonsense"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["--batch", "disk-drive", "--method", "zmetc"]);
    assert!(stdout(&o).contains("ZMETC: n = 2, d = 2, preview 2 samples"));
}

#[test]
fn final_state_prints_its_table_json_and_csv_and_refuses_in_plain_words() {
    let table = run(&["--batch", "nss-hdd@10", "--final-state", "--open-loop"]);
    assert!(table.status.success(), "{}", stderr(&table));
    let text = stdout(&table);
    assert!(text.contains("feedforward alone on 18 plants, judged at 10 points per sample"));
    for m in ["PI ", "fsc ", "fsc-shaped", "fsc-robust"] {
        assert!(text.contains(m), "{m} in\n{text}");
    }
    assert!(text.contains("CLI: not run: CLI shapes only r"), "{text}");
    let json = run(&[
        "--batch",
        "nss-hdd@10",
        "--final-state",
        "--open-loop",
        "--format",
        "json",
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&json)).unwrap_or_else(|e| panic!("{e}"));
    let best = &v[0]["best"];
    // PI and the three final-state methods (CLI has nothing to drive without the loop).
    assert_eq!(best.as_array().map(Vec::len), Some(4));
    let csv = run(&[
        "--batch",
        "nss-hdd@10",
        "--final-state",
        "--open-loop",
        "--format",
        "csv",
    ]);
    let csv = stdout(&csv);
    // Header, PI at each of the sweep's 41 values, then 3 methods × the sweep's N from
    // the model's shortest (15) to 46, less those a method cannot design (fsc-robust
    // below 17 steps at 0.03 A), listed as such beside CLI, which is not run.
    let skipped = v[0]["skipped"].as_array().map_or(0, Vec::len);
    assert_eq!(skipped, 3, "{}", v[0]["skipped"]);
    assert_eq!(
        csv.lines().count(),
        1 + 41 + 3 * 32 - (skipped - 1),
        "{csv}"
    );
    assert!(text.contains("fsc-robust N 15: not designed"), "{text}");
    // The best rows of the table are the rows the JSON names.
    for b in best.as_array().into_iter().flatten() {
        let line = format!("{},{}", b["method"].as_str().unwrap_or(""), b["steps"]);
        assert!(
            csv.lines()
                .any(|l| l.contains(&line) && l.ends_with("true")),
            "{line}"
        );
    }

    // Its work is estimated before it starts, and refused above the budget.
    let over = run(&["--batch", "nss-hdd@10", "--final-state", "--budget", "1e8"]);
    assert_eq!(over.status.code(), Some(2));
    assert!(stderr(&over).contains("--budget"), "{}", stderr(&over));
    let zero = run(&[
        "--batch",
        "nss-hdd@10",
        "--final-state",
        "--intersample",
        "0",
    ]);
    assert_eq!(zero.status.code(), Some(2));
    assert!(stderr(&zero).contains("--intersample"), "{}", stderr(&zero));
    let alone = run(&["--batch", "nss-hdd@10", "--open-loop"]);
    assert_eq!(alone.status.code(), Some(2));
    assert!(
        stderr(&alone).contains("--final-state"),
        "{}",
        stderr(&alone)
    );
    // A plant given in discrete time is judged at the samples: a finer grid is refused.
    let discrete = run(&[
        "--batch",
        "disk-drive",
        "--final-state",
        "--intersample",
        "10",
    ]);
    assert!(!discrete.status.success());
    assert!(
        stderr(&discrete).contains("given in discrete time"),
        "{}",
        stderr(&discrete)
    );
}

#[test]
fn an_fsc_seek_traces_between_the_samples_and_wrong_pairings_are_named() {
    // The issue's own command: the full-order case is variant #0 of the population.
    let o = run(&[
        "--batch",
        "nss-hdd@10",
        "--open-loop",
        "--method",
        "fsc-robust",
        "--trace",
        "full order",
        "--arch",
        "pi",
        "--td",
        "19",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_samples,y,u"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert!(
        rows.len() > 190 && rows.len().is_multiple_of(10),
        "{}",
        rows.len()
    );
    // Ten grid points per sample; the input held over each sample, 19 steps then rest.
    for (i, r) in rows.iter().enumerate() {
        assert!((r[0] - i as f64 / 10.0).abs() < 1e-12);
        assert_eq!(
            r[2],
            rows[i - i % 10][2],
            "u is held over sample {}",
            i / 10
        );
        if i >= 190 {
            assert_eq!(r[2], 0.0);
        }
    }
    assert_eq!(rows[0][1], 0.0);
    assert!((rows[rows.len() - 1][1] - 10.0).abs() < 0.1);
    assert!(rows.iter().all(|r| r[2].abs() <= 0.03));

    for (args, says) in [
        (
            vec![
                "--method", "fsc", "--trace", "#0", "--arch", "cli", "--td", "18",
            ],
            "use --arch pi",
        ),
        (
            vec![
                "--open-loop",
                "--trace",
                "full order",
                "--arch",
                "cli",
                "--td",
                "18",
            ],
            "nothing to drive",
        ),
        (
            vec!["--method", "fsc-robust"],
            "use it with --final-state or --trace",
        ),
        (
            vec![
                "--open-loop",
                "--method",
                "fsc",
                "--trace",
                "#46",
                "--arch",
                "pi",
                "--td",
                "20",
            ],
            "judged at loop gain 0 %",
        ),
        (
            vec![
                "--method", "fsc", "--trace", "#0", "--arch", "pi", "--td", "18.5",
            ],
            "a whole number of samples",
        ),
    ] {
        let mut a = vec!["--batch", "nss-hdd@10"];
        a.extend(args);
        let o = run(&a);
        assert!(!o.status.success(), "{a:?}");
        assert!(stderr(&o).contains(says), "{a:?}: {}", stderr(&o));
    }
}

#[test]
fn intersample_judges_the_sweep_between_the_samples_in_every_format() {
    let table = run(&["--batch", "wafer-stage", "--intersample", "10"]);
    assert!(table.status.success(), "{}", stderr(&table));
    let text = stdout(&table);
    assert!(
        text.contains("judged between the samples, 10 points per sample"),
        "{text}"
    );
    // The case the bench writes as the nominal times a discrete factor says why.
    assert!(
        text.contains("unmodeled 2.5 kHz mode: at the samples only"),
        "{text}"
    );
    let json = run(&[
        "--batch",
        "wafer-stage",
        "--intersample",
        "10",
        "--format",
        "json",
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&json)).unwrap_or_else(|e| panic!("{e}"));
    let p = &v["presets"][0];
    assert_eq!(p["intersample"], 10);
    let sweep = p["sweep"].as_array().map_or(0, Vec::len);
    let pi = &p["cases"][0]["arch"][0];
    assert_eq!(
        pi["ta_between_samples"].as_array().map(Vec::len),
        Some(sweep)
    );
    // Between the samples the head is out no shorter than the samples say, to a sample.
    for (t, k) in pi["ta_between_samples"]
        .as_array()
        .into_iter()
        .flatten()
        .zip(pi["ta_samples"].as_array().into_iter().flatten())
    {
        if let (Some(t), Some(k)) = (t.as_f64(), k.as_f64()) {
            assert!(t.ceil() >= k - 1e-9 && t > k - 1.0, "{t} against {k}");
        }
    }
    let csv = run(&[
        "--batch",
        "wafer-stage",
        "--intersample",
        "10",
        "--format",
        "csv",
    ]);
    let csv = stdout(&csv);
    assert!(
        csv.lines()
            .next()
            .is_some_and(|h| h.ends_with(",settling_max,ta_between_samples,between_differs")),
        "{csv}"
    );
    // At one point per sample (the default) the output is today's: no such columns.
    let plain = stdout(&run(&["--batch", "wafer-stage", "--format", "csv"]));
    assert!(!plain.contains("between"), "{plain}");

    let golden = run(&[
        "--batch",
        "wafer-stage",
        "--intersample",
        "10",
        "--golden",
        "tests/golden",
    ]);
    assert_eq!(golden.status.code(), Some(2));
    assert!(stderr(&golden).contains("drop --intersample"));
    // The robust design is judged on the grid too, and says so.
    let design = run(&["--batch", "wafer-stage", "--intersample", "10", "--design"]);
    assert_eq!(design.status.code(), Some(0), "{}", stderr(&design));
    assert!(
        stdout(&design).contains("judged between the samples, 10 points per sample"),
        "{}",
        stdout(&design)
    );
    let json = run(&[
        "--batch",
        "wafer-stage",
        "--intersample",
        "10",
        "--design",
        "--format",
        "json",
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&json)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v[0]["between"]["per_sample"], 10, "{v}");
    let freq = run(&[
        "--batch",
        "wafer-stage",
        "--intersample",
        "10",
        "--freq",
        "nominal",
    ]);
    assert_eq!(freq.status.code(), Some(2));
    assert!(
        stderr(&freq).contains("--trace and --freq judge at the samples"),
        "{}",
        stderr(&freq)
    );
}
