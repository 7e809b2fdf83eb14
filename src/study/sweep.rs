//! `ta(td)` sweeps (the paper's Figs. 6, 8, 11) and the minimum achievable settle time.
//!
//! One simulated step response per case and architecture serves the whole sweep
//! ([`super::convolution`]); a seek the shortcut cannot place to the sample is simulated
//! directly. A test checks every preset, case, architecture and td against direct
//! simulation.

use super::{
    CaseLoop, Study, SweepOf,
    convolution::{
        StepInputs, StepResponse, Taps, measured_rounding, settle_and_edge_by_convolution,
        suffix_envelope_into, usable,
    },
};
use crate::{
    error::Result,
    inverse::{Arch, PerArch},
    seek::{Horizon, SettleTime, modal_tail::Output},
};

pub use crate::seek::closed_loop::STATE_UPDATE_WORK;

/// The minimum achievable settle time of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Settle time in samples.
    pub samples: usize,
    /// Every sweep value that reaches it, the longest (least aggressive) first.
    pub at: Vec<f64>,
    /// True when the shortest sweep value reaches it: the grid ends there, and a shorter
    /// value might do better.
    pub at_sweep_limit: bool,
}

/// One architecture's sweep on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchSweep {
    /// `ta` per sweep value.
    pub ta: Vec<SettleTime>,
    /// Per sweep value, true when its `ta` is decided at the band edge (a band 1e-9
    /// narrower settles later): a knife-edge result.
    pub band_edge: Vec<bool>,
    /// The minimum, if anything settled.
    pub minimum: Option<Minimum>,
}

/// One case's sweep, both architectures.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSweep {
    /// Case name.
    pub case: String,
    /// The horizon used.
    pub horizon: Horizon,
    /// True when the case's closed loop is unstable (then nothing settles).
    pub unstable: bool,
    /// Per architecture.
    pub arch: PerArch<ArchSweep>,
}

/// A whole study's sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// Sweep values, normalized units.
    pub values: Vec<f64>,
    /// What they mean.
    pub of: SweepOf,
    /// Per case.
    pub cases: Vec<CaseSweep>,
}

impl Study {
    /// Sweep every case with both architectures.
    pub fn sweep(&self) -> Result<SweepResult> {
        let trajectories = self.trajectories();
        let longest = super::longest(&trajectories);
        let loops = (0..self.cases().len())
            .map(|i| self.case_loop(i))
            .collect::<Result<Vec<_>>>()?;
        let horizons: Vec<Horizon> = loops.iter().map(|cl| self.horizon(cl, longest)).collect();
        let inputs = self.step_inputs(horizons.iter().map(|h| h.samples).max().unwrap_or(0));
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let mut ws = Workspace::default();
        let mut cases = Vec::with_capacity(self.cases().len());
        for ((case, cl), horizon) in self.cases().iter().zip(&loops).zip(horizons) {
            let ta = if cl.is_stable() {
                self.sweep_both_edges_with(cl, &taps, &horizon, &inputs, &mut ws)
            } else {
                PerArch::from_fn(|_| vec![(SettleTime::NotSettled, false); trajectories.len()])
            };
            cases.push(CaseSweep {
                case: case.name.clone(),
                horizon,
                unstable: !cl.is_stable(),
                arch: ta.map(|v| {
                    let (ta, band_edge): (Vec<SettleTime>, Vec<bool>) = v.into_iter().unzip();
                    ArchSweep {
                        minimum: minimum(self.sweep_values(), &ta),
                        ta,
                        band_edge,
                    }
                }),
            });
        }
        Ok(SweepResult {
            values: self.sweep_values().to_vec(),
            of: self.sweep_of(),
            cases,
        })
    }

    /// The settle time of every trajectory from one step response: by the shortcut with
    /// the a-priori rounding estimate, then with the measured one, then directly.
    #[allow(clippy::too_many_arguments)]
    fn settle_all(
        &self,
        cl: &CaseLoop,
        step: &StepResponse<'_>,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        envelope: &mut Vec<f64>,
        probe: &mut [Vec<f64>; 4],
        work: &mut u64,
    ) -> Vec<(SettleTime, bool)> {
        let a = step.arch;
        let states = loop_states(cl);
        let n = step.s.len() as u64 * states;
        let filters = self.design().feedforward_poles(a).len() as u64 * STATE_UPDATE_WORK;
        let seek = horizon.samples as u64 * (states + filters);
        suffix_envelope_into(step.s, envelope);
        if step.beyond > 0.0 {
            for e in envelope.iter_mut() {
                *e = e.max(step.beyond);
            }
        }
        let mut rounding = inputs.rounding(a, step.u);
        let mut measured = false;
        let mut measure = |rounding: &mut f64, work: &mut u64| {
            *work += n;
            *rounding = rounding.min(measured_rounding(cl, inputs, a, step.s, probe));
        };
        let band = self.band();
        if !usable(rounding, taps, band) {
            measure(&mut rounding, work);
            measured = true;
        }
        let scans = std::cell::Cell::new(0u64);
        let fast = |t: &Taps, r: f64| {
            let mut w = 0;
            let settle =
                settle_and_edge_by_convolution(step.s, envelope, r, t, band, horizon, &mut w);
            scans.set(scans.get() + w);
            settle
        };
        // The cap cut the horizon short: each settle index needs the tail bound.
        let bound = horizon.capped.then(|| self.tail_bound(cl, a));
        let half_width = band * self.distance().abs();
        let out = taps
            .iter()
            .map(|t| {
                let (settle, edge) = fast(t, rounding)
                    .or_else(|| {
                        if measured {
                            return None;
                        }
                        measure(&mut rounding, work);
                        measured = true;
                        fast(t, rounding)
                    })
                    .unwrap_or_else(|| {
                        *work += seek;
                        self.settle_directly(cl, step.arch, t, horizon)
                    });
                let settle = match &bound {
                    Some(b) => {
                        match super::confirmed(settle, horizon, b, &t.trajectory, half_width) {
                            s if s.unconfirmed().is_some() => {
                                *work += seek * super::HORIZON_EXTENSION as u64;
                                self.settle_extended(cl, a, &t.trajectory, horizon, b)
                            }
                            s => s,
                        }
                    }
                    None => settle,
                };
                (settle, edge && settle.is_settled())
            })
            .collect();
        *work += scans.get();
        out
    }

    /// The work of one seek of `arch` on `cl` simulated directly over the study's horizon
    /// (the unit of `--loops`' budget): horizon samples × the loop's and the
    /// feedforward filter's states × [`STATE_UPDATE_WORK`].
    pub fn seek_work(&self, cl: &CaseLoop, arch: Arch) -> f64 {
        let horizon = self.horizon(cl, self.longest_trajectory());
        let filters = self.design().feedforward_poles(arch).len() as u64 * STATE_UPDATE_WORK;
        (horizon.samples as u64 * (loop_states(cl) + filters)) as f64
    }

    /// The settle time of one seek by direct simulation (the fallback of the shortcut).
    fn settle_directly(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        taps: &Taps,
        horizon: &Horizon,
    ) -> (SettleTime, bool) {
        let s = crate::seek::run(
            self.design(),
            &cl.sim,
            arch,
            &taps.trajectory,
            self.band(),
            horizon,
        );
        let edge = s.settle.is_settled()
            && crate::seek::decided_at_band_edge(&s.signals.y, self.distance(), self.band());
        (s.settle, edge)
    }

    /// Settle times of PI and CLI on a (stable) case loop for each trajectory (its
    /// [`Taps`]), from the unit-step feedforward inputs computed once (they are the same
    /// for every true plant) and reusable buffers; the two step responses are simulated
    /// side by side.
    pub fn sweep_both_with(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> PerArch<Vec<SettleTime>> {
        self.sweep_both_edges_with(cl, taps, horizon, inputs, ws)
            .map(|v| v.into_iter().map(|(s, _)| s).collect())
    }

    /// [`Study::sweep_both_with`], each settle time with its band-edge flag
    /// ([`crate::seek::decided_at_band_edge`]), found in the same scans.
    ///
    /// The step responses are simulated only as far as the settle times need: past the
    /// point where the modal sums of both ([`crate::seek::ModalTail`]) prove every later
    /// sample of every trajectory inside the band ([`Study::short_horizon`]). The settle
    /// times and flags are those of the rule's whole horizon (the same samples, scanned
    /// the same way, and none past the short horizon can leave the band); a seek that
    /// does not settle within it, or a loop whose modal sums cannot be trusted, is swept
    /// over the rule's horizon.
    pub fn sweep_both_edges_with(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> PerArch<Vec<(SettleTime, bool)>> {
        let full = horizon.samples.min(inputs.len());
        ws.short = None;
        if let Some(short) = self.short_horizon(cl, taps, horizon, full) {
            Self::step_responses(cl, inputs, short.samples, ws);
            if short.agrees(&ws.step) {
                let out = self.settle_both(cl, taps, horizon, inputs, ws, short.beyond);
                if out.values().all(|v| v.iter().all(|(s, _)| s.is_settled())) {
                    ws.short = Some(short.samples);
                    return out;
                }
            }
        }
        self.sweep_both_edges_full_with(cl, taps, horizon, inputs, ws)
    }

    /// [`Study::sweep_both_edges_with`] over the rule's whole horizon (no short horizon):
    /// what the short horizon must reproduce.
    pub fn sweep_both_edges_full_with(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
    ) -> PerArch<Vec<(SettleTime, bool)>> {
        let full = horizon.samples.min(inputs.len());
        ws.short = None;
        Self::step_responses(cl, inputs, full, ws);
        self.settle_both(cl, taps, horizon, inputs, ws, PerArch::new(0.0, 0.0))
    }

    /// The shortest horizon that the modal sums of both step responses prove long
    /// enough for every trajectory of `taps`: past it `Σ|Δyd| · |S − 1|` stays below a
    /// quarter of the band, and so does it over the last trajectory's length before it
    /// (so that the scan's own bound closes inside the horizon). `None` where the cap
    /// binds, a modal sum cannot be trusted, or the rule's horizon is no longer.
    pub fn short_horizon(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        full: usize,
    ) -> Option<ShortHorizon> {
        if horizon.capped {
            return None;
        }
        let longest = taps.iter().map(Taps::last_index).max()?;
        let level = self.short_level(taps)?;
        let pi = self.modal_tail(cl, Arch::Pi, Output::Y)?;
        let cli = self.modal_tail(cl, Arch::Cli, Output::Y)?;
        let tails = PerArch::new(pi, cli);
        let mut decayed = 0;
        for t in tails.values() {
            decayed = decayed.max(t.first_below(level, 0, full)?);
        }
        let samples = decayed + longest + 1;
        if samples >= full {
            return None;
        }
        Some(ShortHorizon {
            samples,
            beyond: tails.as_ref().map(|t| t.bound(samples)),
            level,
            tails,
        })
    }

    /// Both unit-step responses over `n` samples into `ws`.
    fn step_responses(cl: &CaseLoop, inputs: &StepInputs, n: usize, ws: &mut Workspace) {
        ws.work += 2 * n as u64 * loop_states(cl);
        for v in ws.step.values_mut().chain(ws.u.values_mut()) {
            v.resize(n, 0.0);
        }
        let (r, u_ff) = (&inputs.r, &inputs.u_ff);
        let (step, u) = (&mut ws.step, &mut ws.u);
        cl.sim.simulate_pair(
            (&r.pi[..n], &u_ff.pi[..n]),
            (&r.cli[..n], &u_ff.cli[..n]),
            &mut u.pi,
            &mut u.cli,
            &mut step.pi,
            &mut step.cli,
        );
    }

    /// Every trajectory's settle time from the step responses in `ws`, each known past
    /// its samples to stay within `beyond` of 1.
    fn settle_both(
        &self,
        cl: &CaseLoop,
        taps: &[Taps],
        horizon: &Horizon,
        inputs: &StepInputs,
        ws: &mut Workspace,
        beyond: PerArch<f64>,
    ) -> PerArch<Vec<(SettleTime, bool)>> {
        PerArch::from_fn(|arch| {
            let step = StepResponse {
                arch,
                s: &ws.step[arch],
                u: &ws.u[arch],
                beyond: beyond[arch],
            };
            self.settle_all(
                cl,
                &step,
                taps,
                horizon,
                inputs,
                &mut ws.envelope,
                &mut ws.probe,
                &mut ws.work,
            )
        })
    }

    /// The feedforward inputs `(r, u_ff)` of a unit-step `yd` for both architectures,
    /// `n` samples.
    pub fn step_inputs(&self, n: usize) -> StepInputs {
        let yd = vec![1.0; n];
        let mut scratch = Vec::new();
        let signals = PerArch::from_fn(|arch| {
            let (mut r, mut u_ff) = (vec![0.0; n], vec![0.0; n]);
            self.design()
                .feedforward(arch, &yd, &mut r, &mut u_ff, &mut scratch);
            (r, u_ff)
        });
        StepInputs::new(signals.as_ref().map(|s| s.0.clone()), signals.map(|s| s.1))
    }
}

impl Study {
    /// The level a step response's tail must stay below past a short horizon for every
    /// trajectory of `taps`: `Σ|Δyd| · |S − 1|` is then below [`SHORT_LEVEL`] of the
    /// band; `None` when no finite level serves (a trajectory that does not move).
    pub(super) fn short_level(&self, taps: &[Taps]) -> Option<f64> {
        let band = self.band();
        let ratio = taps
            .iter()
            .map(|t| t.variation / (band * t.target().abs()))
            .fold(0.0_f64, f64::max);
        (ratio.is_finite() && ratio > 0.0).then(|| SHORT_LEVEL / ratio)
    }
}

/// `Σ|Δyd| · |S − 1|` past a short horizon stays below this fraction of the band.
const SHORT_LEVEL: f64 = 0.25;

/// How far the modal sum and the simulated step response may differ at the short
/// horizon's last sample, per unit of the level it proves (a check that the modal sum
/// describes the loop simulated: rounding is far below it, a wrong model far above).
pub(super) const AGREEMENT: f64 = 1e-2;

/// A horizon shorter than the rule's, proven long enough by the step responses' modal
/// sums ([`Study::short_horizon`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ShortHorizon {
    /// Samples to simulate.
    pub samples: usize,
    /// Per architecture, the bound on `|S(m) − 1|` for every `m ≥ samples`.
    pub beyond: PerArch<f64>,
    /// The level `|S − 1|` is proven below (per unit of the move).
    level: f64,
    tails: PerArch<crate::seek::ModalTail>,
}

impl ShortHorizon {
    /// True when the simulated step responses end where the modal sums say.
    fn agrees(&self, step: &PerArch<Vec<f64>>) -> bool {
        Arch::ALL.into_iter().all(|a| {
            let last = self.samples - 1;
            let (Some(&s), Some(v)) = (step[a].get(last), self.tails[a].value(last)) else {
                return false;
            };
            (s - v).abs() <= AGREEMENT * self.level
        })
    }
}

/// Buffers one thread reuses across sweeps.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    step: PerArch<Vec<f64>>,
    u: PerArch<Vec<f64>>,
    envelope: Vec<f64>,
    /// `r`, `u_ff`, `u`, `y` of the rounding probe.
    probe: [Vec<f64>; 4],
    /// The samples of the last sweep's step responses when a short horizon was proven
    /// ([`Study::short_horizon`]), `None` when they cover the rule's horizon.
    short: Option<usize>,
    /// Work so far, in multiply-adds: the convolution's dot products, and samples ×
    /// states × [`STATE_UPDATE_WORK`] of every simulation (step responses, rounding
    /// probes, seeks simulated directly with their feedforward filters).
    work: u64,
}

impl Workspace {
    /// Work done with this workspace so far ([`crate::limits::WORK_BUDGET`]'s unit).
    pub fn work(&self) -> u64 {
        self.work
    }

    /// The plant input of the last unit-step response of `arch`, and a buffer for its
    /// envelope.
    pub(crate) fn plant_input(&mut self, arch: Arch) -> (&[f64], &mut Vec<f64>) {
        (&self.u[arch], &mut self.envelope)
    }

    /// The samples simulated by the last sweep when it proved a short horizon
    /// ([`Study::short_horizon`]), `None` when it simulated the rule's.
    pub fn short_samples(&self) -> Option<usize> {
        self.short
    }

    /// Count `work` more multiply-adds.
    pub(crate) fn add_work(&mut self, work: u64) {
        self.work += work;
    }
}

/// The minimum settled value and every sweep value that reaches it (sweep order, which
/// runs from long to short).
pub fn minimum(values: &[f64], ta: &[SettleTime]) -> Option<Minimum> {
    let best = ta.iter().filter_map(|t| t.samples()).min()?;
    let mut at: Vec<f64> = values
        .iter()
        .zip(ta)
        .filter(|(_, t)| t.samples() == Some(best))
        .map(|(&v, _)| v)
        .collect();
    at.sort_by(|a, b| b.total_cmp(a));
    let shortest = values.iter().copied().fold(f64::INFINITY, f64::min);
    let at_sweep_limit = at.last().is_some_and(|&v| v == shortest);
    Some(Minimum {
        samples: best,
        at,
        at_sweep_limit,
    })
}

/// The work of one simulated sample of a case loop: its states (plant and
/// compensator, plus one for the output) × [`STATE_UPDATE_WORK`].
fn loop_states(cl: &CaseLoop) -> u64 {
    (cl.plant.order() + cl.compensator.order() + 1) as u64 * STATE_UPDATE_WORK
}
