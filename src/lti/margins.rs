//! Stability margins of a loop gain `L(e^{jωT})`, every crossing of it.
//!
//! A dense logarithmic grid finds every gain crossover (`|L| = 1`) and every phase
//! crossover (`L` on the negative real axis, i.e. `∠L = −180°` modulo 360°), then
//! bisection refines each to machine precision in `log f`. Working on `Im L` rather than
//! an unwrapped phase makes the search immune to phase wrapping; conditionally stable
//! loops simply have several phase crossovers.

use num_complex::Complex64;

/// Grid points for the crossing search.
const GRID_POINTS: usize = 6000;
/// Bisection steps per crossing (each halves the bracket in `log f`).
const BISECTION_STEPS: usize = 80;

/// One crossing: its frequency and the margin there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Frequency in Hz.
    pub hz: f64,
    /// Phase margin in degrees (gain crossovers) or gain margin in dB (phase crossovers).
    pub margin: f64,
}

/// All margins of a loop, ascending in frequency.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Margins {
    /// Gain crossovers `|L| = 1`, each with its phase margin `180° + ∠L` in degrees.
    pub gain_crossovers: Vec<Crossing>,
    /// Phase crossovers `∠L = −180°`, each with its gain margin `−20 log₁₀|L|` in dB.
    pub phase_crossovers: Vec<Crossing>,
}

impl Margins {
    /// The phase margin nearest to instability (smallest in magnitude), as MATLAB's
    /// `margin` reports it; `None` when `|L|` never crosses 1.
    pub fn phase_margin(&self) -> Option<Crossing> {
        self.gain_crossovers
            .iter()
            .copied()
            .min_by(|a, b| a.margin.abs().total_cmp(&b.margin.abs()))
    }

    /// The gain margin nearest to instability (smallest `|dB|`); `None` when the phase
    /// never reaches −180°.
    pub fn gain_margin(&self) -> Option<Crossing> {
        self.phase_crossovers
            .iter()
            .copied()
            .min_by(|a, b| a.margin.abs().total_cmp(&b.margin.abs()))
    }
}

/// Margins of the loop gain `l(f)` (a function of frequency in Hz) between `f_lo` and
/// `f_hi` Hz.
pub fn margins(l: impl Fn(f64) -> Complex64, f_lo: f64, f_hi: f64) -> Margins {
    let (a, b) = (f_lo.ln(), f_hi.ln());
    let grid: Vec<f64> = (0..GRID_POINTS)
        .map(|i| (a + (b - a) * i as f64 / (GRID_POINTS - 1) as f64).exp())
        .collect();
    let vals: Vec<Complex64> = grid.iter().map(|&f| l(f)).collect();
    let mut out = Margins::default();
    let log_mag = |z: Complex64| z.norm().ln();
    for i in 1..grid.len() {
        let (f0, f1) = (grid[i - 1], grid[i]);
        let (l0, l1) = (vals[i - 1], vals[i]);
        // Gain crossover: log|L| changes sign.
        let (g0, g1) = (log_mag(l0), log_mag(l1));
        if g0.is_finite() && g1.is_finite() && (g0 > 0.0) != (g1 > 0.0) {
            let f = bisect(|f| log_mag(l(f)), f0, f1, g0);
            let lf = l(f);
            out.gain_crossovers.push(Crossing {
                hz: f,
                margin: wrap_degrees(180.0 + lf.arg().to_degrees()),
            });
        }
        // Phase crossover: Im L changes sign with Re L < 0.
        if (l0.im >= 0.0) != (l1.im >= 0.0) && (l0.re < 0.0 || l1.re < 0.0) {
            let f = bisect(|f| l(f).im, f0, f1, l0.im);
            let lf = l(f);
            if lf.re < 0.0 {
                out.phase_crossovers.push(Crossing {
                    hz: f,
                    margin: -20.0 * lf.norm().log10(),
                });
            }
        }
    }
    out
}

/// Bisection in `log f` for a sign change of `g` on `[f0, f1]`; `g0 = g(f0)`.
fn bisect(g: impl Fn(f64) -> f64, f0: f64, f1: f64, g0: f64) -> f64 {
    let (mut lo, mut hi) = (f0.ln(), f1.ln());
    let s0 = g0 >= 0.0;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (g(mid.exp()) >= 0.0) == s0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// An angle in degrees wrapped into `(−180, 180]`.
pub fn wrap_degrees(x: f64) -> f64 {
    let mut y = x % 360.0;
    if y <= -180.0 {
        y += 360.0;
    } else if y > 180.0 {
        y -= 360.0;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn continuous_textbook_loop() {
        // L(s) = 1/(s(s+1)(s+2))·K with K = 2: GM = 20 log10(6/2) = 9.54 dB at √2 rad/s.
        let l = |f: f64| {
            let s = Complex64::new(0.0, std::f64::consts::TAU * f);
            2.0 / (s * (s + 1.0) * (s + 2.0))
        };
        let m = margins(l, 1e-3, 10.0);
        let gm = m.gain_margin().unwrap();
        assert_relative_eq!(gm.margin, 20.0 * 3.0_f64.log10(), max_relative = 1e-9);
        assert_relative_eq!(
            gm.hz,
            2.0_f64.sqrt() / std::f64::consts::TAU,
            max_relative = 1e-9
        );
        let pm = m.phase_margin().unwrap();
        // |L(jw)| = 1 ⇔ w⁶ + 5w⁴ + 4w² − 4 = 0 → w = 0.7494 rad/s; PM = 32.6°.
        assert_relative_eq!(pm.hz * std::f64::consts::TAU, 0.749_4, max_relative = 1e-3);
        assert_relative_eq!(pm.margin, 32.6, max_relative = 2e-3);
    }

    #[test]
    fn wrap() {
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-180.0), 180.0);
        assert_eq!(wrap_degrees(45.0), 45.0);
        assert_eq!(wrap_degrees(-540.0), 180.0);
    }
}
