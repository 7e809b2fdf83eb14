//! Double-double arithmetic (≈ 32 significant digits): a value is `hi + lo` with
//! `|lo| ≤ ulp(hi)/2`, every operation built from error-free transformations (Knuth's
//! two-sum, the fused multiply-add two-product; Hida, Li & Bailey 2001).
//!
//! The core uses it where double precision is not enough to *evaluate*, never to store:
//! polynomials near clustered roots (their roots are refined against a residual computed
//! here), and a ZOH numerator whose zeros crowd z = 1 (its coefficients are formed here
//! from Markov parameters of a double-double matrix exponential).

use std::ops::{Add, Div, Mul, Neg, Sub};

use num_complex::Complex64;

/// A double-double number `hi + lo`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dd {
    /// The leading part.
    pub hi: f64,
    /// The trailing part, `|lo| ≤ ulp(hi)/2`.
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    /// Zero.
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    /// One.
    pub const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    /// An exact double.
    pub const fn from_f64(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The nearest double.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// `|x|`.
    #[must_use]
    pub fn abs(self) -> Dd {
        if self.hi < 0.0 { -self } else { self }
    }

    /// `self · k` for a double `k`.
    #[must_use]
    pub fn mul_f64(self, k: f64) -> Dd {
        let (p, e) = two_prod(self.hi, k);
        let (s, t) = quick_two_sum(p, e + self.lo * k);
        Dd { hi: s, lo: t }
    }

    /// True when both parts are finite.
    pub fn is_finite(self) -> bool {
        self.hi.is_finite() && self.lo.is_finite()
    }
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd::from_f64(x)
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, o: Dd) -> Dd {
        self + (-o)
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Div for Dd {
    type Output = Dd;
    fn div(self, o: Dd) -> Dd {
        // Two Newton corrections of the double quotient.
        let q1 = self.hi / o.hi;
        let r = self - o.mul_f64(q1);
        let q2 = r.hi / o.hi;
        let r = r - o.mul_f64(q2);
        let q3 = r.hi / o.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::from_f64(q3)
    }
}

/// A complex double-double number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DdComplex {
    /// Real part.
    pub re: Dd,
    /// Imaginary part.
    pub im: Dd,
}

impl DdComplex {
    /// Zero.
    pub const ZERO: DdComplex = DdComplex {
        re: Dd::ZERO,
        im: Dd::ZERO,
    };

    /// An exact complex double.
    pub fn from_c64(z: Complex64) -> Self {
        Self {
            re: Dd::from_f64(z.re),
            im: Dd::from_f64(z.im),
        }
    }

    /// The nearest complex double.
    pub fn to_c64(self) -> Complex64 {
        Complex64::new(self.re.to_f64(), self.im.to_f64())
    }

    /// `self · z` for a complex double `z`.
    #[must_use]
    pub fn mul_c64(self, z: Complex64) -> Self {
        Self {
            re: self.re.mul_f64(z.re) - self.im.mul_f64(z.im),
            im: self.re.mul_f64(z.im) + self.im.mul_f64(z.re),
        }
    }

    /// `self + x` for a real double-double `x`.
    #[must_use]
    pub fn add_real(self, x: Dd) -> Self {
        Self {
            re: self.re + x,
            im: self.im,
        }
    }
}

impl Add for DdComplex {
    type Output = DdComplex;
    fn add(self, o: DdComplex) -> DdComplex {
        DdComplex {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
}

impl Sub for DdComplex {
    type Output = DdComplex;
    fn sub(self, o: DdComplex) -> DdComplex {
        DdComplex {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
}

impl Mul for DdComplex {
    type Output = DdComplex;
    fn mul(self, o: DdComplex) -> DdComplex {
        DdComplex {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

/// A real polynomial with double-double coefficients, ascending powers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DdPoly {
    /// `[c₀, c₁, …]`.
    pub c: Vec<Dd>,
}

impl DdPoly {
    /// From exact double coefficients.
    pub fn from_f64(c: &[f64]) -> Self {
        Self {
            c: c.iter().copied().map(Dd::from_f64).collect(),
        }
    }

    /// The constant `1`.
    pub fn one() -> Self {
        Self { c: vec![Dd::ONE] }
    }

    /// `Π (1 − rᵢ x)` for reciprocal roots given as doubles (conjugates paired into real
    /// quadratics, formed in double-double).
    pub fn from_reciprocal_roots(roots: &[Complex64]) -> Self {
        let mut p = Self::one();
        for z in super::eigen::pair_conjugates(roots) {
            if z.im == 0.0 {
                p = p.mul(&Self {
                    c: vec![Dd::ONE, Dd::from_f64(-z.re)],
                });
            } else if z.im > 0.0 {
                let (re, im) = (Dd::from_f64(z.re), Dd::from_f64(z.im));
                p = p.mul(&Self {
                    c: vec![Dd::ONE, -(re + re), re * re + im * im],
                });
            }
        }
        p
    }

    /// The product.
    #[must_use]
    pub fn mul(&self, o: &DdPoly) -> DdPoly {
        if self.c.is_empty() || o.c.is_empty() {
            return DdPoly::default();
        }
        let mut c = vec![Dd::ZERO; self.c.len() + o.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in o.c.iter().enumerate() {
                c[i + j] = c[i + j] + a * b;
            }
        }
        DdPoly { c }
    }

    /// The sum.
    #[must_use]
    pub fn add(&self, o: &DdPoly) -> DdPoly {
        let n = self.c.len().max(o.c.len());
        let at = |p: &DdPoly, i: usize| p.c.get(i).copied().unwrap_or(Dd::ZERO);
        DdPoly {
            c: (0..n).map(|i| at(self, i) + at(o, i)).collect(),
        }
    }

    /// `p(z)` and `p'(z)` at a complex double `z` (Horner in double-double), and a bound
    /// on the rounding of `p(z)`: `Σ |cᵢ| |z|ⁱ` times a few units of 2⁻¹⁰⁴ per term.
    pub fn eval_with_derivative(&self, z: Complex64) -> (DdComplex, DdComplex, f64) {
        let mut p = DdComplex::ZERO;
        let mut dp = DdComplex::ZERO;
        let mut mag = 0.0_f64;
        let r = z.norm();
        for &ci in self.c.iter().rev() {
            dp = dp.mul_c64(z) + p;
            p = p.mul_c64(z).add_real(ci);
            mag = mag * r + ci.to_f64().abs();
        }
        let terms = self.c.len() as f64;
        (p, dp, mag * terms * 8.0 * f64::EPSILON * f64::EPSILON)
    }

    /// The derivative.
    #[must_use]
    pub fn derivative(&self) -> DdPoly {
        DdPoly {
            c: self
                .c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, &c)| c.mul_f64(i as f64))
                .collect(),
        }
    }

    /// The nearest double coefficients.
    pub fn to_f64(&self) -> Vec<f64> {
        self.c.iter().map(|c| c.to_f64()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_and_quotients_carry_32_digits() {
        // (1 + 2⁻⁶⁰)² = 1 + 2⁻⁵⁹ + 2⁻¹²⁰: the middle term is lost in f64, kept here.
        let x = Dd::ONE + Dd::from_f64(2f64.powi(-60));
        let sq = x * x;
        assert_eq!(sq.hi, 1.0);
        assert_eq!(sq.lo, 2f64.powi(-59));
        let third = Dd::ONE / Dd::from_f64(3.0);
        let back = third.mul_f64(3.0) - Dd::ONE;
        assert!(back.to_f64().abs() < 1e-31, "{back:?}");
    }

    #[test]
    fn evaluation_near_a_double_root_keeps_its_digits() {
        // (x − 1)² with x = 1 + 1e-9: 1e-18, which f64 Horner cannot see.
        let p = DdPoly::from_f64(&[1.0, -2.0, 1.0]);
        let x = 1.0 + 1e-9;
        let (v, _, bound) = p.eval_with_derivative(Complex64::new(x, 0.0));
        let want = (x - 1.0) * (x - 1.0);
        assert!((v.re.to_f64() - want).abs() < 1e-30, "{v:?}");
        assert!(bound < 1e-29);
    }
}
