//! The residual vibration's spectrum, as the benchmark asks for it: the head's distance
//! from the target from the moment the seek is in the band to 10 ms later, as a one-sided
//! amplitude spectrum (a sinusoid of amplitude `a` on a bin reads `a`; rectangular window).

use num_complex::Complex64;

/// The residual vibration of one seek.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Which member it is (the worst of the row).
    pub member: String,
    /// Where the window starts, samples after the seek start (the seek time).
    pub from: f64,
    /// Bin frequencies, Hz (0 up to the grid's Nyquist frequency).
    pub hz: Vec<f64>,
    /// Amplitude of each bin, output units.
    pub amplitude: Vec<f64>,
}

impl Residual {
    /// The `count` largest local peaks (above DC), largest first: `(Hz, amplitude)`.
    pub fn peaks(&self, count: usize) -> Vec<(f64, f64)> {
        let a = &self.amplitude;
        let mut p: Vec<(f64, f64)> = (1..a.len())
            .filter(|&k| a[k] >= a[k - 1] && a.get(k + 1).is_none_or(|&n| a[k] > n))
            .map(|k| (self.hz[k], a[k]))
            .collect();
        p.sort_by(|x, y| y.1.total_cmp(&x.1));
        p.truncate(count);
        p
    }
}

/// One-sided amplitude spectrum of `e` sampled every `dt` seconds: bins `k/(N·dt)` for
/// `k = 0 … N/2`, amplitude `|Σ eₙ e^{−2πikn/N}|·2/N` (`1/N` at DC and at Nyquist).
pub fn amplitude_spectrum(e: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = e.len();
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let bins = n / 2 + 1;
    let mut hz = Vec::with_capacity(bins);
    let mut amp = Vec::with_capacity(bins);
    for k in 0..bins {
        // The twiddle by recurrence would drift over thousands of points; by angle it
        // does not.
        let sum: Complex64 = e
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let phase = -std::f64::consts::TAU * ((k * i) % n) as f64 / n as f64;
                Complex64::from_polar(v, phase)
            })
            .sum();
        let edge = k == 0 || (n.is_multiple_of(2) && k == n / 2);
        hz.push(k as f64 / (n as f64 * dt));
        amp.push(sum.norm() * if edge { 1.0 } else { 2.0 } / n as f64);
    }
    (hz, amp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinusoid_on_a_bin_reads_its_amplitude_and_frequency() {
        let dt = 1e-4;
        let n = 1000; // 10 Hz bins
        let e: Vec<f64> = (0..n)
            .map(|i| 0.25 + 0.03 * (std::f64::consts::TAU * 370.0 * f64::from(i) * dt + 0.4).sin())
            .collect();
        let (hz, a) = amplitude_spectrum(&e, dt);
        assert_eq!(hz.len(), 501);
        assert!((a[0] - 0.25).abs() < 1e-12);
        assert!((hz[37] - 370.0).abs() < 1e-9 && (a[37] - 0.03).abs() < 1e-12);
        assert!(
            a.iter()
                .enumerate()
                .all(|(k, v)| k == 0 || k == 37 || *v < 1e-12)
        );
        let r = Residual {
            member: "m".into(),
            from: 0.0,
            hz,
            amplitude: a,
        };
        assert_eq!(r.peaks(1), vec![(r.hz[37], r.amplitude[37])]);
    }
}
