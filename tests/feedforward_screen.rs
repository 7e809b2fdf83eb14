//! Screen 8 on a bench without a loop (`feedback: false`) and on one with a loop: it opens
//! on the seeks the bench runs, holds what the core computes in the mode on screen, `f`
//! switches feedforward alone / through the loop where there is a loop and says why not
//! where there is none, and the residual vibration's spectra are plotted.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, update};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use seekbench::{
    FeedforwardRun,
    feedforward::Options,
    tui::{
        app::{App, Screen},
        keymap::message_for,
    },
};

fn app(path: &str, id: &str) -> App {
    bench::app_of(id, std::fs::read_to_string(path).unwrap())
}

fn key(a: &mut App, c: char) {
    let m = message_for(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)).unwrap();
    if let Some(e) = update(a, m) {
        perform(a, e);
    }
}

/// Ticks, as the run loop sends them, until screen 8's seeks are done.
fn finish(a: &mut App) {
    bench::wait_until(a, "the final-state run", |a| {
        a.results
            .as_ref()
            .is_some_and(|r| r.final_state.done().is_some())
    });
}

/// What the core computes for the study on screen, in `open_loop` mode.
fn direct(a: &App, open_loop: bool) -> seekbench::FeedforwardResult {
    let study = &a.results.as_ref().unwrap().study;
    FeedforwardRun::new(study, Options::for_study(study, None, open_loop))
        .and_then(|r| r.run())
        .unwrap()
}

#[test]
fn a_bench_without_a_loop_opens_on_its_seeks_and_says_it_has_no_loop() {
    let mut a = app("tests/fixtures/feedforward-alone.ron", "feedforward-alone");
    assert_eq!(a.ui.screen, Screen::FinalState);
    assert!(a.status.as_deref().unwrap().contains("feedback: false"));
    finish(&mut a);
    let shown = a.results.as_ref().unwrap().final_state.done().unwrap();
    assert!(shown.options.open_loop);
    assert_eq!(shown.options.intersample, 10);
    // Asked through the loop, the core still runs this bench feedforward alone.
    assert_eq!(shown, &direct(&a, false));
    let screen = bench::screen_text(&a, 140, 45);
    assert!(
        screen.contains("final-state control: feedforward alone on 3 members"),
        "{screen}"
    );
    assert!(
        screen.contains("residual vibration [output units] over f [kHz]"),
        "{screen}"
    );
    key(&mut a, 'f');
    assert!(!a.ui.through_loop);
    assert!(
        a.status.as_deref().unwrap().contains("no loop"),
        "{:?}",
        a.status
    );
    assert!(a.results.as_ref().unwrap().final_state.done().is_some());
}

#[test]
fn f_runs_the_seeks_through_the_loop_and_back() {
    let mut a = app("presets/wafer-stage.ron", "wafer-stage");
    key(&mut a, '8');
    finish(&mut a);
    assert_eq!(
        a.results.as_ref().unwrap().final_state.done().unwrap(),
        &direct(&a, true)
    );
    key(&mut a, 'f');
    assert!(a.ui.through_loop);
    finish(&mut a);
    let shown = a.results.as_ref().unwrap().final_state.done().unwrap();
    assert!(!shown.options.open_loop);
    assert_eq!(shown, &direct(&a, false));
    let screen = bench::screen_text(&a, 140, 45);
    assert!(
        screen.contains("final-state control: through the loop on 3 members"),
        "{screen}"
    );
    key(&mut a, 'f');
    finish(&mut a);
    assert!(
        a.results
            .as_ref()
            .unwrap()
            .final_state
            .done()
            .unwrap()
            .options
            .open_loop
    );
}

/// A bench with `feedback: false` and no compensator: it opens on screen 8 with the same
/// seeks as the bench that names one (feedforward alone never uses C), every one of
/// screens 1–7 says it has no loop instead of drawing one, the keys that act on a loop's
/// seeks do nothing harmful there, and `e` on screen 8 writes its final-state table.
#[test]
fn a_bench_without_a_compensator_has_screen_8_and_says_screens_1_to_7_have_no_loop() {
    let mut a = app("tests/fixtures/no-compensator.ron", "no-compensator");
    assert_eq!(a.ui.screen, Screen::FinalState);
    let status = a.status.clone().unwrap();
    assert!(
        status.contains("no compensator") && status.contains("no loop"),
        "{status}"
    );
    assert!(a.results.as_ref().unwrap().looped.is_none());
    finish(&mut a);
    let shown = a
        .results
        .as_ref()
        .unwrap()
        .final_state
        .done()
        .unwrap()
        .clone();
    assert!(shown.options.open_loop);
    assert_eq!(shown, direct(&a, true));
    let mut with = app("tests/fixtures/feedforward-alone.ron", "feedforward-alone");
    finish(&mut with);
    assert_eq!(
        &shown,
        with.results.as_ref().unwrap().final_state.done().unwrap()
    );
    let screen = bench::screen_text(&a, 140, 45);
    assert!(
        screen.contains("final-state control: feedforward alone on 3 members"),
        "{screen}"
    );
    assert!(screen.contains("no loop (feedback: false)"), "{screen}");

    for s in ['1', '2', '3', '4', '5', '6', '7'] {
        key(&mut a, s);
        // What acts on a loop's seeks, sweep, cursor and pins.
        for k in [
            'k', 'j', 'a', '[', ']', '{', '}', ' ', '<', '>', '+', '-', 'z', 's', 'x',
        ] {
            key(&mut a, k);
        }
        key(&mut a, 'p');
        assert!(a.pinned.is_empty());
        for (w, h) in [(80, 24), (140, 45)] {
            let screen = bench::screen_text(&a, w, h);
            assert!(screen.contains("This bench has no loop"), "{s}: {screen}");
            assert!(!screen.contains("cannot simulate"), "{s}: {screen}");
        }
    }
    key(&mut a, '1');
    insta::assert_snapshot!("no_compensator_screen_1", bench::screen_text(&a, 110, 30));
    // Without a status, the hint line lists the keys that do something here.
    a.status = None;
    let screen = bench::screen_text(&a, 110, 30);
    let hints = screen.lines().last().unwrap();
    assert!(
        hints.contains("8 its seeks (no loop)") && !hints.contains("PI/CLI"),
        "{hints}"
    );

    let dir = tempfile::tempdir().unwrap();
    a.export_dir = dir.path().to_path_buf();
    key(&mut a, '8');
    // The keys above may have changed the band: the seeks run again.
    finish(&mut a);
    key(&mut a, 'e');
    let written: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(written.len(), 1, "{:?} {:?}", written, a.status);
    let csv = std::fs::read_to_string(&written[0]).unwrap();
    let rows = shown.rows.len();
    assert!(
        csv.starts_with("preset,open_loop,intersample,method") && csv.lines().count() > rows / 2,
        "{csv}"
    );
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.starts_with("no-compensator,true,10,")),
        "{csv}"
    );
}
