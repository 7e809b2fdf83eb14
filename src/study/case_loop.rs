//! A true plant's loop, ready to simulate: the plant, its simulation and its
//! closed-loop poles.

use num_complex::Complex64;

use crate::{error::Result, inverse::architecture::STABILITY_TOL, lti::Zpk, seek::Loop};

/// A true plant's loop, ready to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseLoop {
    /// The true plant.
    pub plant: Zpk,
    /// The compensator that closes it.
    pub compensator: Zpk,
    /// The loop.
    pub sim: Loop,
    /// Closed-loop poles.
    pub poles: Vec<Complex64>,
    /// The pole that makes the loop unstable, if any.
    pub unstable_pole: Option<Complex64>,
}

impl CaseLoop {
    /// The loop of plant `p` with compensator `c`.
    pub fn new(p: &Zpk, c: &Zpk) -> Result<Self> {
        Ok(Self::from_poles(p, c, Loop::poles(p, c)?))
    }

    /// [`CaseLoop::new`] for a plant near one whose loop poles `nearby` are known (a
    /// population member near its nominal): the poles refined from those and certified
    /// ([`crate::lti::refine`]), or by the eigenvalues where they cannot be.
    pub fn near(p: &Zpk, c: &Zpk, nearby: &[Complex64]) -> Result<Self> {
        let sim = Loop::new(p, c);
        let poles = match crate::lti::refine::feedback_poles_near(p, c, sim.states(), nearby) {
            Some(poles) => poles,
            None => Loop::poles(p, c)?,
        };
        Ok(Self::with_poles(p, c, sim, poles))
    }

    fn from_poles(p: &Zpk, c: &Zpk, poles: Vec<Complex64>) -> Self {
        Self::with_poles(p, c, Loop::new(p, c), poles)
    }

    fn with_poles(p: &Zpk, c: &Zpk, sim: Loop, poles: Vec<Complex64>) -> Self {
        let unstable_pole = poles
            .iter()
            .copied()
            .filter(|z| z.norm() >= 1.0 - STABILITY_TOL)
            .max_by(|a, b| a.norm().total_cmp(&b.norm()));
        Self {
            plant: p.clone(),
            compensator: c.clone(),
            sim,
            poles,
            unstable_pole,
        }
    }

    /// True when every closed-loop pole is inside the unit circle (with tolerance).
    pub fn is_stable(&self) -> bool {
        self.unstable_pole.is_none()
    }
}

/// A study's case loops, each built on first use and kept. Two caches always compare
/// equal: the study they belong to is the same either way (every change to a study
/// builds a new one, with a new cache).
#[derive(Debug, Clone, Default)]
pub(super) struct LoopCache(Vec<std::sync::OnceLock<Result<CaseLoop>>>);

impl PartialEq for LoopCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl LoopCache {
    /// An empty cache for `cases` loops.
    pub(super) fn new(cases: usize) -> Self {
        Self((0..cases).map(|_| std::sync::OnceLock::new()).collect())
    }

    /// Loop `i`, built by `build` on first use; built afresh each time past the cache.
    pub(super) fn get_or_build(
        &self,
        i: usize,
        build: impl FnOnce() -> Result<CaseLoop>,
    ) -> Result<CaseLoop> {
        match self.0.get(i) {
            Some(cell) => cell.get_or_init(build).clone(),
            None => build(),
        }
    }
}
