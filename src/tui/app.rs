//! The bench's state: plain data, no terminal. Views borrow it; [`super::update`] changes
//! it. Everything shown is computed by the core's public API and kept in [`Results`];
//! background work lives in [`Jobs`].

use std::path::PathBuf;

mod final_state;
mod work;

pub use super::modes::{ArchView, Focus, FreqPlot, Overlay, Pinned, Prompt, Screen, Signal, Zoom};
pub use super::results::Selection;
use super::{
    jobs::{Finished, JobView, Jobs, Kind, Start},
    results::{Results, Work},
    widgets::plot::Markers,
};
use crate::{
    preset::{Origin, PresetError, Source},
    study::Study,
};

/// A preset as the bench lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetEntry {
    /// Where it came from (for reloading).
    pub source: Source,
    /// The study, or why it could not be loaded.
    pub study: Result<Study, PresetError>,
}

impl PresetEntry {
    /// Load a source.
    pub fn load(source: Source) -> Self {
        let study = source.load();
        Self { source, study }
    }

    /// Name in the list.
    pub fn label(&self) -> String {
        let (name, tag) = self.name_and_tag();
        format!("{name}{tag}")
    }

    /// The name (control characters escaped) and the tag that says where it came from
    /// (` (file)`, ` (error)`), kept apart so a narrow list can cut the name and keep
    /// the tag.
    pub fn name_and_tag(&self) -> (String, &'static str) {
        let safe = crate::report::printable;
        match (&self.study, &self.source.origin) {
            (Ok(s), Origin::Builtin) => (safe(s.name()).into_owned(), ""),
            (Ok(s), Origin::File(_)) => (safe(s.name()).into_owned(), " (file)"),
            (Err(_), Origin::Builtin) => (safe(&self.source.id).into_owned(), " (error)"),
            (Err(_), Origin::File(_)) => (safe(&self.source.id).into_owned(), " (error) (file)"),
        }
    }
}

/// How the bench looks: screen, overlays, what is drawn and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ui {
    /// Current screen.
    pub screen: Screen,
    /// Architectures shown.
    pub view: ArchView,
    /// Where ↑/↓ move.
    pub focus: Focus,
    /// Overlay.
    pub overlay: Overlay,
    /// The first key row the help shows where the key table is taller than the terminal
    /// (Up/Down and PgUp/PgDn scroll it).
    pub help_scroll: u16,
    /// Plot marker set.
    pub markers: Markers,
    /// Draw with ASCII only.
    pub ascii: bool,
    /// Use colour.
    pub color: bool,
    /// The seek screen's settle zoom.
    pub zoom: Zoom,
    /// The seek screen's lower plot.
    pub signal: Signal,
    /// The frequency screen's lower plots.
    pub freq_plot: FreqPlot,
    /// The seek screen's time zoom: its window is the automatic one times `2^time_zoom`
    /// (`x` narrows, `X` widens; 0 is the automatic window).
    pub time_zoom: i8,
    /// Screen 5's plot: 0 the histograms, `j` the scatter of `ta` against drawn
    /// parameter `j − 1` (`n` cycles).
    pub pop_plot: u8,
    /// Screen 8's seeks run through the loop (else feedforward alone, as the NSS
    /// benchmark runs them).
    pub through_loop: bool,
}

/// The cursor that steps through the seek.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cursor {
    /// Sample under the cursor.
    pub k: usize,
    /// Playing.
    pub playing: bool,
    /// Samples the cursor advances per step.
    pub speed: usize,
    /// Ticks per step: 1, or 2, 4, 8 for slower than a sample per frame.
    pub period: usize,
    /// Ticks since the last step.
    pub ticks: usize,
}

impl Cursor {
    /// The speed as the bench shows it: `x4`, `x1/8`.
    pub fn rate(&self) -> String {
        if self.period > 1 {
            format!("x1/{}", self.period)
        } else {
            format!("x{}", self.speed)
        }
    }
}

/// The bench.
#[derive(Debug)]
pub struct App {
    /// Presets in list order.
    pub presets: Vec<PresetEntry>,
    /// What is selected.
    pub selection: Selection,
    /// How it looks.
    pub ui: Ui,
    /// The seek cursor.
    pub cursor: Cursor,
    /// Computed results (None when the preset failed to load).
    pub results: Option<Results>,
    /// One-line message (export done, reload failed, …).
    pub status: Option<String>,
    /// Where exports go.
    pub export_dir: PathBuf,
    /// Set by quit.
    pub quit: bool,
    /// The work budget of a population run ([`crate::limits::WORK_BUDGET`] unless
    /// raised with `--budget`).
    pub budget: f64,
    /// Every status message of the session, oldest first, whole (the status line cuts
    /// them at the terminal's width); at most [`LOG_LINES`].
    pub log: Vec<String>,
    /// The frequency cursor, in 1/[`FREQ_STEPS_PER_DECADE`] decades from 1 kHz (so
    /// 1 kHz and every decade from it are reached exactly).
    pub freq_step: i32,
    /// The seek the adapt screen shows (from 0).
    pub adapt_seek: usize,
    /// The seeks pinned for comparison, oldest first (at most [`PINS`]).
    pub pinned: Vec<Pinned>,
    /// The population member under screen 5's member cursor (its index).
    pub member: Option<usize>,
    /// The seek screen's reference cursor (`c`): the sample the readout's Δt, Δy, Δu
    /// are measured from.
    pub reference: Option<usize>,
    /// The path prompt of `o`, while it is open.
    pub prompt: Option<Prompt>,
    /// The knobs panel's state, once `t` opened it.
    pub knobs: Option<super::knobs::KnobPanel>,
}

/// Steps of the frequency cursor per decade.
pub const FREQ_STEPS_PER_DECADE: i32 = 24;

/// Messages the log keeps.
pub const LOG_LINES: usize = 500;
/// The most seeks pinned at once (`p` beyond it drops the oldest).
pub const PINS: usize = 3;
/// The narrowest seek window `x` gives, samples.
pub const MIN_WINDOW: usize = 8;

/// Settle bands `{`/`}` step through.
pub const BANDS: [f64; 9] = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3];
/// Playback speeds, samples per tick.
pub const SPEEDS: [(usize, usize); 12] = [
    (1, 8),
    (1, 4),
    (1, 2),
    (1, 1),
    (2, 1),
    (4, 1),
    (8, 1),
    (16, 1),
    (32, 1),
    (64, 1),
    (128, 1),
    (256, 1),
];

impl App {
    /// A bench on `presets` (at least one), first preset and case selected.
    pub fn new(presets: Vec<PresetEntry>, ascii: bool, color: bool) -> Self {
        let mut app = Self {
            presets,
            selection: Selection::default(),
            ui: Ui {
                screen: Screen::Seek,
                view: ArchView::Both,
                focus: Focus::Presets,
                overlay: Overlay::None,
                help_scroll: 0,
                // Without colour only distinct glyphs tell the series apart.
                markers: if ascii || !color {
                    Markers::Ascii
                } else {
                    Markers::Braille
                },
                ascii,
                color,
                zoom: Zoom::Off,
                signal: Signal::U,
                freq_plot: FreqPlot::Tracking,
                time_zoom: 0,
                pop_plot: 0,
                through_loop: false,
            },
            cursor: Cursor {
                k: 0,
                playing: false,
                speed: 1,
                period: 1,
                ticks: 0,
            },
            results: None,
            status: None,
            export_dir: PathBuf::from("."),
            quit: false,
            budget: crate::limits::WORK_BUDGET,
            log: Vec::new(),
            freq_step: 0,
            adapt_seek: ADAPT_SEEKS - 1,
            pinned: Vec::new(),
            reference: None,
            member: None,
            prompt: None,
            knobs: None,
        };
        app.select_preset(0);
        app
    }

    /// The selected preset's study as loaded (its own band and method), if it loaded.
    pub fn preset_study(&self) -> Option<&Study> {
        self.presets
            .get(self.selection.preset)
            .and_then(|p| p.study.as_ref().ok())
    }

    /// The study on screen (the preset's, with the band and method chosen here).
    pub fn study(&self) -> Option<&Study> {
        self.results.as_ref().map(|r| &r.study)
    }

    /// The current sweep value, normalized units.
    pub fn sweep_value(&self) -> Option<f64> {
        self.study()
            .and_then(|s| s.sweep_values().get(self.selection.sweep_index).copied())
    }

    /// The current settle band.
    pub fn band(&self) -> Option<f64> {
        self.study().map(Study::band)
    }

    /// True while background work runs for what is on screen.
    pub fn is_busy(&self) -> bool {
        !self.running().is_empty()
    }

    /// The jobs the app shows as running (the run loop cancels any other).
    pub fn running(&self) -> Vec<&JobView> {
        let Some(r) = self.results.as_ref() else {
            return Vec::new();
        };
        let mut v = Vec::new();
        if let Work::Running(j) = &r.population {
            v.push(j);
        }
        if let Work::Running(j) = &r.design {
            v.push(j);
        }
        if let Work::Running(j) = &r.final_state {
            v.push(j);
        }
        v
    }

    /// `label done/total` of every running job, for the status line.
    pub fn describe_jobs(&self) -> Option<String> {
        let jobs: Vec<String> = self
            .running()
            .iter()
            .map(|j| format!("{}: {}/{} done", j.label, j.done(), j.total))
            .collect();
        (!jobs.is_empty()).then(|| jobs.join(", "))
    }

    /// A job the run loop started for what [`App::ensure_screen_work`] asked.
    pub fn job_started(&mut self, kind: Kind, view: JobView) {
        let Some(r) = self.results.as_mut() else {
            return;
        };
        match kind {
            Kind::Population => r.population = Work::Running(view),
            Kind::Design => r.design = Work::Running(view),
            Kind::FinalState => r.final_state = Work::Running(view),
        }
    }

    /// Select preset `i`: its own band and method, its most aggressive sweep value,
    /// case 0. Background work for the previous preset is cancelled.
    pub fn select_preset(&mut self, i: usize) {
        self.selection.preset = i.min(self.presets.len().saturating_sub(1));
        self.selection.case = 0;
        self.results = None;
        let Some(study) = self.preset_study().cloned() else {
            return;
        };
        self.selection.sweep_index = study.sweep_values().len().saturating_sub(1);
        let warnings = study.warnings();
        if let Some(w) = warnings.first() {
            let more = warnings.len() - 1;
            self.status = Some(if more > 0 {
                format!("warning: {w} (and {more} more)")
            } else {
                format!("warning: {w}")
            });
        }
        if !study.feedback() {
            // The bench's own seeks are the final-state screen's.
            self.ui.screen = Screen::FinalState;
            self.status = Some(if study.design().has_loop() {
                "feedback: false: this bench's seeks run feedforward alone (screen 8); \
                 screens 1-7 show the loop its compensator would close"
                    .into()
            } else {
                "feedback: false and no compensator: this bench's seeks run feedforward \
                 alone (screen 8); it has no loop for screens 1-7"
                    .into()
            });
        }
        self.install(study);
    }

    /// Compute everything for `study` and show it (the selection kept where it fits).
    pub fn install(&mut self, study: Study) {
        match Results::compute(study, &self.selection) {
            Ok(r) => {
                self.selection = r.fit(self.selection);
                self.results = Some(r);
                self.cursor.k = self.cursor.k.min(self.seek_len().saturating_sub(1));
            }
            Err(e) => {
                self.results = None;
                self.status = Some(format!("cannot simulate this bench: {e}"));
            }
        }
    }

    /// What the current study's loop gives (`None` before it is computed, or on a
    /// bench without a loop).
    pub fn looped(&self) -> Option<&crate::tui::results::Looped> {
        self.results.as_ref()?.looped.as_ref()
    }

    /// Samples in the current seek.
    pub fn seek_len(&self) -> usize {
        self.results.as_ref().map_or(0, Results::seek_len)
    }

    /// The samples the seek plot shows: until both seeks have settled and a margin
    /// beyond, never less than the trajectory plus the preview.
    pub fn seek_window(&self) -> usize {
        let Some(r) = self.results.as_ref() else {
            return 0;
        };
        let Some(l) = r.looped.as_ref() else {
            return 0;
        };
        let (auto, len) = (l.seek_window(&r.study), l.seek_len());
        let z = self.ui.time_zoom;
        if z >= 0 {
            auto.saturating_mul(1 << z.unsigned_abs().min(30))
                .min(len.max(1))
        } else {
            (auto >> z.unsigned_abs().min(30)).max(MIN_WINDOW.min(auto))
        }
    }

    /// Narrow (`in`) or widen the seek window a factor of two, within
    /// [`MIN_WINDOW`] samples and the whole horizon; false where it is already there.
    pub fn zoom_time(&mut self, zoom_in: bool) -> bool {
        let before = self.seek_window();
        self.ui.time_zoom += if zoom_in { -1 } else { 1 };
        if self.seek_window() == before {
            self.ui.time_zoom -= if zoom_in { -1 } else { 1 };
            return false;
        }
        true
    }

    /// The seek on screen in words: case, inversion method, td, band (what a pinned seek
    /// is named by, and the current one beside it).
    pub fn seek_label(&self) -> Option<String> {
        let r = self.results.as_ref()?;
        let td = self.sweep_value()?;
        let case = r
            .study
            .cases()
            .get(self.selection.case)
            .map_or("", |c| c.name.as_str());
        Some(format!(
            "{}, {}, td {}, band {} %",
            crate::report::printable(case),
            r.study.design().method_label(),
            super::format::trim_float(td),
            crate::error::Short(100.0 * r.study.band())
        ))
    }

    /// The first sample the seek plot shows: 0 while the cursor is inside the window,
    /// else the window follows the cursor (which then sits three quarters across it);
    /// so a narrowed window pans with the cursor (and `S-Left`/`S-Right` pan it).
    pub fn seek_start(&self) -> usize {
        let (k, window, len) = (self.cursor.k, self.seek_window(), self.seek_len());
        if k < window {
            0
        } else {
            (k + window / 4 + 1).min(len).saturating_sub(window)
        }
    }

    /// The frequency under the frequency cursor, Hz: `1 kHz · 10^(step/24)`, held inside
    /// the plotted grid.
    pub fn freq_cursor_hz(&self) -> Option<f64> {
        let grid = self.looped()?.freq.first()?.hz.clone();
        let (lo, hi) = (*grid.first()?, *grid.last()?);
        let f = 1000.0 * 10f64.powf(f64::from(self.freq_step) / f64::from(FREQ_STEPS_PER_DECADE));
        Some(f.clamp(lo, hi))
    }

    /// Compute what the screen on view needs (the population, the design, the seeks
    /// that learn), or say which job the run loop should start for it.
    pub fn ensure_screen_work(&mut self) -> Option<Start> {
        match self.ui.screen {
            Screen::Population => self.ensure_population(),
            Screen::Design => self.ensure_design(),
            Screen::FinalState => self.ensure_final_state(),
            Screen::Adapt => {
                self.ensure_adapt();
                None
            }
            _ => None,
        }
    }

    /// Keep the status message in the log if it is new since `before`.
    pub fn log_status(&mut self, before: Option<&str>) {
        if let Some(s) = &self.status
            && before != Some(s.as_str())
        {
            if self.log.len() == LOG_LINES {
                self.log.remove(0);
            }
            self.log.push(s.clone());
        }
    }

    /// Take finished background work from `jobs` (cancelling first what is no longer on
    /// screen); true when something changed on screen (a running job's progress counts,
    /// so the bench redraws it).
    pub fn poll_jobs(&mut self, jobs: &mut Jobs) -> bool {
        jobs.retain(&self.running());
        let busy = self.is_busy();
        let Some(finished) = jobs.poll() else {
            return busy;
        };
        let r = self.results.as_mut();
        match finished {
            Finished::Population(done) => {
                self.status = Some(format!(
                    "population: {} members done",
                    done.result.members.len()
                ));
                if let Some(r) = r {
                    r.population = Work::Done(*done);
                }
            }
            Finished::Design(done) => {
                self.status = Some(format!("design: {} members done", done.members));
                if let Some(r) = r {
                    r.design = Work::Done(*done);
                }
            }
            Finished::FinalState(done) => {
                self.status = Some(format!(
                    "final-state control: {} members done",
                    done.members.len()
                ));
                if let Some(r) = r {
                    r.final_state = Work::Done(*done);
                }
            }
            Finished::Failed(kind, why) => {
                if let Some(r) = r {
                    match kind {
                        Kind::Population => r.population = Work::Refused(why.clone()),
                        Kind::Design => r.design = Work::Refused(why.clone()),
                        Kind::FinalState => r.final_state = Work::Refused(why.clone()),
                    }
                }
                self.status = Some(why);
            }
        }
        true
    }
}

/// Seeks of the adapt screen.
pub const ADAPT_SEEKS: usize = 10;

/// Measurement noise of the adapt screen, as a fraction of the move.
pub const ADAPT_NOISE: f64 = 1e-3;

/// Populations up to this many members × sweep points run at once (about 20 ms on the
/// disk drive's 1000 members); larger ones on a background thread, the bench live.
pub const INLINE_MEMBER_POINTS: usize = 100_000;

/// A refused run in words, with how to start the bench so that it runs.
fn refusal(e: &crate::error::Error) -> String {
    match e.budget_needed() {
        Some(b) => format!(
            "{e} (start the bench with --budget {})",
            crate::error::Short(b)
        ),
        None => e.to_string(),
    }
}
