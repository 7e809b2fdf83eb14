//! The bench judged between the samples: `I` toggles the judge, the metrics panel gives
//! each architecture's settle time on the continuous head, and the seek plot draws the
//! head between the samples (snapshot); a discrete bench says it has nothing to judge.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, update};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use seekbench::{
    inverse::Arch,
    preset,
    study::CaseBetween,
    tui::{app::App, keymap::message_for},
};

fn app(id: &str) -> App {
    let (_, text) = preset::BUILTIN.iter().find(|(i, _)| *i == id).unwrap();
    bench::app_of(id, (*text).to_string())
}

fn key(a: &mut App, c: char, m: KeyModifiers) {
    let msg = message_for(KeyEvent::new(KeyCode::Char(c), m)).unwrap();
    if let Some(e) = update(a, msg) {
        perform(a, e);
    }
}

fn text(a: &App, w: u16, h: u16) -> String {
    bench::screen_text(a, w, h)
}

#[test]
fn shift_i_judges_between_the_samples_and_back() {
    let mut a = app("wafer-stage");
    assert_eq!(a.study().unwrap().intersample(), 1);
    assert!(a.looped().unwrap().between.is_none());
    key(&mut a, 'I', KeyModifiers::SHIFT);
    let r = a.results.as_ref().unwrap();
    assert_eq!(r.study.intersample(), 10);
    assert!(
        a.status
            .as_deref()
            .unwrap()
            .contains("10 points per sample")
    );
    // The panel's figure is the core's, and the plotted head at the samples is the seek.
    let b = r
        .looped
        .as_ref()
        .unwrap()
        .analysis
        .between
        .as_ref()
        .unwrap();
    let CaseBetween::Judged(t) = &b.cases[a.selection.case] else {
        panic!("the nominal wafer stage is a continuous model");
    };
    let fine = &r.looped.as_ref().unwrap().between.as_ref().unwrap()[Arch::Pi];
    let y = &r.looped.as_ref().unwrap().seek(Arch::Pi).signals.y;
    assert_eq!(fine.len(), y.len() * 10);
    for (k, yk) in y.iter().enumerate() {
        assert!((fine[k * 10] - yk).abs() <= 1e-9 * r.study.distance().abs());
    }
    let screen = text(&a, 120, 40);
    let pi = t[Arch::Pi][a.selection.sweep_index].unwrap();
    assert!(screen.contains("between samples (10/smp)"), "{screen}");
    assert!(screen.contains(&format!("{pi:.1} smp")), "{screen}");
    insta::assert_snapshot!("between_120x40", screen);
    // The method changes; the judge stays.
    key(&mut a, 'i', KeyModifiers::NONE);
    assert_eq!(a.study().unwrap().intersample(), 10);
    key(&mut a, 'I', KeyModifiers::SHIFT);
    assert_eq!(a.study().unwrap().intersample(), 1);
    assert_eq!(a.status.as_deref(), Some("judged at the samples"));
    assert!(!text(&a, 120, 40).contains("between samples"));
}

#[test]
fn a_discrete_bench_says_it_has_nothing_to_judge_between_the_samples() {
    let mut a = app("disk-drive");
    key(&mut a, 'I', KeyModifiers::SHIFT);
    assert!(
        a.status
            .as_deref()
            .unwrap()
            .contains("no case here has a continuous model"),
        "{:?}",
        a.status
    );
    assert!(text(&a, 120, 40).contains("at the samples only"));
}

#[test]
fn the_population_screen_gives_its_members_between_the_samples() {
    // The NSS preset's 54 loops, judged between the samples (`I`) on screen 5: the
    // summary's worst on the grid is the core's.
    let mut a = bench::app_on_move("nss-hdd@10");
    key(&mut a, 'I', KeyModifiers::SHIFT);
    key(&mut a, '5', KeyModifiers::NONE);
    bench::wait_until(&mut a, "the population", |a| {
        a.results
            .as_ref()
            .is_some_and(|r| r.population.done().is_some())
    });
    let pop = &a
        .results
        .as_ref()
        .unwrap()
        .population
        .done()
        .unwrap()
        .result;
    let b = pop.between.as_ref().expect("judged between the samples");
    assert_eq!(b.per_sample, Some(10));
    assert_eq!(b.min_stats.pi.count, 54);
    let worst = b.min_stats.pi.worst.unwrap();
    let screen = text(&a, 140, 45);
    assert!(
        screen.contains("between the samples (10/smp, 54 members)")
            && screen.contains(&format!("PI {worst:.1}")),
        "{screen}"
    );
}

#[test]
fn seeks_that_learn_on_screen_7_are_judged_on_the_true_head_between_the_samples() {
    // The wafer stage with its 700 Hz mode learned, `intersample: 10` in its file: screen
    // 7 on the case with the mode at 630 Hz plots and reads out the grid's settle times.
    let text_of = std::fs::read_to_string("tests/fixtures/adapt-between.ron").unwrap();
    let mut a = bench::app_of("adapt-between", text_of);
    a.selection.case = 1;
    key(&mut a, '7', KeyModifiers::NONE);
    bench::wait_until(&mut a, "the seeks that learn", |a| {
        a.results
            .as_ref()
            .and_then(|r| r.adapt.as_ref())
            .is_some_and(|(c, _, _)| *c == 1)
    });
    let r = a.results.as_ref().unwrap();
    let (_, _, result) = r.adapt.as_ref().unwrap();
    let result = result.as_ref().unwrap();
    assert_eq!(
        result.between,
        Some(seekbench::adapt::AdaptBetween::Judged(10))
    );
    let screen = text(&a, 140, 45);
    assert!(screen.contains("ta between the samples"), "{screen}");
    // The readout of the seek under the cursor: the grid's figure, the samples' beside.
    let shown = |s: &seekbench::adapt::SeekOutcome| {
        let t = s.ta_between.map(|t| (t * 100.0).round() / 100.0);
        screen.contains(&format!(
            "PI  model    ta {} [{}]",
            t.map_or("n/s".into(), |t| t.to_string()),
            s.ta.samples().map_or("n/s".into(), |k| k.to_string())
        ))
    };
    assert!(result.runs[0].seeks.iter().any(shown), "{screen}");
    assert!(screen.contains("10 points per sample"), "{screen}");
}

#[test]
fn the_design_screen_judged_between_the_samples_is_the_cores_and_says_so() {
    let mut a = bench::app_on_move("nss-hdd@10");
    key(&mut a, 'I', KeyModifiers::SHIFT);
    key(&mut a, '6', KeyModifiers::NONE);
    bench::wait_until(&mut a, "the design", |a| {
        a.results
            .as_ref()
            .is_some_and(|r| r.design.done().is_some())
    });
    let r = a.results.as_ref().unwrap();
    let d = r.design.done().unwrap();
    let between = d.between.as_ref().expect("judged between the samples");
    assert_eq!((between.per_sample, between.judged), (10, 54));
    let core = seekbench::RobustSearch::new(&r.study).run(54);
    assert_eq!(d, &core);
    let screen = text(&a, 140, 45);
    assert!(
        screen.contains("p95 ta between the samples (10/smp) over 54"),
        "{screen}"
    );
}
