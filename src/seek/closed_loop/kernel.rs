//! The loop's sample recursion (`d ≥ 1`), built for speed. On the machines measured the
//! loop is bound by its instructions (the multiply and add units, the loads of the
//! coefficients) as much as by its latency, so
//!
//! - each sample runs through [`Sections::step_fused`]'s arithmetic for the plant and
//!   [`Sections::step_fused_gain_last`]'s for the compensator (`lti::sections::fused`):
//!   the input one addition from every section, the compensator's gain applied once,
//!   fused with the addition of `u_ff`;
//! - a loop of the small shapes real drives have (a plant of up to three coupled and
//!   three real sections, in nine shapes; a compensator of one, two or three real
//!   sections) is compiled for its exact shape, each shape its own function, so that
//!   every state lives in a register; any other runs the same arithmetic over the
//!   cascade's slices (the same bits, states in memory); two simulations side by side
//!   ([`simulate_pair`], the step responses of PI and CLI) run the same way;
//! - the plant's delay line lives in registers for `d = 1, 2` (the delays of real
//!   drives); a longer delay reads `u(k − d)` back from the output, written long before;
//! - the recursion is compiled, inlined, for x86-64-v3 (AVX2, FMA) where the processor
//!   has it ([`simulate`]); `mul_add` is exactly rounded either way, so the bits never
//!   depend on the processor or on the path (the tests compare them).

#![allow(
    clippy::inline_always,
    reason = "the recursion inlines into the instruction-set dispatch, or it is compiled for the baseline instruction set"
)]

use crate::lti::{
    Sections,
    sections::{CascadeState, fused},
};

/// The signals of one simulation: `r`, `u_ff` in, `u`, `y` out (all one length).
pub(super) type Signals<'a> = (&'a [f64], &'a [f64], &'a mut [f64], &'a mut [f64]);

/// One simulation from rest.
pub(super) struct Run<'a> {
    pub(super) plant: &'a Sections,
    pub(super) comp: &'a Sections,
    pub(super) signals: Signals<'a>,
}

/// Two independent simulations of the same loop, interleaved sample by sample (the
/// population's PI and CLI step responses), each with the bits it has alone.
pub(super) struct RunPair<'a> {
    pub(super) plant: &'a Sections,
    pub(super) comp: &'a Sections,
    pub(super) a: Signals<'a>,
    pub(super) b: Signals<'a>,
}

/// Evaluate `$body` with `$cascade` bound to `$s` as its exact small shape among those
/// listed, or to `$s` itself.
macro_rules! by_shape {
    ($s:expr, |$cascade:ident| $body:expr, [$(($c:literal, $r:literal)),*]) => {{
        let s: &Sections = $s;
        match (s.coupled_coefficients().len(), s.real_coefficients().len(), s.fir_coefficients().len()) {
            $(($c, $r, 0) => {
                let $cascade = Small::<$c, $r>::of(s);
                $body
            })*
            _ => {
                let $cascade = s;
                $body
            }
        }
    }};
}

/// `by_shape!` over the plant shapes compiled with their states in registers: the modes
/// of a drive (each a coupled section) with or without a rigid body (two real sections)
/// or a third real pole. Each costs compile time, so the list is short.
macro_rules! small_plant {
    ($s:expr, |$cascade:ident| $body:expr) => {
        by_shape!(
            $s,
            |$cascade| $body,
            [
                (1, 0),
                (2, 0),
                (3, 0),
                (0, 2),
                (0, 3),
                (1, 2),
                (1, 3),
                (2, 2),
                (3, 2)
            ]
        )
    };
}

/// `by_shape!` over the compensator shapes compiled with the plants above (real sections
/// only).
macro_rules! small_compensator {
    ($s:expr, |$cascade:ident| $body:expr) => {
        by_shape!($s, |$cascade| $body, [(0, 1), (0, 2), (0, 3)])
    };
}

/// Run one simulation: compiled for x86-64-v3 (AVX2 and FMA) with the small shapes'
/// states in registers where the processor has it; elsewhere the same arithmetic over
/// the cascade's slices (fused multiply-add in software on an x86-64 without it, an
/// instruction on other processors).
pub(super) fn simulate(run: Run<'_>) {
    let Run {
        plant,
        comp,
        signals,
    } = run;
    let d = plant.delay;
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = *V3 {
        // One compiled function per shape (not one for them all), so that each loop has
        // the registers to itself.
        small_plant!(plant, |p| small_compensator!(comp, |c| {
            pulp::Simd::vectorize(v3, Loop(&p, &c, d, signals));
        }));
        return;
    }
    self::run(&plant, &comp, d, signals);
}

/// Run two simulations side by side (the same bits as [`simulate`] of each).
pub(super) fn simulate_pair(pair: RunPair<'_>) {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = *V3 {
        let RunPair { plant, comp, a, b } = pair;
        let d = plant.delay;
        small_plant!(plant, |p| small_compensator!(comp, |c| {
            pulp::Simd::vectorize(v3, LoopPair(&p, &c, d, (a, b)));
        }));
        return;
    }
    pair.generic();
}

#[cfg(target_arch = "x86_64")]
static V3: std::sync::LazyLock<Option<pulp::x86::V3>> =
    std::sync::LazyLock::new(pulp::x86::V3::try_new);

/// A cascade one sample at a time ([`Sections::step_fused`]'s arithmetic).
trait Cascade {
    type State: Clone;
    fn rest(&self) -> Self::State;
    fn step(&self, st: &mut Self::State, z: f64, bias: f64) -> f64;
    fn step_gain_last(&self, st: &mut Self::State, z: f64, bias: f64) -> f64;
}

impl Cascade for &Sections {
    type State = CascadeState;

    fn rest(&self) -> CascadeState {
        self.state()
    }

    #[inline(always)]
    fn step(&self, st: &mut CascadeState, z: f64, bias: f64) -> f64 {
        self.step_fused(st, z, bias)
    }

    #[inline(always)]
    fn step_gain_last(&self, st: &mut CascadeState, z: f64, bias: f64) -> f64 {
        self.step_fused_gain_last(st, z, bias)
    }
}

/// A cascade of exactly `C` coupled and `R` real sections and no FIR one: its states are
/// locals the compiler keeps in registers.
struct Small<const C: usize, const R: usize> {
    gain: f64,
    coupled: [[f64; 4]; C],
    real: [[f64; 2]; R],
}

impl<const C: usize, const R: usize> Small<C, R> {
    /// `s` as this shape (the caller has matched its shape; a missing section would be
    /// zeros, never a panic).
    fn of(s: &Sections) -> Self {
        let (c, r) = (s.scaled_coupled_coefficients(), s.real_coefficients());
        Self {
            gain: s.gain,
            coupled: std::array::from_fn(|i| c.get(i).copied().unwrap_or_default()),
            real: std::array::from_fn(|i| r.get(i).copied().unwrap_or_default()),
        }
    }
}

impl<const C: usize, const R: usize> Cascade for Small<C, R> {
    type State = ([[f64; 2]; C], [f64; R]);

    fn rest(&self) -> Self::State {
        ([[0.0; 2]; C], [0.0; R])
    }

    /// [`Sections::step_fused`], section for section.
    #[inline(always)]
    fn step(&self, st: &mut Self::State, z: f64, bias: f64) -> f64 {
        let x = self.gain * z;
        x + (self.sections(st, x) + bias)
    }

    /// [`Sections::step_fused_gain_last`], section for section.
    #[inline(always)]
    fn step_gain_last(&self, st: &mut Self::State, z: f64, bias: f64) -> f64 {
        self.gain.mul_add(z + self.sections(st, z), bias)
    }
}

impl<const C: usize, const R: usize> Small<C, R> {
    /// [`Sections`]' own sum of the sections, section for section.
    #[inline(always)]
    fn sections(&self, st: &mut ([[f64; 2]; C], [f64; R]), x: f64) -> f64 {
        let mut free = -0.0;
        for (q, s) in self.coupled.iter().zip(st.0.iter_mut()) {
            fused::coupled(q, s, x, &mut free);
        }
        for (q, s) in self.real.iter().zip(st.1.iter_mut()) {
            fused::real(q, s, x, &mut free);
        }
        free
    }
}

/// One loop of plant `P` and compensator `Q` with delay `d`, compiled for the processor.
struct Loop<'a, P, Q>(&'a P, &'a Q, usize, Signals<'a>);

impl<P: Cascade, Q: Cascade> pulp::WithSimd for Loop<'_, P, Q> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let Loop(plant, comp, d, signals) = self;
        run(plant, comp, d, signals);
    }
}

/// [`Loop`] for two simulations side by side.
struct LoopPair<'a, P, Q>(&'a P, &'a Q, usize, (Signals<'a>, Signals<'a>));

impl<P: Cascade, Q: Cascade> pulp::WithSimd for LoopPair<'_, P, Q> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let LoopPair(plant, comp, d, (a, b)) = self;
        run_pair(plant, comp, d, a, b);
    }
}

impl RunPair<'_> {
    /// Over the cascades' slices.
    #[inline(always)]
    fn generic(self) {
        let RunPair { plant, comp, a, b } = self;
        run_pair(&plant, &comp, plant.delay, a, b);
    }
}

/// The plant's input `u(k − d)`: for `d = D` (1 or 2, the delays of real drives) a
/// delay line in registers; for `D = 0` (any `d`) read back from the output `u`, written
/// `d` samples before (long out of the way for `d ≥ 3`). Zeros before the delay has
/// passed: the plant starts at rest.
struct DelayLine<const D: usize> {
    /// `[u(k − D), …, u(k − 1)]`.
    past: [f64; D],
    d: usize,
}

impl<const D: usize> DelayLine<D> {
    fn new(d: usize) -> Self {
        Self { past: [0.0; D], d }
    }

    /// `u(k − d)`, `u` the output so far.
    #[inline(always)]
    fn get(&self, u: &[f64], k: usize) -> f64 {
        match self.past.first() {
            Some(&p) => p,
            None if k >= self.d => u.get(k - self.d).copied().unwrap_or(0.0),
            None => 0.0,
        }
    }

    /// `u(k)` in.
    #[inline(always)]
    fn push(&mut self, u: f64) {
        if let Some(last) = D.checked_sub(1) {
            self.past.rotate_left(1);
            self.past[last] = u;
        }
    }
}

/// One sample of the loop: `y = P·u(k − d)`, `u = C·(r − y) + u_ff`.
#[inline(always)]
fn sample<P: Cascade, Q: Cascade>(
    plant: &P,
    comp: &Q,
    (sp, sc): (&mut P::State, &mut Q::State),
    past: f64,
    r: f64,
    u_ff: f64,
) -> (f64, f64) {
    // −0 (not 0) so that `y = k·u(k − d) + Σ f` has no addition of the bias at all.
    let y = plant.step(sp, past, -0.0);
    let u = comp.step_gain_last(sc, r - y, u_ff);
    (u, y)
}

/// One simulation from rest, at the delay line that suits `d`.
#[inline(always)]
fn run<P: Cascade, Q: Cascade>(plant: &P, comp: &Q, d: usize, signals: Signals<'_>) {
    match d {
        1 => run_with::<P, Q, 1>(plant, comp, d, signals),
        2 => run_with::<P, Q, 2>(plant, comp, d, signals),
        _ => run_with::<P, Q, 0>(plant, comp, d, signals),
    }
}

#[inline(always)]
fn run_with<P: Cascade, Q: Cascade, const D: usize>(
    plant: &P,
    comp: &Q,
    d: usize,
    (r, u_ff, u, y): Signals<'_>,
) {
    let (mut sp, mut sc) = (plant.rest(), comp.rest());
    let mut line = DelayLine::<D>::new(d);
    let n = r.len().min(u_ff.len()).min(u.len()).min(y.len());
    let (r, u_ff, u, y) = (&r[..n], &u_ff[..n], &mut u[..n], &mut y[..n]);
    for k in 0..n {
        let past = line.get(u, k);
        let (uv, yv) = sample(plant, comp, (&mut sp, &mut sc), past, r[k], u_ff[k]);
        line.push(uv);
        u[k] = uv;
        y[k] = yv;
    }
}

/// [`run`] for two simulations side by side.
#[inline(always)]
fn run_pair<P: Cascade, Q: Cascade>(plant: &P, comp: &Q, d: usize, a: Signals<'_>, b: Signals<'_>) {
    match d {
        1 => run_pair_with::<P, Q, 1>(plant, comp, d, a, b),
        2 => run_pair_with::<P, Q, 2>(plant, comp, d, a, b),
        _ => run_pair_with::<P, Q, 0>(plant, comp, d, a, b),
    }
}

#[inline(always)]
fn run_pair_with<P: Cascade, Q: Cascade, const D: usize>(
    plant: &P,
    comp: &Q,
    d: usize,
    (r_a, u_ff_a, u_a, y_a): Signals<'_>,
    (r_b, u_ff_b, u_b, y_b): Signals<'_>,
) {
    let (mut spa, mut sca) = (plant.rest(), comp.rest());
    let (mut spb, mut scb) = (spa.clone(), sca.clone());
    let (mut line_a, mut line_b) = (DelayLine::<D>::new(d), DelayLine::<D>::new(d));
    let n = [r_a.len(), u_ff_a.len(), u_a.len(), y_a.len()]
        .into_iter()
        .chain([r_b.len(), u_ff_b.len(), u_b.len(), y_b.len()])
        .min()
        .unwrap_or(0);
    let (r_a, u_ff_a, u_a, y_a) = (&r_a[..n], &u_ff_a[..n], &mut u_a[..n], &mut y_a[..n]);
    let (r_b, u_ff_b, u_b, y_b) = (&r_b[..n], &u_ff_b[..n], &mut u_b[..n], &mut y_b[..n]);
    for k in 0..n {
        let (pa, pb) = (line_a.get(u_a, k), line_b.get(u_b, k));
        let (uva, yva) = sample(plant, comp, (&mut spa, &mut sca), pa, r_a[k], u_ff_a[k]);
        let (uvb, yvb) = sample(plant, comp, (&mut spb, &mut scb), pb, r_b[k], u_ff_b[k]);
        line_a.push(uva);
        line_b.push(uvb);
        (u_a[k], y_a[k]) = (uva, yva);
        (u_b[k], y_b[k]) = (uvb, yvb);
    }
}

#[cfg(test)]
mod tests {
    use num_complex::Complex64;

    use super::*;
    use crate::lti::Zpk;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    /// A plant of `coupled` lightly damped modes and `real` real poles (one at 1), with
    /// zeros and delay `d`, and a compensator of `comp` real sections.
    fn lp(coupled: usize, real: usize, d: usize, comp: usize) -> (Sections, Sections) {
        let mut poles = Vec::new();
        for i in 0..coupled {
            let (r, th) = (0.97 - 0.05 * i as f64, 0.1 + 0.4 * i as f64);
            poles.push(c(r * th.cos(), r * th.sin()));
            poles.push(c(r * th.cos(), -r * th.sin()));
        }
        for i in 0..real {
            poles.push(c(1.0 - 0.02 * i as f64, 0.0));
        }
        let zeros = vec![c(-0.9, 0.3), c(-0.9, -0.3), c(0.5, 0.0)];
        let plant = Zpk::new(zeros.clone(), poles, 0.01, d);
        let cz: Vec<_> = (0..comp).map(|i| c(0.9 - 0.1 * i as f64, 0.0)).collect();
        let cp: Vec<_> = (0..comp).map(|i| c(1.0 - 0.3 * i as f64, 0.0)).collect();
        let compensator = Zpk::new(cz, cp, 3.0, 0);
        (Sections::from_zpk(&plant), Sections::from_zpk(&compensator))
    }

    fn inputs(n: usize) -> (Vec<f64>, Vec<f64>) {
        let r = (0..n).map(|k| (k as f64 * 0.05).min(1.0)).collect();
        let f = (0..n).map(|k| ((k * 7919) % 13) as f64 * 1e-3).collect();
        (r, f)
    }

    fn fast(plant: &Sections, comp: &Sections, r: &[f64], f: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (mut u, mut y) = (vec![0.0; r.len()], vec![0.0; r.len()]);
        simulate(Run {
            plant,
            comp,
            signals: (r, f, &mut u, &mut y),
        });
        (u, y)
    }

    fn generic(plant: &Sections, comp: &Sections, r: &[f64], f: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (mut u, mut y) = (vec![0.0; r.len()], vec![0.0; r.len()]);
        run(&plant, &comp, plant.delay, (r, f, &mut u, &mut y));
        (u, y)
    }

    /// The loop with the cascades' own `Sections::step` (the arithmetic before this
    /// kernel): the reference the fused arithmetic must agree with to rounding.
    fn stepwise(plant: &Sections, comp: &Sections, r: &[f64], f: &[f64]) -> Vec<f64> {
        let (mut sp, mut sc) = (plant.state(), comp.state());
        let (mut u, mut y) = (vec![0.0; r.len()], vec![0.0; r.len()]);
        for k in 0..r.len() {
            let x = if k >= plant.delay {
                plant.gain * u[k - plant.delay]
            } else {
                0.0
            };
            y[k] = plant.step(&mut sp, x);
            u[k] = comp.step(&mut sc, comp.gain * (r[k] - y[k])) + f[k];
        }
        y
    }

    /// The largest difference of `y` from [`stepwise`]'s output, and that output's scale
    /// (its peak, at least 1).
    fn off_stepwise(
        y: &[f64],
        plant: &Sections,
        comp: &Sections,
        r: &[f64],
        f: &[f64],
    ) -> (f64, f64) {
        let want = stepwise(plant, comp, r, f);
        let scale = want.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        let off = y
            .iter()
            .zip(&want)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        (off, scale)
    }

    #[test]
    fn every_path_gives_the_same_bits_and_agrees_with_the_stepwise_cascade() {
        let (r, f) = inputs(600);
        let mut shapes = Vec::new();
        // Every shape up to three of each kind (the small ones and some that are not),
        // and larger ones.
        let plants = (0..=3).flat_map(|c| (0..=3).map(move |r| (c, r)));
        for (nc, nr) in plants.chain([(4, 0), (2, 4)]) {
            for comp in 0..=4 {
                for d in [1, 2, 3, 4, 5, 7] {
                    shapes.push((nc, nr, d, comp));
                }
            }
        }
        for (nc, nr, d, comp) in shapes {
            let (plant, cmp) = lp(nc, nr, d, comp);
            let what = format!("plant ({nc}, {nr}) d = {d}, compensator {comp}");
            let (u, y) = fast(&plant, &cmp, &r, &f);
            assert_eq!(
                (u.clone(), y.clone()),
                generic(&plant, &cmp, &r, &f),
                "{what}"
            );
            // Two side by side: each the same bits as alone.
            let (r2, f2): (Vec<f64>, Vec<f64>) = (r.iter().map(|v| 0.5 * v).collect(), f.clone());
            let (mut ua, mut ub, mut ya, mut yb) = (
                vec![0.0; 600],
                vec![0.0; 600],
                vec![0.0; 600],
                vec![0.0; 600],
            );
            simulate_pair(RunPair {
                plant: &plant,
                comp: &cmp,
                a: (&r, &f, &mut ua, &mut ya),
                b: (&r2, &f2, &mut ub, &mut yb),
            });
            assert_eq!((&ua, &ya), (&u, &y), "{what}, first of a pair");
            assert_eq!(
                (ub, yb),
                fast(&plant, &cmp, &r2, &f2),
                "{what}, second of a pair"
            );
            // The other association of the same sums: equal to rounding.
            let (off, scale) = off_stepwise(&y, &plant, &cmp, &r, &f);
            assert!(off <= 1e-12 * scale, "{what}: {off:e} of {scale:e}");
        }
    }

    #[test]
    fn a_compensator_of_gain_zero_passes_u_ff_exactly() {
        // Its gain is applied last (`k·(e + Σf) + u_ff`), so with k = 0 its sections run
        // on without effect and `u` is `u_ff` bit for bit, the plant open loop.
        let (plant, _) = lp(2, 0, 2, 0);
        let cmp = Sections::from_zpk(&Zpk::new(
            vec![c(0.9, 0.0)],
            vec![c(1.0, 0.0), c(0.5, 0.0)],
            0.0,
            0,
        ));
        let (r, f) = inputs(300);
        let (u, y) = fast(&plant, &cmp, &r, &f);
        assert_eq!(u, f);
        let mut st = plant.state();
        for (k, &yk) in y.iter().enumerate() {
            let past = if k >= 2 { f[k - 2] } else { 0.0 };
            assert_eq!(
                yk.to_bits(),
                plant.step_fused(&mut st, past, -0.0).to_bits()
            );
        }
    }

    #[test]
    fn a_pole_pair_1e_160_from_the_real_axis_runs_as_the_unscaled_cascade() {
        // b² = 1e-320 is subnormal and is flushed to 0 in the kernel's coordinates; the
        // term it scales is b·s₂ ≈ 1e-160·s₂, so the loop agrees with the unscaled
        // cascade to rounding, and no value is lost to the scaling.
        use crate::lti::Section;
        let b = 1e-160;
        let plant = Sections::from_sections(
            0.01,
            2,
            vec![Section::Coupled {
                a: 0.95,
                b,
                g1: 0.3,
                g2: 0.5 / b,
            }],
        );
        assert_eq!(plant.scaled_coupled_coefficients()[0][1], 0.0);
        let (_, cmp) = lp(0, 0, 1, 2);
        let (r, f) = inputs(400);
        let (u, y) = fast(&plant, &cmp, &r, &f);
        assert!(u.iter().chain(&y).all(|v| v.is_finite()));
        assert_eq!((u, y.clone()), generic(&plant, &cmp, &r, &f));
        let (off, scale) = off_stepwise(&y, &plant, &cmp, &r, &f);
        assert!(off <= 1e-12 * scale, "{off:e} of {scale:e}");
    }

    #[test]
    fn nan_and_overflow_reach_the_output() {
        let (plant, cmp) = lp(2, 0, 2, 3);
        let (mut r, f) = inputs(50);
        r[10] = f64::NAN;
        let (_, y) = fast(&plant, &cmp, &r, &f);
        // r(10) reaches u(10), then y(12) through the plant's delay of 2.
        assert!(y[..12].iter().all(|v| v.is_finite()));
        assert!(y[12..].iter().all(|v| v.is_nan()), "{:?}", &y[10..20]);
        let mut big = inputs(50).0;
        big[5] = f64::MAX;
        let (u, _) = fast(&plant, &cmp, &big, &f);
        assert!(u[5].is_infinite() || u[5].is_nan() || u[5].abs() > 1e300);
    }
}
