//! Continuous modal models and their zero-order-hold discretization.
//!
//! A modal plant is a *sum* of modes with signed modal gains (a noncollocated structure
//! has residues of both signs), optionally in series with further factors:
//!
//! - rigid body `K / s²`,
//! - mode `K ωₙ² / (s² + 2ζωₙ s + ωₙ²)` (DC gain `K`; `K ωₙ²` is its residue, the
//!   high-frequency gain that a shift of `ωₙ` keeps).
//!
//! The sum (and products) are assembled as one continuous state space and discretized by
//! [`super::zoh`]: a double-double Van Loan exponential, poles `e^{λT}` of the known
//! continuous poles, the numerator from Markov parameters in double-double, so that the
//! zeros keep their digits at any sample rate.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{zoh::Discretized, zpk::Zpk};
use crate::error::{Error, Result};

/// One term of a modal sum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModalTerm {
    /// `K / s²`.
    Rigid {
        /// High-frequency gain `K`.
        gain: f64,
    },
    /// First-order lag `K ω / (s + ω)`, `ω = 2π·hz` (an actuator or amplifier pole).
    Lag {
        /// Corner frequency in Hz.
        hz: f64,
        /// DC gain `K`.
        gain: f64,
    },
    /// `K ωₙ² / (s² + 2ζωₙ s + ωₙ²)`, `ωₙ = 2π·hz`.
    Mode {
        /// Natural frequency in Hz.
        hz: f64,
        /// Damping ratio ζ ≥ 0.
        zeta: f64,
        /// DC gain `K` (signed modal gain).
        gain: f64,
    },
}

impl ModalTerm {
    /// A unit-DC-gain resonance `ω²/(s² + 2ζωs + ω²)`.
    pub fn resonance(hz: f64, zeta: f64) -> Self {
        ModalTerm::Mode {
            hz,
            zeta,
            gain: 1.0,
        }
    }

    /// Continuous poles of the term.
    pub fn poles(&self) -> Vec<Complex64> {
        match *self {
            ModalTerm::Rigid { .. } => vec![Complex64::new(0.0, 0.0); 2],
            ModalTerm::Lag { hz, .. } => vec![Complex64::new(-std::f64::consts::TAU * hz, 0.0)],
            ModalTerm::Mode { hz, zeta, .. } => {
                second_order_poles(std::f64::consts::TAU * hz, zeta).to_vec()
            }
        }
    }

    fn state_space(&self) -> ContinuousSs {
        match *self {
            ModalTerm::Rigid { gain } => ContinuousSs {
                a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
                b: DVector::from_column_slice(&[0.0, 1.0]),
                c: RowDVector::from_row_slice(&[gain, 0.0]),
                d: 0.0,
                poles: self.poles(),
                blocks: vec![2],
            },
            ModalTerm::Lag { hz, gain } => {
                let w = std::f64::consts::TAU * hz;
                ContinuousSs {
                    a: DMatrix::from_element(1, 1, -w),
                    b: DVector::from_element(1, w),
                    c: RowDVector::from_element(1, gain),
                    d: 0.0,
                    poles: self.poles(),
                    blocks: vec![1],
                }
            }
            ModalTerm::Mode { hz, zeta, gain } => {
                // Balanced form: x₁' = ω x₂, x₂' = −ω x₁ − 2ζω x₂ + ω u, y = K x₁.
                let w = std::f64::consts::TAU * hz;
                ContinuousSs {
                    a: DMatrix::from_row_slice(2, 2, &[0.0, w, -w, -2.0 * zeta * w]),
                    b: DVector::from_column_slice(&[0.0, w]),
                    c: RowDVector::from_row_slice(&[gain, 0.0]),
                    d: 0.0,
                    poles: self.poles(),
                    blocks: vec![2],
                }
            }
        }
    }

    /// The term's transfer function at the complex frequency `s`.
    pub fn eval_s(&self, s: Complex64) -> Complex64 {
        match *self {
            ModalTerm::Rigid { gain } => gain / (s * s),
            ModalTerm::Lag { hz, gain } => {
                let w = std::f64::consts::TAU * hz;
                gain * w / (s + w)
            }
            ModalTerm::Mode { hz, zeta, gain } => {
                let w = std::f64::consts::TAU * hz;
                gain * w * w / (s * s + 2.0 * zeta * w * s + w * w)
            }
        }
    }
}

/// Poles of `s² + 2ζω s + ω²`.
fn second_order_poles(w: f64, zeta: f64) -> [Complex64; 2] {
    if zeta < 1.0 {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        [
            Complex64::new(-zeta * w, wd),
            Complex64::new(-zeta * w, -wd),
        ]
    } else {
        let r = w * (zeta * zeta - 1.0).sqrt();
        // −ζω ± r without cancellation for the slow root: product of roots is ω².
        let fast = -zeta * w - r;
        [Complex64::new(fast, 0.0), Complex64::new(w * w / fast, 0.0)]
    }
}

/// A continuous product of modal sums: `Π_f Σ_t term_{f,t}`, times a gain.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalModel {
    /// Factors in series; each factor is a sum of terms.
    pub factors: Vec<Vec<ModalTerm>>,
    /// Overall gain.
    pub gain: f64,
}

impl ModalModel {
    /// A single modal sum.
    pub fn sum(terms: Vec<ModalTerm>) -> Self {
        Self {
            factors: vec![terms],
            gain: 1.0,
        }
    }

    /// `G(s)` at a complex frequency.
    pub fn eval_s(&self, s: Complex64) -> Complex64 {
        self.factors
            .iter()
            .map(|f| f.iter().map(|t| t.eval_s(s)).sum::<Complex64>())
            .product::<Complex64>()
            * self.gain
    }

    /// ZOH discretization at sample period `t` seconds plus `extra_delay` samples of
    /// computation delay.
    pub fn zoh(&self, t: f64, extra_delay: usize) -> Result<Zpk> {
        self.discretize(t, extra_delay).map(|d| d.zpk)
    }

    /// [`ModalModel::zoh`], with the multiple zeros its numerator has.
    pub fn discretize(&self, t: f64, extra_delay: usize) -> Result<Discretized> {
        self.discretize_delayed(t, extra_delay, 0.0)
    }

    /// [`ModalModel::discretize`] with the input arriving `input_delay` seconds late (any
    /// value ≥ 0; see [`super::zoh::zoh_delayed`]).
    pub fn discretize_delayed(
        &self,
        t: f64,
        extra_delay: usize,
        input_delay: f64,
    ) -> Result<Discretized> {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::OutOfRange {
                what: "the sample period".into(),
                expected: "positive and finite".into(),
                value: t,
            });
        }
        self.state_space()?.zoh(t, extra_delay, input_delay)
    }

    /// The model as one continuous state space (block lower triangular, its poles known).
    pub(crate) fn state_space(&self) -> Result<ContinuousSs> {
        let mut ss: Option<ContinuousSs> = None;
        for f in &self.factors {
            let mut sum: Option<ContinuousSs> = None;
            for term in f {
                let s = term.state_space();
                sum = Some(match sum {
                    None => s,
                    Some(acc) => acc.parallel(&s),
                });
            }
            let Some(sum) = sum else {
                return Err(Error::EmptyPolynomial {
                    what: "a modal factor with no modes".into(),
                });
            };
            ss = Some(match ss {
                None => sum,
                Some(acc) => acc.series(&sum),
            });
        }
        let Some(mut ss) = ss else {
            return Err(Error::EmptyPolynomial {
                what: "a modal model with no factors".into(),
            });
        };
        ss.c *= self.gain;
        Ok(ss)
    }
}

/// Continuous state space with its (analytically known) poles.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ContinuousSs {
    /// Sizes of the diagonal blocks of `a` (one per term, in order): `a` is block lower
    /// triangular, so its characteristic polynomial is the product of theirs.
    pub(crate) blocks: Vec<usize>,
    pub(crate) a: DMatrix<f64>,
    pub(crate) b: DVector<f64>,
    pub(crate) c: RowDVector<f64>,
    pub(crate) d: f64,
    pub(crate) poles: Vec<Complex64>,
}

impl ContinuousSs {
    fn order(&self) -> usize {
        self.a.nrows()
    }

    fn parallel(&self, o: &ContinuousSs) -> ContinuousSs {
        let (n1, n2) = (self.order(), o.order());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&o.a);
        let b = DVector::from_iterator(n1 + n2, self.b.iter().chain(o.b.iter()).copied());
        let c = RowDVector::from_iterator(n1 + n2, self.c.iter().chain(o.c.iter()).copied());
        let mut poles = self.poles.clone();
        poles.extend_from_slice(&o.poles);
        ContinuousSs {
            a,
            b,
            c,
            d: self.d + o.d,
            poles,
            blocks: [self.blocks.clone(), o.blocks.clone()].concat(),
        }
    }

    pub(crate) fn series(&self, next: &ContinuousSs) -> ContinuousSs {
        let (n1, n2) = (self.order(), next.order());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        a.view_mut((n1, 0), (n2, n1))
            .copy_from(&(&next.b * &self.c));
        let mut b = DVector::zeros(n1 + n2);
        b.rows_mut(0, n1).copy_from(&self.b);
        b.rows_mut(n1, n2).copy_from(&(&next.b * self.d));
        let mut c = RowDVector::zeros(n1 + n2);
        c.columns_mut(0, n1).copy_from(&(&self.c * next.d));
        c.columns_mut(n1, n2).copy_from(&next.c);
        let mut poles = self.poles.clone();
        poles.extend_from_slice(&next.poles);
        ContinuousSs {
            a,
            b,
            c,
            d: self.d * next.d,
            poles,
            blocks: [self.blocks.clone(), next.blocks.clone()].concat(),
        }
    }

    pub(crate) fn zoh(&self, t: f64, extra_delay: usize, input_delay: f64) -> Result<Discretized> {
        super::zoh::zoh_delayed(
            &super::zoh::Continuous {
                a: &self.a,
                b: &self.b,
                c: &self.c,
                d: self.d,
                poles: &self.poles,
                blocks: &self.blocks,
            },
            t,
            extra_delay,
            input_delay,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::sections::Sections;
    use approx::assert_relative_eq;

    #[test]
    fn zoh_of_double_integrator_is_the_closed_form() {
        // ZOH{1/s²} = T²/2 · (q + q²)/(1 − q)².
        for fs in [1e3, 15e3, 1e5] {
            let t = 1.0 / fs;
            let g = ModalModel::sum(vec![ModalTerm::Rigid { gain: 1.0 }])
                .zoh(t, 0)
                .unwrap();
            assert_eq!(g.delay, 1);
            assert_relative_eq!(g.gain, t * t / 2.0, max_relative = 1e-14);
            assert_eq!(g.zeros.len(), 1);
            assert_relative_eq!(g.zeros[0].re, -1.0, max_relative = 1e-12);
            assert!(g.poles.iter().all(|p| *p == Complex64::new(1.0, 0.0)));
        }
    }

    /// Unit step response of `K ω²/(s² + 2ζωs + ω²)` in closed form.
    fn mode_step(hz: f64, zeta: f64, gain: f64, t: f64) -> f64 {
        let w = std::f64::consts::TAU * hz;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let s = zeta * w;
        gain * (1.0 - (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin()))
    }

    #[test]
    fn zoh_step_response_matches_continuous_at_the_samples() {
        // ZOH is exact for step inputs: the discrete step response equals the continuous
        // one at t = kT. Checked for a sum of modes with signed gains, the independent
        // side being the closed-form continuous step response.
        let fs = 15_000.0;
        let terms = vec![
            ModalTerm::Mode {
                hz: 90.0,
                zeta: 0.3,
                gain: 1.0,
            },
            ModalTerm::Mode {
                hz: 3500.0,
                zeta: 0.04,
                gain: -0.2,
            },
            ModalTerm::Mode {
                hz: 5000.0,
                zeta: 0.1,
                gain: 0.05,
            },
        ];
        let g = ModalModel::sum(terms.clone()).zoh(1.0 / fs, 0).unwrap();
        let step = vec![1.0; 600];
        let y = Sections::from_zpk(&g).filter(&step);
        for (k, yk) in y.iter().enumerate() {
            let t = k as f64 / fs;
            let want: f64 = terms
                .iter()
                .map(|m| match *m {
                    ModalTerm::Mode { hz, zeta, gain } => mode_step(hz, zeta, gain, t),
                    ModalTerm::Rigid { .. } | ModalTerm::Lag { .. } => unreachable!(),
                })
                .sum();
            assert!((yk - want).abs() < 1e-12, "k = {k}: {yk} vs {want}");
        }
    }

    #[test]
    fn series_product_matches_frequency_response_at_low_frequency() {
        let m = ModalModel {
            factors: vec![
                vec![ModalTerm::Rigid { gain: 2.0e6 }],
                vec![ModalTerm::resonance(3500.0, 0.04)],
            ],
            gain: 1.0,
        };
        let fs = 15_000.0;
        let g = m.zoh(1.0 / fs, 1).unwrap();
        assert_eq!(g.delay, 2);
        assert_eq!(g.poles.len(), 4);
        // At low frequency ZOH ≈ continuous · e^{−sT/2} (half-sample hold) · e^{−sT} (delay).
        let f = 5.0;
        let s = Complex64::new(0.0, std::f64::consts::TAU * f);
        let want = m.eval_s(s) * (-s * 1.5 / fs).exp();
        let got = g.freq_response(&[f], fs)[0];
        assert_relative_eq!((got / want).norm(), 1.0, epsilon = 1e-5);
        assert!((got / want).arg().abs() < 1e-5);
    }

    #[test]
    fn overdamped_poles_are_real() {
        let p = second_order_poles(100.0, 2.0);
        assert_eq!(p[0].im, 0.0);
        assert_relative_eq!(p[0].re * p[1].re, 1e4, max_relative = 1e-14);
    }
}
