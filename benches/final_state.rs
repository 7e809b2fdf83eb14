//! The between-sample judge and final-state control on the NSS benchmark.
//!
//! - `intersample/M=1`, `intersample/M=10`: the full-order model's output over 10 000
//!   samples from its input, at the samples only and at 10 points per sample (the
//!   issue's bound: M = 10 costs at most 2× M = 1).
//! - `final-state/open-loop M=1`, `M=10`: `--final-state --open-loop` on the 10-track
//!   move (3 methods × 32 N and PI × 41 td, × 18 plants, designed and judged).
//! - `sweep/PRESET M=1`, `M=10`: a preset's sweep, and the same with every seek judged
//!   between the samples too (`--intersample 10`: each seek simulated and its plant input
//!   integrated on the continuous model); `M=10 first use`: the same on a bench opened
//!   afresh, its cases' grids built as well.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use seekbench::{FeedforwardRun, feedforward::Options, preset};

const SAMPLES: usize = 10_000;

fn benches(c: &mut Criterion) {
    let study = preset::load_builtin("nss-hdd@10").unwrap();
    let full = study
        .population()
        .and_then(|p| p.base.clone())
        .unwrap()
        .sampled(study.fs())
        .unwrap();
    let u: Vec<f64> = (0..SAMPLES).map(|k| ((k * 37) % 11) as f64 - 5.0).collect();
    let mut g = c.benchmark_group("intersample");
    g.throughput(Throughput::Elements(SAMPLES as u64));
    for m in [1, 10] {
        let grid = full.intersample(m).unwrap();
        g.bench_function(format!("M={m}"), |b| b.iter(|| black_box(grid.output(&u))));
    }
    g.finish();

    let mut g = c.benchmark_group("final-state");
    g.sample_size(10);
    for m in [1, 10] {
        let options = Options {
            intersample: m,
            open_loop: true,
        };
        g.bench_function(format!("open-loop M={m}"), |b| {
            b.iter(|| black_box(FeedforwardRun::new(&study, options).unwrap().run().unwrap()));
        });
    }
    g.finish();

    let mut g = c.benchmark_group("sweep");
    for id in ["wafer-stage", "nss-hdd@10"] {
        let base = preset::load_builtin(id).unwrap();
        for m in [1, 10] {
            let s = base.with_intersample(m).unwrap();
            g.bench_function(format!("{id} M={m}"), |b| {
                b.iter(|| {
                    let sweep = s.sweep().unwrap();
                    black_box(s.between_samples(&sweep).unwrap())
                });
            });
        }
        // A bench opened afresh: its cases' grids are built on first use (the
        // exponentials in double-double), then kept for every later sweep.
        g.bench_function(format!("{id} M=10 first use"), |b| {
            b.iter(|| {
                let s = base.with_intersample(10).unwrap();
                let sweep = s.sweep().unwrap();
                black_box(s.between_samples(&sweep).unwrap())
            });
        });
    }
    g.finish();
}

criterion_group!(final_state, benches);
criterion_main!(final_state);
