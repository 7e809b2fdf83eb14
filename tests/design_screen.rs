//! Screen 6, the robust design: key 6 shows it, it holds what the core computes, a large
//! design runs in the background with the bench live, and what it draws (snapshot).
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{JOBS, perform, update};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use seekbench::{
    inverse::Arch,
    tui::{
        app::{App, Screen},
        keymap::message_for,
    },
};

/// The bench on the disk drive with `count` population members.
fn app(count: usize) -> App {
    bench::disk_drive_with(count)
}

fn key(a: &mut App, c: char) {
    let m = message_for(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)).unwrap();
    if let Some(e) = update(a, m) {
        perform(a, e);
    }
}

fn text(a: &App, w: u16, h: u16) -> String {
    bench::screen_text(a, w, h)
}

#[test]
fn key_6_shows_the_design_the_core_computes() {
    let mut a = app(40);
    key(&mut a, '6');
    assert_eq!(a.ui.screen, Screen::Design);
    let r = a.results.as_ref().unwrap();
    let shown = r.design.done().expect("a small design runs at once");
    let direct = seekbench::robust::RobustSearch::new(&r.study).run(40);
    assert_eq!(shown, &direct);
    let screen = text(&a, 150, 36);
    for arch in Arch::ALL {
        let best = direct.arch[arch].best().unwrap();
        let name = best.candidate.name().replace('ζ', "z");
        let row = format!("{:<4}optimum", arch.name());
        assert!(
            screen
                .lines()
                .any(|l| l.contains(&row) && l.contains(&name)),
            "{screen}"
        );
    }
    insta::assert_snapshot!("design_screen_40_members", screen);
}

#[test]
fn a_large_design_runs_in_the_background_and_a_new_band_cancels_it() {
    let mut a = app(1000);
    key(&mut a, '6');
    assert!(
        a.is_busy() && JOBS.with(|j| j.borrow().design().is_some()),
        "1000 members run on a thread"
    );
    assert!(text(&a, 100, 30).contains("Designing over 1000 members"));
    // A new band drops the running design and starts one for the new band.
    key(&mut a, '}');
    let band = a.results.as_ref().unwrap().study.band();
    bench::wait_until(&mut a, "the design", |a| {
        a.results
            .as_ref()
            .is_some_and(|r| r.design.done().is_some())
    });
    let r = a.results.as_ref().unwrap();
    let d = r.design.done().unwrap();
    assert_eq!(d.members, 1000);
    assert_eq!(r.study.band(), band);
    assert_eq!(d, &seekbench::robust::RobustSearch::new(&r.study).run(1000));
}

#[test]
fn key_7_shows_seeks_that_learn_on_the_selected_case() {
    let mut a = app(1000);
    a.selection.case = 1; // low-frequency error
    let sel = a.selection;
    a.results.as_mut().unwrap().reseek(&sel).unwrap();
    key(&mut a, '7');
    assert_eq!(a.ui.screen, Screen::Adapt);
    let r = a.results.as_ref().unwrap();
    let (case, index, shown) = r.adapt.as_ref().unwrap();
    assert_eq!((*case, *index), (1, a.selection.sweep_index));
    let shown = shown.as_ref().unwrap();
    let study = &r.study;
    let direct = seekbench::adapt::run(
        study,
        &study.cases()[1].plant,
        None,
        &seekbench::adapt::AdaptOptions {
            seeks: seekbench::tui::app::ADAPT_SEEKS,
            noise: seekbench::tui::app::ADAPT_NOISE * study.distance().abs(),
            seed: 1,
            learners: vec![
                seekbench::adapt::Learner::Model,
                seekbench::adapt::Learner::ModelTd,
                seekbench::adapt::Learner::Ilc,
            ],
            value: study.sweep_values()[*index],
            keep_signals: true,
        },
    )
    .unwrap();
    assert_eq!(shown, &direct);
    let shown = shown.clone();
    // Left steps back through the seeks, End goes to the last.
    let last = seekbench::tui::app::ADAPT_SEEKS - 1;
    assert_eq!(a.adapt_seek, last);
    for _ in 0..3 {
        let m = message_for(KeyEvent::new(KeyCode::Left, KeyModifiers::NONE)).unwrap();
        update(&mut a, m);
    }
    assert_eq!(a.adapt_seek, last - 3);
    let screen = text(&a, 150, 40);
    assert!(
        screen.contains(&format!("seek {}/{}", last - 2, last + 1)),
        "{screen}"
    );
    // The learner that chooses its td shows, seek by seek, the td it ran at.
    for run in shown
        .runs
        .iter()
        .filter(|r| r.learner == seekbench::adapt::Learner::ModelTd)
    {
        let s = &run.seeks[last - 3];
        let td = s.value.expect("model-td records its td");
        let row = format!(
            "{:<4}model-td ta {:>4}  oracle {:>4}",
            run.arch.name(),
            s.ta.samples().unwrap(),
            s.oracle.samples().unwrap()
        );
        let line = screen
            .lines()
            .find(|l| l.contains(&row))
            .unwrap_or_else(|| panic!("no row {row:?} in\n{screen}"));
        assert!(line.contains(&format!("at td {td}")), "{line}");
    }
    insta::assert_snapshot!("adapt_screen_low_frequency_error", screen);
}

#[test]
fn a_population_member_opened_as_a_case_shows_its_truth_on_the_adapt_screen() {
    let mut a = app(40);
    key(&mut a, 'w');
    let case = a.selection.case;
    key(&mut a, '7');
    let r = a.results.as_ref().unwrap();
    let (c, _, shown) = r.adapt.as_ref().unwrap();
    assert_eq!(*c, case);
    let truth = shown
        .as_ref()
        .unwrap()
        .truth
        .clone()
        .expect("a member's truth is known");
    let name = &r.study.cases()[case].name;
    let index: usize = name
        .trim_start_matches("population member #")
        .parse()
        .unwrap();
    let drawn = r.study.population_member(index).unwrap().params;
    assert_eq!(truth, vec![drawn[0].1]);
    assert!(text(&a, 150, 40).contains("truth mode 0 Hz"));
}

/// The bench on the NSS benchmark's 10-track move.
fn nss() -> App {
    bench::app_on_move("nss-hdd@10")
}

#[test]
fn key_8_shows_final_state_control_as_the_batch_computes_it() {
    let mut a = nss();
    key(&mut a, '8');
    assert_eq!(a.ui.screen, Screen::FinalState);
    assert!(
        a.is_busy() && text(&a, 100, 30).contains("Designing fsc, fsc-shaped and fsc-robust"),
        "it runs on a thread, the bench live"
    );
    bench::wait_until(&mut a, "the final-state run", |a| {
        a.results
            .as_ref()
            .is_some_and(|r| r.final_state.done().is_some())
    });
    let r = a.results.as_ref().unwrap();
    let shown = r.final_state.done().unwrap();
    let direct = seekbench::FeedforwardRun::new(
        &r.study,
        seekbench::feedforward::Options {
            intersample: 10,
            open_loop: true,
        },
    )
    .and_then(|run| run.run())
    .unwrap();
    assert_eq!(shown, &direct);
    // The best rows the batch prints, on screen.
    let screen = text(&a, 200, 60);
    let best = direct
        .best(
            seekbench::SeekMethod::Fsc(seekbench::FscMethod::Robust),
            r.study.design_space().actuator_limit,
        )
        .unwrap();
    assert!(
        screen
            .lines()
            .any(|l| l.contains("fsc-robust")
                && l.contains(&format!("{:.1}", best.worst().unwrap()))),
        "{screen}"
    );
    insta::assert_snapshot!("final_state_200x60", screen);
    insta::assert_snapshot!("final_state_80x24", text(&a, 80, 24));
}

/// On the design screen `e` adds the design's table, the very file `--batch --design
/// --format csv` prints for the same bench.
#[test]
fn a_slew_limit_shows_on_the_design_screen_with_each_point_s_peak_du() {
    let ron = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replace("count: 1000,", "count: 40,")
        .replace(
            "    actuator_limit: 64.0,\n",
            "    actuator_limit: 64.0,\n    slew_limit: 40.0,\n",
        );
    let mut a = bench::app_of("disk-drive", ron);
    key(&mut a, '6');
    let r = a.results.as_ref().unwrap();
    let shown = r.design.done().expect("a small design runs at once");
    assert_eq!(shown.slew_limit, Some(40.0));
    assert_eq!(
        shown,
        &seekbench::robust::RobustSearch::new(&r.study).run(40)
    );
    for arch in Arch::ALL {
        let best = shown.arch[arch].best().unwrap();
        assert!(best.within_limit && best.peak_du.is_some_and(|d| d <= 40.0));
    }
    let screen = text(&a, 150, 36);
    // The screen text in ASCII: Δ as d.
    assert!(screen.contains("|du| at most 40"), "{screen}");
    let best = shown.arch[Arch::Pi].best().unwrap();
    let row = screen
        .lines()
        .find(|l| l.contains("PI  optimum"))
        .expect("the PI optimum's row");
    assert!(
        row.contains(&format!("{:.2}", best.peak_du.unwrap())),
        "{row}"
    );
    insta::assert_snapshot!("design_screen_slew_limit", screen);
}

#[test]
fn export_on_the_design_screen_is_batch_design() {
    let dir = tempfile::tempdir().unwrap();
    let ron = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replace("count: 1000,", "count: 40,");
    let file = dir.path().join("disk-drive.ron");
    std::fs::write(&file, &ron).unwrap();
    let mut a = app(40);
    a.export_dir = dir.path().to_path_buf();
    key(&mut a, '6');
    assert!(a.results.as_ref().unwrap().design.done().is_some());
    key(&mut a, 'e');
    let exported = std::fs::read_to_string(dir.path().join("seekbench-disk-drive-design.csv"))
        .unwrap_or_else(|e| panic!("{e}: {:?}", a.status));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args([
            "--batch",
            file.to_str().unwrap(),
            "--design",
            "--format",
            "csv",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(exported, String::from_utf8_lossy(&out.stdout));
    assert!(exported.lines().count() > 10, "{exported}");
}

/// A band in output units (±0.1 track) puts the overshoot in them too, as the benchmark
/// states its limit (< 0.5 track); a band in % of the move keeps it in %.
#[test]
fn the_nss_overshoot_is_in_tracks() {
    let a = nss();
    let r = a.results.as_ref().unwrap();
    let m = r.looped.as_ref().unwrap().seek(Arch::Pi).metrics;
    let tracks = m.overshoot_pct / 100.0 * r.study.distance();
    // Under the benchmark's half track; between 0.01 and 0.1, four significant digits
    // are five decimals.
    assert!(tracks > 0.01 && tracks < 0.1, "{tracks}");
    let screen = text(&a, 140, 45);
    assert!(screen.contains("overshoot [y] | peak |u|"), "{screen}");
    let shown = format!(" PI   {tracks:.5} |");
    assert!(screen.contains(&shown), "{shown}\n{screen}");
    let disk = app(40);
    assert!(text(&disk, 140, 45).contains(" PI    4.94 % |"));
}
