//! The step response's tail as its exact modal sum: the bound that lets a sweep
//! simulate only as far as its settle times need (a certified short horizon).
//!
//! Past the delays the unit-step response of `G = y/yd` is exactly
//!
//! ```text
//! S(m) = G(1) + Σᵢ cᵢ pᵢᵐ,     cᵢ = Res_{pᵢ} G(z)/(z − 1),    m ≥ M₀
//! ```
//!
//! over `G`'s simple poles (`M₀` the order of its pole at `z = 0`). Both architectures
//! have the form `G = HCL·A + P/(1 + PC)·B` (PI: `A = q^n`, the preview, `B = Po†`; CLI:
//! `A = Po·Po†`, `B = Po†`), so the residues come from the loop's own zeros and poles:
//!
//! ```text
//! closed-loop pole p (L = PC = −1 there):  Res HCL = 1 / (L'/L)(p)
//!                                           c = Res HCL · (A(p) + B(p)/C(p)) / (p − 1)
//! pole q of A or B:  c = (HCL(q)·Res A(q) + P/(1 + PC)(q)·Res B(q)) / (q − 1)
//! ```
//!
//! A compensator zero is a pole of CLI's simulated filter `Po†/C` but not of `G` (the
//! loop cancels it exactly), so it costs nothing here; the rule's horizon waits for it
//! to decay 10¹⁰-fold. The bound `|S(m) − 1| ≤ |G(1) − 1| + Σ |cᵢ| |pᵢ|ᵐ` is
//! non-increasing in `m`. Clustered poles (whose residues are huge and cancel), a pole at
//! the origin of the loop, or anything not finite: no modal sum, the rule's horizon.

use num_complex::Complex64;

use crate::lti::{Filter, Zpk};

/// Poles closer than this (relative) are a cluster: no modal sum.
const CLUSTER_TOL: f64 = 1e-6;
/// A realization's poles at the origin are found within this radius (a root of
/// multiplicity `k` at 0 comes out of an eigensolver within about `ε^(1/k)`); every
/// other pole must lie outside it.
const ORIGIN_TOL: f64 = 1e-4;
/// Relative margin on every residue: its rounding, for poles separated by at least
/// [`CLUSTER_TOL`] and accurate to a few ulps, is below 1e-9.
const RESIDUE_MARGIN: f64 = 1e-6;
/// Absolute margin on every residue, per unit of the largest.
const RESIDUE_FLOOR: f64 = 1e-12;

/// Which signal's step response: the plant output `y` or the plant input `u`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// `y/yd = HCL·A + P/(1 + PC)·B`.
    Y,
    /// `u/yd = C/(1 + PC)·A + 1/(1 + PC)·B`.
    U,
}

/// The step response's modal sum past its delays.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalTail {
    /// `G(1)`.
    dc: Complex64,
    /// `(cᵢ, pᵢ)`.
    modes: Vec<(Complex64, Complex64)>,
    /// `(|cᵢ|` with its margins`, |pᵢ|)`.
    terms: Vec<(f64, f64)>,
    /// `M₀`: the sum holds for `m ≥ M₀`.
    from: usize,
}

impl ModalTail {
    /// The modal sum of the step response of `output` (`G = HCL·A + P/(1 + PC)·B` for
    /// `y`) for the loop of `plant` and `comp` whose closed-loop poles are `poles`; `None`
    /// where it cannot be trusted (see the module docs).
    pub fn new(
        output: Output,
        plant: &Zpk,
        comp: &Zpk,
        poles: &[Complex64],
        a: &Filter,
        b: &Filter,
    ) -> Option<Self> {
        let poles = nonzero_roots(plant, comp, poles)?;
        let poles = &poles[..];
        let filter_poles = merged_poles(a, b)?;
        let all: Vec<Complex64> = poles
            .iter()
            .copied()
            .chain(filter_poles.iter().map(|f| f.0))
            .collect();
        if clustered(&all) {
            return None;
        }
        let mut modes: Vec<(Complex64, Complex64)> = Vec::with_capacity(all.len());
        for &p in poles {
            // A real loop's residue at p̄ is the conjugate of that at p.
            let partner = modes.iter().find(|m| p.im < 0.0 && m.1 == p.conj());
            if let Some(&(c, _)) = partner {
                modes.push((c.conj(), p));
                continue;
            }
            // Res HCL = 1/(L'/L)(p); Res 1/(1 + PC) = −Res HCL.
            let res_hcl = (log_derivative(plant, p) + log_derivative(comp, p)).inv();
            let (a_p, b_p, c_p) = (filter_at(a, p), filter_at(b, p), zpk_at(comp, p));
            let res = match output {
                Output::Y => res_hcl * (a_p + b_p / c_p),
                Output::U => -res_hcl * (c_p * a_p + b_p),
            };
            modes.push((res / (p - 1.0), p));
        }
        let pick = |[t, ps, s, cs]: [Complex64; 4]| match output {
            Output::Y => (t, ps),
            Output::U => (cs, s),
        };
        for &(q, ra, rb) in &filter_poles {
            let (x, y) = pick(loop_parts(plant, comp, q)?);
            modes.push(((x * ra + y * rb) / (q - 1.0), q));
        }
        let one = Complex64::new(1.0, 0.0);
        let (x, y) = pick(loop_parts(plant, comp, one)?);
        let dc = x * a.eval_z(one) + y * b.eval_z(one);
        let finite = |z: Complex64| z.re.is_finite() && z.im.is_finite();
        if !finite(dc) || modes.iter().any(|&(c, _)| !finite(c)) {
            return None;
        }
        let scale = modes
            .iter()
            .map(|m| m.0.norm_sqr().sqrt())
            .fold(1.0_f64, f64::max);
        let terms = modes
            .iter()
            .map(|&(c, p)| {
                (
                    c.norm_sqr().sqrt() * (1.0 + RESIDUE_MARGIN) + RESIDUE_FLOOR * scale,
                    p.norm_sqr().sqrt(),
                )
            })
            .collect();
        Some(Self {
            dc,
            modes,
            terms,
            // HCL has no pole at the origin, P/(1 + PC) at most P's.
            from: origin_order(a)
                .max(origin_order(b) + origin_order(&Filter::from_zpk(plant.clone()))),
        })
    }

    /// `G(1)` of `output` alone (the final value of its step response), without the
    /// residues [`ModalTail::new`] also computes; `None` where it is not finite.
    pub fn dc_gain(output: Output, plant: &Zpk, comp: &Zpk, a: &Filter, b: &Filter) -> Option<f64> {
        let one = Complex64::new(1.0, 0.0);
        let [t, ps, s, cs] = loop_parts(plant, comp, one)?;
        let (x, y) = match output {
            Output::Y => (t, ps),
            Output::U => (cs, s),
        };
        let dc = x * a.eval_z(one) + y * b.eval_z(one);
        (dc.re.is_finite() && dc.im.is_finite()).then_some(dc.re)
    }

    /// The modes `(cᵢ, pᵢ)`: `S(m) = G(1) + Σ cᵢ pᵢᵐ` for `m ≥ M₀`.
    pub fn modes(&self) -> &[(Complex64, Complex64)] {
        &self.modes
    }

    /// `M₀`: the sum holds for `m ≥ M₀`.
    pub fn valid_from(&self) -> usize {
        self.from
    }

    /// The bound on `|S(m′) − 1|` for every `m′ ≥ m` (infinite before `M₀`).
    pub fn bound(&self, m: usize) -> f64 {
        (self.dc - 1.0).norm_sqr().sqrt() * (1.0 + RESIDUE_MARGIN) + self.transient(m)
    }

    /// The final value `S(∞) = G(1)`.
    pub fn final_value(&self) -> f64 {
        self.dc.re
    }

    /// The bound on `|S(m′) − S(∞)|` for every `m′ ≥ m` (infinite before `M₀`).
    pub fn transient(&self, m: usize) -> f64 {
        if m < self.from {
            return f64::INFINITY;
        }
        let m = i32::try_from(m).unwrap_or(i32::MAX);
        let modes: f64 = self.terms.iter().map(|&(c, r)| c * r.powi(m)).sum();
        modes * (1.0 + RESIDUE_MARGIN)
    }

    /// `S(m)` from the modal sum (`None` before `M₀`): the check against a simulation.
    pub fn value(&self, m: usize) -> Option<f64> {
        if m < self.from {
            return None;
        }
        let m = i32::try_from(m).ok()?;
        let s = self
            .modes
            .iter()
            .map(|&(c, p)| c * p.powi(m))
            .sum::<Complex64>()
            + self.dc;
        Some(s.re)
    }

    /// The first `m ≥ from` at which [`ModalTail::bound`] is at most `level`, `None`
    /// when that is beyond `limit`.
    pub fn first_below(&self, level: f64, from: usize, limit: usize) -> Option<usize> {
        first_at_most(|m| self.bound(m), level, from.max(self.from), limit)
    }
}

/// The first `m` in `[from, limit]` at which the non-increasing `bound(m)` is at most
/// `level` (a gallop, then a bisection), `None` when there is none.
pub fn first_at_most(
    bound: impl Fn(usize) -> f64,
    level: f64,
    from: usize,
    limit: usize,
) -> Option<usize> {
    if from > limit {
        return None;
    }
    if bound(from) <= level {
        return Some(from);
    }
    let (mut lo, mut step) = (from, 1usize);
    let mut hi = loop {
        let probe = lo.saturating_add(step).min(limit);
        if bound(probe) <= level {
            break probe;
        }
        if probe == limit {
            return None;
        }
        lo = probe;
        step = step.saturating_mul(2);
    };
    while lo + 1 < hi {
        let mid = lo + (hi - lo) / 2;
        if bound(mid) <= level {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The closed-loop poles that are roots of the characteristic polynomial
/// `χ(q) = A_P·C_D + q^(d_P + d_C)·B_P·C_N` (in `z`, its reciprocal roots): a realization of
/// the loop has `order − deg χ` more at the origin, which no transfer function of the loop
/// has as a pole. Those are the smallest; `None` when they are not clearly at the origin
/// (below [`ORIGIN_TOL`], the rest above it) or a pole is on or outside the unit circle.
fn nonzero_roots(plant: &Zpk, comp: &Zpk, poles: &[Complex64]) -> Option<Vec<Complex64>> {
    let nonzero = |v: &[Complex64]| v.iter().filter(|p| p.norm_sqr().sqrt() > 0.0).count();
    let lead = |v: &[Complex64]| {
        v.iter()
            .filter(|p| p.norm_sqr().sqrt() > 0.0)
            .map(|p| -p)
            .product::<Complex64>()
    };
    let den = nonzero(&plant.poles) + nonzero(&comp.poles);
    let num = plant.delay + comp.delay + nonzero(&plant.zeros) + nonzero(&comp.zeros);
    let degree = if den == num {
        let a = lead(&plant.poles) * lead(&comp.poles);
        let b = lead(&plant.zeros) * lead(&comp.zeros) * plant.gain * comp.gain;
        if (a + b).norm_sqr().sqrt() <= 1e-9 * (a.norm_sqr().sqrt() + b.norm_sqr().sqrt()) {
            return None;
        }
        den
    } else {
        den.max(num)
    };
    let at_origin = poles.len().checked_sub(degree)?;
    let mut sorted = poles.to_vec();
    sorted.sort_by(|a, b| a.norm_sqr().sqrt().total_cmp(&b.norm_sqr().sqrt()));
    let (origin, rest) = sorted.split_at(at_origin);
    let clear = origin.iter().all(|p| p.norm_sqr().sqrt() < ORIGIN_TOL)
        && rest
            .iter()
            .all(|p| p.norm_sqr().sqrt() >= ORIGIN_TOL && p.norm_sqr().sqrt() < 1.0);
    clear.then(|| rest.to_vec())
}

/// The poles of `A` and `B` with each one's residues `(q, Res A(q), Res B(q))`, a pole
/// both share listed once; `None` when either has a repeated pole.
fn merged_poles(a: &Filter, b: &Filter) -> Option<Vec<(Complex64, Complex64, Complex64)>> {
    let zero = Complex64::new(0.0, 0.0);
    let mut out: Vec<(Complex64, Complex64, Complex64)> = Vec::new();
    for (f, which) in [(a, 0), (b, 1)] {
        let own: Vec<Complex64> = f
            .poles()
            .iter()
            .copied()
            .filter(|p| p.norm_sqr().sqrt() > 0.0)
            .collect();
        if clustered(&own) {
            return None;
        }
        for (j, &q) in f.poles().iter().enumerate() {
            if q.norm_sqr().sqrt() == 0.0 {
                continue;
            }
            let r = filter_residue(f, j);
            let same = out
                .iter_mut()
                .find(|e| (e.0 - q).norm_sqr().sqrt() <= 1e-12 * q.norm_sqr().sqrt());
            match (same, which) {
                (Some(e), 0) => e.1 += r,
                (Some(e), _) => e.2 += r,
                (None, 0) => out.push((q, r, zero)),
                (None, _) => out.push((q, zero, r)),
            }
        }
    }
    Some(out)
}

/// True when two of `poles` lie within [`CLUSTER_TOL`] (relative) of each other.
fn clustered(poles: &[Complex64]) -> bool {
    // In squares: `norm` is a careful `hypot`, and this runs for every member.
    let tol = CLUSTER_TOL * CLUSTER_TOL;
    poles.iter().enumerate().any(|(i, p)| {
        poles[i + 1..]
            .iter()
            .any(|q| (p - q).norm_sqr() < tol * p.norm_sqr().max(q.norm_sqr()).max(1e-6))
    })
}

/// The residue of a filter at its simple pole `poles[j]`: in `q = 1/z`,
/// `1/(1 − p q) = z/(z − p)`, so the rest of the filter times `p`.
fn filter_residue(f: &Filter, j: usize) -> Complex64 {
    let g = &f.zpk;
    let p = g.poles[j];
    let q = p.inv();
    let one = Complex64::new(1.0, 0.0);
    let mut r = Complex64::new(g.gain, 0.0) * q.powu(g.delay as u32);
    for z in &g.zeros {
        r *= one - z * q;
    }
    for (l, pl) in g.poles.iter().enumerate() {
        if l != j {
            r /= one - pl * q;
        }
    }
    r * p * f.fir.eval_complex(q)
}

/// `G(z)` for `G = k q^d Π(1 − zᵢ q)/Π(1 − pⱼ q)`, with one division.
fn zpk_at(g: &Zpk, z: Complex64) -> Complex64 {
    let q = z.inv();
    let one = Complex64::new(1.0, 0.0);
    let num: Complex64 = g.zeros.iter().map(|zi| one - zi * q).product();
    let den: Complex64 = g.poles.iter().map(|p| one - p * q).product();
    num / den * g.gain * q.powu(g.delay as u32)
}

/// A filter (its factored part and its FIR in `q`) at `z`.
fn filter_at(f: &Filter, z: Complex64) -> Complex64 {
    zpk_at(&f.zpk, z) * f.fir.eval_complex(z.inv())
}

/// `G'/G` at `z` for `G = k q^d Π(1 − zᵢ q)/Π(1 − pⱼ q)`:
/// `−d/z + Σ zᵢ/(z(z − zᵢ)) − Σ pⱼ/(z(z − pⱼ))`.
fn log_derivative(g: &Zpk, z: Complex64) -> Complex64 {
    let zeros: Complex64 = g.zeros.iter().map(|zi| zi / (z - zi)).sum();
    let poles: Complex64 = g.poles.iter().map(|p| p / (z - p)).sum();
    (zeros - poles - g.delay as f64) / z
}

/// `[HCL, P/(1 + PC), 1/(1 + PC), C/(1 + PC)]` at `z`, with their limits where `P` or
/// `C` has a pole there.
fn loop_parts(plant: &Zpk, comp: &Zpk, z: Complex64) -> Option<[Complex64; 4]> {
    let finite = |v: &Complex64| v.re.is_finite() && v.im.is_finite();
    let at_pole = |g: &Zpk| g.poles.contains(&z);
    let one = Complex64::new(1.0, 0.0);
    let zero = Complex64::new(0.0, 0.0);
    let out = match (at_pole(plant), at_pole(comp)) {
        (false, false) => {
            let (p, c) = (plant.eval_z(z), comp.eval_z(z));
            let s = (1.0 + p * c).inv();
            [p * c * s, p * s, s, c * s]
        }
        (true, false) => [one, comp.eval_z(z).inv(), zero, zero],
        (false, true) => [one, zero, zero, plant.eval_z(z).inv()],
        (true, true) => [one, zero, zero, zero],
    };
    out.iter().all(finite).then_some(out)
}

/// The order of a filter's pole at `z = 0`: its FIR's degree, its delay and its excess
/// of zeros over poles, and its poles at the origin.
fn origin_order(f: &Filter) -> usize {
    let g = &f.zpk;
    let at_origin = g
        .poles
        .iter()
        .filter(|p| p.norm_sqr().sqrt() == 0.0)
        .count();
    let excess = (g.delay + g.zeros.len()).saturating_sub(g.poles.len());
    f.fir.degree() + excess + at_origin
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Poly;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    /// A plant, a PI-lead compensator and a first-order "inverse": the modal sum equals
    /// the step response simulated sample by sample from `G`'s difference equation.
    #[test]
    fn the_modal_sum_is_the_step_response() {
        let plant = Zpk::new(
            vec![c(-0.8, 0.0)],
            vec![c(1.0, 0.0), c(0.6, 0.3), c(0.6, -0.3)],
            0.02,
            2,
        );
        let comp = Zpk::new(vec![c(0.95, 0.0)], vec![c(0.3, 0.0)], 2.5, 0);
        let poles = crate::seek::Loop::poles(&plant, &comp).unwrap_or_default();
        assert!(poles.iter().all(|p| p.norm() < 1.0), "{poles:?}");
        let b = Filter::from_zpk(Zpk::new(vec![c(0.5, 0.0)], vec![c(0.2, 0.0)], 1.5, 0));
        let a = Filter {
            zpk: Zpk::gain_only(1.0),
            fir: Poly::monomial(3),
        };
        let tail = ModalTail::new(Output::Y, &plant, &comp, &poles, &a, &b);
        let Some(tail) = tail else {
            panic!("a modal sum was expected")
        };
        // The independent computation: G evaluated on a circle, its impulse response
        // by the inverse DFT (G is analytic outside the poles' radius), summed.
        let n: usize = 4096;
        let radius = 1.0;
        let g: Vec<Complex64> = (0..n)
            .map(|k| {
                let z = Complex64::from_polar(radius, std::f64::consts::TAU * k as f64 / n as f64);
                let [t, ps, ..] = loop_parts(&plant, &comp, z).unwrap_or_default();
                t * a.eval_z(z) + ps * b.eval_z(z)
            })
            .collect();
        let mut s = 0.0;
        for m in 0..200_usize {
            let h: Complex64 = g
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    v * Complex64::from_polar(
                        1.0,
                        std::f64::consts::TAU * (k * m) as f64 / n as f64,
                    )
                })
                .sum::<Complex64>()
                / n as f64;
            s += h.re;
            if let Some(v) = tail.value(m) {
                assert!((v - s).abs() < 1e-9, "m = {m}: {v} vs {s}");
                assert!((s - 1.0).abs() <= tail.bound(m), "m = {m}");
            }
        }
        assert!(tail.valid_from() >= 3);
    }

    #[test]
    fn clustered_poles_give_no_modal_sum() {
        let plant = Zpk::new(vec![], vec![c(0.5, 0.0)], 0.3, 1);
        let comp = Zpk::gain_only(1.0);
        let b = Filter::from_zpk(Zpk::new(
            vec![],
            vec![c(0.3, 0.0), c(0.3 + 1e-9, 0.0)],
            1.0,
            0,
        ));
        let a = Filter::from_zpk(Zpk::gain_only(1.0));
        let poles = crate::seek::Loop::poles(&plant, &comp).unwrap_or_default();
        assert!(ModalTail::new(Output::Y, &plant, &comp, &poles, &a, &b).is_none());
        let b = Filter::from_zpk(Zpk::new(vec![], vec![c(0.3, 0.0)], 1.0, 0));
        assert!(ModalTail::new(Output::Y, &plant, &comp, &poles, &a, &b).is_some());
    }
}
