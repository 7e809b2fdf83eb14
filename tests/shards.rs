//! `--shard i/N` and `--merge`: shards merged print exactly what one run prints, byte for
//! byte in every format, with unstable and never-settling members among them; shards
//! that do not make up one run are refused by name.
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

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seekbench-shards-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The disk drive with 203 members (not a multiple of 4) whose loop gain is drawn up to
/// where some loops go unstable.
fn bench(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap();
    let text = text.replace("count: 1000,", "count: 203,").replace(
        "draws: [ModeHz(mode: 0, hz: Uniform(lo: 40.0, hi: 140.0))],",
        "draws: [ModeHz(mode: 0, hz: Uniform(lo: 40.0, hi: 140.0)), \
             Gain(Uniform(lo: 0.5, hi: 4.0))],",
    );
    let p = dir.join("dd-shards.ron");
    std::fs::write(&p, text).unwrap();
    p
}

/// Write the `n` shards of `preset`'s population; their paths.
fn shards(dir: &Path, preset: &str, n: usize) -> Vec<String> {
    (1..=n)
        .map(|i| {
            let o = run(&[
                preset,
                "--batch",
                "--population",
                "--shard",
                &format!("{i}/{n}"),
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let p = dir.join(format!("shard-{i}.json"));
            std::fs::write(&p, &o.stdout).unwrap();
            p.display().to_string()
        })
        .collect()
}

#[test]
fn four_shards_merged_are_one_run_in_every_format() {
    let dir = scratch("merge");
    let preset = bench(&dir).display().to_string();
    let files = shards(&dir, &preset, 4);
    let whole = run(&[&preset, "--batch", "--population", "--format", "json"]);
    let text = String::from_utf8(whole.stdout).unwrap();
    assert!(
        text.contains("\"unstable\""),
        "the bench has unstable members"
    );
    for format in ["table", "json", "csv"] {
        let one = run(&[&preset, "--batch", "--population", "--format", format]);
        assert!(one.status.success());
        // Shards in any order.
        let mut args = vec![
            preset.as_str(),
            "--batch",
            "--population",
            "--format",
            format,
            "--merge",
        ];
        args.extend(files.iter().rev().map(String::as_str));
        let merged = run(&args);
        assert!(
            merged.status.success(),
            "{}",
            String::from_utf8_lossy(&merged.stderr)
        );
        assert_eq!(
            String::from_utf8(merged.stdout).unwrap(),
            String::from_utf8(one.stdout).unwrap(),
            "{format}"
        );
    }
    // The shards split the members: 50, 51, 51, 51 of 203.
    let sizes: Vec<usize> = files
        .iter()
        .map(|f| {
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
            v["members"].as_array().unwrap().len()
        })
        .collect();
    assert_eq!(sizes, vec![50, 51, 51, 51]);
}

#[test]
fn shards_that_do_not_make_one_run_are_refused_by_name() {
    let dir = scratch("refuse");
    let preset = bench(&dir).display().to_string();
    let files = shards(&dir, &preset, 3);
    let merge = |extra: &[&str], files: &[&str]| {
        let mut args = vec![preset.as_str(), "--batch", "--population"];
        args.extend(extra);
        args.push("--merge");
        args.extend(files);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2));
        assert!(o.stdout.is_empty());
        String::from_utf8(o.stderr).unwrap()
    };
    let f: Vec<&str> = files.iter().map(String::as_str).collect();
    let e = merge(&[], &f[..2]);
    assert!(e.contains("leave 68 of 203 members out"), "{e}");
    let e = merge(&[], &[f[0], f[1], f[2], f[1]]);
    assert!(e.contains("repeats member 67"), "{e}");
    let e = merge(&["--members", "100"], &f);
    assert!(e.contains("merge shards of the bench and --members"), "{e}");
    let e = merge(&[], &[&preset]);
    assert!(e.contains("not a seekbench shard"), "{e}");
    // A shard of another bench: the fingerprint differs.
    let other = run(&["disk-drive", "--batch", "--population", "--shard", "1/1"]);
    let p = dir.join("other.json");
    std::fs::write(&p, &other.stdout).unwrap();
    let e = merge(&[], &[p.to_str().unwrap()]);
    assert!(e.contains("is a shard of \"disk-drive\""), "{e}");
    // Arguments.
    let o = run(&["disk-drive", "--batch", "--population", "--shard", "0/4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("1 ≤ i ≤ N"));
    let o = run(&[
        "disk-drive",
        "nss-hdd",
        "--batch",
        "--population",
        "--shard",
        "1/2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("one preset"));
}
