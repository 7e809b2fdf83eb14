//! The three learners' runs: the model learner (estimate, check, design), ILC, and the
//! online search over `td`.

use super::{
    Bench, CONDITION_BOUND, FIT_WINDOW, Learner, LearnerRun, SeekOutcome, estimator, ilc,
    params::ParamSet,
};
use crate::{
    inverse::{Arch, Design},
    seek::SettleTime,
};
use estimator::Record;

/// The peak of a design's unit-step feedforward inputs.
fn conditioning(design: &Design, arch: Arch) -> f64 {
    let n = 200;
    let yd = vec![1.0; n];
    let (mut r, mut u_ff) = (vec![0.0; n], vec![0.0; n]);
    design.feedforward(arch, &yd, &mut r, &mut u_ff, &mut Vec::new());
    r.iter().chain(&u_ff).fold(0.0_f64, |m, v| m.max(v.abs()))
}

pub(super) fn model_run(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[SettleTime],
) -> LearnerRun {
    let study = bench.study;
    let comp = study.design().compensator();
    let bound = CONDITION_BOUND * conditioning(study.design(), arch);
    let mut theta = set.nominal();
    let mut good = (theta.clone(), study.design().clone());
    let mut records = Vec::new();
    let mut after = Vec::with_capacity(seeks);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        // Design from the newest estimate when it is safe, else from the last good one.
        let mut note = None;
        if theta != good.0 {
            match set.plant(&theta).and_then(|p| study.design_for(&p)) {
                Ok(d) if conditioning(&d, arch) <= bound => good = (theta.clone(), d),
                Ok(_) => {
                    note = Some(format!(
                        "estimate {theta:?} kept out: its inverse is worse conditioned than \
                         {CONDITION_BOUND} times the nominal's; the last good model is used"
                    ));
                }
                Err(e) => {
                    note = Some(format!(
                        "estimate {theta:?} kept out ({e}); the last good model is used"
                    ));
                }
            }
        }
        let (r, u_ff) = bench.inputs(&good.1, arch);
        let (y, y_m) = bench.run(k, &r, &u_ff);
        let (error_norm, _) = bench.error(&good.1, &y_m, ilc::MAX_WINDOW);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: good.0.clone(),
            error_norm,
            note,
            y: if bench.keep { y } else { Vec::new() },
        });
        // The fit sees the first samples, where the move excites the loop.
        let w = FIT_WINDOW.min(y_m.len());
        records.push(Record {
            r: r[..w].to_vec(),
            u_ff: u_ff[..w].to_vec(),
            y_m: y_m[..w].to_vec(),
        });
        theta = estimator::fit(set, comp, &records, &theta);
        after.push(theta.clone());
    }
    LearnerRun {
        learner: Learner::Model,
        arch,
        seeks: out,
        final_params: theta,
        after,
        learned: None,
    }
}

pub(super) fn ilc_run(
    bench: &Bench<'_>,
    learner: &ilc::Ilc,
    arch: Arch,
    seeks: usize,
    oracle: &[SettleTime],
) -> LearnerRun {
    let design = bench.study.design();
    let window = learner.window;
    let (mut r, mut u_ff) = bench.inputs(design, arch);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let (y, y_m) = bench.run(k, &r, &u_ff);
        let (error_norm, e) = bench.error(design, &y_m, window);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: Vec::new(),
            error_norm,
            note: None,
            y: if bench.keep { y } else { Vec::new() },
        });
        match arch {
            Arch::Pi => learner.update(&mut u_ff, &e),
            Arch::Cli => learner.update(&mut r, &e),
        }
    }
    LearnerRun {
        learner: Learner::Ilc,
        arch,
        seeks: out,
        final_params: Vec::new(),
        after: Vec::new(),
        learned: Some((r, u_ff)),
    }
}

/// The sweep value to try next: the untried neighbours of the best measured so far, the
/// shorter first; the best itself once both are known (`measured[j]`: the best settle time
/// measured at value `j`, `None` untried).
fn next_value(measured: &[Option<SettleTime>], best: usize) -> usize {
    for j in [best + 1, best.wrapping_sub(1)] {
        if j < measured.len() && measured[j].is_none() {
            return j;
        }
    }
    best
}

/// The best measured value: the shortest settle time, the longer value on a tie.
fn best_measured(measured: &[Option<SettleTime>]) -> Option<usize> {
    (0..measured.len())
        .filter_map(|j| measured[j].map(|t| (t, j)))
        .min()
        .map(|(_, j)| j)
}

pub(super) fn shaping_run(
    bench: &Bench<'_>,
    arch: Arch,
    seeks: usize,
    value: f64,
    oracle: &[SettleTime],
) -> LearnerRun {
    let study = bench.study;
    let values = study.sweep_values();
    let mut j = values
        .iter()
        .position(|&v| v == value)
        .unwrap_or(values.len().saturating_sub(1));
    let mut measured: Vec<Option<SettleTime>> = vec![None; values.len()];
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let yd = study
            .trajectory(values[j], study.sweep_of())
            .samples(bench.n);
        let (r, u_ff) = bench.inputs_for(study.design(), arch, &yd);
        let (y, y_m) = bench.run(k, &r, &u_ff);
        // The drive sees its measured position; the better of repeated measurements of
        // one value is kept.
        let seen = bench.settle(&y_m);
        measured[j] = Some(measured[j].map_or(seen, |prev| prev.min(seen)));
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k,
            params: vec![values[j]],
            error_norm: 0.0,
            note: None,
            y: if bench.keep { y } else { Vec::new() },
        });
        j = next_value(&measured, best_measured(&measured).unwrap_or(j));
    }
    LearnerRun {
        learner: Learner::Shaping,
        arch,
        seeks: out,
        final_params: vec![values[j]],
        after: Vec::new(),
        learned: None,
    }
}
