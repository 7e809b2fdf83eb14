//! The closed loop alone, timed the way `benches/c_loop.c` times its C loop, so that
//! `benches/compare_c.sh` compares like with like: the disk drive's nominal PI seek
//! (`td` = 1, its `r` and `u_ff` held at their last values after the move), 1 M samples
//! with every signal kept, the best of 20 runs. Prints one line:
//! `cargo bench --bench loop_best`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::{hint::black_box, time::Instant};

use seekbench::{
    inverse::Arch,
    preset::{self, BUILTIN},
    seek::Signals,
};

const N: usize = 1_000_000;
const RUNS: usize = 20;

fn main() {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    let study = preset::load_str(text).unwrap();
    let cl = study.case_loop(0).unwrap();
    let traj = study.trajectory(1.0, study.sweep_of());
    let mut s = Signals::zeros(N);
    traj.sample_into(&mut s.yd);
    study
        .design()
        .feedforward(Arch::Pi, &s.yd, &mut s.r, &mut s.u_ff, &mut Vec::new());
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let t = Instant::now();
        cl.sim.simulate(&s.r, &s.u_ff, &mut s.u, &mut s.y);
        black_box(s.y[N - 1]);
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "seekbench loop: {N} samples, best of {RUNS}: {:.3} ms, {:.1} M samples/s (y end {:.6})",
        best * 1e3,
        N as f64 / best / 1e6,
        s.y[N - 1]
    );
}
