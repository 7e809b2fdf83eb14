//! The three learners' runs: the model learner (estimate, check, design), ILC, and the
//! online search over `td`.

use super::{
    Bench, CONDITION_BOUND, FIT_WINDOW, Judged, Learner, LearnerRun, Ran, SeekOutcome, estimator,
    guard::{InUse, MEASURED_SLACK, conditioning, consider, near, show},
    ilc,
    params::ParamSet,
};
use crate::{inverse::Arch, seek::SettleTime};
use estimator::Record;

/// The model learner, guarded so that learning never makes a seek slower than it has
/// to: a new estimate is designed from only when the model class explains the seeks
/// ([`super::guard`]), its inverse is conditioned, and on the estimated plant it settles
/// sooner than the design in use  and no later than that design's median
/// measured seek ; a design tried whose measured settle time is worse than the one
/// it replaced by more than [`MEASURED_SLACK`] is rolled back and its estimate not tried
/// again. Each refusal is a note on the seek.
pub(super) fn model_run(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[Judged],
) -> LearnerRun {
    let comp = bench.comp;
    let mut fit = |records: &[Record], theta: &[f64]| estimator::fit(set, comp, records, theta);
    model_run_with(bench, set, arch, seeks, oracle, &mut fit)
}

/// The estimate after a seek from the records so far and the estimate before it.
type Estimator<'a> = dyn FnMut(&[Record], &[f64]) -> Vec<f64> + 'a;

/// [`model_run`] with the estimate after each seek from `estimate(records, θ)` (the
/// estimator's fit in a run; a doctored one in the guard's tests).
fn model_run_with(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[Judged],
    estimate: &mut Estimator<'_>,
) -> LearnerRun {
    let study = bench.study;
    let bound = CONDITION_BOUND * conditioning(study.design(), arch);
    let mut theta = set.nominal();
    let mut in_use = InUse {
        theta: theta.clone(),
        design: study.design().clone(),
        measured: Vec::new(),
    };
    let mut rejected: Vec<Vec<f64>> = Vec::new();
    let mut records = Vec::new();
    let mut after = Vec::with_capacity(seeks);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let (trial, mut note) =
            if near(set, &theta, &in_use.theta) || rejected.iter().any(|t| near(set, t, &theta)) {
                (None, None)
            } else {
                consider(bench, set, arch, &records, &theta, &in_use, bound)
            };
        let (used, design) = trial
            .as_ref()
            .map_or((&in_use.theta, &in_use.design), |(t, d)| (t, d));
        let (r, u_ff) = bench.inputs(design, arch);
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        let (error_norm, _) = bench.error(design, &y_m, bench.error_window[arch]);
        let params = used.clone();
        let measured = bench.settle(&y_m);
        match trial {
            Some((t, d)) => {
                let worse = match (
                    measured.samples(),
                    in_use.typical().map(SettleTime::samples),
                ) {
                    (Some(a), Some(Some(b))) => a > b + MEASURED_SLACK,
                    (None, Some(Some(_))) => true,
                    _ => false,
                };
                if worse {
                    note = Some(format!(
                        "estimate {t:?} rolled back: its seek measured {} samples against {} \
                         for the design it replaced, which is used again",
                        show(measured),
                        in_use.typical().map_or("-".into(), show)
                    ));
                    rejected.push(t);
                } else {
                    in_use = InUse {
                        theta: t,
                        design: d,
                        measured: vec![measured],
                    };
                }
            }
            None => {
                in_use.measured.push(measured);
            }
        }
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k.at_samples,
            ta_between: between,
            oracle_between: oracle_k.between,
            params,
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
        theta = estimate(&records, &theta);
        after.push(theta.clone());
    }
    LearnerRun {
        learner: Learner::Model,
        arch,
        seeks: out,
        final_params: theta,
        kept: in_use.theta,
        after,
        learned: None,
        ilc: None,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        adapt::{
            AdaptOptions, Adaptation,
            testing::{disk_drive, options},
        },
        inverse::Design,
    };

    /// The settle time of `design` on the bench's true plant, without noise.
    fn on_truth(bench: &Bench<'_>, design: &Design, arch: Arch) -> SettleTime {
        let (r, u_ff) = bench.inputs(design, arch);
        bench.settle(&bench.run(0, &r, &u_ff).y)
    }

    /// The guard against a doctored estimator that always answers the true plant: on a
    /// member whose own design is slower than the nominal's (the model class holds the
    /// truth, so the fit is perfect and only the guard's comparison can refuse it), the
    /// learner keeps the nominal design on every seek and says why; on a member whose own
    /// design is faster, it takes it from the second seek and matches the oracle.
    #[test]
    fn guard_refuses_an_estimate_that_slows_the_seek_and_keeps_one_that_helps() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let pop = study.population().unwrap();
        let opts = AdaptOptions {
            keep_signals: true,
            ..options(4, 0.0, vec![Learner::Model])
        };
        let arch = Arch::Pi;
        let (mut slower, mut faster) = (false, false);
        for i in 0..400 {
            if slower && faster {
                break;
            }
            let m = pop.member(i, study.family(), study.fs());
            let truth = ctx.values_of(&m.params).unwrap();
            let plant = m.plant.unwrap();
            let (bench, _) = ctx.bench(&plant, None, &opts).unwrap();
            let own = study.design_for(&plant).unwrap();
            let fixed = on_truth(&bench, study.design(), arch).samples().unwrap();
            let best = on_truth(&bench, &own, arch).samples().unwrap();
            let helps = best + 2 <= fixed;
            let hurts = best >= fixed + 2;
            let wanted = (helps && !faster) || (hurts && !slower);
            if !wanted {
                continue;
            }
            let (or, ou) = bench.inputs(&own, arch);
            let oracle: Vec<Judged> = (0..opts.seeks)
                .map(|k| bench.judged(&bench.run(k, &or, &ou)))
                .collect();
            let mut doctored = |_: &[Record], _: &[f64]| truth.clone();
            let run = model_run_with(&bench, &ctx.set, arch, opts.seeks, &oracle, &mut doctored);
            let ta: Vec<usize> = run.seeks.iter().map(|s| s.ta.samples().unwrap()).collect();
            assert_eq!(
                ta[0], fixed,
                "member {i}: the first seek is the nominal design's"
            );
            if hurts {
                slower = true;
                for s in &run.seeks {
                    assert_eq!(s.params, ctx.set.nominal(), "member {i}");
                    assert_eq!(s.ta.samples(), Some(fixed), "member {i}");
                }
                assert!(
                    run.seeks[1..]
                        .iter()
                        .all(|s| s.note.as_deref().is_some_and(|n| n.contains("no sooner"))),
                    "member {i}: every refusal is a note: {:?}",
                    run.seeks.iter().map(|s| &s.note).collect::<Vec<_>>()
                );
                assert_eq!(run.kept, ctx.set.nominal());
            } else {
                faster = true;
                for (k, s) in run.seeks.iter().enumerate().skip(1) {
                    assert_eq!(s.params, truth, "member {i} seek {k}");
                    assert_eq!(s.ta.samples(), Some(best), "member {i} seek {k}");
                    assert_eq!(s.ta, s.oracle, "member {i} seek {k}");
                    assert!(s.note.is_none(), "member {i} seek {k}: {:?}", s.note);
                }
                assert_eq!(run.kept, truth);
            }
        }
        assert!(
            slower && faster,
            "members of both kinds among the first 400"
        );
    }

    /// The guard's last line, the rollback: a doctored estimator answers, after every
    /// seek, a plant 1 Hz off the truth, close enough that the model class explains the
    /// seeks and that on its own plant its design settles sooner, so the learner tries
    /// it. Where that seek measures (on the noisy position, all the drive can see) later
    /// than the design it replaced by more than [`MEASURED_SLACK`], the trial is rolled
    /// back with a note, the design in use before it is used again, and the estimate is
    /// not tried again.
    #[test]
    fn a_tried_design_that_measures_slower_is_rolled_back_and_not_tried_again() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let pop = study.population().unwrap();
        let opts = options(4, 0.001, vec![Learner::Model]);
        let nominal = ctx.set.nominal();
        let mut rolled = 0;
        for i in 0..40 {
            let m = pop.member(i, study.family(), study.fs());
            let truth = ctx.values_of(&m.params).unwrap();
            let (bench, _) = ctx.bench(&m.plant.unwrap(), None, &opts).unwrap();
            for arch in Arch::ALL {
                let (r, u_ff) = bench.inputs(study.design(), arch);
                let oracle: Vec<Judged> = (0..opts.seeks)
                    .map(|k| bench.judged(&bench.run(k, &r, &u_ff)))
                    .collect();
                let bad = vec![truth[0] - 1.0];
                let mut doctored = |_: &[Record], _: &[f64]| bad.clone();
                let run =
                    model_run_with(&bench, &ctx.set, arch, opts.seeks, &oracle, &mut doctored);
                let notes: Vec<Option<&str>> =
                    run.seeks.iter().map(|s| s.note.as_deref()).collect();
                let Some(k) = notes
                    .iter()
                    .position(|n| n.is_some_and(|n| n.contains("rolled back")))
                else {
                    continue;
                };
                rolled += 1;
                let at = format!("member {i} {arch:?}: {notes:?}");
                // The trial is the seek after the first, designed from the estimate.
                assert_eq!(k, 1, "{at}");
                assert_eq!(run.seeks[k].params, bad, "{at}");
                let note = notes[k].unwrap();
                let measured = |word: &str| -> usize {
                    let before = &note[..note.find(word).unwrap()];
                    before.split_whitespace().last().unwrap().parse().unwrap()
                };
                assert!(
                    measured(" samples against") > measured(" for the design") + MEASURED_SLACK,
                    "{at}"
                );
                // Then the design in use before it, and the estimate never again.
                // (`oracle` here is the nominal design's seek on each seek's noise.)
                for (j, s) in run.seeks.iter().enumerate().skip(k + 1) {
                    assert_eq!(s.params, nominal, "{at}");
                    assert!(s.note.is_none(), "{at}");
                    assert_eq!(
                        s.ta, oracle[j].at_samples,
                        "{at}: the nominal design's seek"
                    );
                }
                assert_eq!(run.seeks[0].ta, oracle[0].at_samples, "{at}");
                assert_eq!(run.kept, nominal, "{at}");
            }
        }
        assert!(rolled > 0, "a rollback among the first 40 members");
    }
}
