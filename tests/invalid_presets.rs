//! Broken presets: each file in `tests/invalid/` must make `seekbench --batch` exit with
//! code 2 and print exactly the message in the `.err` file beside it (file, line and
//! column where RON gives them, the field path, and what is wrong).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::{path::Path, process::Command};

#[test]
fn every_broken_preset_gives_its_exact_message() {
    let dir = Path::new("tests/invalid");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 20,
        "keep at least 20 broken presets, found {}",
        files.len()
    );
    let mut failures = Vec::new();
    for f in &files {
        let want = std::fs::read_to_string(f.with_extension("err"))
            .unwrap_or_else(|_| panic!("{} has no .err file", f.display()));
        let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
            .arg("--batch")
            .arg(f)
            .output()
            .unwrap();
        let got = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(2) {
            failures.push(format!(
                "{}: exit code {:?}, want 2",
                f.display(),
                out.status.code()
            ));
        }
        if got != want {
            failures.push(format!("{}:\n  want: {want}  got:  {got}", f.display()));
        }
        assert!(out.stdout.is_empty(), "{}: nothing on stdout", f.display());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_file_over_the_size_limit_is_refused() {
    let dir = std::env::temp_dir().join(format!("seekbench-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("huge.ron");
    std::fs::write(&p, " ".repeat(2 << 20)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .arg("--batch")
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("larger than the limit of 1048576 bytes"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
