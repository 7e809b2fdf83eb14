//! `seekbench --batch presets` as a whole process (start-up, parsing, design, every
//! sweep, margins, the table written to a pipe), in the optimized bench build.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Stdio};

use criterion::{Criterion, criterion_group, criterion_main};

fn batch(c: &mut Criterion) {
    let exe = env!("CARGO_BIN_EXE_seekbench");
    let presets = concat!(env!("CARGO_MANIFEST_DIR"), "/presets");
    c.bench_function("batch/all-presets-process", |b| {
        b.iter(|| {
            let status = Command::new(exe)
                .args(["--batch", presets])
                .stdout(Stdio::null())
                .status()
                .unwrap();
            assert!(status.success());
        });
    });
}

criterion_group!(benches, batch);
criterion_main!(benches);
