//! Discrete transfer functions in factored (zero–pole–gain) form.
//!
//! `G(q) = k · q^d · Π (1 − zᵢ q) / Π (1 − pⱼ q)`, with `zᵢ`, `pⱼ` the z-plane zeros and
//! poles (`q = z⁻¹`). `k = G`'s first nonzero Markov parameter `B(0)/A(0)`. Models are kept
//! factored because the multiplied-out polynomials of lightly damped, fast-sampled loops
//! lose digits (DESIGN, "Known traps"); frequency responses and realizations are computed
//! from the factors.

use num_complex::Complex64;

use super::{poly::Poly, tf::Tf};

/// A discrete SISO transfer function `k · q^d · Π(1 − zᵢ q) / Π(1 − pⱼ q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Zpk {
    /// z-plane zeros (complex ones with their conjugates).
    pub zeros: Vec<Complex64>,
    /// z-plane poles (complex ones with their conjugates).
    pub poles: Vec<Complex64>,
    /// `k = B(0)/A(0)`, the coefficient of `q^d` in the impulse response.
    pub gain: f64,
    /// Pure delay `d` in samples.
    pub delay: usize,
}

impl Zpk {
    /// A model from its zeros, poles, gain `k` and delay `d`.
    pub fn new(zeros: Vec<Complex64>, poles: Vec<Complex64>, gain: f64, delay: usize) -> Self {
        Self {
            zeros,
            poles,
            gain,
            delay,
        }
    }

    /// The constant gain `k`.
    pub fn gain_only(k: f64) -> Self {
        Self::new(Vec::new(), Vec::new(), k, 0)
    }

    /// The pure delay `q^d`.
    pub fn pure_delay(d: usize) -> Self {
        Self::new(Vec::new(), Vec::new(), 1.0, d)
    }

    /// `G(q)` evaluated at the complex point `z` (i.e. `q = 1/z`).
    pub fn eval_z(&self, z: Complex64) -> Complex64 {
        let q = z.inv();
        let mut g = Complex64::new(self.gain, 0.0) * q.powu(self.delay as u32);
        for zi in &self.zeros {
            g *= Complex64::new(1.0, 0.0) - zi * q;
        }
        for pj in &self.poles {
            g /= Complex64::new(1.0, 0.0) - pj * q;
        }
        g
    }

    /// Frequency response `G(e^{jωT})` at each frequency in Hz, for sample rate `fs` Hz.
    pub fn freq_response(&self, hz: &[f64], fs: f64) -> Vec<Complex64> {
        hz.iter()
            .map(|&f| self.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs)))
            .collect()
    }

    /// DC gain `G(1)`; infinite when a pole sits at `z = 1` (an integrator).
    pub fn dc_gain(&self) -> f64 {
        let num: Complex64 = self
            .zeros
            .iter()
            .map(|z| Complex64::new(1.0, 0.0) - z)
            .product();
        let den: Complex64 = self
            .poles
            .iter()
            .map(|p| Complex64::new(1.0, 0.0) - p)
            .product();
        if den.norm() == 0.0 {
            return f64::INFINITY.copysign(self.gain * num.re);
        }
        self.gain * (num / den).re
    }

    /// Series connection `self · other`.
    #[must_use]
    pub fn series(&self, other: &Zpk) -> Zpk {
        let mut zeros = self.zeros.clone();
        zeros.extend_from_slice(&other.zeros);
        let mut poles = self.poles.clone();
        poles.extend_from_slice(&other.poles);
        Zpk::new(
            zeros,
            poles,
            self.gain * other.gain,
            self.delay + other.delay,
        )
    }

    /// The inverse `1/G` of a model with no delay (zeros and poles swapped).
    ///
    /// Returns `None` when `G` has a delay or a zero gain (no causal inverse).
    pub fn inverse(&self) -> Option<Zpk> {
        if self.delay != 0 || self.gain == 0.0 {
            return None;
        }
        Some(Zpk::new(
            self.poles.clone(),
            self.zeros.clone(),
            1.0 / self.gain,
            0,
        ))
    }

    /// Multiply by the scalar `k`.
    #[must_use]
    pub fn scaled(&self, k: f64) -> Zpk {
        let mut g = self.clone();
        g.gain *= k;
        g
    }

    /// Numerator `k · Π(1 − zᵢ q)` (without the delay).
    pub fn num_poly(&self) -> Poly {
        Poly::from_reciprocal_roots(&self.zeros).scale(self.gain)
    }

    /// Denominator `Π(1 − pⱼ q)`.
    pub fn den_poly(&self) -> Poly {
        Poly::from_reciprocal_roots(&self.poles)
    }

    /// The multiplied-out polynomial form.
    pub fn to_tf(&self) -> Tf {
        Tf::from_parts(self.num_poly(), self.den_poly(), self.delay)
    }

    /// Largest pole radius (0 for an FIR).
    pub fn spectral_radius(&self) -> f64 {
        self.poles.iter().map(|p| p.norm()).fold(0.0, f64::max)
    }

    /// Poles strictly inside the circle of radius `1 − tol`.
    pub fn is_stable(&self, tol: f64) -> bool {
        self.spectral_radius() < 1.0 - tol
    }

    /// Order: the number of poles, or of zeros plus delay if larger.
    pub fn order(&self) -> usize {
        self.poles.len().max(self.zeros.len() + self.delay)
    }

    /// True when every number in the model is finite.
    pub fn is_finite(&self) -> bool {
        self.gain.is_finite()
            && self
                .zeros
                .iter()
                .chain(&self.poles)
                .all(|z| z.re.is_finite() && z.im.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn eval_matches_polynomial_form() {
        let g = Zpk::new(
            vec![Complex64::new(-0.5, 0.0)],
            vec![Complex64::new(0.8, 0.3), Complex64::new(0.8, -0.3)],
            0.7,
            2,
        );
        let tf = g.to_tf();
        for f in [0.0, 10.0, 100.0, 499.0] {
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / 1000.0);
            let a = g.eval_z(z);
            let b = tf.eval_z(z);
            assert_relative_eq!(a.re, b.re, epsilon = 1e-13);
            assert_relative_eq!(a.im, b.im, epsilon = 1e-13);
        }
        assert_relative_eq!(g.dc_gain(), tf.dc_gain(), max_relative = 1e-14);
    }

    #[test]
    fn series_and_inverse() {
        let g = Zpk::new(
            vec![Complex64::new(0.2, 0.0)],
            vec![Complex64::new(0.9, 0.0)],
            2.0,
            0,
        );
        let gi = g.inverse().unwrap();
        let one = g.series(&gi);
        let z = Complex64::new(0.3, 0.7);
        assert_relative_eq!(one.eval_z(z).re, 1.0, epsilon = 1e-14);
        assert!(Zpk::pure_delay(1).inverse().is_none());
    }

    #[test]
    fn integrator_has_infinite_dc_gain() {
        let g = Zpk::new(vec![], vec![Complex64::new(1.0, 0.0)], 1.0, 0);
        assert!(g.dc_gain().is_infinite());
        assert!(!g.is_stable(1e-9));
    }
}
