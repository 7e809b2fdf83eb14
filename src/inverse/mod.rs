//! Stable approximate inversion and the two feedforward architectures.
//!
//! - [`partition`]: the zero partition `B = Bc·Bu` (eq. 3–4).
//! - [`mod@zpetc`]: Tomizuka's zero phase error tracking controller (eq. 5).
//! - [`methods`]: NPZ-Ignore, ZMETC, truncated series and preview inversion.
//! - [`arch`]: the two architectures and [`PerArch`], one value per architecture.
//! - [`architecture`]: plant inverse (PI, eq. 1) and closed-loop inverse (CLI, eq. 2).
//! - [`final_state`]: final-state control (FSC), inputs that steer a sampled model from
//!   rest to rest in `N` steps (the NSS benchmark's method).

pub mod arch;
pub mod architecture;
pub mod final_state;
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
        /// Number of terms `N`; `None`: the shortest that meets
        /// [`SERIES_ACCURACY`](methods::SERIES_ACCURACY).
        terms: Option<usize>,
    },
    /// The unstable part of `1/Bu` run backwards over `samples` of preview.
    Preview {
        /// Preview length `P` in samples; `None`: the shortest that meets
        /// [`SERIES_ACCURACY`](methods::SERIES_ACCURACY).
        samples: Option<usize>,
    },
}

impl Method {
    /// Every method with default lengths, in table order.
    pub const ALL: [Method; 5] = [
        Method::Zpetc,
        Method::NpzIgnore,
        Method::Zmetc,
        Method::TruncatedSeries { terms: None },
        Method::Preview { samples: None },
    ];

    /// Name, as in tables: `ZPETC`, `series N=16`, `series N=auto` (the length chosen
    /// from the accuracy; an [`Inverse`] names the length it chose).
    pub fn name(self) -> String {
        let len = |n: Option<usize>| n.map_or_else(|| "auto".to_string(), |n| n.to_string());
        match self {
            Method::Zpetc => "ZPETC".into(),
            Method::NpzIgnore => "NPZ-Ignore".into(),
            Method::Zmetc => "ZMETC".into(),
            Method::TruncatedSeries { terms } => format!("series N={}", len(terms)),
            Method::Preview { samples } => format!("preview P={}", len(samples)),
        }
    }

    /// Command-line spelling: `zpetc`, `npz-ignore`, `zmetc`, `series`, `series=16`,
    /// `preview`, `preview=16`.
    pub fn key(self) -> String {
        let len = |n: Option<usize>| n.map_or_else(String::new, |n| format!("={n}"));
        match self {
            Method::Zpetc => "zpetc".into(),
            Method::NpzIgnore => "npz-ignore".into(),
            Method::Zmetc => "zmetc".into(),
            Method::TruncatedSeries { terms } => format!("series{}", len(terms)),
            Method::Preview { samples } => format!("preview{}", len(samples)),
        }
    }

    /// The same kind of method with its length forgotten (the default chosen again).
    #[must_use]
    pub fn kind(self) -> Method {
        match self {
            Method::TruncatedSeries { .. } => Method::TruncatedSeries { terms: None },
            Method::Preview { .. } => Method::Preview { samples: None },
            other => other,
        }
    }

    /// Parse a command-line spelling: `zpetc`, `npz-ignore` (`npz`), `zmetc`,
    /// `series[=N]` (`truncated-series`), `preview[=P]`; a length only where the method
    /// has one, within [`MAX_SERIES_LENGTH`](crate::limits::MAX_SERIES_LENGTH), exactly
    /// as in bench files.
    pub fn parse(s: &str) -> Result<Method, MethodParseError> {
        let (name, len) = match s.split_once('=') {
            Some((n, l)) => (n, Some(l)),
            None => (s, None),
        };
        let length = |what: &'static str| -> Result<Option<usize>, MethodParseError> {
            let Some(l) = len else {
                return Ok(None);
            };
            let max = crate::limits::MAX_SERIES_LENGTH;
            match l.trim().parse::<u64>() {
                Ok(v) if (1..=max as u64).contains(&v) => Ok(Some(v as usize)),
                _ => Err(MethodParseError::Length {
                    what,
                    given: l.into(),
                }),
            }
        };
        let fixed = |m: Method| match len {
            Some(l) => Err(MethodParseError::NoLength {
                method: m.name(),
                given: l.into(),
            }),
            None => Ok(m),
        };
        match name.to_ascii_lowercase().as_str() {
            "zpetc" => fixed(Method::Zpetc),
            "npz-ignore" | "npz" => fixed(Method::NpzIgnore),
            "zmetc" => fixed(Method::Zmetc),
            "series" | "truncated-series" => Ok(Method::TruncatedSeries {
                terms: length("the series")?,
            }),
            "preview" => Ok(Method::Preview {
                samples: length("the preview")?,
            }),
            _ => Err(MethodParseError::Unknown(s.into())),
        }
    }

    /// Its length is within [`MAX_SERIES_LENGTH`](crate::limits::MAX_SERIES_LENGTH)
    /// (a method built in code is held to the bound files and the command line are).
    pub fn check(self) -> crate::error::Result<()> {
        let max = crate::limits::MAX_SERIES_LENGTH;
        let (what, n) = match self {
            Method::TruncatedSeries { terms: Some(n) } => ("the series length", n),
            Method::Preview { samples: Some(n) } => ("the preview length", n),
            _ => return Ok(()),
        };
        if (1..=max).contains(&n) {
            Ok(())
        } else {
            Err(crate::error::Error::OutOfRange {
                what: what.into(),
                expected: format!("from 1 to {max}"),
                value: n as f64,
            })
        }
    }

    /// The stable inverse of `g` by this method.
    pub fn invert(
        self,
        g: &crate::lti::Zpk,
        p: &Partition,
        what: &str,
    ) -> crate::error::Result<Inverse> {
        self.check()?;
        match self {
            Method::Zpetc => zpetc(g, p, what),
            Method::NpzIgnore => methods::npz_ignore(g, p, what),
            Method::Zmetc => methods::zmetc(g, p, what),
            Method::TruncatedSeries { terms } => methods::truncated_series(g, p, what, terms),
            Method::Preview { samples } => methods::preview_inversion(g, p, what, samples),
        }
    }
}

/// Why a command-line method spelling was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MethodParseError {
    /// Not a method's name.
    #[error("unknown method {0:?}: use zpetc, npz-ignore, zmetc, series[=N] or preview[=P]")]
    Unknown(String),
    /// A length that is not a whole number within the limit.
    #[error(
        "{what} length must be a whole number from 1 to {max}, but is {given:?}",
        max = crate::limits::MAX_SERIES_LENGTH
    )]
    Length {
        /// `the series`, `the preview`.
        what: &'static str,
        /// What was given.
        given: String,
    },
    /// A length given to a method that has none.
    #[error("{method} takes no length, but {given:?} was given")]
    NoLength {
        /// The method.
        method: String,
        /// What was given.
        given: String,
    },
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

/// Frequencies on which [`Inverse::tracking_error`] is measured, `0 … π`.
const TRACKING_GRID: usize = 4096;

impl Inverse {
    /// The method as it was built, its length included: `series N=169`.
    pub fn name(&self) -> String {
        self.method.name()
    }

    /// The peak error of `G·G†` against the pure delay it approximates,
    /// `max_ω |G·G†(e^{jω}) e^{jω·preview} − 1|` on 4096 frequencies from 0 to Nyquist
    /// (0 for exact inversion; ZPETC's is its high-frequency magnitude loss).
    pub fn tracking_error(&self) -> f64 {
        (0..=TRACKING_GRID)
            .map(|i| {
                let w = std::f64::consts::PI * i as f64 / TRACKING_GRID as f64;
                let z = num_complex::Complex64::from_polar(1.0, w);
                (self.residual.eval_z(z) * z.powi(self.preview as i32) - 1.0).norm()
            })
            .fold(0.0, f64::max)
    }

    /// For the series methods, the guaranteed bound on [`Inverse::tracking_error`]
    /// from the length and the zeros ([`methods::series_bound`],
    /// [`methods::preview_bound`]).
    pub fn error_bound(&self) -> Option<f64> {
        let z = &self.partition.uninvertible;
        match self.method {
            Method::TruncatedSeries { terms: Some(n) } => Some(methods::series_bound(z, n)),
            Method::Preview { samples: Some(p) } => Some(methods::preview_bound(z, p)),
            _ => None,
        }
    }
}
