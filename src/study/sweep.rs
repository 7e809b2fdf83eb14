//! `ta(td)` sweeps (the paper's Figs. 6, 8, 11) and the minimum achievable settle time.
//!
//! One simulated step response per case and architecture serves the whole sweep
//! ([`super::convolution`]); a seek the shortcut cannot place to the sample is simulated
//! directly. A test checks every preset, case, architecture and td against direct
//! simulation.

use super::{
    CaseLoop, Study, SweepOf,
    convolution::{
        StepInputs, StepResponse, Taps, measured_rounding, settle_by_convolution,
        suffix_envelope_into, usable,
    },
};
use crate::{
    error::Result,
    inverse::Arch,
    seek::{Horizon, SettleTime, Signals},
};

/// The minimum achievable settle time of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// Settle time in samples.
    pub samples: usize,
    /// Every sweep value that reaches it, the longest (least aggressive) first.
    pub at: Vec<f64>,
}

/// One architecture's sweep on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchSweep {
    /// The architecture.
    pub arch: Arch,
    /// `ta` per sweep value.
    pub ta: Vec<SettleTime>,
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
    /// PI then CLI.
    pub arch: Vec<ArchSweep>,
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
        let loops = (0..self.cases.len())
            .map(|i| self.case_loop(i))
            .collect::<Result<Vec<_>>>()?;
        let horizons: Vec<Horizon> = loops.iter().map(|cl| self.horizon(cl, longest)).collect();
        let inputs = self.step_inputs(horizons.iter().map(|h| h.samples).max().unwrap_or(0));
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let mut ws = Workspace::default();
        let mut cases = Vec::with_capacity(self.cases.len());
        for ((case, cl), horizon) in self.cases.iter().zip(&loops).zip(horizons) {
            let ta = if cl.is_stable() {
                self.sweep_both_with(cl, &taps, &horizon, &inputs, &mut ws)
            } else {
                [0, 1].map(|_| vec![SettleTime::NotSettled; trajectories.len()])
            };
            let arch = Arch::ALL
                .into_iter()
                .zip(ta)
                .map(|(arch, ta)| ArchSweep {
                    arch,
                    minimum: minimum(&self.sweep, &ta),
                    ta,
                })
                .collect();
            cases.push(CaseSweep {
                case: case.name.clone(),
                horizon,
                unstable: !cl.is_stable(),
                arch,
            });
        }
        Ok(SweepResult {
            values: self.sweep.clone(),
            of: self.sweep_of,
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
    ) -> Vec<SettleTime> {
        let a = usize::from(step.arch == Arch::Cli);
        suffix_envelope_into(step.s, envelope);
        let mut rounding = inputs.rounding(a, step.u);
        let mut measured = false;
        let mut measure = |rounding: &mut f64| {
            *rounding = rounding.min(measured_rounding(cl, inputs, a, step.s, probe));
        };
        if !usable(rounding, taps, self.band) {
            measure(&mut rounding);
            measured = true;
        }
        let fast =
            |t: &Taps, r: f64| settle_by_convolution(step.s, envelope, r, t, self.band, horizon);
        taps.iter()
            .map(|t| {
                fast(t, rounding)
                    .or_else(|| {
                        if measured {
                            return None;
                        }
                        measure(&mut rounding);
                        measured = true;
                        fast(t, rounding)
                    })
                    .unwrap_or_else(|| self.settle_directly(cl, step.arch, t, horizon))
            })
            .collect()
    }

    /// The settle time of one seek by direct simulation (the fallback of the shortcut).
    fn settle_directly(
        &self,
        cl: &CaseLoop,
        arch: Arch,
        taps: &Taps,
        horizon: &Horizon,
    ) -> SettleTime {
        crate::seek::run(
            &self.design,
            &cl.sim,
            arch,
            &taps.trajectory,
            self.band,
            horizon,
        )
        .settle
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
    ) -> [Vec<SettleTime>; 2] {
        let n = horizon.samples.min(inputs.len());
        for v in [&mut ws.step, &mut ws.u, &mut ws.step_b, &mut ws.u_b] {
            v.resize(n, 0.0);
        }
        cl.sim.simulate_pair(
            (&inputs.r[0][..n], &inputs.u_ff[0][..n]),
            (&inputs.r[1][..n], &inputs.u_ff[1][..n]),
            &mut ws.u,
            &mut ws.u_b,
            &mut ws.step,
            &mut ws.step_b,
        );
        let mut out = [Vec::new(), Vec::new()];
        for (a, slot) in out.iter_mut().enumerate() {
            let (step, u) = if a == 0 {
                (&ws.step, &ws.u)
            } else {
                (&ws.step_b, &ws.u_b)
            };
            let step = StepResponse {
                arch: Arch::ALL[a],
                s: step,
                u,
            };
            *slot = self.settle_all(
                cl,
                &step,
                taps,
                horizon,
                inputs,
                &mut ws.envelope,
                &mut ws.probe,
            );
        }
        out
    }

    /// The feedforward inputs `(r, u_ff)` of a unit-step `yd` for both architectures,
    /// `n` samples.
    pub fn step_inputs(&self, n: usize) -> StepInputs {
        let yd = vec![1.0; n];
        let mut scratch = Vec::new();
        let (mut r, mut u_ff) = ([vec![0.0; n], vec![0.0; n]], [vec![0.0; n], vec![0.0; n]]);
        for (a, arch) in Arch::ALL.iter().enumerate() {
            self.design
                .feedforward(*arch, &yd, &mut r[a], &mut u_ff[a], &mut scratch);
        }
        StepInputs::new(r, u_ff)
    }

    /// The unit step response `yd = 1(k) → y` of `arch` on a case loop, `n` samples.
    pub fn step_response(&self, cl: &CaseLoop, arch: Arch, n: usize) -> Vec<f64> {
        let mut s = Signals::zeros(n);
        s.yd.fill(1.0);
        let mut scratch = Vec::new();
        self.design
            .feedforward(arch, &s.yd, &mut s.r, &mut s.u_ff, &mut scratch);
        cl.sim.simulate(&s.r, &s.u_ff, &mut s.u, &mut s.y);
        s.y
    }
}

/// Buffers one thread reuses across sweeps.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    step: Vec<f64>,
    u: Vec<f64>,
    step_b: Vec<f64>,
    u_b: Vec<f64>,
    envelope: Vec<f64>,
    /// `r`, `u_ff`, `u`, `y` of the rounding probe.
    probe: [Vec<f64>; 4],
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
    Some(Minimum { samples: best, at })
}
