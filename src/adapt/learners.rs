//! The three learners' runs: the model learner (estimate, check, design), ILC, and the
//! online search over `td`.

use super::{
    Bench, CONDITION_BOUND, FIT_WINDOW, Judged, Learner, LearnerRun, Ran, SeekOutcome, estimator,
    ilc, params::ParamSet,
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
    oracle: &[Judged],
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
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        let (error_norm, _) = bench.error(&good.1, &y_m, ilc::MAX_WINDOW);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k.at_samples,
            ta_between: between,
            oracle_between: oracle_k.between,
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
    oracle: &[Judged],
) -> LearnerRun {
    let design = bench.study.design();
    let window = learner.window;
    let (mut r, mut u_ff) = bench.inputs(design, arch);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        let (error_norm, e) = bench.error(design, &y_m, window);
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k.at_samples,
            ta_between: between,
            oracle_between: oracle_k.between,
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

/// The candidate to try next on the grid of (profile, sweep value): an untried
/// neighbour of the best measured so far — shorter `td`, longer `td`, the next profile,
/// the previous one — else the best itself (`measured[p][j]`: the best settle time
/// measured, `None` untried).
fn next_candidate(measured: &[Vec<Option<SettleTime>>], best: (usize, usize)) -> (usize, usize) {
    let (p, j) = best;
    let candidates = [
        (p, j + 1),
        (p, j.wrapping_sub(1)),
        (p + 1, j),
        (p.wrapping_sub(1), j),
    ];
    candidates
        .into_iter()
        .find(|&(q, i)| {
            measured
                .get(q)
                .and_then(|row| row.get(i))
                .is_some_and(Option::is_none)
        })
        .unwrap_or(best)
}

/// The best measured candidate: the shortest settle time, then the longer `td`, then the
/// earlier profile.
fn best_measured(measured: &[Vec<Option<SettleTime>>]) -> Option<(usize, usize)> {
    let mut best: Option<(SettleTime, usize, usize)> = None;
    for (p, row) in measured.iter().enumerate() {
        for (j, t) in row.iter().enumerate() {
            if let Some(t) = *t
                && best.is_none_or(|(b, bp, bj)| (t, j, p) < (b, bj, bp))
            {
                best = Some((t, p, j));
            }
        }
    }
    best.map(|(_, p, j)| (p, j))
}

/// Shaping `yd` from repetition: an online search over the design space's profiles (the
/// bench's own first when it is among them) and the sweep's values, driven by the settle
/// times of the measured position, with the nominal design throughout. A seek's `params`
/// are `[td, profile index]`.
pub(super) fn shaping_run(
    bench: &Bench<'_>,
    arch: Arch,
    seeks: usize,
    value: f64,
    oracle: &[Judged],
) -> LearnerRun {
    let study = bench.study;
    let values = study.sweep_values();
    let mut profiles = vec![study.profile()];
    profiles.extend(
        study
            .design_space()
            .profiles
            .iter()
            .filter(|&&p| p != study.profile()),
    );
    let j0 = values
        .iter()
        .position(|&v| v == value)
        .unwrap_or(values.len().saturating_sub(1));
    let mut at = (0, j0);
    let mut measured: Vec<Vec<Option<SettleTime>>> = vec![vec![None; values.len()]; profiles.len()];
    let mut out = Vec::with_capacity(seeks);
    let mut k = 0;
    while k < seeks {
        let (p, j) = at;
        let t = study.trajectory_with(profiles[p], values[j]);
        if !(t.duration.is_finite() && t.length() <= bench.n) {
            // This profile cannot reach this td: known without a seek.
            measured[p][j] = Some(SettleTime::NotSettled);
            let next = next_candidate(&measured, best_measured(&measured).unwrap_or(at));
            if next == at {
                break;
            }
            at = next;
            continue;
        }
        let yd = t.samples(bench.n);
        let (r, u_ff) = bench.inputs_for(study.design(), arch, &yd);
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        // The drive sees its measured position; the better of repeated measurements of
        // one candidate is kept.
        let seen = bench.settle(&y_m);
        measured[p][j] = Some(measured[p][j].map_or(seen, |prev| prev.min(seen)));
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle[k].at_samples,
            ta_between: between,
            oracle_between: oracle[k].between,
            params: vec![values[j], p as f64],
            error_norm: 0.0,
            note: Some(profiles[p].name()),
            y: if bench.keep { y } else { Vec::new() },
        });
        k += 1;
        at = next_candidate(&measured, best_measured(&measured).unwrap_or(at));
    }
    LearnerRun {
        learner: Learner::Shaping,
        arch,
        seeks: out,
        final_params: vec![values[at.1], at.0 as f64],
        after: Vec::new(),
        learned: None,
    }
}
