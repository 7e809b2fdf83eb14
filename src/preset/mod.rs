//! Bench files in RON: schema, strict parsing, validation, and the shipped presets.
//!
//! Parsing is strict (`deny_unknown_fields`), then [`assemble::build`] validates every number.
//! Every failure names the file, the line and column where RON gives one, the field path
//! (`cases[1].plant.modes[0].zeta`) and what is wrong in plain words.

pub mod assemble;
pub mod files;
#[cfg(feature = "fuzzing")]
#[doc(hidden)]
pub mod hostile;
pub mod knobs;
pub mod schema;

use std::{
    fmt::{self, Write as _},
    path::PathBuf,
};

use serde_path_to_error::Segment;

pub use crate::limits::MAX_FILE_BYTES;
pub use assemble::build;
pub use files::{merge, read_file, resolve, ron_files};
pub use schema::Bench;

use crate::study::Study;

/// Where a preset came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Shipped in the binary.
    Builtin,
    /// Read from this file.
    File(PathBuf),
}

/// A preset's text and identity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    /// Identity: the file stem (`disk-drive`); a file overrides the built-in of the same id.
    pub id: String,
    /// Where it came from.
    pub origin: Origin,
    /// The RON text.
    pub text: String,
    /// Which of the bench's `moves` this source runs (`None`: the trajectory's own
    /// distance). Set by [`expand`].
    pub select_move: Option<usize>,
}

impl Source {
    /// The name to print in errors: the file path, or `<built-in id>`.
    pub fn display_name(&self) -> String {
        match &self.origin {
            Origin::Builtin => format!("<built-in {}.ron>", self.id),
            Origin::File(p) => p.display().to_string(),
        }
    }

    /// Parse and validate (the selected move, if any).
    pub fn load(&self) -> Result<Study, PresetError> {
        let bench = parse(&self.text).map_err(|e| e.in_file(self.display_name()))?;
        let bench = match self.select_move {
            None => bench,
            Some(i) => with_move(bench, i).map_err(|e| e.in_file(self.display_name()))?,
        };
        build(&bench).map_err(|e| e.in_file(self.display_name()))
    }

    /// The sources this one stands for: one per distance of a bench with `moves`
    /// (`id@D`), else itself. A text that does not parse stands for itself (its error is
    /// reported when it loads).
    #[must_use]
    pub fn expand(self) -> Vec<Source> {
        if self.select_move.is_some() {
            return vec![self];
        }
        let moves = parse(&self.text).map(|b| b.moves).unwrap_or_default();
        // Over the limit, the bench stands for itself and its load names the field.
        if moves.is_empty() || moves.len() > crate::limits::MAX_MOVES {
            return vec![self];
        }
        moves
            .iter()
            .enumerate()
            .map(|(i, d)| Source {
                id: format!("{}@{}", self.id, crate::error::Short(*d)),
                origin: self.origin.clone(),
                text: self.text.clone(),
                select_move: Some(i),
            })
            .collect()
    }
}

/// Every source expanded into its moves ([`Source::expand`]).
pub fn expand(sources: Vec<Source>) -> Vec<Source> {
    sources.into_iter().flat_map(Source::expand).collect()
}

/// The bench with move `i` of its `moves` as its trajectory's distance, named by it.
fn with_move(mut b: Bench, i: usize) -> Result<Bench, PresetError> {
    let Some(&d) = b.moves.get(i) else {
        return Err(PresetError::invalid(
            "moves".into(),
            format!("has no move {i}"),
        ));
    };
    assemble::rule(&format!("moves[{i}]"), crate::study::validate::distance(d))?;
    *b.trajectory.distance_mut() = d;
    // The move first: lists cut long names at their end.
    b.name = format!("Move {}: {}", crate::error::Short(d), b.name);
    Ok(b)
}

/// What is wrong with a preset, and where.
#[derive(Debug, Clone)]
pub struct PresetError {
    /// File (or built-in name).
    pub file: Option<String>,
    /// 1-based line and column, where RON gives one.
    pub position: Option<(usize, usize)>,
    /// Field path, e.g. `cases[1].plant.modes[0].zeta`.
    pub path: Option<String>,
    /// What is wrong.
    pub message: String,
    /// The system's error behind it, when a file could not be read (its words are in
    /// `message` too; this keeps the error itself for callers that inspect it).
    pub cause: Option<std::sync::Arc<dyn std::error::Error + Send + Sync>>,
}

/// Two errors are equal when they say the same thing at the same place (the cause's
/// words are in the message).
impl PartialEq for PresetError {
    fn eq(&self, o: &Self) -> bool {
        (&self.file, self.position, &self.path, &self.message)
            == (&o.file, o.position, &o.path, &o.message)
    }
}

impl Eq for PresetError {}

impl PresetError {
    /// A validation error at a field path.
    pub fn invalid(path: String, message: String) -> Self {
        Self {
            file: None,
            position: None,
            path: (!path.is_empty()).then_some(path),
            message,
            cause: None,
        }
    }

    /// An error about the file as a whole (unreadable, too large).
    pub fn file(file: String, message: String) -> Self {
        Self {
            file: Some(file),
            position: None,
            path: None,
            message,
            cause: None,
        }
    }

    /// Keep the error behind this one.
    #[must_use]
    pub fn caused_by(mut self, e: impl std::error::Error + Send + Sync + 'static) -> Self {
        self.cause = Some(std::sync::Arc::new(e));
        self
    }

    /// Attach the file name.
    #[must_use]
    pub fn in_file(mut self, file: String) -> Self {
        self.file = Some(file);
        self
    }
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}")?;
            if let Some((line, col)) = self.position {
                write!(f, ":{line}:{col}")?;
            }
            f.write_str(": ")?;
        } else if let Some((line, col)) = self.position {
            write!(f, "line {line}, column {col}: ")?;
        }
        if let Some(path) = &self.path {
            write!(f, "{path}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for PresetError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.cause
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// Field path in the bench's own words: `cases[1].plant.modes[0].zeta`.
fn field_path(path: &serde_path_to_error::Path) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Segment::Seq { index } => {
                let _ = write!(out, "[{index}]");
            }
            Segment::Map { key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    out
}

/// Parse RON text into a [`Bench`] (no validation). A leading UTF-8 byte-order mark, as
/// some editors write, is skipped; positions count from after it.
pub fn parse(text: &str) -> Result<Bench, PresetError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let spanned = |e: ron::error::SpannedError, path: Option<String>| {
        let mut message = e.code.to_string();
        if message.contains("untagged enum BandSpec") {
            message = "expected the band as a fraction of the move (0.05), Relative(0.05) or \
                       Absolute(0.1) in output units"
                .into();
        }
        PresetError {
            file: None,
            position: Some((e.span.start.line, e.span.start.col)),
            path,
            message,
            cause: None,
        }
    };
    // Optional fields are written plainly (`dc_gain: 1.0`, not `dc_gain: Some(1.0)`), and
    // a variant holding a struct as `Discrete(num: …, den: …)`, not `Discrete((num: …))`.
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    let mut de =
        ron::Deserializer::from_str_with_options(text, &options).map_err(|e| spanned(e, None))?;
    match serde_path_to_error::deserialize::<_, Bench>(&mut de) {
        Ok(bench) => {
            de.end().map_err(|e| spanned(de.span_error(e), None))?;
            Ok(bench)
        }
        Err(e) => {
            let path = field_path(e.path());
            let err = de.span_error(e.into_inner());
            Err(spanned(err, (!path.is_empty()).then_some(path)))
        }
    }
}

/// Parse and validate RON text into a [`Study`].
pub fn load_str(text: &str) -> Result<Study, PresetError> {
    build(&parse(text)?)
}

macro_rules! builtin {
    ($($id:literal),* $(,)?) => {
        &[$(($id, include_str!(concat!("../../presets/", $id, ".ron")))),*]
    };
}

/// The shipped presets, embedded in the binary: `(id, text)`.
pub const BUILTIN: &[(&str, &str)] = builtin!(
    "disk-drive",
    "minimum-phase",
    "flexible-arm",
    "fast-sampling",
    "wafer-stage",
    "nss-hdd",
    "TEMPLATE",
);

/// The built-in preset `id` (one of [`BUILTIN`]'s ids, e.g. `"disk-drive"`, or one of
/// its moves, `"nss-hdd@10"`), validated.
///
/// Errors: an id that names no built-in or no move of one (the message lists them).
pub fn load_builtin(id: &str) -> Result<Study, PresetError> {
    let sources = expand(builtin());
    if let Some(s) = sources.iter().find(|s| s.id == id) {
        return s.load();
    }
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == id).ok_or_else(|| {
        let ids: Vec<&str> = sources.iter().map(|s| s.id.as_str()).collect();
        PresetError::file(
            id.to_string(),
            format!(
                "no built-in preset has this name; they are {}",
                ids.join(", ")
            ),
        )
    })?;
    load_str(text).map_err(|e| e.in_file(id.to_string()))
}

/// The built-in presets as sources.
pub fn builtin() -> Vec<Source> {
    BUILTIN
        .iter()
        .map(|(id, text)| Source {
            id: (*id).to_string(),
            origin: Origin::Builtin,
            text: (*text).to_string(),
            select_move: None,
        })
        .collect()
}
