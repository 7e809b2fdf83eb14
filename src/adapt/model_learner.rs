//! The model learner's runs: estimate, check, design (and, as `model-td`, choose the
//! sweep value), guarded so that learning never makes a seek slower than it has to.

use super::{
    Bench, CONDITION_BOUND, FIT_WINDOW, Judged, Learner, LearnerRun, Ran, SeekOutcome, estimator,
    guard::{self, InUse, MEASURED_SLACK, conditioning, consider, near, show},
    params::ParamSet,
};
use crate::{
    inverse::{Arch, Design},
    seek::SettleTime,
};
use estimator::Record;

/// The model learner, guarded so that learning never makes a seek slower than it has
/// to: a new estimate is designed from only when the model class explains the seeks
/// ([`super::guard`]), its inverse is conditioned, and on the estimated plant it settles
/// sooner than the design in use and no later than that design's median measured seek;
/// a design tried whose measured settle time is worse than the one it replaced by more
/// than [`MEASURED_SLACK`] is rolled back and its estimate not tried again. Each refusal
/// is a note on the seek. With `choose` (the `model-td` learner) it also chooses the
/// sweep value its seeks run at, by the same two tests ([`choose_value`]).
pub(super) fn model_run(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[Judged],
    choose: bool,
) -> LearnerRun {
    let comp = bench.comp;
    let mut fit = |records: &[Record], theta: &[f64]| estimator::fit(set, comp, records, theta);
    model_run_with(bench, set, arch, seeks, oracle, choose, &mut fit)
}

/// The estimate after a seek from the records so far and the estimate before it.
type Estimator<'a> = dyn FnMut(&[Record], &[f64]) -> Vec<f64> + 'a;

/// What a seek of the model learner tries, beyond the design in use.
enum Trial {
    /// A design from a new estimate, at the value in use.
    Design(Vec<f64>, Box<Design>),
    /// The design in use at another sweep value.
    Value(f64),
}

/// The sweep value the model learner tries next for the design in use, if any (only
/// with nothing else tried on this seek, so that each measured seek judges one change):
/// the one whose seek settles soonest on the estimated plant within the actuator limit
/// ([`guard::best_value`]), when it settles there sooner than the value in use and no
/// later than the design in use measured (median). Once a value it chose measured
/// slower and was rolled back, the model's choice of value is not taken again for that
/// estimate (`refused`): the measurement says the model is wrong about the value there.
fn choose_value(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    in_use: &InUse,
    refused: &[Vec<f64>],
) -> Option<f64> {
    if refused.iter().any(|t| near(set, t, &in_use.theta)) {
        return None;
    }
    let measured = in_use.typical()?.samples()?;
    let values = bench.study.sweep_values();
    let best = |values: &[f64], skip: f64| {
        guard::best_value(
            bench,
            set,
            &in_use.theta,
            &in_use.design,
            arch,
            values,
            |v| v == skip,
        )
    };
    let (v, ta) = best(values, in_use.value)?;
    let now = best(&[in_use.value], f64::NAN).map_or(SettleTime::NotSettled, |(_, t)| t);
    let k = ta.samples()?;
    (ta < now && k <= measured).then_some(v)
}

/// [`model_run`] with the estimate after each seek from `estimate(records, θ)` (the
/// estimator's fit in a run; a doctored one in the guard's tests).
fn model_run_with(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    seeks: usize,
    oracle: &[Judged],
    choose: bool,
    estimate: &mut Estimator<'_>,
) -> LearnerRun {
    let study = bench.study;
    let bound = CONDITION_BOUND * conditioning(study.design(), arch);
    let mut theta = set.nominal();
    let mut in_use = InUse {
        theta: theta.clone(),
        design: study.design().clone(),
        value: bench.value,
        measured: Vec::new(),
    };
    let mut rejected: Vec<Vec<f64>> = Vec::new();
    let mut refused_values: Vec<Vec<f64>> = Vec::new();
    let mut records = Vec::new();
    let mut after = Vec::with_capacity(seeks);
    let mut out = Vec::with_capacity(seeks);
    for (k, &oracle_k) in oracle.iter().enumerate().take(seeks) {
        let yd_in_use = bench.yd_at(in_use.value);
        let (design_trial, mut note) =
            if near(set, &theta, &in_use.theta) || rejected.iter().any(|t| near(set, t, &theta)) {
                (None, None)
            } else {
                consider(bench, set, arch, &records, &theta, &in_use, bound)
            };
        let trial = match design_trial {
            Some((t, d)) => Some(Trial::Design(t, Box::new(d))),
            None if choose => {
                choose_value(bench, set, arch, &in_use, &refused_values).map(Trial::Value)
            }
            None => None,
        };
        let (used, design, value) = match &trial {
            Some(Trial::Design(t, d)) => (t, &**d, in_use.value),
            Some(Trial::Value(v)) => (&in_use.theta, &in_use.design, *v),
            None => (&in_use.theta, &in_use.design, in_use.value),
        };
        let yd = if value == in_use.value {
            yd_in_use
        } else {
            bench.yd_at(value)
        };
        let (r, u_ff) = bench.inputs_for(design, arch, &yd);
        let Ran { y, y_m, between } = bench.run(k, &r, &u_ff);
        let (error_norm, _) = bench.error_for(design, &yd, &y_m, bench.error_window[arch]);
        let params = used.clone();
        let measured = bench.settle(&y_m);
        if let Some(why) = judge_trial(
            study,
            trial,
            measured,
            &mut in_use,
            &mut rejected,
            &mut refused_values,
        ) {
            note = Some(why);
        }
        out.push(SeekOutcome {
            ta: bench.settle(&y),
            oracle: oracle_k.at_samples,
            ta_between: between,
            oracle_between: oracle_k.between,
            params,
            value: choose.then_some(value),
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
        learner: if choose {
            Learner::ModelTd
        } else {
            Learner::Model
        },
        arch,
        seeks: out,
        final_params: theta,
        kept: in_use.theta,
        after,
        learned: None,
        ilc: None,
    }
}

/// After a seek that measured `measured`: the design in use updated by it (a trial kept,
/// or rolled back and its estimate, or its estimate's choice of value, refused), and the
/// note of a rollback.
fn judge_trial(
    study: &crate::study::Study,
    trial: Option<Trial>,
    measured: SettleTime,
    in_use: &mut InUse,
    rejected: &mut Vec<Vec<f64>>,
    refused_values: &mut Vec<Vec<f64>>,
) -> Option<String> {
    let worse = match (
        measured.samples(),
        in_use.typical().map(SettleTime::samples),
    ) {
        (Some(a), Some(Some(b))) => a > b + MEASURED_SLACK,
        (None, Some(Some(_))) => true,
        _ => false,
    };
    let was = in_use.typical().map_or("-".into(), show);
    match trial {
        Some(Trial::Design(t, _)) if worse => {
            let note = format!(
                "estimate {t:?} rolled back: its seek measured {} samples against {was} \
                 for the design it replaced, which is used again",
                show(measured),
            );
            rejected.push(t);
            Some(note)
        }
        Some(Trial::Design(t, d)) => {
            *in_use = InUse {
                theta: t,
                design: *d,
                value: in_use.value,
                measured: vec![measured],
            };
            None
        }
        Some(Trial::Value(v)) if worse => {
            let of = study.sweep_of().key();
            refused_values.push(in_use.theta.clone());
            Some(format!(
                "{of} {} rolled back: its seek measured {} samples against {was} at {of} {}, \
                 which is used again (no other is chosen for this estimate)",
                crate::error::Short(v),
                show(measured),
                crate::error::Short(in_use.value),
            ))
        }
        Some(Trial::Value(v)) => {
            in_use.value = v;
            in_use.measured = vec![measured];
            None
        }
        None => {
            in_use.measured.push(measured);
            None
        }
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
            let run = model_run_with(
                &bench,
                &ctx.set,
                arch,
                opts.seeks,
                &oracle,
                false,
                &mut doctored,
            );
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
    /// A model run (choosing td with `choose`) whose estimator always answers `theta`,
    /// and the nominal design's seeks on the same noise (here the `oracle`).
    fn answering(
        bench: &Bench<'_>,
        ctx: &Adaptation<'_>,
        arch: Arch,
        seeks: usize,
        choose: bool,
        theta: &[f64],
    ) -> (LearnerRun, Vec<Judged>) {
        let (r, u_ff) = bench.inputs(bench.study.design(), arch);
        let oracle: Vec<Judged> = (0..seeks)
            .map(|k| bench.judged(&bench.run(k, &r, &u_ff)))
            .collect();
        let mut doctored = |_: &[Record], _: &[f64]| theta.to_vec();
        let run = model_run_with(bench, &ctx.set, arch, seeks, &oracle, choose, &mut doctored);
        (run, oracle)
    }

    /// The first seek whose note is a rollback.
    /// The first seek of `run` whose note says it was rolled back, and every seek's note.
    fn first_rollback(run: &LearnerRun) -> Option<(usize, Vec<Option<&str>>)> {
        let notes: Vec<Option<&str>> = run.seeks.iter().map(|s| s.note.as_deref()).collect();
        let k = notes
            .iter()
            .position(|n| n.is_some_and(|n| n.contains("rolled back")))?;
        Some((k, notes))
    }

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
                let bad = vec![truth[0] - 1.0];
                let (run, oracle) = answering(&bench, &ctx, arch, opts.seeks, false, &bad);
                let Some((k, notes)) = first_rollback(&run) else {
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

    /// The options of a `model-td` run: `seeks` seeks at td 2 with noise `noise`.
    fn at_td_2(seeks: usize, noise: f64) -> AdaptOptions {
        AdaptOptions {
            value: 2.0,
            ..options(seeks, noise, vec![Learner::ModelTd])
        }
    }

    /// Peak |u| of the nominal design at `v` on `bench`'s true plant, no noise.
    fn peak_u_at(bench: &Bench<'_>, arch: Arch, v: f64) -> f64 {
        let (r, u_ff) = bench.inputs_for(bench.study.design(), arch, &bench.yd_at(v));
        let (mut u, mut y) = (vec![0.0; bench.n], vec![0.0; bench.n]);
        bench.truth.sim.simulate(&r, &u_ff, &mut u, &mut y);
        u.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
    }

    /// On the nominal drive at td 2 (σ = 0.1 %), `model-td` runs the fixed design's first
    /// seek, then a shorter td its model finds faster within the actuator limit (td 1's
    /// peak |u| of 64.35 is over the limit of 64, so not td 1), and no seek after the
    /// first measures later than the fixed design's by more than one sample.
    #[test]
    fn model_td_runs_the_fixed_seek_first_then_a_shorter_td_within_the_limit() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let opts = at_td_2(6, 0.001);
        let plant = study.design().nominal().clone();
        let res = ctx.run(&plant, None, &opts).unwrap();
        let (bench, _) = ctx.bench(&plant, None, &opts).unwrap();
        let limit = study.design_space().actuator_limit.unwrap();
        for arch in Arch::ALL {
            let run = res
                .runs
                .iter()
                .find(|r| r.arch == arch && r.learner == Learner::ModelTd)
                .unwrap();
            let fixed = &res.fixed[arch];
            assert_eq!(run.seeks[0].value, Some(2.0), "{arch:?}");
            assert_eq!(
                run.seeks[0].ta, fixed[0],
                "{arch:?}: the fixed design's seek"
            );
            let shorter: Vec<f64> = run
                .seeks
                .iter()
                .filter_map(|s| s.value)
                .filter(|&v| v < 2.0)
                .collect();
            assert!(!shorter.is_empty(), "{arch:?}: a shorter td tried");
            for s in &run.seeks {
                let v = s.value.unwrap();
                assert!(
                    peak_u_at(&bench, arch, v) <= limit,
                    "{arch:?}: td {v} within the limit"
                );
            }
            for (k, s) in run.seeks.iter().enumerate().skip(1) {
                let (a, f) = (s.ta.samples().unwrap(), fixed[k].samples().unwrap());
                assert!(
                    a <= f + MEASURED_SLACK,
                    "{arch:?} seek {k}: {a} against {f}"
                );
            }
            let last = run.seeks.last().unwrap();
            assert!(
                last.ta.samples().unwrap() < fixed[opts.seeks - 1].samples().unwrap(),
                "{arch:?}: the chosen td is faster than the fixed design's"
            );
        }
    }

    /// A td the model asks for and the drive measures slower is rolled back: with an
    /// estimator that always answers the nominal (so the only change tried is the td),
    /// on members whose true plant settles later at the model's td than at the run's by
    /// more than the slack, the trial seek says so and every seek after it is back at
    /// the run's td.
    #[test]
    fn a_td_that_measures_slower_is_rolled_back_and_not_tried_again() {
        let study = disk_drive();
        let ctx = Adaptation::new(&study).unwrap();
        let pop = study.population().unwrap();
        let opts = at_td_2(5, 0.0);
        let nominal = ctx.set.nominal();
        let mut rolled = 0;
        for i in 0..200 {
            let m = pop.member(i, study.family(), study.fs());
            let (bench, _) = ctx.bench(&m.plant.unwrap(), None, &opts).unwrap();
            for arch in Arch::ALL {
                let (run, oracle) = answering(&bench, &ctx, arch, opts.seeks, true, &nominal);
                let Some((k, notes)) = first_rollback(&run) else {
                    continue;
                };
                rolled += 1;
                let at = format!("member {i} {arch:?}: {notes:?}");
                let tried = run.seeks[k].value.unwrap();
                assert!(tried != 2.0, "{at}");
                let fixed = oracle[k].at_samples.samples().unwrap();
                assert!(
                    run.seeks[k]
                        .ta
                        .samples()
                        .is_none_or(|a| a > fixed + MEASURED_SLACK),
                    "{at}: the trial measured slower"
                );
                for (j, s) in run.seeks.iter().enumerate().skip(k + 1) {
                    assert_eq!(s.value, Some(2.0), "{at}: back at the run's td");
                    assert_eq!(s.ta, oracle[j].at_samples, "{at}: the fixed design's seek");
                }
            }
        }
        assert!(rolled > 0, "a td rolled back among the first 200 members");
    }
}
