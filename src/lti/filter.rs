//! Feedforward filters: a factored IIR part in series with an FIR polynomial,
//! `G(q) = zpk(q) · F(q)`.
//!
//! Stable inverses are naturally of this shape: ZPETC is a factored model, a truncated
//! series inverse is a factored model times a long FIR whose roots nobody should compute.

use num_complex::Complex64;

use super::{Poly, Sections, Zpk};

/// `zpk(q) · fir(q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    /// The factored part.
    pub zpk: Zpk,
    /// The FIR part, ascending powers of `q` (`[1.0]` when absent).
    pub fir: Poly,
}

impl Filter {
    /// A factored model with no FIR part.
    pub fn from_zpk(zpk: Zpk) -> Self {
        Self {
            zpk,
            fir: Poly::one(),
        }
    }

    /// `G(q)` at the complex point `z` (`q = 1/z`).
    pub fn eval_z(&self, z: Complex64) -> Complex64 {
        self.zpk.eval_z(z) * self.fir.eval_complex(z.inv())
    }

    /// Poles (those of the factored part; the FIR has none).
    pub fn poles(&self) -> &[Complex64] {
        &self.zpk.poles
    }

    /// DC gain.
    pub fn dc_gain(&self) -> f64 {
        self.zpk.dc_gain() * self.fir.eval(1.0)
    }

    /// `self · g`.
    #[must_use]
    pub fn series(&self, g: &Zpk) -> Filter {
        Filter {
            zpk: self.zpk.series(g),
            fir: self.fir.clone(),
        }
    }

    /// A realization ready to run.
    pub fn realize(&self) -> RealizedFilter {
        RealizedFilter {
            sections: Sections::from_zpk(&self.zpk),
            fir: self.fir.coeffs().to_vec(),
        }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.zpk.is_finite() && self.fir.is_finite()
    }
}

/// A [`Filter`] as sections plus FIR taps.
#[derive(Debug, Clone, PartialEq)]
pub struct RealizedFilter {
    /// The IIR cascade.
    pub sections: Sections,
    /// FIR taps (`[1.0]` when absent).
    pub fir: Vec<f64>,
}

impl RealizedFilter {
    /// Filter `x` from rest into `y` (same length); `scratch` is reused storage for the
    /// FIR stage and is only touched when there is one.
    pub fn filter_into(&self, x: &[f64], y: &mut [f64], scratch: &mut Vec<f64>) {
        if self.fir.len() == 1 {
            self.sections.filter_into(x, y);
            let g = self.fir[0];
            if g != 1.0 {
                for v in y.iter_mut() {
                    *v *= g;
                }
            }
            return;
        }
        scratch.clear();
        scratch.resize(x.len(), 0.0);
        self.sections.filter_into(x, scratch);
        convolve_into(&self.fir, scratch, y);
    }
}

/// `y = h * x` truncated to `x.len()` samples (causal FIR from rest).
pub fn convolve_into(h: &[f64], x: &[f64], y: &mut [f64]) {
    for (k, yk) in y.iter_mut().enumerate().take(x.len()) {
        let m = h.len().min(k + 1);
        *yk = (0..m).map(|i| h[i] * x[k - i]).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fir_part_is_applied_after_the_sections() {
        let f = Filter {
            zpk: Zpk::new(vec![], vec![Complex64::new(0.5, 0.0)], 1.0, 1),
            fir: Poly::new([1.0, 1.0]),
        };
        let x = [1.0, 0.0, 0.0, 0.0, 0.0];
        let mut y = [0.0; 5];
        f.realize().filter_into(&x, &mut y, &mut Vec::new());
        // q/(1 − 0.5q) · (1 + q): impulse response 0, 1, 1.5, 0.75, 0.375.
        assert_eq!(y, [0.0, 1.0, 1.5, 0.75, 0.375]);
        let z = Complex64::new(0.0, 1.0);
        let want = z.inv() / (1.0 - 0.5 * z.inv()) * (1.0 + z.inv());
        assert!((f.eval_z(z) - want).norm() < 1e-15);
    }
}
