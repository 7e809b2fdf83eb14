//! From a parsed [`Bench`] to a validated [`Study`]: every check names the field.
//!
//! Conventions (written in `presets/TEMPLATE.ron` too):
//! - a complex zero or pole `(re, im)` with `im ≠ 0` stands for the conjugate pair;
//! - gain normalization (`dc_gain`) is applied once, to the nominal; a case that changes a
//!   mode keeps the nominal's numerator and gain (a shifted modal frequency keeps the
//!   mode's residue `K ωₙ²`, i.e. its high-frequency gain, and changes its DC gain);
//! - a continuous modal plant is a sum of modes with signed modal gains;
//! - an extra resonance (`NominalTimes(Resonance(..))`) is the ZOH discretization of
//!   `ω²/(s² + 2ζωs + ω²)`, unit DC gain.

use std::collections::HashSet;

use num_complex::Complex64;

use super::{
    PresetError,
    schema::{
        Bench, CasePlant, Compensator, Factor, MethodSpec, ModeSpec, Plant, SweepKind,
        TrajectorySpec, ZPlane,
    },
};
use crate::{
    error::Error,
    inverse::{Design, DesignOptions, Method},
    lti::{ModalModel, ModalTerm, Tf, Zpk},
    seek::Profile,
    study::{Case, Study, SweepOf},
};

/// Largest model order accepted (poles, or zeros plus delay).
pub const MAX_ORDER: usize = 40;
/// Most sweep points accepted.
pub const MAX_SWEEP_POINTS: usize = 2000;
/// Most cases accepted.
pub const MAX_CASES: usize = 64;

type R<T> = Result<T, PresetError>;

fn invalid(path: impl Into<String>, message: impl Into<String>) -> PresetError {
    PresetError::invalid(path.into(), message.into())
}

fn finite(path: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be a finite number, not {v}")))
    }
}

fn positive(path: &str, v: f64) -> R<f64> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be positive, but is {v}")))
    }
}

/// The nominal plant with what derived cases need to rebuild it.
#[derive(Debug, Clone)]
enum Nominal {
    Discrete,
    ZerosPoles {
        zeros: Vec<Complex64>,
        poles: Vec<Complex64>,
        modes: Vec<ModeSpec>,
        delay: usize,
        gain: f64,
    },
    Modal(ModalParts),
}

/// A modal plant as built: the summed modes, the series factors, gain and delay.
#[derive(Debug, Clone)]
struct ModalParts {
    terms: Vec<ModalTerm>,
    times: Vec<ModalTerm>,
    gain: f64,
    delay: usize,
}

struct Ctx {
    fs: f64,
}

impl Ctx {
    fn t(&self) -> f64 {
        1.0 / self.fs
    }

    fn nyquist(&self) -> f64 {
        self.fs / 2.0
    }

    fn roots(&self, path: &str, list: &[ZPlane]) -> R<Vec<Complex64>> {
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

    fn check_mode(&self, path: &str, m: &ModeSpec) -> R<()> {
        match *m {
            ModeSpec::Rigid { gain } => {
                finite(&format!("{path}.gain"), gain)?;
            }
            ModeSpec::Lag { hz, gain } => {
                positive(&format!("{path}.hz"), hz)?;
                finite(&format!("{path}.gain"), gain)?;
            }
            ModeSpec::Mode { hz, zeta, gain } => {
                positive(&format!("{path}.hz"), hz)?;
                if hz >= self.nyquist() {
                    return Err(invalid(
                        format!("{path}.hz"),
                        format!(
                            "{hz} Hz is at or above the Nyquist frequency ({} Hz at {} Hz \
                             sampling)",
                            self.nyquist(),
                            self.fs
                        ),
                    ));
                }
                finite(&format!("{path}.zeta"), zeta)?;
                if zeta < 0.0 {
                    return Err(invalid(
                        format!("{path}.zeta"),
                        format!("damping ratio must be ≥ 0, but is {zeta}"),
                    ));
                }
                finite(&format!("{path}.gain"), gain)?;
            }
        }
        Ok(())
    }

    /// The z-plane poles of a mode, `z = e^{sT}`.
    fn mode_poles(&self, m: &ModeSpec) -> Vec<Complex64> {
        match *m {
            ModeSpec::Rigid { .. } => vec![Complex64::new(1.0, 0.0); 2],
            ModeSpec::Lag { hz, .. } => {
                vec![Complex64::new(
                    (-std::f64::consts::TAU * hz * self.t()).exp(),
                    0.0,
                )]
            }
            ModeSpec::Mode { hz, zeta, .. } => ModalTerm::resonance(hz, zeta)
                .poles()
                .iter()
                .map(|p| (p * self.t()).exp())
                .collect(),
        }
    }

    fn discrete(&self, path: &str, num: &[f64], den: &[f64]) -> R<Zpk> {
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
        Ok(tf.to_zpk())
    }

    fn order_check(&self, path: &str, g: &Zpk) -> R<()> {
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

    #[allow(clippy::too_many_arguments)]
    fn zeros_poles(
        &self,
        path: &str,
        delay: usize,
        zeros: &[ZPlane],
        poles: &[ZPlane],
        modes: &[ModeSpec],
        dc_gain: Option<f64>,
        gain: Option<f64>,
    ) -> R<(Zpk, Vec<Complex64>, Vec<Complex64>)> {
        let z = self.roots(&format!("{path}.zeros"), zeros)?;
        let mut p = self.roots(&format!("{path}.poles"), poles)?;
        let extra = p.clone();
        for (i, m) in modes.iter().enumerate() {
            let mp = format!("{path}.modes[{i}]");
            self.check_mode(&mp, m)?;
            let (ModeSpec::Rigid { gain: g }
            | ModeSpec::Lag { gain: g, .. }
            | ModeSpec::Mode { gain: g, .. }) = *m;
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
        self.order_check(path, &g)?;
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
                self.normalize(path, &g, dc)?
            }
        };
        if g.gain == 0.0 {
            return Err(invalid(path, "the gain is zero"));
        }
        Ok((g, z, extra))
    }

    /// The gain `k` that gives `g` the DC gain `dc`.
    fn normalize(&self, path: &str, g: &Zpk, dc: f64) -> R<f64> {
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

    fn modal_terms(&self, path: &str, modes: &[ModeSpec], what: &str) -> R<Vec<ModalTerm>> {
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
                self.check_mode(&format!("{path}.{what}[{i}]"), m)?;
                Ok(term(m))
            })
            .collect()
    }

    fn modal_zpk(&self, path: &str, m: &ModalParts) -> R<Zpk> {
        let mut factors = vec![m.terms.clone()];
        factors.extend(m.times.iter().map(|t| vec![*t]));
        let model = ModalModel {
            factors,
            gain: m.gain,
        };
        let g = model
            .zoh(self.t(), m.delay)
            .map_err(|e| invalid(path, e.to_string()))?;
        self.order_check(path, &g)?;
        Ok(g)
    }

    fn modal(
        &self,
        path: &str,
        gain: f64,
        modes: &[ModeSpec],
        times: &[ModeSpec],
        delay: usize,
        dc_gain: Option<f64>,
    ) -> R<(Zpk, ModalParts)> {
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
        let parts = ModalParts {
            terms,
            times,
            gain,
            delay,
        };
        let g = self.modal_zpk(path, &parts)?;
        Ok((g, parts))
    }

    fn nominal(&self, path: &str, p: &Plant) -> R<(Zpk, Nominal)> {
        match p {
            Plant::Discrete { num, den } => {
                let g = self.discrete(path, num, den)?;
                self.order_check(path, &g)?;
                Ok((g, Nominal::Discrete))
            }
            Plant::ZerosPoles {
                delay,
                zeros,
                poles,
                modes,
                dc_gain,
                gain,
            } => {
                let (g, z, extra) =
                    self.zeros_poles(path, *delay, zeros, poles, modes, *dc_gain, *gain)?;
                let built = Nominal::ZerosPoles {
                    zeros: z,
                    poles: extra,
                    modes: modes.clone(),
                    delay: *delay,
                    gain: g.gain,
                };
                Ok((g, built))
            }
            Plant::Modal {
                gain,
                modes,
                times,
                delay,
                dc_gain,
            } => {
                let (g, parts) = self.modal(path, *gain, modes, times, *delay, *dc_gain)?;
                Ok((g, Nominal::Modal(parts)))
            }
        }
    }

    fn factor(&self, path: &str, f: &Factor) -> R<Zpk> {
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
            Factor::Discrete { num, den } => self.discrete(path, num, den),
        }
    }

    fn case(&self, path: &str, nominal: &(Zpk, Nominal), c: &CasePlant) -> R<Zpk> {
        let g = match c {
            CasePlant::Nominal => nominal.0.clone(),
            CasePlant::NominalWithMode {
                mode,
                hz,
                zeta,
                gain,
            } => self.changed_mode(path, &nominal.1, *mode, *hz, *zeta, *gain)?,
            CasePlant::NominalTimes(f) => nominal.0.series(&self.factor(path, f)?),
            CasePlant::Discrete { num, den } => self.discrete(path, num, den)?,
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
        self.order_check(path, &g)?;
        Ok(g)
    }

    fn changed_mode(
        &self,
        path: &str,
        nominal: &Nominal,
        mode: usize,
        hz: Option<f64>,
        zeta: Option<f64>,
        gain: Option<f64>,
    ) -> R<Zpk> {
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
        if hz.is_none() && zeta.is_none() && gain.is_none() {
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
                if gain.is_some() {
                    return Err(invalid(
                        format!("{path}.gain"),
                        "a z-plane nominal's modes are poles only; a modal gain can change in \
                         a Modal nominal",
                    ));
                }
                let mut modes = modes.clone();
                modes[mode] = match modes[mode] {
                    ModeSpec::Lag { hz: h, gain: g } => {
                        if zeta.is_some() {
                            return Err(invalid(
                                format!("{path}.zeta"),
                                "a lag has no damping ratio",
                            ));
                        }
                        ModeSpec::Lag {
                            hz: hz.unwrap_or(h),
                            gain: g,
                        }
                    }
                    ModeSpec::Rigid { .. } => {
                        return Err(invalid(
                            format!("{path}.mode"),
                            "a rigid-body mode has no frequency or damping to change",
                        ));
                    }
                    ModeSpec::Mode {
                        hz: h,
                        zeta: z,
                        gain: g,
                    } => ModeSpec::Mode {
                        hz: hz.unwrap_or(h),
                        zeta: zeta.unwrap_or(z),
                        gain: g,
                    },
                };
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
                *slot = match *slot {
                    ModalTerm::Rigid { gain: g } => {
                        if hz.is_some() || zeta.is_some() {
                            return Err(invalid(
                                format!("{path}.mode"),
                                "a rigid-body mode has no frequency or damping to change",
                            ));
                        }
                        ModalTerm::Rigid {
                            gain: gain.unwrap_or(g),
                        }
                    }
                    ModalTerm::Lag { hz: h, gain: g } => {
                        if zeta.is_some() {
                            return Err(invalid(
                                format!("{path}.zeta"),
                                "a lag has no damping ratio",
                            ));
                        }
                        ModalTerm::Lag {
                            hz: hz.unwrap_or(h),
                            gain: gain.unwrap_or(g),
                        }
                    }
                    ModalTerm::Mode {
                        hz: h,
                        zeta: z,
                        gain: g,
                    } => {
                        let new_hz = hz.unwrap_or(h);
                        // Keep the residue K ωₙ² (the mode's high-frequency gain).
                        let kept = g * (h / new_hz).powi(2);
                        ModalTerm::Mode {
                            hz: new_hz,
                            zeta: zeta.unwrap_or(z),
                            gain: gain.unwrap_or(kept),
                        }
                    }
                };
                self.check_mode(path, &spec(slot))?;
                self.modal_zpk(path, &parts)
            }
        }
    }

    fn compensator(&self, c: &Compensator) -> R<Zpk> {
        let path = "compensator";
        let g = match c {
            Compensator::Discrete { num, den } => self.discrete(path, num, den)?,
            Compensator::ZerosPoles { zeros, poles, gain } => {
                let z = self.roots("compensator.zeros", zeros)?;
                let p = self.roots("compensator.poles", poles)?;
                Zpk::new(z, p, finite("compensator.gain", *gain)?, 0)
            }
            Compensator::Corners {
                gain,
                integrator,
                zeros_hz,
                poles_hz,
            } => {
                let corner = |what: &str, list: &[f64]| -> R<Vec<Complex64>> {
                    list.iter()
                        .enumerate()
                        .map(|(i, &f)| {
                            positive(&format!("compensator.{what}[{i}]"), f)?;
                            Ok(Complex64::new(
                                (-std::f64::consts::TAU * f / self.fs).exp(),
                                0.0,
                            ))
                        })
                        .collect()
                };
                let z = corner("zeros_hz", zeros_hz)?;
                let mut p = corner("poles_hz", poles_hz)?;
                if *integrator {
                    p.insert(0, Complex64::new(1.0, 0.0));
                }
                Zpk::new(z, p, finite("compensator.gain", *gain)?, 0)
            }
        };
        self.order_check(path, &g)?;
        Ok(g)
    }
}

fn coefficients(path: &str, c: &[f64]) -> R<()> {
    if c.is_empty() {
        return Err(invalid(
            path,
            "is empty: a polynomial needs at least one coefficient",
        ));
    }
    for (i, &v) in c.iter().enumerate() {
        finite(&format!("{path}[{i}]"), v)?;
    }
    if c.iter().all(|&v| v == 0.0) {
        return Err(invalid(path, "is all zeros"));
    }
    Ok(())
}

fn term(m: &ModeSpec) -> ModalTerm {
    match *m {
        ModeSpec::Rigid { gain } => ModalTerm::Rigid { gain },
        ModeSpec::Lag { hz, gain } => ModalTerm::Lag { hz, gain },
        ModeSpec::Mode { hz, zeta, gain } => ModalTerm::Mode { hz, zeta, gain },
    }
}

fn spec(t: &ModalTerm) -> ModeSpec {
    match *t {
        ModalTerm::Rigid { gain } => ModeSpec::Rigid { gain },
        ModalTerm::Lag { hz, gain } => ModeSpec::Lag { hz, gain },
        ModalTerm::Mode { hz, zeta, gain } => ModeSpec::Mode { hz, zeta, gain },
    }
}

/// The sweep values `from, from − step, …` down to `to` (inclusive within 1e-9·step).
fn sweep_values(s: &super::schema::SweepSpec) -> R<Vec<f64>> {
    positive("sweep.step", s.step)?;
    positive("sweep.from", s.from)?;
    positive("sweep.to", s.to)?;
    if s.from < s.to {
        return Err(invalid(
            "sweep",
            format!(
                "is inverted: it runs from long to short, so from ({}) must be ≥ to ({})",
                s.from, s.to
            ),
        ));
    }
    let count = ((s.from - s.to) / s.step + 1e-9).floor() + 1.0;
    if count > MAX_SWEEP_POINTS as f64 {
        return Err(invalid(
            "sweep",
            format!("has {count} points, above the limit of {MAX_SWEEP_POINTS}"),
        ));
    }
    Ok((0..count as usize)
        .map(|i| s.from - i as f64 * s.step)
        .collect())
}

/// Validate a bench and build its study.
pub fn build(b: &Bench) -> R<Study> {
    if b.name.trim().is_empty() {
        return Err(invalid("name", "is empty"));
    }
    let fs = positive("sample_rate_hz", b.sample_rate_hz)?;
    let ctx = Ctx { fs };
    let time_unit = match (b.time_unit_samples, b.time_unit_ms) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                "time_unit_samples",
                "give time_unit_samples or time_unit_ms, not both",
            ));
        }
        (None, None) => {
            return Err(invalid(
                "time_unit_samples",
                "missing: give time_unit_samples or time_unit_ms",
            ));
        }
        (Some(s), None) => positive("time_unit_samples", s)?,
        (None, Some(ms)) => positive("time_unit_ms", ms)? * fs / 1000.0,
    };
    finite("settle_band", b.settle_band)?;
    if !(b.settle_band > 0.0 && b.settle_band < 1.0) {
        return Err(invalid(
            "settle_band",
            format!(
                "must be strictly between 0 and 1 (a fraction of the move), but is {}",
                b.settle_band
            ),
        ));
    }
    let (profile, distance) = match b.trajectory {
        TrajectorySpec::BangBang { distance } => (Profile::BangBang, distance),
        TrajectorySpec::MinimumJerk { distance } => (Profile::MinimumJerk, distance),
    };
    finite("trajectory.distance", distance)?;
    if distance == 0.0 {
        return Err(invalid(
            "trajectory.distance",
            "is zero: a seek needs a move",
        ));
    }
    let sweep = sweep_values(&b.sweep)?;
    let radius = finite(
        "inversion.uninvertible_radius",
        b.inversion.uninvertible_radius,
    )?;
    if !(radius > 0.5 && radius <= 1.0) {
        return Err(invalid(
            "inversion.uninvertible_radius",
            format!("must be in (0.5, 1], but is {radius}"),
        ));
    }
    let nominal = ctx.nominal("nominal", &b.nominal)?;
    let comp = ctx.compensator(&b.compensator)?;
    let method = match b.inversion.method {
        MethodSpec::Zpetc => Method::Zpetc,
    };
    let design = Design::new(
        &nominal.0,
        &comp,
        DesignOptions {
            uninvertible_radius: radius,
            method,
        },
    )
    .map_err(|e| {
        let path = match e {
            Error::ZeroAtOne { .. } | Error::MethodUndefined { .. } => "nominal",
            _ => "compensator",
        };
        invalid(path, e.to_string())
    })?;
    if b.cases.is_empty() {
        return Err(invalid(
            "cases",
            "is empty: give at least one true plant (e.g. Nominal)",
        ));
    }
    if b.cases.len() > MAX_CASES {
        return Err(invalid(
            "cases",
            format!(
                "has {} cases, above the limit of {MAX_CASES}",
                b.cases.len()
            ),
        ));
    }
    let mut seen = HashSet::new();
    let mut cases = Vec::with_capacity(b.cases.len());
    for (i, c) in b.cases.iter().enumerate() {
        let path = format!("cases[{i}]");
        if c.name.trim().is_empty() {
            return Err(invalid(format!("{path}.name"), "is empty"));
        }
        if !seen.insert(c.name.clone()) {
            return Err(invalid(
                format!("{path}.name"),
                format!("\"{}\" is already the name of an earlier case", c.name),
            ));
        }
        let plant = ctx.case(&format!("{path}.plant"), &nominal, &c.plant)?;
        cases.push(Case {
            name: c.name.clone(),
            plant,
        });
    }
    Ok(Study {
        name: b.name.clone(),
        fs,
        time_unit,
        design,
        cases,
        profile,
        distance,
        band: b.settle_band,
        sweep,
        sweep_of: match b.sweep.of {
            SweepKind::DesiredSettle => SweepOf::DesiredSettle,
            SweepKind::Duration => SweepOf::Duration,
        },
    })
}
