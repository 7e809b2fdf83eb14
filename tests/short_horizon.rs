//! The certified short horizon: a sweep simulates its step responses only as far as
//! the modal sums of the loop prove every later sample inside the band. Its settle
//! times and band-edge flags must be those of DESIGN's whole horizon, member by member,
//! on every shipped population; the modal sums must be the loop's own; and where the
//! proof cannot be given the sweep must fall back to the whole horizon.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use seekbench::{
    Study,
    inverse::Arch,
    preset::{self, BUILTIN},
    seek::{self, modal_tail::Output},
    study::{CaseLoop, Workspace, convolution::Taps},
};

fn builtin(id: &str) -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == id).unwrap();
    preset::load_str(text).unwrap()
}

fn member_loop(study: &Study, i: usize) -> Option<CaseLoop> {
    let pop = study.population()?;
    let plant = pop.member(i, study.family(), study.fs()).plant.ok()?;
    let cl = CaseLoop::new(&plant, study.design().compensator().expect("a loop")).ok()?;
    cl.is_stable().then_some(cl)
}

/// Every member of every shipped population: the short horizon's settle times and
/// flags equal the whole horizon's, and most members take the short path (so that the
/// comparison is not empty).
#[test]
fn every_member_settles_as_over_the_whole_horizon() {
    let mut populations = 0;
    for (id, text) in BUILTIN {
        let study = preset::load_str(text).unwrap();
        let Some(pop) = study.population() else {
            continue;
        };
        populations += 1;
        let taps: Vec<Taps> = study.trajectories().iter().map(Taps::of).collect();
        let longest = study.longest_trajectory();
        let inputs = study.step_inputs(seekbench::limits::HORIZON_CAP);
        let (mut ws, mut full_ws) = (Workspace::default(), Workspace::default());
        let (mut short, mut members) = (0usize, 0usize);
        let mut simulated = 0usize;
        for i in 0..pop.count {
            let Some(cl) = member_loop(&study, i) else {
                continue;
            };
            members += 1;
            let horizon = study.horizon(&cl, longest);
            let fast = study.sweep_both_edges_with(&cl, &taps, &horizon, &inputs, &mut ws);
            if let Some(n) = ws.short_samples() {
                short += 1;
                simulated += n;
                assert!(n < horizon.samples, "{id} member {i}");
            }
            let whole =
                study.sweep_both_edges_full_with(&cl, &taps, &horizon, &inputs, &mut full_ws);
            assert_eq!(fast, whole, "{id} member {i}");
        }
        assert!(members > 0, "{id}");
        assert!(
            short * 10 >= members * 9,
            "{id}: only {short} of {members} members took the short horizon"
        );
        eprintln!(
            "{id}: {short} of {members} members on a short horizon, {:.0} samples on average",
            simulated as f64 / short.max(1) as f64
        );
    }
    assert!(populations >= 2, "{populations}");
}

/// Every 25th disk-drive member and every NSS variant, against each seek simulated
/// directly over the rule's horizon (`seek::run`, its own feedforward filters and loop)
/// and judged by `settle_time` and `decided_at_band_edge`.
#[test]
fn sampled_members_equal_direct_simulation() {
    for (id, every) in [("disk-drive", 25), ("nss-hdd", 1)] {
        let study = builtin(id);
        let pop = study.population().unwrap();
        let trajectories = study.trajectories();
        let taps: Vec<Taps> = trajectories.iter().map(Taps::of).collect();
        let longest = study.longest_trajectory();
        let inputs = study.step_inputs(seekbench::limits::HORIZON_CAP);
        let mut ws = Workspace::default();
        for i in (0..pop.count).step_by(every) {
            let Some(cl) = member_loop(&study, i) else {
                continue;
            };
            let horizon = study.horizon(&cl, longest);
            let fast = study.sweep_both_edges_with(&cl, &taps, &horizon, &inputs, &mut ws);
            for arch in Arch::ALL {
                for (t, &(ta, edge)) in trajectories.iter().zip(&fast[arch]) {
                    let s = seek::run(study.design(), &cl.sim, arch, t, study.band(), &horizon);
                    assert_eq!(ta, s.settle, "{id} member {i} {arch:?} td {}", t.duration);
                    let direct_edge = s.settle.is_settled()
                        && seek::decided_at_band_edge(&s.signals.y, study.distance(), study.band());
                    assert_eq!(edge, direct_edge, "{id} member {i} {arch:?}");
                }
            }
        }
    }
}

/// The modal sums are the loop's own: on every shipped preset's cases, both outputs
/// (`y` and `u`) and both architectures, `G(1) + Σ cᵢ pᵢᵐ` equals the simulated unit-step
/// response to rounding at every sample past the delays, and the bound holds there.
#[test]
fn the_modal_sums_are_the_simulated_step_responses() {
    let mut checked = 0;
    let mut worst = 0.0_f64;
    for (id, text) in BUILTIN {
        let study = preset::load_str(text).unwrap();
        let n = 3000;
        let inputs = study.step_inputs(n);
        for i in 0..study.cases().len() {
            let cl = study.case_loop(i).unwrap();
            if !cl.is_stable() {
                continue;
            }
            for arch in Arch::ALL {
                let (mut u, mut y) = (vec![0.0; n], vec![0.0; n]);
                cl.sim
                    .simulate(&inputs.r[arch], &inputs.u_ff[arch], &mut u, &mut y);
                let peak = |x: &[f64]| x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let scale = [peak(&u), peak(&y), peak(&inputs.r[arch]), 1.0]
                    .into_iter()
                    .fold(peak(&inputs.u_ff[arch]), f64::max);
                for (output, signal) in [(Output::Y, &y), (Output::U, &u)] {
                    let tail = study
                        .modal_tail(&cl, arch, output)
                        .unwrap_or_else(|| panic!("{id} case {i} {arch:?} {output:?}"));
                    // The simulation's own rounding: a few thousand ulps of the loop's
                    // largest signal (the flexible arm's inverse drives its plant with
                    // 10⁸, so its y carries 10⁻⁸).
                    let tol = 4096.0 * f64::EPSILON * scale;
                    for (m, &x) in signal.iter().enumerate().skip(tail.valid_from()) {
                        let v = tail.value(m).unwrap();
                        // And the modal sum's own: its residues are as accurate as the
                        // poles over their separation (1.3e-9 of the modes' size at worst
                        // here, on the NSS loop's 16 poles); the bound adds 1e-6.
                        let err = (x - v).abs();
                        worst = worst.max((err - tol) / tail.transient(m));
                        assert!(
                            err <= tol + 1e-8 * tail.transient(m),
                            "{id} case {i} {arch:?} {output:?} m = {m}: {x} vs {v}"
                        );
                        assert!(
                            (x - tail.final_value()).abs() <= tail.transient(m) + tol,
                            "{id} case {i} {arch:?} {output:?} m = {m}: bound"
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 80, "{checked}");
    eprintln!("worst modal-sum error per unit of the modes' size: {worst:.1e}");
}

fn disk_drive_at_gain_margin(db: f64) -> Study {
    let text = std::fs::read_to_string("presets/disk-drive.ron").unwrap();
    let gain = 277.7 * 10f64.powf((7.999_144_353_864_125 - db) / 20.0);
    let text = text
        .replace("        gain: 277.7,", &format!("        gain: {gain},"))
        .replace("count: 1000,", "count: 1,");
    preset::load_str(&text).unwrap()
}

/// A loop close to marginal but not capped (the disk drive's gain raised to 0.3 dB of
/// gain margin): its slow mode's residue makes the proof need a longer horizon than the
/// nominal loop's (and still far shorter than the rule's); every settle time and flag
/// equals the whole horizon's. At 0.001 dB the rule's horizon is capped, and no short
/// horizon is offered: the capped horizon's own tail bound decides
/// (`tests/numerics.rs`).
#[test]
fn a_near_marginal_loop_takes_a_longer_proof() {
    let s = disk_drive_at_gain_margin(0.3);
    let cl = s.case_loop(0).unwrap();
    let taps: Vec<Taps> = s.trajectories().iter().map(Taps::of).collect();
    let horizon = s.horizon(&cl, s.longest_trajectory());
    assert!(!horizon.capped, "{horizon:?}");
    let inputs = s.step_inputs(horizon.samples);
    let mut ws = Workspace::default();
    let fast = s.sweep_both_edges_with(&cl, &taps, &horizon, &inputs, &mut ws);
    let near = ws.short_samples().unwrap();
    let whole = s.sweep_both_edges_full_with(&cl, &taps, &horizon, &inputs, &mut ws);
    assert_eq!(fast, whole);
    assert!(fast.values().flatten().all(|(t, _)| t.is_settled()));
    let nominal = builtin("disk-drive");
    let ncl = nominal.case_loop(0).unwrap();
    let nh = nominal.horizon(&ncl, nominal.longest_trajectory());
    let base = nominal
        .short_horizon(&ncl, &taps, &nh, nh.samples)
        .unwrap()
        .samples;
    assert!(
        near > 2 * base && near * 2 < horizon.samples,
        "{near} against the nominal's {base} and the rule's {}",
        horizon.samples
    );

    let capped = disk_drive_at_gain_margin(0.001);
    let cl = capped.case_loop(0).unwrap();
    let horizon = capped.horizon(&cl, capped.longest_trajectory());
    assert!(horizon.capped);
    assert!(
        capped
            .short_horizon(&cl, &taps, &horizon, horizon.samples)
            .is_none()
    );
}

/// The closed-loop poles refined from the nominal loop's (the population's fast path,
/// `CaseLoop::near`) are the eigenvalues of each member's loop: certified for nearly
/// every member of both shipped populations (the rest take the eigenvalues), and equal
/// to them to round-off, the realization's poles at the origin included.
#[test]
fn refined_poles_are_the_eigenvalues() {
    use seekbench::lti::refine::feedback_poles_near;
    let sorted = |mut v: Vec<seekbench::lti::Complex64>| {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    };
    for (id, least) in [("disk-drive", 0.99), ("nss-hdd", 0.0)] {
        let study = builtin(id);
        let pop = study.population().unwrap();
        let comp = study.design().compensator().expect("a loop");
        let nominal = study.design().nominal_loop_poles();
        let mut certified = 0usize;
        for i in 0..pop.count {
            let Ok(plant) = pop.member(i, study.family(), study.fs()).plant else {
                continue;
            };
            let sim = seek::Loop::new(&plant, comp);
            let Some(near) = feedback_poles_near(&plant, comp, sim.states(), nominal) else {
                continue;
            };
            certified += 1;
            let eig = seek::Loop::poles(&plant, comp).unwrap();
            assert_eq!(near.len(), eig.len(), "{id} member {i}");
            for (a, b) in sorted(near).iter().zip(sorted(eig)) {
                if b.norm() < 1e-4 {
                    // The eigenvalues split the origin's multiple pole by about ε^(1/k).
                    assert!(a.norm() == 0.0, "{id} member {i}: {a} vs {b}");
                } else {
                    assert!(
                        (a - b).norm() <= 1e-11 * b.norm(),
                        "{id} member {i}: {a} vs {b}"
                    );
                }
            }
        }
        eprintln!(
            "{id}: {certified} of {} members' poles certified",
            pop.count
        );
        assert!(
            certified as f64 >= least * pop.count as f64,
            "{id}: {certified}"
        );
    }
}
