//! The bench's modes, each a small value the state holds: which screen, which
//! architectures, which list has the focus, what overlay, the settle zoom, the lower plot's
//! signal, the pinned seek and the path prompt.

use crate::inverse::Arch;

/// The screens, keys `1`–`8`.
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
    /// The robust design: the best profile and td over the members.
    Design,
    /// Seeks that learn on the selected case.
    Adapt,
    /// Final-state control, feedforward alone, judged between the samples.
    FinalState,
}

impl Screen {
    /// True for the screens whose results are computed on demand (a population, a
    /// design, seeks that learn), not with the sweep.
    pub fn has_work(self) -> bool {
        matches!(
            self,
            Screen::Population | Screen::Design | Screen::Adapt | Screen::FinalState
        )
    }

    /// All screens in key order.
    pub const ALL: [Screen; 8] = [
        Screen::Seek,
        Screen::Sweep,
        Screen::Frequency,
        Screen::PoleZero,
        Screen::Population,
        Screen::Design,
        Screen::Adapt,
        Screen::FinalState,
    ];

    /// Tab title.
    pub fn title(self) -> &'static str {
        match self {
            Screen::Seek => "1 Seek",
            Screen::Sweep => "2 Sweep",
            Screen::Frequency => "3 Frequency",
            Screen::PoleZero => "4 Poles & zeros",
            Screen::Population => "5 Population",
            Screen::Design => "6 Design",
            Screen::Adapt => "7 Adapt",
            Screen::FinalState => "8 Final state",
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
            Screen::Design => "6 Des",
            Screen::Adapt => "7 Ada",
            Screen::FinalState => "8 FSC",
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

    /// The shown architectures, PI first.
    pub fn shown(self) -> impl Iterator<Item = Arch> {
        Arch::ALL.into_iter().filter(move |&a| self.shows(a))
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
    /// The terms and glyphs the screens use (the second page of `?`).
    Terms,
    /// Every message of this session, whole.
    Log,
    /// The knobs: the bench's numbers, to turn ([`crate::preset::knobs`]).
    Knobs,
}

/// The settle zoom of the seek screen (key `z`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zoom {
    /// `y` and the effort, the whole seek.
    Off,
    /// The error `e = y − D` over a few band widths around the band.
    Linear,
    /// `log10 |e|`, the usual settle plot for disk drives.
    Log,
}

impl Zoom {
    /// The next zoom (`z`): off, linear, log, off.
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            Zoom::Off => Zoom::Linear,
            Zoom::Linear => Zoom::Log,
            Zoom::Log => Zoom::Off,
        }
    }
}

/// The exogenous or plant-input signal the seek screen's lower plot shows (key `s`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// The plant input `u = C(r − y) + u_ff` of each architecture (and PI's `u_ff`).
    U,
    /// The feedforward `u_ff` (PI's `Po⁻¹ yd`; zero for CLI).
    Uff,
    /// The reference `r` (CLI's shaped `HCLo⁻¹ yd`; PI's delayed `yd`).
    R,
}

impl Signal {
    /// The next signal (`s`).
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            Signal::U => Signal::Uff,
            Signal::Uff => Signal::R,
            Signal::R => Signal::U,
        }
    }

    /// Its name as plotted.
    pub fn name(self) -> &'static str {
        match self {
            Signal::U => "u",
            Signal::Uff => "u_ff",
            Signal::R => "r",
        }
    }

    /// The samples of this signal in `s`.
    pub fn of(self, s: &crate::seek::Signals) -> &[f64] {
        match self {
            Signal::U => &s.u,
            Signal::Uff => &s.u_ff,
            Signal::R => &s.r,
        }
    }
}

/// The frequency screen's lower plots (key `n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreqPlot {
    /// `yd → y` magnitude and phase of PI and CLI (the paper's Figs. 10, 13).
    Tracking,
    /// The loop: `∠C P` beside `|S|` and `|T|`.
    Loop,
    /// The Nyquist plot of `C P` around −1.
    Nyquist,
}

impl FreqPlot {
    /// The next plots (`n`): tracking, loop, Nyquist, tracking.
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            FreqPlot::Tracking => FreqPlot::Loop,
            FreqPlot::Loop => FreqPlot::Nyquist,
            FreqPlot::Nyquist => FreqPlot::Tracking,
        }
    }

    /// What they show, for the status line.
    pub fn name(self) -> &'static str {
        match self {
            FreqPlot::Tracking => "yd -> y of PI and CLI, magnitude and phase",
            FreqPlot::Loop => "the loop: phase of C P, |S| and |T|",
            FreqPlot::Nyquist => "Nyquist plot of C P around -1",
        }
    }
}

/// A seek pinned for comparison (key `p`): its output traces and what it was.
#[derive(Debug, Clone, PartialEq)]
pub struct Pinned {
    /// What was pinned: case, method, td, band.
    pub label: String,
    /// The signals of each architecture shown when it was pinned.
    pub signals: crate::inverse::PerArch<Option<crate::seek::Signals>>,
    /// Its target `D` (its error is `y − D`).
    pub distance: f64,
}

/// A line being typed: the path of a preset file to open (key `o`), or a value for the
/// selected knob (`Enter` in the knobs panel).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Prompt {
    /// The text typed so far.
    pub text: String,
    /// What it is for.
    pub purpose: PromptFor,
}

/// What a [`Prompt`] is typed for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PromptFor {
    /// A preset file's path.
    #[default]
    Open,
    /// A value for the selected knob.
    KnobValue,
}
