//! A continuous model behind a zero-order hold, kept as a state space: the update from
//! sample to sample (what final-state control steers) and the output *between* the
//! samples (what a head-position judge on the continuous output sees).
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
//! and at `t = kT + δ`, `0 ≤ δ < T`, the output follows from the state at the sample by
//! the partial-interval exponentials (never by stepping a finer grid, so nothing
//! accumulates between samples):
//!
//! ```text
//! δ ≤ fT:  y = C e^{Aδ} x[k] + (C Γ(δ) + D) u[k−m−1]
//! δ > fT:  y = C e^{Aδ} x[k] + C e^{A(δ−fT)} Γ(fT) u[k−m−1] + (C Γ(δ−fT) + D) u[k−m]
//! ```
//!
//! with `Γ(τ) = ∫₀^τ e^{Aσ} dσ B`. Every exponential is the double-double Van Loan one
//! the ZOH discretization uses, rounded to doubles once.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{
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
        check_points(per_sample)?;
        let n = self.order();
        let Some((a, b)) = &self.continuous else {
            if per_sample > 1 {
                return Err(Error::Invalid {
                    what: "the output between the samples".into(),
                    why: "the plant is given in discrete time (coefficients or z-plane \
                          roots), so it has no continuous output between the samples: judge \
                          it at the samples (intersample 1), or give it as Modal, Continuous \
                          or ContinuousZpk"
                        .into(),
                });
            }
            // At the sample instants: y[k] = C x[k] + D u[k].
            return Ok(Intersample {
                phi: SparseRows::of(&self.phi),
                blocks: diagonal_blocks(&self.phi),
                sampled: self.clone(),
                offsets: vec![Offset {
                    row: self.c.clone(),
                    early: 0.0,
                    late: self.d,
                }],
            });
        };
        let ft = self.fraction * self.t;
        let (_, g_f) = van_loan(a, b, ft)?;
        let g_f = dd_vec(&g_f);
        let mut offsets = Vec::with_capacity(per_sample);
        for i in 0..per_sample {
            let delta = self.t * i as f64 / per_sample as f64;
            let (e, g) = van_loan(a, b, delta)?;
            let row = &self.c * e.to_f64();
            let g = dd_vec(&g);
            let (early, late) = if self.fraction == 0.0 {
                (0.0, (&self.c * g)[0] + self.d)
            } else if delta <= ft {
                ((&self.c * g)[0] + self.d, 0.0)
            } else {
                let (e2, g2) = van_loan(a, b, delta - ft)?;
                let early = (&self.c * (e2.to_f64() * &g_f))[0];
                (early, (&self.c * dd_vec(&g2))[0] + self.d)
            };
            offsets.push(Offset {
                row: RowDVector::from_iterator(n, row.iter().copied()),
                early,
                late,
            });
        }
        Ok(Intersample {
            phi: SparseRows::of(&self.phi),
            blocks: diagonal_blocks(&self.phi),
            sampled: self.clone(),
            offsets,
        })
    }
}

/// `Σ aᵢ bᵢ` in four partial sums (vectorizable): a grid point's free response, which
/// runs for every point of every judged seek.
#[inline]
fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0_f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

fn dd_vec(v: &[super::dd::Dd]) -> DVector<f64> {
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

/// One point between the samples: `y(kT + δ) = row·x[k] + early·u[k−m−1] + late·u[k−m]`.
#[derive(Debug, Clone, PartialEq)]
struct Offset {
    row: RowDVector<f64>,
    early: f64,
    late: f64,
}

/// The continuous output on a grid of `M` points per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Intersample {
    sampled: SampledSs,
    offsets: Vec<Offset>,
    /// `Φ` by its nonzero entries: a modal model's is block diagonal, so the state
    /// update, which runs once per sample of every judged seek, skips its zeros.
    phi: SparseRows,
    /// The states of each diagonal block of `Φ` (states coupled through its nonzeros):
    /// `(zI − Φ)⁻¹` is solved block by block.
    blocks: Vec<Vec<usize>>,
}

/// The index sets of `m`'s diagonal blocks: the connected components of the graph whose
/// edges are its nonzero entries, each sorted.
fn diagonal_blocks(m: &DMatrix<f64>) -> Vec<Vec<usize>> {
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    let n = m.nrows();
    let mut root: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in 0..n {
            if i != j && m[(i, j)] != 0.0 {
                let (a, b) = (find(&mut root, i), find(&mut root, j));
                root[a.max(b)] = a.min(b);
            }
        }
    }
    let mut blocks: Vec<Vec<usize>> = Vec::new();
    let mut which = vec![usize::MAX; n];
    for i in 0..n {
        let r = find(&mut root, i);
        if which[r] == usize::MAX {
            which[r] = blocks.len();
            blocks.push(Vec::new());
        }
        blocks[which[r]].push(i);
    }
    blocks
}

/// A matrix by rows of its nonzero entries (compressed sparse rows).
#[derive(Debug, Clone, PartialEq)]
struct SparseRows {
    /// Row `i`'s entries are `start[i]..start[i + 1]` of `col` and `val`.
    start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl SparseRows {
    fn of(m: &DMatrix<f64>) -> Self {
        let mut out = SparseRows {
            start: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                let v = m[(i, j)];
                if v != 0.0 {
                    out.col.push(j);
                    out.val.push(v);
                }
            }
            out.start.push(out.col.len());
        }
        out
    }

    /// Row `i` times `x`.
    #[inline]
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let r = self.start[i]..self.start[i + 1];
        self.col[r.clone()]
            .iter()
            .zip(&self.val[r])
            .map(|(&j, v)| v * x[j])
            .sum()
    }
}

impl Intersample {
    /// Points per sample, `M`.
    pub fn per_sample(&self) -> usize {
        self.offsets.len()
    }

    /// Order of the continuous model.
    pub fn order(&self) -> usize {
        self.sampled.order()
    }

    /// Inputs the model holds in its delay line ([`SampledSs::lag`]).
    pub fn lag(&self) -> usize {
        self.sampled.lag()
    }

    /// `P_i(z)` for every phase `i` of the grid: the transfer function from the held
    /// input `u[k]` to the output at `t = (k + i/M)·T`,
    ///
    /// ```text
    /// P_i(z) = row_i (zI − Φ)⁻¹ (Γ₀ z⁻ᵐ + Γ₁ z⁻ᵐ⁻¹) + early_i z⁻ᵐ⁻¹ + late_i z⁻ᵐ
    /// ```
    ///
    /// at a point `z` off `Φ`'s eigenvalues and the origin (`None` there, or where
    /// anything is not finite). `P_0` is the sampled plant.
    pub fn responses_at(&self, z: Complex64) -> Option<Vec<Complex64>> {
        let s = &self.sampled;
        let zm = z.powi(-i32::try_from(s.whole).ok()?);
        let zm1 = zm / z;
        let mut v = vec![Complex64::new(0.0, 0.0); s.order()];
        for block in &self.blocks {
            let b = block.len();
            let a = DMatrix::<Complex64>::from_fn(b, b, |r, c| {
                let entry = Complex64::new(-s.phi[(block[r], block[c])], 0.0);
                if r == c { entry + z } else { entry }
            });
            let rhs = DVector::<Complex64>::from_fn(b, |r, _| {
                s.gamma0[block[r]] * zm + s.gamma1[block[r]] * zm1
            });
            let x = a.lu().solve(&rhs)?;
            for (r, &i) in block.iter().enumerate() {
                v[i] = x[r];
            }
        }
        let out: Vec<Complex64> = self
            .offsets
            .iter()
            .map(|o| {
                o.row.iter().zip(&v).map(|(r, x)| x * *r).sum::<Complex64>()
                    + zm1 * o.early
                    + zm * o.late
            })
            .collect();
        out.iter()
            .all(|w| w.re.is_finite() && w.im.is_finite())
            .then_some(out)
    }

    /// The output at `t = (k + i/M)·T` for `k < u.len()`, from rest, for the held input
    /// sequence `u` (the controller's output, before the input delay): `y[k·M + i]`.
    pub fn output(&self, u: &[f64]) -> Vec<f64> {
        let mut y = Vec::with_capacity(u.len() * self.per_sample());
        self.run(u, |_, v| y.push(v));
        y
    }

    /// [`Intersample::output`] phase by phase: `y[i][k]` is the output at
    /// `t = (k + i/M)·T` (the same values, laid out for a scan along each phase).
    pub fn output_by_phase(&self, u: &[f64]) -> Vec<Vec<f64>> {
        let mut y: Vec<Vec<f64>> = (0..self.per_sample())
            .map(|_| Vec::with_capacity(u.len()))
            .collect();
        self.run(u, |i, v| y[i].push(v));
        y
    }

    /// The output at every grid point in time order, each handed to `emit` with its
    /// phase.
    fn run(&self, u: &[f64], mut emit: impl FnMut(usize, f64)) {
        let s = &self.sampled;
        let n = s.order();
        let at = |k: usize, j: usize| k.checked_sub(j).map_or(0.0, |i| u[i]);
        // Plain slices: this runs once per grid point of every judged seek.
        let (g0, g1) = (s.gamma0.as_slice(), s.gamma1.as_slice());
        let rows: Vec<&[f64]> = self.offsets.iter().map(|o| o.row.as_slice()).collect();
        let mut x = vec![0.0; n];
        let mut next = vec![0.0; n];
        for k in 0..u.len() {
            let (late, early) = (at(k, s.whole), at(k, s.whole + 1));
            for (i, (o, row)) in self.offsets.iter().zip(&rows).enumerate() {
                let free = dot4(row, &x);
                emit(i, free + o.early * early + o.late * late);
            }
            for (i, out) in next.iter_mut().enumerate() {
                *out = self.phi.row_dot(i, &x) + g0[i] * late + g1[i] * early;
            }
            std::mem::swap(&mut x, &mut next);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{ModalModel, ModalTerm};

    fn rigid() -> ContinuousSs {
        ModalModel::sum(vec![ModalTerm::Rigid { gain: 2.0 }])
            .state_space()
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// A rigid body and a 300 Hz mode.
    fn rigid_and_mode() -> ContinuousSs {
        ModalModel::sum(vec![
            ModalTerm::Rigid { gain: 1.0 },
            ModalTerm::resonance(300.0, 0.02),
        ])
        .state_space()
        .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_double_integrator_between_the_samples_is_the_parabola() {
        // y'' = 2u: a unit step input from t = 0 gives y = t², at every point of the grid.
        let t = 1e-3;
        let s = SampledSs::new(&rigid(), t, 0.0).unwrap_or_else(|e| panic!("{e}"));
        let y = s
            .intersample(8)
            .unwrap_or_else(|e| panic!("{e}"))
            .output(&[1.0; 5]);
        for (i, v) in y.iter().enumerate() {
            let tt = t * i as f64 / 8.0;
            assert!((v - tt * tt).abs() <= 1e-18, "{i}: {v}");
        }
    }

    #[test]
    fn the_input_delay_shifts_the_parabola_by_its_fraction() {
        // τ = 1.25 T: the step reaches the plant at 1.25 T.
        let t = 1e-3;
        let s = SampledSs::new(&rigid(), t, 1.25 * t).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((s.whole, s.lag()), (1, 2));
        let y = s
            .intersample(4)
            .unwrap_or_else(|e| panic!("{e}"))
            .output(&[1.0; 6]);
        for (i, v) in y.iter().enumerate() {
            let tt = (t * i as f64 / 4.0 - 1.25 * t).max(0.0);
            assert!((v - tt * tt).abs() <= 1e-20, "{i}: {v} against {}", tt * tt);
        }
    }

    #[test]
    fn the_output_phase_by_phase_is_the_output_at_every_grid_point() {
        let ss = ModalModel::sum(vec![
            ModalTerm::Rigid { gain: 1.0 },
            ModalTerm::resonance(300.0, 0.02),
            ModalTerm::resonance(2100.0, 0.05),
        ])
        .state_space()
        .unwrap_or_else(|e| panic!("{e}"));
        let t = 1e-4;
        let u: Vec<f64> = (0..60).map(|k| f64::from((k * 5) % 7) - 3.0).collect();
        for (tau, m) in [(0.0, 1), (0.4 * t, 3), (1.25 * t, 10)] {
            let s = SampledSs::new(&ss, t, tau).unwrap_or_else(|e| panic!("{e}"));
            let grid = s.intersample(m).unwrap_or_else(|e| panic!("{e}"));
            let (fine, phases) = (grid.output(&u), grid.output_by_phase(&u));
            assert_eq!(phases.len(), m);
            for (j, p) in phases.iter().enumerate() {
                assert_eq!(p.len(), u.len());
                for (k, v) in p.iter().enumerate() {
                    // The same arithmetic: equal to the bit.
                    assert_eq!(
                        v.to_bits(),
                        fine[k * m + j].to_bits(),
                        "M {m} phase {j} k {k}"
                    );
                }
            }
        }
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

    #[test]
    fn each_phase_response_is_the_z_transform_of_its_impulse_response() {
        // Rigid body, a mode and a fraction of a sample of delay: every P_i(z) against
        // Σ h_i(k) z⁻ᵏ of the grid's own impulse response, at points outside the unit
        // circle where the series converges (|z| = 1.6: 400 terms leave 1e-80).
        let ss = rigid_and_mode();
        let t = 1e-4;
        let s = SampledSs::new(&ss, t, 1.4 * t).unwrap_or_else(|e| panic!("{e}"));
        let m = 5;
        let grid = s.intersample(m).unwrap_or_else(|e| panic!("{e}"));
        let mut impulse = vec![0.0; 400];
        impulse[0] = 1.0;
        let h = grid.output(&impulse);
        for arg in [0.3, 1.7, 3.0] {
            let z = Complex64::from_polar(1.6, arg);
            let p = grid.responses_at(z).unwrap_or_else(|| panic!("{z}"));
            for (i, pi) in p.iter().enumerate() {
                let series: Complex64 = (0..400).map(|k| h[k * m + i] * z.powi(-(k as i32))).sum();
                let scale = series.norm().max(1e-30);
                assert!(
                    (pi - series).norm() <= 1e-12 * scale,
                    "phase {i} at {z}: {pi} {series}"
                );
            }
        }
        // Φ's eigenvalue z = 1 (the rigid body) has no value.
        assert!(grid.responses_at(Complex64::new(1.0, 0.0)).is_none());
    }

    #[test]
    fn intersample_points_out_of_range_are_refused() {
        let s = SampledSs::new(&rigid(), 1e-3, 0.0).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.intersample(0).is_err());
        assert!(s.intersample(crate::limits::MAX_INTERSAMPLE + 1).is_err());
    }
}
