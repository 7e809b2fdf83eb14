//! 10,000 members of the disk-drive population (the 90 Hz pivot mode uniform over
//! 40–140 Hz) × 29 values of td × PI and CLI, settle times exact, on all cores.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use seekbench::preset::{self, BUILTIN};

fn population(c: &mut Criterion) {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    let study = preset::load_str(text).unwrap();
    let pop = study.population().cloned().unwrap();
    let mut g = c.benchmark_group("population");
    g.sample_size(20);
    g.bench_function("disk-drive/10000-members", |b| {
        b.iter(|| black_box(study.run_population(&pop, 10_000, 28)));
    });
    g.finish();
}

criterion_group!(benches, population);
criterion_main!(benches);
