//! Input shapers: a train of impulses that, convolved with a move, leaves no residual
//! vibration in one mode (Singer & Seering 1990: ZV, ZVD; Singhose et al. 1994: EI).
//!
//! For a mode of `ω = 2πf` and damping `ζ`, with damped period `Td = 2π/(ω√(1 − ζ²))` and
//! `K = exp(−ζπ/√(1 − ζ²))`:
//!
//! | shaper | amplitudes | times | residual vibration at the mode |
//! |---|---|---|---|
//! | ZV  | `[1, K] / (1 + K)` | `0, Td/2` | 0 |
//! | ZVD | `[1, 2K, K²] / (1 + K)²` | `0, Td/2, Td` | 0, and its slope in `ω` |
//! | EI  | solved from its definition ([`super::ei`]) | `0, ≈ Td/2, ≈ Td` | `V` = 5 %, the hump's peak |
//!
//! EI is Singhose's extra-insensitive shaper: the vibration at the mode is held at the
//! tolerance `V` instead of zero, at the peak of a hump between two zeros either side of
//! it, which widens the band it suppresses. Undamped it is Singhose's closed form
//! `[(1 + V)/4, (1 − V)/2, (1 + V)/4]` at `0, Td/2, Td`; damped, amplitudes and times are
//! solved from the definition by Newton's method (at ζ = 0.1: `0.354713, 0.453421,
//! 0.191866` at `t/Td = 0, 0.5026, 0.9959`). An earlier closed form that weighted the
//! outer impulses as ZVD's (`A₃ = K²A₁`) kept `V` at the mode but moved the hump's peak
//! off it and left minima of 1 % instead of zeros.
//!
//! The residual vibration of a shaper is the mode's free vibration after the last impulse,
//! as a fraction of an unshaped step's: `V(ω, ζ) = e^{−ζω t_N} |Σ Aⱼ e^{(ζω + iω√(1−ζ²)) tⱼ}|`.

use std::f64::consts::PI;

use crate::error::{Error, Result};

/// The residual vibration EI holds at its mode.
pub const EI_TOLERANCE: f64 = 0.05;

/// Which shaper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaperKind {
    /// Zero vibration: two impulses, half a damped period long.
    Zv,
    /// Zero vibration and derivative: three impulses, one damped period long.
    Zvd,
    /// Extra-insensitive (5 % at the mode): three impulses, one damped period long.
    Ei,
}

impl ShaperKind {
    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            ShaperKind::Zv => "ZV",
            ShaperKind::Zvd => "ZVD",
            ShaperKind::Ei => "EI",
        }
    }
}

/// A shaper tuned to one mode, its impulse times in samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputShaper {
    kind: ShaperKind,
    hz: f64,
    zeta: f64,
    /// `(time in samples, amplitude)`, the first `count` used.
    impulses: [(f64, f64); 3],
    count: usize,
}

impl InputShaper {
    /// A shaper of `kind` for the mode `hz`, `zeta`, at sample rate `fs`.
    ///
    /// Errors: a frequency that is not positive and finite, a damping outside `[0, 1)`,
    /// and an EI whose defining equations have no solution with positive impulses (heavy
    /// damping: use ZVD).
    pub fn new(kind: ShaperKind, hz: f64, zeta: f64, fs: f64) -> Result<Self> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(Error::OutOfRange {
                what: "the shaper's frequency (Hz)".into(),
                expected: "positive and finite".into(),
                value: hz,
            });
        }
        if !(zeta.is_finite() && (0.0..1.0).contains(&zeta)) {
            return Err(Error::OutOfRange {
                what: "the shaper's damping ratio".into(),
                expected: "at least 0 and below 1".into(),
                value: zeta,
            });
        }
        let root = (1.0 - zeta * zeta).sqrt();
        let half_period = fs / (2.0 * hz * root);
        let k = (-zeta * PI / root).exp();
        let (impulses, count) = match kind {
            ShaperKind::Zv => (
                [
                    (0.0, 1.0 / (1.0 + k)),
                    (half_period, k / (1.0 + k)),
                    (0.0, 0.0),
                ],
                2,
            ),
            ShaperKind::Zvd => {
                let s = (1.0 + k) * (1.0 + k);
                (
                    [
                        (0.0, 1.0 / s),
                        (half_period, 2.0 * k / s),
                        (2.0 * half_period, k * k / s),
                    ],
                    3,
                )
            }
            ShaperKind::Ei => {
                // Solved from EI's definition (`super::ei`), times in radians of the mode.
                let (imp, _) = super::ei::solve(zeta, EI_TOLERANCE)?;
                let samples = |tau: f64| tau / (2.0 * PI * hz) * fs;
                (imp.map(|(tau, a)| (samples(tau), a)), 3)
            }
        };
        Ok(Self {
            kind,
            hz,
            zeta,
            impulses,
            count,
        })
    }

    /// Which shaper.
    pub fn kind(&self) -> ShaperKind {
        self.kind
    }

    /// The mode it is tuned to, Hz.
    pub fn hz(&self) -> f64 {
        self.hz
    }

    /// The mode's damping ratio.
    pub fn zeta(&self) -> f64 {
        self.zeta
    }

    /// `(time in samples, amplitude)` of each impulse; the amplitudes sum to 1.
    pub fn impulses(&self) -> &[(f64, f64)] {
        &self.impulses[..self.count]
    }

    /// The time of the last impulse, samples: what the shaper adds to a move.
    pub fn length(&self) -> f64 {
        self.impulses()[self.count - 1].0
    }

    /// Name as printed: `ZV 5 kHz ζ 0.1`.
    pub fn name(&self) -> String {
        format!(
            "{} {} Hz ζ {}",
            self.kind.name(),
            crate::error::Short(self.hz),
            crate::error::Short(self.zeta)
        )
    }

    /// The residual vibration this shaper leaves in a mode of `hz`, `zeta` at sample rate
    /// `fs`, as a fraction of an unshaped step's (the module's `V(ω, ζ)`).
    pub fn residual_vibration(&self, hz: f64, zeta: f64, fs: f64) -> f64 {
        let w = 2.0 * PI * hz;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let t_end = self.length() / fs;
        let (mut c, mut s) = (0.0, 0.0);
        for &(t, a) in self.impulses() {
            let t = t / fs;
            let decay = (-zeta * w * (t_end - t)).exp();
            c += a * decay * (wd * t).cos();
            s += a * decay * (wd * t).sin();
        }
        c.hypot(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const FS: f64 = 15_000.0;

    #[test]
    fn amplitudes_sum_to_one_and_times_are_half_periods() {
        for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Ei] {
            for zeta in [0.0, 0.04, 0.1, 0.3] {
                let s = InputShaper::new(kind, 500.0, zeta, FS).unwrap();
                let sum: f64 = s.impulses().iter().map(|i| i.1).sum();
                assert_relative_eq!(sum, 1.0, max_relative = 1e-15);
                assert!(s.impulses().iter().all(|i| i.1 > 0.0));
                let half = FS / (2.0 * 500.0 * (1.0 - zeta * zeta).sqrt());
                for (j, &(t, _)) in s.impulses().iter().enumerate() {
                    if kind == ShaperKind::Ei && zeta > 0.0 {
                        // Damped EI's times are solved for (its definition is tested in
                        // `seek::ei`): within 10 % of the half periods.
                        assert!((t - j as f64 * half).abs() <= 0.1 * half, "{kind:?} {zeta}");
                    } else {
                        assert_relative_eq!(t, j as f64 * half, max_relative = 1e-15);
                    }
                }
            }
        }
    }

    #[test]
    fn zv_and_zvd_leave_no_vibration_at_their_mode() {
        for zeta in [0.0, 0.02, 0.1, 0.5, 0.9] {
            for hz in [40.0, 3500.0] {
                for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
                    let s = InputShaper::new(kind, hz, zeta, FS).unwrap();
                    assert!(
                        s.residual_vibration(hz, zeta, FS) < 1e-14,
                        "{kind:?} {zeta}"
                    );
                }
                // ZVD's vibration is also flat in frequency at the mode: a 1 % error leaves
                // about 1e-4 of it, ZV's about 1e-2.
                let zvd = InputShaper::new(ShaperKind::Zvd, hz, zeta, FS).unwrap();
                let zv = InputShaper::new(ShaperKind::Zv, hz, zeta, FS).unwrap();
                let off = hz * 1.01;
                assert!(
                    zvd.residual_vibration(off, zeta, FS)
                        < 0.1 * zv.residual_vibration(off, zeta, FS)
                );
            }
        }
    }

    #[test]
    fn ei_holds_its_tolerance_at_the_mode_and_widens_the_band() {
        // Undamped: Singhose's closed form, zeros at ω(1 ± δ) and V ≤ 5 % between them.
        let s = InputShaper::new(ShaperKind::Ei, 100.0, 0.0, FS).unwrap();
        let a: Vec<f64> = s.impulses().iter().map(|i| i.1).collect();
        assert_relative_eq!(a[0], 1.05 / 4.0, max_relative = 1e-15);
        assert_relative_eq!(a[1], 0.95 / 2.0, max_relative = 1e-15);
        assert_relative_eq!(a[2], 1.05 / 4.0, max_relative = 1e-15);
        for zeta in [0.0, 0.05, 0.2] {
            let s = InputShaper::new(ShaperKind::Ei, 100.0, zeta, FS).unwrap();
            assert_relative_eq!(
                s.residual_vibration(100.0, zeta, FS),
                EI_TOLERANCE,
                max_relative = 1e-12
            );
            // Over ±20 % of the mode EI keeps the vibration near its tolerance; ZVD,
            // exact at the mode, lets half as much again through at the edges.
            let zvd = InputShaper::new(ShaperKind::Zvd, 100.0, zeta, FS).unwrap();
            let ei_max = worst_within(&s, zeta, 0.2);
            assert!(ei_max <= 1.1 * EI_TOLERANCE, "ζ {zeta}: EI {ei_max}");
            if zeta <= 0.05 {
                let zvd_max = worst_within(&zvd, zeta, 0.2);
                assert!(zvd_max > 1.5 * EI_TOLERANCE, "ζ {zeta}: ZVD {zvd_max}");
            }
        }
        // What ZVD lets through over ±20 % (docs/design.md quotes these).
        for (zeta, want) in [(0.0, 0.0955), (0.05, 0.0839), (0.1, 0.0731)] {
            let zvd = InputShaper::new(ShaperKind::Zvd, 100.0, zeta, FS).unwrap();
            let got = worst_within(&zvd, zeta, 0.2);
            assert!((got - want).abs() < 5e-4, "ζ {zeta}: ZVD {got}");
        }
        // A vibration minimum near zero on each side of the mode.
        let s = InputShaper::new(ShaperKind::Ei, 100.0, 0.0, FS).unwrap();
        for range in [(80.0, 100.0), (100.0, 120.0)] {
            let min = (0..=2000)
                .map(|i| range.0 + (range.1 - range.0) * f64::from(i) / 2000.0)
                .map(|hz| s.residual_vibration(hz, 0.0, FS))
                .fold(f64::INFINITY, f64::min);
            assert!(min < 1e-3, "{range:?}: {min}");
        }
    }

    /// The largest vibration `s` leaves within `±band` of 100 Hz (0.1 Hz steps).
    fn worst_within(s: &InputShaper, zeta: f64, band: f64) -> f64 {
        let steps = (1000.0 * band) as i32;
        (-steps..=steps)
            .map(|i| 100.0 + 0.1 * f64::from(i))
            .map(|hz| s.residual_vibration(hz, zeta, FS))
            .fold(0.0, f64::max)
    }

    #[test]
    fn bad_modes_are_named() {
        assert!(InputShaper::new(ShaperKind::Zv, 0.0, 0.1, FS).is_err());
        assert!(InputShaper::new(ShaperKind::Zv, f64::NAN, 0.1, FS).is_err());
        assert!(InputShaper::new(ShaperKind::Zv, 100.0, 1.0, FS).is_err());
        assert!(InputShaper::new(ShaperKind::Zv, 100.0, -0.1, FS).is_err());
        let e = InputShaper::new(ShaperKind::Ei, 100.0, 0.9, FS).unwrap_err();
        assert!(e.to_string().contains("use ZVD"), "{e}");
    }
}
