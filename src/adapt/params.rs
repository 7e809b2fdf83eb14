//! The uncertain parameters a learner estimates: the ones the bench's population draws.

use crate::{
    error::{Error, Result},
    family::{Draw, Family, ModeParam, ParamId, Population},
    lti::{ModalTerm, Zpk},
};

/// One estimated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Name, as the population reports it (`mode0.hz`, `gain`).
    pub id: ParamId,
    /// Which draw it is.
    kind: Kind,
    /// The nominal's value: the estimate before any seek.
    pub nominal: f64,
    /// Bounds: the population's.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Mode { mode: usize, param: ModeParam },
    Gain,
}

/// The parameter set of a population: its mode and gain draws, in draw order. A
/// population's unmodeled resonances and delays are not in the model class (they stay at
/// the nominal's: none).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet {
    /// The parameters.
    pub params: Vec<Param>,
    family: Family,
    fs: f64,
}

impl ParamSet {
    /// The parameters `pop` draws around `family` at sample rate `fs`.
    pub fn of(pop: &Population, family: &Family, fs: f64) -> Result<Self> {
        if let Some(v) = &pop.variants
            && pop.draws.is_empty()
        {
            return Err(Error::Invalid {
                what: "adaptation".into(),
                why: format!(
                    "the population is a table of {} variants, not draws of a mode or gain \
                     parameter, so there is no parameter for the model learner to estimate; \
                     an adapt: block names one (adapt: (params: [ModeHz(mode: …, hz: \
                     Uniform(lo: …, hi: …))]))",
                    v.count()
                ),
            });
        }
        let family = pop.base.clone().unwrap_or_else(|| family.clone());
        Self::from_draws(&pop.draws, family, fs)
    }

    /// The parameters of `draws` (a bench's `adapt:` block) around `family`.
    pub fn from_draws(draws: &[Draw], family: Family, fs: f64) -> Result<Self> {
        let mut params = Vec::new();
        for d in draws {
            match d {
                Draw::Mode { mode, param, dist } => {
                    let Some(ModalTerm::Mode { hz, zeta, gain }) = family.mode(*mode) else {
                        return Err(Error::Invalid {
                            what: format!("mode {mode}"),
                            why: "is not a resonant mode of the nominal".into(),
                        });
                    };
                    let nominal = match param {
                        ModeParam::Hz => hz,
                        ModeParam::Zeta => zeta,
                        ModeParam::Gain => gain,
                    };
                    let (lo, hi) = dist.bounds();
                    params.push(Param {
                        id: ParamId::Mode {
                            mode: *mode,
                            param: *param,
                        },
                        kind: Kind::Mode {
                            mode: *mode,
                            param: *param,
                        },
                        nominal,
                        lo,
                        hi,
                    });
                }
                Draw::Gain(dist) => {
                    let (lo, hi) = dist.bounds();
                    params.push(Param {
                        id: ParamId::Gain,
                        kind: Kind::Gain,
                        nominal: 1.0,
                        lo,
                        hi,
                    });
                }
                Draw::Resonance { .. } | Draw::Delay { .. } => {}
            }
        }
        if params.is_empty() {
            return Err(Error::Invalid {
                what: "adaptation".into(),
                why: "no mode or gain parameter to estimate (resonance and delay draws are \
                      outside the model class)"
                    .into(),
            });
        }
        Ok(Self { params, family, fs })
    }

    /// The nominal's values.
    pub fn nominal(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.nominal).collect()
    }

    /// `theta` held inside the bounds.
    pub fn clamp(&self, theta: &mut [f64]) {
        for (t, p) in theta.iter_mut().zip(&self.params) {
            *t = t.clamp(p.lo.min(p.nominal), p.hi.max(p.nominal));
        }
    }

    /// The plant of parameters `theta` (the draws applied in order, as a member's).
    pub fn plant(&self, theta: &[f64]) -> Result<Zpk> {
        let mut fam = self.family.clone();
        for (p, &v) in self.params.iter().zip(theta) {
            fam = match p.kind {
                Kind::Mode { mode, param } => fam.with_mode(mode, &param.change(v))?,
                Kind::Gain => fam.scaled(v),
            };
        }
        fam.zpk(self.fs)
    }

    /// The values of a population member's parameters (as drawn), in this
    /// set's order; `None` when one is missing.
    pub fn values_of(&self, drawn: &[(ParamId, f64)]) -> Option<Vec<f64>> {
        self.params
            .iter()
            .map(|p| drawn.iter().find(|(n, _)| *n == p.id).map(|(_, v)| *v))
            .collect()
    }
}
