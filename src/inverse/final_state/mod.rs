//! Final-state control (FSC): feedforward inputs that bring a sampled model from rest to
//! rest at the move distance in `N` steps, the NSS benchmark's own design method.
//!
//! With the delay line in the state (`ξ[k+1] = F ξ[k] + G u[k]`, see
//! [`crate::lti::SampledSs::augmented`]), the state after `N` steps from rest is
//!
//! ```text
//! ξ[N] = Σₖ F^{N−1−k} G u[k] = W u,       W = [F^{N−1}G … FG G]
//! ```
//!
//! and rest at `D` is the equilibrium `ξ_f = F ξ_f + G u_ss` with output `D` (`u_ss = 0`
//! for a plant with a rigid body; the delayed inputs at rest are then zero too). Three
//! inputs meet (or weigh) `W u = ξ_f`:
//!
//! - [`minimum_norm`] (`fsc`): `min ‖u‖²` subject to `W u = ξ_f`.
//! - [`shaped`] (`fsc-shaped`): `min uᵀQu` subject to `W u = ξ_f`, `Q = I + g·Σᵣ Bᵣ`,
//!   where `uᵀBᵣu = (1/π)∫_{ωᵣ(1−w)}^{ωᵣ(1+w)} |U(e^{jω})|² dω` is the input's energy
//!   within `±w` of resonance `r` (by Parseval `uᵀu` is the same integral over the whole
//!   circle over 2π): the energy near each resonance counts `1 + g` times.
//! - [`robust`] (`fsc-robust`): `min Σᵢ ‖yᵢ − D‖² + ρ‖u‖²` over the members' outputs on
//!   a window after `N` (between the samples when the judge is), subject to the nominal
//!   model's `W u = ξ_f`: the nominal comes to rest exactly, the members' residual
//!   vibration is as small as one input can make it.
//!
//! Rows of `W` are equilibrated before the solve (a position row and a resonance row
//! differ by orders of magnitude), and the constraint is checked after it: an `N` that
//! cannot reach rest is refused with the shortest one named.

mod robust;

pub use robust::{Member, RobustWeights, robust};

use nalgebra::{Cholesky, DMatrix, DVector};

use crate::error::{Error, Result};
use crate::lti::{Augmented, SampledSs};

/// A final-state-control method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FscMethod {
    /// `fsc`: minimum input norm.
    Fsc,
    /// `fsc-shaped`: input energy near the resonances weighted.
    Shaped,
    /// `fsc-robust`: the members' residual vibration minimized.
    Robust,
}

impl FscMethod {
    /// All three, in table order.
    pub const ALL: [FscMethod; 3] = [FscMethod::Fsc, FscMethod::Shaped, FscMethod::Robust];

    /// Command-line and table spelling.
    pub fn key(self) -> &'static str {
        match self {
            FscMethod::Fsc => "fsc",
            FscMethod::Shaped => "fsc-shaped",
            FscMethod::Robust => "fsc-robust",
        }
    }
}

/// A sampled model and the rest state at the move distance.
#[derive(Debug, Clone, PartialEq)]
pub struct RestToRest {
    aug: Augmented,
    /// Where the realization has more states than a minimal one (a model given in
    /// discrete time), the first rows of its observability matrix `[H; HF; …]`, as many
    /// as the minimal order: rest is `O ξ[N] = O ξ_f`, the output at `D` from `N` on,
    /// without holding the states that cancel. `None`: every state.
    observed: Option<DMatrix<f64>>,
    /// `ξ_f` (`O ξ_f` with `observed`).
    target: DVector<f64>,
    /// The input that holds the model at rest at `D` (0 with a rigid body).
    pub hold: f64,
}

/// How far a solved input may miss the rest state, relative to each (equilibrated) row.
const REST_TOL: f64 = 1e-8;

impl RestToRest {
    /// Rest to rest at `distance` for the sampled model `s`.
    ///
    /// Errors: a model with no equilibrium at `distance` (a zero at z = 1, or two
    /// integrators in parallel).
    pub fn new(s: &SampledSs, distance: f64) -> Result<Self> {
        let aug = s.augmented();
        let dim = aug.f.nrows();
        // [I − F, −G; H, J] [ξ; u_ss] = [0; D].
        let mut m = DMatrix::zeros(dim + 1, dim + 1);
        m.view_mut((0, 0), (dim, dim))
            .copy_from(&(DMatrix::identity(dim, dim) - &aug.f));
        m.view_mut((0, dim), (dim, 1)).copy_from(&(-&aug.g));
        m.view_mut((dim, 0), (1, dim)).copy_from(&aug.h);
        m[(dim, dim)] = aug.j;
        let mut rhs = DVector::zeros(dim + 1);
        rhs[dim] = distance;
        // Equilibrated (rows, then columns, to unit norm): a position and a mode's state
        // differ by orders of magnitude, and the rest state's zeros must come out as
        // zeros, not as rounding of the largest entry.
        let mut rhs_scale = DVector::zeros(dim + 1);
        for i in 0..=dim {
            let norm = m.row(i).norm();
            let k = if norm > 0.0 && norm.is_finite() {
                1.0 / norm
            } else {
                1.0
            };
            m.row_mut(i).scale_mut(k);
            rhs_scale[i] = k;
        }
        let mut col_scale = DVector::zeros(dim + 1);
        for j in 0..=dim {
            let norm = m.column(j).norm();
            let k = if norm > 0.0 && norm.is_finite() {
                1.0 / norm
            } else {
                1.0
            };
            m.column_mut(j).scale_mut(k);
            col_scale[j] = k;
        }
        rhs.component_mul_assign(&rhs_scale);
        let svd = m.svd(true, true);
        let smax = svd.singular_values.max();
        let smin = svd.singular_values.min();
        if smin.is_nan() || smin <= 1e-12 * smax {
            return Err(Error::Invalid {
                what: "final-state control".into(),
                why: "the model has no rest state at the move distance (a zero at z = 1, \
                      or more than one integrator in parallel): nothing to steer to"
                    .into(),
            });
        }
        let sol = svd.solve(&rhs, 0.0).map_err(|e| Error::Invalid {
            what: "final-state control".into(),
            why: format!("the rest state could not be solved: {e}"),
        })?;
        // A hold input at rounding level is none (a plant with a rigid body rests with
        // u = 0; the solve leaves 1e-26 there): judged in the equilibrated unknowns.
        let mut sol = sol;
        if sol[dim].abs() <= 1e-12 * sol.amax() {
            sol[dim] = 0.0;
        }
        let sol = sol.component_mul(&col_scale);
        let rest = sol.rows(0, dim).into_owned();
        let minimal = s.minimal_order();
        let observed = (minimal < dim).then(|| {
            let mut o = DMatrix::zeros(minimal, dim);
            let mut row = aug.h.clone();
            for j in 0..minimal {
                o.set_row(j, &row);
                row = &row * &aug.f;
            }
            o
        });
        Ok(Self {
            target: match &observed {
                Some(o) => o * rest,
                None => rest,
            },
            observed,
            hold: sol[dim],
            aug,
        })
    }

    /// The shortest `N` that can reach rest: the model's order plus its delayed inputs
    /// (a minimal realization's, for a model given in discrete time).
    pub fn shortest(&self) -> usize {
        self.observed
            .as_ref()
            .map_or_else(|| self.aug.f.nrows(), DMatrix::nrows)
    }

    /// `W` for `n` steps: column `k` is `F^{n−1−k} G` (times `O`, where rest is observed).
    fn reach(&self, n: usize) -> DMatrix<f64> {
        let dim = self.aug.f.nrows();
        let mut w = DMatrix::zeros(dim, n);
        let mut col = self.aug.g.clone();
        for k in (0..n).rev() {
            w.set_column(k, &col);
            col = &self.aug.f * col;
        }
        match &self.observed {
            Some(o) => o * w,
            None => w,
        }
    }

    /// `W` and `ξ_f` with every row scaled to unit norm, checked for `n`.
    fn equilibrated(&self, n: usize) -> Result<(DMatrix<f64>, DVector<f64>)> {
        if n < self.shortest() {
            return Err(too_short(n, self.shortest()));
        }
        let mut w = self.reach(n);
        let mut b = self.target.clone();
        for i in 0..w.nrows() {
            let norm = w.row(i).norm();
            if norm > 0.0 && norm.is_finite() {
                w.row_mut(i).scale_mut(1.0 / norm);
                b[i] /= norm;
            }
        }
        Ok((w, b))
    }

    /// The input `u` extended by the hold input to `len` samples.
    pub fn held(&self, u: &[f64], len: usize) -> Vec<f64> {
        let mut out = u.to_vec();
        out.resize(len.max(u.len()), self.hold);
        out
    }

    /// How far the state `u` leaves after its `u.len()` steps is from the rest state:
    /// the largest miss of a state, relative to what the input could put into that
    /// state (`|(Wu − ξ_f)ᵢ| / (‖Wᵢ‖·‖u‖)`); 0 to rounding for an input that reaches
    /// rest.
    pub fn residual(&self, u: &[f64]) -> f64 {
        let w = self.reach(u.len());
        let u = DVector::from_column_slice(u);
        let miss = &w * &u - &self.target;
        let scale = u.norm().max(f64::MIN_POSITIVE);
        (0..w.nrows())
            .map(|i| miss[i].abs() / (w.row(i).norm() * scale).max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max)
    }

    /// Refuse a solution that does not meet `W u = ξ_f` on the equilibrated rows.
    fn check(w: &DMatrix<f64>, b: &DVector<f64>, u: &DVector<f64>) -> Result<()> {
        let miss = (w * u - b).amax();
        if miss.is_finite() && miss <= REST_TOL * b.amax().max(1.0) {
            Ok(())
        } else {
            Err(Error::Invalid {
                what: "final-state control".into(),
                why: format!(
                    "{} steps cannot bring the model to rest (a mode the input does not \
                     reach, or steps too few for the model's conditioning): try more steps",
                    u.len()
                ),
            })
        }
    }
}

fn too_short(n: usize, shortest: usize) -> Error {
    Error::Invalid {
        what: "the final-state steps N".into(),
        why: format!(
            "N = {n} is too short to bring the model to rest: it has {shortest} states \
             (its order plus its delayed inputs), so the shortest N is {shortest}"
        ),
    }
}

/// The minimum-norm solution of `W u = b` (`W` wide, full row rank).
fn min_norm(w: &DMatrix<f64>, b: &DVector<f64>) -> Result<DVector<f64>> {
    w.clone()
        .svd(true, true)
        .solve(b, 1e-14)
        .map_err(|e| Error::Invalid {
            what: "final-state control".into(),
            why: format!("the least-squares solve failed: {e}"),
        })
}

/// `fsc`: the minimum-norm input that brings `model` from rest to rest in `n` steps.
pub fn minimum_norm(model: &RestToRest, n: usize) -> Result<Vec<f64>> {
    let (w, b) = model.equilibrated(n)?;
    let u = min_norm(&w, &b)?;
    RestToRest::check(&w, &b, &u)?;
    Ok(u.iter().copied().collect())
}

/// The frequency weighting of `fsc-shaped`.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaping {
    /// Resonances to keep the input away from, Hz.
    pub hz: Vec<f64>,
    /// Half-width of each band, relative to its frequency (0.1 = ±10 %).
    pub width: f64,
    /// Extra weight `g` of the energy inside the bands.
    pub weight: f64,
}

impl Shaping {
    /// The default weighting: ±10 % around each resonance (the NSS variants move modes
    /// −5 … +2.5 %), its energy counted 10⁴ times (40 dB).
    pub fn around(hz: Vec<f64>) -> Self {
        Self {
            hz,
            width: 0.1,
            weight: 1e4,
        }
    }

    /// `Q = I + g Σᵣ Bᵣ` for `n` steps at sample rate `fs`.
    fn weight_matrix(&self, n: usize, fs: f64) -> DMatrix<f64> {
        let mut q = DMatrix::identity(n, n);
        for &hz in &self.hz {
            let w = std::f64::consts::TAU * hz / fs;
            let (lo, hi) = (w * (1.0 - self.width), w * (1.0 + self.width));
            for k in 0..n {
                for l in 0..n {
                    let tau = k as f64 - l as f64;
                    // (1/π) ∫_lo^hi cos(ωτ) dω.
                    let b = if tau == 0.0 {
                        (hi - lo) / std::f64::consts::PI
                    } else {
                        ((hi * tau).sin() - (lo * tau).sin()) / (std::f64::consts::PI * tau)
                    };
                    q[(k, l)] += self.weight * b;
                }
            }
        }
        q
    }
}

/// `fsc-shaped`: rest to rest in `n` steps with the input's energy near the resonances
/// weighted by `shaping`, at sample rate `fs`.
pub fn shaped(model: &RestToRest, n: usize, shaping: &Shaping, fs: f64) -> Result<Vec<f64>> {
    let (w, b) = model.equilibrated(n)?;
    let q = shaping.weight_matrix(n, fs);
    // Q = L Lᵀ; u = L⁻ᵀ v turns uᵀQu into ‖v‖².
    let l = Cholesky::new(q)
        .ok_or_else(|| Error::Invalid {
            what: "the fsc-shaped weighting".into(),
            why: "its weight matrix is not positive definite (a negative weight?)".into(),
        })?
        .l();
    let lt = l.transpose();
    // W u = W L⁻ᵀ v, and W L⁻ᵀ = (L⁻¹ Wᵀ)ᵀ.
    let singular = || Error::Invalid {
        what: "the fsc-shaped weighting".into(),
        why: "its weight matrix is singular".into(),
    };
    let wl = l
        .solve_lower_triangular(&w.transpose())
        .map(|x| x.transpose())
        .ok_or_else(singular)?;
    let v = min_norm(&wl, &b)?;
    let u = lt.solve_upper_triangular(&v).ok_or_else(singular)?;
    RestToRest::check(&w, &b, &u)?;
    Ok(u.iter().copied().collect())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::lti::{ModalModel, ModalTerm};

    pub(super) fn sampled(terms: Vec<ModalTerm>, fs: f64, delay: f64) -> SampledSs {
        let ss = ModalModel::sum(terms)
            .state_space()
            .unwrap_or_else(|e| panic!("{e}"));
        SampledSs::new(&ss, 1.0 / fs, delay).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn fsc_on_a_rigid_body_arrives_at_rest_with_the_closed_form_input() {
        // min ‖u‖² with position D and velocity 0 after N steps of a double integrator:
        // u is a straight line, antisymmetric about the middle.
        let s = sampled(vec![ModalTerm::Rigid { gain: 1.0 }], 1.0, 0.0);
        let m = RestToRest::new(&s, 10.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.shortest(), 2);
        let u = minimum_norm(&m, 8).unwrap_or_else(|e| panic!("{e}"));
        let (mut x, mut v) = (0.0, 0.0);
        for &uk in &u {
            x += v + uk / 2.0;
            v += uk;
        }
        assert!((x - 10.0).abs() < 1e-12 && v.abs() < 1e-12, "{x} {v}");
        for k in 0..8 {
            assert!((u[k] + u[7 - k]).abs() < 1e-12, "{u:?}");
        }
        let d: Vec<f64> = u.windows(2).map(|p| p[1] - p[0]).collect();
        assert!(d.iter().all(|x| (x - d[0]).abs() < 1e-12), "{d:?}");
    }

    #[test]
    fn fsc_leaves_a_resonant_model_at_rest_to_rounding() {
        let s = sampled(
            vec![
                ModalTerm::Rigid { gain: 1e4 },
                ModalTerm::Mode {
                    hz: 700.0,
                    zeta: 0.01,
                    gain: -0.5e-3,
                },
            ],
            5000.0,
            0.3e-4,
        );
        let m = RestToRest::new(&s, 1.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.shortest(), 5);
        for n in [5, 9, 20] {
            let u = minimum_norm(&m, n).unwrap_or_else(|e| panic!("{e}"));
            // Rounding of the solve is the (equilibrated) W's condition number times ε:
            // about 1e8 at the shortest N, where W is square.
            let (w, _) = m.equilibrated(n).unwrap_or_else(|e| panic!("{e}"));
            let sv = w.singular_values();
            let rounding = 64.0 * f64::EPSILON * sv.max() / sv.min();
            assert!(
                m.residual(&u) < rounding.max(1e-12),
                "N = {n}: {}",
                m.residual(&u)
            );
            let q = shaped(&m, n, &Shaping::around(vec![700.0]), 5000.0)
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(m.residual(&q) < rounding.max(1e-12), "shaped, N = {n}");
        }
        let err = minimum_norm(&m, 4).map(|_| ()).unwrap_err().to_string();
        assert!(err.contains("shortest N is 5"), "{err}");
    }
}
