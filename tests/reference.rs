//! The numerics tests' 192-bit reference (`tests/common/mp.rs`), proven on answers known
//! in closed form before it is trusted to judge the core: the ZOH of `1/s²`, of
//! `1/(s + a)` and of a damped oscillator, the roots of a polynomial built from them, a
//! first-order filter's impulse response, and a one-zero ZPETC whose output is known
//! sample by sample (through the plant and through the closed loop).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::mp::{self, C, M};
use seekbench::lti::Complex64;

/// `|a − b| / max(|b|, 1)` at full precision, as a double.
fn rel(a: &M, b: &M) -> f64 {
    let d = (a - b).abs().to_f64();
    d / b.abs().to_f64().max(1.0)
}

/// 2⁻¹⁷⁰: what 192 bits leave after the reference's own rounding.
const FULL: f64 = 6.7e-52;

#[test]
fn zoh_of_a_double_integrator_is_the_closed_form() {
    // ẋ = [[0, 1], [0, 0]] x + [0, 1] u: Φ = [[1, T], [0, 1]], Γ = [T²/2, T].
    for t in [1.0 / 15000.0, 1e-3, 0.37] {
        let (phi, gamma) = mp::zoh(&[vec![0.0, 1.0], vec![0.0, 0.0]], &[0.0, 1.0], t);
        let tt = M::f(t);
        let want_phi = [M::one(), tt.clone(), M::zero(), M::one()];
        for (i, w) in want_phi.iter().enumerate() {
            assert!(rel(phi.at(i / 2, i % 2), w) <= FULL, "Φ[{i}] at T = {t}");
        }
        let half = &(&tt * &tt) / &M::f(2.0);
        assert!(rel(&gamma[0], &half) <= FULL, "Γ[0] at T = {t}");
        assert!(rel(&gamma[1], &tt) <= FULL, "Γ[1] at T = {t}");
    }
}

#[test]
fn zoh_of_a_first_order_lag_is_the_closed_form() {
    // ẋ = −a x + u: Φ = e^{−aT}, Γ = (1 − e^{−aT})/a, e^{−aT} by astro-float's own
    // exponential (a different algorithm from the reference's matrix series).
    for (a, t) in [
        (2.0 * std::f64::consts::PI * 60.0, 1.0 / 15000.0),
        (3.0, 0.5),
        (1e4, 1e-3),
    ] {
        let (phi, gamma) = mp::zoh(&[vec![-a]], &[1.0], t);
        let e = (&M::f(-a) * &M::f(t)).exp();
        assert!(rel(phi.at(0, 0), &e) <= FULL, "Φ at a = {a}");
        let g = &(&M::one() - &e) / &M::f(a);
        assert!(rel(&gamma[0], &g) <= FULL, "Γ at a = {a}");
    }
}

#[test]
fn zoh_of_a_damped_oscillator_is_the_closed_form() {
    // ẋ = [[0, 1], [−ω², −2ζω]] x: Φ = e^{−σT} [[c + (σ/ω_d) s, s/ω_d],
    // [−(ω²/ω_d) s, c − (σ/ω_d) s]], σ = ζω, ω_d = ω√(1 − ζ²), c, s = cos, sin ω_d T.
    let (w, zeta, t) = (2.0 * std::f64::consts::PI * 5000.0, 0.1, 1.0 / 15000.0);
    // The matrix as the reference receives it, in doubles: a0 = ω², a1 = 2ζω (rounded);
    // the closed form from those exact values: σ = a1/2, ω_d = √(a0 − σ²).
    let (a0, a1) = (w * w, 2.0 * zeta * w);
    let (phi, _) = mp::zoh(&[vec![0.0, 1.0], vec![-a0, -a1]], &[0.0, 1.0], t);
    let (a0m, tm) = (M::f(a0), M::f(t));
    let sigma = &M::f(a1) / &M::f(2.0);
    let wd = (&a0m - &(&sigma * &sigma)).sqrt();
    let wm = a0m.sqrt();
    let arg = &wd * &tm;
    let (c, s) = (arg.cos(), arg.sin());
    let decay = (&-&sigma * &tm).exp();
    let k = &sigma / &wd;
    let want = [
        &decay * &(&c + &(&k * &s)),
        &decay * &(&s / &wd),
        &decay * &(&-&(&(&wm * &wm) / &wd) * &s),
        &decay * &(&c - &(&k * &s)),
    ];
    for (i, v) in want.iter().enumerate() {
        let got = phi.at(i / 2, i % 2);
        // Relative to the matrix's scale (ω²/ω_d ≈ 3e4 in the lower left).
        let d = (got - v).abs().to_f64() / v.abs().to_f64().max(1.0);
        assert!(d <= 1e-45, "Φ[{i}]: {d:e}");
    }
}

#[test]
fn roots_of_a_polynomial_built_from_its_roots_are_those_roots() {
    // (x − 2)(x + 3)(x² + 1) = x⁴ + x³ − 5x² + x − 6.
    let c = [-6.0, 1.0, -5.0, 1.0, 1.0];
    let start = [
        Complex64::new(2.2, 0.1),
        Complex64::new(-2.7, -0.1),
        Complex64::new(0.1, 0.9),
        Complex64::new(-0.1, -1.1),
    ];
    let r = mp::roots(&c, &start);
    let want = [(2.0, 0.0), (-3.0, 0.0), (0.0, 1.0), (0.0, -1.0)];
    for (z, (re, im)) in r.iter().zip(want) {
        let d = (z - &C::new(M::f(re), M::f(im))).norm().to_f64();
        assert!(d <= FULL * 4.0, "root {re} + {im}j off by {d:e}");
    }
}

#[test]
fn a_first_order_filter_gives_its_geometric_impulse_response() {
    // 1/(1 − a q) on an impulse: aᵏ.
    for a in [0.5, 0.9, -0.77] {
        let mut x = vec![M::zero(); 40];
        x[0] = M::one();
        let y = mp::filter(&[M::one()], &[M::one(), M::f(-a)], &x);
        let mut p = M::one();
        for (k, v) in y.iter().enumerate() {
            assert!(rel(v, &p) <= FULL, "a = {a}, k = {k}");
            p = &p * &M::f(a);
        }
    }
}

/// The one-zero plant `P = q·(1 + βq)/(1 − 0.5q)`, its zero `z = −β` outside the circle.
fn one_zero(beta: f64) -> ([f64; 3], [f64; 2]) {
    ([0.0, 1.0, beta], [1.0, -0.5])
}

/// `G·G†·yd` for a unit step in closed form: `q^d (1 + βq)(β + q)/(1 + β)²`, d = 1:
/// 0, then β/(1+β)², then (1 + β + β²)/(1+β)², then 1.
fn one_zero_output(beta: f64, n: usize) -> Vec<M> {
    let b = M::f(beta);
    let s = &(&M::one() + &b) * &(&M::one() + &b);
    let first = &b / &s;
    let second = &(&(&M::one() + &b) + &(&b * &b)) / &s;
    (0..n)
        .map(|k| match k {
            0 => M::zero(),
            1 => first.clone(),
            2 => second.clone(),
            _ => M::one(),
        })
        .collect()
}

#[test]
fn a_one_zero_zpetc_tracks_as_its_closed_form_says() {
    for beta in [1.5, 3.0, 1.1] {
        let (num, den) = one_zero(beta);
        let n = 16;
        let yd = vec![1.0; n];
        // A proportional compensator (zero-free): C = 0.3.
        let ([(r_pi, uff), (r_cli, _)], preview) = mp::zpetc_inputs(
            (&num, &den),
            (&[0.3], &[1.0]),
            &[Complex64::new(-beta * 1.01, 0.0)],
            1.0,
            &yd,
        );
        assert_eq!(preview, 2, "n + d");
        let want = one_zero_output(beta, n);
        // PI: u_ff (returned as doubles) through the plant alone is G·G†·yd.
        let y = mp::filter(&mp::to_m(&num), &mp::to_m(&den), &mp::to_m(&uff));
        for (k, (a, b)) in y.iter().zip(&want).enumerate() {
            assert!(rel(a, b) <= 1e-15, "β = {beta}: PI y[{k}]");
        }
        // r of PI is yd delayed by the preview.
        assert_eq!(r_pi[..preview], [0.0, 0.0]);
        // CLI: r through the closed loop with P = Po is the same FIR output (eq. 12),
        // here with r from the general HCLo† form.
        let y = mp::simulate_loop((&num, &den), (&[0.3], &[1.0]), &r_cli, &vec![0.0; n]);
        for (k, (a, b)) in y.iter().zip(&want).enumerate() {
            assert!(
                (a - b.to_f64()).abs() <= 1e-15,
                "β = {beta}: CLI y[{k}] = {a}"
            );
        }
    }
}
