//! The continuous head's step-response tail between the samples, as an exact modal sum:
//! the bound that lets the between-sample judge simulate, and scan, only as far as its
//! settle times need.
//!
//! The head at `t = (k + j/M)·T` is the plant input's step response `U` through the
//! phase-`j` transfer function of the continuous plant, `S_j(z) = P_j(z)·U(z)`
//! ([`crate::lti::Intersample::responses_at`]). `U`'s modal sum is known
//! ([`ModalTail`] of `u`: `U(m) = U(∞) + Σ cᵢ pᵢᵐ` over the loop's and the feedforward's
//! poles), and `P_j` is analytic at every one of those poles, so the residue of
//! `S_j(z) zᵐ⁻¹` at `pᵢ` is `P_j(pᵢ)·cᵢ pᵢᵐ`. The plant's own poles (its rigid body's
//! `z = 1` among them) are zeros of `u/yd` that cancel `P_j`'s; what is left at `z = 1`
//! is the final value, which between the samples is the samples' own, `S(∞) = G(1)`
//! (a stable loop comes to rest, and a plant at rest holds its output between samples):
//!
//! ```text
//! S_j(m) = G(1) + Σᵢ P_j(pᵢ) cᵢ pᵢᵐ,     m ≥ M₀ + lag + 1,
//! ```
//!
//! `lag` the model's input delay in whole samples (rounded up). The sum is checked
//! against the simulated grid before it is used (a mode visible between the samples
//! only, or anything else the model misses, fails that check).
//!
//! Past the end of a move of `L` samples, its increments' own modal sums
//! `νᵢ = Σ_t Δyd(t) pᵢ^(L−t)` give the error at every phase exactly,
//! `y_j(k) − D = D·(G(1) − 1) + Σᵢ P_j(pᵢ) cᵢ νᵢ pᵢ^(k−L)`, so
//! `|y_j(k) − D| ≤ |D|·|G(1) − 1| + Σᵢ aᵢ |νᵢ| |pᵢ|^(k−L)` with `aᵢ = max_j |P_j(pᵢ) cᵢ|`:
//! a bound that sees how little a smooth move excites a lightly damped mode, where
//! `Σ|Δyd| · max|S − 1|` cannot.

use num_complex::Complex64;

use super::modal_tail::{ModalTail, first_at_most};
use crate::lti::Intersample;

/// Relative margin on every residue: the loop's residues carry [`ModalTail`]'s, `P_j(p)`
/// a few ulps of a small solve.
const RESIDUE_MARGIN: f64 = 1e-6;
/// Absolute margin on every residue, per unit of the largest.
const RESIDUE_FLOOR: f64 = 1e-12;

/// The grid step response's modal sum, every phase.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseTail {
    /// `G(1)`.
    dc: f64,
    /// Per mode: `P_j(p) c` for every phase `j`, `p`, and 2 for a pole standing for
    /// its conjugate too (1 for a real one).
    modes: Vec<(Vec<Complex64>, Complex64, f64)>,
    /// Per mode: `max_j |P_j(p) c|` with its margins (times its weight), and `|p|`.
    terms: Vec<(f64, f64)>,
    /// The sum holds for `m ≥ from`.
    from: usize,
}

/// A move's bound past its end ([`PhaseTail::after_move`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MoveTail {
    /// `|D|·|G(1) − 1|`.
    offset: f64,
    /// `(aᵢ |νᵢ|, |pᵢ|)`.
    terms: Vec<(f64, f64)>,
    /// The move's last increment's index, `L`.
    last: usize,
    /// The bound holds from sample `from` on.
    from: usize,
}

impl PhaseTail {
    /// The grid's modal sum from the plant input's, `u_tail`, with the samples' final
    /// value `dc` (`G(1)` of `y`), on the grid `grid` the loop's plant drives; `None`
    /// where a residue cannot be evaluated (a loop pole on one of the plant's).
    pub fn new(u_tail: &ModalTail, dc: f64, grid: &Intersample, lag: usize) -> Option<Self> {
        // A real loop's values at p̄ are the conjugates of those at p: a pair is kept
        // once, its upper pole standing for both (weight 2, the real part doubled).
        let all = u_tail.modes();
        let mut modes: Vec<(Vec<Complex64>, Complex64, f64)> = Vec::with_capacity(all.len());
        for &(c, p) in all {
            let pair = p.im != 0.0 && all.iter().any(|m| m.1 == p.conj());
            if pair && p.im < 0.0 {
                continue;
            }
            let at = grid.responses_at(p)?;
            let weight = if pair { 2.0 } else { 1.0 };
            modes.push((at.into_iter().map(|w| w * c).collect(), p, weight));
        }
        let peak = |v: &[Complex64]| {
            v.iter()
                .map(|w| w.norm_sqr().sqrt())
                .fold(0.0_f64, f64::max)
        };
        let scale = modes.iter().map(|m| peak(&m.0)).fold(1.0_f64, f64::max);
        let terms: Vec<(f64, f64)> = modes
            .iter()
            .map(|(w, p, weight)| {
                (
                    weight * (peak(w) * (1.0 + RESIDUE_MARGIN) + RESIDUE_FLOOR * scale),
                    p.norm_sqr().sqrt(),
                )
            })
            .collect();
        (dc.is_finite() && terms.iter().all(|t| t.0.is_finite())).then_some(Self {
            dc,
            modes,
            terms,
            from: u_tail.valid_from() + lag + 1,
        })
    }

    /// The bound on `|S_j(m′) − 1|` for every phase `j` and every `m′ ≥ m` (infinite
    /// before the sum holds).
    pub fn bound(&self, m: usize) -> f64 {
        if m < self.from {
            return f64::INFINITY;
        }
        let m = i32::try_from(m).unwrap_or(i32::MAX);
        let modes: f64 = self.terms.iter().map(|&(a, r)| a * r.powi(m)).sum();
        (self.dc - 1.0).abs() * (1.0 + RESIDUE_MARGIN) + modes * (1.0 + RESIDUE_MARGIN)
    }

    /// The first `m ≥ from` at which [`PhaseTail::bound`] is at most `level`, `None`
    /// when that is beyond `limit`.
    pub fn first_below(&self, level: f64, from: usize, limit: usize) -> Option<usize> {
        first_at_most(|m| self.bound(m), level, from.max(self.from), limit)
    }

    /// `S_j(m)` from the modal sum (`None` before it holds, or no such phase): the check
    /// against the simulated grid.
    pub fn value(&self, j: usize, m: usize) -> Option<f64> {
        if m < self.from {
            return None;
        }
        let m = i32::try_from(m).ok()?;
        let mut s = self.dc;
        for (w, p, weight) in &self.modes {
            s += weight * (w.get(j)? * p.powi(m)).re;
        }
        Some(s)
    }

    /// The bound past the end of a move whose increments, reversed
    /// (`rev[s] = Δyd(L − s)`), are `rev`, moving `distance`, for a scan that asks
    /// whether it is below `level`: a mode whose term cannot reach a thousandth of it
    /// even with `|νᵢ|` at its largest, `Σ|Δyd|`, keeps that bound and is not summed.
    pub fn after_move(&self, rev: &[f64], distance: f64, level: f64) -> MoveTail {
        let variation: f64 = rev.iter().map(|v| v.abs()).sum();
        let last = rev.len().saturating_sub(1);
        let from = i32::try_from(self.from).unwrap_or(i32::MAX);
        let slack = 1e-14 * (rev.len() as f64) * variation;
        let mut terms = Vec::with_capacity(self.terms.len());
        for (&(a, r), (_, p, _)) in self.terms.iter().zip(&self.modes) {
            if a * variation * r.powi(from) <= 1e-3 * level {
                terms.push((a * variation, r));
                continue;
            }
            // νᵢ = Σ_s rev[s] pᵢˢ by Horner; its rounding is below ε·L·Σ|Δyd|.
            let nu = rev
                .iter()
                .rev()
                .fold(Complex64::new(0.0, 0.0), |acc, &d| acc * p + d);
            terms.push((a * (nu.norm_sqr().sqrt() + slack), r));
        }
        MoveTail {
            offset: distance.abs() * (self.dc - 1.0).abs() * (1.0 + RESIDUE_MARGIN),
            terms,
            last,
            from: last + self.from,
        }
    }
}

impl MoveTail {
    /// Modes in the sum.
    pub fn modes(&self) -> usize {
        self.terms.len()
    }

    /// The bound on `|y_j(k′) − D|` for every phase and every `k′ ≥ k` (infinite before
    /// it holds).
    pub fn bound(&self, k: usize) -> f64 {
        if k < self.from {
            return f64::INFINITY;
        }
        let m = i32::try_from(k - self.last).unwrap_or(i32::MAX);
        let modes: f64 = self.terms.iter().map(|&(a, r)| a * r.powi(m)).sum();
        self.offset + modes * (1.0 + RESIDUE_MARGIN)
    }

    /// The first sample in `[from, limit]` from which every later grid point is within
    /// `level` of the target, `None` when there is none.
    pub fn first_below(&self, level: f64, limit: usize) -> Option<usize> {
        first_at_most(|k| self.bound(k), level, self.from, limit)
    }
}
