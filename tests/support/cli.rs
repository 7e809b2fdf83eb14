//! Running the binary as a user would, for the integration tests that try hostile input
//! and faults (`tests/limits.rs`, `tests/faults.rs`).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::{
    fs,
    path::{Path, PathBuf},
    process::{Child, Command, Output},
    time::{Duration, Instant},
};

pub const BIN: &str = env!("CARGO_BIN_EXE_seekbench");

pub fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

pub fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seekbench-limits-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The disk-drive preset with `edits` (old, new) applied, written as `dir/name`.
pub fn variant(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = fs::read_to_string("presets/disk-drive.ron").unwrap();
    for (old, new) in edits {
        assert!(text.contains(old), "{old:?} is not in the preset");
        text = text.replacen(old, new, 1);
    }
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// Exit code 2 and a message containing every one of `needles`.
pub fn refused(o: &Output, needles: &[&str]) {
    let e = err(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

/// Wait for `child` at most `limit`; a run that takes longer is a hang.
pub fn finishes_within(mut child: Child, limit: Duration) -> Output {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    panic!("still running after {limit:?}: a hang");
}
