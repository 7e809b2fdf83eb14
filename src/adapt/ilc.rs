//! The baseline: norm-optimal iterative learning control in lifted form (Amann, Owens &
//! Rogers 1996), learning PI's `u_ff` or CLI's `r` from the previous seek's error.
//!
//! Over a window of `N` samples, the nominal closed loop from the learned signal `f` to
//! `y` is the lower-triangular Toeplitz matrix `G` of its impulse response (PI: `Po/(1 +
//! Po C)` from `u_ff`; CLI: `Po C/(1 + Po C)` from `r`). Each seek minimizes
//! `‖e_{k+1}‖² + λ‖f_{k+1} − f_k‖²` for the nominal model, which gives
//!
//! ```text
//! f_{k+1} = f_k + (GᵀG + λI)⁻¹ Gᵀ e_k,     e_k = y* − y_m,k
//! ```
//!
//! with `y*` the desired output delayed by the preview (`q^(n+d) yd`). For the nominal
//! plant `e_{k+1} = (I − G(GᵀG + λI)⁻¹Gᵀ) e_k`, whose singular values `λ/(σᵢ² + λ)` are
//! below one: the error norm falls monotonically. `λ` is [`LAMBDA_REL`] of the largest
//! diagonal entry of `GᵀG`.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use crate::{inverse::Arch, seek::Loop};

/// The weight on the change of the learned signal, relative to `max diag GᵀG`.
pub const LAMBDA_REL: f64 = 1e-4;

/// Samples the ILC learns over, at most.
pub const MAX_WINDOW: usize = 400;

/// A learner for one architecture.
#[derive(Debug, Clone)]
pub struct Ilc {
    g: DMatrix<f64>,
    solve: Cholesky<f64, Dyn>,
    /// The window length.
    pub window: usize,
}

impl Ilc {
    /// The learner of `arch` on the nominal loop `nominal`, over `window` samples.
    pub fn new(nominal: &Loop, arch: Arch, window: usize) -> Option<Self> {
        let n = window.max(1);
        // Impulse response of the learned input to y.
        let mut imp = vec![0.0; n];
        imp[0] = 1.0;
        let zero = vec![0.0; n];
        let (mut u, mut h) = (vec![0.0; n], vec![0.0; n]);
        match arch {
            Arch::Pi => nominal.simulate(&zero, &imp, &mut u, &mut h),
            Arch::Cli => nominal.simulate(&imp, &zero, &mut u, &mut h),
        }
        let g = DMatrix::from_fn(n, n, |i, j| if i >= j { h[i - j] } else { 0.0 });
        let gtg = g.transpose() * &g;
        let scale = (0..n).map(|i| gtg[(i, i)]).fold(0.0, f64::max);
        let lambda = LAMBDA_REL * scale.max(f64::MIN_POSITIVE);
        let m = gtg + DMatrix::identity(n, n) * lambda;
        let solve = m.cholesky()?;
        Some(Self {
            g,
            solve,
            window: n,
        })
    }

    /// The next learned signal from `f` and the error `e = y* − y_m` (both at least the
    /// window long; beyond the window `f` is kept).
    pub fn update(&self, f: &mut [f64], e: &[f64]) {
        self.update_with_gain(f, e, 1.0);
    }

    /// [`Ilc::update`] with its step scaled by `gain` (a damped step after a rollback).
    pub fn update_with_gain(&self, f: &mut [f64], e: &[f64], gain: f64) {
        let n = self.window.min(f.len()).min(e.len());
        if n < self.window {
            return;
        }
        let e = DVector::from_column_slice(&e[..n]);
        let step = self.solve.solve(&(self.g.transpose() * e));
        for (fi, d) in f.iter_mut().zip(step.iter()) {
            *fi += gain * d;
        }
    }
}
