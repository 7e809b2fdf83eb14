//! One member of a robust design: its loop, its settle times at every design point
//! (between the samples where the bench judges there), and its peak `|u|` and `|Δu|`.

use super::{DesignShared, RobustSearch};
use crate::{
    inverse::{Arch, PerArch},
    population::MemberStatus,
    seek::modal_tail::Output,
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

/// One member's settle times and peaks at every design point.
pub(super) struct MemberDesign {
    pub(super) status: MemberStatus,
    /// In grid points (`1/M` sample; samples at `M = 1`), [`NOT_SETTLED`] for never.
    pub(super) ta: PerArch<Vec<u32>>,
    pub(super) peak: PerArch<Vec<f64>>,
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
            self.peak[a].extend(&more.peak[a]);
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
    /// where the bench judges there), its peak `|u|`, and its peak `|Δu|` with a slew
    /// limit; `ws` is the sweep's workspace, its work counted there.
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
            peak: PerArch::from_fn(|_| vec![f64::NAN; n]),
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
        out.peak = self.member_peaks(sh, &cl, &horizon, ws);
        if self.study.design_space().slew_limit.is_some() {
            out.slew = self.member_slews(sh, &cl, ws);
        }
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

    /// Peak `|u|` of every trajectory on a member's loop, from the plant inputs of the
    /// sweep just run in `ws`. Over a short horizon the samples past it are bounded by
    /// the plant input's modal sum; where that cannot prove the peak, the member's step
    /// responses are simulated over the rule's horizon and the peaks taken there.
    fn member_peaks(
        self,
        sh: &DesignShared,
        cl: &CaseLoop,
        horizon: &crate::seek::Horizon,
        ws: &mut Workspace,
    ) -> PerArch<Vec<f64>> {
        if ws.short_samples().is_some() {
            let tails = PerArch::from_fn(|a| self.study.modal_tail(cl, a, Output::U));
            let proven = PerArch::from_fn(|a| {
                let tail = tails[a].as_ref()?;
                let (unit, envelope) = ws.plant_input(a);
                let (last, fin) = (unit.len(), tail.final_value());
                let mut env = std::mem::take(envelope);
                suffix_envelope_about_into(unit, fin, tail.transient(last), &mut env);
                let peaks: Option<Vec<f64>> = sh
                    .taps
                    .iter()
                    .map(|t| peak_by_convolution_past(unit, &env, t, fin))
                    .collect();
                *ws.plant_input(a).1 = env;
                peaks
            });
            if let (Some(pi), Some(cli)) = (proven.pi, proven.cli) {
                ws.add_work(peak_work(&sh.taps));
                return PerArch::new(pi, cli);
            }
            self.study
                .sweep_both_edges_full_with(cl, &sh.taps, horizon, &sh.inputs, ws);
        }
        PerArch::from_fn(|a| {
            let (unit, envelope) = ws.plant_input(a);
            let mut env = std::mem::take(envelope);
            suffix_envelope_about_last_into(unit, &mut env);
            let peaks = sh
                .taps
                .iter()
                .map(|t| peak_by_convolution(unit, &env, t))
                .collect();
            *ws.plant_input(a).1 = env;
            ws.add_work(peak_work(&sh.taps) / 2);
            peaks
        })
    }

    /// Peak `|Δu| = max_k |u(k) − u(k−1)|` of every trajectory on a member's loop, from
    /// the plant input of the unit step that [`RobustSearch::member_peaks`] left in `ws`:
    /// `Δu` is the trajectory's increments convolved with that input's differences
    /// `h(k) = U(k) − U(k−1)` (its impulse response), scanned as peak `|u|` is. Past a
    /// short horizon `|h(m)| ≤ |U(m) − U(∞)| + |U(m−1) − U(∞)|`, twice the modal sum's
    /// bound; where that cannot prove a peak, the rule's horizon is simulated.
    fn member_slews(
        self,
        sh: &DesignShared,
        cl: &CaseLoop,
        ws: &mut Workspace,
    ) -> PerArch<Vec<f64>> {
        let differences = |unit: &[f64]| -> Vec<f64> {
            let mut prev = 0.0;
            unit.iter()
                .map(|&v| {
                    let d = v - prev;
                    prev = v;
                    d
                })
                .collect()
        };
        let mut env = Vec::new();
        if ws.short_samples().is_some() {
            let proven = PerArch::from_fn(|a| {
                let tail = self.study.modal_tail(cl, a, Output::U)?;
                let unit = ws.plant_input(a).0;
                let floor = 2.0 * tail.transient(unit.len().checked_sub(1)?);
                let h = differences(unit);
                suffix_envelope_about_into(&h, 0.0, floor, &mut env);
                sh.taps
                    .iter()
                    .map(|t| peak_by_convolution_past(&h, &env, t, 0.0))
                    .collect::<Option<Vec<f64>>>()
            });
            if let (Some(pi), Some(cli)) = (proven.pi, proven.cli) {
                ws.add_work(peak_work(&sh.taps));
                return PerArch::new(pi, cli);
            }
            let horizon = self.study.horizon(cl, sh.longest);
            self.study
                .sweep_both_edges_full_with(cl, &sh.taps, &horizon, &sh.inputs, ws);
        }
        ws.add_work(peak_work(&sh.taps) / 2);
        PerArch::from_fn(|a| {
            let h = differences(ws.plant_input(a).0);
            suffix_envelope_about_last_into(&h, &mut env);
            sh.taps
                .iter()
                .map(|t| peak_by_convolution(&h, &env, t))
                .collect()
        })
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
