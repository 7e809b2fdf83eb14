//! Final-state control in the robust design: its points against a direct simulation of
//! every member written here (the inputs from the final-state table, the loop, a settle
//! scan of our own over a long fixed horizon), the design's FSC rows against that table,
//! the search continued below a sweep that stops short of the model's shortest N, and
//! the bench file's `final_state` list.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use seekbench::{
    feedforward::{FeedforwardRun, FscMethod, Options, SeekMethod},
    inverse::Arch,
    lti::Sections,
    preset::{self, BUILTIN},
    robust::{Candidate, DesignPoint, RobustSearch},
    seek::Loop,
    study::{Objective, Study},
};

/// The disk drive with `count` members, its sweep `sweep`, the actuator limit `limit`
/// (none for 0), and `space` for its design block (which replaces the preset's).
fn disk_drive(count: usize, sweep: &str, limit: f64, space: &str) -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let start = text
        .find("    // The robust design (--design")
        .expect("the disk drive declares a design");
    let text = text[..start]
        .replace("count: 1000,", &format!("count: {count},"))
        .replace("sweep: (from: 8.0, to: 1.0, step: 0.25),", sweep);
    let text = if limit > 0.0 {
        text
    } else {
        text.replace("actuator_limit: 64.0,", "")
    };
    let limit = if limit > 0.0 {
        format!("    actuator_limit: {limit:?},\n")
    } else {
        String::new()
    };
    preset::load_str(&format!("{text}{limit}{space}\n)\n")).unwrap()
}

const SPACE: &str = "
    design: (
        objective: P95,
        profiles: [BangBang, Shaped(profile: BangBang, shaper: EI, hz: [5000.0], zeta: 0.1)],
        final_state: [Fsc, FscShaped, FscRobust],
    ),";

/// Every member's settle time (samples; `None`: not settled within the horizon) and
/// the largest peak |u|, for the input `u` through its loop: `u_ff = u` held at its rest
/// input after its N steps, `r` the nominal model's response to it.
fn direct(s: &Study, count: usize, u: &[f64]) -> (Vec<Option<usize>>, f64) {
    let len = 3000;
    // Held after its N steps at the input that keeps the full-order model at D (the
    // disk drive's pivot mode gives it a DC gain, no rigid body).
    let hold = s.distance() / s.family().zpk(s.fs()).unwrap().dc_gain();
    let mut u_ff = u.to_vec();
    u_ff.resize(len, hold);
    let r = Sections::from_zpk(s.design().nominal()).filter(&u_ff);
    let (d, half) = (s.distance(), s.band_width());
    let comp = s.design().compensator().expect("a loop");
    let pop = s.population().expect("a population");
    let mut peak = 0.0_f64;
    let ta = (0..count)
        .map(|i| {
            let plant = pop.member(i, s.family(), s.fs()).plant.unwrap();
            let (mut u_out, mut y) = (vec![0.0; len], vec![0.0; len]);
            Loop::new(&plant, comp).simulate(&r, &u_ff, &mut u_out, &mut y);
            peak = u_out.iter().fold(peak, |m, v| m.max(v.abs()));
            // Settled at the sample after the last one outside the band (within 1e-9 of
            // its edge counts inside, as the band edge's tolerance does).
            assert!(
                (y[len - 1] - d).abs() < 1e-6 * d.abs(),
                "member {i}: {:e} from the target at the end",
                y[len - 1] - d
            );
            let outside = |v: &f64| (v - d).abs() > half * (1.0 + 1e-9);
            Some(y.iter().rposition(outside).map_or(0, |k| k + 1))
        })
        .collect();
    (ta, peak)
}

fn statistic(o: Objective, ta: &[Option<usize>]) -> Option<f64> {
    let v: Vec<f64> = ta
        .iter()
        .map(|t| t.map_or(f64::INFINITY, |k| k as f64))
        .collect();
    common::statistic(o, &v)
}

fn fsc_points(points: &[DesignPoint]) -> Vec<&DesignPoint> {
    points
        .iter()
        .filter(|p| matches!(p.candidate, Candidate::FinalState(_)))
        .collect()
}

#[test]
fn final_state_points_are_their_members_simulated_directly_and_the_tables_rows() {
    let count = 40;
    let s = disk_drive(
        count,
        "sweep: (from: 4.0, to: 1.0, step: 0.5),",
        64.0,
        SPACE,
    );
    let d = RobustSearch::new(&s).run(count);
    let search = d
        .final_state
        .as_ref()
        .expect("the space has final-state methods");
    assert_eq!(search.left_out, None);
    assert_eq!(search.shortest, Some(4));
    assert_eq!(search.steps, [4, 6, 8, 10, 12, 14, 16]);
    // CLI has none: a final-state input is PI's architecture.
    assert!(fsc_points(&d.arch[Arch::Cli].points).is_empty());
    let table = FeedforwardRun::new(
        &s,
        Options {
            intersample: 1,
            open_loop: false,
        },
    )
    .unwrap()
    .run()
    .unwrap();
    let points = fsc_points(&d.arch[Arch::Pi].points);
    let mut checked = 0;
    for row in &table.rows {
        let SeekMethod::Fsc(method) = row.method else {
            continue;
        };
        let p = points
            .iter()
            .find(|p| p.candidate == Candidate::FinalState(method) && p.steps == Some(row.steps))
            .unwrap_or_else(|| panic!("{} N = {} in the design", method.key(), row.steps));
        let (ta, peak) = direct(&s, count, &row.input);
        let what = format!("{} N = {}", method.key(), row.steps);
        assert_eq!(p.objective, statistic(Objective::P95, &ta), "{what}: p95");
        assert_eq!(
            p.tie_breaks[0],
            statistic(Objective::Mean, &ta),
            "{what}: mean"
        );
        assert_eq!(
            p.tie_breaks[1],
            statistic(Objective::Worst, &ta),
            "{what}: worst"
        );
        assert_eq!(p.settled, ta.iter().flatten().count(), "{what}: settled");
        assert!(
            (p.peak_u - peak).abs() <= 1e-9 * peak,
            "{what}: {} against {peak}",
            p.peak_u
        );
        assert_eq!(p.value, row.steps as f64 / 4.0, "{what}: N in td's units");
        // The table's worst member is the design's worst.
        assert_eq!(row.worst(), p.tie_breaks[1], "{what}: the table's worst");
        checked += 1;
    }
    // Every method at every N, but fsc-robust where it cannot design an input.
    assert_eq!(checked, points.len(), "every final-state point checked");
    assert!(checked > 2 * 7, "{checked} points checked");
    let skipped = table.skipped.len();
    assert_eq!(points.len() + skipped, 3 * 7, "{skipped} skipped");
}

#[test]
fn the_disk_drive_design_compares_final_state_against_the_profiles_and_decides_inside() {
    // The shipped preset's space (its own design block) on 100 members.
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let s = preset::load_str(&text.replace("count: 1000,", "count: 100,")).unwrap();
    assert_eq!(
        s.design_space().final_state,
        [FscMethod::Fsc, FscMethod::Shaped, FscMethod::Robust]
    );
    let d = RobustSearch::new(&s).run(100);
    let pi = &d.arch[Arch::Pi];
    let best = pi.best().expect("an optimum within the limit");
    assert!(best.within_limit && best.peak_u <= 64.0);
    // Both kinds are families of PI's table, each with its best point.
    let families: Vec<String> = pi
        .families
        .iter()
        .map(|&i| pi.points[i].candidate.family())
        .collect();
    for f in ["fsc", "fsc-shaped", "bang-bang", "bang-bang * EI"] {
        assert!(families.iter().any(|g| g == f), "{f} in {families:?}");
    }
    // The optimum is inside its search: a final-state optimum above the model's shortest N
    // and below the longest judged, a profile's above the shortest td searched.
    let search = d.final_state.as_ref().unwrap();
    if let Some(n) = best.steps {
        let (lo, hi) = (search.shortest.unwrap(), *search.steps.last().unwrap());
        assert!(n > lo && n < hi, "N = {n}");
    } else {
        let shortest = s
            .sweep_values()
            .iter()
            .chain(&d.extended)
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert!(best.value > shortest, "td {}", best.value);
    }
    // The table tells tied families apart: beside the p95 it prints the mean and the
    // worst member, the statistics that break the tie.
    let table = seekbench::report::text::design::table(
        &seekbench::report::design::DesignReport::new("disk-drive", &s, &d),
    );
    let row = table
        .lines()
        .find(|l| l.starts_with("optimum"))
        .expect("an optimum row");
    let fixed = |v: Option<f64>| format!("{:.2}", v.expect("settled"));
    for v in [best.objective, best.tie_breaks[0], best.tie_breaks[1]] {
        assert!(row.contains(&format!("  {}  ", fixed(v))), "{row}");
    }
    // No point within the limit beats it, whichever kind.
    for p in pi.points.iter().filter(|p| p.within_limit) {
        assert!(
            p.objective.unwrap_or(f64::INFINITY) >= best.objective.unwrap(),
            "{:?}",
            p.names()
        );
    }
}

#[test]
fn a_final_state_optimum_at_the_sweeps_shortest_n_is_searched_below_it() {
    // No limit, and a sweep that stops at N = 12: the search goes on by the sweep's step
    // (2 samples) to the model's shortest N (4), where it must stop.
    let count = 20;
    let space = "
    design: (
        objective: Worst,
        profiles: [BangBang],
        final_state: [Fsc],
    ),";
    let s = disk_drive(count, "sweep: (from: 5.0, to: 3.0, step: 0.5),", 0.0, space);
    let d = RobustSearch::new(&s).run(count);
    let search = d.final_state.as_ref().unwrap();
    assert!(!search.extended.is_empty(), "{search:?}");
    assert!(
        search.extended.iter().all(|&n| (4..12).contains(&n)),
        "{search:?}"
    );
    // The same N judged by a sweep that covers them all from the start give the same
    // points: the extension is the brute force's columns.
    let brute = disk_drive(count, "sweep: (from: 5.0, to: 1.0, step: 0.5),", 0.0, space);
    let all = RobustSearch::new(&brute).run(count);
    let theirs = fsc_points(&all.arch[Arch::Pi].points);
    for p in fsc_points(&d.arch[Arch::Pi].points) {
        let q = theirs.iter().find(|q| q.steps == p.steps).unwrap();
        assert_eq!(
            (p.objective, p.tie_breaks, p.settled),
            (q.objective, q.tie_breaks, q.settled)
        );
        assert!((p.peak_u - q.peak_u).abs() <= 1e-12 * q.peak_u);
    }
    // The extended search's best final-state point is the brute force's.
    let best = |points: Vec<&DesignPoint>| {
        points
            .into_iter()
            .min_by(|a, b| {
                a.objective
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&b.objective.unwrap_or(f64::INFINITY))
                    .then(a.steps.cmp(&b.steps).reverse())
            })
            .map(|p| (p.objective, p.steps))
    };
    assert_eq!(best(fsc_points(&d.arch[Arch::Pi].points)), best(theirs));
}

#[test]
fn the_bench_file_names_each_final_state_method_once() {
    let space = "
    design: (
        final_state: [Fsc, FscRobust, Fsc],
    ),";
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let start = text.find("    // The robust design (--design").unwrap();
    let err = preset::load_str(&format!("{}{space}\n)\n", &text[..start])).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("design.final_state[2]") && msg.contains("second time"),
        "{msg}"
    );
}

#[test]
fn a_watched_design_counts_each_member_once_per_pass() {
    // The shipped space on 30 drives: its sweep is extended past td 1, and it has
    // final-state methods; a watcher's total is the members times the passes, and the
    // run ends exactly there (an extension's pass is not counted twice).
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let s = preset::load_str(&text.replace("count: 1000,", "count: 30,")).unwrap();
    let search = RobustSearch::new(&s);
    assert_eq!(search.passes(), 2);
    let progress = seekbench::population::Progress::default();
    let d = search.run_with(30, &progress).expect("not cancelled");
    assert!(!d.extended.is_empty(), "the sweep was extended");
    assert_eq!(progress.done(), 30 * search.passes());
}
