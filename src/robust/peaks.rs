//! The largest peak `|u|` of every design point over the members, without scanning
//! the members a bound proves cannot raise it.
//!
//! The members' plant inputs of a unit step `U_m` differ from one another in few
//! directions (a population varies a mode or two): over the samples a peak scan
//! computes and a few past them, `U_m = Ū + Σ_r c_mr V_r + e_m` with `V_r` the leading
//! eigenvectors of the members' scatter about their mean `Ū` and `|e_m| ≤ ρ_m`. A
//! trajectory's plant input `u_m(k) = Σᵢ Δyd(i) U_m(k − i)` is then within
//! `Σ|Δyd| · ρ_m` of `w₀(k) + Σ_r c_mr w_r(k)`, where `w₀ = Δyd ∗ Ū` and
//! `w_r = Δyd ∗ V_r` are convolved once per design point for every member. Past those
//! samples the peak scan's own tail bound covers the rest. A member whose bound is at
//! most a peak already scanned cannot raise the maximum, so its scan is skipped: the
//! maximum is that of the scanned members' exact peaks, the same number as scanning
//! every member. The members' leading samples that agree bit for bit (before feedback
//! acts) give the same outputs on every member and are left out of the bound.
//!
//! Each member is first given a coarse bound in a few operations (the first direction
//! from a grid, the others at their largest); only where that is above the largest peak
//! scanned is the tight bound summed, and only where that is too, the member scanned.
//! On the disk drive's 1000 members about one in twenty is scanned.

use std::sync::OnceLock;

use nalgebra::{DMatrix, SymmetricEigen};
use rayon::prelude::*;

use crate::study::convolution::{
    Taps, convolved_block, peak_block, peak_by_convolution, peak_by_convolution_past,
    peak_tail_bound,
};

/// Directions of the members' scatter kept in the bound.
const RANK: usize = 4;
/// Longest stretch of samples the basis covers; a point whose scan computes more is
/// scanned on every member.
const MAX_BASIS: usize = 256;
/// Samples past a scan's block that the bound covers from the basis, so that its tail
/// starts where the members' inputs have nearly settled.
const PAST_BLOCK: usize = 24;
/// Points of the coarse bound's grid over the first direction's coefficient.
const GRID: usize = 33;
/// Relative margin on a bound, far above the rounding of the sums it bounds.
const MARGIN: f64 = 1e-9;

/// A member's plant input of a unit step `yd`, as its peak scans read it.
#[derive(Debug, Clone)]
pub(super) struct PlantInput {
    /// `U(k)` over the simulated horizon.
    pub(super) unit: Vec<f64>,
    /// Its envelope about `final_value` (with the bound past a short horizon in it).
    pub(super) envelope: Vec<f64>,
    /// `U(∞)` over a short horizon, `U(last)` over the rule's.
    pub(super) final_value: f64,
    /// Simulated over a short horizon: a peak must be proven within it.
    pub(super) short: bool,
}

impl PlantInput {
    /// The exact peak `|u|` of a trajectory; `None` where a short horizon cannot prove
    /// it.
    fn peak(&self, taps: &Taps) -> Option<f64> {
        if self.short {
            peak_by_convolution_past(&self.unit, &self.envelope, taps, self.final_value)
        } else {
            Some(peak_by_convolution(&self.unit, &self.envelope, taps))
        }
    }
}

/// The members' scatter in few directions, and each member's place in it.
struct Basis {
    /// Samples covered.
    len: usize,
    mean: Vec<f64>,
    vectors: Vec<Vec<f64>>,
    /// Leading samples equal, bit for bit, on every member fitted.
    common: usize,
    /// Those samples.
    common_samples: Vec<f64>,
    /// The largest `|U|` of a fitted member: the scale of the sums' rounding.
    scale: f64,
    /// The least and largest first coefficient `c_m1` of the fitted members.
    first_range: Option<(f64, f64)>,
    /// Per member, what its bound reads (kept together, so the bounds of a point read
    /// the members in one sweep); `None` for a member not fitted (no input, or not
    /// finite).
    fits: Vec<Option<Fit>>,
}

/// A member's place in the basis.
struct Fit {
    /// `c_mr`, zero for a direction the basis lacks.
    coefficients: [f64; RANK],
    /// `ρ_m`.
    residual: f64,
    /// `U(∞)` as the peak scan takes it.
    final_value: f64,
    /// Its envelope over the basis's samples within the horizon.
    envelope: Vec<f64>,
}

impl Basis {
    /// The basis of the finite inputs over `len` samples (each past its horizon held at
    /// its final value).
    fn new(inputs: &[Option<&PlantInput>], len: usize) -> Self {
        let fitted: Vec<usize> = (0..inputs.len())
            .filter(|&i| {
                inputs[i].is_some_and(|p| {
                    !p.unit.is_empty()
                        && p.final_value.is_finite()
                        && p.unit.iter().all(|v| v.is_finite())
                })
            })
            .collect();
        let row = |i: usize| -> Vec<f64> {
            let Some(p) = inputs[i] else {
                return Vec::new();
            };
            (0..len)
                .map(|j| p.unit.get(j).copied().unwrap_or(p.final_value))
                .collect()
        };
        let rows: Vec<Vec<f64>> = fitted.iter().map(|&i| row(i)).collect();
        let mut fits: Vec<Option<Fit>> = (0..inputs.len()).map(|_| None).collect();
        let Some(first) = rows.first() else {
            return Self {
                len,
                mean: vec![0.0; len],
                vectors: Vec::new(),
                common: 0,
                common_samples: Vec::new(),
                scale: 0.0,
                first_range: None,
                fits,
            };
        };
        let shortest = fitted
            .iter()
            .filter_map(|&i| inputs[i].map(|p| p.unit.len()))
            .min()
            .unwrap_or(0);
        let common = (0..shortest.min(len))
            .take_while(|&j| rows.iter().all(|r| r[j].to_bits() == first[j].to_bits()))
            .count();
        let common_samples = first[..common].to_vec();
        let count = rows.len() as f64;
        let mean: Vec<f64> = (0..len)
            .map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / count)
            .collect();
        let scatter = DMatrix::from_fn(rows.len(), len, |m, j| rows[m][j] - mean[j]);
        let gram = scatter.transpose() * &scatter;
        let eigen = SymmetricEigen::new(gram);
        let mut order: Vec<usize> = (0..len).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let vectors: Vec<Vec<f64>> = order
            .iter()
            .take(RANK.min(rows.len()))
            .map(|&c| eigen.eigenvectors.column(c).iter().copied().collect())
            .collect();
        let mut scale = 0.0_f64;
        for (&i, r) in fitted.iter().zip(&rows) {
            let Some(p) = inputs[i] else { continue };
            let d: Vec<f64> = r.iter().zip(&mean).map(|(x, m)| x - m).collect();
            let coefficients: [f64; RANK] = std::array::from_fn(|c| {
                vectors
                    .get(c)
                    .map_or(0.0, |v| v.iter().zip(&d).map(|(a, b)| a * b).sum())
            });
            // ρ over the simulated samples only: past the horizon the tail bound serves.
            let residual = (0..p.unit.len().min(len))
                .map(|j| {
                    let fit: f64 = vectors
                        .iter()
                        .zip(&coefficients)
                        .map(|(v, c)| c * v[j])
                        .sum();
                    (d[j] - fit).abs()
                })
                .fold(0.0_f64, f64::max);
            scale = p
                .unit
                .iter()
                .fold(scale.max(p.final_value.abs()), |m, v| m.max(v.abs()));
            // The samples its scan reads: the shorter of its input and envelope.
            let horizon = p.unit.len().min(p.envelope.len());
            fits[i] = Some(Fit {
                coefficients,
                residual,
                final_value: p.final_value,
                envelope: p.envelope[..horizon.min(len)].to_vec(),
            });
        }
        let first_range = fits.iter().flatten().fold(None, |r, f| {
            let c = f.coefficients[0];
            Some(r.map_or((c, c), |(lo, hi): (f64, f64)| (lo.min(c), hi.max(c))))
        });
        Self {
            len,
            mean,
            vectors,
            common,
            common_samples,
            scale,
            first_range,
            fits,
        }
    }
}

/// The largest exact peak `|u|` over the members of every trajectory of `taps` (0 with
/// no member): `inputs` holds each member's plant input (`None` for a member without a
/// stable loop), and `full(i)` member `i`'s over the rule's horizon, for a scan a short
/// horizon cannot prove (asked once per member at most).
pub(super) fn largest_peaks(
    taps: &[Taps],
    inputs: &[Option<&PlantInput>],
    full: impl Fn(usize) -> Option<PlantInput> + Sync,
) -> Vec<f64> {
    let len = taps
        .iter()
        .map(|t| peak_block(t, usize::MAX) + PAST_BLOCK)
        .max()
        .unwrap_or(0)
        .min(MAX_BASIS);
    let basis = Basis::new(inputs, len);
    let fallback: Vec<OnceLock<Option<PlantInput>>> =
        (0..inputs.len()).map(|_| OnceLock::new()).collect();
    let exact = |i: usize, t: &Taps| -> f64 {
        let Some(p) = inputs[i] else {
            return 0.0;
        };
        p.peak(t).unwrap_or_else(|| {
            fallback[i]
                .get_or_init(|| full(i))
                .as_ref()
                .map_or(f64::INFINITY, |f| {
                    peak_by_convolution(&f.unit, &f.envelope, t)
                })
        })
    };
    taps.par_iter()
        .map(|t| largest_peak(t, inputs, &basis, &exact).0)
        .collect()
}

/// [`largest_peaks`] of one trajectory: the member of the largest coarse bound scanned
/// first, then every other member scanned only where its coarse bound and then its
/// tight one are above the largest peak scanned so far; with the number of members
/// scanned.
fn largest_peak(
    t: &Taps,
    inputs: &[Option<&PlantInput>],
    basis: &Basis,
    exact: &impl Fn(usize, &Taps) -> f64,
) -> (f64, usize) {
    let w = Bounds::new(t, basis);
    let bound = |i: usize, coarse: bool| {
        basis.fits[i]
            .as_ref()
            .map_or(f64::INFINITY, |f| w.bound(f, coarse))
    };
    let coarse: Vec<(f64, usize)> = inputs
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.map(|_| (bound(i, true), i)))
        .collect();
    let Some(&(_, top)) = coarse.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
        return (0.0, 0);
    };
    let mut largest = exact(top, t);
    let mut scanned = 1;
    for &(b, i) in &coarse {
        // A bound is never NaN (one is read as infinite), nor is a peak.
        if i != top && b > largest && bound(i, false) > largest {
            largest = largest.max(exact(i, t));
            scanned += 1;
        }
    }
    (largest, scanned)
}

/// One trajectory's convolutions of the basis.
struct Bounds<'a> {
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
    fn new(taps: &'a Taps, basis: &Basis) -> Self {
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
    fn bound(&self, fit: &Fit, coarse: bool) -> f64 {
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

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::seek::{Profile, Shape, Trajectory};
    use crate::study::convolution::{suffix_envelope_about_into, suffix_envelope_about_last_into};

    /// A member's plant input of a unit step: a decaying oscillation about `final`, its
    /// pole and frequency moved by `a` and `b` (two directions of scatter), plus a
    /// small member-specific ripple the basis cannot hold.
    fn unit(a: f64, b: f64, ripple: f64, n: usize) -> Vec<f64> {
        let rho = 0.82 + 0.08 * a;
        let w = 0.9 + 0.4 * b;
        (0..n)
            .map(|k| {
                let k = k as f64;
                0.3 + 40.0 * rho.powf(k) * (w * k + 0.2).sin()
                    + ripple * (0.37 * k * (1.0 + a)).cos() * 0.9_f64.powf(k)
            })
            .collect()
    }

    fn over_the_rule(unit: Vec<f64>) -> PlantInput {
        let mut envelope = Vec::new();
        suffix_envelope_about_last_into(&unit, &mut envelope);
        PlantInput {
            final_value: unit.last().copied().unwrap_or(0.0),
            unit,
            envelope,
            short: false,
        }
    }

    fn over_a_short_horizon(unit: Vec<f64>, final_value: f64, floor: f64) -> PlantInput {
        let mut envelope = Vec::new();
        suffix_envelope_about_into(&unit, final_value, floor, &mut envelope);
        PlantInput {
            unit,
            envelope,
            final_value,
            short: true,
        }
    }

    fn trajectories() -> Vec<Taps> {
        let shapes = [
            Shape::BangBang,
            Shape::SCurve { jerk_fraction: 0.3 },
            Shape::MinimumJerk,
        ];
        let mut taps = Vec::new();
        for shape in shapes {
            for duration in [0.0, 1.0, 2.5, 6.0, 13.3, 30.0, 90.0] {
                taps.push(Taps::of(&Trajectory {
                    profile: Profile::new(shape),
                    distance: -1.7,
                    duration,
                }));
            }
        }
        taps
    }

    /// Every member scanned.
    fn brute_force(taps: &Taps, inputs: &[Option<&PlantInput>], full: &[PlantInput]) -> f64 {
        inputs
            .iter()
            .zip(full)
            .filter_map(|(p, f)| {
                p.map(|p| {
                    p.peak(taps)
                        .unwrap_or_else(|| peak_by_convolution(&f.unit, &f.envelope, taps))
                })
            })
            .fold(0.0, f64::max)
    }

    /// [`largest_peaks`] (every input over the rule's horizon), each the same bits as
    /// scanning every member.
    fn assert_every_members_scan(
        taps: &[Taps],
        inputs: &[Option<&PlantInput>],
        members: &[PlantInput],
    ) -> Vec<f64> {
        let fast = largest_peaks(taps, inputs, |_| None);
        for (t, p) in taps.iter().zip(&fast) {
            assert_eq!(p.to_bits(), brute_force(t, inputs, members).to_bits());
        }
        fast
    }

    fn population(count: usize, ripple: f64, n: usize) -> Vec<PlantInput> {
        (0..count)
            .map(|m| {
                let a = ((m * 37) % count) as f64 / count as f64 - 0.5;
                let b = ((m * 11) % 7) as f64 / 7.0 - 0.5;
                over_the_rule(unit(a, b, ripple, n - (m % 5)))
            })
            .collect()
    }

    #[test]
    fn the_largest_peak_is_every_members_scan_and_fewer_are_scanned() {
        let taps = trajectories();
        for ripple in [0.0, 1e-3, 0.5] {
            let members = population(80, ripple, 200);
            let mut inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
            // Members without a stable loop take no part.
            inputs[3] = None;
            inputs[41] = None;
            let basis = Basis::new(&inputs, 256);
            let exact = |i: usize, t: &Taps| inputs[i].and_then(|p| p.peak(t)).unwrap_or(0.0);
            let mut scanned = 0;
            for t in &taps {
                let (peak, count) = largest_peak(t, &inputs, &basis, &exact);
                assert_eq!(
                    peak.to_bits(),
                    brute_force(t, &inputs, &members).to_bits(),
                    "ripple {ripple}, L {}",
                    t.last_index()
                );
                scanned += count;
            }
            let all = taps.len() * (inputs.len() - 2);
            assert!(
                scanned < all / 2,
                "ripple {ripple}: {scanned} of {all} scanned"
            );
            assert_every_members_scan(&taps, &inputs, &members);
        }
    }

    #[test]
    fn identical_members_tie_and_still_give_the_scan() {
        let taps = trajectories();
        let members: Vec<PlantInput> = (0..20)
            .map(|_| over_the_rule(unit(0.1, 0.2, 0.0, 150)))
            .collect();
        let inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
        assert_every_members_scan(&taps, &inputs, &members);
    }

    #[test]
    fn a_member_not_finite_makes_the_peak_infinite() {
        let taps = trajectories();
        let mut members = population(30, 1e-3, 120);
        members[7].unit[12] = f64::NAN;
        let inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
        let fast = assert_every_members_scan(&taps, &inputs, &members);
        // The scans that read the sample report it, as scanning every member does.
        assert!(fast.contains(&f64::INFINITY));
        assert_eq!(largest_peaks(&taps, &[], |_| None), vec![0.0; taps.len()]);
    }

    #[test]
    fn a_short_horizon_that_cannot_prove_a_peak_is_taken_over_the_rule() {
        let taps = trajectories();
        let n = 60;
        let full = population(40, 1e-3, 300);
        // Short horizons of the same signals, each bounded past its end: member 5's
        // bound too loose to prove anything, the others' tight.
        let short: Vec<PlantInput> = full
            .iter()
            .enumerate()
            .map(|(m, f)| {
                let fin = f.unit[f.unit.len() - 1];
                let floor = if m == 5 { 1e3 } else { f.envelope[n] };
                over_a_short_horizon(f.unit[..n].to_vec(), fin, floor)
            })
            .collect();
        let inputs: Vec<Option<&PlantInput>> = short.iter().map(Some).collect();
        let asked: Vec<AtomicUsize> = (0..full.len()).map(|_| AtomicUsize::new(0)).collect();
        let fast = largest_peaks(&taps, &inputs, |i| {
            asked[i].fetch_add(1, Ordering::Relaxed);
            Some(full[i].clone())
        });
        let asked: Vec<usize> = asked.iter().map(|a| a.load(Ordering::Relaxed)).collect();
        assert_eq!(
            asked[5], 1,
            "the member that proves nothing is asked for, once"
        );
        assert!(asked.iter().all(|&a| a <= 1), "{asked:?}");
        for (t, p) in taps.iter().zip(&fast) {
            assert_eq!(p.to_bits(), brute_force(t, &inputs, &full).to_bits());
            assert!(p.is_finite());
        }
    }
}
