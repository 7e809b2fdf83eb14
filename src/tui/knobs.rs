//! The knobs panel (`t`): every number of the selected preset's file, turned with the
//! arrows, each turn re-validated and re-simulated at once, the tuned bench written to a
//! new file with `W`. The numbers, their names, the steps and the writing are the core's
//! ([`crate::preset::knobs`]); this keeps which one is selected and what the file said.

use std::path::PathBuf;

use super::app::App;
use crate::{
    inverse::Method,
    preset::{
        Origin,
        knobs::{self, Knob, Turn},
    },
    study::Study,
};

/// The panel's state.
#[derive(Debug, Clone, PartialEq)]
pub struct KnobPanel {
    /// The preset it tunes (its index in the list).
    pub preset: usize,
    /// The knobs as the file had them when the panel opened.
    pub original: Vec<Knob>,
    /// The tuned text.
    pub text: String,
    /// Its knobs.
    pub knobs: Vec<Knob>,
    /// The one the arrows turn.
    pub selected: usize,
}

impl KnobPanel {
    /// The file's value of knob `i`, where the tuning changed it.
    pub fn changed(&self, i: usize) -> Option<f64> {
        let (k, o) = (self.knobs.get(i)?, self.original.get(i)?);
        (k.value != o.value).then_some(o.value)
    }

    /// How many knobs differ from the file's.
    pub fn changes(&self) -> usize {
        (0..self.knobs.len())
            .filter(|&i| self.changed(i).is_some())
            .count()
    }
}

/// `t`: open the panel on the selected preset (kept as tuned when it reopens on the
/// same one), or close it.
pub fn toggle(app: &mut App) {
    use super::app::Overlay;
    if app.ui.overlay == Overlay::Knobs {
        app.ui.overlay = Overlay::None;
        return;
    }
    let i = app.selection.preset;
    let Some(entry) = app.presets.get(i) else {
        return;
    };
    if entry.study.is_err() {
        app.status = Some("this preset does not load; fix its file (R reloads it)".into());
        return;
    }
    if app.knobs.as_ref().is_none_or(|p| p.preset != i) {
        let list = knobs::knobs(&entry.source.text);
        app.knobs = Some(KnobPanel {
            preset: i,
            original: list.clone(),
            text: entry.source.text.clone(),
            knobs: list,
            selected: 0,
        });
    }
    app.ui.overlay = Overlay::Knobs;
}

/// Up/Down in the panel.
pub fn select(app: &mut App, by: isize) {
    if let Some(p) = app.knobs.as_mut() {
        let last = p.knobs.len().saturating_sub(1);
        p.selected = p.selected.saturating_add_signed(by).min(last);
    }
}

/// Turn the selected knob: the tuned text is loaded as the file would be; valid, it
/// replaces the preset's bench and the screens re-simulate at the band, inversion and
/// judge on screen; invalid, the value is not taken and the message is the file's.
pub fn turn(app: &mut App, turn: Turn) {
    let Some(panel) = app.knobs.as_ref() else {
        return;
    };
    let Some(k) = panel.knobs.get(panel.selected) else {
        return;
    };
    let value = k.turned(turn);
    set(app, value);
}

/// Open the value prompt for the selected knob, its current literal typed in.
pub fn type_value(app: &mut App) {
    let Some(k) = app.knobs.as_ref().and_then(|p| p.knobs.get(p.selected)) else {
        return;
    };
    app.prompt = Some(crate::tui::modes::Prompt {
        text: k.literal(k.value),
        purpose: crate::tui::modes::PromptFor::KnobValue,
    });
}

/// A typed value for the selected knob: a number (an integer for an integer field),
/// then taken as a turn is.
pub fn set_typed(app: &mut App, typed: &str) {
    let Some(k) = app.knobs.as_ref().and_then(|p| p.knobs.get(p.selected)) else {
        return;
    };
    let name = k.name.clone();
    match typed.trim().parse::<f64>() {
        Ok(v) if !v.is_finite() => {
            app.status = Some(format!(
                "{name}: {typed} is not a finite number (not taken)"
            ));
        }
        Ok(v) if k.integer && v.fract() != 0.0 => {
            app.status = Some(format!(
                "{name}: an integer field; {typed} is not one (not taken)"
            ));
        }
        Ok(v) => set(app, v),
        Err(_) => app.status = Some(format!("{name}: {typed:?} is not a number (not taken)")),
    }
}

/// Set the selected knob to `value`: the tuned text is loaded as the file would be.
fn set(app: &mut App, value: f64) {
    let Some(panel) = app.knobs.as_ref() else {
        return;
    };
    let Some(k) = panel.knobs.get(panel.selected) else {
        return;
    };
    let Some(entry) = app.presets.get(panel.preset) else {
        return;
    };
    let text = knobs::with_value(&panel.text, k, value);
    let source = crate::preset::Source {
        text: text.clone(),
        ..entry.source.clone()
    };
    let (name, from) = (k.name.clone(), k.literal(k.value));
    match source.load() {
        Ok(study) => {
            let on_screen = app.study().map(|s| {
                (
                    s.band(),
                    s.design().method(),
                    s.intersample(),
                    s.band_is_absolute(),
                )
            });
            let preset = panel.preset;
            if let Some(p) = app.knobs.as_mut() {
                p.knobs = knobs::knobs(&text);
                p.text = text;
            }
            app.presets[preset].source = source;
            app.presets[preset].study = Ok(study.clone());
            app.status = Some(format!("{name}: {from} -> {}", k_literal(app, value)));
            if preset == app.selection.preset {
                app.install(as_on_screen(study, on_screen));
            }
        }
        Err(e) => app.status = Some(format!("{name} {}: {e} (not taken)", k_literal(app, value))),
    }
}

/// The selected knob's literal for `value`.
fn k_literal(app: &App, value: f64) -> String {
    app.knobs
        .as_ref()
        .and_then(|p| p.knobs.get(p.selected))
        .map_or_else(|| value.to_string(), |k| k.literal(value))
}

/// `study` with the band, inversion and judge the screen had (a band given as a fraction
/// only: one in output units is the file's), where it takes them.
fn as_on_screen(study: Study, on_screen: Option<(f64, Method, usize, bool)>) -> Study {
    let Some((band, method, points, absolute)) = on_screen else {
        return study;
    };
    let band_step = |s: Study| {
        if absolute { Ok(s) } else { s.with_band(band) }
    };
    band_step(study.clone())
        .and_then(|s| s.with_method(method))
        .and_then(|s| s.with_intersample(points))
        .unwrap_or(study)
}

/// `W`: write the tuned bench beside its file (a built-in's in the directory the bench
/// was started in) under a new name, never over a file.
pub fn write(app: &mut App) {
    let Some(panel) = app.knobs.as_ref() else {
        app.status = Some("W writes the bench the knobs tuned: t opens them".into());
        return;
    };
    let Some(entry) = app.presets.get(panel.preset) else {
        return;
    };
    let dir = match &entry.source.origin {
        Origin::File(p) => p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), PathBuf::from),
        Origin::Builtin => PathBuf::from("."),
    };
    let changes = panel.changes();
    app.status = Some(
        match knobs::write_new(&dir, &entry.source.id, &panel.text) {
            Ok(path) => format!(
                "wrote {} ({changes} value{} changed from the file's; o opens it, --batch runs it)",
                path.display(),
                if changes == 1 { "" } else { "s" }
            ),
            Err(e) => format!("cannot write the tuned bench in {}: {e}", dir.display()),
        },
    );
}
