//! The compensator, by coefficients, z-plane zeros and poles, or corner frequencies.

use num_complex::Complex64;

use super::{
    R, finite, invalid,
    plant::{Ctx, normalize, order_check, roots},
    positive,
};
use crate::{lti::Zpk, preset::schema::Compensator};

impl Ctx {
    pub(super) fn compensator(&self, c: &Compensator) -> R<Zpk> {
        self.compensator_at("compensator", c)
    }

    fn compensator_at(&self, path: &str, c: &Compensator) -> R<Zpk> {
        let g = match c {
            Compensator::Series(stages) => {
                if stages.is_empty() {
                    return Err(invalid(path, "Series needs at least one stage"));
                }
                let mut g = Zpk::gain_only(1.0);
                for (i, st) in stages.iter().enumerate() {
                    g = g.series(&self.compensator_at(&format!("{path}[{i}]"), st)?);
                }
                g
            }
            Compensator::Notch {
                hz,
                depth_db,
                width,
            } => self.notch(path, *hz, *depth_db, *width)?,
            Compensator::LowPass { hz, zeta } => self.low_pass(path, *hz, *zeta)?,
            Compensator::Discrete(c) => self.discrete(path, c)?,
            Compensator::ZerosPoles { zeros, poles, gain } => {
                let z = roots(&format!("{path}.zeros"), zeros)?;
                let p = roots(&format!("{path}.poles"), poles)?;
                Zpk::new(z, p, finite(&format!("{path}.gain"), *gain)?, 0)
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
                            positive(&format!("{path}.{what}[{i}]"), f)?;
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
                Zpk::new(z, p, finite(&format!("{path}.gain"), *gain)?, 0)
            }
        };
        order_check(path, &g)?;
        Ok(g)
    }

    /// A frequency below Nyquist, positive.
    fn below_nyquist(&self, p: &str, hz: f64) -> R<f64> {
        positive(p, hz)?;
        let nyquist = self.fs / 2.0;
        if hz >= nyquist {
            return Err(invalid(
                p,
                format!(
                    "is {hz} Hz, at or above Nyquist ({} Hz)",
                    crate::error::Short(nyquist)
                ),
            ));
        }
        Ok(hz)
    }

    /// The pole pair (or two real poles) of `ω²/(s² + 2ζωs + ω²)` mapped by `z = e^{sT}`.
    fn pair(&self, hz: f64, zeta: f64) -> Vec<Complex64> {
        let w = std::f64::consts::TAU * hz;
        if zeta >= 1.0 {
            // Two real poles: −ζω ± ω√(ζ² − 1).
            let r = w * (zeta * zeta - 1.0).sqrt();
            return vec![
                Complex64::new(((-zeta * w - r) / self.fs).exp(), 0.0),
                Complex64::new(((-zeta * w + r) / self.fs).exp(), 0.0),
            ];
        }
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let z = (Complex64::new(-zeta * w, wd) / self.fs).exp();
        vec![z, z.conj()]
    }

    /// `g` scaled to unit DC gain.
    fn unit_dc(path: &str, g: Zpk) -> R<Zpk> {
        let k = normalize(path, &g, 1.0)?;
        Ok(Zpk { gain: k, ..g })
    }

    /// A notch filter (see [`Compensator::Notch`]).
    fn notch(&self, path: &str, hz: f64, depth_db: f64, width: f64) -> R<Zpk> {
        let hz = self.below_nyquist(&format!("{path}.hz"), hz)?;
        finite(&format!("{path}.depth_db"), depth_db)?;
        if depth_db >= 0.0 {
            return Err(invalid(
                format!("{path}.depth_db"),
                format!("is {depth_db} dB; a notch's depth is negative (e.g. -20)"),
            ));
        }
        positive(&format!("{path}.width"), width)?;
        if width >= 1.0 {
            return Err(invalid(
                format!("{path}.width"),
                format!("is {width}; the notch's pole damping must be below 1"),
            ));
        }
        let zeta_z = width * 10f64.powf(depth_db / 20.0);
        Self::unit_dc(
            path,
            Zpk::new(self.pair(hz, zeta_z), self.pair(hz, width), 1.0, 0),
        )
    }

    /// A second-order low-pass (see [`Compensator::LowPass`]).
    fn low_pass(&self, path: &str, hz: f64, zeta: f64) -> R<Zpk> {
        let hz = self.below_nyquist(&format!("{path}.hz"), hz)?;
        positive(&format!("{path}.zeta"), zeta)?;
        // No zeros: the closed-loop inverse inverts the compensator's zeros, so they must
        // lie inside the unit circle (z = −1 would not).
        Self::unit_dc(path, Zpk::new(vec![], self.pair(hz, zeta), 1.0, 0))
    }
}
