//! One design point's bounds on the members' peak `|u|`: the basis convolved with its
//! trajectory, a coarse bound per member from a grid, and the tight one.

use super::basis::{Basis, Fit};
use super::{GRID, MARGIN, PAST_BLOCK, RANK};
use crate::study::convolution::{Taps, convolved_block, peak_block, peak_tail_bound};

/// One trajectory's convolutions of the basis.
pub(super) struct Bounds<'a> {
    taps: &'a Taps,
    /// Where the bound's tail starts at most: [`PAST_BLOCK`] past the scan's block,
    /// within the basis.
    end: usize,
    /// The leading outputs every fitted member shares.
    common: usize,
    /// `w₀ = Δyd ∗ Ū` over `common..end` (empty where the basis is too short).
    mean: Vec<f64>,
    /// `w_r = Δyd ∗ V_r` over the same samples (zero for a direction the basis lacks).
    vectors: [Vec<f64>; RANK],
    /// `max |w₀|`, infinite where a sample is not finite.
    mean_max: f64,
    /// `max |w_r|`, the same.
    vectors_max: [f64; RANK],
    /// The largest `|u|` of the shared outputs: the same bits on every fitted member (so
    /// at most any fitted member's peak).
    common_peak: f64,
    /// The basis's scale.
    scale: f64,
    /// `max_k |w₀(k) + c₁ w₁(k)|` on a grid over the members' `c₁`.
    grid: Grid,
}

/// Values of a function of `c₁` at evenly spaced points.
#[derive(Default)]
struct Grid {
    at: Vec<f64>,
    max: Vec<f64>,
}

impl<'a> Bounds<'a> {
    pub(super) fn new(taps: &'a Taps, basis: &Basis) -> Self {
        let block = peak_block(taps, usize::MAX);
        let end = (block + PAST_BLOCK).min(basis.len);
        let common = basis.common.min(block);
        if block == 0 || block > basis.len {
            return Self {
                taps,
                end: 0,
                common: 0,
                mean: Vec::new(),
                vectors: Default::default(),
                mean_max: f64::INFINITY,
                vectors_max: [f64::INFINITY; RANK],
                common_peak: f64::INFINITY,
                scale: basis.scale,
                grid: Grid::default(),
            };
        }
        let conv = |x: &[f64]| convolved_block(taps, x, end).split_off(common);
        let mean = conv(&basis.mean);
        let vectors = std::array::from_fn(|r| {
            basis
                .vectors
                .get(r)
                .map_or_else(|| vec![0.0; end - common], |v| conv(v))
        });
        let mean_max = finite_abs_max(&mean);
        let vectors_max = std::array::from_fn(|r| finite_abs_max(&vectors[r]));
        // The leading outputs read only the leading samples (`u(k)` reads `U(j ≤ k)`),
        // where every fitted member's are the same bits.
        let common_peak = abs_max(&convolved_block(taps, &basis.common_samples, common));
        let grid = match basis.first_range {
            Some((lo, hi)) if vectors_max.iter().all(|m| m.is_finite()) && mean_max.is_finite() => {
                let at: Vec<f64> = (0..GRID)
                    .map(|j| lo + (hi - lo) * j as f64 / (GRID - 1) as f64)
                    .collect();
                // The ends exactly: every member's c₁ is inside.
                let mut at = at;
                at[0] = lo;
                at[GRID - 1] = hi;
                let max = at
                    .iter()
                    .map(|&g| {
                        mean.iter()
                            .zip(&vectors[0])
                            .map(|(m, v)| (m + g * v).abs())
                            .fold(0.0_f64, f64::max)
                    })
                    .collect();
                Grid { at, max }
            }
            _ => Grid::default(),
        };
        Self {
            taps,
            end,
            common,
            mean,
            vectors,
            mean_max,
            vectors_max,
            common_peak,
            scale: basis.scale,
            grid,
        }
    }

    /// A bound on the peak scan of member `p` (fitted as `fit`): at least every `|u(k)|`
    /// it could return; infinite where none is proven.
    ///
    /// Up to `K` (within the member's horizon, past the move) `|u(k)| ≤ |w₀(k) + Σ_r
    /// c_r w_r(k)| + Σ|Δyd| ρ`, and from `K` on `|u(k)| ≤ |U(∞) Σ Δyd| + Σ |Δyd(i)|
    /// E(K − i)` (the scan's own tail bound, non-increasing in `k`), at most `|U(∞) Σ
    /// Δyd| + Σ|Δyd| E(K − L)` (the envelope is a suffix maximum).
    ///
    /// The coarse bound takes `max_k |w₀(k) + c₁ w₁(k)|` from a grid over `c₁`: convex
    /// in `c₁`, it is at most its larger value at the two grid points around `c₁`; the
    /// other directions add `|c_r| max |w_r|`. It is a few operations per member.
    pub(super) fn bound(&self, fit: &Fit, coarse: bool) -> f64 {
        let len = self.taps.last_index();
        // Within the member's horizon and the envelope kept of it.
        let k = self.end.min(fit.envelope.len().saturating_sub(1));
        if self.mean.is_empty() || k <= len || k <= self.common {
            return f64::INFINITY;
        }
        let s1 = self.taps.variation();
        let combination = if coarse {
            self.coarse_max(&fit.coefficients)
        } else {
            self.combination_max(&fit.coefficients, k - self.common)
        };
        let inside = combination + s1 * fit.residual;
        let at_rest = (fit.final_value * self.taps.moved()).abs();
        let mut tail = at_rest + s1 * fit.envelope[k - len];
        if tail > inside {
            tail = peak_tail_bound(self.taps, &fit.envelope, fit.final_value, k);
        }
        // `max` drops a NaN operand, so one is caught before it.
        if inside.is_nan() || tail.is_nan() {
            return f64::INFINITY;
        }
        let slack = MARGIN * (1.0 + s1) * (1.0 + self.scale);
        (inside.max(tail) + slack).max(self.common_peak)
    }

    /// At least `max |w₀(k) + Σ_r c_r w_r(k)|` over every sample kept (infinite where
    /// `c₁` is off the grid or a sum could overflow).
    fn coarse_max(&self, c: &[f64; RANK]) -> f64 {
        let g = &self.grid;
        let Some(&last) = g.at.last() else {
            return f64::INFINITY;
        };
        let step = (last - g.at[0]) / (GRID - 1) as f64;
        // Saturating: below the grid (or NaN) reads as 0, and is caught below.
        let j = if step > 0.0 {
            (((c[0] - g.at[0]) / step) as usize).min(GRID - 2)
        } else {
            0
        };
        if !(g.at[j] <= c[0] && c[0] <= g.at[j + 1]) {
            return f64::INFINITY;
        }
        let rest: f64 = c[1..]
            .iter()
            .zip(&self.vectors_max[1..])
            .map(|(c, m)| c.abs() * m)
            .sum();
        g.max[j].max(g.max[j + 1]) + rest
    }

    /// `max |w₀(k) + Σ_r c_r w_r(k)|` over the first `count` samples; infinite where
    /// a sum could overflow.
    fn combination_max(&self, c: &[f64; RANK], count: usize) -> f64 {
        // With every term finite and this sum finite, no partial sum overflows, so no
        // sample below is NaN or infinite.
        let ceiling = self.mean_max
            + c.iter()
                .zip(&self.vectors_max)
                .map(|(c, m)| c.abs() * m)
                .sum::<f64>();
        if !ceiling.is_finite() {
            return f64::INFINITY;
        }
        let [v0, v1, v2, v3] = &self.vectors;
        let rows = [
            &self.mean[..count],
            &v0[..count],
            &v1[..count],
            &v2[..count],
            &v3[..count],
        ];
        let at = |k: usize| {
            (rows[0][k]
                + c[0] * rows[1][k]
                + c[1] * rows[2][k]
                + c[2] * rows[3][k]
                + c[3] * rows[4][k])
                .abs()
        };
        // Four running maxima: one would chain every sample on the one before.
        let mut lanes = [0.0_f64; 4];
        let whole = count - count % 4;
        for k0 in (0..whole).step_by(4) {
            for (l, m) in lanes.iter_mut().enumerate() {
                let v = at(k0 + l);
                if v > *m {
                    *m = v;
                }
            }
        }
        (whole..count).map(at).chain(lanes).fold(0.0_f64, f64::max)
    }
}

/// `max |x|`, infinite where a sample is not finite.
fn finite_abs_max(x: &[f64]) -> f64 {
    if x.iter().all(|v| v.is_finite()) {
        abs_max(x)
    } else {
        f64::INFINITY
    }
}

/// `max |x|` (NaN when a sample is).
fn abs_max(x: &[f64]) -> f64 {
    if x.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}
