//! `fsc-robust`: one input for many plants, the nominal brought exactly to rest, the
//! members' residual vibration minimized, within an actuator limit when there is one.

use nalgebra::{Cholesky, DMatrix, DVector};

use super::{RestToRest, min_norm};
use crate::error::{Error, Result};

/// The members `fsc-robust` weighs: each one's response to a unit input at step 0, on
/// the judge's grid (`per_sample` points per sample), and the output it should rest at.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// `h[i]`: the output at grid point `i` for `u = δ[k]`.
    pub impulse: Vec<f64>,
    /// The output at rest (the move distance).
    pub target: f64,
}

/// What `fsc-robust` weighs besides the nominal's rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustWeights {
    /// Grid points per sample of the members' responses.
    pub per_sample: usize,
    /// The window after `N` over which the residual counts, in samples.
    pub window: usize,
    /// The input-norm weight ρ, relative to the members' summed impulse-response
    /// energy (a scale-free regularization).
    pub input_weight: f64,
    /// The largest `|u|` allowed (the bench's actuator limit), if any.
    pub limit: Option<f64>,
}

impl Default for RobustWeights {
    fn default() -> Self {
        Self {
            per_sample: 1,
            window: 264,
            input_weight: 1e-9,
            limit: None,
        }
    }
}

/// `fsc-robust`: the input of `n` steps that brings `nominal` exactly to rest and
/// minimizes the members' summed squared residual `Σᵢ ‖yᵢ − Dᵢ‖²` over the window from
/// `N` to `N + window`, plus `ρ‖u‖²`.
pub fn robust(
    nominal: &RestToRest,
    members: &[Member],
    n: usize,
    weights: &RobustWeights,
) -> Result<Vec<f64>> {
    let (w, b) = nominal.equilibrated(n)?;
    let up = min_norm(&w, &b)?;
    RestToRest::check(&w, &b, &up)?;
    // An orthonormal basis of W's null space: the right singular vectors past its rank,
    // from the SVD of W padded square.
    let mut padded = DMatrix::zeros(n, n);
    padded.view_mut((0, 0), (w.nrows(), n)).copy_from(&w);
    let svd = padded.svd(false, true);
    let vt = svd.v_t.ok_or_else(|| Error::Invalid {
        what: "fsc-robust".into(),
        why: "the null space of the rest constraint could not be formed".into(),
    })?;
    let smax = svd.singular_values.max();
    let null: Vec<usize> = (0..n)
        .filter(|&i| svd.singular_values[i] <= 1e-12 * smax)
        .collect();
    if null.is_empty() {
        return Ok(up.iter().copied().collect());
    }
    let z = DMatrix::from_fn(n, null.len(), |r, c| vt[(null[c], r)]);
    // The residual's normal equations: G = Σᵢ AᵢᵀAᵢ, g = Σᵢ Aᵢᵀcᵢ over the window
    // (row i of Aᵢ is the member's output at grid point i per unit input at each step);
    // in z: ZᵀGZ z = Zᵀ(g − G up).
    let m = weights.per_sample.max(1);
    let (start, end) = (n * m, (n + weights.window) * m);
    let mut gram = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    let mut row = DVector::zeros(n);
    let mut energy = 0.0;
    for mem in members {
        energy += mem.impulse.iter().map(|h| h * h).sum::<f64>();
        for i in start..end {
            for k in 0..n {
                row[k] = mem.impulse.get(i - k * m).copied().unwrap_or(0.0);
            }
            gram.ger(1.0, &row, &row, 1.0);
            g.axpy(mem.target, &row, 1.0);
        }
    }
    let zt = z.transpose();
    let mut normal = &zt * &gram * &z;
    let rhs = &zt * (&g - &gram * &up);
    // ρ relative to the members' impulse energy: scale-free, and never zero (a member
    // equal to the nominal leaves no residual to weigh, and ρ then keeps u = up).
    let rho = weights.input_weight * energy.max(f64::MIN_POSITIVE);
    for i in 0..null.len() {
        normal[(i, i)] += rho;
    }
    let normal_kept = normal.clone();
    let zc = Cholesky::new(normal)
        .ok_or_else(|| Error::Invalid {
            what: "fsc-robust".into(),
            why: "its normal equations are not positive definite (raise the input weight)".into(),
        })?
        .solve(&rhs);
    let mut u = &up + &z * zc;
    if let Some(limit) = weights.limit
        && u.amax() > limit
    {
        u = within_limit(&normal_kept, &rhs, &z, &up, limit)?;
    }
    RestToRest::check(&w, &b, &u)?;
    Ok(u.iter().copied().collect())
}

/// `min ½ζᵀHζ − hᵀζ` subject to `|up + Zζ| ≤ limit` elementwise (the robust problem in
/// the rest constraint's null space, `u = up + Zζ`): the operator-splitting iteration of
/// OSQP (Stellato et al. 2020) finds which bounds are held, then the problem with those
/// bounds held at the limit is solved exactly (OSQP's "polish") and checked against the
/// bounds; the iteration's own answer stands where the polish does not hold.
fn within_limit(
    h: &DMatrix<f64>,
    rhs_h: &DVector<f64>,
    z: &DMatrix<f64>,
    up: &DVector<f64>,
    limit: f64,
) -> Result<DVector<f64>> {
    let (n, dz) = z.shape();
    let infeasible = || Error::Invalid {
        what: "fsc-robust".into(),
        why: format!(
            "{n} steps cannot bring the nominal to rest with |u| within the actuator limit \
             {limit}: try more steps"
        ),
    };
    // H scaled to unit mean diagonal, the bounds to ±1: c = (up + Zζ)/limit.
    let scale = (h.trace() / dz as f64).max(f64::MIN_POSITIVE);
    let hs = h / scale;
    let gs = rhs_h / scale;
    let a = z / limit;
    let offset = up / limit;
    let (sigma, rho) = (1e-6, 0.1);
    let m = &hs + DMatrix::identity(dz, dz) * sigma + a.transpose() * &a * rho;
    let chol = Cholesky::new(m).ok_or_else(infeasible)?;
    let mut x = DVector::zeros(dz);
    let mut c = offset.map(|v| v.clamp(-1.0, 1.0));
    let mut y = DVector::zeros(n);
    for _ in 0..50_000 {
        // min ½xᵀHx − gᵀx + (σ/2)‖x − xₖ‖² + (ρ/2)‖Ax + o − c + y/ρ‖².
        let target = &c - &offset - &y / rho;
        let rhs = &x * sigma + &gs + a.transpose() * target * rho;
        x = chol.solve(&rhs);
        let ax = &a * &x + &offset;
        let cn = (&ax + &y / rho).map(|v| v.clamp(-1.0, 1.0));
        y += (&ax - &cn) * rho;
        let primal = (&ax - &cn).amax();
        let dual = (&hs * &x - &gs + a.transpose() * &y).amax();
        let moved = (&cn - &c).amax();
        c = cn;
        if primal < 1e-10 && dual < 1e-10 * (1.0 + gs.amax()) && moved < 1e-12 {
            break;
        }
    }
    // Polish: the bounds the iteration holds, held exactly.
    let ymax = y.amax();
    let held: Vec<(usize, f64)> = (0..n)
        .filter(|&k| c[k].abs() >= 1.0 - 1e-9 && y[k].abs() > 1e-8 * ymax)
        .map(|k| (k, c[k].signum()))
        .collect();
    let dim = dz + held.len();
    let mut kkt = DMatrix::zeros(dim, dim);
    kkt.view_mut((0, 0), (dz, dz)).copy_from(&hs);
    let mut rhs = DVector::zeros(dim);
    rhs.rows_mut(0, dz).copy_from(&gs);
    for (j, &(k, sign)) in held.iter().enumerate() {
        for i in 0..dz {
            kkt[(dz + j, i)] = a[(k, i)];
            kkt[(i, dz + j)] = a[(k, i)];
        }
        rhs[dz + j] = sign - offset[k];
    }
    let inside = |x: &DVector<f64>| {
        let u = &a * x + &offset;
        u.iter().all(|v| v.is_finite() && v.abs() <= 1.0 + 1e-9)
    };
    let polished = kkt
        .lu()
        .solve(&rhs)
        .map(|s| s.rows(0, dz).into_owned())
        .filter(|x| inside(x));
    let x = match polished {
        Some(p) => p,
        None if inside(&x) => x,
        None => return Err(infeasible()),
    };
    Ok((up + z * x).map(|v| v.clamp(-limit, limit)))
}

#[cfg(test)]
mod tests {
    use super::super::{minimum_norm, tests::sampled};
    use super::*;
    use crate::lti::ModalTerm;

    #[test]
    fn fsc_robust_on_its_own_nominal_alone_is_fsc() {
        // One member equal to the nominal: its residual after N is zero for any input that
        // reaches rest, so the robust input is the minimum-norm one.
        let s = sampled(
            vec![
                ModalTerm::Rigid { gain: 1.0 },
                ModalTerm::resonance(900.0, 0.02),
            ],
            8000.0,
            0.0,
        );
        let m = RestToRest::new(&s, 2.0).unwrap_or_else(|e| panic!("{e}"));
        let n = 12;
        let impulse = s
            .intersample(3)
            .unwrap_or_else(|e| panic!("{e}"))
            .output(&[[1.0].as_slice(), &vec![0.0; n + 49]].concat());
        let members = [Member {
            impulse,
            target: 2.0,
        }];
        let weights = RobustWeights {
            per_sample: 3,
            window: 50,
            input_weight: 1e-9,
            limit: None,
        };
        let r = robust(&m, &members, n, &weights).unwrap_or_else(|e| panic!("{e}"));
        let f = minimum_norm(&m, n).unwrap_or_else(|e| panic!("{e}"));
        let scale = f.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        for (a, b) in r.iter().zip(&f) {
            assert!((a - b).abs() <= 1e-6 * scale, "{r:?}\n{f:?}");
        }
    }

    #[test]
    fn fsc_robust_keeps_within_the_actuator_limit_or_names_it() {
        // x'' = u from rest to 10 at |u| ≤ 0.3: bang-bang needs 2√(10/0.3) = 11.5 s, so
        // 12 steps can (where the minimum-norm input goes past it) and 8 cannot.
        let s = sampled(vec![ModalTerm::Rigid { gain: 1.0 }], 1.0, 0.0);
        let m = RestToRest::new(&s, 10.0).unwrap_or_else(|e| panic!("{e}"));
        let weights = |n: usize| {
            let impulse = s
                .intersample(1)
                .unwrap_or_else(|e| panic!("{e}"))
                .output(&[[1.0].as_slice(), &vec![0.0; n + 20]].concat());
            (
                vec![Member {
                    impulse,
                    target: 10.0,
                }],
                RobustWeights {
                    per_sample: 1,
                    window: 20,
                    input_weight: 1e-9,
                    limit: Some(0.3),
                },
            )
        };
        let free = minimum_norm(&m, 12).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            free.iter().any(|u| u.abs() > 0.31),
            "the limit binds: {free:?}"
        );
        let (members, w) = weights(12);
        let u = robust(&m, &members, 12, &w).unwrap_or_else(|e| panic!("{e}"));
        assert!(u.iter().all(|x| x.abs() <= 0.3), "{u:?}");
        assert!(m.residual(&u) < 1e-10, "{}", m.residual(&u));
        let (members, w) = weights(8);
        let err = robust(&m, &members, 8, &w)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(err.contains("actuator limit 0.3"), "{err}");
    }
}
