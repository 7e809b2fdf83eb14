//! Cascaded sections: the realization every simulation runs through, well conditioned at
//! any sample rate.
//!
//! A factored model `k · q^d · Π(1 − zᵢq)/Π(1 − pⱼq)` is grouped into real sections, each
//! with unit feedthrough, `y = x + c·s`, its states `s` driven by its input:
//!
//! - a complex pole pair `a ± jb` in *coupled form*, `s⁺ = [[a, −b], [b, a]]·s + [x, 0]`,
//!   with two zeros `z₁, z₂`: `y = x + γ₁s₁ + γ₂s₂`, `γ₁ = (a − z₁) + (a − z₂)`,
//!   `γ₂ = ((z₁ − a)(z₂ − a) − b²)/b`;
//! - a real pole `p` with a zero `z`: `s⁺ = p·s + x`, `y = x + (p − z)·s`;
//! - leftover zeros as a short FIR, `y = x + c₁x₋₁ + c₂x₋₂`.
//!
//! Every coefficient is a pole's own coordinate or a difference of a pole and a zero taken
//! from their values, never a sum that cancels: a transposed-direct-form biquad stores a
//! pole pair near z = 1 as `1 − 2r cos θ q + r² q²` and loses `1/θ²` of its digits (at
//! 100 kHz a step response of a rigid body with 30/300/3000 Hz modes was off by 4e-10;
//! here by 2e-13, `tests/numerics.rs`). Poles closest to the unit circle come first, each
//! with its nearest zeros, which keeps the intermediate signals small. With unit
//! feedthrough in every section the cascade's direct feedthrough is exactly the gain `k`
//! and its free response is the sum of the sections' own, which makes the closed-loop
//! algebra (and an algebraic loop, when `d = 0`) cheap.

use num_complex::Complex64;

use super::{roots::pair_conjugates, zpk::Zpk};

/// One section with unit feedthrough, `y = x + free(s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// A complex pole pair `a ± jb` (coupled form) with two zeros.
    Coupled {
        /// Real part of the pole.
        a: f64,
        /// Imaginary part of the pole (positive).
        b: f64,
        /// `γ₁`.
        g1: f64,
        /// `γ₂`.
        g2: f64,
    },
    /// A real pole `p` with a zero `z` (`k = p − z`; no zero is `z = 0`).
    Real {
        /// The pole.
        p: f64,
        /// `p − z`.
        k: f64,
    },
    /// Zeros without poles: `1 + c₁q + c₂q²`.
    Fir {
        /// `c₁`.
        c1: f64,
        /// `c₂`.
        c2: f64,
    },
}

impl Section {
    /// The section as a state space `(A, B, C)` with `D = 1` (its states as the cascade
    /// keeps them; a real section has one).
    pub fn matrices(&self) -> ([f64; 4], [f64; 2], [f64; 2], usize) {
        match *self {
            Section::Coupled { a, b, g1, g2 } => ([a, -b, b, a], [1.0, 0.0], [g1, g2], 2),
            Section::Real { p, k } => ([p, 0.0, 0.0, 0.0], [1.0, 0.0], [k, 0.0], 1),
            Section::Fir { c1, c2 } => ([0.0, 0.0, 1.0, 0.0], [1.0, 0.0], [c1, c2], 2),
        }
    }

    fn rank(&self) -> u8 {
        match self {
            Section::Coupled { .. } => 0,
            Section::Real { .. } => 1,
            Section::Fir { .. } => 2,
        }
    }
}

/// The states of a cascade, one block per kind of section.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CascadeState {
    coupled: Vec<[f64; 2]>,
    real: Vec<f64>,
    fir: Vec<[f64; 2]>,
}

/// One section's step with its input `v = x + F` one addition from the cascade's input
/// `x` (`F`, the free responses of the sections before it, runs ahead from the states):
/// shared by [`Sections::step_fused`] and every loop kernel built on it, so that they give
/// the same bits. `mul_add` rounds once, exactly, on every processor (an instruction
/// where there is one, software elsewhere), so the bits never depend on the processor.
#[allow(
    clippy::inline_always,
    reason = "inlined into the loop kernel's instruction-set dispatch (seek::closed_loop)"
)]
pub mod fused {
    /// A coupled section in the loop's coordinates, `[a, b², γ₁, γ₂b]`
    /// ([`Sections::scaled_coupled_coefficients`]): its free response added to `free`, its
    /// states advanced by its input `x + free` (before the addition). The second state is
    /// kept divided by `b` (`s̃₂ = s₂/b`), which turns the rotation
    /// `[[a, −b], [b, a]]` into `[[a, −b²], [1, a]]` and `γ₂s₂` into `(γ₂b)·s̃₂`: the
    /// unit entry saves a multiplication a section a sample. The scaling is diagonal, so
    /// every product rounds as its unscaled one does (`b·s₂` is `b²·s̃₂`), and the pole
    /// pair is `a ± jb` to the rounding of `b²` (tests/numerics.rs checks the loop against
    /// 192 bits).
    #[inline(always)]
    pub fn coupled(q: &[f64; 4], s: &mut [f64; 2], x: f64, free: &mut f64) {
        let [a, b2, g1, g2b] = *q;
        // The rotation from the states alone, then the free responses before it: one
        // addition from `free` (the previous sections' states) to this section's state.
        let rest = a.mul_add(s[0], -b2 * s[1]) + *free;
        *free += g1.mul_add(s[0], g2b * s[1]);
        s[1] = a.mul_add(s[1], s[0]);
        s[0] = rest + x;
    }

    /// A real section `[p, p − z]`.
    #[inline(always)]
    pub fn real(q: &[f64; 2], s: &mut f64, x: f64, free: &mut f64) {
        let rest = q[0].mul_add(*s, *free);
        *free += q[1] * *s;
        *s = rest + x;
    }

    /// An FIR section `[c₁, c₂]`.
    #[inline(always)]
    pub fn fir(q: &[f64; 2], s: &mut [f64; 2], x: f64, free: &mut f64) {
        let v = x + *free;
        *free += q[0].mul_add(s[0], q[1] * s[1]);
        s[1] = s[0];
        s[0] = v;
    }
}

/// `k · q^d · Π sections`: a cascade realization of a [`Zpk`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sections {
    /// Input gain `k`.
    pub gain: f64,
    /// Input delay `d` in samples.
    pub delay: usize,
    /// The sections, run in order: the coupled ones, then the real, then the FIR ones
    /// (each group in the order of its poles' nearness to the unit circle), so that the
    /// inner loops run over three slices without a branch per sample.
    pub sections: Vec<Section>,
    coupled: Vec<[f64; 4]>,
    /// `[a, b², γ₁, γ₂b]` ([`fused::coupled`]).
    coupled_scaled: Vec<[f64; 4]>,
    real: Vec<[f64; 2]>,
    fir: Vec<[f64; 2]>,
}

/// The zero (or zero pair) nearest `p` among `zeros`, removed from them.
fn take_nearest(zeros: &mut Vec<Complex64>, p: Complex64) -> Option<Complex64> {
    let i = zeros
        .iter()
        .enumerate()
        .min_by(|(_, a), (_, b)| (**a - p).norm().total_cmp(&(**b - p).norm()))
        .map(|(i, _)| i)?;
    Some(zeros.swap_remove(i))
}

/// The section of a complex pole pair `p, p̄` with zeros `z₁, z₂` (either conjugates or
/// two reals; a missing zero is `0`).
fn coupled(p: Complex64, z1: Complex64, z2: Complex64) -> Section {
    let (a, b) = (p.re, p.im);
    let g1 = ((Complex64::new(a, 0.0) - z1) + (Complex64::new(a, 0.0) - z2)).re;
    let g2 = (((z1 - a) * (z2 - a)).re - b * b) / b;
    Section::Coupled { a, b, g1, g2 }
}

impl Sections {
    /// The cascade realization of `g`: poles closest to the unit circle first, each with
    /// its nearest zeros.
    pub fn from_zpk(g: &Zpk) -> Self {
        let poles = pair_conjugates(&g.poles);
        let zeros = pair_conjugates(&g.zeros);
        // Zero "units": a real zero, or the upper member of a conjugate pair.
        let mut real_zeros: Vec<Complex64> =
            zeros.iter().copied().filter(|z| z.im == 0.0).collect();
        let mut pair_zeros: Vec<Complex64> = zeros.iter().copied().filter(|z| z.im > 0.0).collect();
        let mut units: Vec<Complex64> = poles.iter().copied().filter(|p| p.im >= 0.0).collect();
        units.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let mut sections = Vec::with_capacity(units.len() + zeros.len() / 2);
        let zero = Complex64::new(0.0, 0.0);
        for p in units {
            if p.im > 0.0 {
                // The nearer of: the nearest conjugate zero pair, or the two nearest reals.
                let pair = pair_zeros
                    .iter()
                    .map(|z| (z - p).norm())
                    .fold(f64::INFINITY, f64::min);
                let real = real_zeros
                    .iter()
                    .map(|z| (z - p).norm())
                    .fold(f64::INFINITY, f64::min);
                let section = if pair <= real && pair.is_finite() {
                    let z = take_nearest(&mut pair_zeros, p).unwrap_or(zero);
                    coupled(p, z, z.conj())
                } else {
                    let z1 = take_nearest(&mut real_zeros, p).unwrap_or(zero);
                    let z2 = take_nearest(&mut real_zeros, p).unwrap_or(zero);
                    coupled(p, z1, z2)
                };
                sections.push(section);
            } else {
                let z = take_nearest(&mut real_zeros, p).unwrap_or(zero);
                sections.push(Section::Real {
                    p: p.re,
                    k: p.re - z.re,
                });
            }
        }
        // Leftover zeros become FIR sections, two roots at a time.
        for z in pair_zeros {
            sections.push(Section::Fir {
                c1: -2.0 * z.re,
                c2: z.norm_sqr(),
            });
        }
        for ch in real_zeros.chunks(2) {
            sections.push(match *ch {
                [z1, z2] => Section::Fir {
                    c1: -(z1.re + z2.re),
                    c2: z1.re * z2.re,
                },
                [z] => Section::Fir { c1: -z.re, c2: 0.0 },
                _ => continue,
            });
        }
        Self::from_sections(g.gain, g.delay, sections)
    }

    /// A cascade of `sections` (stably sorted by kind) behind gain and delay.
    pub fn from_sections(gain: f64, delay: usize, mut sections: Vec<Section>) -> Self {
        sections.sort_by_key(Section::rank);
        let mut out = Self {
            gain,
            delay,
            sections: Vec::new(),
            coupled: Vec::new(),
            coupled_scaled: Vec::new(),
            real: Vec::new(),
            fir: Vec::new(),
        };
        for s in &sections {
            match *s {
                Section::Coupled { a, b, g1, g2 } => {
                    out.coupled.push([a, b, g1, g2]);
                    // A subnormal product (b² for b < 1.5e-154: the term it scales is
                    // b·s₂) is flushed to 0, so that no sample runs on subnormals; NaN
                    // and infinity stay what they are.
                    let flush = |v: f64| if v.is_subnormal() { 0.0 } else { v };
                    out.coupled_scaled
                        .push([a, flush(b * b), g1, flush(g2 * b)]);
                }
                Section::Real { p, k } => out.real.push([p, k]),
                Section::Fir { c1, c2 } => out.fir.push([c1, c2]),
            }
        }
        out.sections = sections;
        out
    }

    /// A cascade state at rest.
    pub fn state(&self) -> CascadeState {
        CascadeState {
            coupled: vec![[0.0; 2]; self.coupled.len()],
            real: vec![0.0; self.real.len()],
            fir: vec![[0.0; 2]; self.fir.len()],
        }
    }

    /// The free response of the sections (the output less their input), from the states
    /// before the step.
    #[inline]
    pub fn free(&self, st: &CascadeState) -> f64 {
        let c: f64 = self
            .coupled
            .iter()
            .zip(&st.coupled)
            .map(|(q, s)| q[2] * s[0] + q[3] * s[1])
            .sum();
        let r: f64 = self.real.iter().zip(&st.real).map(|(q, s)| q[1] * s).sum();
        let f: f64 = self
            .fir
            .iter()
            .zip(&st.fir)
            .map(|(q, s)| q[0] * s[0] + q[1] * s[1])
            .sum();
        c + r + f
    }

    /// One sample through the sections (not the gain or delay): the output, the states
    /// advanced.
    #[inline]
    pub fn step(&self, st: &mut CascadeState, x: f64) -> f64 {
        let mut v = x;
        for (q, s) in self.coupled.iter().zip(st.coupled.iter_mut()) {
            let [a, b, g1, g2] = *q;
            let y = v + g1 * s[0] + g2 * s[1];
            let s0 = a * s[0] - b * s[1] + v;
            s[1] = b * s[0] + a * s[1];
            s[0] = s0;
            v = y;
        }
        for (q, s) in self.real.iter().zip(st.real.iter_mut()) {
            let y = v + q[1] * *s;
            *s = q[0] * *s + v;
            v = y;
        }
        for (q, s) in self.fir.iter().zip(st.fir.iter_mut()) {
            let y = v + q[0] * s[0] + q[1] * s[1];
            s[1] = s[0];
            s[0] = v;
            v = y;
        }
        v
    }

    /// The coupled sections' coefficients `[a, b, γ₁, γ₂]`, in cascade order.
    pub fn coupled_coefficients(&self) -> &[[f64; 4]] {
        &self.coupled
    }

    /// The coupled sections' coefficients in the loop kernel's coordinates,
    /// `[a, b², γ₁, γ₂b]` ([`fused::coupled`]), in cascade order.
    pub fn scaled_coupled_coefficients(&self) -> &[[f64; 4]] {
        &self.coupled_scaled
    }

    /// The real sections' coefficients `[p, p − z]`, in cascade order (after the coupled).
    pub fn real_coefficients(&self) -> &[[f64; 2]] {
        &self.real
    }

    /// The FIR sections' coefficients `[c₁, c₂]`, last in the cascade.
    pub fn fir_coefficients(&self) -> &[[f64; 2]] {
        &self.fir
    }

    /// One sample through the gain and the sections, the way the loop kernel wants it
    /// ([`fused`]): the output `k·z + (Σᵢ fᵢ + bias)`, section `i`'s input
    /// `k·z + Σ_{j<i} f_j` (`fᵢ` the free response of section `i`, from its states before
    /// the step). The same realization as [`Sections::step`] (its states too, but for a
    /// coupled section's second, kept divided by `b`: [`fused::coupled`]), with the sums
    /// associated so that the input is one addition from every section and from the
    /// output; the two agree to rounding, not bit for bit.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the loop kernel's dispatch"
    )]
    #[inline(always)]
    pub fn step_fused(&self, st: &mut CascadeState, z: f64, bias: f64) -> f64 {
        let x = self.gain * z;
        x + (self.sections_fused(st, x) + bias)
    }

    /// [`Sections::step_fused`] with the gain applied last: the output
    /// `k·(z + Σᵢ fᵢ) + bias` (one rounding, `mul_add`), section `i`'s input
    /// `z + Σ_{j<i} f_j`. The states are those of [`Sections::step_fused`] divided by `k`
    /// (the gain moved from the cascade's input to its output), which saves the loop one
    /// multiplication a sample where the bias is added anyway (the compensator's `u_ff`).
    #[allow(
        clippy::inline_always,
        reason = "inlined into the loop kernel's dispatch"
    )]
    #[inline(always)]
    pub fn step_fused_gain_last(&self, st: &mut CascadeState, z: f64, bias: f64) -> f64 {
        self.gain.mul_add(z + self.sections_fused(st, z), bias)
    }

    /// Every section stepped with input `x` plus the free responses before it
    /// ([`fused`]); returns the free responses' sum.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the loop kernel's dispatch"
    )]
    #[inline(always)]
    fn sections_fused(&self, st: &mut CascadeState, x: f64) -> f64 {
        // −0 + f = f exactly (for f = ±0 too), so the first section's addition folds away.
        let mut free = -0.0;
        for (q, s) in self.coupled_scaled.iter().zip(st.coupled.iter_mut()) {
            fused::coupled(q, s, x, &mut free);
        }
        for (q, s) in self.real.iter().zip(st.real.iter_mut()) {
            fused::real(q, s, x, &mut free);
        }
        for (q, s) in self.fir.iter().zip(st.fir.iter_mut()) {
            fused::fir(q, s, x, &mut free);
        }
        free
    }

    /// Number of states of the realization ([`super::Ss::from_sections`]'s order): the
    /// delay's and each section's.
    pub fn states(&self) -> usize {
        self.delay + self.sections.iter().map(|s| s.matrices().3).sum::<usize>()
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.sections.len()
    }

    /// True for a pure gain and delay.
    pub fn is_empty(&self) -> bool {
        self.sections.is_empty()
    }

    /// Filter a whole signal from rest: `y = k q^d Π sections · x`. `y` must be as long
    /// as `x`. Runs one section at a time over the whole signal (cache friendly).
    pub fn filter_into(&self, x: &[f64], y: &mut [f64]) {
        let n = x.len().min(y.len());
        let d = self.delay.min(n);
        y[..d].fill(0.0);
        for (yk, &xk) in y[d..n].iter_mut().zip(x) {
            *yk = self.gain * xk;
        }
        for section in &self.sections {
            let one = Self::from_sections(1.0, 0, vec![*section]);
            let mut st = one.state();
            for v in &mut y[d..n] {
                *v = one.step(&mut st, *v);
            }
        }
    }

    /// Filter a whole signal from rest into a new vector.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        self.filter_into(x, &mut y);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::tf::Tf;

    /// Direct-form difference equation, for comparison on well-conditioned models.
    fn direct_form(tf: &Tf, x: &[f64]) -> Vec<f64> {
        let b = tf.delayed_num();
        let a = tf.den();
        let mut y = vec![0.0; x.len()];
        for k in 0..x.len() {
            let mut acc = 0.0;
            for (i, &bi) in b.coeffs().iter().enumerate() {
                if k >= i {
                    acc += bi * x[k - i];
                }
            }
            for (i, &ai) in a.coeffs().iter().enumerate().skip(1) {
                if k >= i {
                    acc -= ai * y[k - i];
                }
            }
            y[k] = acc;
        }
        y
    }

    #[test]
    fn cascade_matches_direct_form() {
        let g = Zpk::new(
            vec![
                Complex64::new(-0.9, 0.3),
                Complex64::new(-0.9, -0.3),
                Complex64::new(0.4, 0.0),
                Complex64::new(-2.0, 0.0),
                Complex64::new(1.3, 0.0),
            ],
            vec![
                Complex64::new(0.95, 0.1),
                Complex64::new(0.95, -0.1),
                Complex64::new(0.7, 0.0),
            ],
            0.3,
            2,
        );
        let s = Sections::from_zpk(&g);
        let x: Vec<f64> = (0..200).map(|k| f64::from((k * 7919) % 13) - 6.0).collect();
        let y = s.filter(&x);
        let want = direct_form(&g.to_tf(), &x);
        let peak = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in y.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-12 * peak, "{a} vs {b}");
        }
    }

    #[test]
    fn pure_gain_and_delay() {
        let s = Sections::from_zpk(&Zpk::new(vec![], vec![], 2.0, 3));
        assert!(s.is_empty());
        assert_eq!(
            s.filter(&[1.0, 2.0, 3.0, 4.0, 5.0]),
            vec![0.0, 0.0, 0.0, 2.0, 4.0]
        );
    }
}
