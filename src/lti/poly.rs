//! Real polynomials, stored as coefficient vectors in ascending powers.
//!
//! Throughout seekbench a polynomial in the delay operator `q = z⁻¹` is written
//! `B(q) = b₀ + b₁ q + … + bₘ qᵐ` and stored as `[b₀, b₁, …, bₘ]`, exactly as the
//! paper and MATLAB's `filt` write them.

use std::fmt;

use num_complex::Complex64;

use super::roots;

/// A real polynomial `p(x) = Σ cᵢ xⁱ`, coefficients in ascending powers of `x`.
///
/// Trailing zero coefficients are dropped on construction, so `degree()` is the true
/// degree; the zero polynomial is stored as `[0.0]`.
#[derive(Clone, PartialEq)]
pub struct Poly {
    c: Vec<f64>,
}

impl Poly {
    /// The polynomial with the given coefficients `[c₀, c₁, …]` (ascending powers).
    pub fn new(coeffs: impl Into<Vec<f64>>) -> Self {
        let mut c: Vec<f64> = coeffs.into();
        while c.len() > 1 && c.last() == Some(&0.0) {
            c.pop();
        }
        if c.is_empty() {
            c.push(0.0);
        }
        Self { c }
    }

    /// The constant polynomial `k`.
    pub fn constant(k: f64) -> Self {
        Self { c: vec![k] }
    }

    /// The polynomial `1`.
    pub fn one() -> Self {
        Self::constant(1.0)
    }

    /// The monomial `xᵏ`.
    pub fn monomial(k: usize) -> Self {
        let mut c = vec![0.0; k + 1];
        c[k] = 1.0;
        Self { c }
    }

    /// `Π (1 − rᵢ x)` for the given reciprocal roots `rᵢ` (constant term 1).
    ///
    /// This is how a polynomial in `q` is built from its z-plane roots: the factor
    /// `(1 − zᵢ q)` vanishes at `z = zᵢ`. A complex `rᵢ` must appear with its conjugate;
    /// conjugate pairs are multiplied as the real quadratic `1 − 2Re(r) x + |r|² x²`, so the
    /// result has exactly real coefficients.
    pub fn from_reciprocal_roots(roots: &[Complex64]) -> Self {
        let mut p = Self::one();
        for factor in roots::real_factors(roots) {
            p = &p * &factor;
        }
        p
    }

    /// `Π (x − rᵢ)`, the monic polynomial with the given roots (conjugates paired as in
    /// [`Poly::from_reciprocal_roots`]).
    pub fn from_roots(roots: &[Complex64]) -> Self {
        // Π (x − r) = reverse of Π (1 − r x) for monic polynomials of the same degree.
        let rec = Self::from_reciprocal_roots(roots);
        let mut c = rec.c.clone();
        c.resize(roots.len() + 1, 0.0);
        c.reverse();
        Self::new(c)
    }

    /// Coefficients in ascending powers.
    pub fn coeffs(&self) -> &[f64] {
        &self.c
    }

    /// The coefficient vector, consumed.
    pub fn into_coeffs(self) -> Vec<f64> {
        self.c
    }

    /// The degree (0 for constants, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }

    /// True when every coefficient is exactly zero.
    pub fn is_zero(&self) -> bool {
        self.c.iter().all(|&x| x == 0.0)
    }

    /// Coefficient of `xⁱ` (zero beyond the degree).
    pub fn coeff(&self, i: usize) -> f64 {
        self.c.get(i).copied().unwrap_or(0.0)
    }

    /// `p(x)` at a real argument (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
    }

    /// `p(x)` at a complex argument (Horner).
    pub fn eval_complex(&self, x: Complex64) -> Complex64 {
        self.c
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, &ci| acc * x + ci)
    }

    /// `p(x)` and `p'(x)` at a complex argument, for Newton steps.
    pub fn eval_with_derivative(&self, x: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(0.0, 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &ci in self.c.iter().rev() {
            dp = dp * x + p;
            p = p * x + ci;
        }
        (p, dp)
    }

    /// `k · p(x)`.
    #[must_use]
    pub fn scale(&self, k: f64) -> Self {
        Self::new(self.c.iter().map(|&x| x * k).collect::<Vec<_>>())
    }

    /// `xᵏ · p(x)`.
    #[must_use]
    pub fn shift(&self, k: usize) -> Self {
        if self.is_zero() {
            return self.clone();
        }
        let mut c = vec![0.0; k];
        c.extend_from_slice(&self.c);
        Self::new(c)
    }

    /// The coefficients reversed over `degree + 1` slots: `xᵐ p(1/x)`.
    ///
    /// For `Bu(q)` this is `Bu*(q) = qⁿ Bu(1/q)` of the paper's eq. (6).
    #[must_use]
    pub fn reversed(&self) -> Self {
        let mut c = self.c.clone();
        c.reverse();
        Self::new(c)
    }

    /// Roots of `p(x)` (complex, conjugates exactly paired).
    ///
    /// See [`roots::roots`] for the algorithm; it never hangs.
    pub fn roots(&self) -> Vec<Complex64> {
        roots::roots(&self.c)
    }

    /// Largest absolute coefficient.
    pub fn max_abs_coeff(&self) -> f64 {
        self.c.iter().fold(0.0_f64, |m, &x| m.max(x.abs()))
    }

    /// True when every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.c.iter().all(|x| x.is_finite())
    }
}

impl fmt::Debug for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Poly({:?})", self.c)
    }
}

impl std::ops::Mul for &Poly {
    type Output = Poly;
    fn mul(self, rhs: &Poly) -> Poly {
        let mut c = vec![0.0; self.c.len() + rhs.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in rhs.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

impl std::ops::Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        let n = self.c.len().max(rhs.c.len());
        Poly::new(
            (0..n)
                .map(|i| self.coeff(i) + rhs.coeff(i))
                .collect::<Vec<_>>(),
        )
    }
}

impl std::ops::Sub for &Poly {
    type Output = Poly;
    fn sub(self, rhs: &Poly) -> Poly {
        let n = self.c.len().max(rhs.c.len());
        Poly::new(
            (0..n)
                .map(|i| self.coeff(i) - rhs.coeff(i))
                .collect::<Vec<_>>(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn trailing_zeros_are_dropped_and_zero_is_kept() {
        assert_eq!(Poly::new([1.0, 2.0, 0.0, 0.0]).coeffs(), &[1.0, 2.0]);
        assert_eq!(Poly::new(Vec::<f64>::new()).coeffs(), &[0.0]);
        assert!(Poly::new([0.0, 0.0]).is_zero());
    }

    #[test]
    fn product_sum_and_eval() {
        let a = Poly::new([1.0, -1.0]); // 1 − x
        let b = Poly::new([1.0, 1.0]); // 1 + x
        assert_eq!((&a * &b).coeffs(), &[1.0, 0.0, -1.0]);
        assert_eq!((&a + &b).coeffs(), &[2.0]);
        assert_eq!((&a - &b).coeffs(), &[0.0, -2.0]);
        assert_eq!(Poly::new([1.0, 2.0, 3.0]).eval(2.0), 17.0);
        let z = Complex64::new(0.0, 1.0);
        assert_eq!(
            Poly::new([1.0, 0.0, 1.0]).eval_complex(z),
            Complex64::new(0.0, 0.0)
        );
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let p = Poly::new([0.3, -1.2, 0.7, 2.0, -0.1]);
        let x = Complex64::new(0.4, -0.9);
        let (_, dp) = p.eval_with_derivative(x);
        let h = 1e-6;
        let fd = (p.eval_complex(x + h) - p.eval_complex(x - h)) / (2.0 * h);
        assert_relative_eq!(dp.re, fd.re, max_relative = 1e-8);
        assert_relative_eq!(dp.im, fd.im, max_relative = 1e-8);
    }

    #[test]
    fn reciprocal_roots_give_the_paper_bu() {
        // Bu(q) = (1 − z q)(1 − z̄ q) with z = −0.911 ± j0.556 (disk-drive reference).
        let z = Complex64::new(-0.911, 0.556);
        let bu = Poly::from_reciprocal_roots(&[z, z.conj()]);
        assert_relative_eq!(bu.coeff(0), 1.0);
        assert_relative_eq!(bu.coeff(1), 1.822, max_relative = 1e-15);
        assert_relative_eq!(bu.coeff(2), 1.139_057, max_relative = 1e-15);
        assert_relative_eq!(bu.eval(1.0), 3.961_057, max_relative = 1e-15);
        // Bu*(q) = q² Bu(1/q): coefficients reversed.
        assert_eq!(bu.reversed().coeffs(), &[bu.coeff(2), bu.coeff(1), 1.0]);
    }

    #[test]
    fn from_roots_is_monic() {
        let r = [Complex64::new(2.0, 0.0), Complex64::new(-3.0, 0.0)];
        assert_eq!(Poly::from_roots(&r).coeffs(), &[-6.0, 1.0, 1.0]);
    }

    #[test]
    fn shift_and_scale() {
        let p = Poly::new([1.0, 2.0]);
        assert_eq!(p.shift(2).coeffs(), &[0.0, 0.0, 1.0, 2.0]);
        assert_eq!(p.scale(0.5).coeffs(), &[0.5, 1.0]);
        assert_eq!(Poly::monomial(3).coeffs(), &[0.0, 0.0, 0.0, 1.0]);
    }
}
