//! How long a seek is simulated (DESIGN §1, "Horizon").
//!
//! With ρ the largest pole radius among the true closed loop and both feedforward filters,
//! `K = ⌈ln 1e-10 / ln ρ⌉` samples let every transient decay by 10¹⁰. The horizon is the
//! longest trajectory + the preview + `2n + d` + `K`, capped at 20,000 samples. Where the
//! cap binds, a settle index must be confirmed by the bound on the tail beyond it
//! ([`super::tail`]); DESIGN's confirmation window (two periods of the slowest undecayed
//! oscillatory pole) could pass a slow drift that leaves the band later, the bound cannot.

use num_complex::Complex64;

pub use crate::limits::HORIZON_CAP;
/// The decay every transient must reach within the horizon.
pub const DECAY: f64 = 1e-10;

/// A simulation horizon and the rule that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizon {
    /// Samples simulated (`k = 0 .. samples − 1`).
    pub samples: usize,
    /// The largest pole radius ρ.
    pub rho: f64,
    /// `K`, the decay samples (`usize::MAX` when ρ ≥ 1).
    pub decay_samples: usize,
    /// True when the cap bound: settle times need the tail bound.
    pub capped: bool,
}

impl Horizon {
    /// The horizon for poles `poles` (closed loop and both feedforward filters), the
    /// longest trajectory `trajectory` samples, and the inverse's `preview`, `n`, `d`.
    pub fn new(poles: &[Complex64], trajectory: usize, preview: usize, n: usize, d: usize) -> Self {
        let rho = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let decay_samples = decay_samples(rho);
        let fixed = trajectory
            .saturating_add(preview)
            .saturating_add(n.saturating_mul(2))
            .saturating_add(d);
        let wanted = fixed.saturating_add(decay_samples);
        Self {
            samples: wanted.min(HORIZON_CAP),
            rho,
            decay_samples,
            capped: wanted > HORIZON_CAP,
        }
    }
}

/// `K = ⌈ln 1e-10 / ln ρ⌉` (0 for ρ = 0, `usize::MAX` for ρ ≥ 1).
pub fn decay_samples(rho: f64) -> usize {
    if rho <= 0.0 {
        0
    } else if rho >= 1.0 || !rho.is_finite() {
        usize::MAX
    } else {
        let k = (DECAY.ln() / rho.ln()).ceil();
        if k >= usize::MAX as f64 {
            usize::MAX
        } else {
            k as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule() {
        let p = [Complex64::new(0.9, 0.0)];
        let h = Horizon::new(&p, 40, 4, 2, 2);
        // ln 1e-10 / ln 0.9 = 218.5 → 219.
        assert_eq!(h.decay_samples, 219);
        assert_eq!(h.samples, 40 + 4 + 4 + 2 + 219);
        assert!(!h.capped);
        assert_eq!(decay_samples(0.0), 0);
        assert_eq!(decay_samples(1.0), usize::MAX);
    }

    #[test]
    fn the_cap() {
        let p = Complex64::from_polar(0.99999, std::f64::consts::TAU / 10.0);
        let h = Horizon::new(&[p, p.conj(), Complex64::new(0.5, 0.0)], 40, 4, 2, 2);
        assert!(h.capped);
        assert_eq!(h.samples, HORIZON_CAP);
        let h = Horizon::new(&[Complex64::new(1.01, 0.0)], 10, 0, 0, 0);
        assert!(h.capped);
    }
}
