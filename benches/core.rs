//! Throughput of the simulation core on the paper's disk-drive bench.
//!
//! - `seek/one`: one seek (disk drive, nominal plant, PI, td = 1), horizon by the rule.
//! - `sweep/disk-drive`: the full sweep, 29 td × 2 architectures × 3 true plants, the
//!   closed-loop poles, horizons and step responses recomputed every iteration.
//! - `loop/samples`: the closed loop alone, 1 M samples with every signal kept (`u`, `y`
//!   written, `r`, `u_ff` read), reported in samples per second.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use seekbench::{
    inverse::Arch,
    preset::{self, BUILTIN},
    seek::Signals,
};

fn disk_drive() -> seekbench::study::Study {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    preset::load_str(text).unwrap()
}

/// Samples of the raw loop benchmark.
const N: usize = 1_000_000;

fn benches(c: &mut Criterion) {
    let study = disk_drive();
    let cl = study.case_loop(0).unwrap();

    c.bench_function("seek/one", |b| {
        b.iter(|| black_box(study.seek_on(&cl, Arch::Pi, black_box(1.0))));
    });

    c.bench_function("sweep/disk-drive", |b| {
        b.iter(|| black_box(study.sweep().unwrap()));
    });

    let traj = study.trajectory(1.0, study.sweep_of());
    let mut s = Signals::zeros(N);
    traj.sample_into(&mut s.yd);
    study
        .design()
        .feedforward(Arch::Pi, &s.yd, &mut s.r, &mut s.u_ff, &mut Vec::new());
    let mut g = c.benchmark_group("loop");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("samples", |b| {
        b.iter(|| {
            cl.sim.simulate(&s.r, &s.u_ff, &mut s.u, &mut s.y);
            black_box(s.y[N - 1])
        });
    });
    g.finish();
}

criterion_group!(core, benches);
criterion_main!(core);
