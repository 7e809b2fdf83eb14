//! The compensator, by coefficients, z-plane zeros and poles, or corner frequencies.

use num_complex::Complex64;

use super::{
    R, finite,
    plant::{Ctx, order_check, roots},
    positive,
};
use crate::{lti::Zpk, preset::schema::Compensator};

impl Ctx {
    pub(super) fn compensator(&self, c: &Compensator) -> R<Zpk> {
        let path = "compensator";
        let g = match c {
            Compensator::Discrete(c) => self.discrete(path, c)?,
            Compensator::ZerosPoles { zeros, poles, gain } => {
                let z = roots("compensator.zeros", zeros)?;
                let p = roots("compensator.poles", poles)?;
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
        order_check(path, &g)?;
        Ok(g)
    }
}
