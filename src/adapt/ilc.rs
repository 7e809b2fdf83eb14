//! The baseline: norm-optimal iterative learning control in lifted form (Amann, Owens &
//! Rogers 1996), learning PI's `u_ff` or CLI's `r` from the previous seek's error.
//!
//! The learned signal `f` lives on the first `N` samples (the input window); the error is
//! measured on `N + T` of them, where `T` is the nominal loop's tail, the samples its
//! impulse response takes to put all but [`TAIL_ENERGY`] of its energy behind it. So
//! the cost sees every learned sample's whole effect: without the tail, a change of `f`
//! near the window's end is free to ring after it (the terminal condition). `G` is the
//! `(N + T) × N` lower-triangular Toeplitz matrix of the *nominal* closed loop from `f`
//! to `y` (PI: `Po/(1 + Po C)` from `u_ff`; CLI: `Po C/(1 + Po C)` from `r`), and each seek
//! minimizes `‖e_{k+1}‖² + λ‖f_{k+1} − f_k‖²` for the nominal model:
//!
//! ```text
//! f_{k+1} = f_k + (GᵀG + λI)⁻¹ Gᵀ e_k,     e_k = y* − y_m,k
//! ```
//!
//! with `y*` the desired output delayed by the preview (`q^(n+d) yd`). For the nominal
//! plant `e_{k+1} = (I − G(GᵀG + λI)⁻¹Gᵀ) e_k`, whose singular values `λ/(sᵢ² + λ)` are
//! below one: the error norm falls monotonically.
//!
//! **λ from the noise.** The measured error carries the noise (`S v` through the loop,
//! white `v` of σ); learning copies it into `f`. In `GᵀG = V diag(sᵢ²) Vᵀ`'s coordinates
//! each learned component settles with variance `σₑ² sᵢ²/((sᵢ² + λ)² (1 − aᵢ²))`,
//! `aᵢ = λ/(sᵢ² + λ)`, `σₑ = σ ‖S‖₂` (the white-noise power of the measured error), so
//! the error the learning leaves on the true position has the per-sample variance
//! `Σᵢ (G V)ₖᵢ² var(xᵢ)`. The loop alone puts `σ ‖T‖₂` of noise on it, independent of that
//! (it is this seek's noise, the learning's is the earlier seeks'). λ is the smallest value
//! (at least [`LAMBDA_REL`] of `max diag GᵀG`) at which the two together have a largest
//! per-sample standard deviation of at most the settle band's half-width over
//! [`NOISE_SIGMAS`]: the learning never puts so much noise on `y` that it would leave the
//! band (where the loop's own noise already fills that, λ grows until ILC barely learns).

use std::sync::{Arc, Mutex};

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::{inverse::Arch, seek::Loop};

/// The least weight on the change of the learned signal, relative to `max diag GᵀG`
/// (the noise-free setting: fast learning, `GᵀG + λI` well conditioned).
pub const LAMBDA_REL: f64 = 1e-4;

/// Samples the ILC learns over (its input window), at most.
pub const MAX_WINDOW: usize = 400;

/// The energy of the nominal impulse response left after the error window's tail.
pub const TAIL_ENERGY: f64 = 1e-8;

/// The settle band's half-width is this many standard deviations of the noise on `y`
/// (the learning's and the loop's): at 6 σ about two samples in a billion are outside
/// from noise. The noise model is white on the nominal plant; at 5 σ, 4 of 4000 seeks of
/// 200 disk-drive members at σ = 1 % left the band late (docs/adapt.md).
pub const NOISE_SIGMAS: f64 = 6.0;

/// A learner for one architecture.
#[derive(Debug, Clone)]
pub struct Ilc {
    g: DMatrix<f64>,
    /// `GᵀG`'s eigenvectors (columns) and eigenvalues `sᵢ²`.
    v: DMatrix<f64>,
    s2: DVector<f64>,
    /// `max diag GᵀG`, the scale of λ's floor.
    diag_max: f64,
    /// `(G V)ₖᵢ²`: each eigen-direction's square gain onto each sample of `y`.
    gv2: DMatrix<f64>,
    /// `‖S‖₂`: the measured error's noise power over the measurement noise's.
    sensitivity_h2: f64,
    /// `‖T‖₂`: the true position's noise power (through the loop alone) over it.
    complementary_h2: f64,
    /// The input window `N`.
    pub window: usize,
    /// The error window `N + T` (at most the nominal loop's horizon).
    pub rows: usize,
    /// The tunings found so far, by (σ, half-band) bits: a population's members share one.
    tunings: Arc<Mutex<Vec<Tuned>>>,
}

/// A tuning found, by its (σ, half-band) bits.
type Tuned = ((u64, u64), Tuning);

/// The learning's settings for a noise level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// The weight λ.
    pub lambda: f64,
    /// λ's floor, [`LAMBDA_REL`] of `max diag GᵀG` (the weight without noise).
    pub floor: f64,
    /// The largest per-sample standard deviation of the noise the learning leaves on `y`.
    pub noise_on_y: f64,
    /// The standard deviation of the noise the loop alone puts on `y`, `σ ‖T‖₂`.
    pub loop_noise: f64,
    /// The input window `N`.
    pub window: usize,
    /// The error window `N + T`.
    pub rows: usize,
}

impl Ilc {
    /// The learner of `arch` on the nominal loop `nominal`, over an input window of
    /// `window` samples and an error window of at most `horizon`.
    pub fn new(nominal: &Loop, arch: Arch, window: usize, horizon: usize) -> Option<Self> {
        let horizon = horizon.max(window).max(1);
        let n = window.clamp(1, horizon);
        let h = response(nominal, arch, horizon);
        let energy: f64 = h.iter().map(|x| x * x).sum();
        // The tail: the shortest T after which at most TAIL_ENERGY of h's energy is left.
        let mut left = energy;
        let mut tail = horizon;
        for (k, x) in h.iter().enumerate() {
            if left <= TAIL_ENERGY * energy {
                tail = k;
                break;
            }
            left -= x * x;
        }
        let rows = (n + tail).min(horizon);
        let g = DMatrix::from_fn(rows, n, |i, j| if i >= j { h[i - j] } else { 0.0 });
        let gtg = g.transpose() * &g;
        let diag_max = (0..n).map(|i| gtg[(i, i)]).fold(0.0, f64::max);
        let eig = SymmetricEigen::try_new(gtg, f64::EPSILON, 0)?;
        if eig.eigenvalues.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let gv2 = (&g * &eig.eigenvectors).map(|x| x * x);
        let (s, t) = sensitivity(nominal, horizon);
        Some(Self {
            g,
            v: eig.eigenvectors,
            s2: eig.eigenvalues.map(|x| x.max(0.0)),
            diag_max,
            gv2,
            sensitivity_h2: s.iter().map(|x| x * x).sum::<f64>().sqrt(),
            complementary_h2: t.iter().map(|x| x * x).sum::<f64>().sqrt(),
            window: n,
            rows,
            tunings: Arc::default(),
        })
    }

    /// The least λ: [`LAMBDA_REL`] of `max diag GᵀG`.
    fn lambda_floor(&self) -> f64 {
        LAMBDA_REL * self.diag_max.max(f64::MIN_POSITIVE)
    }

    /// The largest per-sample standard deviation the learning leaves on `y` at weight
    /// `lambda`, with measurement noise `sigma` (module docs).
    pub fn noise_on_y(&self, sigma: f64, lambda: f64) -> f64 {
        let se2 = (sigma * self.sensitivity_h2).powi(2);
        let var: Vec<f64> = self
            .s2
            .iter()
            .map(|&s2| {
                // s²/((s² + λ)²(1 − a²)) = 1/(s² + 2λ)
                if s2 > 0.0 {
                    se2 / (s2 + 2.0 * lambda)
                } else {
                    0.0
                }
            })
            .collect();
        (0..self.rows)
            .map(|k| {
                (0..self.window)
                    .map(|i| self.gv2[(k, i)] * var[i])
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// The λ for measurement noise `sigma` on a settle band of half-width `half_band`:
    /// the smallest (at least the floor) at which the learning's noise on `y` and the
    /// loop's together are at most `half_band / NOISE_SIGMAS` (one standard deviation),
    /// found by bisection on `log λ` (once per setting).
    pub fn tuning(&self, sigma: f64, half_band: f64) -> Tuning {
        let key = (sigma.to_bits(), half_band.to_bits());
        let known = |t: &Vec<Tuned>| t.iter().find(|(k, _)| *k == key).map(|x| x.1);
        if let Some(t) = self.tunings.lock().ok().and_then(|t| known(&t)) {
            return t;
        }
        let t = self.tune(sigma, half_band);
        if let Ok(mut tunings) = self.tunings.lock() {
            tunings.push((key, t));
        }
        t
    }

    fn tune(&self, sigma: f64, half_band: f64) -> Tuning {
        // The loop's own noise on y is independent of the learning's (that comes from
        // earlier seeks' noise): their variances add.
        let loop_noise = sigma * self.complementary_h2;
        let target = ((half_band / NOISE_SIGMAS).powi(2) - loop_noise.powi(2))
            .max(0.0)
            .sqrt();
        let floor = self.lambda_floor();
        let at = |lambda: f64| Tuning {
            lambda,
            floor,
            noise_on_y: self.noise_on_y(sigma, lambda),
            loop_noise,
            window: self.window,
            rows: self.rows,
        };
        let first = at(floor);
        if first.noise_on_y <= target || sigma == 0.0 {
            return first;
        }
        // Bracket: raise λ by decades until the noise is below the target.
        let (mut lo, mut hi) = (floor, floor * 10.0);
        let mut top = at(hi);
        while top.noise_on_y > target && hi < floor * 1e30 {
            lo = hi;
            hi *= 10.0;
            top = at(hi);
        }
        for _ in 0..40 {
            let mid = (lo * hi).sqrt();
            if self.noise_on_y(sigma, mid) > target {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi / lo < 1.0 + 1e-3 {
                break;
            }
        }
        at(hi)
    }

    /// The next learned signal from `f` and the error `e = y* − y_m` (`e` at least the
    /// error window long, `f` the input window; beyond the window `f` is kept), its step
    /// scaled by `gain` (a damped step after a rollback), at weight `lambda`.
    pub fn update(&self, f: &mut [f64], e: &[f64], lambda: f64, gain: f64) {
        if f.len() < self.window || e.len() < self.rows {
            return;
        }
        let e = DVector::from_column_slice(&e[..self.rows]);
        // (GᵀG + λI)⁻¹ = V diag(1/(sᵢ² + λ)) Vᵀ
        let mut w = self.v.tr_mul(&(self.g.tr_mul(&e)));
        for (wi, s2) in w.iter_mut().zip(self.s2.iter()) {
            *wi /= s2 + lambda;
        }
        let step = &self.v * w;
        for (fi, d) in f.iter_mut().zip(step.iter()) {
            *fi += gain * d;
        }
    }
}

/// The nominal loop's response of `y` to a unit impulse on the learned input.
fn response(nominal: &Loop, arch: Arch, n: usize) -> Vec<f64> {
    let mut imp = vec![0.0; n];
    imp[0] = 1.0;
    let zero = vec![0.0; n];
    let (mut u, mut h) = (vec![0.0; n], vec![0.0; n]);
    match arch {
        Arch::Pi => nominal.simulate(&zero, &imp, &mut u, &mut h),
        Arch::Cli => nominal.simulate(&imp, &zero, &mut u, &mut h),
    }
    h
}

/// The nominal loop's responses to a unit impulse of measurement noise `v` (the loop fed
/// `r − v`): of the measured position `y_m = y + v`, `S`'s impulse response, and of the
/// true position `y`, `−T`'s.
fn sensitivity(nominal: &Loop, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut minus = vec![0.0; n];
    minus[0] = -1.0;
    let zero = vec![0.0; n];
    let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
    nominal.simulate(&minus, &zero, &mut u, &mut y);
    let mut y_m = y.clone();
    y_m[0] += 1.0;
    (y_m, y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::testing::disk_drive;

    fn learner(arch: Arch) -> Ilc {
        let study = disk_drive();
        let d = study.design();
        let nominal = Loop::new(d.nominal(), d.compensator().expect("a loop"));
        Ilc::new(&nominal, arch, 120, 600).unwrap()
    }

    #[test]
    fn the_error_window_covers_the_tail_of_every_learned_sample() {
        for arch in Arch::ALL {
            let ilc = learner(arch);
            assert!(ilc.rows > ilc.window && ilc.rows <= 600, "{}", ilc.rows);
            // The last learned sample's response left after the error window.
            let study = disk_drive();
            let d = study.design();
            let h = response(
                &Loop::new(d.nominal(), d.compensator().expect("a loop")),
                arch,
                2000,
            );
            let seen = ilc.rows - (ilc.window - 1);
            let total: f64 = h.iter().map(|x| x * x).sum();
            let after: f64 = h[seen..].iter().map(|x| x * x).sum();
            assert!(after <= TAIL_ENERGY * total * 1.0001, "{after} of {total}");
        }
    }

    #[test]
    fn on_the_nominal_plant_the_error_falls_to_what_the_window_cannot_reach() {
        // e_{k+1} = (I − G L) e_k on the nominal plant: each seek lowers ‖e‖.
        let ilc = learner(Arch::Pi);
        let lambda = ilc.tuning(0.0, 1.0).lambda;
        let mut e: Vec<f64> = (0..ilc.rows).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut last = f64::INFINITY;
        for _ in 0..5 {
            let mut f = vec![0.0; ilc.window];
            ilc.update(&mut f, &e, lambda, 1.0);
            let gf = &ilc.g * DVector::from_column_slice(&f);
            for (ei, d) in e.iter_mut().zip(gf.iter()) {
                *ei -= d;
            }
            let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(norm < last, "{norm} after {last}");
            last = norm;
        }
    }

    #[test]
    fn the_noise_on_y_is_what_the_learning_recursion_leaves_in_a_monte_carlo_run() {
        // On the nominal model, from a converged input, only the noise moves the learned
        // signal: f_{k+1} = f_k + L(−G f_k − w_k), w white of σₑ = σ ‖S‖₂ (the module's
        // model of the measured error's noise). The sample variance of (G f)ₖ over many
        // seeks is compared with the closed form at every sample.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let ilc = learner(Arch::Cli);
        let (sigma, lambda) = (1e-3, 1e3 * ilc.lambda_floor());
        let se = sigma * ilc.sensitivity_h2;
        let normal = Normal::new(0.0, se).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut f = vec![0.0; ilc.window];
        let (burn, seeks) = (300_u32, 6000_u32);
        let mut second = vec![0.0; ilc.rows];
        for k in 0..burn + seeks {
            let y = &ilc.g * DVector::from_column_slice(&f);
            if k >= burn {
                for (m, yk) in second.iter_mut().zip(y.iter()) {
                    *m += yk * yk / f64::from(seeks);
                }
            }
            let e: Vec<f64> = y.iter().map(|yk| -yk - normal.sample(&mut rng)).collect();
            ilc.update(&mut f, &e, lambda, 1.0);
        }
        let predicted = |k: usize| -> f64 {
            (0..ilc.window)
                .map(|i| ilc.gv2[(k, i)] * se * se / (ilc.s2[i] + 2.0 * lambda))
                .sum()
        };
        let peak = (0..ilc.rows).map(predicted).fold(0.0, f64::max);
        for (k, m) in second.iter().enumerate() {
            // Statistical error of a variance from a few thousand correlated seeks: a
            // tenth, relative to the peak where a sample's own variance is tiny.
            let p = predicted(k);
            assert!(
                (m - p).abs() <= 0.1 * p.max(0.05 * peak),
                "k {k}: {m} against {p}"
            );
        }
        assert!((ilc.noise_on_y(sigma, lambda) - peak.sqrt()).abs() <= 1e-12 * peak.sqrt());
    }

    #[test]
    fn lambda_rises_with_the_noise_and_meets_its_target() {
        let half_band = 0.05;
        let target = half_band / NOISE_SIGMAS;
        let total = |t: &Tuning| t.noise_on_y.hypot(t.loop_noise);
        for arch in Arch::ALL {
            let ilc = learner(arch);
            let quiet = ilc.tuning(0.0, half_band);
            assert_eq!(quiet.lambda, ilc.lambda_floor());
            assert_eq!(quiet.noise_on_y, 0.0);
            let mut last = quiet.lambda;
            for sigma in [1e-4, 1e-3, 5e-3, 1e-2] {
                let t = ilc.tuning(sigma, half_band);
                assert!(t.loop_noise < target, "{arch:?} σ {sigma}");
                assert!(
                    t.lambda >= last,
                    "{arch:?} σ {sigma}: {} < {last}",
                    t.lambda
                );
                assert!(total(&t) <= target * (1.0 + 1e-12), "{arch:?} σ {sigma}");
                if t.lambda > ilc.lambda_floor() {
                    // The smallest such λ: a little less misses the target.
                    let less = ilc.noise_on_y(sigma, t.lambda / 1.01);
                    assert!(less.hypot(t.loop_noise) > target, "{arch:?} σ {sigma}");
                }
                last = t.lambda;
            }
            // Where the loop's own noise fills the budget, ILC all but stops learning.
            let loud = ilc.tuning(0.2, half_band);
            assert!(loud.loop_noise > target);
            assert!(loud.lambda > 1e20 * ilc.lambda_floor(), "{}", loud.lambda);
        }
    }

    #[test]
    fn a_setting_is_tuned_once_and_then_recalled() {
        let ilc = learner(Arch::Pi);
        let first = ilc.tuning(1e-2, 0.05);
        assert_eq!(ilc.tunings.lock().unwrap().len(), 1);
        assert_eq!(ilc.clone().tuning(1e-2, 0.05), first);
        assert_eq!(ilc.tunings.lock().unwrap().len(), 1);
        assert_ne!(ilc.tuning(2e-2, 0.05), first);
    }
}
