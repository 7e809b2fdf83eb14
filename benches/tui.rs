//! One frame of the bench at 200×60: re-simulate both seeks (what a td change costs) and
//! render the screen into a `TestBackend` (every screen, and the settle zoom's two
//! views; the frequency screen evaluates its cursor's responses each frame); and the
//! same after a band change, which
//! re-sweeps the whole preset first (29 td × 2 architectures × 3 plants); the frequency
//! screen's loop and Nyquist plots; the knobs panel drawn, and a knob turned (the
//! bench's text re-read and validated, both seeks re-simulated) with its frame; the
//! population's scatter against the drawn mode frequency, a member under the cursor.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::{Terminal, backend::TestBackend};
use seekbench::{
    preset,
    tui::{
        app::{App, FreqPlot, PresetEntry, Screen, Zoom},
        effects,
        jobs::Jobs,
        keymap::Message,
        update::update,
        view,
    },
};

/// A message as the run loop handles it, the work it asks for done at once.
fn press(app: &mut App, jobs: &mut Jobs, m: Message) {
    if let Some(e) = update(app, m) {
        effects::perform(app, jobs, e);
    }
}

fn frames(c: &mut Criterion) {
    let presets = preset::builtin()
        .into_iter()
        .map(PresetEntry::load)
        .collect();
    let mut app = App::new(presets, false, true);
    let mut term = Terminal::new(TestBackend::new(200, 60)).unwrap();
    let sel = app.selection;
    for s in Screen::ALL {
        app.ui.screen = s;
        c.bench_function(&format!("frame/resimulate+render/{s:?}"), |b| {
            b.iter(|| {
                app.results.as_mut().unwrap().reseek(&sel).unwrap();
                term.draw(|f| view::render(&app, f)).unwrap();
                black_box(term.backend().buffer().area);
            });
        });
    }
    app.ui.screen = Screen::Seek;
    for zoom in [Zoom::Linear, Zoom::Log] {
        app.ui.zoom = zoom;
        c.bench_function(&format!("frame/resimulate+render/Zoom{zoom:?}"), |b| {
            b.iter(|| {
                app.results.as_mut().unwrap().reseek(&sel).unwrap();
                term.draw(|f| view::render(&app, f)).unwrap();
                black_box(term.backend().buffer().area);
            });
        });
    }
    app.ui.zoom = Zoom::Off;
    app.ui.screen = Screen::Frequency;
    for plot in [FreqPlot::Loop, FreqPlot::Nyquist] {
        app.ui.freq_plot = plot;
        c.bench_function(&format!("frame/resimulate+render/Frequency{plot:?}"), |b| {
            b.iter(|| {
                app.results.as_mut().unwrap().reseek(&sel).unwrap();
                term.draw(|f| view::render(&app, f)).unwrap();
                black_box(term.backend().buffer().area);
            });
        });
    }
    app.ui.freq_plot = FreqPlot::Tracking;
    let mut jobs = Jobs::default();
    // The knobs panel over the seek screen, the loop gain selected (its first knob).
    press(&mut app, &mut jobs, Message::Show(Screen::Seek));
    press(&mut app, &mut jobs, Message::Knobs);
    c.bench_function("frame/render/Knobs", |b| {
        b.iter(|| {
            term.draw(|f| view::render(&app, f)).unwrap();
            black_box(term.backend().buffer().area);
        });
    });
    // Up 1 % and back, each turn re-read, validated and re-simulated, then drawn.
    c.bench_function("frame/knob-turn+render/two-turns", |b| {
        b.iter(|| {
            for m in [Message::StepForward, Message::StepBack] {
                press(&mut app, &mut jobs, m);
                term.draw(|f| view::render(&app, f)).unwrap();
            }
            black_box(term.backend().buffer().area);
        });
    });
    press(&mut app, &mut jobs, Message::Knobs);
    // The population's scatter (its 1000 members run once, here), a member picked.
    press(&mut app, &mut jobs, Message::Show(Screen::Population));
    press(&mut app, &mut jobs, Message::CycleFreqPlot);
    press(&mut app, &mut jobs, Message::End);
    assert!(
        app.member.is_some(),
        "the population ran and a member is picked"
    );
    c.bench_function("frame/render/PopulationScatter", |b| {
        b.iter(|| {
            term.draw(|f| view::render(&app, f)).unwrap();
            black_box(term.backend().buffer().area);
        });
    });
    app.ui.screen = Screen::Seek;
    c.bench_function("frame/resweep+render/Seek", |b| {
        b.iter(|| {
            let r = app.results.take().unwrap();
            let band = r.study.band();
            app.results = Some(r.with_band(band, &sel).unwrap());
            term.draw(|f| view::render(&app, f)).unwrap();
            black_box(term.backend().buffer().area);
        });
    });
}

criterion_group!(benches, frames);
criterion_main!(benches);
