//! Right to the sample on benches written outside the project (issue: clustered roots,
//! fast-sampled modes, every margin, capped horizons), each case against the independent
//! arbitrary-precision reference of `common::mp`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::unreadable_literal,
    clippy::type_complexity
)]

mod common;

use common::mp::{self, C, M};
use seekbench::lti::{Complex64, ModalModel, ModalTerm, Tf};

/// The ZOH of a continuous `(A, B, C)` as ascending-q coefficients `(num, den)` at full
/// precision, rounded to doubles: what a user pastes from MATLAB's `c2d`.
fn zoh_coefficients(
    a: &[Vec<f64>],
    b: &[f64],
    c: &[f64],
    poles: &[Complex64],
    t: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = a.len();
    let (phi, gamma) = mp::zoh(a, b, t);
    // Markov parameters h_k = C Φ^{k−1} Γ.
    let mut v = gamma.clone();
    let mut h = vec![M::zero()];
    for _ in 0..n {
        h.push((0..n).fold(M::zero(), |s, i| &s + &(&M::f(c[i]) * &v[i])));
        v = (0..n)
            .map(|i| (0..n).fold(M::zero(), |s, j| &s + &(phi.at(i, j) * &v[j])))
            .collect();
    }
    // A(q) = Π (1 − e^{λT} q) at full precision.
    let mut den = vec![C::one()];
    for l in poles {
        let p = C::new(&M::f(l.re) * &M::f(t), &M::f(l.im) * &M::f(t)).exp();
        let mut next = vec![C::zero(); den.len() + 1];
        for (i, d) in den.iter().enumerate() {
            next[i] = &next[i] + d;
            next[i + 1] = &next[i + 1] - &(d * &p);
        }
        den = next;
    }
    let den: Vec<M> = den.into_iter().map(|c| c.re).collect();
    let num: Vec<f64> = (0..=n)
        .map(|j| {
            (0..=j)
                .fold(M::zero(), |s, i| &s + &(&den[i] * &h[j - i]))
                .to_f64()
        })
        .collect();
    (num, den.iter().map(M::to_f64).collect())
}

/// A bench file with a `Discrete` nominal and compensator, written out as a user would
/// (every coefficient printed to round-trip).
fn discrete_bench(
    fs: f64,
    unit: f64,
    (num, den): (&[f64], &[f64]),
    (cn, cd): (&[f64], &[f64]),
    sweep: (f64, f64, f64),
) -> String {
    format!(
        "Bench(name: \"outside bench\", sample_rate_hz: {fs:?}, time_unit_samples: {unit:?},
         nominal: Discrete(num: {num:?}, den: {den:?}),
         compensator: Discrete(num: {cn:?}, den: {cd:?}),
         trajectory: BangBang(distance: 1.0), settle_band: 0.05,
         sweep: (from: {:?}, to: {:?}, step: {:?}),
         cases: [(name: \"nominal\", plant: Nominal)])",
        sweep.0, sweep.1, sweep.2
    )
}

/// `K (1 − e^{−2πf_i T} q)(1 − e^{−2πf_z T} q) / ((1 − q)(1 − e^{−2πf_p T} q))`.
fn pi_lead(k: f64, fi: f64, fz: f64, fp: f64, fs: f64) -> (Vec<f64>, Vec<f64>) {
    let c = |f: f64| (-std::f64::consts::TAU * f / fs).exp();
    let (ci, cz, cp) = (c(fi), c(fz), c(fp));
    (
        vec![k, -k * (ci + cz), k * ci * cz],
        vec![1.0, -(1.0 + cp), cp],
    )
}

/// A continuous modal plant as a state space: a rigid body `K/s²` (states position,
/// velocity) plus modes `K rᵢ/(s² + 2ζᵢωᵢ s + ωᵢ²)` (each a position–velocity pair): the
/// reference's own construction, shared with the core only through its numbers.
struct Modal {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: Vec<f64>,
    poles: Vec<Complex64>,
}

fn modal(k: f64, rigid: bool, modes: &[(f64, f64, f64)]) -> Modal {
    let n = 2 * (usize::from(rigid) + modes.len());
    let mut m = Modal {
        a: vec![vec![0.0; n]; n],
        b: vec![0.0; n],
        c: vec![0.0; n],
        poles: Vec::new(),
    };
    let mut i = 0;
    if rigid {
        m.a[0][1] = 1.0;
        m.b[1] = 1.0;
        m.c[0] = k;
        m.poles.extend([Complex64::new(0.0, 0.0); 2]);
        i = 2;
    }
    for &(hz, zeta, r) in modes {
        let w = std::f64::consts::TAU * hz;
        m.a[i][i + 1] = 1.0;
        m.a[i + 1][i] = -w * w;
        m.a[i + 1][i + 1] = -2.0 * zeta * w;
        m.b[i + 1] = 1.0;
        m.c[i] = k * r;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        m.poles.push(Complex64::new(-zeta * w, wd));
        m.poles.push(Complex64::new(-zeta * w, -wd));
        i += 2;
    }
    m
}

/// Frequencies (angles θ = ωT in rad) that test a model hard: a log grid from 1e-3 to
/// just below π, and for every pole and zero angle φ the points φ ± 1e-3, 2e-3.
///
/// Closer than that a factored model cannot follow the coefficients to 1e-12: each root
/// is a double, half an ulp from the coefficients' own, and moves the response by about
/// ε/|z − pᵢ| — 1e-13 at 1e-3 rad from a pole on the unit circle (docs/numerics.md).
fn hard_angles(zpk: &seekbench::lti::Zpk) -> Vec<f64> {
    let mut th: Vec<f64> = (0..200)
        .map(|i| 1e-3 * (std::f64::consts::PI * 0.999_999 / 1e-3).powf(f64::from(i) / 199.0))
        .collect();
    for p in zpk.poles.iter().chain(&zpk.zeros) {
        let phi = p.arg().abs();
        for d in [1e-3, 2e-3] {
            for t in [phi - d, phi + d] {
                if t > 0.0 && t < std::f64::consts::PI {
                    th.push(t);
                }
            }
        }
    }
    th
}

/// The largest relative difference between the factored model and the coefficient
/// polynomial, evaluated at full precision at the same complex doubles `z = e^{jθ}`.
fn worst_factored_error(num: &[f64], den: &[f64]) -> (f64, usize) {
    let zpk = Tf::new(num, den, "the model").unwrap().to_zpk();
    let angles = hard_angles(&zpk);
    let worst = angles
        .iter()
        .map(|&t| {
            let z = Complex64::from_polar(1.0, t);
            let ours = C::f(zpk.eval_z(z));
            let q = C::f(z).inv();
            let want = &mp::eval(num, &q) / &mp::eval(den, &q);
            ours.rel_diff(&want)
        })
        .fold(0.0_f64, f64::max);
    (worst, angles.len())
}

/// A settle time by its definition, on a reference output.
fn settle(y: &[f64], target: f64, band: f64) -> Option<usize> {
    let edge = band * target.abs() * (1.0 + 1e-9);
    let k = y
        .iter()
        .rposition(|v| (v - target).abs() > edge)
        .map_or(0, |i| i + 1);
    (k < y.len()).then_some(k)
}

/// Every settle time of the bench's sweep against the reference: ZPETC from the plant's
/// zeros found at full precision, both architectures' inputs filtered at full precision,
/// the loop simulated at full precision from the exact coefficients.
fn sweep_against_reference(text: &str, plant: (&[f64], &[f64]), comp: (&[f64], &[f64])) {
    use seekbench::inverse::Arch;
    let s = seekbench::preset::load_str(text).unwrap();
    let sweep = s.sweep().unwrap();
    let design = s.design();
    let zeros = &design.nominal().zeros;
    for (j, &v) in s.sweep_values().iter().enumerate() {
        let seek = s.seek(0, Arch::Pi, v).unwrap();
        let yd = &seek.signals.yd;
        let (inputs, preview) = mp::zpetc_inputs(plant, comp, zeros, 1.0 - 1e-9, yd);
        assert_eq!(preview, design.preview());
        for (arch, (r, u_ff)) in Arch::ALL.into_iter().zip(inputs.iter()) {
            let y = mp::simulate_loop(plant, comp, r, u_ff);
            let want = settle(&y, s.distance(), s.band());
            let got = sweep.cases[0].arch[arch].ta[j].samples();
            assert_eq!(got, want, "{arch:?} at td {v}");
        }
    }
}

/// A rigid body and a 15 Hz mode sampled at 2 kHz, with an integrator and a lead, every
/// polynomial written as coefficients: the double pole at z = 1 becomes a pair 4.5e-7
/// apart that per-root Newton in double could not keep.
#[test]
fn a_rigid_body_with_a_mode_at_2_khz_from_coefficients() {
    let fs = 2000.0;
    let m = modal(2.0e5, true, &[(15.0, 0.1, -0.5)]);
    let (num, den) = zoh_coefficients(&m.a, &m.b, &m.c, &m.poles, 1.0 / fs);
    let (err, points) = worst_factored_error(&num, &den);
    assert!(
        points >= 200 && err < 1e-12,
        "{err:e} over {points} frequencies"
    );
    let (cn, cd) = pi_lead(15.0, 20.0, 40.0, 400.0, fs);
    let text = discrete_bench(fs, 4.0, (&num, &den), (&cn, &cd), (8.0, 1.0, 0.25));
    sweep_against_reference(&text, (&num, &den), (&cn, &cd));
}

/// A chain of first-order blocks: `gain / (s + a)³` (`a = 0`: `gain / s³`).
fn triple(gain: f64, a: f64) -> Modal {
    Modal {
        a: vec![vec![-a, 0.0, 0.0], vec![1.0, -a, 0.0], vec![0.0, 1.0, -a]],
        b: vec![1.0, 0.0, 0.0],
        c: vec![0.0, 0.0, gain],
        poles: vec![Complex64::new(-a, 0.0); 3],
    }
}

/// `2/(s + 1)³` and `1/s³` sampled by ZOH at 10 and 100 times their bandwidth: triple
/// poles written as coefficients, each a cluster the coefficients spread by ε^{1/3}.
#[test]
fn triple_poles_from_coefficients() {
    for (m, what) in [(triple(2.0, 1.0), "2/(s+1)^3"), (triple(1.0, 0.0), "1/s^3")] {
        for t in [0.1, 0.01] {
            let (num, den) = zoh_coefficients(&m.a, &m.b, &m.c, &m.poles, t);
            let (err, points) = worst_factored_error(&num, &den);
            assert!(points >= 200 && err < 1e-12, "{what} at T = {t}: {err:e}");
        }
    }
}

/// The edge-case bench's triple pole at 0.9, given as `[1, −2.7, 2.43, −0.729]`: its
/// roots are those of exactly these doubles, a cluster 1e-5 wide.
#[test]
fn the_repeated_roots_bench_follows_its_coefficients() {
    let (err, _) = worst_factored_error(&[0.0, 0.001, 0.001, 0.00025], &[1.0, -2.7, 2.43, -0.729]);
    assert!(err < 1e-12, "{err:e}");
}

/// A voice-coil stage at 40 kHz: a rigid body behind a 200 Hz amplifier pole, poles
/// 1, 1, 0.969 written as coefficients; its sweep against the reference.
#[test]
fn a_voice_coil_stage_at_40_khz_from_coefficients() {
    let fs = 40_000.0;
    let wa = std::f64::consts::TAU * 200.0;
    let k = 1.0e7;
    let m = Modal {
        a: vec![vec![0.0, 1.0, 0.0], vec![0.0, 0.0, k], vec![0.0, 0.0, -wa]],
        b: vec![0.0, 0.0, wa],
        c: vec![1.0, 0.0, 0.0],
        poles: vec![
            Complex64::new(0.0, 0.0),
            Complex64::new(0.0, 0.0),
            Complex64::new(-wa, 0.0),
        ],
    };
    let (num, den) = zoh_coefficients(&m.a, &m.b, &m.c, &m.poles, 1.0 / fs);
    let (err, points) = worst_factored_error(&num, &den);
    assert!(
        points >= 200 && err < 1e-12,
        "{err:e} over {points} frequencies"
    );
    let (cn, cd) = pi_lead(0.5, 20.0, 30.0, 1500.0, fs);
    let text = discrete_bench(fs, 20.0, (&num, &den), (&cn, &cd), (8.0, 1.0, 1.0));
    sweep_against_reference(&text, (&num, &den), (&cn, &cd));
}

/// The largest relative difference between the core's ZOH of a modal plant and the
/// reference `C (zI − Φ)⁻¹ Γ` at full precision, on the hard frequencies of the result.
fn worst_zoh_error(model: &ModalModel, reference: &Modal, fs: f64) -> f64 {
    let g = model.zoh(1.0 / fs, 0).unwrap();
    let (phi, gamma) = mp::zoh(&reference.a, &reference.b, 1.0 / fs);
    hard_angles(&g)
        .iter()
        .map(|&t| {
            let z = Complex64::from_polar(1.0, t);
            let want = mp::ss_at(&phi, &gamma, &reference.c, 0.0, &C::f(z));
            C::f(g.eval_z(z)).rel_diff(&want)
        })
        .fold(0.0_f64, f64::max)
}

/// A rigid body and 30/300/3000 Hz modes with residues of both signs, at 20, 50 and
/// 100 kHz, and a 10 Hz mode at 200 kHz: the numerator's zeros crowd z = 1, where double
/// coefficients could not carry them.
#[test]
fn zoh_of_modal_plants_at_high_sample_rates() {
    let modes = [
        (30.0, 0.02, 0.3),
        (300.0, 0.01, -0.05),
        (3000.0, 0.005, 0.01),
    ];
    let model = ModalModel::sum(
        std::iter::once(ModalTerm::Rigid { gain: 1.0e4 })
            .chain(
                modes
                    .iter()
                    .map(|&(hz, zeta, dc)| ModalTerm::Mode { hz, zeta, gain: dc }),
            )
            .collect(),
    );
    // The reference's residues: a mode of DC gain K has residue K ωₙ².
    let residues: Vec<(f64, f64, f64)> = modes
        .iter()
        .map(|&(hz, zeta, dc)| (hz, zeta, dc * (std::f64::consts::TAU * hz).powi(2) / 1.0e4))
        .collect();
    let reference = modal(1.0e4, true, &residues);
    for fs in [20_000.0, 50_000.0, 100_000.0] {
        let err = worst_zoh_error(&model, &reference, fs);
        assert!(err < 1e-10, "at {fs} Hz: {err:e}");
    }
    let one = ModalModel::sum(vec![ModalTerm::Mode {
        hz: 10.0,
        zeta: 0.01,
        gain: 1.0,
    }]);
    let w = std::f64::consts::TAU * 10.0;
    let err = worst_zoh_error(&one, &modal(w * w, false, &[(10.0, 0.01, 1.0)]), 200_000.0);
    assert!(err < 1e-10, "10 Hz at 200 kHz: {err:e}");
}

/// `(1 + z⁻¹)³⁹` as coefficients: one 39-fold zero at z = −1 (not 39 scattered ones, as
/// companion eigenvalues alone would give), and the bench says so.
#[test]
fn a_39_fold_zero_is_one_multiple_root_and_is_named() {
    let mut num = vec![0.0, 1.0];
    for _ in 0..39 {
        let mut next = vec![0.0; num.len() + 1];
        for (i, c) in num.iter().enumerate() {
            next[i] += c;
            next[i + 1] += c;
        }
        num = next;
    }
    let k = 2f64.powi(-40);
    let num: Vec<f64> = num.iter().map(|c| c * k).collect();
    let text = discrete_bench(
        1000.0,
        4.0,
        (&num, &[1.0, -0.5]),
        (&[0.5], &[1.0]),
        (10.0, 1.0, 1.0),
    );
    let s = seekbench::preset::load_str(&text).unwrap();
    assert_eq!(s.design().n(), 39);
    assert!(
        s.design()
            .nominal()
            .zeros
            .iter()
            .all(|z| (z + 1.0).norm() < 1e-12)
    );
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    let w = &s.warnings()[0];
    assert!(w.starts_with("nominal: a 39-fold zero at z = -1"), "{w}");
    // A rigid body written as [1, −2, 1] is a double pole at z = 1, said as well.
    let text = discrete_bench(
        1000.0,
        4.0,
        (&[0.0, 0.001, 0.001], &[1.0, -2.0, 1.0]),
        (&[20.0, -19.0], &[1.0, -0.3]),
        (8.0, 1.0, 1.0),
    );
    let s = seekbench::preset::load_str(&text).unwrap();
    assert!(
        s.warnings()[0].contains("a 2-fold pole at z = 1"),
        "{:?}",
        s.warnings()
    );
    let table = seekbench::report::text::render(&seekbench::report::PresetReport::new(
        "rigid",
        &s,
        &seekbench::report::Analysis::of(&s).unwrap(),
    ));
    assert!(
        table.contains("warning: nominal: a 2-fold pole at z = 1"),
        "{table}"
    );
}

/// `b(s)/a(s)` (descending powers, `a` monic, `b` of lower degree) in controllable
/// canonical form, with its continuous poles.
fn tf_ss(b: &[f64], a: &[f64], poles: Vec<Complex64>) -> Modal {
    let n = a.len() - 1;
    let mut m = Modal {
        a: vec![vec![0.0; n]; n],
        b: vec![0.0; n],
        c: vec![0.0; n],
        poles,
    };
    for i in 0..n - 1 {
        m.a[i][i + 1] = 1.0;
    }
    for j in 0..n {
        m.a[n - 1][j] = -a[n - j];
    }
    m.b[n - 1] = 1.0;
    for (i, &bi) in b.iter().rev().enumerate() {
        m.c[i] = bi;
    }
    m
}

/// The margins of a discrete loop given by coefficients, each crossing checked against
/// its definition at full precision: `|L| = 1` at a gain crossover, `∠L = −180°` at a
/// phase crossover, to 1e-9.
fn checked_margins(num: &[f64], den: &[f64], fs: f64) -> seekbench::lti::Margins {
    let zpk = Tf::new(num, den, "L").unwrap().to_zpk();
    let m = seekbench::lti::margins(&zpk, fs);
    let l = |hz: f64| {
        let q = C::f(Complex64::from_polar(1.0, std::f64::consts::TAU * hz / fs)).inv();
        &mp::eval(num, &q) / &mp::eval(den, &q)
    };
    for c in &m.gain_crossovers {
        let mag = l(c.hz).norm().to_f64();
        assert!(
            (mag - 1.0).abs() < 1e-9,
            "|L| = {mag} at the gain crossover {c:?}"
        );
    }
    for c in &m.phase_crossovers {
        let v = l(c.hz);
        let (re, im, mag) = (v.re.to_f64(), v.im.to_f64(), v.norm().to_f64());
        assert!(
            re < 0.0 && im.abs() < 1e-9 * mag,
            "L = {re} + {im}j at {c:?}"
        );
    }
    m
}

/// python-control's pinned discrete margins (`margin_test.py::test_stability_margins_discrete`:
/// continuous loops ZOH-sampled, `(gm, pm, sm, wpc, wgc, wms)` in ratio, deg and rad/s),
/// each compared to its stated relative tolerance.
#[test]
fn python_control_discrete_margins() {
    let tau = std::f64::consts::TAU;
    let pi = std::f64::consts::PI;
    let c = Complex64::new;
    let zeta_w = 0.2 * tau;
    let cases: [(&[f64], &[f64], Vec<Complex64>, f64, [f64; 6], f64); 4] = [
        (
            &[2.0],
            &[1.0, 3.0, 2.0, 0.0],
            vec![c(0.0, 0.0), c(-1.0, 0.0), c(-2.0, 0.0)],
            1e-2,
            [2.955761, 32.398492, 0.429535, 1.403725, 0.749367, 0.923898],
            1e-5,
        ),
        (
            &[2.0],
            &[1.0, 3.0, 3.0, 1.0],
            vec![c(-1.0, 0.0); 3],
            0.1,
            [3.4927, 65.4212, 0.5763, 1.6283, 0.76625, 1.2019],
            1e-4,
        ),
        (
            &[1.1 * 4.0 * pi * pi],
            &[1.0, 2.0 * zeta_w, tau * tau],
            vec![
                c(-zeta_w, tau * 0.96_f64.sqrt()),
                c(-zeta_w, -tau * 0.96_f64.sqrt()),
            ],
            0.05,
            [2.3842, 18.161, 0.26953, 11.712, 8.7478, 9.1504],
            1e-4,
        ),
        (
            &[5e4],
            &[1.0, 101.0, 10101.0, 10100.0, 10000.0],
            vec![
                c(-0.5, 0.75_f64.sqrt()),
                c(-0.5, -0.75_f64.sqrt()),
                c(-50.0, 7500_f64.sqrt()),
                c(-50.0, -7500_f64.sqrt()),
            ],
            1e-3,
            [18.8766, 26.3564, 0.406841, 9.76358, 2.32933, 2.55986],
            1e-5,
        ),
    ];
    for (b, a, poles, dt, [gm, pm, sm, wpc, wgc, wms], rtol) in cases {
        let s = tf_ss(b, a, poles);
        let (num, den) = zoh_coefficients(&s.a, &s.b, &s.c, &s.poles, dt);
        let m = checked_margins(&num, &den, 1.0 / dt);
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got / want - 1.0).abs() <= rtol,
                "{a:?} {what}: {got} against {want}"
            );
        };
        let g = m.gain_margin().unwrap();
        close(10f64.powf(g.margin / 20.0), gm, "gm");
        close(tau * g.hz, wpc, "wpc");
        let p = m.phase_margin().unwrap();
        close(p.margin, pm, "pm");
        close(tau * p.hz, wgc, "wgc");
        let md = m.modulus.unwrap();
        close(md.value, sm, "sm");
        close(tau * md.hz, wms, "wms");
    }
}

/// python-control's Nyquist cases: `L(−1)` real and negative is a phase crossover at
/// Nyquist with gain margin `−1/L(−1)`; positive is none; and an even moving average
/// (`|L(−1)| = 0`) has no gain crossover there.
#[test]
fn python_control_nyquist_margins() {
    // L(z) = num/den in z, descending; in q: den [1, d1], num [0, b0].
    for (b0, d1, gm) in [(1.0, -1.0, 2.0), (1.5, -0.5, 1.0), (0.4, 0.2, 2.0)] {
        let m = checked_margins(&[0.0, b0], &[1.0, d1], 1.0);
        let g = m.gain_margin().unwrap();
        assert_eq!(g.endpoint, Some(seekbench::lti::Endpoint::Nyquist));
        assert_eq!(g.hz, 0.5);
        assert!(
            (10f64.powf(g.margin / 20.0) / gm - 1.0).abs() < 1e-9,
            "{g:?}"
        );
    }
    let m = checked_margins(&[0.0, 0.4], &[1.0, 2.0], 1.0);
    assert!(m.phase_crossovers.iter().all(|c| c.hz < 0.5));
    let n = 16;
    let mut num = vec![0.0];
    num.extend(vec![1.0 / f64::from(n); n as usize]);
    let mut den: Vec<f64> = num.iter().map(|x| -x).collect();
    den[0] = 1.0;
    let m = checked_margins(&num, &den, 1.0);
    let p = m.phase_margin().unwrap();
    assert!(p.margin > 0.0 && p.hz < 0.49, "{p:?}");
}

/// A resonance peaking 1 dB above 0 dB, ζ = 1e-3 and 1e-4, at twelve positions: both of
/// its gain crossovers are found, every time.
#[test]
fn both_crossings_of_a_sharp_resonance() {
    let fs = 1000.0;
    for zeta in [1e-3, 1e-4] {
        for i in 0..12 {
            let f0 = fs * (0.01 + 0.03 * f64::from(i));
            let r = ModalModel::sum(vec![ModalTerm::resonance(f0, zeta)])
                .zoh(1.0 / fs, 0)
                .unwrap();
            // Scale to a peak 1 dB above 0 dB (the peak found by golden section).
            let at = |f: f64| {
                r.eval_z(Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs))
                    .norm()
            };
            let (mut a, mut b) = (f0 * (1.0 - 20.0 * zeta), f0 * (1.0 + 20.0 * zeta));
            for _ in 0..200 {
                let (c, d) = (b - 0.618 * (b - a), a + 0.618 * (b - a));
                if at(c) > at(d) { b = d } else { a = c }
            }
            let peak = at(0.5 * (a + b));
            let k = 10f64.powf(1.0 / 20.0) / peak;
            let l = r.scaled(k);
            let tf = l.to_tf();
            let m = checked_margins(tf.delayed_num().coeffs(), tf.den().coeffs(), fs);
            assert_eq!(
                m.gain_crossovers.len(),
                2,
                "ζ {zeta} at {f0} Hz: {:?}",
                m.gain_crossovers
            );
            for c in &m.gain_crossovers {
                assert!((c.hz - f0).abs() < 10.0 * zeta * f0, "{c:?} around {f0}");
            }
        }
    }
}

/// A compensator–plant dipole: the loop is in the band within a few samples and then,
/// with a pole at 0.99999, drifts out of it after sample 100,000 — far past the
/// 20,000-sample cap. The settle time is unconfirmed, not a number; a simulation run far
/// past the cap agrees with the bound (and shows the drift).
#[test]
fn a_dipole_past_the_horizon_cap_is_unconfirmed() {
    use seekbench::{inverse::Arch, seek::SettleTime};
    let text = r#"Bench(name: "dipole", sample_rate_hz: 1000.0, time_unit_samples: 4.0,
        nominal: Discrete(num: [0.0, 0.5], den: [1.0, -0.5]),
        compensator: Discrete(num: [0.5], den: [1.0]),
        trajectory: BangBang(distance: 1.0), settle_band: 0.05,
        sweep: (from: 4.0, to: 1.0, step: 1.0),
        cases: [(name: "dipole", plant: NominalTimes(Discrete(num: [1.0, -0.999991], den: [1.0, -0.99999])))])"#;
    let s = seekbench::preset::load_str(text).unwrap();
    let sweep = s.sweep().unwrap();
    let case = &sweep.cases[0];
    assert!(case.horizon.capped);
    let seek = s.seek(0, Arch::Pi, 1.0).unwrap();
    assert!(
        matches!(seek.settle, SettleTime::Unconfirmed(k) if k < 20),
        "{:?}",
        seek.settle
    );
    assert!(
        case.arch
            .pi
            .ta
            .iter()
            .all(|t| matches!(t, SettleTime::Unconfirmed(_)))
    );
    assert!(
        case.arch.pi.minimum.is_none(),
        "an unconfirmed settle is no minimum"
    );
    // The long run: the same seek over 300,000 samples.
    let n = 300_000;
    let yd = seek.trajectory.samples(n);
    let (mut r, mut u_ff, mut u, mut y) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    s.design()
        .feedforward(Arch::Pi, &yd, &mut r, &mut u_ff, &mut Vec::new());
    let cl = s.case_loop(0).unwrap();
    cl.sim.simulate(&r, &u_ff, &mut u, &mut y);
    let exit = y.iter().rposition(|v| (v - 1.0).abs() > 0.05).unwrap();
    assert!(exit > 100_000, "the drift leaves the band at {exit}");
    // And the bound holds: the true error after the cap stays below it.
    let bound = s.tail_bound(&cl, Arch::Pi);
    let cap = case.horizon.samples;
    let worst_after = y[cap..]
        .iter()
        .map(|v| (v - 1.0).abs())
        .fold(0.0_f64, f64::max);
    let since_end = cap - seek.trajectory.length();
    assert!(
        worst_after <= bound.at(since_end),
        "{worst_after} above the bound {}",
        bound.at(since_end)
    );
    assert!(bound.at(since_end) > 0.05);
}

/// A pure delay of 12 samples under a gain of 0.01: a nearly nilpotent closed-loop matrix
/// the capped eigenvalue iteration cannot split. Its poles come from the factored
/// characteristic polynomial instead: `z¹² + 0.01 = 0`, twelve poles of radius 0.01^(1/12).
#[test]
fn closed_loop_poles_of_a_long_pure_delay() {
    let mut num = vec![0.0; 12];
    num.push(1.0);
    let text = discrete_bench(1000.0, 4.0, (&num, &[1.0]), (&[0.01], &[1.0]), (8.0, 1.0, 1.0))
        .replace(
            "cases: [(name: \"nominal\", plant: Nominal)]",
            "cases: [(name: \"nominal\", plant: Nominal), (name: \"more delay\", plant: NominalTimes(Delay(9)))]",
        );
    let s = seekbench::preset::load_str(&text).unwrap();
    let cl = s.case_loop(0).unwrap();
    assert!(cl.is_stable());
    let radius = 0.01_f64.powf(1.0 / 12.0);
    let nonzero: Vec<_> = cl.poles.iter().filter(|p| p.norm() > 1e-6).collect();
    assert_eq!(nonzero.len(), 12, "{:?}", cl.poles);
    for p in nonzero {
        assert!((p.norm() - radius).abs() < 1e-12, "{p}");
        assert!((p.powu(12) + 0.01).norm() < 1e-14, "{p}");
    }
    let sweep = s.sweep().unwrap();
    assert!(sweep.cases.iter().all(|c| !c.unstable));
}

/// The simulation's realization keeps its digits at high sample rates: the step response
/// of a modal plant (5 Hz well damped, 30/300/3000 Hz modes of mixed sign) through the
/// core's sections against the reference state space, at 20 and 100 kHz.
#[test]
fn sections_simulate_a_fast_sampled_modal_plant_to_1e_12() {
    let modes = [
        (5.0, 0.7, 1.0),
        (30.0, 0.02, 0.3),
        (300.0, 0.01, -0.05),
        (3000.0, 0.005, 0.01),
    ];
    let model = ModalModel::sum(
        modes
            .iter()
            .map(|&(hz, zeta, dc)| ModalTerm::Mode { hz, zeta, gain: dc })
            .collect(),
    );
    let residues: Vec<(f64, f64, f64)> = modes
        .iter()
        .map(|&(hz, zeta, dc)| (hz, zeta, dc * (std::f64::consts::TAU * hz).powi(2)))
        .collect();
    let reference = modal(1.0, false, &residues);
    for fs in [20_000.0, 100_000.0] {
        let g = model.zoh(1.0 / fs, 0).unwrap();
        let n = 20_000;
        let y = seekbench::lti::Sections::from_zpk(&g).filter(&vec![1.0; n]);
        let (phi, gamma) = mp::zoh(&reference.a, &reference.b, 1.0 / fs);
        let m = reference.a.len();
        let mut x = vec![M::zero(); m];
        let mut worst = 0.0_f64;
        for yk in &y {
            let want = (0..m).fold(M::zero(), |s, i| &s + &(&M::f(reference.c[i]) * &x[i]));
            worst = worst.max((yk - want.to_f64()).abs());
            x = (0..m)
                .map(|i| &(0..m).fold(M::zero(), |s, j| &s + &(phi.at(i, j) * &x[j])) + &gamma[i])
                .collect();
        }
        // The response peaks near 1.5.
        assert!(worst < 1.5e-12, "at {fs} Hz: {worst:e}");
    }
}

/// A type-3 loop given by coefficients (a triple pole at z = 1, multiplied out): rounding
/// splits the triple pole by about 1e-5, which made |L(1)| ≈ 3e11 and a spurious DC phase
/// crossing of −229 dB. The pole sits at 1 to within what rounding can tell, so DC has
/// no finite crossing.
#[test]
fn a_pole_at_one_given_by_coefficients_has_no_finite_dc_crossing() {
    let num = [0.0, 0.01, -0.017, 0.0072];
    // (1 − q)³ (1 − 0.7q)
    let den = [1.0, -3.7, 5.1, -3.1, 0.7];
    let m = checked_margins(&num, &den, 1000.0);
    assert!(
        m.phase_crossovers
            .iter()
            .chain(&m.gain_crossovers)
            .all(|c| c.endpoint != Some(seekbench::lti::Endpoint::Dc)),
        "{m:?}"
    );
    // An integrator that is really there and one that is a hair away stay told apart:
    // a real pole at 1 − 1e-3 keeps its (finite, large) DC value.
    let den = [1.0, -(1.0 - 1e-3)];
    let zpk = Tf::new(&[0.0, -1e-4], &den, "L").unwrap().to_zpk();
    let m = seekbench::lti::margins(&zpk, 1000.0);
    let dc: Vec<_> = m
        .phase_crossovers
        .iter()
        .filter(|c| c.endpoint == Some(seekbench::lti::Endpoint::Dc))
        .collect();
    assert_eq!(dc.len(), 1, "{m:?}");
    assert!((dc[0].margin - 20.0).abs() < 1e-9, "{dc:?}");
}

/// Coefficients that barely define their roots (five real poles 5e-4 apart near z = 1,
/// multiplied out: condition × ε ≈ 3e-2) carry a warning naming the field and the
/// digits left.
#[test]
fn an_ill_conditioned_coefficient_model_is_warned_about() {
    let text = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replace(
            "(name: \"nominal\", plant: Nominal),",
            "(name: \"nominal\", plant: Nominal), (name: \"ill\", plant: Discrete(num: [0.0, 1e-9], \
             den: [1.0, -4.98, 9.920158749999999, -9.880475624999999, 4.92047500122025, \
             -0.9801581262193051])),",
        )
        .replace("count: 1000,", "count: 1,");
    let study = seekbench::preset::load_str(&text).unwrap();
    let w = study.warnings().join("\n");
    assert!(
        w.contains("cases[1].plant") && w.contains("significant digit"),
        "{w}"
    );
    // The shipped presets carry no such warning.
    for (id, text) in seekbench::preset::BUILTIN {
        let s = seekbench::preset::load_str(text).unwrap();
        assert!(
            s.warnings()
                .iter()
                .all(|w| !w.contains("significant digit")),
            "{id}: {:?}",
            s.warnings()
        );
    }
}

/// A near-marginal loop (the disk drive's compensator gain raised to 0.001 dB of gain
/// margin, a closed-loop pole at |z| ≈ 0.9999914): the capped horizon cannot decide its
/// seeks with `Σ|Δyd|` times the tail bound (51 of 58 were unconfirmed). Through the
/// move's own modal sums, and the horizon extended where even that cannot decide, every
/// seek is decided, and each equals the double-double reference loop run over three times
/// the cap.
#[test]
fn a_near_marginal_loop_has_its_settle_times_confirmed() {
    use seekbench::{inverse::Arch, seek::settle_time};
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap();
    let gain = 277.7 * 10f64.powf((7.999144353864125 - 0.001) / 20.0);
    let text = text
        .replace("        gain: 277.7,", &format!("        gain: {gain},"))
        .replace("count: 1000,", "count: 1,");
    let s = seekbench::preset::load_str(&text).unwrap();
    let m = seekbench::lti::margins(
        &s.cases()[0]
            .plant
            .series(s.design().compensator().expect("a loop")),
        s.fs(),
    );
    let gm = m.gain_margin().unwrap().margin;
    assert!((gm - 0.001).abs() < 1e-6, "gain margin {gm} dB");
    let sweep = s.sweep().unwrap();
    let long = 3 * seekbench::limits::HORIZON_CAP;
    for arch in Arch::ALL {
        let ta = &sweep.cases[0].arch[arch].ta;
        assert!(
            ta.iter().all(|t| t.unconfirmed().is_none()),
            "{arch:?}: {ta:?}"
        );
        for (j, &v) in s.sweep_values().iter().enumerate() {
            if arch == Arch::Cli && j % 4 != 0 {
                continue;
            }
            let seek = s.seek(0, arch, v).unwrap();
            assert_eq!(
                seek.settle, ta[j],
                "{arch:?} at {v}: the sweep and the seek"
            );
            // The exogenous inputs held at their last values (the feedforward filters'
            // transients are long gone at the cap) and run through the reference loop.
            let hold = |x: &[f64]| {
                let mut x = x.to_vec();
                x.resize(long, *x.last().unwrap());
                x
            };
            let (y, _) = common::dd_loop(
                &s.cases()[0].plant,
                s.design().compensator().expect("a loop"),
                &hold(&seek.signals.r),
                &hold(&seek.signals.u_ff),
            );
            let reference = settle_time(&y, s.distance(), s.band());
            assert_eq!(ta[j], reference, "{arch:?} at td {v}");
        }
    }
}

/// One sample of a cascade at full precision, the realization as `lti::sections`
/// defines it (each section's doubles taken as exact): the reference for the loop
/// kernel's own rounding.
fn mp_cascade_step(sections: &[seekbench::lti::Section], st: &mut [[M; 2]], x: M) -> M {
    use seekbench::lti::Section;
    let mut v = x;
    for (s, q) in st.iter_mut().zip(sections) {
        let f = |c: f64| M::f(c);
        v = match *q {
            Section::Coupled { a, b, g1, g2 } => {
                let y = &(&v + &(&f(g1) * &s[0])) + &(&f(g2) * &s[1]);
                let s0 = &(&(&f(a) * &s[0]) - &(&f(b) * &s[1])) + &v;
                s[1] = &(&f(b) * &s[0]) + &(&f(a) * &s[1]);
                s[0] = s0;
                y
            }
            Section::Real { p, k } => {
                let y = &v + &(&f(k) * &s[0]);
                s[0] = &(&f(p) * &s[0]) + &v;
                y
            }
            Section::Fir { c1, c2 } => {
                let y = &(&v + &(&f(c1) * &s[0])) + &(&f(c2) * &s[1]);
                s[1] = s[0].clone();
                s[0] = v;
                y
            }
        };
    }
    v
}

/// The loop kernel's arithmetic (its sums fused, its gain last, its sections in
/// registers) against the same loop at 192 bits: the four modes of the test above (the
/// upper two damped to 5 %, so that a plain loop is stable) sampled at 100 kHz, the 5 Hz
/// mode a pole pair 2e-4 from the real axis and 3e-4 from z = 1, behind a delay of one
/// and of two samples, in a loop with an integrator and a lead. Every
/// coefficient is the same double in both, so the difference is the kernel's rounding.
#[test]
fn the_loop_kernel_rounds_a_fast_sampled_modal_loop_to_1e_13_of_its_peak() {
    use seekbench::{lti::Sections, lti::Zpk, seek::closed_loop::Loop};
    let fs = 100_000.0;
    let model = ModalModel::sum(
        [
            (5.0, 0.7, 1.0),
            (30.0, 0.02, 0.3),
            (300.0, 0.05, -0.05),
            (3000.0, 0.05, 0.01),
        ]
        .iter()
        .map(|&(hz, zeta, gain)| ModalTerm::Mode { hz, zeta, gain })
        .collect(),
    );
    let at = |hz: f64| Complex64::new((-std::f64::consts::TAU * hz / fs).exp(), 0.0);
    // An integrator and a lead.
    let comp = Zpk::new(vec![at(4.0), at(40.0)], vec![at(0.0), at(400.0)], 3.0, 0);
    let n = 6000;
    let r: Vec<f64> = (0..n).map(|k| (k as f64 / 2000.0).min(1.0)).collect();
    let u_ff: Vec<f64> = (0..n).map(|k| 0.01 * (k as f64 * 0.003).sin()).collect();
    for d in [1, 2] {
        let plant = model.zoh(1.0 / fs, d - 1).unwrap();
        assert_eq!(plant.delay, d);
        let poles = Loop::poles(&plant, &comp).unwrap();
        assert!(poles.iter().all(|p| p.norm() < 1.0), "d = {d}: unstable");
        let cl = Loop::new(&plant, &comp);
        let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
        cl.simulate(&r, &u_ff, &mut u, &mut y);
        let (sp, sc) = (Sections::from_zpk(&plant), Sections::from_zpk(&comp));
        let mut stp = vec![[M::zero(), M::zero()]; sp.sections.len()];
        let mut stc = vec![[M::zero(), M::zero()]; sc.sections.len()];
        let mut past = vec![M::zero(); n];
        let (mut worst, mut peak) = (0.0_f64, 0.0_f64);
        for k in 0..n {
            let x = if k >= d {
                &M::f(sp.gain) * &past[k - d]
            } else {
                M::zero()
            };
            let yk = mp_cascade_step(&sp.sections, &mut stp, x);
            let e = &M::f(sc.gain) * &(&M::f(r[k]) - &yk);
            past[k] = &mp_cascade_step(&sc.sections, &mut stc, e) + &M::f(u_ff[k]);
            let want = yk.to_f64();
            worst = worst.max((y[k] - want).abs());
            peak = peak.max(want.abs());
        }
        assert!(peak > 0.3, "d = {d}: the loop follows r (peak {peak})");
        // Measured: 4.8e-15 (d = 1) and 5.5e-15 (d = 2) of the peak.
        assert!(worst <= 1e-13 * peak, "d = {d}: {worst:e} of {peak}");
    }
}
