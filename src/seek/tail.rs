//! A bound on what happens after a capped horizon, so that a settle time is never
//! confirmed by a simulation that stopped too early.
//!
//! Past the end of the move every signal from `yd` to `y` is linear and at rest but for
//! its decaying modes, so the error after sample `N` is
//! `e(k) = Σᵢ Δyd(i) · (S(k − i) − 1)`, with `S` the step response of `G = y/yd`. For
//! `m` past the delays, `S(m) − G(1) = (1/2πi) ∮ G(z) zᵐ/(z − 1) dz` over small circles
//! around the poles of `G` (grouped where they cluster), so
//!
//! ```text
//! |S(m) − 1| ≤ |G(1) − 1| + Σ_c r_c · max_{|z − p_c| = r_c} |G(z)/(z − 1)| · (|p_c| + r_c)^m
//! ```
//!
//! with each radius `r_c` just above the cluster's spread (1e-7 relative at least) and
//! below its distance to other poles and to the unit circle, so every term decays at
//! almost its pole's own rate. The bound is the residues × ρᵐ of the undecayed modes,
//! made safe against clustered poles (whose residues alone can be huge and cancel). A
//! settle index is confirmed when `Σ|Δyd| · bound(N − L)` lies inside the band.

use num_complex::Complex64;

/// Points on each circle.
const CIRCLE_POINTS: usize = 64;
/// Poles closer than this (relative) are one cluster.
const CLUSTER_TOL: f64 = 1e-6;

/// One cluster's circle of the contour integral.
#[derive(Debug, Clone, PartialEq)]
struct Circle {
    center: Complex64,
    radius: f64,
    rho: f64,
    /// `G(z)/(z − 1)` at [`CIRCLE_POINTS`] points of the circle.
    values: Vec<Complex64>,
}

/// Most points on a circle for the modal-sum bound: a move of `L` samples makes its
/// polynomial vary by about `L·r/|z|` around a circle of radius `r`, which the points
/// must resolve.
const MAX_INPUT_POINTS: usize = 4096;

/// `|S(m) − 1| ≤ offset + Σ aᵢ ρᵢᵐ` for every `m` past the delays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TailBound {
    /// `|G(1) − 1|`.
    offset: f64,
    /// `(aᵢ, ρᵢ)`, `ρᵢ < 1`.
    terms: Vec<(f64, f64)>,
    /// Each cluster's circle: its centre, radius and rate `ρ = |p| + r`, and
    /// `G(z)/(z − 1)` at points on it, for the bound through the input's own modal sums.
    circles: Vec<Circle>,
    /// True when some pole is on or outside the unit circle: nothing can be confirmed.
    unbounded: bool,
}

impl TailBound {
    /// The bound for `G` (evaluated anywhere off its poles by `g`) with poles `poles`.
    pub fn new(g: impl Fn(Complex64) -> Complex64, poles: &[Complex64]) -> Self {
        // G(1), the final value; at z = 1 an integrator makes the formula 0·∞, so just
        // off it (G is analytic there when the loop is stable).
        let dc = [1.0, 1.0 + 1e-9]
            .into_iter()
            .map(|x| g(Complex64::new(x, 0.0)))
            .find(|v| v.re.is_finite() && v.im.is_finite());
        let mut out = TailBound {
            offset: dc.map_or(f64::INFINITY, |v| (v - 1.0).norm()),
            unbounded: dc.is_none(),
            ..TailBound::default()
        };
        for cluster in clusters(poles) {
            let (center, spread) = cluster;
            if center.norm() + spread >= 1.0 {
                out.unbounded = true;
                continue;
            }
            let others = poles
                .iter()
                .map(|p| (p - center).norm())
                .filter(|&d| d > spread * 2.0 + 1e-300)
                .fold(f64::INFINITY, f64::min);
            // As small a circle as the cluster and the rounding of the poles allow: its
            // rate |p| + r barely exceeds the pole's own, and on it G ≈ residue/(z − p).
            let to_circle = 1.0 - center.norm();
            let r = (4.0 * spread)
                .max(1e-7 * center.norm().max(1e-3))
                .min(0.25 * others)
                .min(0.5 * to_circle);
            if !(r.is_finite() && r > spread) {
                out.unbounded = true;
                continue;
            }
            let values: Vec<Complex64> = (0..CIRCLE_POINTS)
                .map(|k| {
                    let z = center
                        + Complex64::from_polar(
                            r,
                            std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64,
                        );
                    g(z) / (z - 1.0)
                })
                .collect();
            let peak = values.iter().map(|v| v.norm()).fold(0.0_f64, f64::max);
            if !peak.is_finite() {
                out.unbounded = true;
                continue;
            }
            // The trapezoid rule on a circle samples the maximum to within a few per cent
            // for circles this far from every pole; a factor 2 covers the rest.
            out.terms.push((2.0 * r * peak, center.norm() + r));
            out.circles.push(Circle {
                center,
                radius: r,
                rho: center.norm() + r,
                values,
            });
        }
        out
    }

    /// The bound on `|S(m) − 1|`, infinite when nothing can be bounded.
    pub fn at(&self, m: usize) -> f64 {
        if self.unbounded {
            return f64::INFINITY;
        }
        let m = i32::try_from(m).unwrap_or(i32::MAX);
        self.offset
            + self
                .terms
                .iter()
                .map(|&(a, rho)| a * rho.powi(m))
                .sum::<f64>()
    }

    /// True when a seek whose increments sum to `variation` in absolute value, whose
    /// move ended `since_end` samples before the horizon's end, stays within
    /// `half_width` of the target after it.
    pub fn confirms(&self, variation: f64, since_end: usize, half_width: f64) -> bool {
        variation * self.at(since_end) <= half_width
    }

    /// The bound on `|e(k)|`, `k ≥ L + since_end`, of a seek whose increments are
    /// `steps = Δyd(0..=L)`, through the input's own modal sums: with
    /// `P(z) = Σᵢ Δyd(i) z^(L−i)`,
    ///
    /// ```text
    /// e(k) = (G(1) − 1)·Σ Δyd + Σ_c (1/2πi) ∮_c G(z) P(z) z^(k−L) / (z − 1) dz
    /// |e(k)| ≤ |G(1) − 1|·|Σ Δyd| + Σ_c r_c · max |G P / (z − 1)| · ρ_c^(k−L)
    /// ```
    ///
    /// A move whose steps cancel at a ringing mode (`P(p) ≈ 0`) is bounded by what it
    /// leaves there, not by `Σ|Δyd|` times the mode's residue ([`TailBound::at`]); a
    /// near-marginal loop needs that. `None` when the circles are too large for the
    /// move's polynomial to be resolved by `MAX_INPUT_POINTS` (4096) points.
    pub fn error_bound(&self, steps: &[f64], since_end: usize) -> Option<f64> {
        if self.unbounded {
            return Some(f64::INFINITY);
        }
        let len = steps.len().saturating_sub(1) as f64;
        let m = i32::try_from(since_end).unwrap_or(i32::MAX);
        let mut total = self.offset * steps.iter().sum::<f64>().abs();
        for c in &self.circles {
            // Points enough that P varies by a few per cent between two of them.
            let need =
                (64.0 * (1.0 + len * c.radius / (c.center.norm() - c.radius).max(1e-300))).ceil();
            if need > MAX_INPUT_POINTS as f64 {
                return None;
            }
            let n = (need as usize).max(CIRCLE_POINTS);
            // max |G P/(z − 1)| ≤ max |G/(z − 1)| · max |P|, each sampled on the circle.
            let p_max = (0..n)
                .map(|k| {
                    let z = c.center
                        + Complex64::from_polar(
                            c.radius,
                            std::f64::consts::TAU * k as f64 / n as f64,
                        );
                    steps
                        .iter()
                        .fold(Complex64::new(0.0, 0.0), |acc, &d| acc * z + d)
                        .norm()
                })
                .fold(0.0_f64, f64::max);
            let g_max = c.values.iter().map(|v| v.norm()).fold(0.0_f64, f64::max);
            // What the points miss of each maximum: a factor 2 on G's (as in
            // `TailBound::new`), 1.25 on P's (resolved to a few per cent by `n`).
            total += c.radius * (2.0 * g_max) * (1.25 * p_max) * c.rho.powi(m);
        }
        Some(total)
    }
}

/// The poles grouped: `(center, spread)` of each cluster (poles within [`CLUSTER_TOL`]
/// of each other, relative), conjugate clusters both kept.
fn clusters(poles: &[Complex64]) -> Vec<(Complex64, f64)> {
    let mut left: Vec<Complex64> = poles.to_vec();
    let mut out = Vec::new();
    while let Some(p) = left.pop() {
        let tol = CLUSTER_TOL * p.norm().max(1e-12);
        let mut members = vec![p];
        let mut i = 0;
        while i < left.len() {
            if members.iter().any(|m| (m - left[i]).norm() <= tol) {
                members.push(left.swap_remove(i));
                i = 0;
            } else {
                i += 1;
            }
        }
        let center = members.iter().sum::<Complex64>() / members.len() as f64;
        let spread = members
            .iter()
            .map(|m| (m - center).norm())
            .fold(0.0_f64, f64::max);
        out.push((center, spread));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_order_tail_is_bounded_and_tight_enough() {
        // G = (1 − a) q/(1 − a q): S(m) = 1 − aᵐ, so |S(m) − 1| = aᵐ.
        let a = 0.9;
        let g = |z: Complex64| (1.0 - a) / (z - a);
        let b = TailBound::new(g, &[Complex64::new(a, 0.0)]);
        for m in [10, 100, 300] {
            let want = a.powi(m as i32);
            let got = b.at(m);
            assert!(
                got >= want,
                "the bound {got} is below the tail {want} at {m}"
            );
        }
        assert!(b.at(300) < 1e-10);
    }

    #[test]
    fn the_modal_sum_bound_holds_and_sees_cancelling_steps() {
        // y = G yd with G = (1 − a) q/(1 − a q) on a slow pole; yd steps by 1 then, one
        // sample later, by −0.5 and +0.5 (a move whose steps partly cancel at the mode).
        let a = 0.999;
        let g = |z: Complex64| (1.0 - a) / (z - a);
        let b = TailBound::new(g, &[Complex64::new(a, 0.0)]);
        let steps = [1.0, -0.5, 0.5];
        let yd: Vec<f64> = (0..4000)
            .map(|k| steps.iter().take(k + 1).sum::<f64>())
            .collect();
        let mut y = vec![0.0; yd.len()];
        for k in 1..yd.len() {
            y[k] = a * y[k - 1] + (1.0 - a) * yd[k - 1];
        }
        let len = steps.len() - 1;
        for since_end in [10, 500, 2000] {
            let bound = b.error_bound(&steps, since_end).unwrap();
            let worst = y[len + since_end..]
                .iter()
                .map(|v| (v - 1.0).abs())
                .fold(0.0_f64, f64::max);
            assert!(bound >= worst, "{bound} below {worst} at {since_end}");
            // Tighter than Σ|Δyd| times the step's tail bound (2 against 1 here).
            assert!(bound <= 2.0 * b.at(since_end), "{bound}");
        }
    }

    #[test]
    fn a_pole_on_the_circle_confirms_nothing() {
        let g = |z: Complex64| 1.0 / (z - 1.0);
        let b = TailBound::new(g, &[Complex64::new(1.0, 0.0)]);
        assert!(!b.confirms(1.0, 1000, 0.05));
    }
}
