//! The zero phase error tracking controller (Tomizuka 1987), in causal form.
//!
//! The paper's eq. (5) delayed by `n + d` samples:
//!
//! ```text
//! G†(q) = A(q) · Bu*(q) / ( Bc(q) · Bu(1)² )
//! G(q) · G†(q) = q^d · Bu(q) · Bu*(q) / Bu(1)²     (unit DC gain, zero phase after q^(n+d))
//! ```

use num_complex::Complex64;

use super::{Inverse, Method, Partition};
use crate::{
    error::{Error, Result},
    lti::{Filter, Zpk},
};

/// Tolerance on `|1 − zᵢ|` below which an uninvertible zero counts as sitting at z = 1.
pub const ZERO_AT_ONE_TOL: f64 = 1e-9;

/// The ZPETC inverse of `g` for the given zero partition.
///
/// Errors with [`Error::ZeroAtOne`] when `Bu(1) = 0`.
pub fn zpetc(g: &Zpk, partition: &Partition, what: &str) -> Result<Inverse> {
    check_bu_at_one(partition, what, "ZPETC")?;
    let bu1 = partition.bu_at_one();
    // Bu*(q) = Π (q − zᵢ) = Π(−zᵢ) · Π (1 − q/zᵢ): zeros at 1/zᵢ.
    let star_gain: f64 = partition
        .uninvertible
        .iter()
        .map(|z| -z)
        .product::<Complex64>()
        .re;
    let star_zeros: Vec<Complex64> = partition.uninvertible.iter().map(Complex64::inv).collect();

    // G† = A · Bu* / (Bc · Bu(1)²): zeros at G's poles and at 1/zᵢ, poles at Bc's zeros.
    let mut zeros = g.poles.clone();
    zeros.extend_from_slice(&star_zeros);
    let filter = Zpk::new(
        zeros,
        partition.invertible.clone(),
        star_gain / (partition.gain * bu1 * bu1),
        0,
    );
    // G·G† = q^d · Bu · Bu* / Bu(1)².
    let mut rz = partition.uninvertible.clone();
    rz.extend_from_slice(&star_zeros);
    let residual = Zpk::new(rz, Vec::new(), star_gain / (bu1 * bu1), partition.delay);
    Ok(Inverse {
        method: Method::Zpetc,
        filter: Filter::from_zpk(filter),
        preview: partition.n() + partition.delay,
        residual: Filter::from_zpk(residual),
        partition: partition.clone(),
    })
}

/// [`Error::ZeroAtOne`] when an uninvertible zero sits at z = 1.
pub(crate) fn check_bu_at_one(partition: &Partition, what: &str, method: &str) -> Result<()> {
    if partition.zero_at_one(ZERO_AT_ONE_TOL).is_some() || partition.bu_at_one() == 0.0 {
        return Err(Error::ZeroAtOne {
            what: what.to_string(),
            method: method.to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inverse::DEFAULT_UNINVERTIBLE_RADIUS;
    use approx::assert_relative_eq;

    fn disk_like() -> Zpk {
        let z = Complex64::new(-0.911, 0.556);
        Zpk::new(
            vec![z, z.conj(), Complex64::new(0.4, 0.0)],
            vec![
                Complex64::new(0.96, 0.03),
                Complex64::new(0.96, -0.03),
                Complex64::new(0.2, 0.6),
                Complex64::new(0.2, -0.6),
            ],
            0.01,
            2,
        )
    }

    #[test]
    fn product_is_zero_phase_with_unit_dc_gain() {
        let g = disk_like();
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        let inv = zpetc(&g, &p, "Po").unwrap();
        assert_eq!(inv.preview, 4);
        let fs = 15_000.0;
        for i in 0..100 {
            let f = 1.0 + 7490.0 * f64::from(i) / 99.0;
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs);
            let gg = g.eval_z(z) * inv.filter.eval_z(z) * z.powu(4);
            assert!(
                gg.im.abs() < 1e-12 * gg.norm().max(1e-3),
                "phase at {f} Hz: {gg}"
            );
            let res = inv.residual.eval_z(z) * z.powu(4);
            assert!((res - gg).norm() < 1e-12);
        }
        assert_relative_eq!(
            g.dc_gain() * inv.filter.dc_gain(),
            1.0,
            max_relative = 1e-13
        );
    }

    #[test]
    fn zero_at_one_is_an_error() {
        let g = Zpk::new(vec![Complex64::new(1.0, 0.0)], vec![], 1.0, 1);
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        assert!(matches!(zpetc(&g, &p, "Po"), Err(Error::ZeroAtOne { .. })));
    }
}
