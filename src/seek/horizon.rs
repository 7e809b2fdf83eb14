//! How long a seek is simulated (DESIGN §1, "Horizon").
//!
//! With ρ the largest pole radius among the true closed loop and both feedforward filters,
//! `K = ⌈ln 1e-10 / ln ρ⌉` samples let every transient decay by 10¹⁰. The horizon is the
//! longest trajectory + the preview + `2n + d` + `K`, capped at 20,000 samples. Where the
//! cap binds, a settle index also needs a confirmation window before the end: two periods
//! of the slowest oscillatory pole that has not decayed by then.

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
    /// True when the cap bound.
    pub capped: bool,
    /// Samples that must stay in the band after the settle index (0 unless capped).
    pub confirmation: usize,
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
        if wanted <= HORIZON_CAP {
            return Self {
                samples: wanted,
                rho,
                decay_samples,
                capped: false,
                confirmation: 0,
            };
        }
        let samples = HORIZON_CAP;
        // Two periods of the slowest undecayed oscillatory pole.
        let period = poles
            .iter()
            .filter(|p| p.im != 0.0 && p.norm().powf(samples as f64) > DECAY)
            .map(|p| std::f64::consts::TAU / p.arg().abs())
            .fold(0.0, f64::max);
        Self {
            samples,
            rho,
            decay_samples,
            capped: true,
            confirmation: (2.0 * period - 1e-9).ceil().clamp(0.0, samples as f64) as usize,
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
        assert_eq!(h.confirmation, 0);
        assert_eq!(decay_samples(0.0), 0);
        assert_eq!(decay_samples(1.0), usize::MAX);
    }

    #[test]
    fn the_cap_and_its_confirmation_window() {
        // A lightly damped pole pair at 10 samples per period, radius 0.99999.
        let p = Complex64::from_polar(0.99999, std::f64::consts::TAU / 10.0);
        let h = Horizon::new(&[p, p.conj(), Complex64::new(0.5, 0.0)], 40, 4, 2, 2);
        assert!(h.capped);
        assert_eq!(h.samples, HORIZON_CAP);
        assert_eq!(h.confirmation, 20);
        // An unstable pole caps the horizon too.
        let h = Horizon::new(&[Complex64::new(1.01, 0.0)], 10, 0, 0, 0);
        assert!(h.capped);
        assert_eq!(h.confirmation, 0);
    }
}
