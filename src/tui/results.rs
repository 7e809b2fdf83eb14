//! What the bench computes for the current preset, case and sweep value, through the
//! core's public API and the report layer (the same [`Analysis`] the batch report is made
//! from, so margins and minima are computed once and agree with `--batch`).

use super::jobs::PopulationDone;
use crate::{
    inverse::{Arch, PerArch},
    lti::Complex64,
    report::Analysis,
    seek::Seek,
    study::{FrequencyResponses, Study},
};

/// What is selected: preset, case, sweep value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Selection {
    /// Preset index.
    pub preset: usize,
    /// Case index.
    pub case: usize,
    /// Index of the current value in the sweep.
    pub sweep_index: usize,
}

/// Work a screen asks for, computed on demand.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Work<T> {
    /// Not asked for yet (or invalidated by a change of band or method).
    #[default]
    NotRun,
    /// Refused before it started, or failed: why, in words.
    Refused(String),
    /// Running in the background: what to show of it (the job itself is the run loop's,
    /// in [`super::jobs::Jobs`]).
    Running(super::jobs::JobView),
    /// Finished.
    Done(T),
}

impl<T> Work<T> {
    /// The result, once finished.
    pub fn done(&self) -> Option<&T> {
        match self {
            Work::Done(v) => Some(v),
            _ => None,
        }
    }

    /// Why it was refused, if it was.
    pub fn refused(&self) -> Option<&str> {
        match self {
            Work::Refused(why) => Some(why),
            _ => None,
        }
    }
}

/// Points of the frequency-plot grid.
pub const FREQ_POINTS: usize = 300;

/// Everything computed for the current study.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// The study on screen: the preset's, with the band and method chosen in the bench
    /// (the one place they are kept).
    pub study: Study,
    /// What its loop gives screens 1–7: `None` on a bench without one (`feedback:
    /// false` and no compensator), whose seeks are screen 8's alone.
    pub looped: Option<Looped>,
    /// The population's results, once the population screen asked for them.
    pub population: Work<PopulationDone>,
    /// The robust design, once the design screen asked for it.
    pub design: Work<crate::robust::RobustDesign>,
    /// Final-state control on the bench's members, once its screen asked for it.
    pub final_state: Work<crate::feedforward::FeedforwardResult>,
    /// Cases that are population members opened in the bench: (case index, member index).
    pub member_cases: Vec<(usize, usize)>,
    /// Seeks that learn, for (case, sweep index), once the adapt screen asked for them.
    pub adapt: Option<(
        usize,
        usize,
        crate::error::Result<crate::adapt::AdaptResult>,
    )>,
}

/// What the study's loop gives: its sweep and margins, frequency responses, and the
/// selected case's two seeks and closed-loop poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Looped {
    /// Its sweep and margins.
    pub analysis: Analysis,
    /// Frequency responses of every case on the plot grid.
    pub freq: Vec<FrequencyResponses>,
    /// The seeks at the selected case and sweep value.
    pub seeks: PerArch<Seek>,
    /// Closed-loop poles of the selected case.
    pub loop_poles: Vec<Complex64>,
    /// The two seeks' head position between the samples (`intersample` points per
    /// sample, `y[k·M + i]` at `t = k + i/M`), when the study asks for it and the case
    /// has a continuous model.
    pub between: Option<PerArch<Vec<f64>>>,
}

impl Results {
    /// Compute everything for `study` at `sel` (clamped to what the study has): on a
    /// bench without a loop, nothing until a screen asks for its seeks.
    pub fn compute(study: Study, sel: &Selection) -> crate::error::Result<Results> {
        let looped = if study.design().has_loop() {
            Some(Looped::compute(&study, sel)?)
        } else {
            None
        };
        Ok(Results {
            study,
            looped,
            population: Work::NotRun,
            design: Work::NotRun,
            final_state: Work::NotRun,
            adapt: None,
            member_cases: Vec::new(),
        })
    }

    /// `sel` clamped to this study's cases and sweep.
    pub fn fit(&self, sel: Selection) -> Selection {
        fit(&self.study, sel)
    }

    /// Re-simulate the two seeks at `sel` (none without a loop).
    pub fn reseek(&mut self, sel: &Selection) -> crate::error::Result<()> {
        match self.looped.as_mut() {
            Some(l) => l.reseek(&self.study, sel),
            None => Ok(()),
        }
    }

    /// The same results with another settle band: the sweep and the seeks again
    /// (margins and frequency responses do not depend on the band).
    pub fn with_band(mut self, band: f64, sel: &Selection) -> crate::error::Result<Results> {
        self.study = self.study.with_band(band)?;
        if let Some(mut l) = self.looped.take() {
            l.analysis = l.analysis.with_band(&self.study)?;
            self.looped = Some(l);
        }
        self.population = Work::NotRun;
        self.design = Work::NotRun;
        self.final_state = Work::NotRun;
        self.adapt = None;
        self.reseek(sel)?;
        Ok(self)
    }

    /// The same results with one more case (a population member opened as a case).
    pub fn with_case(mut self, case: crate::study::Case) -> crate::error::Result<Results> {
        self.study = self.study.with_case(case)?;
        if let Some(mut l) = self.looped.take() {
            l.analysis = l.analysis.with_new_case(&self.study)?;
            let hz = self.study.frequency_grid(FREQ_POINTS);
            let i = self.study.cases().len() - 1;
            l.freq.push(self.study.frequency_responses(i, &hz));
            self.looped = Some(l);
        }
        Ok(self)
    }

    /// Samples in the current seek (none without a loop).
    pub fn seek_len(&self) -> usize {
        self.looped.as_ref().map_or(0, Looped::seek_len)
    }
}

impl Looped {
    fn compute(study: &Study, sel: &Selection) -> crate::error::Result<Looped> {
        let analysis = Analysis::of(study)?;
        let hz = study.frequency_grid(FREQ_POINTS);
        let freq = (0..study.cases().len())
            .map(|i| study.frequency_responses(i, &hz))
            .collect();
        let sel = fit(study, *sel);
        let (seeks, loop_poles) = seeks(study, &sel)?;
        let between = between(study, &sel, &seeks);
        Ok(Looped {
            analysis,
            freq,
            seeks,
            loop_poles,
            between,
        })
    }

    fn reseek(&mut self, study: &Study, sel: &Selection) -> crate::error::Result<()> {
        let (seeks, poles) = seeks(study, sel)?;
        self.between = between(study, sel, &seeks);
        self.seeks = seeks;
        self.loop_poles = poles;
        Ok(())
    }

    /// The seek of `arch`.
    pub fn seek(&self, arch: Arch) -> &Seek {
        &self.seeks[arch]
    }

    /// The closed-loop pole of largest radius when the selected case's loop is unstable.
    pub fn unstable_pole(&self) -> Option<Complex64> {
        self.loop_poles
            .iter()
            .copied()
            .filter(|p| p.norm() >= 1.0 - crate::inverse::architecture::STABILITY_TOL)
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
    }

    /// Samples in the current seek.
    pub fn seek_len(&self) -> usize {
        self.seeks.pi.signals.len()
    }

    /// The samples the seek plot shows: until both seeks have settled and a margin
    /// beyond, never less than the trajectory plus the preview (of `study`'s design).
    pub fn seek_window(&self, study: &Study) -> usize {
        let len = self.seek_len();
        let traj = self.seeks.pi.trajectory.length();
        let settle = self
            .seeks
            .values()
            .filter_map(|s| s.settle.samples())
            .max()
            .unwrap_or(len);
        let want = (settle.max(traj + study.design().preview()) as f64 * 1.6) as usize + 8;
        want.clamp(8.min(len), len.max(1))
    }
}

fn fit(study: &Study, sel: Selection) -> Selection {
    Selection {
        preset: sel.preset,
        case: sel.case.min(study.cases().len().saturating_sub(1)),
        sweep_index: sel
            .sweep_index
            .min(study.sweep_values().len().saturating_sub(1)),
    }
}

fn seeks(study: &Study, sel: &Selection) -> crate::error::Result<(PerArch<Seek>, Vec<Complex64>)> {
    let sel = fit(study, *sel);
    let value = study.sweep_values()[sel.sweep_index];
    let cl = study.case_loop(sel.case)?;
    let seeks = PerArch::from_fn(|a| study.seek_on(&cl, a, value));
    Ok((seeks, cl.poles))
}

/// The seeks' continuous output between the samples, when the study judges there and
/// the selected case has a continuous model.
fn between(study: &Study, sel: &Selection, seeks: &PerArch<Seek>) -> Option<PerArch<Vec<f64>>> {
    let m = study.intersample();
    if m == 1 {
        return None;
    }
    let case = study.cases().get(fit(study, *sel).case)?;
    let grid = case
        .family
        .as_ref()?
        .sampled(study.fs())
        .ok()?
        .intersample(m)
        .ok()?;
    Some(seeks.as_ref().map(|s| grid.output(&s.signals.u)))
}
