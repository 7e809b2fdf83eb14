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

/// `|S(m) − 1| ≤ offset + Σ aᵢ ρᵢᵐ` for every `m` past the delays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TailBound {
    /// `|G(1) − 1|`.
    offset: f64,
    /// `(aᵢ, ρᵢ)`, `ρᵢ < 1`.
    terms: Vec<(f64, f64)>,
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
            let peak = (0..CIRCLE_POINTS)
                .map(|k| {
                    let z = center
                        + Complex64::from_polar(
                            r,
                            std::f64::consts::TAU * k as f64 / CIRCLE_POINTS as f64,
                        );
                    (g(z) / (z - 1.0)).norm()
                })
                .fold(0.0_f64, f64::max);
            if !peak.is_finite() {
                out.unbounded = true;
                continue;
            }
            // The trapezoid rule on a circle samples the maximum to within a few per cent
            // for circles this far from every pole; a factor 2 covers the rest.
            out.terms.push((2.0 * r * peak, center.norm() + r));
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
    fn a_pole_on_the_circle_confirms_nothing() {
        let g = |z: Complex64| 1.0 / (z - 1.0);
        let b = TailBound::new(g, &[Complex64::new(1.0, 0.0)]);
        assert!(!b.confirms(1.0, 1000, 0.05));
    }
}
