//! `--adapt population` on the disk drive (docs/benchmarks.md): every member of the
//! population its own true plant, ten seeks at td 1 with σ = 0.1 % measurement noise, the
//! model learner (its output-error fit after every seek, the guard, the oracle and the
//! sweeps on the truth afterwards), on all cores; and the same with ILC beside it.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use seekbench::{
    adapt::{AdaptOptions, Adaptation, Learner},
    preset::{self, BUILTIN},
};

fn adapt(c: &mut Criterion) {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    let study = preset::load_str(text).unwrap();
    let ctx = Adaptation::new(&study).unwrap();
    let options = |learners: Vec<Learner>| AdaptOptions {
        seeks: 10,
        noise: 0.001,
        seed: 1,
        learners,
        value: 1.0,
        keep_signals: false,
    };
    let model = options(vec![Learner::Model]);
    let both = options(vec![Learner::Model, Learner::Ilc]);
    let mut g = c.benchmark_group("adapt");
    g.sample_size(10);
    g.bench_function("disk-drive/population-100x10-model", |b| {
        b.iter(|| black_box(ctx.population(100, &model)));
    });
    g.bench_function("disk-drive/population-100x10-model-ilc", |b| {
        b.iter(|| black_box(ctx.population(100, &both)));
    });
    g.finish();
}

criterion_group!(benches, adapt);
criterion_main!(benches);
