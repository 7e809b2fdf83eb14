//! The plant family: the physical description a plant was built from, kept so that its
//! parameters can change (a case that shifts a mode, a population member that draws one),
//! and the uncertain population drawn around it.
//!
//! - [`Family`]: the nominal's description and its changes ([`ModeChange`]).
//! - [`population`]: distributions, draws and reproducible members.
//! - [`variants`]: a population given as a table of variants (the NSS benchmark's form).
//!
//! Gain normalization belongs to the nominal and is already folded into `gain`: a changed
//! member is the physical plant, never renormalized (DESIGN §3).

pub mod param;
pub mod population;
pub mod variants;

pub use param::ParamId;
pub use population::{Distribution, Draw, Member, ModeParam, Population};
pub use variants::Variants;

use num_complex::Complex64;

use crate::{
    error::{Error, Result},
    limits::MAX_ZETA,
    lti::{ModalModel, ModalTerm, SampledSs, Zpk, zoh::Discretized},
};

/// How a plant was described.
#[derive(Debug, Clone, PartialEq)]
pub enum Family {
    /// Coefficients: nothing physical to change.
    Discrete(Zpk),
    /// z-plane zeros, extra poles, and pole pairs given as continuous modes (`z = e^{sT}`).
    ZPlane {
        /// z-plane zeros.
        zeros: Vec<Complex64>,
        /// Extra z-plane poles.
        poles: Vec<Complex64>,
        /// Modes mapped to poles (their gains are not used).
        modes: Vec<ModalTerm>,
        /// `k = B(0)/A(0)`.
        gain: f64,
        /// Delay in samples.
        delay: usize,
    },
    /// A continuous modal sum times series factors, ZOH-discretized.
    Modal {
        /// The summed modes.
        terms: Vec<ModalTerm>,
        /// Series factors.
        times: Vec<ModalTerm>,
        /// Overall gain.
        gain: f64,
        /// Computation delay on top of the ZOH's one sample.
        delay: usize,
        /// Input delay in seconds (any value ≥ 0; a fraction of a sample adds a sample
        /// and a zero).
        input_delay: f64,
    },
    /// A continuous transfer function, ZOH-discretized (its roots are not modes: only
    /// its gain and delay can change).
    Continuous {
        /// `k Π(s − zᵢ)/Π(s − pⱼ)`.
        model: crate::lti::ContinuousZpk,
        /// Computation delay in samples on top of the ZOH's one.
        delay: usize,
        /// Input delay in seconds.
        input_delay: f64,
    },
}

/// The modal sum `terms` in series with each of `times`, times `gain`.
fn modal_model(terms: &[ModalTerm], times: &[ModalTerm], gain: f64) -> ModalModel {
    let mut factors = vec![terms.to_vec()];
    factors.extend(times.iter().map(|m| vec![*m]));
    ModalModel { factors, gain }
}

/// A change of one mode: any of its frequency, damping, modal gain.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModeChange {
    /// New natural frequency, Hz.
    pub hz: Option<f64>,
    /// New damping ratio.
    pub zeta: Option<f64>,
    /// New modal (DC) gain.
    pub gain: Option<f64>,
}

/// Why a mode change does not apply, and which of its fields is at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct ChangeError {
    /// `mode`, `hz`, `zeta` or `gain`.
    pub field: &'static str,
    /// What is wrong.
    pub message: String,
}

fn change_err(field: &'static str, message: impl Into<String>) -> ChangeError {
    ChangeError {
        field,
        message: message.into(),
    }
}

/// The z-plane poles of a mode: `z = e^{sT}` of its continuous poles.
pub fn mode_poles(term: &ModalTerm, t: f64) -> Vec<Complex64> {
    term.poles().iter().map(|p| (p * t).exp()).collect()
}

impl Family {
    /// The discrete model at sample rate `fs`.
    pub fn zpk(&self, fs: f64) -> Result<Zpk> {
        self.discretize(fs).map(|d| d.zpk)
    }

    /// [`Family::zpk`], with the multiple zeros a ZOH numerator has.
    pub fn discretize(&self, fs: f64) -> Result<Discretized> {
        let t = 1.0 / fs;
        let plain = |zpk: Zpk| Discretized {
            zpk,
            multiple_zeros: Vec::new(),
        };
        match self {
            Family::Discrete(g) => Ok(plain(g.clone())),
            Family::ZPlane {
                zeros,
                poles,
                modes,
                gain,
                delay,
            } => {
                let mut p = poles.clone();
                for m in modes {
                    p.extend(mode_poles(m, t));
                }
                Ok(plain(Zpk::new(zeros.clone(), p, *gain, *delay)))
            }
            Family::Modal {
                terms,
                times,
                gain,
                delay,
                input_delay,
            } => modal_model(terms, times, *gain).discretize_delayed(t, *delay, *input_delay),
            Family::Continuous {
                model,
                delay,
                input_delay,
            } => model.discretize(t, *delay, *input_delay),
        }
    }

    /// True when the plant has a continuous model (an output between the samples).
    pub fn is_continuous(&self) -> bool {
        !matches!(self, Family::Discrete(_) | Family::ZPlane { .. })
    }

    /// The state space final-state control steers at `fs`: the continuous model sampled
    /// ([`Family::sampled`]), or for a plant given in discrete time the realization of
    /// its z-domain model (its delay in the state, no output between the samples).
    pub fn realization(&self, fs: f64) -> Result<SampledSs> {
        match self {
            Family::Discrete(_) | Family::ZPlane { .. } => {
                let zpk = self.zpk(fs)?;
                let sections = crate::lti::Sections::from_zpk(&zpk);
                // q^d Π(1 − zᵢq)/Π(1 − pⱼq) = k Π(z − zᵢ) / (z^(d − m) Π(z − pⱼ)),
                // m = #p − #z: its order is max(#p, d + #z).
                let minimal = zpk.poles.len().max(zpk.delay + zpk.zeros.len());
                Ok(SampledSs::discrete(
                    &crate::lti::Ss::from_sections(&sections),
                    1.0 / fs,
                    minimal,
                ))
            }
            _ => self.sampled(fs),
        }
    }

    /// The continuous model sampled at `fs` behind its delays, as a state space: what
    /// the between-sample judge and final-state control work on. Only a plant with a
    /// continuous model has one (`Modal`, `Continuous`); the computation delay in whole
    /// samples joins the input delay.
    pub fn sampled(&self, fs: f64) -> Result<SampledSs> {
        let t = 1.0 / fs;
        let (ss, delay, input_delay) = match self {
            Family::Modal {
                terms,
                times,
                gain,
                delay,
                input_delay,
            } => (
                modal_model(terms, times, *gain).state_space()?,
                *delay,
                *input_delay,
            ),
            Family::Continuous {
                model,
                delay,
                input_delay,
            } => (model.state_space(), *delay, *input_delay),
            Family::Discrete(_) | Family::ZPlane { .. } => {
                return Err(Error::Invalid {
                    what: "the plant".into(),
                    why: "it is given in discrete time (coefficients or z-plane roots), so it \
                          has no continuous output between the samples and no state space \
                          to steer: give it as Modal, Continuous or ContinuousZpk"
                        .into(),
                });
            }
        };
        SampledSs::new(&ss, t, input_delay + delay as f64 * t)
    }

    /// Number of changeable modes (numbered through `modes`/`terms`, then `times`).
    pub fn mode_count(&self) -> usize {
        match self {
            Family::Discrete(_) | Family::Continuous { .. } => 0,
            Family::ZPlane { modes, .. } => modes.len(),
            Family::Modal { terms, times, .. } => terms.len() + times.len(),
        }
    }

    /// Mode `i`.
    pub fn mode(&self, i: usize) -> Option<ModalTerm> {
        match self {
            Family::Discrete(_) | Family::Continuous { .. } => None,
            Family::ZPlane { modes, .. } => modes.get(i).copied(),
            Family::Modal { terms, times, .. } => terms
                .get(i)
                .or_else(|| times.get(i - terms.len().min(i)))
                .copied(),
        }
    }

    /// The family with mode `i` changed. A shifted mode keeps its residue `K ωₙ²` (its
    /// high-frequency gain) unless a new modal gain is given; z-plane modes are poles
    /// only and have no gain to change.
    pub fn with_mode(&self, i: usize, c: &ModeChange) -> std::result::Result<Family, ChangeError> {
        let count = self.mode_count();
        if let Family::Discrete(_) | Family::Continuous { .. } = self {
            return Err(change_err(
                "mode",
                "a nominal given as coefficients or as a continuous transfer function has no \
                 modes to change (use ZerosPoles with modes, or Modal)",
            ));
        }
        if i >= count {
            return Err(change_err(
                "mode",
                format!(
                    "mode {i} does not exist: the nominal has {count} mode(s), numbered from 0"
                ),
            ));
        }
        if c.hz.is_none() && c.zeta.is_none() && c.gain.is_none() {
            return Err(change_err("mode", "changes nothing: give hz, zeta or gain"));
        }
        let mut out = self.clone();
        match &mut out {
            Family::Discrete(_) | Family::Continuous { .. } => {
                unreachable!("handled above")
            }
            Family::ZPlane { modes, .. } => {
                if c.gain.is_some() {
                    return Err(change_err(
                        "gain",
                        "a z-plane nominal's modes are poles only; a modal gain can change in \
                         a Modal nominal",
                    ));
                }
                modes[i] = changed(modes[i], c)?;
            }
            Family::Modal { terms, times, .. } => {
                let n = terms.len();
                let slot = if i < n {
                    &mut terms[i]
                } else {
                    &mut times[i - n]
                };
                *slot = changed(*slot, c)?;
            }
        }
        Ok(out)
    }

    /// The family with its overall gain multiplied by `k`.
    #[must_use]
    pub fn scaled(&self, k: f64) -> Family {
        let mut out = self.clone();
        match &mut out {
            Family::Discrete(g) => g.gain *= k,
            Family::Continuous { model, .. } => model.gain *= k,
            Family::ZPlane { gain, .. } | Family::Modal { gain, .. } => *gain *= k,
        }
        out
    }
}

fn changed(t: ModalTerm, c: &ModeChange) -> std::result::Result<ModalTerm, ChangeError> {
    Ok(match t {
        ModalTerm::Rigid { gain } => {
            if c.hz.is_some() || c.zeta.is_some() {
                return Err(change_err(
                    "mode",
                    "a rigid-body mode has no frequency or damping to change",
                ));
            }
            ModalTerm::Rigid {
                gain: c.gain.unwrap_or(gain),
            }
        }
        ModalTerm::Lag { hz, gain } => {
            if c.zeta.is_some() {
                return Err(change_err("zeta", "a lag has no damping ratio"));
            }
            ModalTerm::Lag {
                hz: c.hz.unwrap_or(hz),
                gain: c.gain.unwrap_or(gain),
            }
        }
        ModalTerm::Mode { hz, zeta, gain } => {
            let new_hz = c.hz.unwrap_or(hz);
            ModalTerm::Mode {
                hz: new_hz,
                zeta: c.zeta.unwrap_or(zeta),
                gain: c.gain.unwrap_or(gain * (hz / new_hz).powi(2)),
            }
        }
    })
}

/// A mode's parameters checked against the sample rate: frequency positive (and below
/// Nyquist for a resonance), damping non-negative, everything finite.
pub fn check_mode(term: &ModalTerm, fs: f64) -> std::result::Result<(), ChangeError> {
    check_mode_with(term, fs, false)
}

/// [`check_mode`]; with `continuous`, a resonance above Nyquist is allowed (a continuous
/// plant's mode, which the ZOH aliases as the real sampled plant does — the NSS HDD
/// benchmark has one at 16.4 kHz sampled at 26.4 kHz).
pub fn check_mode_with(
    term: &ModalTerm,
    fs: f64,
    continuous: bool,
) -> std::result::Result<(), ChangeError> {
    let finite = |field: &'static str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(change_err(
                field,
                format!("must be a finite number, not {}", crate::error::Short(v)),
            ))
        }
    };
    match *term {
        ModalTerm::Rigid { gain } => finite("gain", gain),
        ModalTerm::Lag { hz, gain } => {
            finite("hz", hz)?;
            finite("gain", gain)?;
            if hz <= 0.0 {
                return Err(change_err(
                    "hz",
                    format!("must be positive, but is {}", crate::error::Short(hz)),
                ));
            }
            Ok(())
        }
        ModalTerm::Mode { hz, zeta, gain } => {
            finite("hz", hz)?;
            finite("zeta", zeta)?;
            finite("gain", gain)?;
            if hz <= 0.0 {
                return Err(change_err(
                    "hz",
                    format!("must be positive, but is {}", crate::error::Short(hz)),
                ));
            }
            if hz >= fs / 2.0 && !continuous {
                return Err(change_err(
                    "hz",
                    format!(
                        "{} Hz is at or above the Nyquist frequency ({} Hz at {} Hz sampling)",
                        crate::error::Short(hz),
                        crate::error::Short(fs / 2.0),
                        crate::error::Short(fs)
                    ),
                ));
            }
            if zeta < 0.0 {
                return Err(change_err(
                    "zeta",
                    format!(
                        "damping ratio must be ≥ 0, but is {}",
                        crate::error::Short(zeta)
                    ),
                ));
            }
            if zeta > MAX_ZETA {
                return Err(change_err(
                    "zeta",
                    format!(
                        "damping ratio {} is above {MAX_ZETA}: such a mode is two real \
                         poles decades apart; write them as Lag terms",
                        crate::error::Short(zeta)
                    ),
                ));
            }
            Ok(())
        }
    }
}

impl From<ChangeError> for Error {
    fn from(e: ChangeError) -> Self {
        Error::Invalid {
            what: format!("the mode change ({})", e.field),
            why: e.message,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shifted_mode_keeps_its_residue() {
        let f = Family::Modal {
            terms: vec![ModalTerm::Mode {
                hz: 90.0,
                zeta: 0.3,
                gain: 1.0,
            }],
            times: vec![],
            gain: 1.0,
            delay: 0,
            input_delay: 0.0,
        };
        let g = f
            .with_mode(
                0,
                &ModeChange {
                    hz: Some(45.0),
                    ..ModeChange::default()
                },
            )
            .unwrap();
        let Some(ModalTerm::Mode { gain, .. }) = g.mode(0) else {
            panic!()
        };
        assert!((gain - 4.0).abs() < 1e-12, "DC gain ×4 when ωₙ halves");
        assert_eq!(
            f.with_mode(
                1,
                &ModeChange {
                    hz: Some(1.0),
                    ..ModeChange::default()
                }
            )
            .unwrap_err()
            .field,
            "mode"
        );
    }
}
