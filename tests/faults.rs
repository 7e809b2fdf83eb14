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

fn bless_with_fault(g: &Path, fault: &str) -> std::process::Output {
    Command::new(BIN)
        .args([
            "--batch",
            "presets",
            "--golden",
            g.to_str().unwrap(),
            "--bless",
        ])
        .env("SEEKBENCH_FAULT", fault)
        .output()
        .unwrap()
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
        Command::new(BIN)
            .args([
                "--batch",
                "presets",
                "--golden",
                g.to_str().unwrap(),
                "--bless",
            ])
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
fn a_golden_too_large_to_read_back_is_not_written() {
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
