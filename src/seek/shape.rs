//! The normalized shapes of a move, `f(s)` for `s = t/Tm`: 0 at `s ≤ 0`, 1 at `s ≥ 1`,
//! non-decreasing, each in closed form so that a sampled `yd` is exact on the grid.
//!
//! | shape | `f''` (acceleration) | continuous up to |
//! |---|---|---|
//! | bang-bang (the paper's) | `+4` then `−4` | velocity |
//! | S-curve (jerk fraction `α`) | trapezoids, jerk `±A/w`, `w = α/4` | acceleration |
//! | minimum-jerk `10s³ − 15s⁴ + 6s⁵` | `60s(1 − s)(1 − 2s)` | acceleration (zero at both ends) |
//! | cycloid `s − sin(2πs)/2π` | `2π sin 2πs` | acceleration (zero at both ends) |

use std::f64::consts::TAU;

/// The shape of a move, normalized to unit distance and unit duration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Shape {
    /// Constant acceleration `+a` for half the move, then `−a` (the paper's).
    #[default]
    BangBang,
    /// Jerk-limited: each half's acceleration is a trapezoid whose two ramps together take
    /// `jerk_fraction` of the half (`→ 0`: bang-bang; `1`: triangular acceleration).
    SCurve {
        /// Fraction of each half of the move spent ramping the acceleration, in `(0, 1]`.
        jerk_fraction: f64,
    },
    /// The minimum-jerk quintic `10s³ − 15s⁴ + 6s⁵`.
    MinimumJerk,
    /// The cycloid `s − sin(2πs)/(2π)`: sinusoidal acceleration, velocity `1 − cos 2πs`.
    Cycloid,
}

impl Shape {
    /// Family name as printed (`bang-bang`, `s-curve`, `minimum-jerk`, `cycloid`).
    pub fn family(self) -> &'static str {
        match self {
            Shape::BangBang => "bang-bang",
            Shape::SCurve { .. } => "s-curve",
            Shape::MinimumJerk => "minimum-jerk",
            Shape::Cycloid => "cycloid",
        }
    }

    /// Name with its parameter: `s-curve 0.5`.
    pub fn name(self) -> String {
        match self {
            Shape::SCurve { jerk_fraction } => {
                format!("s-curve {}", crate::error::Short(jerk_fraction))
            }
            other => other.family().to_string(),
        }
    }

    /// The shape's own parameter, if it has one.
    pub fn parameter(self) -> Option<f64> {
        match self {
            Shape::SCurve { jerk_fraction } => Some(jerk_fraction),
            _ => None,
        }
    }

    /// `f(s)`.
    pub fn at(self, s: f64) -> f64 {
        self.derivatives(s)[0]
    }

    /// `[f, f', f'']` at `s` (derivatives with respect to `s`); outside `[0, 1]` the move
    /// is at rest.
    pub fn derivatives(self, s: f64) -> [f64; 3] {
        if s <= 0.0 {
            return [0.0; 3];
        }
        if s >= 1.0 {
            return [1.0, 0.0, 0.0];
        }
        match self {
            Shape::BangBang => {
                if s <= 0.5 {
                    [2.0 * s * s, 4.0 * s, 4.0]
                } else {
                    let r = 1.0 - s;
                    [1.0 - 2.0 * r * r, 4.0 * r, -4.0]
                }
            }
            Shape::SCurve { jerk_fraction } => s_curve(jerk_fraction, s),
            Shape::MinimumJerk => {
                let r = 1.0 - s;
                [
                    s * s * s * (10.0 + s * (-15.0 + 6.0 * s)),
                    30.0 * s * s * r * r,
                    60.0 * s * r * (1.0 - 2.0 * s),
                ]
            }
            Shape::Cycloid => [
                s - (TAU * s).sin() / TAU,
                1.0 - (TAU * s).cos(),
                TAU * (TAU * s).sin(),
            ],
        }
    }

    /// The fraction `s*` of the duration at which the continuous shape enters the band
    /// `|f − 1| ≤ β` (for good: the shape is non-decreasing).
    ///
    /// Bang-bang in closed form: `1 − √(β/2)` for `β ≤ ½` (≈ 0.842 at ±5 %), `√((1 − β)/2)`
    /// above; the others by bisection to the last bit.
    pub fn band_entry(self, beta: f64) -> f64 {
        match self {
            Shape::BangBang => {
                if beta <= 0.5 {
                    1.0 - (beta / 2.0).sqrt()
                } else {
                    ((1.0 - beta) / 2.0).sqrt()
                }
            }
            _ => bisect(|s| self.at(s) >= 1.0 - beta, 0.0, 1.0),
        }
    }
}

/// The bracket `[lo, hi]` of `reached`'s switch (monotone: false then true) halved until
/// no representable point is left inside it, or until `done(lo, hi)`.
fn bracket(
    reached: impl Fn(f64) -> bool,
    mut lo: f64,
    mut hi: f64,
    done: impl Fn(f64, f64) -> bool,
) -> (f64, f64) {
    for _ in 0..200 {
        if done(lo, hi) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if reached(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo, hi)
}

/// The smallest `x` in `[lo, hi]` with `reached(x)` (monotone: false then true), to the
/// last representable bit of the bracket.
pub(crate) fn bisect(reached: impl Fn(f64) -> bool, lo: f64, hi: f64) -> f64 {
    bracket(reached, lo, hi, |_, _| false).1
}

/// Whether [`bisect`]`(reached, lo, hi) ≥ x`, decided as soon as the bracket is on one
/// side of `x`: the bisection's result is its last `hi`, which never rises and never
/// falls below `lo`, so the answer is the one the whole bisection gives.
pub(crate) fn bisect_at_least(reached: impl Fn(f64) -> bool, lo: f64, hi: f64, x: f64) -> bool {
    bracket(reached, lo, hi, |lo, hi| lo >= x || hi < x).1 >= x
}

/// The S-curve's `[f, f', f'']`: on the first half the acceleration ramps up over `w`,
/// holds, ramps down over `w` (`w = α/4`); the second half mirrors it,
/// `f(s) = 1 − f(1 − s)`. Its peak acceleration `A` makes `f(½) = ½`.
fn s_curve(alpha: f64, s: f64) -> [f64; 3] {
    if s > 0.5 {
        let [f, v, a] = s_curve(alpha, 1.0 - s);
        return [1.0 - f, v, -a];
    }
    let h = 0.5;
    let w = alpha.clamp(f64::MIN_POSITIVE, 1.0) / 4.0;
    let hold = h - 2.0 * w;
    // Unit peak acceleration: velocity and position at the ends of the ramp and the hold.
    let (v1, p1) = (w / 2.0, w * w / 6.0);
    let (v2, p2) = (v1 + hold, p1 + v1 * hold + hold * hold / 2.0);
    let p3 = p2 + v2 * w + w * w / 3.0;
    let peak = 0.5 / p3;
    let [f, v, a] = if s <= w {
        [s * s * s / (6.0 * w), s * s / (2.0 * w), s / w]
    } else if s <= h - w {
        let t = s - w;
        [p1 + v1 * t + t * t / 2.0, v1 + t, 1.0]
    } else {
        let t = s - (h - w);
        [
            p2 + v2 * t + t * t / 2.0 - t * t * t / (6.0 * w),
            v2 + t - t * t / (2.0 * w),
            1.0 - t / w,
        ]
    };
    [peak * f, peak * v, peak * a]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const ALL: [Shape; 6] = [
        Shape::BangBang,
        Shape::SCurve { jerk_fraction: 0.2 },
        Shape::SCurve { jerk_fraction: 0.6 },
        Shape::SCurve { jerk_fraction: 1.0 },
        Shape::MinimumJerk,
        Shape::Cycloid,
    ];

    /// The joints of a shape, where a piece ends.
    fn joints(shape: Shape) -> Vec<f64> {
        match shape {
            Shape::BangBang => vec![0.0, 0.5, 1.0],
            Shape::SCurve { jerk_fraction } => {
                let w = jerk_fraction / 4.0;
                vec![0.0, w, 0.5 - w, 0.5, 0.5 + w, 1.0 - w, 1.0]
            }
            _ => vec![0.0, 1.0],
        }
    }

    #[test]
    fn every_shape_runs_from_rest_to_rest_through_one_half() {
        for shape in ALL {
            assert_eq!(shape.at(0.0), 0.0);
            assert_eq!(shape.at(1.0), 1.0);
            assert_relative_eq!(shape.at(0.5), 0.5, max_relative = 1e-15);
            // Odd symmetry about the midpoint, non-decreasing.
            let mut prev = 0.0;
            for i in 0..=1000 {
                let s = f64::from(i) / 1000.0;
                let f = shape.at(s);
                assert!(f >= prev - 1e-15, "{shape:?} at {s}");
                assert_relative_eq!(f + shape.at(1.0 - s), 1.0, max_relative = 1e-14);
                prev = f;
            }
        }
    }

    #[test]
    fn the_closed_form_derivatives_are_the_derivatives() {
        // Central differences of f and f' against f' and f'' away from the joints.
        let h = 1e-6;
        for shape in ALL {
            let js = joints(shape);
            for i in 1..200 {
                let s = f64::from(i) / 200.0 + 1.3e-3;
                if js.iter().any(|j| (s - j).abs() < 1e-4) || s >= 1.0 {
                    continue;
                }
                let [_, v, a] = shape.derivatives(s);
                let dv = (shape.at(s + h) - shape.at(s - h)) / (2.0 * h);
                let da = (shape.derivatives(s + h)[1] - shape.derivatives(s - h)[1]) / (2.0 * h);
                assert!((dv - v).abs() < 1e-7, "{shape:?} f' at {s}: {dv} vs {v}");
                assert!((da - a).abs() < 1e-5, "{shape:?} f'' at {s}: {da} vs {a}");
            }
        }
    }

    #[test]
    fn each_shape_is_as_smooth_as_its_definition_says() {
        let e = 1e-12;
        for shape in ALL {
            for &j in &joints(shape) {
                let left = shape.derivatives(j - e);
                let right = shape.derivatives(j + e);
                // Position and velocity are continuous for every shape (rest at both ends).
                assert!((left[0] - right[0]).abs() < 1e-10, "{shape:?} f at {j}");
                assert!((left[1] - right[1]).abs() < 1e-9, "{shape:?} f' at {j}");
                let jump = (left[2] - right[2]).abs();
                match shape {
                    // Bang-bang's acceleration jumps by its full swing at every joint.
                    Shape::BangBang => assert!(jump >= 4.0 - 1e-9, "{j}: {jump}"),
                    // The others are continuous in acceleration too (zero at both ends).
                    _ => assert!(jump < 1e-8, "{shape:?} f'' at {j}: {jump}"),
                }
            }
        }
        // The S-curve's jerk is bounded: its acceleration moves by at most A/w per unit s.
        let shape = Shape::SCurve { jerk_fraction: 0.4 };
        let peak = shape.derivatives(0.25)[2];
        let w = 0.1;
        for i in 0..1000 {
            let s = f64::from(i) / 1000.0;
            let d = (shape.derivatives(s + 1e-7)[2] - shape.derivatives(s)[2]) / 1e-7;
            assert!(d.abs() <= peak / w * (1.0 + 1e-6), "jerk at {s}: {d}");
        }
    }

    #[test]
    fn the_s_curve_tends_to_bang_bang_and_to_triangular_acceleration() {
        let thin = Shape::SCurve {
            jerk_fraction: 1e-9,
        };
        for s in [0.1, 0.3, 0.5, 0.7, 0.9] {
            assert_relative_eq!(thin.at(s), Shape::BangBang.at(s), max_relative = 1e-8);
        }
        // α = 1: each half's acceleration is a triangle of height 8, and f(¼) = 1/12.
        let tri = Shape::SCurve { jerk_fraction: 1.0 };
        assert_relative_eq!(tri.derivatives(0.25)[2], 8.0, max_relative = 1e-14);
        assert_relative_eq!(tri.at(0.25), 1.0 / 12.0, max_relative = 1e-14);
    }

    #[test]
    fn band_entry_puts_the_shape_on_the_band_edge() {
        let s = Shape::BangBang.band_entry(0.05);
        assert_relative_eq!(s, 1.0 - 0.025_f64.sqrt(), max_relative = 1e-15);
        assert_relative_eq!(Shape::BangBang.at(s), 0.95, max_relative = 1e-14);
        let s = Shape::BangBang.band_entry(0.7);
        assert_relative_eq!(Shape::BangBang.at(s), 0.3, max_relative = 1e-14);
        for shape in ALL {
            for beta in [0.01, 0.05, 0.3, 0.7] {
                let s = shape.band_entry(beta);
                assert_relative_eq!(shape.at(s), 1.0 - beta, max_relative = 1e-13);
                assert!(shape.at(s * (1.0 - 1e-9)) < 1.0 - beta);
            }
        }
    }
}
