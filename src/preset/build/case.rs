//! True plants, often written relative to the nominal.

use super::{
    R, invalid,
    plant::{Ctx, Nominal, discrete, order_check, spec, term},
};
use crate::{
    lti::{ModalTerm, Zpk},
    preset::schema::CasePlant,
};

impl Ctx {
    pub(super) fn case(&self, path: &str, nominal: &(Zpk, Nominal), c: &CasePlant) -> R<Zpk> {
        let g = match c {
            CasePlant::Nominal => nominal.0.clone(),
            CasePlant::NominalWithMode {
                mode,
                hz,
                zeta,
                gain,
            } => self.changed_mode(
                path,
                &nominal.1,
                *mode,
                &Change {
                    hz: *hz,
                    zeta: *zeta,
                    gain: *gain,
                },
            )?,
            CasePlant::NominalTimes(f) => nominal.0.series(&self.factor(path, f)?),
            CasePlant::Discrete { num, den } => discrete(path, num, den)?,
            CasePlant::ZerosPoles {
                delay,
                zeros,
                poles,
                modes,
                dc_gain,
                gain,
            } => {
                self.zeros_poles(path, *delay, zeros, poles, modes, *dc_gain, *gain)?
                    .0
            }
            CasePlant::Modal {
                gain,
                modes,
                times,
                delay,
                dc_gain,
            } => self.modal(path, *gain, modes, times, *delay, *dc_gain)?.0,
        };
        order_check(path, &g)?;
        Ok(g)
    }

    fn changed_mode(&self, path: &str, nominal: &Nominal, mode: usize, change: &Change) -> R<Zpk> {
        let count = match nominal {
            Nominal::Discrete => {
                return Err(invalid(
                    path,
                    "NominalWithMode needs a nominal with modes (ZerosPoles with modes, or \
                     Modal); this nominal is Discrete",
                ));
            }
            Nominal::ZerosPoles { modes, .. } => modes.len(),
            Nominal::Modal(parts) => parts.terms.len() + parts.times.len(),
        };
        if mode >= count {
            return Err(invalid(
                format!("{path}.mode"),
                format!(
                    "mode {mode} does not exist: the nominal has {count} mode(s), numbered from 0"
                ),
            ));
        }
        if change.hz.is_none() && change.zeta.is_none() && change.gain.is_none() {
            return Err(invalid(path, "changes nothing: give hz, zeta or gain"));
        }
        match nominal {
            Nominal::Discrete => unreachable!("handled above"),
            Nominal::ZerosPoles {
                zeros,
                poles,
                modes,
                delay,
                gain: k,
            } => {
                if change.gain.is_some() {
                    return Err(invalid(
                        format!("{path}.gain"),
                        "a z-plane nominal's modes are poles only; a modal gain can change in \
                         a Modal nominal",
                    ));
                }
                let mut modes = modes.clone();
                modes[mode] = spec(&changed_term(path, term(&modes[mode]), change)?);
                self.check_mode(path, &modes[mode])?;
                let mut p = poles.clone();
                for m in &modes {
                    p.extend(self.mode_poles(m));
                }
                Ok(Zpk::new(zeros.clone(), p, *k, *delay))
            }
            Nominal::Modal(parts) => {
                // Modes are numbered through `modes`, then on through `times`.
                let mut parts = parts.clone();
                let n_terms = parts.terms.len();
                let slot = if mode < n_terms {
                    &mut parts.terms[mode]
                } else {
                    &mut parts.times[mode - n_terms]
                };
                *slot = changed_term(path, *slot, change)?;
                self.check_mode(path, &spec(slot))?;
                self.modal_zpk(path, &parts)
            }
        }
    }
}

/// What `NominalWithMode` changes.
pub(super) struct Change {
    pub(super) hz: Option<f64>,
    pub(super) zeta: Option<f64>,
    pub(super) gain: Option<f64>,
}

/// One mode with a change applied. A shifted mode keeps its residue `K ωₙ²` (its
/// high-frequency gain) unless a new modal gain is given.
fn changed_term(path: &str, t: ModalTerm, c: &Change) -> R<ModalTerm> {
    Ok(match t {
        ModalTerm::Rigid { gain } => {
            if c.hz.is_some() || c.zeta.is_some() {
                return Err(invalid(
                    format!("{path}.mode"),
                    "a rigid-body mode has no frequency or damping to change",
                ));
            }
            ModalTerm::Rigid {
                gain: c.gain.unwrap_or(gain),
            }
        }
        ModalTerm::Lag { hz, gain } => {
            if c.zeta.is_some() {
                return Err(invalid(
                    format!("{path}.zeta"),
                    "a lag has no damping ratio",
                ));
            }
            ModalTerm::Lag {
                hz: c.hz.unwrap_or(hz),
                gain: c.gain.unwrap_or(gain),
            }
        }
        ModalTerm::Mode { hz, zeta, gain } => {
            let new_hz = c.hz.unwrap_or(hz);
            let kept = gain * (hz / new_hz).powi(2);
            ModalTerm::Mode {
                hz: new_hz,
                zeta: c.zeta.unwrap_or(zeta),
                gain: c.gain.unwrap_or(kept),
            }
        }
    })
}
