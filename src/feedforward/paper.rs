//! The paper's two architectures in the final-state table: PI and CLI with the bench's
//! own design at every sweep value, run on the same members and judged on the same grid
//! as the final-state inputs, so the rows compare like with like.
//!
//! - Through the loop, `(r, u_ff)` come from [`crate::inverse::Design::feedforward`] on the
//!   bench's trajectory and the member's loop is simulated from rest; its plant input is
//!   what the between-sample judge integrates.
//! - Feedforward alone, PI's plant input is its `u_ff = Po†·yd` (`r` has no loop to
//!   enter); CLI shapes only `r`, so it is not run and the table says why.

use rayon::prelude::*;

use super::{
    FeedforwardRun, Judged, SeekMethod, Setup, Skipped, StepsResult,
    result::{Verdict, verdict},
};
use crate::{
    error::Result,
    inverse::Arch,
    limits::HORIZON_CAP,
    seek::{Loop, horizon::decay_samples},
    study::CaseLoop,
};

/// Why CLI has no rows feedforward alone.
pub(super) const CLI_WITHOUT_LOOP: &str =
    "CLI shapes only r: without the loop it has nothing to drive";

impl FeedforwardRun<'_> {
    /// PI's and CLI's rows at every sweep value (ascending), appended to `rows`; CLI
    /// feedforward alone is `skipped` as a whole.
    pub(super) fn paper_rows(
        &self,
        setup: &Setup,
        rows: &mut Vec<StepsResult>,
        skipped: &mut Vec<Skipped>,
    ) -> Result<()> {
        let study = self.study;
        let mut values: Vec<f64> = study.sweep_values().to_vec();
        values.sort_by(f64::total_cmp);
        for arch in Arch::ALL {
            if self.options.open_loop && arch == Arch::Cli {
                skipped.push(Skipped {
                    method: SeekMethod::Paper(arch),
                    steps: None,
                    why: CLI_WITHOUT_LOOP.into(),
                });
                continue;
            }
            let horizons = setup
                .members
                .par_iter()
                .map(|m| self.paper_horizon(m, arch))
                .collect::<Result<Vec<_>>>()?;
            for &v in &values {
                // The members on all cores (in their order).
                let verdicts = setup
                    .members
                    .par_iter()
                    .zip(&horizons)
                    .map(|(m, &len)| self.paper_judge(m, arch, v, len))
                    .collect();
                let value = v * study.time_unit();
                rows.push(StepsResult {
                    method: SeekMethod::Paper(arch),
                    steps: value.round() as usize,
                    value,
                    input: Vec::new(),
                    verdicts,
                });
            }
        }
        Ok(())
    }

    /// Samples a seek of `arch` on member `m` runs: the longest trajectory, the preview,
    /// and until the slowest of the member's loop (or, feedforward alone, its own modes)
    /// and the feedforward filter has decayed to 1e-10 — the horizon rule of DESIGN §6.
    pub(super) fn paper_horizon(&self, m: &Judged, arch: Arch) -> Result<usize> {
        let study = self.study;
        let design = study.design();
        let longest = study.longest_trajectory();
        if let Some(c) = self.comp {
            let cl = CaseLoop::new(&m.plant, c)?;
            Ok(study.horizon(&cl, longest).samples)
        } else {
            let rho = design
                .feedforward_poles(arch)
                .iter()
                .map(|p| p.norm())
                .fold(0.0, f64::max);
            let tail = m.decay.max(decay_samples(rho));
            Ok(longest
                .saturating_add(design.preview() + design.n() + design.d())
                .saturating_add(tail)
                .min(HORIZON_CAP))
        }
    }

    /// The head on the judge's grid and the plant input of `arch`'s seek at sweep value
    /// `v` (normalized) on member `m`, over `len` samples.
    pub(super) fn paper_head(
        &self,
        m: &Judged,
        arch: Arch,
        v: f64,
        len: usize,
    ) -> (Vec<f64>, Vec<f64>) {
        let study = self.study;
        let design = study.design();
        let yd = study.trajectory(v, study.sweep_of()).samples(len);
        let (mut r, mut u_ff, mut scratch) = (vec![0.0; len], vec![0.0; len], Vec::new());
        design.feedforward(arch, &yd, &mut r, &mut u_ff, &mut scratch);
        let u = match self.comp {
            Some(c) => {
                let (mut u, mut y) = (vec![0.0; len], vec![0.0; len]);
                Loop::new(&m.plant, c).simulate(&r, &u_ff, &mut u, &mut y);
                u
            }
            None => u_ff,
        };
        (m.grid.output(&u), u)
    }

    /// One member's verdict on `arch`'s seek at sweep value `v` (normalized).
    fn paper_judge(&self, m: &Judged, arch: Arch, v: f64, len: usize) -> Verdict {
        let (y, u) = self.paper_head(m, arch, v, len);
        let study = self.study;
        verdict(
            &y,
            &u,
            self.options.intersample,
            study.distance(),
            study.band_width(),
        )
    }
}
