//! Plant models: discrete coefficients, z-plane zeros and poles (and modes mapped by
//! `z = e^{sT}`), continuous modal sums discretized by ZOH, and extra factors.

use num_complex::Complex64;

use super::{MAX_ORDER, R, coefficients, finite, invalid};
use crate::{
    lti::{ContinuousZpk, ModalModel, ModalTerm, Tf, Zpk, roots::Multiple},
    preset::schema::{
        Coefficients, ContinuousSpec, ContinuousZpkSpec, Factor, ModalSpec, ModeSpec, Plant,
        ZPlane, ZerosPolesSpec,
    },
    study::Family,
};

pub(super) struct Ctx {
    pub(super) fs: f64,
    /// What the bench should be told, with the field it concerns.
    pub(super) warnings: std::cell::RefCell<Vec<String>>,
}

/// A multiple root in words: `a 2-fold root at z = 1`.
fn multiple_words(m: &[Multiple], what: &str) -> Option<String> {
    (!m.is_empty()).then(|| {
        let list: Vec<String> = m
            .iter()
            .map(|m| {
                format!(
                    "a {}-fold {what} at z = {}",
                    m.count,
                    crate::error::ZFmt(m.at)
                )
            })
            .collect();
        list.join(", ")
    })
}

pub(super) fn roots(path: &str, list: &[ZPlane]) -> R<Vec<Complex64>> {
    let mut out = Vec::with_capacity(list.len() * 2);
    for (i, &(re, im)) in list.iter().enumerate() {
        let p = format!("{path}[{i}]");
        finite(&p, re)?;
        finite(&p, im)?;
        if im != 0.0 && list[..i].contains(&(re, -im)) {
            return Err(invalid(
                p,
                format!(
                    "({re}, {im}) is the conjugate of an earlier entry; a complex entry \
                     already stands for its conjugate pair, so write the pair once"
                ),
            ));
        }
        let z = Complex64::new(re, im);
        out.push(z);
        if im != 0.0 {
            out.push(z.conj());
        }
    }
    Ok(out)
}

impl Ctx {
    /// A bench context at sample rate `fs`.
    pub(super) fn new(fs: f64) -> Self {
        Self {
            fs,
            warnings: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// Note multiple roots the coefficients at `path` define.
    pub(super) fn warn_multiple(&self, path: &str, zeros: &[Multiple], poles: &[Multiple]) {
        for (m, what) in [(zeros, "zero"), (poles, "pole")] {
            if let Some(w) = multiple_words(m, what) {
                self.warnings.borrow_mut().push(format!(
                    "{path}: {w}: the coefficients define it only as a multiple root (its \
                     copies cannot be told apart), so it is treated as one"
                ));
            }
        }
    }

    /// A model given by coefficients, factored.
    pub(super) fn discrete(&self, path: &str, c: &Coefficients) -> R<Zpk> {
        let (zpk, zeros, poles) = discrete(path, c)?;
        self.warn_multiple(path, &zeros, &poles);
        self.warnings
            .borrow_mut()
            .extend(super::conditioning::warnings(path, c, &zpk, &zeros, &poles));
        Ok(zpk)
    }
}

type Factoring = (Zpk, Vec<Multiple>, Vec<Multiple>);

fn discrete(path: &str, c: &Coefficients) -> R<Factoring> {
    let (num, den) = (&c.num[..], &c.den[..]);
    if num.len() > MAX_ORDER + 1 || den.len() > MAX_ORDER + 1 {
        return Err(invalid(
            path,
            format!(
                "order {} is above the limit of {MAX_ORDER}",
                num.len().max(den.len()) - 1
            ),
        ));
    }
    coefficients(&format!("{path}.num"), num)?;
    coefficients(&format!("{path}.den"), den)?;
    if den[0] == 0.0 {
        return Err(invalid(
            format!("{path}.den[0]"),
            "is zero, so the model is improper (a pure advance); den[0], the z⁰ \
             coefficient, must be nonzero",
        ));
    }
    let tf = Tf::new(num, den, "the model").map_err(|e| invalid(path, e.to_string()))?;
    let f = tf.factor();
    Ok((f.zpk, f.multiple_zeros, f.multiple_poles))
}

pub(super) fn order_check(path: &str, g: &Zpk) -> R<()> {
    if g.order() > MAX_ORDER {
        return Err(invalid(
            path,
            format!("order {} is above the limit of {MAX_ORDER}", g.order()),
        ));
    }
    if !g.is_finite() {
        return Err(invalid(
            path,
            "the model has non-finite zeros, poles or gain",
        ));
    }
    Ok(())
}

/// The gain `k` that gives `g` the DC gain `dc`.
pub(super) fn normalize(path: &str, g: &Zpk, dc: f64) -> R<f64> {
    let unit = g.dc_gain();
    if !unit.is_finite() {
        return Err(invalid(
            format!("{path}.dc_gain"),
            "cannot normalize the DC gain: the model has a pole at z = 1 (an integrator \
             or rigid body); give gain instead",
        ));
    }
    if unit == 0.0 {
        return Err(invalid(
            format!("{path}.dc_gain"),
            "cannot normalize the DC gain: the model has a zero at z = 1; give gain instead",
        ));
    }
    Ok(dc / unit)
}

impl Ctx {
    pub(super) fn t(&self) -> f64 {
        1.0 / self.fs
    }

    pub(super) fn check_mode(&self, path: &str, m: &ModeSpec) -> R<()> {
        self.check_mode_with(path, m, false)
    }

    /// [`Ctx::check_mode`] for a continuous (modal) plant's mode: above Nyquist allowed.
    pub(super) fn check_modal_mode(&self, path: &str, m: &ModeSpec) -> R<()> {
        self.check_mode_with(path, m, true)
    }

    fn check_mode_with(&self, path: &str, m: &ModeSpec, continuous: bool) -> R<()> {
        if let ModeSpec::Residue { hz, zeta, gain } = *m {
            finite(&format!("{path}.hz"), hz)?;
            finite(&format!("{path}.zeta"), zeta)?;
            finite(&format!("{path}.gain"), gain)?;
            if hz == 0.0 && zeta != 0.0 {
                return Err(invalid(
                    format!("{path}.zeta"),
                    format!(
                        "is {zeta}, but hz: 0 is the rigid body g/s², which has no damping; \
                         write zeta: 0 (or give the mode its frequency)"
                    ),
                ));
            }
        }
        // The core's rule (the same one mode changes and population draws meet).
        crate::family::check_mode_with(&term(m), self.fs, continuous)
            .map_err(|e| invalid(format!("{path}.{}", e.field), e.message))
    }

    /// The z-plane poles of a mode, `z = e^{sT}`.
    pub(super) fn mode_poles(&self, m: &ModeSpec) -> Vec<Complex64> {
        match *m {
            ModeSpec::Rigid { .. } => vec![Complex64::new(1.0, 0.0); 2],
            ModeSpec::Lag { hz, .. } => {
                vec![Complex64::new(
                    (-std::f64::consts::TAU * hz * self.t()).exp(),
                    0.0,
                )]
            }
            ModeSpec::Mode { hz, zeta, .. } | ModeSpec::Residue { hz, zeta, .. } => {
                if hz == 0.0 {
                    return vec![Complex64::new(1.0, 0.0); 2];
                }
                ModalTerm::resonance(hz, zeta)
                    .poles()
                    .iter()
                    .map(|p| (p * self.t()).exp())
                    .collect()
            }
        }
    }

    /// A z-plane model (`ZerosPoles`) and its family.
    pub(super) fn zeros_poles(&self, path: &str, spec: &ZerosPolesSpec) -> R<(Zpk, Family)> {
        let ZerosPolesSpec {
            delay,
            ref zeros,
            ref poles,
            ref modes,
            dc_gain,
            gain,
        } = *spec;
        let z = roots(&format!("{path}.zeros"), zeros)?;
        let mut p = roots(&format!("{path}.poles"), poles)?;
        let extra = p.clone();
        for (i, m) in modes.iter().enumerate() {
            let mp = format!("{path}.modes[{i}]");
            self.check_mode(&mp, m)?;
            if let ModeSpec::Residue { .. } = m {
                return Err(invalid(
                    mp,
                    "a z-plane model's modes are poles only; Residue modes (which carry a \
                     gain) belong to Modal plants — write Mode(hz: …, zeta: …) here",
                ));
            }
            let (ModeSpec::Rigid { gain: g }
            | ModeSpec::Lag { gain: g, .. }
            | ModeSpec::Mode { gain: g, .. }
            | ModeSpec::Residue { gain: g, .. }) = *m;
            {
                if g != 1.0 {
                    return Err(invalid(
                        format!("{mp}.gain"),
                        "a z-plane model's modes are poles only; the model's gain is dc_gain \
                         or gain (modal gains belong to Modal plants)",
                    ));
                }
            }
            p.extend(self.mode_poles(m));
        }
        let mut g = Zpk::new(z.clone(), p, 1.0, delay);
        order_check(path, &g)?;
        g.gain = match (dc_gain, gain) {
            (Some(_), Some(_)) => {
                return Err(invalid(path, "give either dc_gain or gain, not both"));
            }
            (None, None) => {
                return Err(invalid(path, "needs dc_gain (e.g. dc_gain: 1.0) or gain"));
            }
            (None, Some(k)) => finite(&format!("{path}.gain"), k)?,
            (Some(dc), None) => {
                finite(&format!("{path}.dc_gain"), dc)?;
                normalize(path, &g, dc)?
            }
        };
        if g.gain == 0.0 {
            return Err(invalid(path, "the gain is zero"));
        }
        let family = Family::ZPlane {
            zeros: z,
            poles: extra,
            modes: modes.iter().map(term).collect(),
            gain: g.gain,
            delay,
        };
        Ok((g, family))
    }

    /// The modes of a modal plant (`modes` or `times`), checked.
    pub(super) fn modal_terms(
        &self,
        path: &str,
        modes: &[ModeSpec],
        what: &str,
    ) -> R<Vec<ModalTerm>> {
        if 2 * modes.len() > MAX_ORDER {
            return Err(invalid(
                format!("{path}.{what}"),
                format!(
                    "order {} is above the limit of {MAX_ORDER}",
                    2 * modes.len()
                ),
            ));
        }
        modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                self.check_modal_mode(&format!("{path}.{what}[{i}]"), m)?;
                Ok(term(m))
            })
            .collect()
    }

    /// The discrete model of a family, checked.
    pub(super) fn family_zpk(&self, path: &str, f: &Family) -> R<Zpk> {
        let d = f
            .discretize(self.fs)
            .map_err(|e| invalid(path, e.to_string()))?;
        self.warn_multiple(path, &d.multiple_zeros, &[]);
        order_check(path, &d.zpk)?;
        Ok(d.zpk)
    }

    /// A continuous modal plant (`Modal`) and its family.
    pub(super) fn modal(&self, path: &str, spec: &ModalSpec) -> R<(Zpk, Family)> {
        let ModalSpec {
            gain,
            ref modes,
            ref times,
            delay,
            input_delay_s,
            dc_gain,
        } = *spec;
        let input_delay = self.input_delay(path, input_delay_s)?;
        finite(&format!("{path}.gain"), gain)?;
        if modes.is_empty() {
            return Err(invalid(format!("{path}.modes"), "needs at least one mode"));
        }
        let terms = self.modal_terms(path, modes, "modes")?;
        let times = self.modal_terms(path, times, "times")?;
        let gain = match dc_gain {
            None => gain,
            Some(dc) => {
                finite(&format!("{path}.dc_gain"), dc)?;
                let rigid = |t: &ModalTerm| matches!(t, ModalTerm::Rigid { .. });
                if terms.iter().any(rigid) || times.iter().any(rigid) {
                    return Err(invalid(
                        format!("{path}.dc_gain"),
                        "cannot normalize the DC gain of a plant with a rigid-body mode \
                         (its DC gain is infinite); give gain instead",
                    ));
                }
                let dc_of = |t: &ModalTerm| match *t {
                    ModalTerm::Mode { gain, .. } | ModalTerm::Lag { gain, .. } => gain,
                    ModalTerm::Rigid { .. } => 0.0,
                };
                let unit =
                    terms.iter().map(dc_of).sum::<f64>() * times.iter().map(dc_of).product::<f64>();
                if unit == 0.0 {
                    return Err(invalid(
                        format!("{path}.dc_gain"),
                        "cannot normalize: the modal gains give a zero DC gain",
                    ));
                }
                gain * dc / unit
            }
        };
        if gain == 0.0 {
            return Err(invalid(format!("{path}.gain"), "the gain is zero"));
        }
        let family = Family::Modal {
            terms,
            times,
            gain,
            delay,
            input_delay,
        };
        let g = self.family_zpk(path, &family)?;
        Ok((g, family))
    }

    /// An input delay in seconds, checked: finite, ≥ 0, at most the order limit in samples.
    pub(super) fn input_delay(&self, path: &str, seconds: f64) -> R<f64> {
        let p = format!("{path}.input_delay_s");
        finite(&p, seconds)?;
        if seconds < 0.0 {
            return Err(invalid(
                p,
                format!("is {seconds} s; a delay cannot be negative (an advance is not causal)"),
            ));
        }
        if seconds * self.fs > MAX_ORDER as f64 {
            return Err(invalid(
                p,
                format!(
                    "is {} samples at {} Hz, above the limit of {MAX_ORDER}",
                    crate::error::Short(seconds * self.fs),
                    crate::error::Short(self.fs)
                ),
            ));
        }
        Ok(seconds)
    }

    /// A continuous transfer function (`Continuous` or `ContinuousZpk`) and its family.
    pub(super) fn continuous(
        &self,
        path: &str,
        model: std::result::Result<ContinuousZpk, crate::error::Error>,
        delay: usize,
        input_delay_s: f64,
    ) -> R<(Zpk, Family)> {
        let model = model.map_err(|e| invalid(path, e.to_string()))?;
        if model.poles.len() > MAX_ORDER {
            return Err(invalid(
                path,
                format!(
                    "order {} is above the limit of {MAX_ORDER}",
                    model.poles.len()
                ),
            ));
        }
        if delay > MAX_ORDER {
            return Err(invalid(
                format!("{path}.delay"),
                format!("delay {delay} is above the limit of {MAX_ORDER}"),
            ));
        }
        // A root far beyond the sample rate is only a static gain to the ZOH, and its
        // product with the others leaves the range of double precision (a pole at
        // −1e300 underflowed the sampled numerator to zeros).
        let limit = crate::limits::MAX_ROOT_SAMPLE_RATIO * 2.0 * std::f64::consts::PI * self.fs;
        for (what, roots) in [("zero", &model.zeros), ("pole", &model.poles)] {
            if let Some(r) = roots.iter().find(|r| r.norm() > limit) {
                return Err(invalid(
                    path,
                    format!(
                        "has a {what} at s = {} rad/s, more than {} times the sample rate's \
                         2π·fs = {} rad/s; the hold sees only its static gain, so write that \
                         gain instead of the {what}",
                        crate::error::Short(r.re).to_string()
                            + &if r.im == 0.0 {
                                String::new()
                            } else {
                                format!(" ± {}j", crate::error::Short(r.im.abs()))
                            },
                        crate::error::Short(crate::limits::MAX_ROOT_SAMPLE_RATIO),
                        format_args!("{:.1}", 2.0 * std::f64::consts::PI * self.fs)
                    ),
                ));
            }
        }
        let input_delay = self.input_delay(path, input_delay_s)?;
        let family = Family::Continuous {
            model,
            delay,
            input_delay,
        };
        let g = self.family_zpk(path, &family)?;
        Ok((g, family))
    }

    /// `Continuous(num, den)`.
    pub(super) fn continuous_tf(&self, path: &str, c: &ContinuousSpec) -> R<(Zpk, Family)> {
        if c.num.len() > MAX_ORDER + 1 || c.den.len() > MAX_ORDER + 1 {
            return Err(invalid(
                path,
                format!(
                    "order {} is above the limit of {MAX_ORDER}",
                    c.num.len().max(c.den.len()) - 1
                ),
            ));
        }
        coefficients(&format!("{path}.num"), &c.num)?;
        coefficients(&format!("{path}.den"), &c.den)?;
        self.continuous(
            path,
            ContinuousZpk::from_coefficients(&c.num, &c.den),
            c.delay,
            c.input_delay_s,
        )
    }

    /// `ContinuousZpk(zeros, poles, gain)`.
    pub(super) fn continuous_zpk(&self, path: &str, c: &ContinuousZpkSpec) -> R<(Zpk, Family)> {
        let z = roots(&format!("{path}.zeros"), &c.zeros)?;
        let p = roots(&format!("{path}.poles"), &c.poles)?;
        finite(&format!("{path}.gain"), c.gain)?;
        if c.gain == 0.0 {
            return Err(invalid(format!("{path}.gain"), "the gain is zero"));
        }
        if p.is_empty() {
            return Err(invalid(
                format!("{path}.poles"),
                "needs at least one pole (a pure gain is NominalTimes(Gain(..)) or a Discrete \
                 model)",
            ));
        }
        if z.len() > p.len() {
            return Err(invalid(
                format!("{path}.zeros"),
                format!(
                    "{} zeros and {} poles: the model is improper (more zeros than poles); a \
                     physical plant rolls off",
                    z.len(),
                    p.len()
                ),
            ));
        }
        self.continuous(
            path,
            ContinuousZpk::new(z, p, c.gain),
            c.delay,
            c.input_delay_s,
        )
    }

    pub(super) fn nominal(&self, path: &str, p: &Plant) -> R<(Zpk, Family)> {
        match p {
            Plant::Continuous(c) => self.continuous_tf(path, c),
            Plant::ContinuousZpk(c) => self.continuous_zpk(path, c),
            Plant::Discrete(c) => {
                let g = self.discrete(path, c)?;
                order_check(path, &g)?;
                Ok((g.clone(), Family::Discrete(g)))
            }
            Plant::ZerosPoles(spec) => self.zeros_poles(path, spec),
            Plant::Modal(spec) => self.modal(path, spec),
        }
    }

    pub(super) fn factor(&self, path: &str, f: &Factor) -> R<Zpk> {
        match f {
            Factor::Resonance { hz, zeta } => {
                let m = ModeSpec::Mode {
                    hz: *hz,
                    zeta: *zeta,
                    gain: 1.0,
                };
                self.check_mode(path, &m)?;
                ModalModel::sum(vec![ModalTerm::resonance(*hz, *zeta)])
                    .zoh(self.t(), 0)
                    .map_err(|e| invalid(path, e.to_string()))
            }
            Factor::Gain(k) => {
                finite(path, *k)?;
                if *k == 0.0 {
                    return Err(invalid(path, "a zero gain leaves no plant"));
                }
                Ok(Zpk::gain_only(*k))
            }
            Factor::Delay(d) => {
                if *d > MAX_ORDER {
                    return Err(invalid(
                        path,
                        format!("delay {d} is above the limit of {MAX_ORDER}"),
                    ));
                }
                Ok(Zpk::pure_delay(*d))
            }
            Factor::Discrete(c) => self.discrete(path, c),
        }
    }
}

pub(super) fn term(m: &ModeSpec) -> ModalTerm {
    match *m {
        // g/(s² + 2ζωs + ω²) = (g/ω²)·ω²/(s² + 2ζωs + ω²); hz = 0 is g/s².
        ModeSpec::Rigid { gain } | ModeSpec::Residue { hz: 0.0, gain, .. } => {
            ModalTerm::Rigid { gain }
        }
        ModeSpec::Lag { hz, gain } => ModalTerm::Lag { hz, gain },
        ModeSpec::Mode { hz, zeta, gain } => ModalTerm::Mode { hz, zeta, gain },
        ModeSpec::Residue { hz, zeta, gain } => {
            let w = std::f64::consts::TAU * hz;
            ModalTerm::Mode {
                hz,
                zeta,
                gain: gain / (w * w),
            }
        }
    }
}
