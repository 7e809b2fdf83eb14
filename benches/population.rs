//! The two population workloads of docs/benchmarks.md, on all cores:
//! - 10,000 members of the disk-drive population (the 90 Hz pivot mode uniform over
//!   40–140 Hz) × 29 values of td × PI and CLI, settle times exact;
//! - the robust design over 1000 of them × 4 profile families × 10 shape values × 29 td ×
//!   PI and CLI (settle times and peak |u| exact, the objective, fronts and families).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use seekbench::{
    population::PopulationRun,
    preset::{self, BUILTIN},
    robust::RobustSearch,
};

/// Four families of ten: S-curves, and bang-bang shaped by ZV, ZVD and EI tuned from 4 to
/// 6.25 kHz.
const SPACE: &str = "
    design: (
        profiles: [
            SCurve(jerk_fraction: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]),
            Shaped(profile: BangBang, shaper: ZV, hz: [4000.0, 4250.0, 4500.0, 4750.0, 5000.0, 5250.0, 5500.0, 5750.0, 6000.0, 6250.0], zeta: 0.1),
            Shaped(profile: BangBang, shaper: ZVD, hz: [4000.0, 4250.0, 4500.0, 4750.0, 5000.0, 5250.0, 5500.0, 5750.0, 6000.0, 6250.0], zeta: 0.1),
            Shaped(profile: BangBang, shaper: EI, hz: [4000.0, 4250.0, 4500.0, 4750.0, 5000.0, 5250.0, 5500.0, 5750.0, 6000.0, 6250.0], zeta: 0.1),
        ],
    ),
)";

fn population(c: &mut Criterion) {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    let study = preset::load_str(text).unwrap();
    let pop = study.population().cloned().unwrap();
    let mut g = c.benchmark_group("population");
    g.sample_size(20);
    g.bench_function("disk-drive/10000-members", |b| {
        b.iter(|| black_box(PopulationRun::new(&study, &pop).run(10_000, 28)));
    });
    let start = text.find("    // The robust design (--design").unwrap();
    let design = preset::load_str(&format!("{}{SPACE}\n", &text[..start])).unwrap();
    assert_eq!(design.design_space().profiles.len(), 40);
    g.sample_size(10);
    g.bench_function("disk-drive/design-1000x40x29", |b| {
        b.iter(|| black_box(RobustSearch::new(&design).run(1000)));
    });
    g.finish();
}

criterion_group!(benches, population);
criterion_main!(benches);
