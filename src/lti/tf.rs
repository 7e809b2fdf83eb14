//! Discrete transfer functions as polynomials in `q = z⁻¹`: `G(q) = q^d · B(q) / A(q)`.
//!
//! The normal form has `A(0) = 1` and `B(0) ≠ 0` (the delay `d` extracted), as in DESIGN §1.
//! This is the textbook form for algebra (series, parallel, feedback) and display; the
//! simulation and the frequency responses use the factored [`Zpk`] form.

use num_complex::Complex64;

use super::{poly::Poly, zpk::Zpk};
use crate::error::{Error, Result};

/// `G(q) = q^d · B(q) / A(q)` with `A(0) = 1` and `B(0) ≠ 0` (or `B = 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tf {
    num: Poly,
    den: Poly,
    delay: usize,
}

impl Tf {
    /// A transfer function from `num` and `den` coefficients in ascending powers of `q`
    /// (`z⁻¹`), as MATLAB's `filt(num, den)`.
    ///
    /// Leading zeros of `num` become the delay `d`; `den` is scaled so that `A(0) = 1`.
    /// Errors: an empty or all-zero `den`, `den[0] = 0` (improper: a pure advance),
    /// an empty `num`, or a non-finite coefficient.
    pub fn new(num: &[f64], den: &[f64], what: &str) -> Result<Self> {
        check_coeffs(num, &format!("{what} numerator"))?;
        check_coeffs(den, &format!("{what} denominator"))?;
        let den_p = Poly::new(den.to_vec());
        if den_p.is_zero() {
            return Err(Error::ZeroPolynomial {
                what: format!("{what} denominator"),
            });
        }
        if den[0] == 0.0 {
            return Err(Error::Improper {
                what: what.to_string(),
            });
        }
        Ok(Self::from_parts(Poly::new(num.to_vec()), den_p, 0))
    }

    /// `q^d · num / den`, normalized (delay extracted, `A(0) = 1`). `den(0)` must be nonzero.
    pub fn from_parts(num: Poly, den: Poly, delay: usize) -> Self {
        let a0 = den.coeff(0);
        let den: Vec<f64> = den.into_coeffs().into_iter().map(|c| c / a0).collect();
        let num = num.into_coeffs();
        let lead = num.iter().take_while(|&&x| x == 0.0).count();
        let (num, delay) = if lead == num.len() {
            (vec![0.0], 0)
        } else {
            (num[lead..].iter().map(|c| c / a0).collect(), delay + lead)
        };
        Self {
            num: Poly::new(num),
            den: Poly::new(den),
            delay,
        }
    }

    /// Numerator `B(q)` (with `B(0) ≠ 0`).
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// Denominator `A(q)` (with `A(0) = 1`).
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// Delay `d` in samples.
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// Numerator including the delay: `q^d B(q)`.
    pub fn delayed_num(&self) -> Poly {
        self.num.shift(self.delay)
    }

    /// Series connection `G₁ G₂`.
    #[must_use]
    pub fn series(&self, other: &Tf) -> Tf {
        Tf::from_parts(
            &self.num * &other.num,
            &self.den * &other.den,
            self.delay + other.delay,
        )
    }

    /// Parallel connection `G₁ + G₂`.
    #[must_use]
    pub fn parallel(&self, other: &Tf) -> Tf {
        let num = &(&self.delayed_num() * &other.den) + &(&other.delayed_num() * &self.den);
        Tf::from_parts(num, &self.den * &other.den, 0)
    }

    /// Negative feedback `G / (1 + G·H)`.
    #[must_use]
    pub fn feedback(&self, h: &Tf) -> Tf {
        // G = q^d B/A, H = q^e N/M:  G/(1+GH) = q^d B M / (A M + q^{d+e} B N).
        let num = &self.num * &h.den;
        let den = &(&self.den * &h.den) + &(&self.num * &h.num).shift(self.delay + h.delay);
        Tf::from_parts(num, den, self.delay)
    }

    /// Unity negative feedback `G / (1 + G)`.
    #[must_use]
    pub fn unity_feedback(&self) -> Tf {
        self.feedback(&Tf::from_parts(Poly::one(), Poly::one(), 0))
    }

    /// `G(q)` at the complex point `z` (`q = 1/z`).
    pub fn eval_z(&self, z: Complex64) -> Complex64 {
        let q = z.inv();
        q.powu(self.delay as u32) * self.num.eval_complex(q) / self.den.eval_complex(q)
    }

    /// Frequency response at each frequency in Hz for sample rate `fs`.
    pub fn freq_response(&self, hz: &[f64], fs: f64) -> Vec<Complex64> {
        hz.iter()
            .map(|&f| self.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs)))
            .collect()
    }

    /// DC gain `B(1)/A(1)` (infinite with a pole at `z = 1`).
    pub fn dc_gain(&self) -> f64 {
        let a = self.den.eval(1.0);
        let b = self.num.eval(1.0);
        if a == 0.0 {
            f64::INFINITY.copysign(b)
        } else {
            b / a
        }
    }

    /// z-plane poles: the roots of `z^m A(1/z)`.
    pub fn poles(&self) -> Vec<Complex64> {
        self.den.reversed().roots()
    }

    /// z-plane zeros: the roots of `z^m B(1/z)`.
    pub fn zeros(&self) -> Vec<Complex64> {
        self.num.reversed().roots()
    }

    /// Poles strictly inside the circle of radius `1 − tol`.
    pub fn is_stable(&self, tol: f64) -> bool {
        self.poles().iter().all(|p| p.norm() < 1.0 - tol)
    }

    /// The factored form (roots of numerator and denominator).
    pub fn to_zpk(&self) -> Zpk {
        self.factor().zpk
    }

    /// The factored form, with the multiple zeros and poles its coefficients define
    /// (clusters they cannot resolve, each returned as one multiple root).
    pub fn factor(&self) -> Factored {
        let roots = |p: &Poly| {
            let mut c = p.coeffs().to_vec();
            c.reverse();
            super::roots::roots_of(&super::dd::DdPoly::from_f64(&c))
        };
        let (z, p) = (roots(&self.num), roots(&self.den));
        Factored {
            zpk: Zpk::new(z.roots, p.roots, self.num.coeff(0), self.delay),
            multiple_zeros: z.multiple,
            multiple_poles: p.multiple,
        }
    }
}

/// A factored model and the multiple roots its coefficients define.
#[derive(Debug, Clone, PartialEq)]
pub struct Factored {
    /// The factored model.
    pub zpk: Zpk,
    /// Multiple zeros (clusters the coefficients cannot resolve).
    pub multiple_zeros: Vec<super::roots::Multiple>,
    /// Multiple poles.
    pub multiple_poles: Vec<super::roots::Multiple>,
}

fn check_coeffs(c: &[f64], what: &str) -> Result<()> {
    if c.is_empty() {
        return Err(Error::EmptyPolynomial {
            what: what.to_string(),
        });
    }
    if let Some(&v) = c.iter().find(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            what: format!("a coefficient of the {what}"),
            value: v,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn delay_is_extracted_and_den_normalized() {
        let g = Tf::new(&[0.0, 0.0, 2.0, 1.0], &[2.0, -1.0], "G").unwrap();
        assert_eq!(g.delay(), 2);
        assert_eq!(g.num().coeffs(), &[1.0, 0.5]);
        assert_eq!(g.den().coeffs(), &[1.0, -0.5]);
    }

    #[test]
    fn bad_input_is_named() {
        assert!(matches!(
            Tf::new(&[1.0], &[0.0, 1.0], "P"),
            Err(Error::Improper { .. })
        ));
        assert!(matches!(
            Tf::new(&[1.0], &[0.0], "P"),
            Err(Error::ZeroPolynomial { .. })
        ));
        assert!(matches!(
            Tf::new(&[], &[1.0], "P"),
            Err(Error::EmptyPolynomial { .. })
        ));
        assert!(matches!(
            Tf::new(&[f64::NAN], &[1.0], "P"),
            Err(Error::NonFinite { .. })
        ));
    }

    #[test]
    fn feedback_matches_pointwise_formula() {
        let p = Tf::new(&[0.0, 0.1, 0.05], &[1.0, -1.6, 0.7], "P").unwrap();
        let c = Tf::new(&[3.0, -2.5], &[1.0, -1.0], "C").unwrap();
        let l = p.series(&c);
        let t = l.unity_feedback();
        let s = p.feedback(&c);
        for f in [1.0, 30.0, 200.0] {
            let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / 1000.0);
            let lz = l.eval_z(z);
            let want_t = lz / (1.0 + lz);
            let want_s = p.eval_z(z) / (1.0 + lz);
            assert_relative_eq!((t.eval_z(z) - want_t).norm(), 0.0, epsilon = 1e-12);
            assert_relative_eq!((s.eval_z(z) - want_s).norm(), 0.0, epsilon = 1e-12);
        }
        let sum = p.parallel(&c);
        let z = Complex64::new(0.2, 0.9);
        assert_relative_eq!(
            (sum.eval_z(z) - p.eval_z(z) - c.eval_z(z)).norm(),
            0.0,
            epsilon = 1e-12
        );
    }

    #[test]
    fn poles_zeros_and_zpk_roundtrip() {
        let g = Tf::new(&[0.0, 1.0, -0.5], &[1.0, -1.5, 0.56], "G").unwrap();
        let mut p = g.poles();
        p.sort_by(|a, b| a.re.total_cmp(&b.re));
        assert_relative_eq!(p[0].re, 0.7, epsilon = 1e-14);
        assert_relative_eq!(p[1].re, 0.8, epsilon = 1e-14);
        assert_relative_eq!(g.zeros()[0].re, 0.5, epsilon = 1e-14);
        let back = g.to_zpk().to_tf();
        for (a, b) in back.den().coeffs().iter().zip(g.den().coeffs()) {
            assert_relative_eq!(a, b, epsilon = 1e-14);
        }
        assert_relative_eq!(g.dc_gain(), 0.5 / 0.06, max_relative = 1e-13);
    }
}
