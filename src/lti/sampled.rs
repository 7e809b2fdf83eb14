//! A continuous model behind a zero-order hold, kept as a state space: the update from
//! sample to sample (what final-state control steers); its output between the samples is
//! [`super::intersample`]'s.
//!
//! With the input arriving `τ = (m + f)·T` late (`m` whole samples, `0 ≤ f < 1`), the held
//! input reaches the plant as `u[k−m−1]` for the first `fT` of period `k` and as `u[k−m]`
//! for the rest (the modified z-transform of [`super::zoh::zoh_delayed`]):
//!
//! ```text
//! x[k+1] = Φ x[k] + Γ₀ u[k−m] + Γ₁ u[k−m−1]
//! Γ₀ = ∫₀^{(1−f)T} e^{Aσ} dσ B,   Γ₁ = e^{A(1−f)T} ∫₀^{fT} e^{Aσ} dσ B
//! ```
//!
//! Every exponential is the double-double Van Loan one the ZOH discretization uses,
//! rounded to doubles once.

use nalgebra::{DMatrix, DVector, RowDVector};

use super::{
    intersample::Intersample,
    modal::ContinuousSs,
    zoh::{checked_delay, van_loan},
};
use crate::error::{Error, Result};

/// A continuous model sampled at period `T` behind an input delay.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledSs {
    /// `Φ = e^{AT}`.
    pub phi: DMatrix<f64>,
    /// `Γ₀`, the input `u[k−m]`'s column.
    pub gamma0: DVector<f64>,
    /// `Γ₁`, the input `u[k−m−1]`'s column (zero without a fraction of a sample).
    pub gamma1: DVector<f64>,
    /// `C`.
    pub c: RowDVector<f64>,
    /// `D`.
    pub d: f64,
    /// Whole samples of input delay, `m`.
    pub whole: usize,
    /// The fraction of a sample, `f` (0 when the delay is whole samples).
    pub fraction: f64,
    /// The sample period `T`, seconds.
    pub t: f64,
    /// The continuous model `(A, B)`, for the partial-interval exponentials (`None`: a
    /// model given in discrete time, which has no output between the samples).
    continuous: Option<(DMatrix<f64>, DVector<f64>)>,
    /// The order of a minimal realization of the model given in discrete time, where its
    /// state space (a shift register for its delay, then its sections) has more states
    /// than that: the zeros at `z = 0` a numerator shorter than its denominator puts in
    /// the sections cancel poles of the delay. `None` for a sampled continuous model.
    minimal: Option<usize>,
}

/// Refuse a between-sample grid of `per_sample` points outside the limits table.
pub fn check_points(per_sample: usize) -> Result<()> {
    if per_sample == 0 || per_sample > crate::limits::MAX_INTERSAMPLE {
        return Err(Error::OutOfRange {
            what: "the points per sample between samples (intersample)".into(),
            expected: format!("1 to {}", crate::limits::MAX_INTERSAMPLE),
            value: per_sample as f64,
        });
    }
    Ok(())
}

impl SampledSs {
    /// Sample `ss` at period `t` seconds behind an input delay of `input_delay` seconds.
    pub(crate) fn new(ss: &ContinuousSs, t: f64, input_delay: f64) -> Result<Self> {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::OutOfRange {
                what: "the sample period".into(),
                expected: "positive and finite".into(),
                value: t,
            });
        }
        let (whole, fraction) = checked_delay(input_delay, t)?;
        let (a, b) = (&ss.a, &ss.b);
        let (phi, gamma0, gamma1) = if fraction == 0.0 {
            let (phi, g) = van_loan(a, b, t)?;
            (phi.to_f64(), dd_vec(&g), DVector::zeros(a.nrows()))
        } else {
            let (phi_late, g0) = van_loan(a, b, (1.0 - fraction) * t)?;
            let (phi_early, g_early) = van_loan(a, b, fraction * t)?;
            let phi_late = phi_late.to_f64();
            let g1 = &phi_late * dd_vec(&g_early);
            (phi_late * phi_early.to_f64(), dd_vec(&g0), g1)
        };
        Ok(Self {
            phi,
            gamma0,
            gamma1,
            c: ss.c.clone(),
            d: ss.d,
            whole,
            fraction,
            t,
            continuous: Some((a.clone(), b.clone())),
            minimal: None,
        })
    }

    /// A model given in discrete time (`x⁺ = A x + B u`, `y = C x + D u`, its delay in
    /// the state), sampled at period `t` seconds, whose minimal realization has
    /// `minimal` states (at most `ss`'s): the same state space to steer, with no output
    /// between the samples ([`SampledSs::intersample`] gives the samples only).
    pub fn discrete(ss: &super::Ss, t: f64, minimal: usize) -> Self {
        let n = ss.order();
        Self {
            phi: ss.a.clone(),
            gamma0: ss.b.clone(),
            gamma1: DVector::zeros(n),
            c: ss.c.clone(),
            d: ss.d,
            whole: 0,
            fraction: 0.0,
            t,
            continuous: None,
            minimal: Some(minimal.min(n)),
        }
    }

    /// The order of the model's minimal realization with its delayed inputs: the
    /// augmented state's dimension for a sampled continuous model (its delay line is
    /// state, as final-state control counts it), less for a model given in discrete time
    /// whose realization has states that cancel ([`SampledSs::discrete`]).
    pub fn minimal_order(&self) -> usize {
        self.minimal.unwrap_or(self.order() + self.lag())
    }

    /// True when the model has a continuous output between the samples (it was sampled
    /// from a continuous model, not given in discrete time).
    pub fn is_continuous(&self) -> bool {
        self.continuous.is_some()
    }

    /// Order of the continuous model.
    pub fn order(&self) -> usize {
        self.phi.nrows()
    }

    /// Inputs the model holds in its delay line: `m`, plus one for a fraction.
    pub fn lag(&self) -> usize {
        self.whole + usize::from(self.fraction > 0.0)
    }

    /// The model as one discrete state space in the input `u[k]`, the delayed inputs
    /// appended to the state: `ξ = [x; u[k−1]; …; u[k−lag]]`,
    /// `ξ[k+1] = F ξ[k] + G u[k]`, `y[k] = H ξ[k] + J u[k]`.
    pub fn augmented(&self) -> Augmented {
        let (n, lag) = (self.order(), self.lag());
        let dim = n + lag;
        let mut f = DMatrix::zeros(dim, dim);
        let mut g = DVector::zeros(dim);
        f.view_mut((0, 0), (n, n)).copy_from(&self.phi);
        // Where u[k−j] lives: the input itself (j = 0) or slot n + j − 1.
        let mut add_input = |j: usize, col: &DVector<f64>, f: &mut DMatrix<f64>| {
            if j == 0 {
                g.rows_mut(0, n).copy_from(col);
            } else {
                f.view_mut((0, n + j - 1), (n, 1)).copy_from(col);
            }
        };
        add_input(self.whole, &self.gamma0, &mut f);
        if self.fraction > 0.0 {
            add_input(self.whole + 1, &self.gamma1, &mut f);
        }
        if lag > 0 {
            g[n] = 1.0;
            for j in 1..lag {
                f[(n + j, n + j - 1)] = 1.0;
            }
        }
        let mut h = RowDVector::zeros(dim);
        h.columns_mut(0, n).copy_from(&self.c);
        // D acts on the input the plant sees at the sample instant.
        let mut j = 0.0;
        if self.d != 0.0 {
            let at = self.lag();
            if at == 0 {
                j = self.d;
            } else {
                h[n + at - 1] += self.d;
            }
        }
        Augmented { f, g, h, j }
    }

    /// The output between the samples, `per_sample` points per period (`δ = iT/M`).
    /// A model given in discrete time has its samples alone (`per_sample` 1).
    pub fn intersample(&self, per_sample: usize) -> Result<Intersample> {
        Intersample::of(self, per_sample)
    }

    /// The continuous model `(A, B)` (`None`: given in discrete time).
    pub(super) fn continuous(&self) -> Option<(&DMatrix<f64>, &DVector<f64>)> {
        self.continuous.as_ref().map(|(a, b)| (a, b))
    }
}

/// A vector of double-doubles rounded to doubles.
pub(super) fn dd_vec(v: &[super::dd::Dd]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| x.to_f64()))
}

/// `ξ[k+1] = F ξ[k] + G u[k]`, `y[k] = H ξ[k] + J u[k]`: a sampled model with its delay
/// line in the state.
#[derive(Debug, Clone, PartialEq)]
pub struct Augmented {
    /// `F`.
    pub f: DMatrix<f64>,
    /// `G`.
    pub g: DVector<f64>,
    /// `H`.
    pub h: RowDVector<f64>,
    /// `J`.
    pub j: f64,
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::lti::{ModalModel, ModalTerm};

    pub(in crate::lti) fn rigid() -> ContinuousSs {
        ModalModel::sum(vec![ModalTerm::Rigid { gain: 2.0 }])
            .state_space()
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// A rigid body and a 300 Hz mode.
    pub(in crate::lti) fn rigid_and_mode() -> ContinuousSs {
        ModalModel::sum(vec![
            ModalTerm::Rigid { gain: 1.0 },
            ModalTerm::resonance(300.0, 0.02),
        ])
        .state_space()
        .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_augmented_model_at_the_samples_equals_the_grid_at_offset_zero() {
        let ss = rigid_and_mode();
        let t = 1e-4;
        let s = SampledSs::new(&ss, t, 0.4 * t).unwrap_or_else(|e| panic!("{e}"));
        let u: Vec<f64> = (0..40).map(|k| f64::from((k * 7) % 5) - 2.0).collect();
        let grid = s
            .intersample(3)
            .unwrap_or_else(|e| panic!("{e}"))
            .output(&u);
        let aug = s.augmented();
        let mut xi = DVector::zeros(aug.f.nrows());
        for (k, &uk) in u.iter().enumerate() {
            let y = (&aug.h * &xi)[0] + aug.j * uk;
            assert!((y - grid[3 * k]).abs() <= 1e-12 * (1.0 + y.abs()), "{k}");
            xi = &aug.f * &xi + &aug.g * uk;
        }
    }
}
