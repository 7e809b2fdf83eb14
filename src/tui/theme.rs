//! Every style of the bench in one place. With `NO_COLOR` every style is plain, and PI and
//! CLI are told apart by their glyphs and legend text alone.

use ratatui::style::{Color, Modifier, Style};

use crate::inverse::Arch;

/// The styles of one session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theme {
    /// Colours on or off (`NO_COLOR`).
    pub color: bool,
}

/// Glyph of the PI trace in ASCII plots.
pub const PI_GLYPH: char = '*';
/// Glyph of the CLI trace in ASCII plots.
pub const CLI_GLYPH: char = 'o';
/// Glyph of `yd`.
pub const YD_GLYPH: char = '.';
/// Glyph of the settle band and reference lines.
pub const BAND_GLYPH: char = '-';
/// Glyph of the cursor.
pub const CURSOR_GLYPH: char = '|';
/// Glyph of PI's `u_ff`.
pub const UFF_GLYPH: char = '+';

/// The glyph marking an architecture's settle time: distinct, so that without colour
/// PI's and CLI's marks are told apart.
pub fn settle_glyph(arch: Arch) -> char {
    match arch {
        Arch::Pi => 'X',
        Arch::Cli => '#',
    }
}

impl Theme {
    fn fg(self, c: Color) -> Style {
        if self.color {
            Style::default().fg(c)
        } else {
            Style::default()
        }
    }

    /// The glyph and style of an architecture's trace.
    pub fn arch(self, arch: Arch) -> (char, Style) {
        match arch {
            Arch::Pi => (PI_GLYPH, self.pi()),
            Arch::Cli => (CLI_GLYPH, self.cli()),
        }
    }

    /// The glyph and style of the `i`-th pinned seek's trace (`p`; oldest first).
    pub fn pinned(self, arch: Arch, i: usize) -> (char, Style) {
        const GLYPHS: [(char, char); 3] = [('%', '&'), ('$', '@'), ('~', '^')];
        const COLORS: [(Color, Color); 3] = [
            (Color::LightGreen, Color::LightBlue),
            (Color::LightYellow, Color::LightMagenta),
            (Color::LightRed, Color::LightCyan),
        ];
        let (g, c) = (GLYPHS[i % GLYPHS.len()], COLORS[i % COLORS.len()]);
        match arch {
            Arch::Pi => (g.0, self.fg(c.0)),
            Arch::Cli => (g.1, self.fg(c.1)),
        }
    }

    /// The PI trace.
    pub fn pi(self) -> Style {
        self.fg(Color::LightRed)
    }

    /// The CLI trace.
    pub fn cli(self) -> Style {
        self.fg(Color::LightCyan)
    }

    /// `yd`, ideal lines.
    pub fn reference(self) -> Style {
        self.fg(Color::Gray)
    }

    /// The settle band.
    pub fn band(self) -> Style {
        self.fg(Color::Yellow)
    }

    /// The cursor line.
    pub fn cursor(self) -> Style {
        self.fg(Color::Green)
    }

    /// A third series (`u_ff`, another case).
    pub fn other(self, i: usize) -> Style {
        const CYCLE: [Color; 4] = [
            Color::LightMagenta,
            Color::LightGreen,
            Color::LightBlue,
            Color::LightYellow,
        ];
        self.fg(CYCLE[i % CYCLE.len()])
    }

    /// Axes and labels.
    pub fn axis(self) -> Style {
        self.fg(Color::DarkGray)
    }

    /// Block titles.
    pub fn title(self) -> Style {
        Style::default().add_modifier(Modifier::BOLD)
    }

    /// The selected row of a list.
    pub fn selected(self) -> Style {
        if self.color {
            Style::default().fg(Color::Black).bg(Color::LightYellow)
        } else {
            Style::default().add_modifier(Modifier::REVERSED)
        }
    }

    /// Key names in the hint bar.
    pub fn key(self) -> Style {
        self.fg(Color::LightYellow).add_modifier(Modifier::BOLD)
    }

    /// Errors.
    pub fn error(self) -> Style {
        self.fg(Color::LightRed).add_modifier(Modifier::BOLD)
    }

    /// Plain text.
    pub fn text(self) -> Style {
        Style::default()
    }

    /// Dim text.
    pub fn dim(self) -> Style {
        self.fg(Color::DarkGray)
    }
}
