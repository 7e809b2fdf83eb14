//! One frame of the bench at 200×60: re-simulate both seeks (what a td change costs) and
//! render the screen into a `TestBackend` (every screen, and the settle zoom's two
//! views; the frequency screen evaluates its cursor's responses each frame); and the
//! same after a band change, which
//! re-sweeps the whole preset first (29 td × 2 architectures × 3 plants).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::{Terminal, backend::TestBackend};
use seekbench::{
    preset,
    tui::{
        app::{App, PresetEntry, Screen, Zoom},
        view,
    },
};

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
