//! Every shipped preset is a regression case, and the paper's study is reproduced with its
//! figures pinned against an independent, slow computation written in this file.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{Dd, DdPoly, dd_filter, to_dd};
use seekbench::{
    inverse::Arch,
    lti::Complex64,
    preset::{self, BUILTIN},
    study::Study,
};

fn load(id: &str) -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == id).unwrap();
    preset::load_str(text).unwrap_or_else(|e| panic!("{id}: {e}"))
}

#[test]
fn every_file_in_presets_is_built_in_and_valid() {
    let mut on_disk: Vec<String> = std::fs::read_dir("presets")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut built: Vec<String> = BUILTIN.iter().map(|(id, _)| (*id).to_string()).collect();
    built.sort();
    assert_eq!(on_disk, built, "presets/ and the embedded presets differ");
    for (id, text) in BUILTIN {
        let disk = std::fs::read_to_string(format!("presets/{id}.ron")).unwrap();
        assert_eq!(&disk, text);
    }
}

#[test]
fn every_preset_sweeps_and_the_fast_sweep_equals_direct_simulation() {
    for (id, _) in BUILTIN {
        let study = load(id);
        let sweep = study.sweep().unwrap();
        assert_eq!(sweep.cases.len(), study.cases().len());
        let mut settled = 0;
        for (ci, cs) in sweep.cases.iter().enumerate() {
            for (arch, a) in cs.arch.iter() {
                assert_eq!(a.ta.len(), study.sweep_values().len());
                for (j, &v) in study.sweep_values().iter().enumerate() {
                    let direct = study.seek(ci, arch, v).unwrap();
                    assert_eq!(
                        direct.settle, a.ta[j],
                        "{id} / {} / {arch:?} / td {v}: direct {:?} vs sweep {:?}",
                        cs.case, direct.settle, a.ta[j]
                    );
                    settled += usize::from(a.ta[j].is_settled());
                }
            }
        }
        assert!(settled > 0, "{id}: nothing settles");
    }
}

#[test]
fn disk_drive_margins_match_the_reference() {
    let s = load("disk-drive");
    let m = s.margins(0);
    let pm = m.phase_margin().unwrap();
    let gm = m.gain_margin().unwrap();
    // The reference: about 45° at about 600 Hz and about 8 dB, each within 1%.
    assert!((pm.margin - 45.0).abs() <= 0.45, "PM {}", pm.margin);
    assert!((pm.hz - 600.0).abs() <= 6.0, "crossover {}", pm.hz);
    assert!((gm.margin - 8.0).abs() <= 0.08, "GM {}", gm.margin);
    // The low-frequency-error loop is conditionally stable: −180° at ≈56 and ≈129 Hz with
    // 43 and 23 dB of gain to spare, then the usual high-frequency crossing.
    let lf = s.margins(1);
    let pc = &lf.phase_crossovers;
    assert!(pc.len() >= 3, "{pc:?}");
    assert!(
        (pc[0].hz - 56.0).abs() < 1.0 && (pc[0].margin + 43.0).abs() < 1.0,
        "{pc:?}"
    );
    assert!(
        (pc[1].hz - 129.0).abs() < 1.5 && (pc[1].margin + 23.0).abs() < 1.0,
        "{pc:?}"
    );
    assert!(pc.windows(2).all(|w| w[0].hz < w[1].hz));
    // MATLAB's margin reports the smallest |GM|: the high-frequency one.
    assert!((lf.gain_margin().unwrap().margin - 8.05).abs() < 0.05);
}

// ---------------------------------------------------------------------------------------
// The paper's study, computed independently: the reference description turned into
// polynomials by hand (pole mapping, the closed-form ZOH of a resonance), the ZPETC filters
// and the multiplied-out CLI filter built in double-double, the loop run as direct-form
// difference equations in double-double, settle times by a plain scan over 3000 samples.
// ---------------------------------------------------------------------------------------

const FS: f64 = 15_000.0;
const UNIT: f64 = 4.0;

fn mode(hz: f64, zeta: f64) -> Vec<f64> {
    // A(q) = 1 − 2 e^{−ζωT} cos(ωT√(1−ζ²)) q + e^{−2ζωT} q²
    let w = std::f64::consts::TAU * hz / FS;
    let r = (-zeta * w).exp();
    vec![
        1.0,
        -2.0 * r * (w * (1.0 - zeta * zeta).sqrt()).cos(),
        r * r,
    ]
}

fn ddp(c: &[f64]) -> DdPoly {
    DdPoly(c.iter().map(|&x| Dd::from(x)).collect())
}

fn eval1(p: &DdPoly) -> Dd {
    p.0.iter().fold(Dd::ZERO, |a, c| a.add(*c))
}

struct Reference {
    /// Nominal plant num (with delay) and den.
    po: (DdPoly, DdPoly),
    bu: DdPoly,
    bu_star: DdPoly,
    b0: Dd,
    cn: DdPoly,
    cd: DdPoly,
    plants: Vec<(DdPoly, DdPoly)>,
}

fn reference() -> Reference {
    let bu = ddp(&[1.0, 1.822, 1.139_057]);
    let bu_star = ddp(&[1.139_057, 1.822, 1.0]);
    let a1 = ddp(&mode(90.0, 0.30));
    let a2 = ddp(&mode(5000.0, 0.10));
    let a = a1.mul(&a2);
    let b0 = eval1(&a).div(eval1(&bu)); // Po(1) = 1
    let num = bu.scale(b0).shift(2);
    // Compensator: K (1 − ci q)(1 − cz q)² / ((1 − q)(1 − cp q)²)
    let c = |f: f64| (-std::f64::consts::TAU * f / FS).exp();
    let (ci, cz, cp) = (c(60.0), c(693.1), c(4272.0));
    let cn = ddp(&[1.0, -ci])
        .mul(&ddp(&[1.0, -cz]))
        .mul(&ddp(&[1.0, -cz]))
        .scale(Dd::from(277.7));
    let cd = ddp(&[1.0, -1.0])
        .mul(&ddp(&[1.0, -cp]))
        .mul(&ddp(&[1.0, -cp]));
    // Case 2: the 90 Hz mode at 40 Hz, numerator kept.
    let lf_den = ddp(&mode(40.0, 0.30)).mul(&a2);
    // Case 3: Po times the closed-form ZOH of ω²/(s² + 2ζωs + ω²) at 3.5 kHz, ζ = 0.04.
    let (w, z, t) = (std::f64::consts::TAU * 3500.0, 0.04, 1.0 / FS);
    let sg = z * w;
    let wd = w * (1.0 - z * z).sqrt();
    let e = (-sg * t).exp();
    let (cs, sn) = ((wd * t).cos(), (wd * t).sin());
    let rb1 = 1.0 - e * (cs + sg / wd * sn);
    let rb2 = e * e + e * (sg / wd * sn - cs);
    let rnum = ddp(&[0.0, rb1, rb2]);
    let rden = ddp(&[1.0, -2.0 * e * cs, e * e]);
    let plants = vec![
        (num.clone(), a.clone()),
        (num.clone(), lf_den),
        (num.mul(&rnum), a.mul(&rden)),
    ];
    Reference {
        po: (num, a),
        bu,
        bu_star,
        b0,
        cn,
        cd,
        plants,
    }
}

/// Direct-form closed loop in Dd with polynomial plant and compensator.
fn loop_y(p: &(DdPoly, DdPoly), r: &Reference, rin: &[f64], uff: &[f64]) -> Vec<f64> {
    common::dd_loop_poly(p, &(r.cn.clone(), r.cd.clone()), rin, uff).0
}

fn bang_bang(td: f64, n: usize) -> Vec<f64> {
    let tm = td * UNIT / (1.0 - 0.025_f64.sqrt());
    (0..n)
        .map(|k| {
            let s = k as f64 / tm;
            if s >= 1.0 {
                1.0
            } else if s <= 0.5 {
                2.0 * s * s
            } else {
                1.0 - 2.0 * (1.0 - s) * (1.0 - s)
            }
        })
        .collect()
}

fn settle(y: &[f64]) -> Option<usize> {
    let last_out = y.iter().rposition(|v| (v - 1.0).abs() > 0.05)?;
    (last_out + 1 < y.len()).then_some(last_out + 1)
}

/// Independent `ta` (samples) for case `c`, PI and CLI, at desired settle time `td`.
fn reference_ta(r: &Reference, c: usize, td: f64) -> [Option<usize>; 2] {
    const N: usize = 3000;
    let yd = bang_bang(td, N);
    let ydd = to_dd(&yd);
    let bu1 = eval1(&r.bu);
    let k2 = Dd::from(1.0).div(r.b0.mul(bu1).mul(bu1));
    // PI: u_ff = Po†·yd = A·Bu*/(b0·Bu(1)²)·yd (an FIR: Bc = b0), r = q⁴·yd.
    let pdag = r.po.1.mul(&r.bu_star).scale(k2);
    let uff: Vec<f64> = dd_filter(&pdag, &DdPoly::one(), &ydd)
        .iter()
        .map(|v| v.to_f64())
        .collect();
    let r_pi: Vec<f64> = (0..N)
        .map(|k| if k >= 4 { yd[k - 4] } else { 0.0 })
        .collect();
    let y_pi = loop_y(&r.plants[c], r, &r_pi, &uff);
    // CLI: r = HCLo†·yd in the general multiplied-out form (A·CD + q^d·B·CN)·Bu* / (Bc·CN·Bu(1)²).
    let char_poly = r.po.1.mul(&r.cd).add(&r.po.0.mul(&r.cn));
    let num = char_poly.mul(&r.bu_star);
    let den = r.cn.scale(r.b0.mul(bu1).mul(bu1));
    let r_cli: Vec<f64> = dd_filter(&num, &den, &ydd)
        .iter()
        .map(|v| v.to_f64())
        .collect();
    let y_cli = loop_y(&r.plants[c], r, &r_cli, &vec![0.0; N]);
    [settle(&y_pi), settle(&y_cli)]
}

#[test]
fn disk_drive_reproduces_the_paper_against_an_independent_computation() {
    let study = load("disk-drive");
    let sweep = study.sweep().unwrap();
    let r = reference();
    for (c, cs) in sweep.cases.iter().enumerate() {
        for (j, &td) in study.sweep_values().iter().enumerate() {
            let want = reference_ta(&r, c, td);
            for (arch, a) in cs.arch.iter() {
                let got = a.ta[j].samples();
                let w = want[usize::from(arch == Arch::Cli)];
                assert_eq!(
                    got, w,
                    "{} / {arch:?} / td {td}: bench {got:?}, reference {w:?}",
                    cs.case
                );
            }
        }
    }
    // The figures the README quotes (normalized units of 4 samples), pinned to the sample.
    let min = |c: usize, a: Arch| {
        let m = sweep.cases[c].arch[a].minimum.clone().unwrap();
        (m.samples, m.at, m.at_sweep_limit)
    };
    let (pi, cli) = (Arch::Pi, Arch::Cli);
    assert_eq!(min(0, pi), (10, vec![1.25, 1.0], true)); // nominal PI: 2.50 (paper 2.25 at td 1)
    assert_eq!(min(0, cli), (9, vec![1.0], true)); //       nominal CLI: 2.25 (paper 2.25 at td 1)
    assert_eq!(min(1, pi), (20, vec![1.25, 1.0], true)); // LF error PI: 5.00 (paper 5 at td 1)
    assert_eq!(min(1, cli), (15, vec![2.75], false)); //    LF error CLI: 3.75 (paper 3.5 at td 2.75)
    assert_eq!(min(2, pi), (14, vec![1.25, 1.0], true)); // 3.5 kHz PI: 3.50 (paper 4 at td 1.5)
    assert_eq!(min(2, cli), (13, vec![1.25, 1.0], true)); // 3.5 kHz CLI: 3.25 (paper 3.5 at td 1)
}

#[test]
fn disk_drive_phase_error_near_1_khz_low_frequency_case() {
    // Paper, Fig. 10: PI 8.5°, CLI under 2° near 1 kHz. Ours, computed from the transfer
    // functions pointwise: PI −6.9°, CLI −2.3° — CLI clearly smaller, as in the paper.
    let study = load("disk-drive");
    let fr = study.frequency_responses(1, &[1000.0]);
    let pi = fr.tracking.pi[0].arg().to_degrees();
    let cli = fr.tracking.cli[0].arg().to_degrees();
    assert!((pi - -6.93).abs() < 0.01, "PI {pi}");
    assert!((cli - -2.34).abs() < 0.01, "CLI {cli}");
    // Independently: y/yd for CLI = HCL·HCLo†, from the reference polynomials in f64.
    let r = reference();
    let z = Complex64::from_polar(1.0, std::f64::consts::TAU * 1000.0 / FS);
    let ev = |p: &DdPoly| {
        p.0.iter().rev().fold(Complex64::new(0.0, 0.0), |acc, c| {
            acc * z.inv() + c.to_f64()
        })
    };
    let p = ev(&r.plants[1].0) / ev(&r.plants[1].1);
    let c = ev(&r.cn) / ev(&r.cd);
    let hcl = p * c / (1.0 + p * c);
    let bu1 = eval1(&r.bu).to_f64();
    let num = ev(&r.po.1.mul(&r.cd).add(&r.po.0.mul(&r.cn)).mul(&r.bu_star));
    let den = ev(&r.cn) * r.b0.to_f64() * bu1 * bu1;
    let y = hcl * num / den * z.powu(4);
    assert!(
        (y.arg().to_degrees() - cli).abs() < 1e-6,
        "{} vs {cli}",
        y.arg().to_degrees()
    );
}
