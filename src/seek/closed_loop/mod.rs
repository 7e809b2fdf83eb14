//! The error-feedback loop of the paper's Fig. 1, simulated sample by sample:
//!
//! ```text
//! u = C·(r − y) + u_ff,    y = P·u
//! ```
//!
//! Both blocks run as section cascades (well conditioned for lightly damped poles at high
//! sample rates). The plant's known delay `d` is used directly: with `d ≥ 1`, `y(k)`
//! depends on `u(k − d)` only, kept in registers for `d ≤ 2` and read back from the
//! output beyond (`kernel.rs`), so there is no algebraic loop. With `d = 0` the algebraic
//! loop is solved exactly, using that each cascade's output is its gain times the input
//! plus its free response.

use num_complex::Complex64;

mod kernel;

use kernel::{Run, RunPair};

use crate::{
    error::Result,
    lti::{Sections, Zpk, ss::feedback_poles},
};

/// The work of one state update in a simulation, in multiply-adds of the convolution's
/// dot products (the unit of [`crate::limits::WORK_BUDGET`]): a recursion cannot be
/// vectorized, a dot product can. Measured: 3.7e8 state updates and 2.2e9 multiply-adds
/// per second on one core of the machine in docs/benchmarks.md (populations of the disk
/// drive and of a flexible arm, solved for both rates).
pub const STATE_UPDATE_WORK: u64 = 6;

thread_local! {
    /// Work of the loop simulations run on this thread (see [`metered`]).
    static WORK: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Run `f` and count the work of every loop simulation it runs on this thread: samples ×
/// (sections + 1) × 2 states × [`STATE_UPDATE_WORK`],
/// the unit of the work budget. For estimating a run from a pilot (`--adapt population`).
pub fn metered<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = WORK.with(std::cell::Cell::get);
    let out = f();
    (out, WORK.with(std::cell::Cell::get) - before)
}

/// Count `work` (in the unit of [`metered`]) done outside the loop simulations on this
/// thread: the continuous head between the samples, say.
pub fn meter_work(work: u64) {
    WORK.with(|c| c.set(c.get().saturating_add(work)));
}

/// The loop of a true plant `P` and the compensator `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    plant: Sections,
    comp: Sections,
}

impl Loop {
    /// The loop of plant `p` and compensator `c` (`c` has no delay).
    pub fn new(p: &Zpk, c: &Zpk) -> Self {
        Self {
            plant: Sections::from_zpk(p),
            comp: Sections::from_zpk(c),
        }
    }

    /// Number of states of the loop's realization (its plant's and compensator's).
    pub fn states(&self) -> usize {
        self.plant.states() + self.comp.states()
    }

    /// Poles of the closed loop (eigenvalues of its state matrix).
    pub fn poles(p: &Zpk, c: &Zpk) -> Result<Vec<Complex64>> {
        feedback_poles(p, c)
    }

    /// Simulate from rest: given `r` and `u_ff`, write `u` and `y` (all the same length).
    ///
    /// With `d ≥ 1` each sample runs through [`Sections::step_fused`]'s arithmetic (the
    /// compensator's with its gain last, [`Sections::step_fused_gain_last`]), the states
    /// and the delay line in registers for the loops of real drives (see `kernel`);
    /// `d = 0` solves the algebraic loop with [`Sections::step`].
    pub fn simulate(&self, r: &[f64], u_ff: &[f64], u: &mut [f64], y: &mut [f64]) {
        let n = r.len().min(u_ff.len()).min(u.len()).min(y.len());
        self.meter(n);
        let d = self.plant.delay;
        if d == 0 {
            self.simulate_algebraic(r, u_ff, u, y, n);
            return;
        }
        kernel::simulate(Run {
            plant: &self.plant,
            comp: &self.comp,
            signals: (&r[..n], &u_ff[..n], &mut u[..n], &mut y[..n]),
        });
    }

    fn meter(&self, samples: usize) {
        let states = (self.plant.sections.len() + self.comp.sections.len() + 1) as u64 * 2;
        let w = samples as u64 * states * STATE_UPDATE_WORK;
        WORK.with(|c| c.set(c.get().saturating_add(w)));
    }

    /// Two simulations of the same loop at once, `(r_a, u_ff_a) → y_a` and
    /// `(r_b, u_ff_b) → y_b`: two independent state sets side by side, interleaved sample
    /// by sample (the same bits as each alone). `u_a`, `u_b` are scratch outputs.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate_pair(
        &self,
        (r_a, u_ff_a): (&[f64], &[f64]),
        (r_b, u_ff_b): (&[f64], &[f64]),
        u_a: &mut [f64],
        u_b: &mut [f64],
        y_a: &mut [f64],
        y_b: &mut [f64],
    ) {
        let n = [
            r_a.len(),
            u_ff_a.len(),
            r_b.len(),
            u_ff_b.len(),
            u_a.len(),
            u_b.len(),
            y_a.len(),
            y_b.len(),
        ]
        .into_iter()
        .min()
        .unwrap_or(0);
        self.meter(2 * n);
        let d = self.plant.delay;
        if d == 0 {
            self.simulate(r_a, u_ff_a, u_a, y_a);
            self.simulate(r_b, u_ff_b, u_b, y_b);
            return;
        }
        kernel::simulate_pair(RunPair {
            plant: &self.plant,
            comp: &self.comp,
            a: (&r_a[..n], &u_ff_a[..n], &mut u_a[..n], &mut y_a[..n]),
            b: (&r_b[..n], &u_ff_b[..n], &mut u_b[..n], &mut y_b[..n]),
        });
    }

    /// `d = 0`: `y = g_P u + F_P`, `u = g_C (r − y) + F_C + u_ff`, solved for `u`.
    fn simulate_algebraic(&self, r: &[f64], u_ff: &[f64], u: &mut [f64], y: &mut [f64], n: usize) {
        let (mut sp, mut sc) = (self.plant.state(), self.comp.state());
        let (gp, gc) = (self.plant.gain, self.comp.gain);
        let den = 1.0 + gp * gc;
        for k in 0..n {
            // Free responses: with unit feedthrough per section the cascade output is
            // x + Σ free(sᵢ).
            let fp = self.plant.free(&sp);
            let fc = self.comp.free(&sc);
            let uk = (gc * (r[k] - fp) + fc + u_ff[k]) / den;
            let yk = self.plant.step(&mut sp, gp * uk);
            let _ = self.comp.step(&mut sc, gc * (r[k] - yk));
            y[k] = yk;
            u[k] = uk;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_loop_with_algebraic_loop() {
        // P = 2, C = 3: y = 6/(1+6) r.
        let l = Loop::new(&Zpk::gain_only(2.0), &Zpk::gain_only(3.0));
        let r = vec![1.0; 4];
        let uff = vec![0.0; 4];
        let (mut u, mut y) = (vec![0.0; 4], vec![0.0; 4]);
        l.simulate(&r, &uff, &mut u, &mut y);
        for v in &y {
            assert!((v - 6.0 / 7.0).abs() < 1e-15);
        }
    }

    #[test]
    fn integrator_loop_step_response() {
        // P = q/(1 − q) (integrator with one delay), C = 0.5: y(k) = 1 − 0.5^k.
        let p = Zpk::new(vec![], vec![Complex64::new(1.0, 0.0)], 1.0, 1);
        let l = Loop::new(&p, &Zpk::gain_only(0.5));
        let n = 20;
        let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
        l.simulate(&vec![1.0; n], &vec![0.0; n], &mut u, &mut y);
        for (k, v) in y.iter().enumerate() {
            assert!((v - (1.0 - 0.5_f64.powi(k as i32))).abs() < 1e-15, "k={k}");
        }
    }
}
