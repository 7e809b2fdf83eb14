//! Continuous transfer functions `G(s) = k Π(s − zᵢ)/Π(s − pⱼ)`, as MATLAB's `tf`/`zpk` and
//! python-control write them, discretized by ZOH without ever multiplying out their
//! coefficients.
//!
//! The model is realized as a cascade of first- and second-order sections whose poles are
//! the given ones (so the discrete poles are `e^{pT}` exactly): a complex pair in the
//! balanced form `x₁' = ω x₂, x₂' = −ω x₁ − 2ζω x₂ + ω u`, two real poles (any, 0 and
//! repeated ones included) as the lower-triangular `x₁' = p₁x₁ + u, x₂' = p₂x₂ + x₁`, a
//! last real pole as `x' = px + u`. Each section takes the zeros it can hold (a complex
//! pair needs a second-order section; there are always enough, since the model is proper).
//! The cascade's `A` is block lower triangular, which is what [`super::zoh`] needs.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{modal::ContinuousSs, roots::roots, zoh::Discretized};
use crate::error::{Error, Result};

/// `k Π(s − zᵢ) / Π(s − pⱼ)`, proper, real (complex roots in conjugate pairs).
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousZpk {
    /// Zeros (conjugates paired).
    pub zeros: Vec<Complex64>,
    /// Poles (conjugates paired).
    pub poles: Vec<Complex64>,
    /// `k`, the gain of the monic factors.
    pub gain: f64,
}

/// How far a root's imaginary part may be from zero and still count as real, relative.
const REAL_TOL: f64 = 1e-12;

fn is_real(z: Complex64) -> bool {
    z.im.abs() <= REAL_TOL * z.norm().max(1.0)
}

/// Sorted into real roots and one representative (positive imaginary part) of each pair;
/// `None` when a complex root lacks its conjugate.
fn split(roots: &[Complex64]) -> Option<(Vec<f64>, Vec<Complex64>)> {
    let mut real = Vec::new();
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    for &z in roots {
        if is_real(z) {
            real.push(z.re);
        } else if z.im > 0.0 {
            upper.push(z);
        } else {
            lower.push(z.conj());
        }
    }
    if upper.len() != lower.len() {
        return None;
    }
    for u in &upper {
        let i = lower
            .iter()
            .position(|l| (l - u).norm() <= 1e-9 * u.norm().max(1.0))?;
        lower.swap_remove(i);
    }
    Some((real, upper))
}

impl ContinuousZpk {
    /// The model, checked: finite, nonzero gain, at least one pole, proper, conjugates
    /// paired.
    pub fn new(zeros: Vec<Complex64>, poles: Vec<Complex64>, gain: f64) -> Result<Self> {
        for (what, list) in [("zero", &zeros), ("pole", &poles)] {
            if let Some(z) = list
                .iter()
                .find(|z| !(z.re.is_finite() && z.im.is_finite()))
            {
                return Err(Error::NonFinite {
                    what: format!("a {what} of the continuous model"),
                    value: if z.re.is_finite() { z.im } else { z.re },
                });
            }
        }
        if !(gain.is_finite() && gain != 0.0) {
            return Err(Error::OutOfRange {
                what: "the continuous model's gain".into(),
                expected: "finite and nonzero".into(),
                value: gain,
            });
        }
        if poles.is_empty() {
            return Err(Error::OutOfRange {
                what: "the continuous model's pole count".into(),
                expected: "at least one pole (a pure gain needs no ZOH)".into(),
                value: 0.0,
            });
        }
        if zeros.len() > poles.len() {
            return Err(Error::Invalid {
                what: "the continuous model".into(),
                why: format!(
                    "{} zeros and {} poles: an improper model (more zeros than poles); a \
                     physical plant rolls off",
                    zeros.len(),
                    poles.len()
                ),
            });
        }
        if split(&zeros).is_none() || split(&poles).is_none() {
            return Err(Error::OutOfRange {
                what: "the continuous model's roots".into(),
                expected: "real, or complex in conjugate pairs".into(),
                value: f64::NAN,
            });
        }
        Ok(Self { zeros, poles, gain })
    }

    /// From coefficients in descending powers of s (`[1, 2, 3]` is `s² + 2s + 3`), as
    /// MATLAB's `tf(num, den)` takes them. Leading zeros are dropped; roots at s = 0 are
    /// exact.
    pub fn from_coefficients(num: &[f64], den: &[f64]) -> Result<Self> {
        let trim = |c: &[f64], what: &str| -> Result<Vec<f64>> {
            if let Some(x) = c.iter().find(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("a {what} coefficient of the continuous model"),
                    value: *x,
                });
            }
            let lead = c.iter().take_while(|x| **x == 0.0).count();
            if lead == c.len() {
                return Err(Error::ZeroPolynomial {
                    what: format!("the continuous model's {what}"),
                });
            }
            Ok(c[lead..].to_vec())
        };
        let (num, den) = (trim(num, "numerator")?, trim(den, "denominator")?);
        if num.len() > den.len() {
            return Err(Error::Invalid {
                what: "the continuous model".into(),
                why: format!(
                    "its numerator has degree {}, above its denominator's {} (num and den \
                     are in descending powers of s): an improper model; a physical plant \
                     rolls off",
                    num.len() - 1,
                    den.len() - 1
                ),
            });
        }
        let asc = |c: &[f64]| c.iter().rev().copied().collect::<Vec<f64>>();
        let zeros = roots(&asc(&num));
        let poles = roots(&asc(&den));
        Self::new(zeros, poles, num[0] / den[0])
    }

    /// `G(s)`.
    pub fn eval_s(&self, s: Complex64) -> Complex64 {
        let n: Complex64 = self.zeros.iter().map(|z| s - z).product();
        let d: Complex64 = self.poles.iter().map(|p| s - p).product();
        self.gain * n / d
    }

    /// The cascade realization (see the module text).
    pub(crate) fn state_space(&self) -> ContinuousSs {
        let (mut rp, cp) = split(&self.poles).unwrap_or_default();
        let (mut rz, mut cz) = split(&self.zeros).unwrap_or_default();
        // Sections: complex pole pairs, then real poles two by two, then one left over.
        // Real poles sorted so that a pair holds neighbours (a repeated root stays together).
        rp.sort_by(f64::total_cmp);
        let mut sections: Vec<Section> = cp.iter().map(|&p| Section::Pair(p)).collect();
        let mut it = rp.chunks(2);
        for c in it.by_ref() {
            sections.push(if c.len() == 2 {
                Section::TwoReal(c[0], c[1])
            } else {
                Section::OneReal(c[0])
            });
        }
        // Zeros: complex pairs to second-order sections, real zeros where there is room.
        let mut numerators: Vec<Vec<f64>> = vec![vec![1.0]; sections.len()];
        let room = |s: &Section| match s {
            Section::OneReal(_) => 1,
            _ => 2,
        };
        let mut used = vec![0usize; sections.len()];
        for (i, s) in sections.iter().enumerate() {
            if room(s) == 2
                && let Some(z) = cz.pop()
            {
                numerators[i] = vec![1.0, -2.0 * z.re, z.norm_sqr()];
                used[i] = 2;
            }
        }
        rz.sort_by(f64::total_cmp);
        for (i, s) in sections.iter().enumerate() {
            while used[i] < room(s) {
                let Some(z) = rz.pop() else { break };
                numerators[i] = poly_mul(&numerators[i], &[1.0, -z]);
                used[i] += 1;
            }
        }
        let mut ss: Option<ContinuousSs> = None;
        for (s, num) in sections.iter().zip(&numerators) {
            let sec = s.realize(num);
            ss = Some(match ss {
                None => sec,
                Some(acc) => acc.series(&sec),
            });
        }
        // `poles` is never empty (checked in `new`).
        let mut ss = ss.unwrap_or_else(|| Section::OneReal(0.0).realize(&[1.0]));
        ss.c *= self.gain;
        ss.d *= self.gain;
        ss
    }

    /// ZOH at period `t`, `extra_delay` samples of computation delay, the input arriving
    /// `input_delay` seconds late.
    pub fn discretize(&self, t: f64, extra_delay: usize, input_delay: f64) -> Result<Discretized> {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::OutOfRange {
                what: "the sample period".into(),
                expected: "positive and finite".into(),
                value: t,
            });
        }
        self.state_space().zoh(t, extra_delay, input_delay)
    }
}

/// Descending-power polynomial product.
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// One section of the cascade, by its poles.
#[derive(Debug, Clone, Copy)]
enum Section {
    /// A complex pair (the upper one).
    Pair(Complex64),
    /// Two real poles.
    TwoReal(f64, f64),
    /// One real pole.
    OneReal(f64),
}

impl Section {
    /// The section with monic numerator `num` (descending, degree ≤ its order).
    fn realize(self, num: &[f64]) -> ContinuousSs {
        // Numerator padded to the section's order + 1 coefficients: [b2, b1, b0] or [b1, b0].
        let pad = |order: usize| {
            let mut b = vec![0.0; order + 1 - num.len()];
            b.extend_from_slice(num);
            b
        };
        match self {
            Section::Pair(p) => {
                // den s² + a1 s + a0, a1 = 2ζω, a0 = ω².
                let (a1, a0) = (-2.0 * p.re, p.norm_sqr());
                let w = a0.sqrt();
                let zeta_w = -p.re;
                let b = pad(2);
                let (d, r1, r0) = (b[0], b[1] - b[0] * a1, b[2] - b[0] * a0);
                // x₁ = ω² U/den, x₂ = ω s U/den: y = c₁x₁ + c₂x₂ + d u.
                ContinuousSs {
                    a: DMatrix::from_row_slice(2, 2, &[0.0, w, -w, -2.0 * zeta_w]),
                    b: DVector::from_column_slice(&[0.0, w]),
                    c: RowDVector::from_row_slice(&[r0 / a0, r1 / w]),
                    d,
                    poles: vec![p, p.conj()],
                    blocks: vec![2],
                }
            }
            Section::TwoReal(p1, p2) => {
                // x₁ = U/(s − p₁), x₂ = x₁/(s − p₂).
                let b = pad(2);
                let (a1, a0) = (-(p1 + p2), p1 * p2);
                let (d, r1, r0) = (b[0], b[1] - b[0] * a1, b[2] - b[0] * a0);
                // c₁(s − p₂) + c₂ = r₁ s + r₀.
                let c1 = r1;
                let c2 = r0 + c1 * p2;
                ContinuousSs {
                    a: DMatrix::from_row_slice(2, 2, &[p1, 0.0, 1.0, p2]),
                    b: DVector::from_column_slice(&[1.0, 0.0]),
                    c: RowDVector::from_row_slice(&[c1, c2]),
                    d,
                    poles: vec![Complex64::new(p1, 0.0), Complex64::new(p2, 0.0)],
                    blocks: vec![1, 1],
                }
            }
            Section::OneReal(p) => {
                // (b1 s + b0)/(s − p) = b1 + (b0 + b1 p)/(s − p).
                let b = pad(1);
                ContinuousSs {
                    a: DMatrix::from_element(1, 1, p),
                    b: DVector::from_element(1, 1.0),
                    c: RowDVector::from_element(1, b[1] + b[0] * p),
                    d: b[0],
                    poles: vec![Complex64::new(p, 0.0)],
                    blocks: vec![1],
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The realization's transfer function equals `G(s)` (an independent evaluation of
    /// `C (sI − A)⁻¹ B + D` by solving the linear system).
    #[test]
    fn the_cascade_realizes_the_model() {
        let models = [
            // RHP zero, integrator, lightly damped pair.
            ContinuousZpk::new(
                vec![Complex64::new(3000.0, 0.0)],
                vec![
                    Complex64::new(0.0, 0.0),
                    Complex64::new(-50.0, 6000.0),
                    Complex64::new(-50.0, -6000.0),
                ],
                2.5e7,
            ),
            // Triple pole, complex zeros on two real poles' section.
            ContinuousZpk::new(
                vec![Complex64::new(-1.0, 4.0), Complex64::new(-1.0, -4.0)],
                vec![Complex64::new(-2.0, 0.0); 3],
                2.0,
            ),
            ContinuousZpk::from_coefficients(&[1.0, 0.0, 0.0], &[1.0, 3.0, 3.0, 1.0]),
        ];
        for g in models {
            let g = g.unwrap();
            let ss = g.state_space();
            let n = ss.a.nrows();
            for s in [Complex64::new(0.3, 2.0), Complex64::new(-7.0, 900.0)] {
                let m = DMatrix::<Complex64>::from_fn(n, n, |i, j| {
                    let e = if i == j { s } else { Complex64::new(0.0, 0.0) };
                    e - Complex64::new(ss.a[(i, j)], 0.0)
                });
                let b = DVector::<Complex64>::from_fn(n, |i, _| Complex64::new(ss.b[i], 0.0));
                let x = m.lu().solve(&b).unwrap();
                let y: Complex64 = (0..n).map(|i| ss.c[i] * x[i]).sum::<Complex64>() + ss.d;
                let want = g.eval_s(s);
                assert_relative_eq!(y.re, want.re, max_relative = 1e-9, epsilon = 1e-12);
                assert_relative_eq!(y.im, want.im, max_relative = 1e-9, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn bad_models_are_named() {
        let e = ContinuousZpk::from_coefficients(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap_err();
        assert!(
            e.to_string().contains("numerator has degree 2, above"),
            "{e}"
        );
        let e = ContinuousZpk::from_coefficients(&[1.0], &[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("denominator"), "{e}");
        let e = ContinuousZpk::from_coefficients(&[f64::NAN], &[1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("numerator coefficient"), "{e}");
        assert!(ContinuousZpk::new(vec![], vec![Complex64::new(-1.0, 1.0)], 1.0).is_err());
    }

    /// ZOH of `1/s` with the input `fT` late: `G = q [(1 − f)T + fT q]/(1 − q)`.
    #[test]
    fn a_fractional_delay_of_an_integrator_is_the_closed_form() {
        let t = 1e-4;
        for f in [0.1, 0.264, 0.5, 0.9] {
            let g = ContinuousZpk::from_coefficients(&[1.0], &[1.0, 0.0])
                .unwrap()
                .discretize(t, 0, f * t)
                .unwrap()
                .zpk;
            assert_eq!(g.delay, 1);
            assert_relative_eq!(g.gain, (1.0 - f) * t, max_relative = 1e-14);
            assert_eq!(g.zeros.len(), 1);
            assert_relative_eq!(g.zeros[0].re, -f / (1.0 - f), max_relative = 1e-13);
            // Two whole samples and the fraction: two more samples of delay.
            let g2 = ContinuousZpk::from_coefficients(&[1.0], &[1.0, 0.0])
                .unwrap()
                .discretize(t, 0, (2.0 + f) * t)
                .unwrap()
                .zpk;
            assert_eq!(g2.delay, 3);
        }
    }
}
