//! The continuous output of a sampled model *between* the samples, on a grid of `M`
//! points per sample (what a head-position judge on the continuous output sees).
//!
//! At `t = kT + δ`, `0 ≤ δ < T`, the output follows from the state at the sample by the
//! partial-interval exponentials (never by stepping a finer grid, so nothing accumulates
//! between samples), with the held input `u[k−m−1]` for the first `fT` of the period and
//! `u[k−m]` for the rest ([`super::sampled`]):
//!
//! ```text
//! δ ≤ fT:  y = C e^{Aδ} x[k] + (C Γ(δ) + D) u[k−m−1]
//! δ > fT:  y = C e^{Aδ} x[k] + C e^{A(δ−fT)} Γ(fT) u[k−m−1] + (C Γ(δ−fT) + D) u[k−m]
//! ```
//!
//! with `Γ(τ) = ∫₀^τ e^{Aσ} dσ B`. Every exponential is the double-double Van Loan one
//! the ZOH discretization uses, rounded to doubles once. A model given in discrete time
//! has its samples alone.

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{
    sampled::{SampledSs, check_points, dd_vec},
    zoh::van_loan,
};
use crate::error::{Error, Result};

impl Intersample {
    /// The output of `s` between the samples, `per_sample` points per period
    /// (`δ = iT/M`); of a model given in discrete time, its samples alone
    /// (`per_sample` 1).
    pub(super) fn of(s: &SampledSs, per_sample: usize) -> Result<Intersample> {
        check_points(per_sample)?;
        let n = s.order();
        let Some((a, b)) = s.continuous() else {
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
                phi: SparseRows::of(&s.phi),
                blocks: diagonal_blocks(&s.phi),
                sampled: s.clone(),
                offsets: vec![Offset {
                    row: s.c.clone(),
                    early: 0.0,
                    late: s.d,
                }],
            });
        };
        let ft = s.fraction * s.t;
        let (_, g_f) = van_loan(a, b, ft)?;
        let g_f = dd_vec(&g_f);
        let mut offsets = Vec::with_capacity(per_sample);
        for i in 0..per_sample {
            let delta = s.t * i as f64 / per_sample as f64;
            let (e, g) = van_loan(a, b, delta)?;
            let row = &s.c * e.to_f64();
            let g = dd_vec(&g);
            let (early, late) = if s.fraction == 0.0 {
                (0.0, (&s.c * g)[0] + s.d)
            } else if delta <= ft {
                ((&s.c * g)[0] + s.d, 0.0)
            } else {
                let (e2, g2) = van_loan(a, b, delta - ft)?;
                let early = (&s.c * (e2.to_f64() * &g_f))[0];
                (early, (&s.c * dd_vec(&g2))[0] + s.d)
            };
            offsets.push(Offset {
                row: RowDVector::from_iterator(n, row.iter().copied()),
                early,
                late,
            });
        }
        Ok(Intersample {
            phi: SparseRows::of(&s.phi),
            blocks: diagonal_blocks(&s.phi),
            sampled: s.clone(),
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
    use num_complex::Complex64;

    use crate::lti::{ModalModel, ModalTerm};

    use super::super::sampled::{
        SampledSs,
        tests::{rigid, rigid_and_mode},
    };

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
