//! The model learner's guard: whether a new estimate may be designed from (the model
//! class explains the seeks, its inverse is conditioned, and its seek would settle sooner
//! than the design in use), and the slack a tried design's measured seek is allowed
//! before it is rolled back.

use super::{Bench, CONDITION_BOUND, FIT_WINDOW, estimator, params::ParamSet};
use crate::{
    inverse::{Arch, Design},
    seek::SettleTime,
};
use estimator::Record;

/// The peak of a design's unit-step feedforward inputs.
pub(super) fn conditioning(design: &Design, arch: Arch) -> f64 {
    let n = 200;
    let yd = vec![1.0; n];
    let (mut r, mut u_ff) = (vec![0.0; n], vec![0.0; n]);
    design.feedforward(arch, &yd, &mut r, &mut u_ff, &mut Vec::new());
    r.iter().chain(&u_ff).fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The relative RMS misfit below which a fit explains its records whatever the noise:
/// an estimate whose loop reproduces the measured seeks to 1e-4 of their size.
const FIT_FLOOR: f64 = 1e-4;

/// A fit's cost this many times the expected noise floor flags the model class as not
/// explaining the measurements (at the truth the cost is the floor to within a few
/// per cent over a few hundred samples).
const FLOOR_FACTOR: f64 = 3.0;

/// A design's measured settle time may exceed the one it replaces by this many samples
/// (what the noise on one measured seek can explain) before it is rolled back.
pub(super) const MEASURED_SLACK: usize = 1;

/// The design in use: the estimate it came from, the sweep value its seeks run at, and
/// the settle times measured with it (on the measured position: what the drive can see).
pub(super) struct InUse {
    pub(super) theta: Vec<f64>,
    pub(super) design: Design,
    pub(super) value: f64,
    pub(super) measured: Vec<SettleTime>,
}

impl InUse {
    /// Its typical measured settle time: the median of its seeks (the upper one of an
    /// even count), robust to one lucky or unlucky seek; `None` before its first seek.
    pub(super) fn typical(&self) -> Option<SettleTime> {
        let mut m = self.measured.clone();
        m.sort_unstable();
        m.get(m.len() / 2).copied()
    }
}

/// The settle time `design` would give on the plant of estimate `theta` (no noise) for
/// `yd`: how the learner compares designs before it tries one.
fn predicted(
    bench: &Bench<'_>,
    set: &ParamSet,
    theta: &[f64],
    design: &Design,
    arch: Arch,
    yd: &[f64],
) -> SettleTime {
    let Ok(plant) = set.plant(theta) else {
        return SettleTime::NotSettled;
    };
    let comp = bench.comp;
    if crate::study::CaseLoop::new(&plant, comp).map_or(true, |cl| cl.unstable_pole.is_some()) {
        return SettleTime::NotSettled;
    }
    let sim = crate::seek::Loop::new(&plant, comp);
    let (r, u_ff) = bench.inputs_for(design, arch, yd);
    let (mut u, mut y) = (vec![0.0; bench.n], vec![0.0; bench.n]);
    sim.simulate(&r, &u_ff, &mut u, &mut y);
    bench.settle(&y)
}

/// Why the model class does not explain `records` at the fitted `theta`, if it does not:
/// the fit's cost against the noise floor, `σ²` times the records' samples times the
/// energy of the sensitivity `S = 1/(1 + P C)` of the fitted plant (at the truth the
/// residual is `S v`), with [`FIT_FLOOR`] of the records' energy for rounding.
fn out_of_class(
    bench: &Bench<'_>,
    set: &ParamSet,
    records: &[Record],
    theta: &[f64],
) -> Option<String> {
    let comp = bench.comp;
    let cost = estimator::cost(set, comp, records, theta);
    let samples: usize = records.iter().map(|r| r.y_m.len()).sum();
    let energy: f64 = records.iter().flat_map(|r| &r.y_m).map(|v| v * v).sum();
    let s_energy = set.plant(theta).map_or(f64::INFINITY, |p| {
        // S's impulse response: v = δ enters as r − v, and the residual is v − T v.
        let sim = crate::seek::Loop::new(&p, comp);
        let n = FIT_WINDOW;
        let mut r = vec![0.0; n];
        r[0] = -1.0;
        let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
        sim.simulate(&r, &vec![0.0; n], &mut u, &mut y);
        y[0] += 1.0;
        y.iter().map(|v| v * v).sum()
    });
    let floor = bench.sigma * bench.sigma * samples as f64 * s_energy;
    let allowed = FLOOR_FACTOR * floor + FIT_FLOOR * FIT_FLOOR * energy;
    (cost.is_nan() || cost > allowed).then(|| {
        format!(
            "estimate {theta:?} kept out: the model class does not explain the seeks (fit \
             residual {:.2e} against {:.2e} that the noise explains); the last good model is used",
            cost.sqrt(),
            allowed.sqrt()
        )
    })
}

/// The sweep value to run `design` at, chosen on the plant of estimate `theta` (no
/// noise): the one of `values` whose seek settles soonest there with its plant input
/// within the bench's actuator limit (a tie goes to the longer value, the less
/// aggressive), leaving out those `refused` (tried and rolled back); with the settle
/// time it predicts. `None` when the estimate gives no stable loop or no value settles
/// within the limit.
pub(super) fn best_value(
    bench: &Bench<'_>,
    set: &ParamSet,
    theta: &[f64],
    design: &Design,
    arch: Arch,
    values: &[f64],
    refused: impl Fn(f64) -> bool,
) -> Option<(f64, SettleTime)> {
    let plant = set.plant(theta).ok()?;
    let cl = crate::study::CaseLoop::new(&plant, bench.comp).ok()?;
    if cl.unstable_pole.is_some() {
        return None;
    }
    let limit = bench.study.design_space().actuator_limit;
    let study = bench.study;
    let mut best: Option<(f64, SettleTime)> = None;
    for &v in values {
        if refused(v) {
            continue;
        }
        let t = study.trajectory(v, study.sweep_of());
        if !(t.duration.is_finite() && t.length() <= bench.n) {
            continue;
        }
        let (r, u_ff) = bench.inputs_for(design, arch, &t.samples(bench.n));
        let (mut u, mut y) = (vec![0.0; bench.n], vec![0.0; bench.n]);
        cl.sim.simulate(&r, &u_ff, &mut u, &mut y);
        let peak = u.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if limit.is_some_and(|l| peak.is_nan() || peak > l) {
            continue;
        }
        let ta = bench.settle(&y);
        if ta.samples().is_some() && best.is_none_or(|(bv, bt)| ta < bt || (ta == bt && v > bv)) {
            best = Some((v, ta));
        }
    }
    best
}

/// True when `a` is within 1e-3 of each parameter's range of `b`.
pub(super) fn near(set: &ParamSet, a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .zip(&set.params)
        .all(|((x, y), p)| (x - y).abs() <= 1e-3 * (p.hi - p.lo).abs())
}

/// Whether to try a seek designed from the new estimate `theta` (its estimate and
/// design), or why not (a note), at the design in use's sweep value: the guard of
/// [`super::model_learner::model_run`]'s learner.
pub(super) fn consider(
    bench: &Bench<'_>,
    set: &ParamSet,
    arch: Arch,
    records: &[Record],
    theta: &[f64],
    in_use: &InUse,
    bound: f64,
) -> (Option<(Vec<f64>, Design)>, Option<String>) {
    if let Some(why) = out_of_class(bench, set, records, theta) {
        return (None, Some(why));
    }
    let d = match set.plant(theta).and_then(|p| bench.study.design_for(&p)) {
        Ok(d) => d,
        Err(e) => {
            return (
                None,
                Some(format!(
                    "estimate {theta:?} kept out ({e}); the last good model is used"
                )),
            );
        }
    };
    if conditioning(&d, arch) > bound {
        return (
            None,
            Some(format!(
                "estimate {theta:?} kept out: its inverse is worse conditioned than \
                 {CONDITION_BOUND} times the nominal's; the last good model is used"
            )),
        );
    }
    let yd = bench.yd_at(in_use.value);
    let new = predicted(bench, set, theta, &d, arch, &yd);
    let old = predicted(bench, set, theta, &in_use.design, arch, &yd);
    // Only a design that settles sooner replaces the one in use: by the model, and no
    // later than the one in use is measured to do; or, on a tie by the model, when the
    // one in use measures later than the new one would settle by more than the noise
    // explains (a design at the band's edge can settle sooner without noise than it does
    // with it). A tie with nothing measured against it gains nothing.
    let best = in_use.typical().unwrap_or(SettleTime::NotSettled);
    let measured_worse = match (new.samples(), best.samples()) {
        (Some(n), Some(b)) => b > n + MEASURED_SLACK,
        (Some(_), None) => in_use.typical().is_some(),
        _ => false,
    };
    if (new < old && new <= best) || (new <= old && measured_worse) {
        (Some((theta.to_vec(), d)), None)
    } else {
        (
            None,
            Some(format!(
                "estimate {theta:?}: designed from it, the seek would settle no sooner ({} \
                 samples on the estimated plant, against {} there and {} measured (median) \
                 for the design in use, which is kept)",
                show(new),
                show(old),
                show(best)
            )),
        )
    }
}

/// A settle time in samples, as a note prints it.
pub(super) fn show(t: SettleTime) -> String {
    t.samples().map_or("no settle".into(), |k| k.to_string())
}
