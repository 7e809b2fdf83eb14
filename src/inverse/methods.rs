//! The further stable inversions (DESIGN §1 table), each a drop-in for ZPETC's `G†`.
//!
//! | method | `G†(q)` (causal) | `G·G†` | preview |
//! |---|---|---|---|
//! | NPZ-Ignore | `A / (Bc·Bu(1))` | `q^d Bu / Bu(1)` | `d` |
//! | ZMETC | `A / (Bc·Bu*)` | `q^d Bu / Bu*` (all-pass) | `d` |
//! | truncated series | `A/Bc · F_N` | `q^d Bu F_N → q^(d+n+N−1)` | `d + n + N − 1` |
//! | preview inversion | `A/Bc · F_P` | `q^d Bu F_P → q^(d+n+P)` | `d + n + P` |
//!
//! Without a length, the series methods take the shortest one whose `G·G†` provably
//! stays within [`SERIES_ACCURACY`] of the pure delay at every frequency (see
//! [`series_bound`], [`preview_bound`]); docs/methods.md states every definition.
//!
//! Both series methods approximate `1/Bu` by its stable, noncausal expansion: with every
//! zᵢ outside the unit circle, `1/Bu(q) = q⁻ⁿ/Π(−zᵢ) · Σ_{k≥0} cₖ q⁻ᵏ` where
//! `Σ cₖ pᵏ = 1/Π(1 − p/zᵢ)` converges for `|p| ≤ 1`.
//! - **Truncated series** (Gross & Tomizuka 1994): the first `N` terms, all scaled so that
//!   the DC gain is exact.
//! - **Preview inversion** (Hunt–Meyer–Su; Devasia–Chen–Paden; Zou & Devasia's preview
//!   form): the unstable part of `1/Bu` run backwards over the `P` samples of `yd` it may
//!   see ahead, from the boundary condition that `yd` stays where it is beyond the preview.
//!   For an FIR that is the first `P` terms plus the whole remaining tail on the last tap:
//!   exact for any `yd` that is constant beyond the window, and exact at DC.

use num_complex::Complex64;

use super::{Inverse, Method, Partition, zpetc::check_bu_at_one};
use crate::{
    error::{Error, Result},
    lti::{Filter, Poly, Zpk},
};

/// Zeros within this distance of the unit circle count as on it.
pub const UNIT_CIRCLE_TOL: f64 = 1e-9;

fn undefined(method: Method, what: &str, why: String) -> Error {
    Error::MethodUndefined {
        method: method.name(),
        what: what.to_string(),
        why,
    }
}

/// `A / Bc`: zeros at `g`'s poles, poles at the invertible zeros, gain `1/k`.
fn invertible_part(g: &Zpk, p: &Partition) -> Zpk {
    Zpk::new(g.poles.clone(), p.invertible.clone(), 1.0 / p.gain, 0)
}

fn prod_neg(z: &[Complex64]) -> f64 {
    z.iter().map(|z| -z).product::<Complex64>().re
}

/// NPZ-Ignore: the uninvertible zeros ignored, their DC gain kept.
pub fn npz_ignore(g: &Zpk, p: &Partition, what: &str) -> Result<Inverse> {
    check_bu_at_one(p, what, "NPZ-Ignore")?;
    let bu1 = p.bu_at_one();
    let filter = invertible_part(g, p).scaled(1.0 / bu1);
    let residual = Zpk::new(p.uninvertible.clone(), Vec::new(), 1.0 / bu1, p.delay);
    Ok(Inverse {
        method: Method::NpzIgnore,
        filter: Filter::from_zpk(filter),
        preview: p.delay,
        residual: Filter::from_zpk(residual),
        partition: p.clone(),
    })
}

/// Every uninvertible zero strictly outside the unit circle, or the reason why not.
fn check_outside(method: Method, p: &Partition, what: &str) -> Result<()> {
    if let Some(z) = p
        .uninvertible
        .iter()
        .find(|z| z.norm() <= 1.0 + UNIT_CIRCLE_TOL)
    {
        let where_ = if (z.norm() - 1.0).abs() <= UNIT_CIRCLE_TOL {
            "on"
        } else {
            "inside"
        };
        return Err(undefined(
            method,
            what,
            format!(
                "its uninvertible zero at z = {} (|z| = {:.9}) is {where_} the unit circle; \
                 the method needs every uninvertible zero strictly outside it",
                crate::error::ZFmt(*z),
                z.norm()
            ),
        ));
    }
    Ok(())
}

/// ZMETC: the uninvertible zeros mapped to their reciprocals, an all-pass `G·G†`.
pub fn zmetc(g: &Zpk, p: &Partition, what: &str) -> Result<Inverse> {
    check_bu_at_one(p, what, "ZMETC")?;
    check_outside(Method::Zmetc, p, what)?;
    // Bu*(q) = Π(−zᵢ) · Π(1 − q/zᵢ): poles at 1/zᵢ, inside the circle.
    let star_gain = prod_neg(&p.uninvertible);
    let recip: Vec<Complex64> = p.uninvertible.iter().map(Complex64::inv).collect();
    let mut poles = p.invertible.clone();
    poles.extend_from_slice(&recip);
    let filter = Zpk::new(g.poles.clone(), poles, 1.0 / (p.gain * star_gain), 0);
    let residual = Zpk::new(p.uninvertible.clone(), recip, 1.0 / star_gain, p.delay);
    Ok(Inverse {
        method: Method::Zmetc,
        filter: Filter::from_zpk(filter),
        preview: p.delay,
        residual: Filter::from_zpk(residual),
        partition: p.clone(),
    })
}

/// The coefficients `cₖ`, `k < count`, of `1/Π(1 − p/zᵢ) = Σ cₖ pᵏ`, and the exact sum
/// `Σ_{k≥0} cₖ = 1/Π(1 − 1/zᵢ)`.
fn anticausal_series(zeros: &[Complex64], count: usize) -> (Vec<f64>, f64) {
    let recip: Vec<Complex64> = zeros.iter().map(Complex64::inv).collect();
    let a = Poly::from_reciprocal_roots(&recip); // Π(1 − p/zᵢ), a₀ = 1
    let mut c = vec![0.0; count];
    for k in 0..count {
        let mut v = if k == 0 { 1.0 } else { 0.0 };
        for j in 1..=a.degree().min(k) {
            v -= a.coeff(j) * c[k - j];
        }
        c[k] = v;
    }
    (c, 1.0 / a.eval(1.0))
}

fn series_inverse(g: &Zpk, p: &Partition, method: Method, taps: &[f64]) -> Inverse {
    let n = p.n();
    let lead = taps.len() - 1;
    // F(q) = (1/Π(−zᵢ)) Σ tₖ q^(lead−k): the anticausal taps reversed into a causal FIR.
    let k0 = 1.0 / prod_neg(&p.uninvertible);
    let mut fir: Vec<f64> = taps.iter().rev().map(|t| t * k0).collect();
    if fir.is_empty() {
        fir.push(1.0);
    }
    let fir = Poly::new(fir);
    let filter = Filter {
        zpk: invertible_part(g, p),
        fir: fir.clone(),
    };
    let residual = Filter {
        zpk: Zpk::new(p.uninvertible.clone(), Vec::new(), 1.0, p.delay),
        fir,
    };
    Inverse {
        method,
        filter,
        preview: p.delay + n + lead,
        residual,
        partition: p.clone(),
    }
}

/// The peak error of `G·G†` against a pure delay that the default series and preview
/// lengths guarantee: `max_ω |G·G†(e^{jω}) e^{jω·preview} − 1| ≤ 1e-3`.
pub const SERIES_ACCURACY: f64 = 1e-3;

/// Coefficients computed to bound a series' tail: four times the longest series allowed.
const TAIL_TERMS: usize = 4 * crate::limits::MAX_SERIES_LENGTH;

/// What the neglected part of the series of `1/Bu` weighs: `Σ_{k≥N} |cₖ|` for every `N`
/// up to the limit, the partial sums `Σ_{k<N} cₖ`, the exact sum, and
/// `M = |k₀|·Π(1 + |zᵢ|) ≥ max_ω |k₀ Bu(e^{jω})|`.
struct Tail {
    neglected: Vec<f64>,
    partial: Vec<f64>,
    exact: f64,
    m: f64,
}

impl Tail {
    fn of(zeros: &[Complex64]) -> Tail {
        let (c, exact) = anticausal_series(zeros, TAIL_TERMS);
        // Beyond the computed terms the series decays at least as fast as ρ⁻ᵏ, ρ the
        // smallest |zᵢ|; the last term times ρ/(ρ − 1) covers the rest (generously for a
        // cluster, whose polynomial factor the ample count outlasts).
        let rho = zeros.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
        let last = c.last().map_or(0.0, |v| v.abs());
        let beyond = if zeros.is_empty() || last == 0.0 {
            0.0
        } else if rho > 1.0 {
            last * rho / (rho - 1.0) * TAIL_TERMS as f64
        } else {
            f64::INFINITY
        };
        let mut tail = vec![0.0; c.len() + 1];
        tail[c.len()] = beyond;
        for k in (0..c.len()).rev() {
            tail[k] = tail[k + 1] + c[k].abs();
        }
        let mut partial = vec![0.0; c.len() + 1];
        for k in 0..c.len() {
            partial[k + 1] = partial[k] + c[k];
        }
        let m = zeros.iter().map(|z| (1.0 + z.norm()) / z.norm()).product();
        Tail {
            neglected: tail,
            partial,
            exact,
            m,
        }
    }
}

/// A bound on the truncated series' tracking error with `n` terms (DC-corrected by
/// `r = Σcₖ / Σ_{k<N} cₖ`): with `F − F_N` the neglected terms,
/// `|G·G† e^{jω·preview} − 1| = |r(1 − k₀ Bu Σ_{k≥N} cₖ e^{−jωk}) − 1|
///  ≤ |r − 1| + |r|·M·Σ_{k≥N}|cₖ|`.
pub fn series_bound(zeros: &[Complex64], n: usize) -> f64 {
    series_bound_of(&Tail::of(zeros), n)
}

fn series_bound_of(t: &Tail, n: usize) -> f64 {
    let Some(&head) = t.partial.get(n) else {
        return f64::INFINITY;
    };
    if head == 0.0 {
        return f64::INFINITY;
    }
    let r = t.exact / head;
    (r - 1.0).abs() + r.abs() * t.m * t.neglected[n]
}

/// A bound on the preview inversion's tracking error with `p` samples: the tail moved
/// onto the last tap, `|G·G† e^{jω·preview} − 1| ≤ 2·M·Σ_{k≥P}|cₖ|`.
pub fn preview_bound(zeros: &[Complex64], p: usize) -> f64 {
    preview_bound_of(&Tail::of(zeros), p)
}

fn preview_bound_of(t: &Tail, p: usize) -> f64 {
    t.neglected
        .get(p)
        .map_or(f64::INFINITY, |tail| 2.0 * t.m * tail)
}

/// The shortest length (from 1 to the limit) whose bound meets [`SERIES_ACCURACY`], or
/// the limit when none does; with its bound.
fn shortest(bound: impl Fn(usize) -> f64) -> (usize, f64) {
    let max = crate::limits::MAX_SERIES_LENGTH;
    (1..=max)
        .map(|n| (n, bound(n)))
        .find(|(_, b)| *b <= SERIES_ACCURACY)
        .unwrap_or_else(|| (max, bound(max)))
}

/// The default number of terms of the truncated series for these uninvertible zeros.
pub fn default_series_terms(zeros: &[Complex64]) -> (usize, f64) {
    let t = Tail::of(zeros);
    shortest(|n| series_bound_of(&t, n))
}

/// The default preview of the preview inversion for these uninvertible zeros.
pub fn default_preview_samples(zeros: &[Complex64]) -> (usize, f64) {
    let t = Tail::of(zeros);
    shortest(|p| preview_bound_of(&t, p))
}

/// The truncated-series inverse with `terms` terms (Gross & Tomizuka 1994), or the
/// default length when `None`.
pub fn truncated_series(
    g: &Zpk,
    p: &Partition,
    what: &str,
    terms: Option<usize>,
) -> Result<Inverse> {
    let asked = Method::TruncatedSeries { terms };
    check_bu_at_one(p, what, &asked.name())?;
    check_outside(asked, p, what)?;
    let terms = terms.unwrap_or_else(|| default_series_terms(&p.uninvertible).0);
    let method = Method::TruncatedSeries { terms: Some(terms) };
    check_bu_at_one(p, what, &method.name())?;
    check_outside(method, p, what)?;
    if terms == 0 {
        return Err(undefined(method, what, "it needs at least one term".into()));
    }
    let (mut c, exact) = anticausal_series(&p.uninvertible, terms);
    // DC gain corrected: the truncated sum scaled to the exact one.
    let sum: f64 = c.iter().sum();
    if sum == 0.0 || !sum.is_finite() {
        return Err(undefined(
            method,
            what,
            "the truncated series sums to zero".into(),
        ));
    }
    for v in &mut c {
        *v *= exact / sum;
    }
    Ok(series_inverse(g, p, method, &c))
}

/// The preview-based stable inversion with `samples` of preview, or the default length
/// when `None`.
pub fn preview_inversion(
    g: &Zpk,
    p: &Partition,
    what: &str,
    samples: Option<usize>,
) -> Result<Inverse> {
    let asked = Method::Preview { samples };
    check_bu_at_one(p, what, &asked.name())?;
    check_outside(asked, p, what)?;
    let samples = samples.unwrap_or_else(|| default_preview_samples(&p.uninvertible).0);
    let method = Method::Preview {
        samples: Some(samples),
    };
    let (mut c, exact) = anticausal_series(&p.uninvertible, samples + 1);
    // The backward recursion's boundary condition: beyond the preview yd stays put, so
    // the rest of the series lands on the last tap.
    let head: f64 = c[..samples].iter().sum();
    c[samples] = exact - head;
    Ok(series_inverse(g, p, method, &c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inverse::DEFAULT_UNINVERTIBLE_RADIUS;

    fn plant() -> Zpk {
        let z = Complex64::new(-0.911, 0.556);
        Zpk::new(
            vec![
                z,
                z.conj(),
                Complex64::new(1.8, 0.0),
                Complex64::new(0.3, 0.0),
            ],
            vec![
                Complex64::new(0.9, 0.1),
                Complex64::new(0.9, -0.1),
                Complex64::new(0.5, 0.0),
            ],
            0.2,
            2,
        )
    }

    #[test]
    fn series_coefficients_expand_the_inverse() {
        // 1/(1 − p/2) = Σ 2⁻ᵏ pᵏ.
        let (c, exact) = anticausal_series(&[Complex64::new(2.0, 0.0)], 5);
        assert_eq!(c, vec![1.0, 0.5, 0.25, 0.125, 0.0625]);
        assert!((exact - 2.0).abs() < 1e-15);
    }

    #[test]
    fn every_method_has_unit_dc_tracking() {
        let g = plant();
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        for inv in [
            npz_ignore(&g, &p, "g").unwrap(),
            zmetc(&g, &p, "g").unwrap(),
            truncated_series(&g, &p, "g", Some(6)).unwrap(),
            preview_inversion(&g, &p, "g", Some(6)).unwrap(),
        ] {
            let dc = g.dc_gain() * inv.filter.dc_gain();
            assert!((dc - 1.0).abs() < 1e-12, "{:?}: {dc}", inv.method);
            assert!((inv.residual.dc_gain() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn undefined_cases_are_named() {
        let g = Zpk::new(
            vec![Complex64::new(-1.0, 0.0)],
            vec![Complex64::new(0.5, 0.0)],
            1.0,
            1,
        );
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        for e in [
            zmetc(&g, &p, "the plant").unwrap_err(),
            truncated_series(&g, &p, "the plant", Some(4)).unwrap_err(),
            preview_inversion(&g, &p, "the plant", Some(4)).unwrap_err(),
        ] {
            let s = e.to_string();
            assert!(s.contains("is on the unit circle"), "{s}");
        }
        // A widened radius catches a zero inside the circle: ZMETC is undefined there.
        let g = Zpk::new(
            vec![Complex64::new(0.995, 0.0)],
            vec![Complex64::new(0.5, 0.0)],
            1.0,
            1,
        );
        let p = Partition::of(&g, 0.99);
        assert!(
            zmetc(&g, &p, "g")
                .unwrap_err()
                .to_string()
                .contains("inside the unit circle")
        );
        // Bu(1) = 0 is undefined for every method.
        let g = Zpk::new(vec![Complex64::new(1.0, 0.0)], vec![], 1.0, 1);
        let p = Partition::of(&g, DEFAULT_UNINVERTIBLE_RADIUS);
        assert!(matches!(
            npz_ignore(&g, &p, "g"),
            Err(Error::ZeroAtOne { .. })
        ));
    }
}
