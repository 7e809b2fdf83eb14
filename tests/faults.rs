//! Hostile input and faults, round three: the items found by trying the surfaces added
//! since round two (variant tables, blesses killed or run twice at once, goldens that do
//! not read back, member indices, shards that contradict themselves, runaway runs).
//! Each test asserts the exit code and the message, and that nothing is lost.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/cli.rs"]
mod cli;

use std::{fs, path::Path, process::Command};

use cli::*;

/// A one-mode rigid-body bench whose population is the variant table `variants`.
fn variant_bench(dir: &Path, variants: &str) -> std::path::PathBuf {
    let text = format!(
        "Bench(
            name: \"variant overflow\",
            sample_rate_hz: 26400.0,
            time_unit_samples: 1.0,
            nominal: Modal(gain: 3.9e9, modes: [Residue(hz: 0.0, zeta: 0.0, gain: 1.0)], delay: 1),
            compensator: Discrete(num: [72.0, -141.95, 70.0], den: [1665.0, -1665.0]),
            trajectory: BangBang(distance: 1.0),
            settle_band: Absolute(0.1),
            sweep: (from: 30.0, to: 20.0, step: 1.0),
            cases: [(name: \"nominal\", plant: Nominal)],
            population: (variants: ({variants})),
        )"
    );
    let p = dir.join("variants.ron");
    fs::write(&p, text).unwrap();
    p
}

fn rows(n: usize) -> String {
    format!("[{}]", vec!["[0]"; n].join(","))
}

#[test]
fn a_variant_table_whose_product_overflows_is_refused_with_the_product() {
    let d = scratch("variant-overflow");
    // 65536⁴ = 2^64: wrapped, this was a population of 0 members with no field named.
    let n = 65_536;
    let loop_gain = format!("[{}]", vec!["0"; n].join(","));
    let p = variant_bench(
        &d,
        &format!(
            "hz_percent: {r}, zeta_percent: {r}, gain_percent: {r}, loop_gain_percent: {loop_gain}",
            r = rows(n)
        ),
    );
    let o = run(&["--batch", p.to_str().unwrap()]);
    refused(
        &o,
        &[
            "population.variants",
            "65536 hz_percent × 65536 zeta_percent × 65536 gain_percent × 65536 loop_gain_percent rows",
            "more than 18446744073709551615 members",
        ],
    );
    // A product that fits but is above the member limit names it too.
    let p = variant_bench(
        &d,
        &format!(
            "hz_percent: {r}, zeta_percent: {r}, gain_percent: [[0], [0]], loop_gain_percent: [0]",
            r = rows(1000)
        ),
    );
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["combine to 2000000 members, above the limit of 1000000"],
    );
}

/// A golden directory holding the shipped goldens.
fn golden_copy(tag: &str) -> std::path::PathBuf {
    let g = scratch(tag);
    for e in fs::read_dir("tests/golden").unwrap() {
        let e = e.unwrap().path();
        fs::copy(&e, g.join(e.file_name().unwrap())).unwrap();
    }
    g
}

/// Every file of `dir`, name → bytes.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// The shipped goldens with one field doctored in every file, so that a bless changes
/// every file and the old and the new sets can be told apart file by file.
fn doctored_goldens(tag: &str) -> std::path::PathBuf {
    let g = golden_copy(tag);
    for e in fs::read_dir(&g).unwrap() {
        let p = e.unwrap().path();
        let text = fs::read_to_string(&p).unwrap();
        fs::write(&p, text.replacen("\"name\": \"", "\"name\": \"old ", 1)).unwrap();
    }
    g
}

/// `--batch presets --golden G --bless`.
fn bless(g: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        "--batch",
        "presets",
        "--golden",
        g.to_str().unwrap(),
        "--bless",
    ]);
    c
}

fn bless_with_fault(g: &Path, fault: &str) -> std::process::Output {
    bless(g).env("SEEKBENCH_FAULT", fault).output().unwrap()
}

#[test]
fn a_bless_killed_between_renames_is_completed_by_the_next_run() {
    let fresh = snapshot(Path::new("tests/golden"));
    let g = doctored_goldens("bless-killed-late");
    let old = snapshot(&g);
    // Killed (abort, as kill -9) after the 4th of 8 renames: the journal was committed.
    let o = bless_with_fault(&g, "set-abort-after-rename:4");
    assert!(!o.status.success(), "the fault must stop the run");
    let mixed = snapshot(&g);
    assert!(
        mixed.keys().any(|k| k.contains(".tmp-")),
        "{:?}",
        mixed.keys()
    );
    // The gate finishes the committed set, says so, and then judges the new set.
    let o = run(&["--batch", "presets", "--golden", g.to_str().unwrap()]);
    let e = err(&o);
    assert!(
        e.contains("had committed") && e.contains("new set whole"),
        "{e}"
    );
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert_eq!(snapshot(&g), fresh, "the whole new set, nothing left over");
    assert_ne!(old, fresh);
}

#[test]
fn a_bless_killed_before_its_commit_leaves_the_old_set() {
    let g = doctored_goldens("bless-killed-early");
    let old = snapshot(&g);
    let o = bless_with_fault(&g, "set-abort-after-stage:5");
    assert!(!o.status.success());
    // The next bless-free run removes the staged files and keeps the old set.
    let o = run(&["--batch", "presets", "--golden", g.to_str().unwrap()]);
    let e = err(&o);
    assert!(
        e.contains("had not committed") && e.contains("old set whole"),
        "{e}"
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "the old (doctored) set drifts: {e}"
    );
    assert!(e.contains("disk-drive: name: \"old "), "{e}");
    assert_eq!(snapshot(&g), old);
}

#[test]
fn concurrent_blesses_never_mix_the_set() {
    let fresh = snapshot(Path::new("tests/golden"));
    let g = doctored_goldens("bless-concurrent");
    let spawn = || {
        bless(&g)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let runs: Vec<_> = (0..4).map(|_| spawn()).collect();
    let outs: Vec<_> = runs
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let won = outs.iter().filter(|o| o.status.success()).count();
    assert!(won >= 1, "one bless wins whole");
    for o in outs.iter().filter(|o| !o.status.success()) {
        // The others are told, not silently mixed in.
        refused(o, &["another seekbench is writing the set"]);
    }
    assert_eq!(snapshot(&g), fresh);
}

#[test]
fn a_golden_above_the_bench_file_limit_is_written_and_read_back() {
    let d = scratch("golden-size");
    // Every field of a golden is read back through the same limit it is written under.
    let o = run(&["--limits"]);
    assert!(
        out(&o).contains("golden file") && out(&o).contains("--golden, --bless"),
        "{}",
        out(&o)
    );
    // 1000 sweep points × 10 cases: about 1.3 MB, above the bench-file limit but well
    // inside the golden limit; bless and compare both accept it.
    let cases: Vec<String> = (0..8)
        .map(|i| format!("(name: \"case {i}\", plant: Nominal),"))
        .collect();
    let cases = cases.concat();
    let p = variant(
        &d,
        "wide.ron",
        &[
            (
                "sweep: (from: 8.0, to: 1.0, step: 0.25)",
                "sweep: (from: 1.999, to: 1.0, step: 0.001)",
            ),
            ("(name: \"nominal\", plant: Nominal),", &cases),
            ("count: 1000,", "count: 1,"),
        ],
    );
    let g = d.join("golden");
    let o = run(&[
        "--batch",
        p.to_str().unwrap(),
        "--golden",
        g.to_str().unwrap(),
        "--bless",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let size = fs::metadata(g.join("wide.json")).unwrap().len();
    assert!(size > 1 << 20, "the golden is {size} bytes");
    let o = run(&[
        "--batch",
        p.to_str().unwrap(),
        "--golden",
        g.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn member_indices_and_member_counts_are_held_to_the_population() {
    refused(
        &run(&[
            "--batch",
            "disk-drive",
            "--adapt",
            "member:1000",
            "--seeks",
            "1",
        ]),
        &["has members 0 to 999", "member 1000 is not one of them"],
    );
    // --members sets the count --loops lists.
    let o = run(&["--batch", "disk-drive", "--loops", "--members", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    assert!(
        text.contains("6 loops") && text.contains("member #2"),
        "{text}"
    );
    assert!(!text.contains("member #3"), "{text}");
}

#[test]
fn loops_and_adaptation_are_held_to_the_work_budget() {
    for args in [
        &["--batch", "disk-drive", "--loops", "--budget", "1"][..],
        &[
            "--batch",
            "disk-drive",
            "--adapt",
            "population",
            "--budget",
            "1",
        ],
        &[
            "--batch",
            "disk-drive",
            "--adapt",
            "nominal",
            "--seeks",
            "1000",
            "--budget",
            "1",
        ],
    ] {
        let o = run(args);
        refused(&o, &["multiply-adds", "above the budget", "--budget"]);
    }
}

#[test]
fn merged_shards_must_agree_with_the_seed_and_with_themselves() {
    let d = scratch("merge-integrity");
    let shard = |args: &[&str]| {
        let o = run(args);
        assert_eq!(o.status.code(), Some(0), "{}", err(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let base = ["--batch", "disk-drive", "--population", "--members", "20"];
    let s = shard(&[&base[..], &["--shard", "1/1"]].concat());
    let merge = |v: &serde_json::Value, name: &str| {
        let p = d.join(name);
        fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
        run(&[&base[..], &["--merge", p.to_str().unwrap()]].concat())
    };
    assert_eq!(merge(&s, "clean.json").status.code(), Some(0));
    // A drawn parameter edited although the seed fixes it.
    let mut edited = s.clone();
    let hz = edited["members"][5]["params"][0][1].as_f64().unwrap();
    edited["members"][5]["params"][0][1] = serde_json::json!(hz + 1.0);
    refused(
        &merge(&edited, "params.json"),
        &["member 5", "not what the seed draws"],
    );
    // A minimum over the sweep longer than the settle time at a sweep value.
    let mut edited = s.clone();
    let at = edited["members"][7]["at_value"][0]["Settled"]
        .as_u64()
        .unwrap();
    edited["members"][7]["min"][0] = serde_json::json!({ "Settled": at + 1 });
    refused(
        &merge(&edited, "minimum.json"),
        &["member 7", "minimum over the sweep", "is longer than"],
    );
}

#[test]
fn moves_are_bounded_and_named() {
    let d = scratch("moves");
    let many: Vec<String> = (1..=65).map(|i| format!("{i}.0")).collect();
    let p = variant(
        &d,
        "many.ron",
        &[(
            "trajectory: BangBang(distance: 1.0),",
            &format!(
                "trajectory: BangBang(distance: 1.0), moves: [{}],",
                many.join(", ")
            ),
        )],
    );
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["moves", "65 moves, above the limit of 64"],
    );
    let p = variant(
        &d,
        "tiny.ron",
        &[(
            "trajectory: BangBang(distance: 1.0),",
            "trajectory: BangBang(distance: 1.0), moves: [1e-13, 1.0],",
        )],
    );
    let o = run(&["--batch", p.to_str().unwrap()]);
    refused(&o, &["moves[0]"]);
    assert!(!err(&o).contains("trajectory.distance"), "{}", err(&o));
    // One move of a bench file by FILE@D, as of a built-in by id@D.
    let o = run(&[
        "--batch",
        "presets/nss-hdd.ron@10",
        "--trace",
        "full order",
        "--arch",
        "pi",
        "--td",
        "19",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(out(&o).contains("# preset: nss-hdd@10"), "{}", out(&o));
    refused(
        &run(&["--batch", "nss-hdd", "--freq", "full order"]),
        &["nss-hdd has 2 moves; name one: nss-hdd@1, nss-hdd@10"],
    );
    refused(
        &run(&["--batch", "presets/nss-hdd.ron@7", "--loops"]),
        &["has no such move; its moves are nss-hdd@1, nss-hdd@10"],
    );
}

/// A disk-drive copy whose nominal is `plant`.
fn with_nominal(dir: &Path, name: &str, plant: &str) -> std::path::PathBuf {
    let text = fs::read_to_string("presets/disk-drive.ron").unwrap();
    let start = text.find("nominal: ZerosModes(").unwrap();
    let end = start + text[start..].find("\n    ),").unwrap() + "\n    ),".len();
    let text = format!("{}nominal: {plant},{}", &text[..start], &text[end..]);
    let text = text.replace("count: 1000,", "count: 1,");
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

#[test]
fn models_beyond_double_precision_are_refused_quickly_with_their_field() {
    let d = scratch("huge-models");
    // Was a hang: an infinite matrix norm turned into ~2^31 squarings.
    let p = with_nominal(
        &d,
        "residues.ron",
        "Modal(modes: [Residue(hz: 0, zeta: 0, gain: 1e308), Residue(hz: 100, zeta: 0.1, gain: -1e308)], times: [Lag(hz: 318.3)])",
    );
    let child = Command::new(BIN)
        .args(["--batch", p.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let o = finishes_within(child, std::time::Duration::from_secs(20));
    refused(&o, &["nominal", "not a finite number"]);
    for (name, plant) in [
        ("tf.ron", "Continuous(num: [1e300], den: [1, 1e300, 0])"),
        (
            "zpk.ron",
            "ContinuousZpk(zeros: [], poles: [(0.0, 0.0), (-1e300, 0.0)], gain: 1e300)",
        ),
    ] {
        let p = with_nominal(&d, name, plant);
        let o = run(&["--batch", p.to_str().unwrap()]);
        refused(
            &o,
            &["nominal", "a pole at s = -1e300 rad/s", "static gain"],
        );
        assert!(!err(&o).contains("all zeros"), "{}", err(&o));
    }
}

#[cfg(unix)]
#[test]
fn help_version_and_limits_say_why_they_cannot_be_written() {
    for (flag, what) in [
        ("--help", "cannot write the help"),
        ("--version", "cannot write the version"),
        ("--limits", "cannot write the table of limits"),
    ] {
        let o = Command::new(BIN)
            .arg(flag)
            .stdout(
                fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .output()
            .unwrap();
        refused(&o, &[what]);
    }
}

#[test]
fn noise_beyond_the_move_is_refused_instead_of_printing_inf() {
    let o = run(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "nominal",
        "--noise",
        "1e300",
    ]);
    refused(&o, &["--noise 1e300", "at most 10 × the move"]);
    let o = run(&[
        "--batch",
        "disk-drive",
        "--adapt",
        "nominal",
        "--seeks",
        "2",
        "--noise",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(
        !out(&o).contains("inf") && !out(&o).contains("NaN"),
        "{}",
        out(&o)
    );
}
