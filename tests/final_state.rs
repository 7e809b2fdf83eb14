//! Final-state control and the between-sample judge, end to end: every input reaches
//! rest on the model it was designed on, the judge at the samples agrees with the
//! plant's independent ZOH discretization, the output between the samples agrees with a
//! closed form, and the command line refuses what it cannot do in plain words.

use seekbench::{
    FeedforwardRun, FscMethod, SeekMethod,
    family::ParamId,
    feedforward::Options,
    inverse::Arch,
    inverse::final_state::{self, RestToRest, Shaping},
    lti::{ModalModel, ModalTerm, Sections},
    preset,
    seek::settle_time::settle_time,
};

fn nss(distance: &str) -> seekbench::Study {
    preset::load_builtin(&format!("nss-hdd@{distance}")).unwrap_or_else(|e| panic!("{e:?}"))
}

#[test]
fn every_fsc_input_brings_the_full_order_nss_model_to_rest() {
    let study = nss("10");
    let fs = study.fs();
    let full = study
        .population()
        .and_then(|p| p.base.as_ref())
        .unwrap_or_else(|| panic!("the NSS preset varies a full-order base"))
        .sampled(fs)
        .unwrap_or_else(|e| panic!("{e}"));
    let model = RestToRest::new(&full, 10.0).unwrap_or_else(|e| panic!("{e}"));
    // Seven modes (14 states) and the 10 µs input delay's fraction of a sample.
    assert_eq!(model.shortest(), 15);
    let shaping = Shaping::around(vec![3000.0, 4100.0, 5000.0, 7000.0, 12300.0, 16400.0]);
    for n in [15, 20, 30, 46] {
        let u = final_state::minimum_norm(&model, n).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            model.residual(&u) < 1e-9,
            "fsc N = {n}: {}",
            model.residual(&u)
        );
        let q = final_state::shaped(&model, n, &shaping, fs).unwrap_or_else(|e| panic!("{e}"));
        assert!(model.residual(&q) < 1e-9, "fsc-shaped N = {n}");
        // The delayed input is part of the state: the last step's input is zero.
        assert!(u[n - 1].abs() <= 1e-9 * u.iter().fold(0.0_f64, |a, x| a.max(x.abs())));
    }
    let err = final_state::minimum_norm(&model, 14)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(err.contains("the shortest N is 15"), "{err}");
}

#[test]
fn the_judge_at_the_samples_agrees_with_each_plants_own_discretization() {
    // The grid's points at the samples come from the state-space model; the settle time
    // of the same input through the member's ZOH transfer function (the path every sweep
    // uses, checked against the 192-bit reference) must be the same sample.
    let study = nss("10");
    let pop = study.population().unwrap_or_else(|| panic!("a population"));
    let res = FeedforwardRun::new(
        &study,
        Options {
            intersample: 10,
            open_loop: true,
        },
    )
    .and_then(|r| r.run())
    .unwrap_or_else(|e| panic!("{e}"));
    let at_zero: Vec<usize> = (0..pop.count)
        .filter(|&i| {
            pop.params(i)
                .iter()
                .any(|(p, v)| *p == ParamId::LoopGainPercent && *v == 0.0)
        })
        .collect();
    assert_eq!(at_zero.len(), 18);
    assert_eq!(res.members.len(), 18);
    let beta = study.band();
    let mut checked = 0;
    // The final-state rows (PI's and CLI's are checked against the sweep below).
    for row in res
        .rows
        .iter()
        .filter(|r| matches!(r.method, SeekMethod::Fsc(_)) && r.steps % 5 == 0)
    {
        for (k, &i) in at_zero.iter().enumerate() {
            let plant = study
                .population_member(i)
                .and_then(|m| m.plant.ok())
                .unwrap_or_else(|| panic!("member {i}"));
            let mut u = row.input.clone();
            u.resize(8000, 0.0);
            let y = Sections::from_zpk(&plant).filter(&u);
            let direct = settle_time(&y, 10.0, beta).samples();
            assert_eq!(
                row.verdicts[k].sampled,
                direct,
                "{} N {} member {i}",
                row.method.key(),
                row.steps
            );
            // Between the samples the head can only be out longer.
            if let (Some(t), Some(s)) = (row.verdicts[k].seek, direct) {
                assert!(t.ceil() >= s as f64 - 1e-9, "{t} against {s}");
            }
            checked += 1;
        }
    }
    assert!(checked > 100);
}

#[test]
fn fsc_robust_with_the_loop_runs_every_member_and_fsc_robust_alone_beats_fsc_alone() {
    let study = nss("10");
    let open = FeedforwardRun::new(&study, Options::default())
        .and_then(|r| r.run())
        .unwrap_or_else(|e| panic!("{e}"));
    let limit = study.design_space().actuator_limit;
    assert_eq!(limit, Some(0.03));
    let worst = |m| {
        open.best(m, limit)
            .and_then(seekbench::feedforward::StepsResult::worst)
    };
    let (fsc, robust) = (
        worst(SeekMethod::Fsc(FscMethod::Fsc)),
        worst(SeekMethod::Fsc(FscMethod::Robust)),
    );
    assert!(robust < fsc, "{robust:?} against {fsc:?}");
    // The benchmark's goal: every one of the 18 plants within ±0.1 track by 16.5 samples,
    // judged between the samples, at no more than 0.03 A (its example takes 19.8).
    assert!(robust.is_some_and(|w| w <= 16.5), "{robust:?}");
    for m in FscMethod::ALL.map(SeekMethod::Fsc) {
        let b = open
            .best(m, limit)
            .unwrap_or_else(|| panic!("{m:?} has a best row"));
        assert!(b.peak_u() <= 0.03 && b.overshoot() < 0.5, "{m:?}");
    }
    // The residual vibration of each best row's worst plant: 10 ms at 264 kHz, 100 Hz
    // bins, its largest peak on one of the plant's modes (moved at most −5 … +2.5 %).
    // PI feedforward alone has a best row too; CLI, with no loop to drive, none.
    assert_eq!(open.residuals.len(), 4);
    assert!(open.best(SeekMethod::Paper(Arch::Cli), limit).is_none());
    let modes = [3000.0, 4100.0, 5000.0, 7000.0, 12300.0, 16400.0];
    for (m, _, r) in &open.residuals {
        assert_eq!(r.hz.len(), 1321, "{m:?}");
        assert!((r.hz[1] - 100.0).abs() < 1e-9);
        let (f, _) = r.peaks(1)[0];
        assert!(
            modes.iter().any(|h| (f - h).abs() <= 0.06 * h + 100.0),
            "{m:?}: largest residual peak at {f} Hz"
        );
    }
    let looped = FeedforwardRun::new(
        &study,
        Options {
            intersample: 10,
            open_loop: false,
        },
    )
    .and_then(|r| r.run())
    .unwrap_or_else(|e| panic!("{e}"));
    // Every loop (18 plants × loop gain 0, +5, −5 %) is judged.
    assert_eq!(looped.members.len(), 54);
    // The split: 18 loops at loop gain 0 %, 36 with a ±5 % error; the worst is the
    // larger of the two parts' worst.
    let g = &looped.loop_gains;
    assert_eq!(g.iter().filter(|v| **v == 0.0).count(), 18);
    assert_eq!(g.iter().filter(|v| v.abs() == 5.0).count(), 36);
    for m in SeekMethod::ALL {
        let b = looped
            .best(m, limit)
            .unwrap_or_else(|| panic!("{m:?} has a best row through the loop"));
        let (zero, error) = (b.worst_of(|i| g[i] == 0.0), b.worst_of(|i| g[i] != 0.0));
        let (zero, error) = (zero.unwrap_or(f64::NAN), error.unwrap_or(f64::NAN));
        assert_eq!(b.worst(), Some(zero.max(error)), "{m:?}");
        // The gain error is the loop's to correct: it is what the worst loop waits for.
        assert!(error > zero, "{m:?}: {error} against {zero}");
    }
}

#[test]
fn a_resonance_between_the_samples_is_its_closed_form_step_response() {
    // ω²/(s² + 2ζωs + ω²) behind a 0.37-sample delay, a unit step held from k = 0:
    // y(t) = 1 − e^{−ζωt'}(cos ω_d t' + ζ/√(1−ζ²) sin ω_d t'), t' = t − τ.
    let (hz, zeta, fs) = (700.0, 0.05, 8000.0);
    let t = 1.0 / fs;
    let tau = 0.37 * t;
    let fam = seekbench::family::Family::Modal {
        terms: vec![ModalTerm::resonance(hz, zeta)],
        times: vec![],
        gain: 1.0,
        delay: 0,
        input_delay: tau,
    };
    let s = fam.sampled(fs).unwrap_or_else(|e| panic!("{e}"));
    let m = 16;
    let y = s
        .intersample(m)
        .unwrap_or_else(|e| panic!("{e}"))
        .output(&[1.0; 60]);
    let w = std::f64::consts::TAU * hz;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    for (i, v) in y.iter().enumerate() {
        let tp = t * i as f64 / m as f64 - tau;
        let exact = if tp <= 0.0 {
            0.0
        } else {
            1.0 - (-zeta * w * tp).exp()
                * ((wd * tp).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * tp).sin())
        };
        assert!(
            (v - exact).abs() < 1e-12,
            "grid point {i}: {v} against {exact}"
        );
    }
    // And the model sampled is the same model the sweep discretizes.
    let zpk = ModalModel::sum(vec![ModalTerm::resonance(hz, zeta)])
        .discretize_delayed(t, 0, tau)
        .unwrap_or_else(|e| panic!("{e}"))
        .zpk;
    let ys = Sections::from_zpk(&zpk).filter(&[1.0; 60]);
    for k in 0..60 {
        assert!((ys[k] - y[k * m]).abs() < 1e-12, "sample {k}");
    }
}

#[test]
fn pi_and_cli_rows_judged_at_the_samples_are_the_sweeps_settle_times() {
    // Two independent paths to the same seeks: the sweep's convolution shortcut on the
    // bench's "full order" case, and the final-state table's direct loop simulation of
    // the same plant fed to the continuous model's grid (M = 1: its samples).
    let study = nss("10");
    let case = study
        .case_index("full order")
        .unwrap_or_else(|| panic!("the NSS preset has a full-order case"));
    let sweep = study.sweep().unwrap_or_else(|e| panic!("{e}"));
    let run = |m| {
        FeedforwardRun::new(
            &study,
            Options {
                intersample: m,
                open_loop: false,
            },
        )
        .and_then(|r| r.run())
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let (at_samples, between) = (run(1), run(10));
    let member = at_samples
        .members
        .iter()
        .position(|n| n.starts_with("#0 "))
        .unwrap_or_else(|| panic!("{:?}", at_samples.members));
    let mut checked = 0;
    for arch in Arch::ALL {
        let ta = &sweep.cases[case].arch[arch].ta;
        for (row, fine) in at_samples
            .rows
            .iter()
            .zip(&between.rows)
            .filter(|(r, _)| r.method == SeekMethod::Paper(arch))
        {
            let i = study
                .sweep_values()
                .iter()
                .position(|v| (v * study.time_unit() - row.value).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{} is a sweep value", row.value));
            let v = row.verdicts[member];
            assert_eq!(v.sampled, ta[i].samples(), "{arch:?} at {}", row.value);
            // At M = 1 the grid is the samples; between them the head is out as long or longer.
            assert_eq!(
                v.seek,
                v.sampled.map(|k| k as f64),
                "{arch:?} at {}",
                row.value
            );
            let f = fine.verdicts[member];
            assert_eq!(f.sampled, v.sampled);
            if let (Some(t), Some(k)) = (f.seek, f.sampled) {
                assert!(t.ceil() >= k as f64 - 1e-9, "{t} against {k}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * study.sweep_values().len());
}

#[test]
fn a_slew_limit_keeps_each_best_row_within_it_and_comes_from_the_bench() {
    let (_, text) = preset::BUILTIN
        .iter()
        .find(|(i, _)| *i == "nss-hdd")
        .unwrap_or_else(|| panic!("the NSS preset is built in"));
    let limited = text.replace(
        "    actuator_limit: 0.03,\n",
        "    actuator_limit: 0.03,\n    slew_limit: 0.01,\n",
    );
    let study = preset::load_str(&limited).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(study.design_space().slew_limit, Some(0.01));
    let options = Options {
        intersample: 1,
        open_loop: true,
    };
    let mut res = FeedforwardRun::new(&study, options)
        .and_then(|r| r.run())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(res.slew_limit, Some(0.01));
    let limit = study.design_space().actuator_limit;
    let method = SeekMethod::Fsc(FscMethod::Robust);
    // Without the slew limit: the fastest admissible row; then half its peak |Δu|.
    res.slew_limit = None;
    let free = res
        .best(method, limit)
        .unwrap_or_else(|| panic!("a best row"));
    let (free_worst, slew) = (free.worst(), 0.5 * free.peak_du());
    res.slew_limit = Some(slew);
    let best = res
        .best(method, limit)
        .unwrap_or_else(|| panic!("a best row within it"));
    assert!(best.peak_du() <= slew && best.worst() > free_worst);
    // Every row that settles sooner and is otherwise admissible steps u by more.
    let mut faster = 0;
    for r in res.rows.iter().filter(|r| r.method == method) {
        let over = seekbench::feedforward::OVERSHOOT_LIMIT_BANDS * res.band;
        let admissible = r.overshoot() < over && limit.is_none_or(|l| r.peak_u() <= l);
        if admissible && r.worst().is_some_and(|w| Some(w) < best.worst()) {
            assert!(
                r.peak_du() > slew,
                "N {}: {} within {slew}",
                r.steps,
                r.peak_du()
            );
            faster += 1;
        }
    }
    assert!(faster > 0);
}

/// The disk drive (a plant given by z-plane roots, no continuous model) with its cases as
/// the judged members: its population left out, so the run is quick.
fn disk_drive_cases() -> seekbench::Study {
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap_or_else(|e| panic!("{e}"));
    let start = text
        .find("    population: (")
        .unwrap_or_else(|| panic!("the disk drive has a population"));
    let end = start
        + text[start..]
            .find("\n    ),\n")
            .unwrap_or_else(|| panic!("its population block ends"))
        + "\n    ),\n".len();
    let mut cut = text.clone();
    cut.replace_range(start..end, "");
    preset::load_str(&cut).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fsc_on_a_plant_given_in_z_is_fsc_on_the_continuous_model_it_samples() {
    // The wafer stage's axis (rigid body, two modes, one sample of delay): once as its
    // continuous model sampled (van Loan, the delay in a delay line), once as the ZOH
    // transfer function of it realized in sections (matched poles, the delay a shift
    // register, one state more than a minimal realization: the ZOH's lag is both in the
    // delay and in a zero at z = 0). Rest from N on is the same constraint on both, so
    // the minimum-norm input is the same.
    let study = preset::load_builtin("wafer-stage").unwrap_or_else(|e| panic!("{e}"));
    let fs = study.fs();
    let fam = study.family();
    assert!(fam.is_continuous());
    let sampled = fam.sampled(fs).unwrap_or_else(|e| panic!("{e}"));
    let z = seekbench::family::Family::Discrete(fam.zpk(fs).unwrap_or_else(|e| panic!("{e}")));
    assert!(!z.is_continuous());
    let realized = z.realization(fs).unwrap_or_else(|e| panic!("{e}"));
    assert!(!realized.is_continuous());
    let (a, b) = (
        RestToRest::new(&sampled, 1.0).unwrap_or_else(|e| panic!("{e}")),
        RestToRest::new(&realized, 1.0).unwrap_or_else(|e| panic!("{e}")),
    );
    assert_eq!(a.shortest(), b.shortest());
    for n in [a.shortest(), 12, 20, 30] {
        let (ua, ub) = (
            final_state::minimum_norm(&a, n).unwrap_or_else(|e| panic!("{e}")),
            final_state::minimum_norm(&b, n).unwrap_or_else(|e| panic!("{e}")),
        );
        let scale = ua.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (x, y) in ua.iter().zip(&ub) {
            assert!((x - y).abs() <= 1e-7 * scale, "N = {n}: {x} against {y}");
        }
    }
    // Given in z, it has its samples and nothing between them.
    assert!(realized.intersample(1).is_ok());
    let e = realized
        .intersample(10)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("discrete time") && e.contains("intersample 1"),
        "{e}"
    );
}

#[test]
fn fsc_brings_the_disk_drive_given_in_z_to_rest_and_its_table_runs_at_the_samples() {
    let study = disk_drive_cases();
    let fs = study.fs();
    assert!(!study.family().is_continuous());
    let nominal = study.design().nominal();
    let model = RestToRest::new(
        &study
            .family()
            .realization(fs)
            .unwrap_or_else(|e| panic!("{e}")),
        study.distance(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // Two modes (four poles), two samples of delay that the two zeros at z = 0 of
    // q² Bu(q) / A(q) cancel: Bu(z)/A(z) is of order 4.
    assert_eq!(model.shortest(), 4);
    let plant = Sections::from_zpk(nominal);
    for n in [4, 6, 8, 12, 20] {
        let u = final_state::minimum_norm(&model, n).unwrap_or_else(|e| panic!("{e}"));
        assert!(model.residual(&u) < 1e-9, "N = {n}: {}", model.residual(&u));
        // The nominal z-model driven by the input, held at its rest value after N: at D
        // from sample N on, to rounding (the plant has no rigid body: it rests with u = 1).
        let y = plant.filter(&model.held(&u, n + 200));
        for (k, v) in y.iter().enumerate().skip(n) {
            assert!((v - study.distance()).abs() < 1e-9, "N = {n}: y({k}) = {v}");
        }
    }
    // Its judge's grid (the samples) is the z-model's output: the realization against
    // the sections' own filter, on an input that excites every state.
    let grid = study
        .family()
        .realization(fs)
        .and_then(|s| s.intersample(1))
        .unwrap_or_else(|e| panic!("{e}"));
    let u: Vec<f64> = (0..300)
        .map(|k: u32| f64::from((k * 7919) % 97) / 97.0 - 0.5)
        .collect();
    let (a, b) = (grid.output(&u), plant.filter(&u));
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!((x - y).abs() <= 1e-12 * scale, "y({k}): {x} against {y}");
    }
    // The table: at the samples by default, every case judged, PI's and CLI's rows the
    // sweep's settle times.
    let options = Options::for_study(&study, None, false);
    assert_eq!(options.intersample, 1);
    let res = FeedforwardRun::new(&study, options)
        .and_then(|r| r.run())
        .unwrap_or_else(|e| panic!("{e}"));
    // The cases with a physical model (the unmodeled mode's is known by its samples).
    let judged: Vec<usize> = (0..study.cases().len())
        .filter(|&c| study.cases()[c].family.is_some())
        .collect();
    assert!(judged.len() >= 2);
    assert_eq!(res.members.len(), judged.len());
    assert_eq!(res.not_judged.len(), study.cases().len() - judged.len());
    let sweep = study.sweep().unwrap_or_else(|e| panic!("{e}"));
    let mut checked = 0;
    for arch in Arch::ALL {
        for row in res
            .rows
            .iter()
            .filter(|r| r.method == SeekMethod::Paper(arch))
        {
            let i = study
                .sweep_values()
                .iter()
                .position(|v| (v * study.time_unit() - row.value).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{} is a sweep value", row.value));
            for (&c, v) in judged.iter().zip(&row.verdicts) {
                assert_eq!(v.sampled, sweep.cases[c].arch[arch].ta[i].samples());
                assert_eq!(v.seek, v.sampled.map(|k| k as f64));
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * study.sweep_values().len() * judged.len());
    assert!(
        res.rows
            .iter()
            .any(|r| r.method == SeekMethod::Fsc(FscMethod::Fsc))
    );
    // Between the samples it has nothing to judge, and says so.
    let e = FeedforwardRun::new(
        &study,
        Options {
            intersample: 10,
            open_loop: false,
        },
    )
    .and_then(|r| r.run())
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no continuous output between the samples"),
        "{e}"
    );
}
