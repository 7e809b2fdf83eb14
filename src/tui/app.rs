//! The bench's state: plain data, no terminal. Views borrow it; [`super::update`] changes
//! it. Everything shown is computed by the core's public API and kept in [`Results`].

use std::{
    path::PathBuf,
    sync::{Arc, OnceLock},
};

use crate::{
    inverse::Arch,
    lti::Margins,
    preset::{Origin, Source},
    seek::Seek,
    study::{FrequencyResponses, Study, SweepResult},
};

use super::widgets::plot::Markers;

/// The screens, keys `1`–`5`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Screen {
    /// The time response of the current seek.
    Seek,
    /// `ta` against `td`.
    Sweep,
    /// Loop gains and `yd → y`.
    Frequency,
    /// The z-plane and the inverse filters.
    PoleZero,
    /// Histograms of the population's settle times.
    Population,
}

impl Screen {
    /// All screens in key order.
    pub const ALL: [Screen; 5] = [
        Screen::Seek,
        Screen::Sweep,
        Screen::Frequency,
        Screen::PoleZero,
        Screen::Population,
    ];

    /// Tab title.
    pub fn title(self) -> &'static str {
        match self {
            Screen::Seek => "1 Seek",
            Screen::Sweep => "2 Sweep",
            Screen::Frequency => "3 Frequency",
            Screen::PoleZero => "4 Poles & zeros",
            Screen::Population => "5 Population",
        }
    }

    /// Short title for narrow terminals.
    pub fn short_title(self) -> &'static str {
        match self {
            Screen::Seek => "1 Seek",
            Screen::Sweep => "2 Sweep",
            Screen::Frequency => "3 Freq",
            Screen::PoleZero => "4 P/Z",
            Screen::Population => "5 Pop",
        }
    }

    /// The next screen (Tab).
    #[must_use]
    pub fn next(self) -> Self {
        let i = Self::ALL.iter().position(|s| *s == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }

    /// The previous screen (Shift-Tab).
    #[must_use]
    pub fn prev(self) -> Self {
        let i = Self::ALL.iter().position(|s| *s == self).unwrap_or(0);
        Self::ALL[(i + Self::ALL.len() - 1) % Self::ALL.len()]
    }
}

/// Which architectures are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArchView {
    /// Both overlaid.
    Both,
    /// PI only.
    Pi,
    /// CLI only.
    Cli,
}

impl ArchView {
    /// The next view (`a`).
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            ArchView::Both => ArchView::Pi,
            ArchView::Pi => ArchView::Cli,
            ArchView::Cli => ArchView::Both,
        }
    }

    /// True when `arch` is shown.
    pub fn shows(self, arch: Arch) -> bool {
        matches!(
            (self, arch),
            (ArchView::Both, _) | (ArchView::Pi, Arch::Pi) | (ArchView::Cli, Arch::Cli)
        )
    }

    /// Name for the status line.
    pub fn name(self) -> &'static str {
        match self {
            ArchView::Both => "PI + CLI",
            ArchView::Pi => "PI",
            ArchView::Cli => "CLI",
        }
    }
}

/// Which list the arrow keys move in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focus {
    /// The preset list.
    Presets,
    /// The case list.
    Cases,
}

/// What is drawn over the screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlay {
    /// Nothing.
    None,
    /// The key list.
    Help,
}

/// A preset as the bench lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetEntry {
    /// Where it came from (for reloading).
    pub source: Source,
    /// The study, or why it could not be loaded.
    pub study: Result<Study, String>,
}

impl PresetEntry {
    /// Load a source.
    pub fn load(source: Source) -> Self {
        let study = source.load().map_err(|e| e.to_string());
        Self { source, study }
    }

    /// Name in the list.
    pub fn label(&self) -> String {
        let tag = match &self.source.origin {
            Origin::Builtin => "",
            Origin::File(_) => " (file)",
        };
        match &self.study {
            Ok(s) => format!("{}{tag}", s.name),
            Err(_) => format!("{} (error){tag}", self.source.id),
        }
    }
}

/// Everything computed for the current preset, case, band and `td`.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// The study with the current band.
    pub study: Study,
    /// Its sweep.
    pub sweep: SweepResult,
    /// PI and CLI seeks at the current `td`, in that order.
    pub seeks: Vec<Seek>,
    /// Margins of every case.
    pub margins: Vec<Margins>,
    /// Frequency responses of every case on the plot grid.
    pub freq: Vec<FrequencyResponses>,
    /// Closed-loop poles of the current case.
    pub loop_poles: Vec<crate::lti::Complex64>,
    /// The population's results, once the population screen asked for them.
    pub population: Option<crate::study::PopulationResult>,
    /// A population running in the background (dropped with these results).
    pub pending: Option<PendingPopulation>,
}

/// Populations up to this many members × sweep points run inline (about 20 ms on the
/// disk drive's 1000 members); larger ones on a background thread, the bench live.
pub const INLINE_MEMBER_POINTS: usize = 100_000;

/// A population run on a background thread: its result lands in `slot`.
#[derive(Debug, Clone)]
pub struct PendingPopulation {
    /// Members being run.
    pub members: usize,
    slot: Arc<OnceLock<Result<crate::study::PopulationResult, String>>>,
}

impl PartialEq for PendingPopulation {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.slot, &other.slot)
    }
}

impl Results {
    /// The seek of `arch`.
    pub fn seek(&self, arch: Arch) -> &Seek {
        &self.seeks[usize::from(arch == Arch::Cli)]
    }
}

/// The bench.
// Four independent switches (ASCII, colour, playing, quit); an enum would not fit them.
#[allow(clippy::struct_excessive_bools)]
#[derive(Debug, Clone, PartialEq)]
pub struct App {
    /// Presets in list order.
    pub presets: Vec<PresetEntry>,
    /// Selected preset.
    pub preset: usize,
    /// Selected case.
    pub case: usize,
    /// Current screen.
    pub screen: Screen,
    /// Architectures shown.
    pub view: ArchView,
    /// Where ↑/↓ move.
    pub focus: Focus,
    /// Overlay.
    pub overlay: Overlay,
    /// Plot marker set.
    pub markers: Markers,
    /// Draw with ASCII only.
    pub ascii: bool,
    /// Use colour.
    pub color: bool,
    /// Index of the current `td` in the sweep.
    pub td_index: usize,
    /// Current settle band (starts at the preset's).
    pub band: f64,
    /// Cursor sample in the seek.
    pub cursor: usize,
    /// Playing the cursor.
    pub playing: bool,
    /// Samples the cursor advances per tick.
    pub speed: usize,
    /// One-line message (export done, reload failed, …).
    pub status: Option<String>,
    /// Computed results (None when the preset failed to load).
    pub results: Option<Results>,
    /// Set by quit.
    pub quit: bool,
    /// Where exports go.
    pub export_dir: PathBuf,
    /// Inversion method chosen with `i` (None: the preset's).
    pub method: Option<crate::inverse::Method>,
}

/// Settle bands `{`/`}` step through.
pub const BANDS: [f64; 9] = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3];
/// Playback speeds, samples per tick.
pub const SPEEDS: [usize; 7] = [1, 2, 4, 8, 16, 32, 64];
/// Points of the frequency-plot grid.
pub const FREQ_POINTS: usize = 300;

impl App {
    /// A bench on `presets` (at least one), first preset and case selected.
    pub fn new(presets: Vec<PresetEntry>, ascii: bool, color: bool) -> Self {
        let mut app = Self {
            presets,
            preset: 0,
            case: 0,
            screen: Screen::Seek,
            view: ArchView::Both,
            focus: Focus::Presets,
            overlay: Overlay::None,
            markers: if ascii {
                Markers::Ascii
            } else {
                Markers::Braille
            },
            ascii,
            color,
            td_index: 0,
            band: 0.05,
            cursor: 0,
            playing: false,
            speed: 1,
            status: None,
            results: None,
            quit: false,
            export_dir: PathBuf::from("."),
            method: None,
        };
        app.select_preset(0);
        app
    }

    /// The selected preset's study, if it loaded.
    pub fn study(&self) -> Option<&Study> {
        self.presets
            .get(self.preset)
            .and_then(|p| p.study.as_ref().ok())
    }

    /// Select preset `i`: its band, its last `td` (the most aggressive), case 0.
    pub fn select_preset(&mut self, i: usize) {
        self.preset = i.min(self.presets.len().saturating_sub(1));
        self.case = 0;
        self.method = None;
        if let Some((band, n)) = self.study().map(|s| (s.band, s.sweep.len())) {
            self.band = band;
            self.td_index = n.saturating_sub(1);
        }
        self.recompute_all();
    }

    /// The current sweep value, normalized units.
    pub fn td(&self) -> Option<f64> {
        self.results
            .as_ref()
            .and_then(|r| r.study.sweep.get(self.td_index).copied())
    }

    /// Recompute sweep, margins, frequency responses and seeks.
    pub fn recompute_all(&mut self) {
        self.results = None;
        let Some(base) = self.study() else {
            return;
        };
        let mut study = base.clone();
        study.band = self.band;
        if let Some(m) = self.method {
            match study.with_method(m) {
                Ok(s) => study = s,
                Err(e) => {
                    self.status = Some(format!("{e}; back to the preset's method"));
                    self.method = None;
                }
            }
        }
        self.rebuild(study);
    }

    fn rebuild(&mut self, study: Study) {
        let sweep = match study.sweep() {
            Ok(s) => s,
            Err(e) => {
                self.status = Some(format!("sweep failed: {e}"));
                return;
            }
        };
        let margins = (0..study.cases.len()).map(|i| study.margins(i)).collect();
        let hz = study.frequency_grid(FREQ_POINTS);
        let freq = (0..study.cases.len())
            .map(|i| study.frequency_responses(i, &hz))
            .collect();
        self.td_index = self.td_index.min(study.sweep.len().saturating_sub(1));
        self.results = Some(Results {
            study,
            sweep,
            seeks: Vec::new(),
            margins,
            freq,
            loop_poles: Vec::new(),
            population: None,
            pending: None,
        });
        self.recompute_seeks();
        if self.screen == Screen::Population {
            self.ensure_population();
        }
    }

    /// Run the population (if the preset declares one and it has not run yet).
    pub fn ensure_population(&mut self) {
        let td_index = self.td_index;
        let Some(r) = self.results.as_mut() else {
            return;
        };
        if r.population.is_some() || r.pending.is_some() {
            return;
        }
        let Some(pop) = r.study.population.clone() else {
            return;
        };
        if pop.count.saturating_mul(r.study.sweep.len()) <= INLINE_MEMBER_POINTS {
            match r.study.run_population(&pop, pop.count, td_index) {
                Ok(p) => r.population = Some(p),
                Err(e) => self.status = Some(format!("population failed: {e}")),
            }
            return;
        }
        let members = pop.count;
        let slot = Arc::new(OnceLock::new());
        let (study, out) = (r.study.clone(), Arc::clone(&slot));
        std::thread::spawn(move || {
            let result = study
                .run_population(&pop, pop.count, td_index)
                .map_err(|e| e.to_string());
            // The bench may have moved on and dropped its end: nothing to do then.
            let _ = out.set(result);
        });
        r.pending = Some(PendingPopulation { members, slot });
        self.status = Some(format!(
            "population: running {members} members on all cores…"
        ));
    }

    /// True while a population runs in the background.
    pub fn is_busy(&self) -> bool {
        self.results.as_ref().is_some_and(|r| r.pending.is_some())
    }

    /// Take a finished background population; true when something changed on screen.
    pub fn poll_population(&mut self) -> bool {
        let Some(r) = self.results.as_mut() else {
            return false;
        };
        let Some(result) = r.pending.as_ref().and_then(|p| p.slot.get()) else {
            return false;
        };
        match result {
            Ok(p) => {
                self.status = Some(format!("population: {} members done", p.members.len()));
                r.population = Some(p.clone());
            }
            Err(e) => self.status = Some(format!("population failed: {e}")),
        }
        r.pending = None;
        true
    }

    /// Open population member `index` as a case of its own in the seek screen.
    pub fn open_member(&mut self, index: usize) {
        let Some(r) = self.results.as_mut() else {
            return;
        };
        let Some(case) = r.study.population_case(index) else {
            self.status = Some(format!("member #{index} has no valid plant"));
            return;
        };
        let name = case.name.clone();
        if let Some(i) = r.study.cases.iter().position(|c| c.name == name) {
            self.case = i;
        } else {
            r.study.cases.push(case);
            self.case = r.study.cases.len() - 1;
            match r.study.sweep() {
                Ok(s) => r.sweep = s,
                Err(e) => {
                    self.status = Some(format!("sweep failed: {e}"));
                    return;
                }
            }
            let hz = r.study.frequency_grid(FREQ_POINTS);
            r.margins.push(r.study.margins(self.case));
            r.freq.push(r.study.frequency_responses(self.case, &hz));
        }
        self.screen = Screen::Seek;
        self.cursor = 0;
        self.recompute_seeks();
        self.status = Some(format!("opened {name}"));
    }

    /// Invert with the next method that is defined for this preset (population members
    /// opened as cases are dropped: they belong to the previous design's comparison).
    pub fn cycle_method(&mut self) {
        let Some(base) = self.study().cloned() else {
            return;
        };
        let current = self.method.unwrap_or(base.design.inverse.method);
        let all = crate::inverse::Method::ALL;
        let start = all
            .iter()
            .position(|m| *m == current)
            .unwrap_or(all.len() - 1);
        let mut skipped = Vec::new();
        for step in 1..=all.len() {
            let m = all[(start + step) % all.len()];
            if base.with_method(m).is_ok() {
                self.method = Some(m);
                let n = base.cases.len();
                self.case = self.case.min(n.saturating_sub(1));
                self.recompute_all();
                self.status = Some(if skipped.is_empty() {
                    format!("inversion: {}", m.name())
                } else {
                    format!(
                        "inversion: {} ({} undefined here)",
                        m.name(),
                        skipped.join(", ")
                    )
                });
                return;
            }
            skipped.push(m.name());
        }
        self.status = Some("no other inversion method is defined for this plant".into());
    }

    /// After a band change: the sweep and the seeks (margins and frequency responses do
    /// not depend on the band).
    pub fn recompute_band(&mut self) {
        let band = self.band;
        let Some(r) = self.results.as_mut() else {
            return;
        };
        r.study.band = band;
        r.population = None;
        r.pending = None;
        match r.study.sweep() {
            Ok(s) => r.sweep = s,
            Err(e) => {
                self.status = Some(format!("sweep failed: {e}"));
                return;
            }
        }
        self.recompute_seeks();
    }

    /// Re-simulate the two seeks at the current case and `td`.
    pub fn recompute_seeks(&mut self) {
        let (case, td_index) = (self.case, self.td_index);
        let Some(r) = self.results.as_mut() else {
            return;
        };
        let Some(&td) = r.study.sweep.get(td_index) else {
            return;
        };
        match r.study.case_loop(case) {
            Ok(cl) => {
                r.seeks = Arch::ALL
                    .iter()
                    .map(|&a| r.study.seek_on(&cl, a, td))
                    .collect();
                r.loop_poles = cl.poles;
            }
            Err(e) => {
                self.status = Some(format!("simulation failed: {e}"));
                return;
            }
        }
        let len = r.seeks.first().map_or(0, |s| s.signals.len());
        self.cursor = self.cursor.min(len.saturating_sub(1));
    }

    /// Samples in the current seek.
    pub fn seek_len(&self) -> usize {
        self.results
            .as_ref()
            .and_then(|r| r.seeks.first())
            .map_or(0, |s| s.signals.len())
    }

    /// The samples the seek plot shows: until both seeks have settled and a margin
    /// beyond, never less than the trajectory plus the preview.
    pub fn seek_window(&self) -> usize {
        let Some(r) = self.results.as_ref() else {
            return 0;
        };
        let len = self.seek_len();
        let traj = r.seeks.first().map_or(0, |s| s.trajectory.length());
        let settle = r
            .seeks
            .iter()
            .filter_map(|s| s.settle.samples())
            .max()
            .unwrap_or(len);
        let want = (settle.max(traj + r.study.design.preview()) as f64 * 1.6) as usize + 8;
        want.clamp(8.min(len), len.max(1))
    }
}
