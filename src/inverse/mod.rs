//! Stable approximate inversion and the two feedforward architectures.
//!
//! - [`partition`]: the zero partition `B = Bc·Bu` (eq. 3–4).
//! - [`zpetc`]: Tomizuka's zero phase error tracking controller (eq. 5).
//! - [`methods`]: NPZ-Ignore, ZMETC, truncated series and preview inversion.
//! - [`arch`]: the two architectures and [`PerArch`], one value per architecture.
//! - [`architecture`]: plant inverse (PI, eq. 1) and closed-loop inverse (CLI, eq. 2).

pub mod arch;
pub mod architecture;
pub mod methods;
pub mod partition;
pub mod zpetc;

pub use arch::{Arch, PerArch};
pub use architecture::{Design, DesignOptions};
pub use partition::{DEFAULT_UNINVERTIBLE_RADIUS, Partition};
pub use zpetc::zpetc;

use crate::lti::Filter;

/// A stable approximate inversion method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Zero phase error tracking controller (Tomizuka 1987).
    #[default]
    Zpetc,
    /// The uninvertible zeros ignored, their DC gain kept.
    NpzIgnore,
    /// Zero magnitude error tracking: uninvertible zeros mapped to their reciprocals.
    Zmetc,
    /// The stable noncausal series of `1/Bu`, `terms` terms (Gross & Tomizuka 1994).
    TruncatedSeries {
        /// Number of terms `N`.
        terms: usize,
    },
    /// The unstable part of `1/Bu` run backwards over `samples` of preview.
    Preview {
        /// Preview length in samples.
        samples: usize,
    },
}

/// Terms of the truncated series and samples of preview when none are given.
pub const DEFAULT_SERIES_LENGTH: usize = 16;

impl Method {
    /// Every method with default lengths, in table order.
    pub const ALL: [Method; 5] = [
        Method::Zpetc,
        Method::NpzIgnore,
        Method::Zmetc,
        Method::TruncatedSeries {
            terms: DEFAULT_SERIES_LENGTH,
        },
        Method::Preview {
            samples: DEFAULT_SERIES_LENGTH,
        },
    ];

    /// Name, as in tables: `ZPETC`, `series N=16`.
    pub fn name(self) -> String {
        match self {
            Method::Zpetc => "ZPETC".into(),
            Method::NpzIgnore => "NPZ-Ignore".into(),
            Method::Zmetc => "ZMETC".into(),
            Method::TruncatedSeries { terms } => format!("series N={terms}"),
            Method::Preview { samples } => format!("preview P={samples}"),
        }
    }

    /// Command-line spelling: `zpetc`, `npz-ignore`, `zmetc`, `series=16`, `preview=16`.
    pub fn key(self) -> String {
        match self {
            Method::Zpetc => "zpetc".into(),
            Method::NpzIgnore => "npz-ignore".into(),
            Method::Zmetc => "zmetc".into(),
            Method::TruncatedSeries { terms } => format!("series={terms}"),
            Method::Preview { samples } => format!("preview={samples}"),
        }
    }

    /// Parse a command-line spelling (lengths optional: `series` is `series=16`).
    pub fn parse(s: &str) -> Option<Method> {
        let (name, len) = match s.split_once('=') {
            Some((n, l)) => (n, Some(l.parse::<usize>().ok().filter(|&v| v > 0)?)),
            None => (s, None),
        };
        let len = len.unwrap_or(DEFAULT_SERIES_LENGTH);
        match name.to_ascii_lowercase().as_str() {
            "zpetc" => Some(Method::Zpetc),
            "npz-ignore" | "npz" => Some(Method::NpzIgnore),
            "zmetc" => Some(Method::Zmetc),
            "series" | "truncated-series" => Some(Method::TruncatedSeries { terms: len }),
            "preview" => Some(Method::Preview { samples: len }),
            _ => None,
        }
    }

    /// The stable inverse of `g` by this method.
    pub fn invert(self, g: &crate::lti::Zpk, p: &Partition, what: &str) -> crate::Result<Inverse> {
        match self {
            Method::Zpetc => zpetc(g, p, what),
            Method::NpzIgnore => methods::npz_ignore(g, p, what),
            Method::Zmetc => methods::zmetc(g, p, what),
            Method::TruncatedSeries { terms } => methods::truncated_series(g, p, what, terms),
            Method::Preview { samples } => methods::preview_inversion(g, p, what, samples),
        }
    }
}

/// A causal stable approximate inverse `G†` of a model `G`.
#[derive(Debug, Clone, PartialEq)]
pub struct Inverse {
    /// The method that built it.
    pub method: Method,
    /// `G†`, causal (the noncausal form delayed by `preview`).
    pub filter: Filter,
    /// The advance of the noncausal form: the seek waits this many samples.
    pub preview: usize,
    /// `G · G†`, what tracking the inverse achieves (ideally `q^preview`).
    pub residual: Filter,
    /// The zero partition used.
    pub partition: Partition,
}
