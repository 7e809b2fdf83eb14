//! One member of a robust design: its loop, its settle times at every design point
//! (between the samples where the bench judges there), its plant input of a unit step
//! (for the peak `|u|` over the members, [`super::peaks`]) and its peak `|Δu|`.

use super::{DesignShared, RobustSearch, peaks::PlantInput};
use crate::{
    inverse::{Arch, PerArch},
    population::MemberStatus,
    seek::{modal_tail::Output, trajectory::differences},
    study::{
        CaseLoop,
        convolution::{
            Taps, peak_by_convolution, peak_by_convolution_past, suffix_envelope_about_into,
            suffix_envelope_about_last_into,
        },
        design_space::NOT_SETTLED,
        sweep::Workspace,
    },
};

/// What a design needs of a member for its peaks: the plant input of a unit step of
/// each architecture, and the peak `|Δu|` at every point where the design has a slew
/// limit (else empty).
type MemberInputs = (PerArch<PlantInput>, PerArch<Vec<f64>>);

/// One member's settle times at every design point, and what its peaks come from.
pub(super) struct MemberDesign {
    pub(super) status: MemberStatus,
    /// In grid points (`1/M` sample; samples at `M = 1`), [`NOT_SETTLED`] for never.
    pub(super) ta: PerArch<Vec<u32>>,
    /// The plant input of a unit step of each architecture (`None` without a stable
    /// loop).
    pub(super) input: Option<PerArch<PlantInput>>,
    /// Peak `|Δu|` at every point, where the design has a slew limit (else empty).
    pub(super) slew: PerArch<Vec<f64>>,
    /// Judged on the grid (`Ok`), or why at the samples; `None` at `M = 1` or without
    /// a stable loop.
    pub(super) grid: Option<Result<(), String>>,
}

impl MemberDesign {
    /// The member's results at more points, after its own.
    pub(super) fn append(&mut self, more: &MemberDesign) {
        for a in Arch::ALL {
            self.ta[a].extend(&more.ta[a]);
            self.slew[a].extend(&more.slew[a]);
        }
    }
}

impl RobustSearch<'_> {
    /// The stable loop of design member `i` (population member `i`, or case `i`), or
    /// how it came out without one.
    fn design_loop(self, i: usize) -> Result<CaseLoop, MemberStatus> {
        let plant = match self.study.population() {
            Some(pop) => pop.member(i, self.study.family(), self.study.fs()).plant,
            None => self.study.case_loop(i).map(|cl| cl.plant),
        };
        crate::population::stable_loop(plant, self.study.design())
    }

    /// Design member `i` at every point of `sh`: its settle times (between the samples
    /// where the bench judges there), its plant inputs, and its peak `|Δu|` with a slew
    /// limit; `ws` is the sweep's workspace, its work counted there (the peak `|u|`
    /// scans' as if every member's were scanned).
    pub(super) fn design_member(
        self,
        sh: &DesignShared,
        i: usize,
        ws: &mut Workspace,
    ) -> MemberDesign {
        let n = sh.points.len();
        let mut out = MemberDesign {
            status: MemberStatus::Swept,
            ta: PerArch::from_fn(|_| vec![NOT_SETTLED; n]),
            input: None,
            slew: PerArch::from_fn(|_| {
                if self.study.design_space().slew_limit.is_some() {
                    vec![f64::NAN; n]
                } else {
                    Vec::new()
                }
            }),
            grid: None,
        };
        let cl = match self.design_loop(i) {
            Ok(cl) => cl,
            Err(status) => {
                out.status = status;
                return out;
            }
        };
        let horizon = self.study.horizon(&cl, sh.longest);
        let before = ws.work();
        let ta = self
            .study
            .sweep_both_with(&cl, &sh.taps, &horizon, &sh.inputs, ws);
        let m = self.study.intersample();
        let between = (m > 1).then(|| {
            // About M sampled sweeps (docs/benchmarks.md), as a population's judge.
            ws.add_work((ws.work() - before).saturating_mul(m as u64));
            self.design_grid(i, &cl).map(|grid| {
                self.study
                    .loop_between_along(&cl, &grid, &sh.taps, &sh.inputs)
            })
        });
        let grid_points = |samples: f64| {
            let g = (samples * m as f64).round();
            if g.is_finite() && g >= 0.0 && g < f64::from(NOT_SETTLED) {
                g as u32
            } else {
                NOT_SETTLED
            }
        };
        let (input, slew) = self.member_inputs(sh, &cl, &horizon, ws);
        (out.input, out.slew) = (Some(input), slew);
        for arch in Arch::ALL {
            match &between {
                Some(Ok(t)) => {
                    for (slot, t) in out.ta[arch].iter_mut().zip(&t[arch]) {
                        *slot = t.map_or(NOT_SETTLED, grid_points);
                    }
                }
                _ => {
                    for (slot, t) in out.ta[arch].iter_mut().zip(&ta[arch]) {
                        *slot = t.samples().map_or(NOT_SETTLED, |k| grid_points(k as f64));
                    }
                }
            }
        }
        out.grid = between.map(|b| b.map(|_| ()));
        out
    }

    /// The plant inputs of a unit step on a member's loop, from the sweep just run in
    /// `ws`, and with a slew limit the peak `|Δu| = max_k |u(k) − u(k−1)|` of every
    /// trajectory (else empty). `Δu` is the trajectory's increments convolved with the
    /// unit step's input differences `h(k) = U(k) − U(k−1)` (its impulse response),
    /// scanned as `u` is. Over a short horizon the samples past it are bounded by the
    /// plant input's modal sum (`|h(m)| ≤ |U(m) − U(∞)| + |U(m−1) − U(∞)|`, twice it);
    /// where that cannot be had, or cannot prove a peak `|Δu|`, the member's step
    /// responses are simulated over the rule's horizon and everything taken there.
    fn member_inputs(
        self,
        sh: &DesignShared,
        cl: &CaseLoop,
        horizon: &crate::seek::Horizon,
        ws: &mut Workspace,
    ) -> MemberInputs {
        let slewed = self.study.design_space().slew_limit.is_some();
        let signals = 1 + u64::from(slewed);
        ws.add_work(signals * peak_work(&sh.taps));
        if ws.short_samples().is_some() {
            let tails = PerArch::from_fn(|a| self.study.modal_tail(cl, a, Output::U));
            let proven = PerArch::from_fn(|a| {
                let tail = tails[a].as_ref()?;
                let (unit, env) = ws.plant_input(a);
                let last = unit.len();
                let fin = tail.final_value();
                let slew = if slewed {
                    let floor = 2.0 * tail.transient(last.checked_sub(1)?);
                    peaks_past(&sh.taps, &differences(unit), 0.0, floor, env)?
                } else {
                    Vec::new()
                };
                let mut envelope = Vec::new();
                suffix_envelope_about_into(unit, fin, tail.transient(last), &mut envelope);
                let input = PlantInput {
                    unit: unit.to_vec(),
                    envelope,
                    final_value: fin,
                    short: true,
                };
                Some((input, slew))
            });
            if let (Some(pi), Some(cli)) = (proven.pi, proven.cli) {
                return (PerArch::new(pi.0, cli.0), PerArch::new(pi.1, cli.1));
            }
            self.study
                .sweep_both_edges_full_with(cl, &sh.taps, horizon, &sh.inputs, ws);
        }
        let both = PerArch::from_fn(|a| {
            let (unit, env) = ws.plant_input(a);
            let slew = if slewed {
                peaks_over(&sh.taps, &differences(unit), env)
            } else {
                Vec::new()
            };
            (rule_input(unit), slew)
        });
        (
            PerArch::new(both.pi.0, both.cli.0),
            PerArch::new(both.pi.1, both.cli.1),
        )
    }

    /// Member `i`'s plant input of architecture `a` over the rule's horizon (`None`
    /// without a stable loop): for a peak a short horizon cannot prove.
    pub(super) fn rule_horizon_input(
        self,
        sh: &DesignShared,
        i: usize,
        a: Arch,
    ) -> Option<PlantInput> {
        let cl = self.design_loop(i).ok()?;
        let horizon = self.study.horizon(&cl, sh.longest);
        let mut ws = Workspace::default();
        self.study
            .sweep_both_edges_full_with(&cl, &sh.taps, &horizon, &sh.inputs, &mut ws);
        Some(rule_input(ws.plant_input(a).0))
    }

    /// The between-sample grid of design member `i`'s loop `cl` ([`Study::grid_for`]),
    /// or why it is judged at the samples.
    fn design_grid(self, i: usize, cl: &CaseLoop) -> Result<crate::lti::Intersample, String> {
        let s = self.study;
        match s.population() {
            Some(pop) => {
                let family = pop.member_family(i, s.family(), s.fs()).ok();
                s.grid_for(family.as_ref(), &cl.plant)
            }
            None => s
                .case_grid(i)
                .cloned()
                .unwrap_or_else(|| Err("no such case".into())),
        }
    }
}

/// The multiply-adds of both architectures' peak scans over `taps`.
fn peak_work(taps: &[Taps]) -> u64 {
    taps.iter()
        .map(|t| {
            let len = t.trajectory.length() as u64;
            4 * (len + 1) * len
        })
        .sum()
}

/// The peak `|x|` of every trajectory's convolution over a signal simulated over a short
/// horizon, past which it stays within `floor` of `about` (`env` its envelope's buffer);
/// `None` where the horizon ends before a peak is proven.
fn peaks_past(
    taps: &[Taps],
    x: &[f64],
    about: f64,
    floor: f64,
    env: &mut Vec<f64>,
) -> Option<Vec<f64>> {
    suffix_envelope_about_into(x, about, floor, env);
    taps.iter()
        .map(|t| peak_by_convolution_past(x, env, t, about))
        .collect()
}

/// The peak `|x|` of every trajectory's convolution over a signal simulated over the
/// rule's horizon (`env` its envelope's buffer).
fn peaks_over(taps: &[Taps], x: &[f64], env: &mut Vec<f64>) -> Vec<f64> {
    suffix_envelope_about_last_into(x, env);
    taps.iter()
        .map(|t| peak_by_convolution(x, env, t))
        .collect()
}

/// A plant input simulated over the rule's horizon, as its peak scans read it.
fn rule_input(unit: &[f64]) -> PlantInput {
    let mut envelope = Vec::new();
    suffix_envelope_about_last_into(unit, &mut envelope);
    PlantInput {
        unit: unit.to_vec(),
        envelope,
        final_value: unit.last().copied().unwrap_or(0.0),
        short: false,
    }
}
