//! Robust design: the reported objective and peak |u| of every point against direct
//! simulation of every member, a brute-force search over the same space finding the
//! same optimum, the actuator limit, and the design block of a bench file.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use seekbench::{
    inverse::Arch,
    preset::{self, BUILTIN},
    robust::{DesignPoint, RobustDesign, RobustSearch},
    seek::{self, Horizon, Profile, SettleTime, Trajectory},
    study::{CaseLoop, Objective, Study},
};

/// The disk drive with `extra` fields (a design block, a limit) and `count` members.
fn disk_drive(count: usize, extra: &str) -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let text = without_design(text).replace("count: 1000,", &format!("count: {count},"));
    preset::load_str(&format!("{text}{extra}\n)\n")).unwrap()
}

/// The disk drive's text without its own design block (the last thing in the file) and
/// without its closing parenthesis.
fn without_design(text: &str) -> String {
    let start = text
        .find("    // The robust design (--design")
        .expect("the disk drive declares a design");
    text[..start].to_string()
}

const SPACE: &str = "
    design: (
        objective: P95,
        profiles: [
            BangBang,
            SCurve(jerk_fraction: [0.3, 1.0]),
            Cycloid,
            Shaped(profile: BangBang, shaper: ZV, hz: [5000.0], zeta: 0.1),
            Shaped(profile: MinimumJerk, shaper: EI, hz: [3500.0], zeta: 0.04),
        ],
    ),";

/// Every member's loop and its horizon (covering the design's longest trajectory).
fn loops(s: &Study, count: usize) -> Vec<(CaseLoop, Horizon)> {
    let longest = longest(s);
    (0..count)
        .map(|i| {
            let p = match s.population() {
                Some(pop) => pop.member(i, s.family(), s.fs()).plant.unwrap(),
                None => s.cases()[i].plant.clone(),
            };
            let cl = CaseLoop::new(&p, s.design().compensator().expect("a loop")).unwrap();
            let h = s.horizon(&cl, longest);
            (cl, h)
        })
        .collect()
}

/// The longest trajectory of the design space, samples (the horizon covers it).
fn longest(s: &Study) -> usize {
    let mut n = 0;
    for &p in &s.design_space().profiles {
        for &v in s.sweep_values() {
            let t = s.trajectory_with(p, v);
            if t.duration.is_finite() {
                n = n.max(t.length());
            }
        }
    }
    n
}

/// The profile of a point of these spaces (they have no final-state methods).
fn profile_of(p: &DesignPoint) -> Profile {
    p.candidate.profile().expect("a profile's point")
}

/// Direct simulation of one design point on every member: settle times and peak |u|.
fn direct(
    s: &Study,
    loops: &[(CaseLoop, Horizon)],
    arch: Arch,
    profile: Profile,
    v: f64,
) -> (Vec<SettleTime>, f64) {
    let traj: Trajectory = s.trajectory_with(profile, v);
    let mut ta = Vec::new();
    let mut peak = 0.0_f64;
    for (cl, horizon) in loops {
        let seek = seek::run(s.design(), &cl.sim, arch, &traj, s.band(), horizon);
        ta.push(seek.settle);
        peak = peak.max(seek.signals.u.iter().fold(0.0_f64, |m, u| m.max(u.abs())));
    }
    (ta, peak)
}

/// The objective of a list of settle times, computed here from its definition.
fn objective(o: Objective, ta: &[SettleTime]) -> Option<f64> {
    let v: Vec<f64> = ta
        .iter()
        .map(|t| t.samples().map_or(f64::INFINITY, |k| k as f64))
        .collect();
    common::statistic(o, &v)
}

fn check_point(
    s: &Study,
    loops: &[(CaseLoop, Horizon)],
    d: &RobustDesign,
    arch: Arch,
    p: &DesignPoint,
) {
    let (ta, peak) = direct(s, loops, arch, profile_of(p), p.value);
    assert_eq!(
        p.objective,
        objective(d.objective, &ta),
        "{arch:?} {} at {}",
        p.candidate.name(),
        p.value
    );
    let ties: Vec<Option<f64>> = d
        .objective
        .tie_breaks()
        .map(|o| objective(o, &ta))
        .collect();
    assert_eq!(
        p.tie_breaks.to_vec(),
        ties,
        "{arch:?} {} at {}",
        p.candidate.name(),
        p.value
    );
    assert_eq!(p.settled, ta.iter().filter(|t| t.is_settled()).count());
    assert!(
        (p.peak_u - peak).abs() <= 1e-9 * peak,
        "{arch:?} {} at {}: peak |u| {} vs {peak}",
        p.candidate.name(),
        p.value,
        p.peak_u
    );
}

#[test]
fn the_objective_at_the_optimum_is_that_of_every_member_simulated() {
    let count = 120;
    let s = disk_drive(count, SPACE);
    let d = RobustSearch::new(&s).run(count);
    assert_eq!(d.members, count);
    let loops = loops(&s, count);
    for arch in Arch::ALL {
        let a = &d.arch[arch];
        let best = a.best().expect("the disk drive settles");
        check_point(&s, &loops, &d, arch, best);
        for &i in a.families.iter().chain(&a.pareto) {
            check_point(&s, &loops, &d, arch, &a.points[i]);
        }
    }
}

#[test]
fn a_brute_force_search_finds_the_same_optimum_under_each_objective() {
    let count = 10;
    for (objective_name, o) in [
        ("P95", Objective::P95),
        ("Mean", Objective::Mean),
        ("Worst", Objective::Worst),
    ] {
        let space = SPACE.replace("objective: P95", &format!("objective: {objective_name}"));
        let s = disk_drive(count, &space);
        assert_eq!(s.design_space().objective, o);
        let d = RobustSearch::new(&s).run(count);
        let loops = loops(&s, count);
        for arch in Arch::ALL {
            // Every (profile, td) simulated directly, ranked by the documented order: the
            // objective, the other statistics (p95 → mean → worst), peak |u|, longer td.
            let mut best: Option<(f64, [f64; 2], f64, f64, Profile)> = None;
            let mut points = 0;
            for &p in &s.design_space().profiles {
                // The sweep, and the values the search extended it by.
                for &v in s.sweep_values().iter().chain(&d.extended) {
                    if !s.trajectory_with(p, v).duration.is_finite() {
                        continue;
                    }
                    points += 1;
                    let (ta, peak) = direct(&s, &loops, arch, p, v);
                    let Some(obj) = objective(o, &ta) else {
                        continue;
                    };
                    let mut ties = o
                        .tie_breaks()
                        .map(|t| objective(t, &ta).unwrap_or(f64::INFINITY));
                    let tie = [
                        ties.next().unwrap_or(f64::INFINITY),
                        ties.next().unwrap_or(f64::INFINITY),
                    ];
                    let better = best.is_none_or(|(bo, bt, bp, bv, _)| {
                        (obj, tie[0], tie[1]) < (bo, bt[0], bt[1])
                            || ((obj, tie[0], tie[1]) == (bo, bt[0], bt[1])
                                && (peak < bp * (1.0 - 1e-12)
                                    || ((peak - bp).abs() <= 1e-12 * bp && v > bv)))
                    });
                    if better {
                        best = Some((obj, tie, peak, v, p));
                    }
                }
            }
            assert_eq!(d.arch[arch].points.len(), points);
            let (obj, _, _, v, p) = best.unwrap();
            let found = d.arch[arch].best().unwrap();
            assert_eq!(
                (found.objective, found.value, profile_of(found)),
                (Some(obj), v, p),
                "{objective_name} {arch:?}"
            );
        }
    }
}

#[test]
fn the_actuator_limit_excludes_what_it_must_and_nothing_else() {
    let count = 40;
    let free = RobustSearch::new(&disk_drive(count, SPACE)).run(count);
    for arch in Arch::ALL {
        let unlimited = free.arch[arch].best().unwrap();
        // A limit below the unconstrained optimum's peak.
        let limit = unlimited.peak_u * 0.5;
        let s = disk_drive(count, &format!("{SPACE}\n    actuator_limit: {limit:e},"));
        let d = RobustSearch::new(&s).run(count);
        let a = &d.arch[arch];
        let best = a.best().unwrap();
        assert!(best.peak_u <= limit);
        let obj = |p: &DesignPoint| p.objective.unwrap_or(f64::INFINITY);
        for p in &a.points {
            assert_eq!(p.within_limit, p.peak_u <= limit);
            if p.within_limit {
                assert!(obj(p) >= obj(best));
            }
        }
        assert!(obj(best) >= obj(unlimited));
        // The front is the same with or without a limit: it shows the trade-off whole.
        assert_eq!(a.pareto, free.arch[arch].pareto);
    }
}

/// Peak `|u(k) − u(k−1)|` (from rest) of one design point over every member, simulated.
fn direct_slew(s: &Study, loops: &[(CaseLoop, Horizon)], arch: Arch, p: &DesignPoint) -> f64 {
    let traj: Trajectory = s.trajectory_with(profile_of(p), p.value);
    let mut peak = 0.0_f64;
    for (cl, horizon) in loops {
        let seek = seek::run(s.design(), &cl.sim, arch, &traj, s.band(), horizon);
        let mut prev = 0.0;
        for &u in &seek.signals.u {
            peak = peak.max((u - prev).abs());
            prev = u;
        }
    }
    peak
}

#[test]
fn the_slew_limit_holds_every_point_s_simulated_peak_du_and_excludes_the_rest() {
    let count = 30;
    // A limit too loose to bind: every point's peak |Δu| is reported, and each is the
    // largest step of u of any member, simulated.
    let loose = disk_drive(count, &format!("{SPACE}\n    slew_limit: 1e12,"));
    let free = RobustSearch::new(&loose).run(count);
    assert_eq!(free.slew_limit, Some(1e12));
    let lp = loops(&loose, count);
    let mut checked = 0;
    for arch in Arch::ALL {
        for p in &free.arch[arch].points {
            let du = p.peak_du.expect("a peak |Δu| with a slew limit");
            let want = direct_slew(&loose, &lp, arch, p);
            assert!(
                (du - want).abs() <= 1e-9 * want,
                "{arch:?} {} at {}: peak |Δu| {du} vs {want} simulated",
                p.candidate.name(),
                p.value
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} points");
    // Without a slew limit nothing is computed or reported.
    let plain = RobustSearch::new(&disk_drive(count, SPACE)).run(count);
    assert!(plain.arch.pi.points.iter().all(|p| p.peak_du.is_none()));
    for arch in Arch::ALL {
        let unlimited = free.arch[arch].best().unwrap();
        let limit = unlimited.peak_du.unwrap() * 0.5;
        let s = disk_drive(count, &format!("{SPACE}\n    slew_limit: {limit:e},"));
        let d = RobustSearch::new(&s).run(count);
        let a = &d.arch[arch];
        let best = a.best().expect("a point within the slew limit");
        assert!(best.peak_du.unwrap() <= limit);
        let obj = |p: &DesignPoint| p.objective.unwrap_or(f64::INFINITY);
        for p in &a.points {
            assert_eq!(p.within_limit, p.peak_du.unwrap() <= limit);
            if p.within_limit {
                assert!(obj(p) >= obj(best));
            }
        }
        assert!(obj(best) >= obj(unlimited));
        assert!(
            best.value > unlimited.value || best.candidate != unlimited.candidate,
            "{arch:?}: halving the slew moves the optimum"
        );
    }
}

#[test]
fn a_bench_without_a_population_designs_over_its_cases() {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let start = text.find("    population: (").unwrap();
    let text = format!("{}{}", &text[..start], ")\n");
    let s = preset::load_str(&text).unwrap();
    assert!(s.population().is_none());
    let d = RobustSearch::new(&s).run(s.design_members());
    assert!(!d.over_population);
    assert_eq!(d.members, 3);
    // Every point judged over the three cases, simulated directly.
    let loops = loops(&s, 3);
    for arch in Arch::ALL {
        let a = &d.arch[arch];
        for &i in a.families.iter().chain(&a.pareto) {
            check_point(&s, &loops, &d, arch, &a.points[i]);
        }
    }
}

#[test]
fn design_blocks_with_mistakes_are_named() {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let text = without_design(text);
    for (extra, field) in [
        (
            "design: (profiles: [SCurve(jerk_fraction: [0.5, 1.5])]),",
            "design.profiles[0].jerk_fraction[1]",
        ),
        (
            "design: (profiles: [Shaped(profile: BangBang, shaper: ZV, hz: [], zeta: 0.1)]),",
            "design.profiles[0].hz",
        ),
        (
            "design: (profiles: [Shaped(profile: BangBang, shaper: EI, hz: [100.0], zeta: 0.95)]),",
            "design.profiles[0].zeta",
        ),
        ("actuator_limit: -1.0,", "actuator_limit"),
        ("slew_limit: 0.0,", "slew_limit"),
    ] {
        let bad = format!("{text}{extra}\n)\n");
        let e = preset::load_str(&bad).unwrap_err();
        assert_eq!(e.path.as_deref(), Some(field), "{extra}: {e}");
    }
}

#[test]
fn the_shipped_disk_drive_design_is_interior_under_its_actuator_limit() {
    // The preset's limit (the paper's own seek at td = 1) makes the search decide: for
    // both architectures the optimum has shorter values tried on both sides of it, and
    // no point within the limit at a shorter td does better.
    let s = preset::load_builtin("disk-drive").unwrap();
    let d = RobustSearch::new(&s).run(s.design_members());
    assert_eq!(d.actuator_limit, Some(64.0));
    let values: Vec<f64> = s
        .sweep_values()
        .iter()
        .chain(&d.extended)
        .copied()
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    for arch in Arch::ALL {
        let a = &d.arch[arch];
        let best = a.best().expect("an optimum within the limit");
        assert!(
            best.value > lo && best.value < hi,
            "{arch:?}: optimum at td {} is the edge of {lo}..{hi}",
            best.value
        );
        assert!(best.within_limit && best.peak_u <= 64.0);
        let o = best.objective.unwrap();
        for p in a
            .points
            .iter()
            .filter(|p| p.within_limit && p.value < best.value)
        {
            assert!(
                p.objective.is_none_or(|x| x >= o),
                "{arch:?}: {} at td {} beats the optimum within the limit",
                p.candidate.name(),
                p.value
            );
        }
    }
}
