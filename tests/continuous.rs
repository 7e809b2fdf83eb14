//! Continuous models (`Continuous(num, den)`, `ContinuousZpk`, residue-form modes) and
//! fractional input delays, discretized by ZOH, against the independent arbitrary-precision
//! reference of `common::mp` (192-bit mantissas, about 57 digits): a companion-form state
//! space of the same coefficients, `Φ`, `Γ₀`, `Γ₁` by Taylor series at full precision, the
//! frequency response by Gaussian elimination. Nothing is shared with the core's cascade
//! realization or its double-double exponential.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::unreadable_literal)]

mod common;

use common::mp::{self, C, M, Mat};
use seekbench::lti::{Complex64, ContinuousZpk, ModalModel, ModalTerm, Zpk};

/// Companion (controllable canonical) form of `num(s)/den(s)`, descending powers, proper.
fn companion(num: &[f64], den: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>, f64) {
    let n = den.len() - 1;
    let a0 = den[0];
    let den: Vec<f64> = den.iter().map(|x| x / a0).collect();
    let mut b = vec![0.0; n + 1 - num.len()];
    b.extend(num.iter().map(|x| x / a0));
    let d = b[0];
    let mut a = vec![vec![0.0; n]; n];
    for i in 0..n.saturating_sub(1) {
        a[i][i + 1] = 1.0;
    }
    for j in 0..n {
        a[n - 1][j] = -den[n - j];
    }
    let mut bb = vec![0.0; n];
    bb[n - 1] = 1.0;
    // y = Σ (b_{n−j} − d·a_{n−j}) x_j.
    let c = (0..n).map(|j| b[n - j] - d * den[n - j]).collect();
    (a, bb, c, d)
}

fn mat_vec(m: &Mat, v: &[M]) -> Vec<M> {
    (0..m.n)
        .map(|i| (0..m.n).fold(M::zero(), |s, j| &s + &(m.at(i, j) * &v[j])))
        .collect()
}

/// The reference `G(z)` of the ZOH of `num/den` with the input `delay` seconds late:
/// `z^{−(m+1)} [D + C (zI − Φ)⁻¹ (z Γ₀ + Γ₁)]` for a fraction, `z^{−m}[D + C(zI − Φ)⁻¹Γ]`
/// for whole samples.
fn reference(num: &[f64], den: &[f64], t: f64, delay: f64, theta: &M) -> C {
    let (a, b, c, d) = companion(num, den);
    let z = C::unit(theta);
    let ratio = delay / t;
    let m = ratio.floor();
    let f = ratio - m;
    let (phi, gamma) = mp::zoh(&a, &b, t);
    let zinv = z.inv();
    let mut pow = C::one();
    if f < 1e-12 {
        for _ in 0..m as usize {
            pow = &pow * &zinv;
        }
        return &pow * &mp::ss_at(&phi, &gamma, &c, d, &z);
    }
    let (phi1, gamma0) = mp::zoh(&a, &b, (1.0 - f) * t);
    let (_, g2) = mp::zoh(&a, &b, f * t);
    let gamma1 = mat_vec(&phi1, &g2);
    for _ in 0..=(m as usize) {
        pow = &pow * &zinv;
    }
    let part0 = &mp::ss_at(&phi, &gamma0, &c, 0.0, &z) * &z;
    let part1 = mp::ss_at(&phi, &gamma1, &c, 0.0, &z);
    &pow * &(&(&part0 + &part1) + &C::real(M::f(d)))
}

/// The worst relative error of `g` against the reference over a log grid up to Nyquist.
fn worst(g: &Zpk, num: &[f64], den: &[f64], t: f64, delay: f64) -> f64 {
    let fs = 1.0 / t;
    let mut worst: f64 = 0.0;
    for i in 0..40 {
        let hz = fs * 1e-4 * (0.4999e4_f64).powf(f64::from(i) / 39.0);
        let theta = &(&M::f(hz) / &M::f(fs)) * &(&M::pi() * &M::f(2.0));
        let want = reference(num, den, t, delay, &theta);
        let got = g.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * hz / fs));
        worst = worst.max(C::f(got).rel_diff(&want));
    }
    worst
}

/// The list: a right-half-plane zero, an integrator, a triple pole and a
/// fractional delay of 0.264 Ts, to 1e-10 in frequency response.
#[test]
fn zoh_of_continuous_models_matches_the_reference() {
    let ts = 37.879e-6;
    let cases: [(&str, Vec<f64>, Vec<f64>); 6] = [
        // (s − 3000)/((s + 200)(s² + 2·0.05·6000 s + 6000²)): a right-half-plane zero.
        (
            "RHP zero",
            vec![-1.0, 3000.0],
            poly(&[&[1.0, 200.0], &[1.0, 600.0, 3.6e7]]),
        ),
        // 1e6/(s (s + 500)): an integrator.
        ("integrator", vec![1e6], poly(&[&[1.0, 0.0], &[1.0, 500.0]])),
        // 2/(s + 1)³: a triple pole.
        ("triple pole", vec![2.0], vec![1.0, 3.0, 3.0, 1.0]),
        // 1/s³.
        ("1/s^3", vec![1.0], vec![1.0, 0.0, 0.0, 0.0]),
        // The HDD benchmark's rigid body with a 4.1 kHz mode, residue form.
        (
            "rigid + 4.1 kHz",
            vec![0.0, 0.0, 0.0, 3.937e9],
            poly(&[
                &[1.0, 0.0, 0.0],
                &[1.0, 2.0 * 0.03 * 25761.0, 25761.0 * 25761.0],
            ]),
        ),
        // A biproper lead: D ≠ 0.
        ("biproper", vec![1.0, 2000.0], vec![1.0, 20000.0]),
    ];
    for (what, num, den) in &cases {
        for delay in [0.0, 0.264 * ts, 1.264 * ts, 2.0 * ts] {
            let g = ContinuousZpk::from_coefficients(num, den)
                .unwrap()
                .discretize(ts, 0, delay)
                .unwrap()
                .zpk;
            let e = worst(&g, num, den, ts, delay);
            assert!(
                e < 1e-10,
                "{what}, delay {delay:e} s: worst relative error {e:e}"
            );
        }
    }
}

/// Descending-power product of factors.
fn poly(factors: &[&[f64]]) -> Vec<f64> {
    let mut out = vec![1.0];
    for f in factors {
        let mut next = vec![0.0; out.len() + f.len() - 1];
        for (i, a) in out.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                next[i + j] += a * b;
            }
        }
        out = next;
    }
    out
}

/// The fractional delay of `1/s²` against its closed form:
/// `G = q T²/2 [(1 − f)² + (1 + 2f − 2f²) q + f² q²]/(1 − q)²`.
#[test]
fn a_fractional_delay_of_a_double_integrator_is_the_closed_form() {
    let t = 37.879e-6;
    for f in [0.1, 0.264, 0.5, 0.75] {
        let g = ModalModel::sum(vec![ModalTerm::Rigid { gain: 1.0 }])
            .discretize_delayed(t, 0, f * t)
            .unwrap()
            .zpk;
        let b = [(1.0 - f).powi(2), 1.0 + 2.0 * f - 2.0 * f * f, f * f];
        for hz in [10.0, 500.0, 4000.0, 13000.0] {
            let q = Complex64::from_polar(1.0, -std::f64::consts::TAU * hz * t);
            let want = q * t * t / 2.0 * (b[0] + b[1] * q + b[2] * q * q) / ((1.0 - q) * (1.0 - q));
            let got = g.eval_z(q.inv());
            assert!(
                (got - want).norm() <= 1e-12 * want.norm(),
                "f {f} at {hz} Hz: {got} against {want}"
            );
        }
        assert_eq!(g.delay, 1);
    }
}

/// A residue-form mode `g/(s² + 2ζωs + ω²)` is the ωₙ²-form mode with `K = g/ω²`, and a
/// modal plant with a fractional delay matches the reference of its coefficients.
#[test]
fn modal_plants_with_a_fractional_delay_match_the_reference() {
    let ts = 37.879e-6;
    let w = std::f64::consts::TAU * 4100.0;
    let model = ModalModel::sum(vec![
        ModalTerm::Rigid { gain: 3.937e9 },
        ModalTerm::Mode {
            hz: 4100.0,
            zeta: 0.03,
            gain: -3.937e9 / (w * w),
        },
    ]);
    let g = model.discretize_delayed(ts, 0, 10e-6).unwrap().zpk;
    // The same plant as coefficients: 3.937e9 [(s² + 2ζωs + ω²) − s²] / (s² (s² + 2ζωs + ω²)).
    let num = vec![2.0 * 0.03 * w * 3.937e9, w * w * 3.937e9];
    let den = poly(&[&[1.0, 0.0, 0.0], &[1.0, 2.0 * 0.03 * w, w * w]]);
    let e = worst(&g, &num, &den, ts, 10e-6);
    assert!(e < 1e-10, "worst relative error {e:e}");
}
