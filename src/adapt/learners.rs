//! The learners that do not estimate a model: ILC, and the online search over the
//! design space's profiles and `td` (shaping `yd` from repetition).

use super::{Bench, Judged, Learner, LearnerRun, Ran, SeekOutcome, ilc};
use crate::{inverse::Arch, seek::SettleTime};

pub(super) fn ilc_run(
    bench: &Bench<'_>,
    learner: &ilc::Ilc,
    arch: Arch,
    seeks: usize,
    oracle: &[Judged],
) -> LearnerRun {
    let design = bench.study.design();
    let window = learner.rows;
    let tuning = learner.tuning(bench.sigma, bench.study.band_width());
    let lambda = tuning.lambda;
    let (mut r, mut u_ff) = bench.inputs(design, arch);
    let mut out = Vec::with_capacity(seeks);
    // The input that measured the lowest error norm so far, with that norm and error, and
    // the step's gain.
    let mut best: Option<(f64, Vec<f64>, Vec<f64>)> = None;
    let mut gain = 1.0;
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        let (error_norm, e) = bench.error(design, &y_m, window);
        let learned = match arch {
            Arch::Pi => &mut u_ff,
            Arch::Cli => &mut r,
        };
        let mut note = None;
        let stopped = gain <= 0.5_f64.powi(ILC_ROLLBACKS);
        match &best {
            // Learning stopped: the best input, unchanged, whatever this seek's noise did.
            _ if stopped => {}
            Some((b, f, e_best)) if error_norm > ilc_slack(bench.sigma, window, *b) => {
                // Worse than the best input by more than the noise explains: that input
                // again, stepped from its own error with half the gain; after
                // ILC_ROLLBACKS of them, that input alone (it stops learning).
                gain *= 0.5;
                learned.clone_from(f);
                let then = if gain <= 0.5_f64.powi(ILC_ROLLBACKS) {
                    "which is used from now on (learning stopped)".to_string()
                } else {
                    learner.update(learned, e_best, lambda, gain);
                    format!("which is used again with {gain} of the learning step")
                };
                note = Some(format!(
                    "ILC's input rolled back: its seek's error norm {error_norm:.3e} against \
                     {b:.3e} for the best input so far, {then}"
                ));
            }
            _ => {
                // Within the slack: learn on from this input; it becomes the one to roll
                // back to only when it measured lower (so the reference cannot creep up
                // by a slack a seek).
                if best.as_ref().is_none_or(|(b, _, _)| error_norm < *b) {
                    best = Some((error_norm, learned.clone(), e.clone()));
                }
                learner.update(learned, &e, lambda, gain);
            }
        }
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k.at_samples,
            ta_between: between,
            oracle_between: oracle_k.between,
            params: Vec::new(),
            value: None,
            error_norm,
            note,
            y: if bench.keep { y } else { Vec::new() },
        });
    }
    LearnerRun {
        learner: Learner::Ilc,
        arch,
        seeks: out,
        final_params: Vec::new(),
        kept: Vec::new(),
        after: Vec::new(),
        learned: Some((r, u_ff)),
        ilc: Some(tuning),
    }
}

/// Rollbacks after which ILC stops learning and keeps its best input.
const ILC_ROLLBACKS: i32 = 3;

/// The largest error norm a seek of ILC may measure before its input is rolled back,
/// against `best`, the best measured so far, with measurement noise `σ` over a window of
/// `w` samples: `‖e‖² ≤ ‖e_best‖² + 3 σ (√(2w) σ + 2 ‖e_best‖)`, three standard deviations of
/// the difference the noise alone makes between two seeks' norms (its `w σ²` cancels).
/// Without noise, any increase.
fn ilc_slack(sigma: f64, w: usize, best: f64) -> f64 {
    let allowance = 3.0 * sigma * ((2.0 * w as f64).sqrt() * sigma + 2.0 * best);
    (best * best + allowance).sqrt()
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
            value: None,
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
        kept: Vec::new(),
        after: Vec::new(),
        learned: None,
        ilc: None,
    }
}
