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

/// A Gauss–Newton step predicted to lower the cost by less than this fraction of it ends
/// the fit ([`converged`]).
const COST_TOL: f64 = 1e-12;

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
    let (mut u, mut y, mut u_b, mut y_b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // Two records at a time: the loop is latency bound, so a pair costs little more than
    // one (each record's arithmetic is the same as alone).
    for pair in records.chunks(2) {
        let [a, rest @ ..] = pair else { break };
        let n = a.y_m.len();
        u.resize(n, 0.0);
        y.resize(n, 0.0);
        match rest.first() {
            Some(b) if b.y_m.len() == n => {
                u_b.resize(n, 0.0);
                y_b.resize(n, 0.0);
                sim.simulate_pair(
                    (&a.r, &a.u_ff),
                    (&b.r, &b.u_ff),
                    &mut u,
                    &mut u_b,
                    &mut y,
                    &mut y_b,
                );
                at = store(&mut e, at, &a.y_m, &y);
                at = store(&mut e, at, &b.y_m, &y_b);
            }
            other => {
                sim.simulate(&a.r, &a.u_ff, &mut u, &mut y);
                at = store(&mut e, at, &a.y_m, &y);
                if let Some(b) = other {
                    let m = b.y_m.len();
                    u.resize(m, 0.0);
                    y.resize(m, 0.0);
                    sim.simulate(&b.r, &b.u_ff, &mut u, &mut y);
                    at = store(&mut e, at, &b.y_m, &y);
                }
            }
        }
    }
    e.iter().all(|v| v.is_finite()).then_some(e)
}

/// Write the residual `y_m − ŷ` of one record into `e` from `at`; the next free index.
fn store(e: &mut DVector<f64>, at: usize, y_m: &[f64], y_hat: &[f64]) -> usize {
    for (k, (m, h)) in y_m.iter().zip(y_hat).enumerate() {
        e[at + k] = m - h;
    }
    at + y_m.len()
}

/// True when the Gauss–Newton step from here cannot lower the cost by more than
/// [`COST_TOL`] of it: the fit is at its minimum to the rounding of the cost (further
/// steps would only move θ within the noise of the finite-difference Jacobian, each at
/// the price of a Jacobian and a failed line of damped steps).
fn converged(jtj: &DMatrix<f64>, jte: &DVector<f64>, c: f64) -> bool {
    // Predicted decrease of the linearized cost along δ = −(JᵀJ)⁻¹Jᵀe: −δᵀJᵀe.
    jtj.clone()
        .lu()
        .solve(jte)
        .is_some_and(|d| d.dot(jte) <= COST_TOL * c)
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
        if converged(&jtj, &jte, c) {
            break;
        }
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
