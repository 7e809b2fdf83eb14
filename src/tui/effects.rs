//! The two things the bench does to the disk: export (never overwriting, never leaving
//! half a set) and reload (keeping the last good bench when a file broke).
//!
//! Export writes, for the current case and sweep value, one seek file per architecture
//! through the same writer as `--trace` (so each equals `seekbench --batch PRESET --trace
//! CASE --arch A --td V` byte for byte) and the sweep in the `--batch --format csv`
//! layout; on the frequency screen also the case's frequency responses (`--batch --freq
//! CASE`'s file), on the design screen the robust design's table (`--batch --design
//! --format csv`'s).

use std::{
    fs::File,
    io::{self, BufWriter, Write},
    path::{Path, PathBuf},
};

use super::{
    app::{App, PresetEntry, Screen},
    jobs::Jobs,
    update::Effect,
};
use crate::{
    inverse::Arch,
    preset::{self, Origin},
    report::{self, PresetReport, Report, seek::SeekHeader},
};

/// How an export file is written to; tests inject writers that fail part-way.
pub type WriterFactory = fn(File) -> Box<dyn Write>;

/// The ordinary, buffered writer.
pub fn buffered(f: File) -> Box<dyn Write> {
    Box::new(BufWriter::new(f))
}

/// Carry out an effect with the ordinary writer, starting background work in `jobs`.
pub fn perform(app: &mut App, jobs: &mut Jobs, effect: Effect) {
    perform_with(app, jobs, effect, buffered);
}

/// Carry out an effect, writing exports through `writer`.
pub fn perform_with(app: &mut App, jobs: &mut Jobs, effect: Effect, writer: WriterFactory) {
    match effect {
        Effect::Export => {
            app.status = Some(match export(app, writer) {
                Ok(paths) => format!(
                    "exported {}",
                    paths
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Err(e) => format!("export failed, nothing written: {e}"),
            });
        }
        Effect::Reload => {
            reload(app);
            screen_work(app, jobs);
        }
        Effect::Open(path) => {
            open(app, &path);
            screen_work(app, jobs);
        }
        Effect::ScreenWork => screen_work(app, jobs),
    }
    // Whatever the app no longer shows stops.
    jobs.retain(&app.running());
}

/// What the screen on view needs: computed at once, or started in `jobs`.
fn screen_work(app: &mut App, jobs: &mut Jobs) {
    if let Some(start) = app.ensure_screen_work() {
        let (kind, view) = jobs.start(start);
        app.job_started(kind, view);
    }
}

/// Read the preset file at `path` and show it: added to the list (or, when that file is
/// already listed, re-read in its place). A file that does not load is listed with its
/// error, which the status line repeats; the bench it replaces nothing.
pub fn open(app: &mut App, path: &Path) {
    let src = match preset::read_file(path) {
        Ok(s) => s,
        Err(e) => {
            app.status = Some(format!("open: {e}"));
            return;
        }
    };
    // A bench with several moves opens as one entry per move; the first is shown.
    let mut first = None;
    let mut error = None;
    for one in src.expand() {
        let entry = PresetEntry::load(one);
        error = error.or_else(|| entry.study.as_ref().err().map(ToString::to_string));
        let same = |e: &PresetEntry| match (&e.source.origin, &entry.source.origin) {
            (Origin::File(a), Origin::File(b)) => {
                same_file(a, b) && e.source.select_move == entry.source.select_move
            }
            _ => false,
        };
        let i = if let Some(i) = app.presets.iter().position(same) {
            app.presets[i] = entry;
            i
        } else {
            app.presets.push(entry);
            app.presets.len() - 1
        };
        first.get_or_insert(i);
    }
    app.select_preset(first.unwrap_or(0));
    app.cursor.k = 0;
    app.status = Some(match error {
        Some(e) => format!("open: {e}"),
        None => format!("opened {}", path.display()),
    });
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// The files an export writes: `(file stem, contents)`, seeks first, then the sweep.
pub fn export_files(app: &App) -> Option<Vec<(String, Vec<u8>)>> {
    let r = app.results.as_ref()?;
    let entry = app.presets.get(app.selection.preset)?;
    let id = &entry.source.id;
    let value = app.sweep_value()?;
    let mut files = Vec::new();
    if let Some(l) = r.looped.as_ref() {
        for arch in Arch::ALL {
            let seek = l.seek(arch);
            let header = SeekHeader::new(id, &r.study, app.selection.case, value, seek);
            let mut bytes = Vec::new();
            report::seek::write_csv(&mut bytes, &header, seek).ok()?;
            files.push((report::seek::file_stem(&header), bytes));
        }
        let rep = Report::new(vec![PresetReport::new(id, &r.study, &l.analysis)]);
        files.push((
            format!("seekbench-{}-sweep", report::seek::slug(id)),
            report::csv::sweeps_string(&rep, false).into_bytes(),
        ));
    }
    match app.ui.screen {
        Screen::Frequency if r.looped.is_some() => {
            let case = &r.study.cases().get(app.selection.case)?.name;
            let hz = r.study.frequency_grid(report::freq::POINTS);
            let fr = r.study.frequency_responses(app.selection.case, &hz);
            let doc = report::freq::FreqReport::new(id, &r.study, case, &fr);
            files.push((
                format!(
                    "seekbench-{}-{}-freq",
                    report::seek::slug(id),
                    report::seek::slug(case)
                ),
                doc.csv_bytes(),
            ));
        }
        Screen::Design => {
            if let Some(d) = r.design.done() {
                let design = report::design::DesignReport::new(id, &r.study, d);
                files.push((
                    format!("seekbench-{}-design", report::seek::slug(id)),
                    report::csv::design_string(&[design]).into_bytes(),
                ));
            }
        }
        Screen::FinalState => {
            if let Some(done) = r.final_state.done() {
                let table = report::feedforward::FeedforwardReport::new(id, &r.study, done);
                files.push((
                    format!("seekbench-{}-final-state", report::seek::slug(id)),
                    report::csv::feedforward_string(&[table]).into_bytes(),
                ));
            }
        }
        _ => {}
    }
    (!files.is_empty()).then_some(files)
}

/// Write every export file into the export directory under fresh names: all or none.
pub fn export(app: &App, writer: WriterFactory) -> io::Result<Vec<PathBuf>> {
    let files =
        export_files(app).ok_or_else(|| io::Error::other("there is no simulation to export"))?;
    let mut written: Vec<PathBuf> = Vec::new();
    for (stem, bytes) in files {
        let path = crate::io::fresh_name(&app.export_dir, &stem, "csv");
        if let Err(e) = write_file(&path, &bytes, writer) {
            for p in &written {
                let _ = std::fs::remove_file(p);
            }
            return Err(e);
        }
        written.push(path);
    }
    Ok(written)
}

fn write_file(path: &Path, bytes: &[u8], writer: WriterFactory) -> io::Result<()> {
    crate::io::write_new_via(path, writer, &mut |w| w.write_all(bytes))
}

/// Re-read every preset that came from a file, and show the reloaded bench whole (its
/// band, cases and method as the file now says). A file that no longer loads keeps its
/// last good bench, and the error is shown.
pub fn reload(app: &mut App) {
    let mut errors = Vec::new();
    let mut changed = false;
    for (i, entry) in app.presets.iter_mut().enumerate() {
        let Origin::File(path) = &entry.source.origin else {
            continue;
        };
        match preset::read_file(path) {
            Err(e) => errors.push(e.to_string()),
            Ok(mut src) => {
                // The same move of a bench with several.
                src.id.clone_from(&entry.source.id);
                src.select_move = entry.source.select_move;
                if src.text == entry.source.text {
                    continue;
                }
                let fresh = PresetEntry::load(src);
                if let (Err(e), Ok(_)) = (&fresh.study, &entry.study) {
                    errors.push(format!("{e} (kept the last good bench)"));
                } else {
                    *entry = fresh;
                    changed |= i == app.selection.preset;
                }
            }
        }
    }
    if changed {
        app.results = None;
        if let Some(s) = app.preset_study().cloned() {
            app.install(s);
        }
    }
    app.status = Some(if errors.is_empty() {
        if changed {
            "reloaded".to_string()
        } else {
            "reloaded: nothing changed".to_string()
        }
    } else {
        format!("reload: {}", errors.join("; "))
    });
}
