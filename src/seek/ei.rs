//! The extra-insensitive (EI) shaper, solved from its definition (Singhose, Seering &
//! Singer 1994): three impulses whose residual-vibration curve `V(ω)` is held at the
//! tolerance `V_tol` at the modelled mode, with its hump's peak there, and is zero at two
//! frequencies either side of it, which bound the band it suppresses.
//!
//! In time `τ = ω_m t` and frequency `r = ω/ω_m` the conditions depend on `ζ` alone. With
//! `s(r) = Σⱼ Aⱼ e^{(ζ + i√(1 − ζ²)) r τⱼ}` and `V(r) = e^{−ζ r τ₃} |s(r)|`, the unknowns
//! `A₁, A₂, A₃, τ₂, τ₃, r_lo, r_hi` (`τ₁ = 0`) solve
//!
//! ```text
//! A₁ + A₂ + A₃ = 1,   s(r_lo) = 0,   s(r_hi) = 0,   V(1) = V_tol,   V'(1) = 0
//! ```
//!
//! (seven real equations), by Newton's method from the undamped closed form
//! `[(1 + V)/4, (1 − V)/2, (1 + V)/4]` at `0, π, 2π` (exact at `ζ = 0`), continued in `ζ`.

use nalgebra::{SMatrix, SVector};
use num_complex::Complex64;

use crate::error::{Error, Result};

type V7 = SVector<f64, 7>;

/// `s(r)` of impulses `a` at times `tau`, damping `zeta`.
fn sum(a: [f64; 3], tau: [f64; 3], zeta: f64, r: f64) -> Complex64 {
    let lambda = Complex64::new(zeta, (1.0 - zeta * zeta).sqrt()) * r;
    (0..3).map(|j| a[j] * (lambda * tau[j]).exp()).sum()
}

/// The residual vibration `V(r)` of impulses `a` at `tau`.
pub fn vibration(a: [f64; 3], tau: [f64; 3], zeta: f64, r: f64) -> f64 {
    (-zeta * r * tau[2]).exp() * sum(a, tau, zeta, r).norm()
}

fn unpack(x: &V7) -> ([f64; 3], [f64; 3], f64, f64) {
    ([x[0], x[1], x[2]], [0.0, x[3], x[4]], x[5], x[6])
}

/// The seven conditions at `x`.
fn residual(x: &V7, zeta: f64, tolerance: f64) -> V7 {
    let (a, tau, lo, hi) = unpack(x);
    let (s_lo, s_hi) = (sum(a, tau, zeta, lo), sum(a, tau, zeta, hi));
    let h = 1e-5;
    let slope = (vibration(a, tau, zeta, 1.0 + h) - vibration(a, tau, zeta, 1.0 - h)) / (2.0 * h);
    V7::from([
        a[0] + a[1] + a[2] - 1.0,
        s_lo.re,
        s_lo.im,
        s_hi.re,
        s_hi.im,
        vibration(a, tau, zeta, 1.0) - tolerance,
        slope,
    ])
}

/// Newton's method from `x` for damping `zeta`; `None` unless it converges.
fn newton(mut x: V7, zeta: f64, tolerance: f64) -> Option<V7> {
    for _ in 0..60 {
        let f = residual(&x, zeta, tolerance);
        if f.norm() < 1e-13 {
            return Some(x);
        }
        let mut jac = SMatrix::<f64, 7, 7>::zeros();
        for k in 0..7 {
            let h = 1e-7 * x[k].abs().max(1.0);
            let (mut up, mut down) = (x, x);
            up[k] += h;
            down[k] -= h;
            let col =
                (residual(&up, zeta, tolerance) - residual(&down, zeta, tolerance)) / (2.0 * h);
            jac.set_column(k, &col);
        }
        let step = jac.lu().solve(&(-f))?;
        // Halve the step until the residual falls (the undamped start is close).
        let mut t = 1.0;
        let norm = f.norm();
        loop {
            let next = x + step * t;
            if residual(&next, zeta, tolerance).norm() < norm || t < 1e-6 {
                x = next;
                break;
            }
            t *= 0.5;
        }
    }
    (residual(&x, zeta, tolerance).norm() < 1e-11).then_some(x)
}

/// The undamped EI: Singhose's closed form, and its zeros `r = 1 ± δ` found from
/// `cos(π r) = −(1 + V)/(1 − V)·…` numerically (the solver refines them anyway).
fn undamped(tolerance: f64) -> V7 {
    let pi = std::f64::consts::PI;
    let (a1, a2) = ((1.0 + tolerance) / 4.0, (1.0 - tolerance) / 2.0);
    // s(r) = e^{iπr}(2a₁ cos(πr) + a₂): zero where cos(πr) = −a₂/(2a₁).
    let c = (-a2 / (2.0 * a1)).acos() / pi;
    V7::from([a1, a2, a1, pi, 2.0 * pi, c, 2.0 - c])
}

/// Three impulses `(τ, A)` and the two zero frequencies `(r_lo, r_hi)`.
pub type Ei = ([(f64, f64); 3], (f64, f64));

/// EI impulses `(τ, A)` for damping `zeta` and tolerance `tolerance`, `τ` in radians of
/// the undamped mode (`t = τ/ω_m`), and the two zero frequencies `r_lo, r_hi`.
pub fn solve(zeta: f64, tolerance: f64) -> Result<Ei> {
    let fail = || Error::Invalid {
        what: format!("an EI shaper at ζ = {}", crate::error::Short(zeta)),
        why: "its defining equations could not be solved with positive impulses at this \
              damping (the middle impulse shrinks toward zero as ζ grows; at ζ = 0.5 it is \
              0.14): too much damping for EI; use ZVD"
            .into(),
    };
    // Continue from ζ = 0 in steps, each Newton solve started from the last.
    let steps = (zeta / 0.02).ceil().max(1.0) as usize;
    let mut x = undamped(tolerance);
    for k in 1..=steps {
        let z = zeta * k as f64 / steps as f64;
        x = newton(x, z, tolerance).ok_or_else(fail)?;
    }
    let (a, tau, lo, hi) = unpack(&x);
    if a.iter().any(|&v| v <= 0.0) || !(0.0 < tau[1] && tau[1] < tau[2]) || !(lo < 1.0 && 1.0 < hi)
    {
        return Err(fail());
    }
    // The sum is 1 to the solver's 1e-13; make it 1 to rounding, as every shaper's is.
    let total = a[0] + a[1] + a[2];
    let a = a.map(|v| v / total);
    Ok(([(0.0, a[0]), (tau[1], a[1]), (tau[2], a[2])], (lo, hi)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heavy_damping_is_refused_and_zeta_one_half_still_solves() {
        let (imp, _) = solve(0.5, 0.05).unwrap();
        assert!((imp[1].1 - 0.1424).abs() < 1e-3, "{imp:?}");
        let e = solve(0.9, 0.05).unwrap_err();
        assert!(e.to_string().contains("use ZVD"), "{e}");
    }

    #[test]
    fn undamped_ei_is_singhoses_closed_form() {
        let (imp, (lo, hi)) = solve(0.0, 0.05).unwrap();
        let pi = std::f64::consts::PI;
        for (got, want) in imp
            .iter()
            .zip([(0.0, 0.2625), (pi, 0.475), (2.0 * pi, 0.2625)])
        {
            assert!(
                (got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12,
                "{imp:?}"
            );
        }
        assert!((lo + hi - 2.0).abs() < 1e-12, "symmetric zeros {lo} {hi}");
    }

    #[test]
    fn damped_ei_meets_its_definition() {
        for zeta in [0.05, 0.1, 0.2, 0.3] {
            let (imp, (lo, hi)) = solve(zeta, 0.05).unwrap();
            let a = [imp[0].1, imp[1].1, imp[2].1];
            let tau = [imp[0].0, imp[1].0, imp[2].0];
            assert!(vibration(a, tau, zeta, lo) < 1e-9, "ζ {zeta}: V(r_lo)");
            assert!(vibration(a, tau, zeta, hi) < 1e-9, "ζ {zeta}: V(r_hi)");
            assert!(
                (vibration(a, tau, zeta, 1.0) - 0.05).abs() < 1e-12,
                "ζ {zeta}"
            );
            // The hump peaks at the mode: V is lower just either side.
            for r in [0.99, 1.01] {
                assert!(vibration(a, tau, zeta, r) < 0.05, "ζ {zeta}: V({r})");
            }
        }
    }

    #[test]
    fn damped_ei_at_zeta_one_tenth_matches_the_solution_of_its_definition() {
        // From the issue that found the ZVD-weighted EI wrong: A = 0.354713, 0.453421,
        // 0.191866 at t/Td = 0, 0.5026, 0.9959 (Td the damped period), solved at ζ = 0.1.
        let zeta: f64 = 0.1;
        let (imp, _) = solve(zeta, 0.05).unwrap();
        let td = 2.0 * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt();
        for (got, (t, a)) in
            imp.iter()
                .zip([(0.0, 0.354_713), (0.5026, 0.453_421), (0.9959, 0.191_866)])
        {
            assert!((got.1 - a).abs() < 2e-6, "{imp:?}");
            assert!((got.0 / td - t).abs() < 2e-4, "{imp:?}");
        }
    }
}
