//! Zero-order-hold discretization of a continuous state space, accurate at any sample
//! rate.
//!
//! `Φ = e^{AT}` and `Γ = ∫₀ᵀ e^{Aτ} dτ B` come from one matrix exponential of the
//! augmented matrix `[[A, B], [0, 0]]·T` (Van Loan 1978), computed in double-double by
//! scaling, a Taylor series and squaring. The discrete poles are `e^{λT}` of the known
//! continuous poles (never from a characteristic polynomial); the numerator comes from the
//! Markov parameters `hₖ = C Φᵏ⁻¹ Γ`, `B(q) = A(q)·Σ hₖ qᵏ` truncated at the order, formed
//! in double-double; its zeros are refined against its double-double residual
//! ([`super::roots::roots_of`]). At high sample rates the numerator's zeros crowd z = 1
//! and its double coefficients could not carry them (a rigid body with 30/300/3000 Hz
//! modes at 100 kHz lost three digits that way); its double-double coefficients do.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{
    dd::{Dd, DdPoly},
    roots::{Roots, roots_of},
    zpk::Zpk,
};
use crate::error::{Error, Result};

/// A square matrix of double-doubles, row-major.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct DdMatrix {
    n: usize,
    a: Vec<Dd>,
}

impl DdMatrix {
    fn identity(n: usize) -> Self {
        let mut a = vec![Dd::ZERO; n * n];
        for i in 0..n {
            a[i * n + i] = Dd::ONE;
        }
        Self { n, a }
    }

    fn from_f64(m: &DMatrix<f64>) -> Self {
        let n = m.nrows();
        let mut a = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                a.push(Dd::from_f64(m[(i, j)]));
            }
        }
        Self { n, a }
    }

    fn at(&self, i: usize, j: usize) -> Dd {
        self.a[i * self.n + j]
    }

    /// The matrix rounded to doubles.
    pub(super) fn to_f64(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| self.at(i, j).to_f64())
    }

    fn mul(&self, o: &DdMatrix) -> DdMatrix {
        let n = self.n;
        let mut a = vec![Dd::ZERO; n * n];
        for i in 0..n {
            for k in 0..n {
                let x = self.a[i * n + k];
                if x.hi == 0.0 {
                    continue;
                }
                for j in 0..n {
                    a[i * n + j] = a[i * n + j] + x * o.a[k * n + j];
                }
            }
        }
        DdMatrix { n, a }
    }

    fn add(&self, o: &DdMatrix) -> DdMatrix {
        DdMatrix {
            n: self.n,
            a: self.a.iter().zip(&o.a).map(|(&x, &y)| x + y).collect(),
        }
    }

    fn scale(&self, k: f64) -> DdMatrix {
        DdMatrix {
            n: self.n,
            a: self.a.iter().map(|x| x.mul_f64(k)).collect(),
        }
    }

    fn div_f64(&self, k: f64) -> DdMatrix {
        let k = Dd::from_f64(k);
        DdMatrix {
            n: self.n,
            a: self.a.iter().map(|&x| x / k).collect(),
        }
    }

    /// The largest absolute row sum.
    fn norm_inf(&self) -> f64 {
        (0..self.n)
            .map(|i| {
                (0..self.n)
                    .map(|j| self.at(i, j).to_f64().abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// `e^M` by scaling (an exact power of two), a Taylor series to double-double
    /// precision, and squaring.
    fn exp(&self) -> DdMatrix {
        let norm = self.norm_inf();
        if !norm.is_finite() {
            // An infinite or NaN entry: the result is not finite either, and its scaling
            // would ask for 2^31 squarings. The caller refuses the non-finite result.
            return self.scale(f64::NAN);
        }
        // A finite norm is below 2^1024, so at most 1025 squarings.
        let squarings = if norm > 0.5 {
            (norm / 0.5).log2().ceil() as i32
        } else {
            0
        };
        let m = self.scale(2f64.powi(-squarings));
        let mut sum = DdMatrix::identity(self.n);
        let mut term = DdMatrix::identity(self.n);
        for k in 1..60_u32 {
            // Divided by k in double-double: a double 1/k would round every term by
            // 1e-17 and cap the exponential at double accuracy.
            term = term.mul(&m).div_f64(f64::from(k));
            sum = sum.add(&term);
            if term.norm_inf() <= 1e-36 * sum.norm_inf() {
                break;
            }
        }
        for _ in 0..squarings {
            sum = sum.mul(&sum);
        }
        sum
    }
}

/// The ZOH model: its factored form and the multiple zeros its numerator has.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretized {
    /// `k · q^d · Π(1 − zᵢq)/Π(1 − pⱼq)`.
    pub zpk: Zpk,
    /// Zeros the numerator's coefficients define only as a multiple root.
    pub multiple_zeros: Vec<super::roots::Multiple>,
}

/// A continuous state space `x' = A x + B u, y = C x + D u` with `A` block lower
/// triangular.
#[derive(Debug, Clone, Copy)]
pub struct Continuous<'a> {
    /// `A`.
    pub a: &'a DMatrix<f64>,
    /// `B`.
    pub b: &'a DVector<f64>,
    /// `C`.
    pub c: &'a RowDVector<f64>,
    /// `D`.
    pub d: f64,
    /// The eigenvalues of `A`, known analytically.
    pub poles: &'a [Complex64],
    /// The sizes of `A`'s diagonal blocks, in order (their sum is the order).
    pub blocks: &'a [usize],
}

/// ZOH of a continuous state space at period `t`, with `extra_delay` samples of
/// computation delay.
///
/// The numerator needs a denominator consistent with `Φ` to the last double-double digit
/// (a zero cluster near z = 1 moves by 1e-8 for a denominator rounded to doubles), so
/// `A(q) = det(I − qΦ)` is formed from `Φ`'s own diagonal blocks, in double-double; the
/// model's poles are `e^{λT}` of the continuous ones.
pub fn zoh(sys: &Continuous<'_>, t: f64, extra_delay: usize) -> Result<Discretized> {
    zoh_delayed(sys, t, extra_delay, 0.0)
}

/// `e^{[[A, B], [0, 0]]·τ}` in double-double: `(e^{Aτ}, ∫₀^τ e^{Aσ} dσ B)` (Van Loan).
pub(super) fn van_loan(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    tau: f64,
) -> Result<(DdMatrix, Vec<Dd>)> {
    let n = a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(&(a * tau));
    m.view_mut((0, n), (n, 1)).copy_from(&(b * tau));
    if let Some(&x) = m.iter().find(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            what: "an entry of the continuous model's state-space matrices (a gain or \
                   frequency beyond the range of double precision)"
                .into(),
            value: x,
        });
    }
    let e = DdMatrix::from_f64(&m).exp();
    if !e.a.iter().all(|x| x.is_finite()) {
        return Err(Error::NonFinite {
            what: "the ZOH matrix exponential".into(),
            value: f64::NAN,
        });
    }
    let mut phi = DdMatrix::identity(n);
    for i in 0..n {
        for j in 0..n {
            phi.a[i * n + j] = e.at(i, j);
        }
    }
    let gamma = (0..n).map(|i| e.at(i, n)).collect();
    Ok((phi, gamma))
}

fn mat_vec(m: &DdMatrix, v: &[Dd]) -> Vec<Dd> {
    (0..m.n)
        .map(|i| (0..m.n).fold(Dd::ZERO, |s, j| s + m.at(i, j) * v[j]))
        .collect()
}

/// A delay of `ratio` samples as whole samples and the fraction; a fraction within
/// round-off of a whole sample is that sample (a delay written as 2·T in seconds is two
/// samples, not 2 − 1e-16).
pub(super) fn split_delay(ratio: f64) -> (f64, f64) {
    let whole = ratio.round();
    if (ratio - whole).abs() <= 1e-9 * ratio.max(1.0) {
        (whole, 0.0)
    } else {
        (ratio.floor(), ratio - ratio.floor())
    }
}

/// An input delay of `input_delay` seconds at sample period `t`, checked (finite, ≥ 0,
/// at most [`crate::limits::MAX_ORDER`] whole samples) and split into whole samples and
/// a fraction of one ([`split_delay`]).
pub(super) fn checked_delay(input_delay: f64, t: f64) -> Result<(usize, f64)> {
    if !(input_delay.is_finite() && input_delay >= 0.0) {
        return Err(Error::OutOfRange {
            what: "the input delay".into(),
            expected: "finite and at least 0 s".into(),
            value: input_delay,
        });
    }
    let (whole, fraction) = split_delay(input_delay / t);
    if whole > crate::limits::MAX_ORDER as f64 {
        return Err(Error::OutOfRange {
            what: "the input delay".into(),
            expected: format!("at most {} samples", crate::limits::MAX_ORDER),
            value: input_delay,
        });
    }
    Ok((whole as usize, fraction))
}

/// ZOH of a continuous state space whose input arrives `input_delay` seconds late (any
/// value ≥ 0: whole samples plus a fraction), discretized exactly.
///
/// With `τ = (m + f)·T`, `0 < f < 1`, the held input reaches the plant as `u[k−m−1]` for
/// the first `fT` of each period and `u[k−m]` for the rest, so
/// `x[k+1] = Φ x[k] + Γ₀ u[k−m] + Γ₁ u[k−m−1]` with `Γ₀ = ∫₀^{(1−f)T} e^{Aσ} dσ B` and
/// `Γ₁ = e^{A(1−f)T} ∫₀^{fT} e^{Aσ} dσ B` (the modified z-transform). In `q = z⁻¹`:
/// `G(q) = q^{m+1} [D + C (I − qΦ)⁻¹ (Γ₀ + q Γ₁)]`; the fraction adds a sample of delay and
/// a zero.
pub fn zoh_delayed(
    sys: &Continuous<'_>,
    t: f64,
    extra_delay: usize,
    input_delay: f64,
) -> Result<Discretized> {
    let Continuous {
        a,
        b,
        c,
        d,
        poles,
        blocks,
    } = *sys;
    let n = a.nrows();
    let (m, f) = checked_delay(input_delay, t)?;
    // Whole samples: one exponential over T. A fraction: one over (1 − f)T and one over
    // fT, and Φ = e^{A(1−f)T} e^{AfT} from them.
    let parts = if f == 0.0 {
        None
    } else {
        Some((van_loan(a, b, (1.0 - f) * t)?, van_loan(a, b, f * t)?))
    };
    let (phi, gamma) = match &parts {
        None => van_loan(a, b, t)?,
        Some(((phi1, _), (phi2, _))) => (phi1.mul(phi2), Vec::new()),
    };
    // Markov parameters of the bracket: g₀, g₁, … with the bracket's delay `offset`.
    let (g, offset) = if let Some(((phi1, gamma0), (_, g2))) = parts {
        // G = q^{m+1} [D + Σ_{k≥0} qᵏ C Φᵏ (Γ₀ + Φ⁻¹ Γ₁ [k ≥ 1])].
        let gamma1 = mat_vec(&phi1, &g2);
        let mut v0 = gamma0;
        let mut v1 = gamma1;
        let mut h = vec![Dd::from_f64(d) + dot(c, &v0)];
        for _ in 0..n {
            v0 = mat_vec(&phi, &v0);
            h.push(dot(c, &v0) + dot(c, &v1));
            v1 = mat_vec(&phi, &v1);
        }
        (h, m + 1)
    } else {
        // G = q^m [D + Σ_{k≥1} qᵏ C Φᵏ⁻¹ Γ].
        let mut v = gamma;
        let mut h = vec![Dd::from_f64(d)];
        for _ in 0..n {
            h.push(dot(c, &v));
            v = mat_vec(&phi, &v);
        }
        (h, m)
    };
    // Discrete poles e^{λT}; A(q) = det(I − qΦ) = Π det(I − qΦᵢᵢ) over the diagonal
    // blocks; B(q) = A(q)·H(q) mod q^{n+1}.
    let zpoles: Vec<Complex64> = poles.iter().map(|l| (l * t).exp()).collect();
    let den = block_char_poly(&phi, blocks);
    let num: Vec<Dd> = (0..=n)
        .map(|j| {
            (0..=j).fold(Dd::ZERO, |s, i| {
                s + den.c.get(i).copied().unwrap_or(Dd::ZERO) * g[j - i]
            })
        })
        .collect();
    if !num.iter().all(|x| x.is_finite()) {
        return Err(Error::NonFinite {
            what: "the ZOH-discretized numerator".into(),
            value: f64::NAN,
        });
    }
    let lead = num.iter().take_while(|x| x.hi == 0.0).count();
    if lead == num.len() {
        return Err(Error::ZeroPolynomial {
            what: "the ZOH-discretized numerator".into(),
        });
    }
    // Zeros in z: the roots of z^m B(1/z), i.e. of B's coefficients reversed.
    let body = &num[lead..];
    let gain = body[0].to_f64();
    let mut rev = body.to_vec();
    rev.reverse();
    let Roots { roots, multiple } = roots_of(&DdPoly { c: rev });
    Ok(Discretized {
        zpk: Zpk::new(roots, zpoles, gain, lead + offset + extra_delay),
        multiple_zeros: multiple,
    })
}

fn dot(c: &RowDVector<f64>, v: &[Dd]) -> Dd {
    (0..v.len())
        .map(|i| v[i].mul_f64(c[i]))
        .fold(Dd::ZERO, |s, x| s + x)
}

/// `det(I − qΦ)` for `Φ` block lower triangular with diagonal blocks of `blocks` sizes
/// (1 or 2): `Π (1 − tr(Φᵢᵢ) q + det(Φᵢᵢ) q²)`, in double-double.
fn block_char_poly(e: &DdMatrix, blocks: &[usize]) -> DdPoly {
    let mut p = DdPoly::one();
    let mut i = 0;
    for &size in blocks {
        let f = if size == 1 {
            DdPoly {
                c: vec![Dd::ONE, -e.at(i, i)],
            }
        } else {
            {
                let (a, b, c, d) = (
                    e.at(i, i),
                    e.at(i, i + 1),
                    e.at(i + 1, i),
                    e.at(i + 1, i + 1),
                );
                DdPoly {
                    c: vec![Dd::ONE, -(a + d), a * d - b * c],
                }
            }
        };
        p = p.mul(&f);
        i += size;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exponential_of_a_rotation() {
        // e^{[[0, −θ], [θ, 0]]} = [[cos θ, −sin θ], [sin θ, cos θ]].
        let th = 0.7;
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -th, th, 0.0]);
        let e = DdMatrix::from_f64(&m).exp();
        assert!((e.at(0, 0).to_f64() - th.cos()).abs() < 1e-16);
        assert!((e.at(1, 0).to_f64() - th.sin()).abs() < 1e-16);
        // A large argument goes through squarings.
        let m = DMatrix::from_row_slice(1, 1, &[-20.0]);
        let e = DdMatrix::from_f64(&m).exp();
        assert!((e.at(0, 0).to_f64() / (-20.0_f64).exp() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn an_infinite_entry_gives_a_non_finite_result_at_once() {
        // Was ~2^31 squarings of an infinite norm: a hang.
        let m = DMatrix::from_row_slice(2, 2, &[f64::INFINITY, 1.0, 0.0, -1.0]);
        let e = DdMatrix::from_f64(&m).exp();
        assert!(e.a.iter().any(|x| !x.is_finite()));
        let a = DMatrix::from_row_slice(1, 1, &[-1.0]);
        let b = DVector::from_row_slice(&[f64::INFINITY]);
        assert!(matches!(
            van_loan(&a, &b, 1e-3),
            Err(Error::NonFinite { .. })
        ));
    }
}
