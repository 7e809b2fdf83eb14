//! The model learner's estimator: an output-error fit of the recorded seeks through the
//! closed loop with the known compensator, Levenberg–Marquardt on θ, accumulated over
//! every seek so far.
//!
//! A drive records `r`, `u_ff` and the measured position `y_m = y + v`. With the noise `v`
//! fed back through `C`, `y = T(r − v) + S P u_ff`, so the output-error residual at the
//! true parameters is `y_m − ŷ(θ) = S v`: independent of the excitation `r`, `u_ff` (each
//! seek's inputs are designed before its noise is drawn). Minimizing
//!
//! ```text
//! J(θ) = Σ_seeks Σ_k (y_m(k) − ŷ(k; θ))²,   ŷ(θ) = closed loop of P(θ) and C driven by r, u_ff
//! ```
//!
//! is therefore consistent where a naive open-loop fit of `u → y_m` is biased (the noise
//! reaches `u` through `C`). The sensitivities `∂ŷ/∂θⱼ` are central differences of the
//! core's own closed-loop simulation; each step solves `(JᵀJ + μ diag JᵀJ) δ = Jᵀe`, is
//! held inside the population's bounds, and is taken only when it lowers the cost.

use nalgebra::{DMatrix, DVector};

use super::params::ParamSet;
use crate::{lti::Zpk, seek::Loop};

/// One recorded seek: what the drive applied and what it measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Reference.
    pub r: Vec<f64>,
    /// Feedforward.
    pub u_ff: Vec<f64>,
    /// Measured position (true position plus noise).
    pub y_m: Vec<f64>,
}

/// Levenberg–Marquardt iterations per update.
const ITERATIONS: usize = 40;

/// A step this small relative to the parameter ends the fit.
const STEP_TOL: f64 = 1e-13;

/// The output-error cost of `theta` over `records`; infinite when the model is invalid or
/// its loop diverges.
pub fn cost(set: &ParamSet, comp: &Zpk, records: &[Record], theta: &[f64]) -> f64 {
    residuals(set, comp, records, theta).map_or(f64::INFINITY, |e| e.norm_squared())
}

fn residuals(
    set: &ParamSet,
    comp: &Zpk,
    records: &[Record],
    theta: &[f64],
) -> Option<DVector<f64>> {
    let plant = set.plant(theta).ok()?;
    let sim = Loop::new(&plant, comp);
    let total: usize = records.iter().map(|r| r.y_m.len()).sum();
    let mut e = DVector::zeros(total);
    let mut at = 0;
    let (mut u, mut y) = (Vec::new(), Vec::new());
    for rec in records {
        let n = rec.y_m.len();
        u.resize(n, 0.0);
        y.resize(n, 0.0);
        sim.simulate(&rec.r, &rec.u_ff, &mut u, &mut y);
        for k in 0..n {
            e[at + k] = rec.y_m[k] - y[k];
        }
        at += n;
    }
    e.iter().all(|v| v.is_finite()).then_some(e)
}

/// The estimate minimizing the output-error cost over `records`, from `theta`.
pub fn fit(set: &ParamSet, comp: &Zpk, records: &[Record], theta: &[f64]) -> Vec<f64> {
    let p = theta.len();
    let mut theta = theta.to_vec();
    let Some(mut e) = residuals(set, comp, records, &theta) else {
        return theta;
    };
    let mut c = e.norm_squared();
    let mut mu = 1e-3;
    for _ in 0..ITERATIONS {
        if c == 0.0 {
            break;
        }
        // Central-difference sensitivities, one column per parameter.
        let mut jac = DMatrix::zeros(e.len(), p);
        let mut ok = true;
        for j in 0..p {
            let span = (set.params[j].hi - set.params[j].lo).abs();
            let h = 1e-6 * theta[j].abs().max(1e-3 * span).max(1e-12);
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[j] += h;
            down[j] -= h;
            match (
                residuals(set, comp, records, &up),
                residuals(set, comp, records, &down),
            ) {
                // The Jacobian of the residual e = y_m − ŷ.
                (Some(eu), Some(ed)) => jac.set_column(j, &((&eu - &ed) / (2.0 * h))),
                _ => ok = false,
            }
        }
        if !ok {
            break;
        }
        let jtj = jac.transpose() * &jac;
        let jte = jac.transpose() * &e;
        let mut accepted = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for i in 0..p {
                a[(i, i)] += mu * jtj[(i, i)].max(1e-300);
            }
            let Some(delta) = a.lu().solve(&(-&jte)) else {
                mu *= 10.0;
                continue;
            };
            let mut cand: Vec<f64> = theta.iter().zip(delta.iter()).map(|(t, d)| t + d).collect();
            set.clamp(&mut cand);
            if let Some(en) = residuals(set, comp, records, &cand) {
                let cn = en.norm_squared();
                if cn < c {
                    let small = cand
                        .iter()
                        .zip(&theta)
                        .all(|(a, b)| (a - b).abs() <= STEP_TOL * b.abs().max(1.0));
                    theta = cand;
                    e = en;
                    c = cn;
                    mu = (mu / 3.0).max(1e-12);
                    accepted = true;
                    if small {
                        return theta;
                    }
                    break;
                }
            }
            mu *= 4.0;
        }
        if !accepted {
            break;
        }
    }
    theta
}
