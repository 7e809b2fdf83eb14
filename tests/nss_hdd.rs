//! The NSS HDD benchmark preset: that the file says what the benchmark publishes (the
//! mode table, Ts, Td, the 18 mechanical variants × 3 loop gains, the ±0.1-track band and
//! the 1- and 10-track seeks), that every one of its 54 loops is stable with the margins
//! the preset states, and that the fractional delay's zero is the closed form's.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::float_cmp)]

use seekbench::{
    inverse::Arch,
    lti::{Complex64, margins},
    preset::{
        self, Source,
        schema::{Band, BandSpec, ModeSpec, Plant},
    },
    study::{CaseLoop, Study},
};

fn text() -> String {
    std::fs::read_to_string("presets/nss-hdd.ron").unwrap()
}

/// The studies of both moves, as the bench lists them.
fn studies() -> Vec<(String, Study)> {
    let src = preset::builtin()
        .into_iter()
        .find(|s| s.id == "nss-hdd")
        .expect("nss-hdd is a built-in preset");
    src.expand()
        .into_iter()
        .map(|s: Source| (s.id.clone(), s.load().unwrap()))
        .collect()
}

/// `hdd_plantparam_v2.m`, seek mode: (Fn [Hz], ζ, Gain) of modes 1–7.
const MODES: [(f64, f64, f64); 7] = [
    (0.0, 0.0, 1.0),
    (3000.0, 0.01, -0.01),
    (4100.0, 0.03, -1.0),
    (5000.0, 0.01, 0.3),
    (7000.0, 0.01, -1.0),
    (12300.0, 0.005, 1.0),
    (16400.0, 0.005, -1.0),
];

fn residues(p: &Plant) -> (f64, Vec<(f64, f64, f64)>, f64) {
    let Plant::Modal(m) = p else {
        panic!("a modal plant")
    };
    let modes = m
        .modes
        .iter()
        .map(|x| match *x {
            ModeSpec::Residue { hz, zeta, gain } => (hz, zeta, gain),
            other => panic!("residue form, not {other:?}"),
        })
        .collect();
    (m.gain, modes, m.input_delay_s)
}

#[test]
fn the_preset_says_what_the_benchmark_publishes() {
    let b = preset::parse(&text()).unwrap();
    // Ts = 60/7200/220 s: 26.4 kHz.
    assert_eq!(b.sample_rate_hz, 7200.0 / 60.0 * 220.0);
    assert!((1.0 / b.sample_rate_hz - 37.879e-6).abs() < 1e-9);
    // Kf/m/Tp = 1.0 / 1e-3 / 2.54e-7 track/(s²·A).
    let kg = 1.0 / 1e-3 / 2.54e-7;
    // The full-order model: seven modes, residue form, Td = 10 µs.
    let full = &b.cases[1].plant;
    let seekbench::preset::schema::CasePlant::Modal(m) = full else {
        panic!("the full-order case is modal")
    };
    let (gain, modes, td) = residues(&Plant::Modal(m.clone()));
    assert!((gain / kg - 1.0).abs() < 1e-15, "{gain} against {kg}");
    let kg = gain;
    assert_eq!(modes, MODES.to_vec());
    assert_eq!(td, 10e-6);
    // The population varies the same model.
    let pop = b.population.as_ref().unwrap();
    let (gain, modes, td) = residues(pop.plant.as_ref().unwrap());
    assert_eq!((gain, modes, td), (kg, MODES.to_vec(), 10e-6));
    // The nominal: the rigid body behind Td.
    let (gain, modes, td) = residues(&b.nominal);
    assert_eq!((gain, modes, td), (kg, vec![MODES[0]], 10e-6));
    // DeltaFn, DeltaZeta, DeltaGain as published, loop gain 0, ±5 %.
    let v = pop.variants.as_ref().unwrap();
    assert_eq!(
        v.hz_percent,
        vec![
            vec![0.0; 7],
            vec![0.0, 1.0, 2.5, 0.5, 0.5, 0.5, 0.5],
            vec![0.0, -2.0, -5.0, -2.0, -2.0, -2.0, -2.0],
        ]
    );
    assert_eq!(
        v.zeta_percent,
        vec![
            vec![0.0; 7],
            vec![0.0, 0.0, 0.0, 0.0, -50.0, -50.0, -50.0],
            vec![0.0, 0.0, 0.0, 0.0, 100.0, 100.0, 100.0],
        ]
    );
    assert_eq!(
        v.gain_percent,
        vec![vec![0.0; 7], vec![0.0, -200.0, 20.0, -200.0, 0.0, 0.0, 0.0]]
    );
    assert_eq!(v.loop_gain_percent, vec![0.0, 5.0, -5.0]);
    assert_eq!(v.count(), 54);
    // pert_idx: Fn slowest, Gain fastest (then our loop gain).
    let r = v.rows(3 * 2 * 3 + 3).unwrap();
    assert_eq!((r.hz, r.zeta, r.gain, r.loop_gain), (1, 0, 1, 0));
    // ±0.1 track, 1- and 10-track seeks.
    assert_eq!(b.settle_band, BandSpec::Given(Band::Absolute(0.1)));
    assert_eq!(b.moves, vec![1.0, 10.0]);
}

#[test]
fn both_moves_load_with_the_same_absolute_band() {
    let s = studies();
    assert_eq!(
        s.iter().map(|(id, _)| id.as_str()).collect::<Vec<_>>(),
        ["nss-hdd@1", "nss-hdd@10"]
    );
    for ((_, st), (d, pct)) in s.iter().zip([(1.0, 10.0), (10.0, 1.0)]) {
        assert_eq!(st.distance(), d);
        assert!((st.band_width() - 0.1).abs() < 1e-15);
        assert!((100.0 * st.band() - pct).abs() < 1e-12);
        assert!(st.band_is_absolute());
        assert_eq!(st.population().unwrap().count, 54);
    }
}

/// A variant row names a real change: variant (Fn row 3, Gain row 2) has mode 3 at
/// 4100·0.95 Hz with its residue times 1.2, mode 2 and 4 flipped.
#[test]
fn variants_apply_the_published_changes() {
    let (_, s) = &studies()[0];
    let pop = s.population().unwrap();
    let v = pop.variants.as_ref().unwrap();
    // Fn row 3, ζ row 1, Gain row 2, loop gain 0: index ((2·3 + 0)·2 + 1)·3 + 0.
    let i = ((2 * 3) * 2 + 1) * 3;
    assert_eq!(v.name(i), "hz 3, zeta 1, gain 2, loop +0 %");
    let fam = v.apply(i, pop.base.as_ref().unwrap()).unwrap();
    let w = |hz: f64| (std::f64::consts::TAU * hz).powi(2);
    match fam.mode(2).unwrap() {
        seekbench::lti::ModalTerm::Mode { hz, zeta, gain } => {
            assert!((hz - 4100.0 * 0.95).abs() < 1e-9);
            assert_eq!(zeta, 0.03);
            // The residue g = K ω² is kept through the shift, then × 1.2.
            let g = gain * w(hz);
            assert!((g - (-1.2)).abs() < 1e-12, "{g}");
        }
        other => panic!("{other:?}"),
    }
    match fam.mode(1).unwrap() {
        seekbench::lti::ModalTerm::Mode { hz, gain, .. } => {
            let g = gain * w(hz);
            assert!((g - 0.01).abs() < 1e-14, "{g}");
        }
        other => panic!("{other:?}"),
    }
}

/// The preset states: every one of the 54 loops (and the full-order model) stable, with
/// at least 5.1 dB of gain margin and 56° of phase margin.
#[test]
fn every_one_of_the_54_loops_is_stable_with_the_stated_margins() {
    let (_, s) = &studies()[1];
    let comp = s.design().compensator().expect("a loop");
    let pop = s.population().unwrap();
    let mut worst_gm = f64::INFINITY;
    let mut worst_pm = f64::INFINITY;
    let mut crossing_again = Vec::new();
    let mut weakest = (f64::INFINITY, 0.0, 0);
    for i in 0..pop.count {
        let plant = s.population_member(i).unwrap().plant.unwrap();
        let cl = CaseLoop::new(&plant, comp).unwrap();
        assert!(cl.unstable_pole.is_none(), "variant #{i} is unstable");
        let m = margins(&plant.series(comp), s.fs());
        // The gain margin nearest instability, and the phase margin at the bandwidth (the
        // first gain crossover). Twelve loops cross 0 dB again, at 3.63–3.91 kHz (the
        // 4.1 kHz mode 5 % low on its notch's skirt), two of them also at 6.84–6.86 kHz:
        // phase-stabilized crossings of a stable loop (its poles say so above).
        worst_gm = worst_gm.min(m.gain_margin().unwrap().margin.abs());
        worst_pm = worst_pm.min(m.gain_crossovers[0].margin);
        let again: Vec<f64> = m.gain_crossovers[1..].iter().map(|c| c.hz).collect();
        if !again.is_empty() {
            crossing_again.push(i);
            let near_4k = again
                .iter()
                .filter(|f| (3600.0..3950.0).contains(*f))
                .count();
            let near_7k = again
                .iter()
                .filter(|f| (6800.0..6900.0).contains(*f))
                .count();
            assert_eq!(near_4k + near_7k, again.len(), "variant #{i}: {again:?}");
            assert_eq!(near_4k, 2, "variant #{i}: {again:?}");
        }
        let mm = m.modulus.unwrap();
        if mm.value < weakest.0 {
            weakest = (mm.value, mm.hz, i);
        }
    }
    assert!(worst_gm >= 5.1, "worst gain margin {worst_gm} dB");
    assert!(worst_pm >= 56.0, "worst phase margin {worst_pm}°");
    assert_eq!(crossing_again.len(), 12, "{crossing_again:?}");
    // The loop's weak point: its smallest modulus margin, near the flipped 3 kHz mode.
    assert!((0.39..0.41).contains(&weakest.0), "{weakest:?}");
    assert!((2900.0..3000.0).contains(&weakest.1), "{weakest:?}");
    assert_eq!(weakest.2, 46);
    // The full-order case as well.
    let cl = s.case_loop(1).unwrap();
    assert!(cl.unstable_pole.is_none());
}

/// The fraction of Td (0.264 Ts) adds a sample of delay and the closed form's zero,
/// a root of `(1 − f)² z² + (1 + 2f − 2f²) z + f²`: −2.51, outside the unit circle, which
/// ZPETC leaves uninverted.
#[test]
fn the_fractional_delay_puts_the_closed_form_zero_outside_the_circle() {
    let (_, s) = &studies()[0];
    let po = s.design().nominal();
    let f: f64 = 10e-6 * 26400.0;
    let (a, b, c) = ((1.0 - f) * (1.0 - f), 1.0 + 2.0 * f - 2.0 * f * f, f * f);
    let outer = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!(outer < -1.0);
    assert!(
        po.zeros
            .iter()
            .any(|z| (z - Complex64::new(outer, 0.0)).norm() < 1e-9),
        "{:?}, want {outer}",
        po.zeros
    );
    assert!(s.design().partition().uninvertible.len() == 1);
    // PI and CLI both settle on the nominal at the shortest td of the sweep.
    for a in Arch::ALL {
        let seek = s.seek(0, a, 10.0).unwrap();
        assert!(seek.settle.is_settled(), "{a:?}");
    }
}
