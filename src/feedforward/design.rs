//! Final-state inputs as points of the robust design ([`crate::robust`]): every method at
//! every `N` on the design's members, through the bench's loop (`u_ff` the input, `r` the
//! nominal's response to it), each member's settle time on the design's grid and its
//! peaks — by direct simulation over the loop's own horizon, so every figure is final.

use rayon::prelude::*;

use super::{FeedforwardRun, FscMethod, Judged, loop_decay, loop_input, result::verdict};
use crate::{
    error::{Error, Result},
    population::Progress,
    seek::Loop,
    study::design_space::NOT_SETTLED,
};

/// One final-state design point over the design's members.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FscColumn {
    /// The method.
    pub(crate) method: FscMethod,
    /// Its steps.
    pub(crate) steps: usize,
    /// Each member's settle time in grid points ([`NOT_SETTLED`] for never, and for a
    /// member without a stable loop).
    pub(crate) ta: Vec<u32>,
    /// Each member's peak `|u|` (NaN without a stable loop).
    pub(crate) peak_u: Vec<f64>,
    /// Each member's peak `|Δu|`, the step from rest included (NaN without a stable loop).
    pub(crate) peak_du: Vec<f64>,
}

/// The final-state points of a design.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct FscPoints {
    /// Every method at every `N` it could design.
    pub(crate) columns: Vec<FscColumn>,
    /// Method and `N` pairs it could not design, with why (an `N` below the model's
    /// shortest, too few steps for the actuator limit).
    pub(crate) skipped: Vec<(FscMethod, usize, String)>,
}

impl FeedforwardRun<'_> {
    /// The model's shortest `N`: the full-order model's and the nominal's, the longer.
    pub(crate) fn shortest_steps(&self) -> Result<usize> {
        let (fs, d) = (self.study.fs(), self.study.distance());
        let full = super::RestToRest::new(&self.design_family().realization(fs)?, d)?;
        let nominal = super::RestToRest::new(&self.study.family().realization(fs)?, d)?;
        Ok(full.shortest().max(nominal.shortest()))
    }

    /// Design member `i` (population member `i`, or case `i`), ready to judge.
    fn design_member(&self, i: usize) -> Result<Judged> {
        let study = self.study;
        if let Some(pop) = study.population() {
            let fam = pop.member_family(i, study.family(), study.fs())?;
            return self.ready(format!("member #{i}"), &fam, 0.0);
        }
        let case = study.cases().get(i).ok_or_else(|| Error::Invalid {
            what: format!("case {i}"),
            why: "the bench has no such case".into(),
        })?;
        let fam = case.family.as_ref().ok_or_else(|| Error::Invalid {
            what: format!("case {:?}", case.name),
            why: "is known by its samples only: a final-state input needs a model to steer \
                  and a state to judge"
                .into(),
        })?;
        self.ready(case.name.clone(), fam, 0.0)
    }

    /// Every method of `methods` at every `N` of `steps` on the design members whose
    /// `stable[i]` is true (the others never settle), through the loop; `None` when
    /// `progress` was cancelled. Each member counts one tick of `progress`.
    ///
    /// Errors: a member without a model to judge, a model without a rest state, a run
    /// without a loop.
    pub(crate) fn design_points(
        &self,
        stable: &[bool],
        methods: &[FscMethod],
        steps: &[usize],
        progress: &Progress,
    ) -> Result<Option<FscPoints>> {
        let comp = self.comp.ok_or_else(|| Error::NoLoop {
            what: "judging final-state inputs in the design".into(),
        })?;
        // The stable members are the setup's (`fsc-robust` weighs them); `slot[i]` is
        // design member i's place there.
        let mut judged = Vec::new();
        let mut slot = Vec::with_capacity(stable.len());
        for (i, &ok) in stable.iter().enumerate() {
            slot.push(ok.then_some(judged.len()));
            if ok {
                judged.push(self.design_member(i)?);
            }
        }
        let setup = self.setup_with(judged)?;
        let mut out = FscPoints::default();
        let mut inputs = Vec::new();
        for &n in steps {
            for &method in methods {
                match self.input(&setup, method, n) {
                    Ok(u) => inputs.push((method, n, u)),
                    Err(e) => out.skipped.push((method, n, e.to_string())),
                }
            }
        }
        let references = self.references(&setup, &inputs);
        let per = self.options.intersample;
        let (distance, band) = (self.study.distance(), self.study.band_width());
        let grid_points = |seek: Option<f64>| {
            seek.map(|s| (s * per as f64).round())
                .filter(|g| g.is_finite() && *g >= 0.0 && *g < f64::from(NOT_SETTLED))
                .map_or(NOT_SETTLED, |g| g as u32)
        };
        // Each member's loop once, every input through it; the members on all cores.
        let judged: Option<Vec<Vec<(u32, f64, f64)>>> = slot
            .par_iter()
            .map(|&k| {
                if !progress.may_start() {
                    return None;
                }
                let row = match k.map(|k| &setup.members[k]) {
                    None => vec![(NOT_SETTLED, f64::NAN, f64::NAN); inputs.len()],
                    Some(m) => {
                        let sim = Loop::new(&m.plant, comp);
                        let decay = loop_decay(&m.plant, comp);
                        inputs
                            .iter()
                            .zip(&references)
                            .map(|((_, _, u), shared)| {
                                let len = Self::loop_len(m, u, decay);
                                let own;
                                let r = if len <= shared.len() {
                                    &shared[..len]
                                } else {
                                    own = self.reference(&setup.full, u, len);
                                    &own[..]
                                };
                                let plant_input = loop_input(&sim, r, &setup.full, u);
                                let y = m.grid.output(&plant_input);
                                let v = verdict(&y, &plant_input, per, distance, band);
                                (grid_points(v.seek), v.peak_u, v.peak_du)
                            })
                            .collect()
                    }
                };
                progress.tick().then_some(row)
            })
            .collect();
        let Some(judged) = judged else {
            return Ok(None);
        };
        out.columns = inputs
            .iter()
            .enumerate()
            .map(|(j, &(method, steps, _))| FscColumn {
                method,
                steps,
                ta: judged.iter().map(|row| row[j].0).collect(),
                peak_u: judged.iter().map(|row| row[j].1).collect(),
                peak_du: judged.iter().map(|row| row[j].2).collect(),
            })
            .collect();
        Ok(Some(out))
    }

    /// Each input's `r`, the nominal's response to it held, over twice the nominal
    /// loop's decay past the input and the longest lag. `r` is the same for every member
    /// but for its length, and a causal filter's response over a shorter run is the
    /// prefix of the longer one, bit for bit: a member takes its prefix, and only one
    /// whose loop decays slower than that filters its own.
    fn references(
        &self,
        setup: &super::Setup,
        inputs: &[(FscMethod, usize, Vec<f64>)],
    ) -> Vec<Vec<f64>> {
        let nominal_decay = super::decay_samples(
            self.study
                .design()
                .nominal_loop_poles()
                .iter()
                .map(|p| p.norm())
                .fold(0.0, f64::max),
        );
        let lag = setup
            .members
            .iter()
            .map(|m| m.sampled.lag())
            .max()
            .unwrap_or(0);
        inputs
            .iter()
            .map(|(_, _, u)| {
                let len = (u.len() + lag)
                    .saturating_add(nominal_decay.saturating_mul(2))
                    .min(super::HORIZON_CAP);
                self.reference(&setup.full, u, len)
            })
            .collect()
    }

    /// Estimated work of [`FeedforwardRun::design_points`] over `members` members, in
    /// multiply-adds: per member and input, the loop's simulation and the judge's grid
    /// over the seek's horizon, as [`FeedforwardRun::work`] counts them, plus
    /// `fsc-robust`'s normal equations.
    pub(crate) fn design_work(
        &self,
        members: usize,
        methods: &[FscMethod],
        steps: &[usize],
    ) -> f64 {
        let fs = self.study.fs();
        let order = self
            .design_family()
            .realization(fs)
            .map_or(1.0, |s| s.order() as f64);
        let rho = self
            .study
            .design()
            .nominal_loop_poles()
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        let decay = super::decay_samples(rho) as f64;
        let m = self.options.intersample as f64;
        let window = 0.01 * fs * m;
        let per_member: f64 = steps
            .iter()
            .map(|&n| {
                let horizon = (n as f64 + decay).min(super::HORIZON_CAP as f64);
                let judge = methods.len() as f64 * horizon * (m * order + order * order);
                let normal = if methods.contains(&FscMethod::Robust) {
                    window * (n * n) as f64
                } else {
                    0.0
                };
                judge + normal
            })
            .sum();
        members as f64 * per_member
    }
}
