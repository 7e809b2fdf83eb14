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

mod basis;
mod bounds;
#[cfg(test)]
mod tests;

use std::sync::OnceLock;

use rayon::prelude::*;

use crate::study::convolution::{Taps, peak_block, peak_by_convolution, peak_by_convolution_past};
use basis::Basis;
use bounds::Bounds;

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
