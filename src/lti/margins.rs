//! Stability margins of a discrete loop gain `L(e^{jωT})`, every crossing of it — what
//! MATLAB's `allmargin` reports: each gain crossover with its phase margin and delay
//! margin, each phase crossover with its gain margin, and the modulus margin.
//!
//! The loop is known factored, so the search knows where `L` changes fast: a dense
//! logarithmic grid is joined by points packed around every pole and zero near the unit
//! circle (spaced a fraction of its distance to the circle, so a resonance of ζ = 1e-4
//! peaking 1 dB above 0 dB shows both its crossings), and it starts low enough to reach
//! the lowest gain crossover of a type-k loop. Each sign change of `log|L|` or of `Im L`
//! (with `Re L < 0`) is bisected to machine precision. The ends of the axis are looked at
//! on their own: `L` is real at DC (without an integrator) and at Nyquist, where `Im L`
//! does not change sign, so a phase crossover there is found by `L < 0` and flagged as an
//! endpoint.

use num_complex::Complex64;

use super::zpk::Zpk;

/// Points of the logarithmic grid.
const GRID_POINTS: usize = 6000;
/// Bisection steps per crossing (each halves the bracket).
const BISECTION_STEPS: usize = 100;
/// Lowest start of the search, as a fraction of the sample rate (a type-k loop's search
/// is lowered from `1e-6` in decades down to this until `|L| > 1`).
const LOWEST_FRACTION: f64 = 1e-15;
/// Poles and zeros farther than this from the unit circle get no refinement points.
const REFINE_REACH: f64 = 0.5;

/// Where on the frequency axis a crossing sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// At DC, where `L` is real.
    Dc,
    /// At the Nyquist frequency, where `L` is real.
    Nyquist,
}

/// One crossing: its frequency and the margin there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Frequency in Hz.
    pub hz: f64,
    /// Phase margin in degrees (gain crossovers) or gain margin in dB (phase crossovers).
    pub margin: f64,
    /// Set when the crossing is an end of the axis.
    pub endpoint: Option<Endpoint>,
}

/// The modulus margin `min |1 + L|` (the distance of the Nyquist curve to −1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modulus {
    /// `min |1 + L|`.
    pub value: f64,
    /// Where, Hz.
    pub hz: f64,
}

/// All margins of a loop, ascending in frequency.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Margins {
    /// Gain crossovers `|L| = 1`, each with its phase margin `180° + ∠L` in degrees.
    pub gain_crossovers: Vec<Crossing>,
    /// The delay margin of each gain crossover, in samples: the extra delay that turns
    /// its phase margin to zero, `(PM mod 360°) / ωT`.
    pub delay_margins: Vec<f64>,
    /// Phase crossovers `∠L = −180°`, each with its gain margin `−20 log₁₀|L|` in dB.
    pub phase_crossovers: Vec<Crossing>,
    /// The modulus margin, `None` when `L` is infinite everywhere it was evaluated.
    pub modulus: Option<Modulus>,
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

/// The frequencies of the search, ascending: a log grid from `lo` to just below Nyquist
/// and, around each pole and zero within [`REFINE_REACH`] of the unit circle, points
/// spaced a quarter of its distance to the circle.
fn search_grid(l: &Zpk, fs: f64, lo: f64) -> Vec<f64> {
    let hi = fs * 0.5 * (1.0 - 1e-12);
    let (a, b) = (lo.ln(), hi.ln());
    let mut f: Vec<f64> = (0..GRID_POINTS)
        .map(|i| (a + (b - a) * i as f64 / (GRID_POINTS - 1) as f64).exp())
        .collect();
    for p in l.poles.iter().chain(&l.zeros) {
        let dist = (1.0 - p.norm()).abs();
        if dist > REFINE_REACH || p.im < 0.0 {
            continue;
        }
        let width = dist.max(1e-13);
        let angle = p.arg();
        for k in -80..=80 {
            let th = angle + width * f64::from(k) / 4.0;
            f.push(th * fs / std::f64::consts::TAU);
        }
        for m in [8.0, 16.0, 32.0, 64.0, 128.0] {
            for s in [-1.0, 1.0] {
                f.push((angle + s * width * m * 20.0) * fs / std::f64::consts::TAU);
            }
        }
    }
    f.retain(|&x| x >= lo && x <= hi && x.is_finite());
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// The start of the search: `fs·1e-6`, lowered in decades while a loop with an
/// integrator is still below 0 dB there (its gain crossover, where `|L|` rises through 1
/// toward DC, lies lower).
fn search_start(l: &Zpk, fs: f64) -> f64 {
    let at = |f: f64| l.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs));
    let integrator = l
        .poles
        .iter()
        .any(|p| (p - Complex64::new(1.0, 0.0)).norm() < 1e-6);
    let mut lo = fs * 1e-6;
    while integrator && at(lo).norm() < 1.0 && lo > fs * LOWEST_FRACTION {
        lo /= 10.0;
    }
    lo
}

/// Every crossing and the modulus margin of the loop gain `l` at sample rate `fs`.
pub fn margins(l: &Zpk, fs: f64) -> Margins {
    let at = |f: f64| l.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs));
    let lo = search_start(l, fs);
    let grid = search_grid(l, fs, lo);
    let vals: Vec<Complex64> = grid.iter().map(|&f| at(f)).collect();
    let mut out = Margins::default();
    let log_mag = |z: Complex64| z.norm().ln();
    let nyquist = fs * 0.5;
    for i in 1..grid.len() {
        let (f0, f1) = (grid[i - 1], grid[i]);
        let (l0, l1) = (vals[i - 1], vals[i]);
        let (g0, g1) = (log_mag(l0), log_mag(l1));
        if g0.is_finite() && g1.is_finite() && (g0 > 0.0) != (g1 > 0.0) {
            let f = bisect(|f| log_mag(at(f)), f0, f1, g0);
            out.gain_crossovers.push(Crossing {
                hz: f,
                margin: wrap_degrees(180.0 + at(f).arg().to_degrees()),
                endpoint: None,
            });
        }
        if (l0.im >= 0.0) != (l1.im >= 0.0) && (l0.re < 0.0 || l1.re < 0.0) {
            let f = bisect(|f| at(f).im, f0, f1, l0.im);
            let lf = at(f);
            if lf.re < 0.0 && lf.im.abs() <= 1e-6 * lf.norm() {
                out.phase_crossovers.push(Crossing {
                    hz: f,
                    margin: -20.0 * lf.norm().log10(),
                    endpoint: None,
                });
            }
        }
    }
    endpoints(l, fs, &mut out);
    out.gain_crossovers.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    out.phase_crossovers.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    out.delay_margins = out
        .gain_crossovers
        .iter()
        .map(|c| {
            let pm = c.margin.rem_euclid(360.0).to_radians();
            pm / (std::f64::consts::TAU * c.hz / fs)
        })
        .collect();
    out.modulus = modulus(&grid, &vals, at, nyquist);
    out
}

/// Whether `l` has a pole at `z` to within what rounding can tell: the `k` poles nearest
/// `z` (within 1e-3) all lie inside the radius by which rounding the coefficients of a
/// `k`-fold root moves it, `(ε·Π(1 + |pᵢ|) / Π_others |z − pⱼ|)^(1/k)` (times 4): a
/// type-3 loop given by coefficients has its triple pole at 1 split by about 1e-5.
fn pole_at(l: &Zpk, z: f64) -> bool {
    let z = Complex64::new(z, 0.0);
    let near: Vec<f64> = l
        .poles
        .iter()
        .map(|p| (p - z).norm())
        .filter(|&d| d < 1e-3)
        .collect();
    let k = near.len();
    if k == 0 {
        return false;
    }
    let scale: f64 = l.poles.iter().map(|p| 1.0 + p.norm()).product();
    let others: f64 = l
        .poles
        .iter()
        .map(|p| (p - z).norm())
        .filter(|&d| d >= 1e-3)
        .product();
    let radius = 4.0 * (f64::EPSILON * scale / others).powf(1.0 / k as f64);
    near.iter().all(|&d| d <= radius)
}

/// Crossings at the ends of the axis, where `L` is real and `Im L` has no sign change.
/// An end where `L` has a pole (to within rounding, [`pole_at`]) or `|L|` beyond `1/ε`
/// has no crossing: `L` is infinite there.
fn endpoints(l: &Zpk, fs: f64, out: &mut Margins) {
    let at_end = |z: f64| l.eval_z(Complex64::new(z, 0.0));
    for (z, hz, end) in [
        (-1.0, fs * 0.5, Endpoint::Nyquist),
        (1.0, 0.0, Endpoint::Dc),
    ] {
        let v = at_end(z);
        if !(v.re.is_finite() && v.norm() > 0.0 && v.norm() < 1.0 / f64::EPSILON) || pole_at(l, z) {
            continue;
        }
        // A crossing the grid found a hair inside the end is this one.
        let near = |c: &Crossing| (c.hz - hz).abs() <= 1e-9 * fs;
        out.phase_crossovers.retain(|c| !near(c));
        out.gain_crossovers.retain(|c| !near(c));
        if v.re < 0.0 {
            out.phase_crossovers.push(Crossing {
                hz,
                margin: -20.0 * v.norm().log10(),
                endpoint: Some(end),
            });
        }
        if (v.norm() - 1.0).abs() <= 1e-12 {
            out.gain_crossovers.push(Crossing {
                hz,
                margin: wrap_degrees(180.0 + v.arg().to_degrees()),
                endpoint: Some(end),
            });
        }
    }
}

/// `min |1 + L|` over the grid, refined by golden-section search around the smallest.
fn modulus(
    grid: &[f64],
    vals: &[Complex64],
    at: impl Fn(f64) -> Complex64,
    nyquist: f64,
) -> Option<Modulus> {
    let (i, _) = vals
        .iter()
        .enumerate()
        .map(|(i, v)| (i, (v + 1.0).norm()))
        .filter(|(_, d)| d.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let (mut a, mut b) = (grid[i.saturating_sub(1)], grid[(i + 1).min(grid.len() - 1)]);
    let d = |f: f64| (at(f) + 1.0).norm();
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (c, e) = (b - g * (b - a), a + g * (b - a));
        if d(c) < d(e) {
            b = e;
        } else {
            a = c;
        }
    }
    let f = 0.5 * (a + b);
    let (best_f, best) = [(f, d(f)), (grid[i], d(grid[i]))]
        .into_iter()
        .min_by(|x, y| x.1.total_cmp(&y.1))?;
    // The end at Nyquist, where the grid stops short.
    let ny = d(nyquist);
    Some(if ny.is_finite() && ny < best {
        Modulus {
            value: ny,
            hz: nyquist,
        }
    } else {
        Modulus {
            value: best,
            hz: best_f,
        }
    })
}

/// Bisection for a sign change of `g` on `[f0, f1]`; `g0 = g(f0)`.
fn bisect(g: impl Fn(f64) -> f64, f0: f64, f1: f64, g0: f64) -> f64 {
    let (mut lo, mut hi) = (f0, f1);
    let s0 = g0 >= 0.0;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (g(mid) >= 0.0) == s0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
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

    #[test]
    fn wrap() {
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-180.0), 180.0);
        assert_eq!(wrap_degrees(45.0), 45.0);
        assert_eq!(wrap_degrees(-540.0), 180.0);
    }

    #[test]
    fn a_phase_crossover_at_nyquist_is_found_and_flagged() {
        // L = 1/(z − 1) = q/(1 − q): L(−1) = −1/2, a gain margin of 2 (6.02 dB) at Nyquist.
        let l = Zpk::new(vec![], vec![Complex64::new(1.0, 0.0)], 1.0, 1);
        let m = margins(&l, 1.0);
        let gm = m.gain_margin().unwrap();
        assert_eq!(gm.endpoint, Some(Endpoint::Nyquist));
        assert!((gm.margin - 20.0 * 2f64.log10()).abs() < 1e-12);
        assert_eq!(gm.hz, 0.5);
    }

    #[test]
    fn a_type_1_loop_sampled_fast_has_its_phase_margin() {
        // k q/(1 − q) with its crossover at 5e-8 of the sample rate: PM ≈ 90°.
        let fs = 1e6;
        let k = std::f64::consts::TAU * 0.05 / fs;
        let l = Zpk::new(vec![], vec![Complex64::new(1.0, 0.0)], k, 1);
        let m = margins(&l, fs);
        let pm = m.phase_margin().unwrap();
        assert!((pm.hz - 0.05).abs() < 1e-6, "{pm:?}");
        assert!((pm.margin - 90.0).abs() < 1e-3, "{pm:?}");
        // Its delay margin: PM / ωT samples.
        let want = std::f64::consts::FRAC_PI_2 / (std::f64::consts::TAU * pm.hz / fs);
        assert!((m.delay_margins[0] / want - 1.0).abs() < 1e-3);
    }
}
