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
    /// Nearby modes bounded as one too ([`PAIR_RADIUS`]): `(i, j)`, `i < j`, each mode
    /// in one pair at most, the nearest first.
    pairs: Vec<(usize, usize)>,
}

/// A move's bound past its end ([`PhaseTail::after_move`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MoveTail {
    /// `|D|·|G(1) − 1|`.
    offset: f64,
    /// `(aᵢ |νᵢ|, |pᵢ|)`.
    terms: Vec<(f64, f64)>,
    /// Nearby modes bounded apart or as one.
    pairs: Vec<Pair>,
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
        let pairs = nearby_pairs(&modes);
        (dc.is_finite() && terms.iter().all(|t| t.0.is_finite())).then_some(Self {
            dc,
            modes,
            terms,
            from: u_tail.valid_from() + lag + 1,
            pairs,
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
    ///
    /// Two modes closer than [`PAIR_RADIUS`] (a feedforward pole at the nominal model's
    /// antiresonance beside the true loop's, say) can carry large terms that nearly
    /// cancel; their sum is also bounded as one, `w₁ν₁p₁ᵐ + w₂ν₂p₂ᵐ = (w₁ν₁ + w₂ν₂)p₁ᵐ +
    /// w₂ν₂(p₂ᵐ − p₁ᵐ)` with `|p₂ᵐ − p₁ᵐ| ≤ min(m|p₂ − p₁|ρᵐ⁻¹, |p₁|ᵐ + |p₂|ᵐ)`, phase by
    /// phase, and the smaller of the two bounds is used.
    pub fn after_move(&self, rev: &[f64], distance: f64, level: f64) -> MoveTail {
        let variation: f64 = rev.iter().map(|v| v.abs()).sum();
        let last = rev.len().saturating_sub(1);
        let from = i32::try_from(self.from).unwrap_or(i32::MAX);
        let slack = 1e-14 * (rev.len() as f64) * variation;
        // Each mode's ν where its term is worth summing.
        let summed: Vec<usize> = (0..self.terms.len())
            .filter(|&i| {
                let (a, r) = self.terms[i];
                a * variation * r.powi(from) > 1e-3 * level
            })
            .collect();
        let mut nus: Vec<Option<Complex64>> = vec![None; self.terms.len()];
        for (i, nu) in summed.iter().zip(horner(rev, &summed, &self.modes)) {
            nus[*i] = Some(nu);
        }
        let single = |i: usize| {
            let a = self.terms[i].0;
            nus[i].map_or(a * variation, |nu| a * (nu.norm() + slack))
        };
        let mut in_pair = vec![false; nus.len()];
        let mut pairs = Vec::new();
        for &(i, j) in &self.pairs {
            let (Some(nu_i), Some(nu_j)) = (nus[i], nus[j]) else {
                continue;
            };
            in_pair[i] = true;
            in_pair[j] = true;
            // The second mode the one with the smaller term: it multiplies the difference.
            let ((one, nu1), (two, nu2)) = if single(i) >= single(j) {
                ((i, nu_i), (j, nu_j))
            } else {
                ((j, nu_j), (i, nu_i))
            };
            let (w1, w2, weight) = (&self.modes[one].0, &self.modes[two].0, self.modes[one].2);
            let joint = w1
                .iter()
                .zip(w2)
                .map(|(a, b)| (a * nu1 + b * nu2).norm())
                .fold(0.0_f64, f64::max);
            let (s1, s2) = (single(one), single(two));
            pairs.push(Pair {
                apart: (s1, s2),
                // The residues' own margins and the sums' rounding, on the joint term.
                joint: weight * joint + RESIDUE_MARGIN * (s1 + s2) + 2.0 * slack * weight,
                second: s2,
                delta: (self.modes[two].1 - self.modes[one].1).norm(),
                rates: (self.terms[one].1, self.terms[two].1),
            });
        }
        let singles = (0..nus.len())
            .filter(|&i| !in_pair[i])
            .map(|i| (single(i), self.terms[i].1))
            .collect();
        MoveTail {
            offset: distance.abs() * (self.dc - 1.0).abs() * (1.0 + RESIDUE_MARGIN),
            terms: singles,
            pairs,
            last,
            from: last + self.from,
        }
    }
}

/// `νᵢ = Σ_s rev[s] pᵢˢ` for the modes `which` by Horner, `ν ← ν·pᵢ + rev[s]` from the
/// last `s` down (its rounding below `ε·L·Σ|rev|`), every mode at once: the modes are
/// independent, so each step is one pass over them (the same products as the complex
/// multiplication, in the same order).
fn horner(
    rev: &[f64],
    which: &[usize],
    modes: &[(Vec<Complex64>, Complex64, f64)],
) -> Vec<Complex64> {
    let (pr, pi): (Vec<f64>, Vec<f64>) = which
        .iter()
        .map(|&i| (modes[i].1.re, modes[i].1.im))
        .unzip();
    let (mut re, mut im) = (vec![0.0_f64; which.len()], vec![0.0_f64; which.len()]);
    for &d in rev.iter().rev() {
        for (((r, i), &a), &b) in re.iter_mut().zip(im.iter_mut()).zip(&pr).zip(&pi) {
            let (x, y) = (*r, *i);
            *r = (x * a - y * b) + d;
            *i = x * b + y * a;
        }
    }
    re.into_iter()
        .zip(im)
        .map(|(r, i)| Complex64::new(r, i))
        .collect()
}

/// Modes within [`PAIR_RADIUS`] of each other and of the same weight, paired nearest
/// first, each in one pair at most.
fn nearby_pairs(modes: &[(Vec<Complex64>, Complex64, f64)]) -> Vec<(usize, usize)> {
    let mut close: Vec<(f64, usize, usize)> = Vec::new();
    for (i, a) in modes.iter().enumerate() {
        for (j, b) in modes.iter().enumerate().skip(i + 1) {
            let d = (a.1 - b.1).norm();
            if d <= PAIR_RADIUS && a.2 == b.2 {
                close.push((d, i, j));
            }
        }
    }
    close.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut used = vec![false; modes.len()];
    let mut out = Vec::new();
    for (_, i, j) in close {
        if !used[i] && !used[j] {
            used[i] = true;
            used[j] = true;
            out.push((i, j));
        }
    }
    out
}

/// Samples below which [`MoveTail::first_below`] does not look back past the
/// non-increasing bound's first point: walking them costs the scan less.
const SHORT_WALK: usize = 16;

/// Two modes closer than this are also bounded as one ([`PhaseTail::after_move`]).
const PAIR_RADIUS: f64 = 0.02;

/// Two nearby modes' terms in a move's bound: apart, or as one.
#[derive(Debug, Clone, PartialEq)]
struct Pair {
    /// Each one's `aᵢ|νᵢ|`.
    apart: (f64, f64),
    /// `max_j |w₁ⱼν₁ + w₂ⱼν₂|` (times the pair's weight, with margins).
    joint: f64,
    /// The second's `a₂|ν₂|`, which multiplies `p₂ᵐ − p₁ᵐ`.
    second: f64,
    /// `|p₂ − p₁|`.
    delta: f64,
    /// `(|p₁|, |p₂|)`.
    rates: (f64, f64),
}

impl Pair {
    /// The bound at `m` samples past the move, from `r₁ᵐ`, `r₂ᵐ` and `growth`, a bound
    /// on `m ρᵐ⁻¹` (itself, or its supremum over every later `m`).
    fn at(&self, p1: f64, p2: f64, growth: f64) -> f64 {
        let apart = self.apart.0 * p1 + self.apart.1 * p2;
        let joint = self.joint * p1 + self.second * (self.delta * growth).min(p1 + p2);
        apart.min(joint)
    }

    fn rho(&self) -> f64 {
        self.rates.0.max(self.rates.1)
    }
}

impl MoveTail {
    /// Pairs of nearby modes also bounded as one.
    pub fn pairs(&self) -> usize {
        self.pairs.len()
    }

    /// Modes in the sum.
    pub fn modes(&self) -> usize {
        self.terms.len() + 2 * self.pairs.len()
    }

    /// The bound on `|y_j(k′) − D|` for every phase and every `k′ ≥ k` (infinite before
    /// it holds).
    pub fn bound(&self, k: usize) -> f64 {
        if k < self.from {
            return f64::INFINITY;
        }
        let m = k - self.last;
        let mi = i32::try_from(m).unwrap_or(i32::MAX);
        let modes: f64 = self.terms.iter().map(|&(a, r)| a * r.powi(mi)).sum();
        let pairs: f64 = self
            .pairs
            .iter()
            .map(|p| {
                // sup_{m′ ≥ m} m′ρ^(m′−1): at m′ = 1/ln(1/ρ) below it, m ρ^(m−1) past it.
                let rho = p.rho();
                let peak = 1.0 / (1.0_f64 / rho).ln();
                let growth = if (m as f64) < peak {
                    peak * rho.powf(peak - 1.0)
                } else {
                    m as f64 * rho.powi(mi - 1)
                };
                p.at(p.rates.0.powi(mi), p.rates.1.powi(mi), growth)
            })
            .sum();
        self.offset + (modes + pairs) * (1.0 + RESIDUE_MARGIN)
    }

    /// The first sample in `[from, limit]` from which every later grid point is within
    /// `level` of the target, `None` when there is none: where [`MoveTail::bound`]
    /// (non-increasing) first is, then back over the samples before it, each by its own
    /// value (a pair's `m ρᵐ⁻¹` rises before it falls).
    pub fn first_below(&self, level: f64, limit: usize) -> Option<usize> {
        let k0 = first_at_most(|k| self.bound(k), level, self.from, limit)?;
        if self.pairs.is_empty() || k0 <= self.from + SHORT_WALK {
            return Some(k0);
        }
        // Powers kept as the samples advance (m multiplications lose m ulps, far inside
        // the margin).
        let m0 = self.from - self.last;
        let m0i = i32::try_from(m0).unwrap_or(i32::MAX);
        let mut singles: Vec<(f64, f64, f64)> = self
            .terms
            .iter()
            .map(|&(a, r)| (a, r, r.powi(m0i)))
            .collect();
        let mut pairs: Vec<(f64, f64, f64)> = self
            .pairs
            .iter()
            .map(|p| {
                (
                    p.rates.0.powi(m0i),
                    p.rates.1.powi(m0i),
                    p.rho().powi(m0i - 1),
                )
            })
            .collect();
        let mut above = None;
        for k in self.from..k0 {
            let m = (k - self.last) as f64;
            let s: f64 = singles.iter().map(|&(a, _, pw)| a * pw).sum::<f64>()
                + self
                    .pairs
                    .iter()
                    .zip(&pairs)
                    .map(|(p, &(p1, p2, rho))| p.at(p1, p2, m * rho))
                    .sum::<f64>();
            if self.offset + s * (1.0 + RESIDUE_MARGIN) > level {
                above = Some(k);
            }
            for t in &mut singles {
                t.2 *= t.1;
            }
            for (w, p) in pairs.iter_mut().zip(&self.pairs) {
                w.0 *= p.rates.0;
                w.1 *= p.rates.1;
                w.2 *= p.rho();
            }
        }
        Some(above.map_or(self.from, |k| k + 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_at_once_is_each_mode_s_own_horner_sum_to_the_bit() {
        let poles = [
            Complex64::new(0.95, 0.2),
            Complex64::new(-0.3, 0.0),
            Complex64::new(0.999, 0.03),
            Complex64::new(0.5, -0.7),
        ];
        let modes: Vec<(Vec<Complex64>, Complex64, f64)> =
            poles.iter().map(|&p| (vec![p], p, 1.0)).collect();
        let rev: Vec<f64> = (0..37).map(|k| f64::from((k * 13) % 9) - 4.2).collect();
        let which = [0, 2, 3];
        let got = horner(&rev, &which, &modes);
        assert_eq!(got.len(), which.len());
        for (&i, nu) in which.iter().zip(&got) {
            let p = poles[i];
            let one = rev
                .iter()
                .rev()
                .fold(Complex64::new(0.0, 0.0), |acc, &d| acc * p + d);
            assert_eq!(
                (nu.re.to_bits(), nu.im.to_bits()),
                (one.re.to_bits(), one.im.to_bits())
            );
            // And the sum it stands for, Σ rev[s] pˢ.
            let direct: Complex64 = rev
                .iter()
                .enumerate()
                .map(|(s, &d)| d * p.powi(s as i32))
                .sum();
            assert!(
                (nu - direct).norm() <= 1e-12 * rev.len() as f64 * 5.0,
                "{nu} {direct}"
            );
        }
    }
}
