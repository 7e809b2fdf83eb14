//! Zero partition `B = Bc · Bu` (the paper's eq. 3–4).
//!
//! `Bu(q) = Π (1 − zᵢ q)` holds the zeros that must not be cancelled (constant term 1,
//! i.e. monic in z); `Bc` holds the rest and the gain. A zero is uninvertible when
//! `|zᵢ| ≥ ρ`, with `ρ = 1 − 1e-9` by default: a zero *on* the circle (the z = −1 sampling
//! zero of a ZOH double integrator) must never be inverted, and rounding puts it on either
//! side.

use num_complex::Complex64;

use crate::lti::{Poly, Zpk};

/// The default uninvertible radius `ρ = 1 − 1e-9`.
pub const DEFAULT_UNINVERTIBLE_RADIUS: f64 = 1.0 - 1e-9;

/// A model's numerator split into invertible and uninvertible parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Zeros in `Bu` (`|z| ≥ ρ`), conjugates paired.
    pub uninvertible: Vec<Complex64>,
    /// Zeros in `Bc`.
    pub invertible: Vec<Complex64>,
    /// The radius `ρ` used.
    pub radius: f64,
    /// The model's gain `k` (carried by `Bc`).
    pub gain: f64,
    /// The model's delay `d`.
    pub delay: usize,
}

impl Partition {
    /// Partition the zeros of `g` at radius `ρ`.
    pub fn of(g: &Zpk, radius: f64) -> Self {
        let (uninvertible, invertible) = g.zeros.iter().partition(|z| z.norm() >= radius);
        Self {
            uninvertible,
            invertible,
            radius,
            gain: g.gain,
            delay: g.delay,
        }
    }

    /// `n = deg Bu`.
    pub fn n(&self) -> usize {
        self.uninvertible.len()
    }

    /// `d`, the pure delay.
    pub fn d(&self) -> usize {
        self.delay
    }

    /// `Bu(q) = Π (1 − zᵢ q)`.
    pub fn bu(&self) -> Poly {
        Poly::from_reciprocal_roots(&self.uninvertible)
    }

    /// `Bu*(q) = qⁿ Bu(1/q)` (eq. 6), `Bu`'s coefficients reversed.
    pub fn bu_star(&self) -> Poly {
        let mut c = self.bu().coeffs().to_vec();
        c.resize(self.n() + 1, 0.0);
        c.reverse();
        Poly::new(c)
    }

    /// `Bc(q) = k Π (1 − zⱼ q)` over the invertible zeros.
    pub fn bc(&self) -> Poly {
        Poly::from_reciprocal_roots(&self.invertible).scale(self.gain)
    }

    /// `Bu(1) = Π (1 − zᵢ)`, computed from the factors.
    pub fn bu_at_one(&self) -> f64 {
        self.uninvertible
            .iter()
            .map(|z| Complex64::new(1.0, 0.0) - z)
            .product::<Complex64>()
            .re
    }

    /// The uninvertible zero closest to `z = 1`, if it is within `tol` of it.
    pub fn zero_at_one(&self, tol: f64) -> Option<Complex64> {
        self.uninvertible
            .iter()
            .copied()
            .find(|z| (z - Complex64::new(1.0, 0.0)).norm() <= tol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn disk_drive_zeros_are_uninvertible() {
        let z = Complex64::new(-0.911, 0.556);
        let g = Zpk::new(vec![z, z.conj(), Complex64::new(0.3, 0.0)], vec![], 2.0, 2);
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        assert_eq!(p.n(), 2);
        assert_eq!(p.d(), 2);
        assert_relative_eq!(p.bu().coeff(1), 1.822, max_relative = 1e-14);
        assert_relative_eq!(p.bu_star().coeff(0), 1.139_057, max_relative = 1e-14);
        assert_relative_eq!(p.bu_at_one(), 3.961_057, max_relative = 1e-14);
        assert_eq!(p.bc().coeffs(), &[2.0, -0.6]);
    }

    #[test]
    fn a_zero_on_the_circle_is_never_inverted() {
        for eps in [-1e-12, 0.0, 1e-12] {
            let g = Zpk::new(vec![Complex64::new(-1.0 + eps, 0.0)], vec![], 1.0, 1);
            assert_eq!(Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS).n(), 1);
        }
        let g = Zpk::new(vec![Complex64::new(0.995, 0.0)], vec![], 1.0, 1);
        assert_eq!(Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS).n(), 0);
        assert_eq!(Partition::of(&g, 0.99).n(), 1);
    }
}
