//! Where the time per member of a population goes, phase by phase, on one core: the
//! member's draw and ZOH, its closed-loop poles, its horizon by DESIGN's rule, the modal
//! sums that prove a shorter one, the two step responses over it, and the sweep's
//! convolutions with their checks (the rest of `sweep_both_with`). Prints one
//! line per phase: `cargo bench --bench phases`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::{hint::black_box, time::Instant};

use seekbench::{
    preset::{self, BUILTIN},
    study::{CaseLoop, Workspace, convolution::Taps},
};

const MEMBERS: usize = 2000;

fn main() {
    let (_, text) = BUILTIN.iter().find(|(id, _)| *id == "disk-drive").unwrap();
    let study = preset::load_str(text).unwrap();
    let pop = study.population().cloned().unwrap();
    let comp = study.design().compensator().expect("a loop").clone();
    let trajectories = study.trajectories();
    let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
    let longest = study.longest_trajectory();
    let inputs = study.step_inputs(seekbench::limits::HORIZON_CAP);
    let per = |t: Instant| t.elapsed().as_secs_f64() / MEMBERS as f64 * 1e6;

    let t = Instant::now();
    let plants: Vec<_> = (0..MEMBERS)
        .map(|i| pop.member(i, study.family(), study.fs()).plant.unwrap())
        .collect();
    let draw = per(t);

    let t = Instant::now();
    let loops: Vec<CaseLoop> = plants
        .iter()
        .map(|p| CaseLoop::near(p, &comp, study.design().nominal_loop_poles()).unwrap())
        .collect();
    let poles = per(t);

    let t = Instant::now();
    let horizons: Vec<_> = loops.iter().map(|cl| study.horizon(cl, longest)).collect();
    let horizon = per(t);

    let t = Instant::now();
    let shorts: Vec<usize> = loops
        .iter()
        .zip(&horizons)
        .map(|(cl, h)| {
            study
                .short_horizon(cl, &taps, h, h.samples)
                .map_or(h.samples, |s| s.samples)
        })
        .collect();
    let short = per(t);

    let t = Instant::now();
    for (cl, &n) in loops.iter().zip(&shorts) {
        let (mut u_a, mut u_b, mut y_a, mut y_b) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        cl.sim.simulate_pair(
            (&inputs.r.pi[..n], &inputs.u_ff.pi[..n]),
            (&inputs.r.cli[..n], &inputs.u_ff.cli[..n]),
            &mut u_a,
            &mut u_b,
            &mut y_a,
            &mut y_b,
        );
        black_box((&y_a, &y_b));
    }
    let steps = per(t);

    let mut ws = Workspace::default();
    let t = Instant::now();
    for (cl, h) in loops.iter().zip(&horizons) {
        black_box(study.sweep_both_with(cl, &taps, h, &inputs, &mut ws));
    }
    let sweep = per(t);

    let mean_horizon = horizons.iter().map(|h| h.samples).sum::<usize>() as f64 / MEMBERS as f64;
    let mean_short = shorts.iter().sum::<usize>() as f64 / MEMBERS as f64;
    println!("disk-drive population, {MEMBERS} members, one core, µs per member:");
    println!("  draw + ZOH             {draw:8.2}");
    println!("  closed-loop poles      {poles:8.2}   (refined from the nominal loop's)");
    println!("  horizon by the rule    {horizon:8.2}   (mean {mean_horizon:.0} samples)");
    println!("  modal sums, short hor. {short:8.2}   (mean {mean_short:.1} samples)");
    println!("  two step responses     {steps:8.2}   (over the short horizon)");
    println!(
        "  29 td × 2 settle scans {:8.2}   (sweep_both_with {sweep:.2} minus the two above)",
        sweep - steps - short
    );
    println!(
        "  total                  {:8.2}   = {:.0} seeks/s per core",
        draw + poles + horizon + sweep,
        58.0 / (draw + poles + horizon + sweep) * 1e6
    );
}
