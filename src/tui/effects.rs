//! The two things the bench does to the disk: export (never overwriting, never leaving
//! half a file) and reload (keeping the last good bench when a file broke).

use std::{
    fmt::Write as _,
    fs::File,
    io::{self, BufWriter, Write},
    path::{Path, PathBuf},
};

use super::{
    app::{App, PresetEntry},
    update::Effect,
};
use crate::{
    batch::{PresetReport, Report, SCHEMA, csv},
    inverse::Arch,
    preset::{self, Origin},
};

/// How an export file is written to; tests inject writers that fail part-way.
pub type WriterFactory = fn(File) -> Box<dyn Write>;

/// The ordinary, buffered writer.
pub fn buffered(f: File) -> Box<dyn Write> {
    Box::new(BufWriter::new(f))
}

/// Carry out an effect with the ordinary writer.
pub fn perform(app: &mut App, effect: Effect) {
    perform_with(app, effect, buffered);
}

/// Carry out an effect, writing exports through `writer`.
pub fn perform_with(app: &mut App, effect: Effect, writer: WriterFactory) {
    match effect {
        Effect::Export => {
            app.status = Some(match export(app, writer) {
                Ok(paths) => format!(
                    "exported {}",
                    paths
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
                Err(e) => format!("export failed, nothing written: {e}"),
            });
        }
        Effect::Reload => reload(app),
    }
}

fn slug(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    while out.contains("--") {
        out = out.replace("--", "-");
    }
    out.trim_matches('-').to_string()
}

/// The seek CSV: every sample of both architectures.
pub fn seek_csv(app: &App) -> Option<String> {
    let r = app.results.as_ref()?;
    let (pi, cli) = (r.seek(Arch::Pi), r.seek(Arch::Cli));
    let ms = 1000.0 / r.study.fs;
    let mut s = String::from("k,t_ms,t_units,yd,r_pi,u_ff_pi,u_pi,y_pi,r_cli,u_cli,y_cli\n");
    for k in 0..pi.signals.len().min(cli.signals.len()) {
        let _ = writeln!(
            s,
            "{k},{},{},{},{},{},{},{},{},{},{}",
            k as f64 * ms,
            k as f64 / r.study.time_unit,
            pi.signals.yd[k],
            pi.signals.r[k],
            pi.signals.u_ff[k],
            pi.signals.u[k],
            pi.signals.y[k],
            cli.signals.r[k],
            cli.signals.u[k],
            cli.signals.y[k]
        );
    }
    Some(s)
}

/// The sweep CSV, in the `--batch --format csv` layout.
pub fn sweep_csv(app: &App) -> Option<String> {
    let r = app.results.as_ref()?;
    let id = &app.presets.get(app.preset)?.source.id;
    let rep = Report {
        schema: SCHEMA.to_string(),
        presets: vec![PresetReport::new(id, &r.study, &r.sweep)],
        undefined: Vec::new(),
    };
    Some(csv::render(&rep))
}

/// Write both files into the export directory under fresh names.
pub fn export(app: &App, writer: WriterFactory) -> io::Result<Vec<PathBuf>> {
    let (Some(seek), Some(sweep), Some(td)) = (seek_csv(app), sweep_csv(app), app.td()) else {
        return Err(io::Error::other("there is no simulation to export"));
    };
    let r = app
        .results
        .as_ref()
        .ok_or_else(|| io::Error::other("no results"))?;
    let id = slug(&app.presets[app.preset].source.id);
    let case = slug(&r.study.cases[app.case].name);
    let seek_path = crate::io::fresh_name(
        &app.export_dir,
        &format!("seekbench-{id}-{case}-td{td}-seek"),
        "csv",
    );
    write_file(&seek_path, &seek, writer)?;
    let sweep_path =
        crate::io::fresh_name(&app.export_dir, &format!("seekbench-{id}-sweep"), "csv");
    if let Err(e) = write_file(&sweep_path, &sweep, writer) {
        // Both or neither: take the first file back.
        let _ = std::fs::remove_file(&seek_path);
        return Err(e);
    }
    Ok(vec![seek_path, sweep_path])
}

fn write_file(path: &Path, text: &str, writer: WriterFactory) -> io::Result<()> {
    crate::io::write_new_via(path, writer, &mut |w| w.write_all(text.as_bytes()))
}

/// Re-read every preset that came from a file. A file that no longer loads keeps its last
/// good bench, and the error is shown.
pub fn reload(app: &mut App) {
    let mut errors = Vec::new();
    let mut changed = false;
    for entry in &mut app.presets {
        let Origin::File(path) = &entry.source.origin else {
            continue;
        };
        match preset::read_file(path) {
            Err(e) => errors.push(e.to_string()),
            Ok(src) => {
                if src.text == entry.source.text {
                    continue;
                }
                let fresh = PresetEntry::load(src);
                match &fresh.study {
                    Ok(_) => {
                        *entry = fresh;
                        changed = true;
                    }
                    Err(e) if entry.study.is_ok() => {
                        errors.push(format!("{e} (kept the last good bench)"));
                    }
                    Err(_) => *entry = fresh,
                }
            }
        }
    }
    if changed {
        let n = app.study().map_or(0, |s| s.cases.len());
        app.case = app.case.min(n.saturating_sub(1));
        app.recompute_all();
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
