//! The results model both front ends render, and its writers. Knows no terminal.
//!
//! - [`Analysis`]: what a study computes once (the sweep, every case's margins); the
//!   batch report and the bench's screens are both made from it.
//! - [`model`]: the serializable per-preset record behind JSON, CSV, the batch table and
//!   the goldens ([`PresetReport`]); [`population`] its population part.
//! - [`seek`]: one seek, sample by sample, with a header naming everything it depends
//!   on: `--trace` and the bench's export write it through the same function.
//! - [`csv`]: the sweep and population tables as CSV.

pub mod adapt;
pub mod csv;
pub mod design;
pub mod feedforward;
pub mod freq;
pub mod json;
pub mod model;
pub mod population;
pub mod seek;
mod serde_arch;
pub mod shard;
pub mod text;

pub use model::{
    ArchReport, CaseReport, LoopReport, MinimumReport, ModelReport, PresetReport, Report, SCHEMA,
    UndefinedMethod,
};
pub use population::PopulationReport;

use crate::{
    error::Result,
    inverse::PerArch,
    lti::Margins,
    study::{BetweenSamples, Study, SweepResult},
};

/// Everything a study computes for its report: the sweep of every case and architecture,
/// and every case's loop margins (computed here once for every front end).
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The sweep.
    pub sweep: SweepResult,
    /// Margins of every case's loop, in case order.
    pub margins: Vec<Margins>,
    /// Per case, architecture and sweep value: the settle time is decided at the band
    /// edge (a knife edge, [`crate::seek::decided_at_band_edge`]).
    pub band_edge: Vec<PerArch<Vec<bool>>>,
    /// Every seek judged between the samples, when the study asks for more than one
    /// point per sample ([`Study::between_samples`]).
    pub between: Option<BetweenSamples>,
}

impl Analysis {
    /// Sweep `study` and compute its margins.
    pub fn of(study: &Study) -> Result<Analysis> {
        let sweep = study.sweep()?;
        Ok(Analysis {
            band_edge: study.band_edges(&sweep)?,
            between: study.between_samples(&sweep)?,
            sweep,
            margins: (0..study.cases().len()).map(|i| study.margins(i)).collect(),
        })
    }

    /// After a new case was appended to `study`: the sweep again (its horizon is shared)
    /// and the new case's margins only.
    pub fn with_new_case(mut self, study: &Study) -> Result<Analysis> {
        self.sweep = study.sweep()?;
        self.band_edge = study.band_edges(&self.sweep)?;
        self.between = study.between_samples(&self.sweep)?;
        for i in self.margins.len()..study.cases().len() {
            self.margins.push(study.margins(i));
        }
        Ok(self)
    }

    /// After a band change: the sweep again (margins do not depend on the band).
    pub fn with_band(mut self, study: &Study) -> Result<Analysis> {
        self.sweep = study.sweep()?;
        self.band_edge = study.band_edges(&self.sweep)?;
        self.between = study.between_samples(&self.sweep)?;
        Ok(self)
    }
}

/// Text from a file made safe for a terminal: every control character (an ANSI escape,
/// a newline inside a name, a carriage return, DEL, the C1 controls) is shown as its
/// escape (`\u{1b}`, `\n`) instead of acting on the terminal; everything else is kept.
pub fn printable(s: &str) -> std::borrow::Cow<'_, str> {
    if !s.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(s);
    }
    std::borrow::Cow::Owned(
        s.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().collect()
                } else {
                    c.to_string()
                }
            })
            .collect(),
    )
}

/// Text for a 7-bit terminal: the symbols the bench's own messages use, spelled in ASCII
/// (`≥` → `>=`, `×` → `x`, `±` → `+/-`, `†` → `~`, `Δ` → `d`, …); anything else non-ASCII
/// is `?`.
pub fn ascii_fold(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            c if c.is_ascii() => out.push(c),
            '≥' => out.push_str(">="),
            '≤' => out.push_str("<="),
            '×' => out.push('x'),
            '±' => out.push_str("+/-"),
            '†' => out.push('~'),
            '−' | '–' | '—' => out.push('-'),
            '→' => out.push_str("->"),
            '…' => out.push_str("..."),
            '°' => out.push_str(" deg"),
            'ζ' => out.push_str("zeta"),
            'ω' => out.push('w'),
            'β' => out.push_str("beta"),
            'ρ' => out.push_str("rho"),
            'Δ' => out.push('d'),
            'μ' | 'µ' => out.push('u'),
            '·' => out.push('*'),
            '²' => out.push_str("^2"),
            '⁻' => out.push('^'),
            '¹' => out.push('1'),
            '₀' => out.push('0'),
            '“' | '”' => out.push('"'),
            '‘' | '’' => out.push('\''),
            _ => out.push('?'),
        }
    }
    out
}

/// A fraction as a percentage with three significant digits: `0.0710`, `171`.
pub fn percent(x: f64) -> String {
    let v = 100.0 * x;
    if v == 0.0 || !v.is_finite() {
        return fixed(v, 1);
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    fixed(v, digits)
}

/// A number printed for a file: the shortest form that reads back to the same `f64`
/// (with an exponent outside 1e-4 … 1e6, so `1e-160` is not 160 zeros), never a
/// negative zero.
pub fn num(x: f64) -> String {
    crate::error::Short(x).to_string()
}

/// A count of samples in words, singular for one: `1 sample`, `4 samples`, `2.5 samples`.
pub fn samples(n: f64) -> String {
    format!("{} sample{}", num(n), if n == 1.0 { "" } else { "s" })
}

/// A magnitude as a table prints it: `digits` decimals from 1 up (`71.833`), four
/// significant digits below (`0.006130`, not `0.000`), never a negative zero.
pub fn magnitude(x: f64, digits: usize) -> String {
    if x != 0.0 && x.abs() < 1.0 && x.is_finite() {
        let decimals = (3 - x.abs().log10().floor() as i32).clamp(0, 15) as usize;
        fixed(x, decimals)
    } else {
        fixed(x, digits)
    }
}

/// `x` to `digits` decimals, never printing a negative zero (`-0.000`).
pub fn fixed(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}
