//! What a population draws and how a member is drawn.
//!
//! Draws are reproducible on every platform: member `i` uses `ChaCha8` seeded with the
//! preset's seed on stream `i`, so a member does not depend on how many others are drawn
//! or on the order threads run in. A drawn member is the physical plant: the nominal's
//! gain normalization is kept, never redone (DESIGN §3).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};

use crate::{
    error::{Error, Result},
    family::{Family, ModeChange, ParamId},
    lti::{ModalModel, ModalTerm, Zpk},
};

/// Attempts at a bounded normal draw before falling back to the mean. Files must give
/// a window holding at least 1 % of the distribution, so all of them fail with
/// probability below 0.99^10000 ≈ 2e-44.
const NORMAL_ATTEMPTS: usize = 10_000;

/// A distribution of one physical parameter (also the bench file's spelling of it:
/// `Uniform(lo: …, hi: …)`, `Normal(mean: …, sd: …, lo: …, hi: …)`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal with mean and standard deviation, redrawn until inside `[lo, hi]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Distribution {
    /// One draw.
    pub fn sample(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Distribution::Uniform { lo, hi } => lo + (hi - lo) * rng.random::<f64>(),
            Distribution::Normal { mean, sd, lo, hi } => {
                for _ in 0..NORMAL_ATTEMPTS {
                    let z: f64 = StandardNormal.sample(rng);
                    let v = mean + sd * z;
                    if (lo..=hi).contains(&v) {
                        return v;
                    }
                }
                mean.clamp(lo, hi)
            }
        }
    }

    /// The probability a draw of the unbounded distribution lands inside `[lo, hi]`
    /// (1 for a uniform).
    pub fn probability_inside(&self) -> f64 {
        match *self {
            Distribution::Uniform { .. } => 1.0,
            Distribution::Normal { mean, sd, lo, hi } => {
                let phi = |x: f64| 0.5 * (1.0 + erf((x - mean) / (sd * std::f64::consts::SQRT_2)));
                (phi(hi) - phi(lo)).max(0.0)
            }
        }
    }

    /// The bounds `[lo, hi]`.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::Normal { lo, hi, .. } => (lo, hi),
        }
    }
}

/// The error function to 1.5e-7 (Abramowitz & Stegun 7.1.26): enough to tell whether a
/// bounded normal can be drawn from.
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x < 0.0 { -y } else { y }
}

/// Which parameter of a nominal mode a draw changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeParam {
    /// Natural frequency, Hz (the mode's residue kept).
    Hz,
    /// Damping ratio.
    Zeta,
    /// Modal (DC) gain.
    Gain,
}

impl ModeParam {
    /// Lower-case name: `hz`, `zeta`, `gain`.
    pub fn key(self) -> &'static str {
        match self {
            ModeParam::Hz => "hz",
            ModeParam::Zeta => "zeta",
            ModeParam::Gain => "gain",
        }
    }

    /// The change that sets this parameter to `v`.
    pub fn change(self, v: f64) -> ModeChange {
        let mut c = ModeChange::default();
        match self {
            ModeParam::Hz => c.hz = Some(v),
            ModeParam::Zeta => c.zeta = Some(v),
            ModeParam::Gain => c.gain = Some(v),
        }
        c
    }
}

/// What a population draws, applied in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Draw {
    /// One parameter of a nominal mode.
    Mode {
        /// Mode index.
        mode: usize,
        /// Which parameter.
        param: ModeParam,
        /// Its distribution.
        dist: Distribution,
    },
    /// A multiplier on the overall gain.
    Gain(Distribution),
    /// An extra unmodeled resonance (ZOH of `ω²/(s² + 2ζωs + ω²)`).
    Resonance {
        /// Hz.
        hz: Distribution,
        /// ζ.
        zeta: Distribution,
    },
    /// Extra delay samples, uniform on `[min, max]`.
    Delay {
        /// Fewest.
        min: usize,
        /// Most.
        max: usize,
    },
}

/// A population around the nominal.
#[derive(Debug, Clone, PartialEq)]
pub struct Population {
    /// Members.
    pub count: usize,
    /// Generator seed.
    pub seed: u64,
    /// Draws, applied in order to each member.
    pub draws: Vec<Draw>,
    /// Or a table of variants: member `i` is row `i` of it (no draws then).
    pub variants: Option<super::variants::Variants>,
    /// The plant the population varies when it is not the nominal (a benchmark's
    /// full-order model around a reduced nominal).
    pub base: Option<Family>,
}

/// One drawn member.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Index (also its generator stream).
    pub index: usize,
    /// What was drawn.
    pub params: Vec<(ParamId, f64)>,
    /// The plant, or why the draw gives none.
    pub plant: Result<Zpk>,
}

impl Population {
    /// What member `index` draws, without building its plant (as [`Population::member`]
    /// names them): for checking a recorded member against the seed.
    pub fn params(&self, index: usize) -> Vec<(ParamId, f64)> {
        if let Some(v) = &self.variants {
            return v.params(index);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index as u64);
        let mut params = Vec::with_capacity(self.draws.len());
        for d in &self.draws {
            sample(d, &mut rng, &mut params);
        }
        params
    }

    /// Member `index`'s physical description, drawn around `family` at sample rate `fs`:
    /// what a member needs for a continuous model (the between-sample judge, final-state
    /// control). A member whose draws add a discrete factor (an unmodeled resonance or a
    /// delay) has none, and says so.
    pub fn member_family(&self, index: usize, family: &Family, fs: f64) -> Result<Family> {
        let family = self.base.as_ref().unwrap_or(family);
        if let Some(v) = &self.variants {
            return v.apply(index, family);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index as u64);
        let mut fam = family.clone();
        let mut extra = Zpk::gain_only(1.0);
        let mut params = Vec::with_capacity(self.draws.len());
        for d in &self.draws {
            draw_one(d, &mut rng, &mut fam, &mut extra, &mut params, fs)?;
        }
        if !(extra.zeros.is_empty() && extra.poles.is_empty() && extra.delay == 0) {
            return Err(Error::Invalid {
                what: format!("population member #{index}"),
                why: "its draws add a discrete factor (an unmodeled resonance or a delay), \
                      which has no continuous model"
                    .into(),
            });
        }
        Ok(fam.scaled(extra.gain))
    }

    /// Member `index`, drawn around `family` at sample rate `fs`.
    pub fn member(&self, index: usize, family: &Family, fs: f64) -> Member {
        let family = self.base.as_ref().unwrap_or(family);
        if let Some(v) = &self.variants {
            return Member {
                index,
                params: v.params(index),
                plant: v.apply(index, family).and_then(|f| f.zpk(fs)),
            };
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index as u64);
        let mut fam = family.clone();
        let mut extra = Zpk::gain_only(1.0);
        let mut params = Vec::with_capacity(self.draws.len());
        let mut first_error = None;
        for d in &self.draws {
            let step = draw_one(d, &mut rng, &mut fam, &mut extra, &mut params, fs);
            if let Err(e) = step {
                first_error.get_or_insert(e);
            }
        }
        let plant = match first_error {
            Some(e) => Err(e),
            None => fam.zpk(fs).map(|g| g.series(&extra)),
        };
        Member {
            index,
            params,
            plant,
        }
    }
}

/// The values one draw takes for a member: the generator's part of a draw, apart from
/// what it changes, so that a member's parameters can be redrawn without its plant.
enum Sampled {
    Value(f64),
    Pair(f64, f64),
    Delay(usize),
}

/// Draw `d`'s values from `rng` and name them into `params`.
fn sample(d: &Draw, rng: &mut ChaCha8Rng, params: &mut Vec<(ParamId, f64)>) -> Sampled {
    match d {
        Draw::Mode { mode, param, dist } => {
            let v = dist.sample(rng);
            params.push((
                ParamId::Mode {
                    mode: *mode,
                    param: *param,
                },
                v,
            ));
            Sampled::Value(v)
        }
        Draw::Gain(dist) => {
            let v = dist.sample(rng);
            params.push((ParamId::Gain, v));
            Sampled::Value(v)
        }
        Draw::Resonance { hz, zeta } => {
            let (h, z) = (hz.sample(rng), zeta.sample(rng));
            params.push((ParamId::ResonanceHz, h));
            params.push((ParamId::ResonanceZeta, z));
            Sampled::Pair(h, z)
        }
        Draw::Delay { min, max } => {
            let k = rng.random_range(*min as u64..=*max as u64) as usize;
            params.push((ParamId::Delay, k as f64));
            Sampled::Delay(k)
        }
    }
}

/// Apply one draw's values to the member's family (mode changes, gain) or its extra
/// factors.
fn apply(d: &Draw, s: &Sampled, fam: &mut Family, extra: &mut Zpk, fs: f64) -> Result<()> {
    match (d, s) {
        (Draw::Mode { mode, param, .. }, &Sampled::Value(v)) => {
            *fam = fam.with_mode(*mode, &param.change(v))?;
        }
        (Draw::Gain(_), &Sampled::Value(v)) => *fam = fam.scaled(v),
        (Draw::Resonance { .. }, &Sampled::Pair(h, z)) => {
            let r = ModalModel::sum(vec![ModalTerm::resonance(h, z)]).zoh(1.0 / fs, 0)?;
            *extra = extra.series(&r);
        }
        (Draw::Delay { .. }, &Sampled::Delay(k)) => extra.delay += k,
        _ => {}
    }
    Ok(())
}

/// Apply one draw to the member's family (mode changes, gain) or its extra factors.
fn draw_one(
    d: &Draw,
    rng: &mut ChaCha8Rng,
    fam: &mut Family,
    extra: &mut Zpk,
    params: &mut Vec<(ParamId, f64)>,
    fs: f64,
) -> Result<()> {
    let s = sample(d, rng, params);
    apply(d, &s, fam, extra, fs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_reproducible_and_order_free() {
        let pop = Population {
            count: 10,
            seed: 42,
            draws: vec![Draw::Gain(Distribution::Uniform { lo: 0.5, hi: 1.5 })],
            variants: None,
            base: None,
        };
        let fam = Family::Discrete(Zpk::new(vec![], vec![], 1.0, 1));
        let a = pop.member(7, &fam, 1000.0);
        let b = pop.member(7, &fam, 1000.0);
        assert_eq!(a, b);
        assert_ne!(pop.member(3, &fam, 1000.0).params, a.params);
        assert_eq!(pop.params(7), a.params, "redrawn without the plant");
        let g = a.params[0].1;
        assert!((0.5..=1.5).contains(&g));
    }
}
