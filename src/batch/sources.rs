//! Which presets a batch run loads: files, directories of them, or built-in ids.

use std::path::PathBuf;

use super::BatchError;
use crate::{
    preset::{self, Source},
    study::Study,
};

/// Resolve paths to preset sources ([`preset::resolve`]: directories, files, built-in
/// ids; empty directories and duplicate ids are errors). No paths: every built-in.
pub fn sources(paths: &[PathBuf]) -> Result<Vec<Source>, BatchError> {
    if paths.is_empty() {
        return Ok(preset::expand(preset::builtin()));
    }
    preset::resolve(paths, true).map_err(BatchError::Presets)
}

/// Load every source; all failures are reported together.
pub fn load_all(sources: &[Source]) -> Result<Vec<(String, Study)>, BatchError> {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for s in sources {
        match s.load() {
            Ok(study) => ok.push((s.id.clone(), study)),
            // The moves of one bench fail alike: say it once.
            Err(e) if errors.contains(&e) => {}
            Err(e) => errors.push(e),
        }
    }
    if errors.is_empty() {
        Ok(ok)
    } else {
        Err(BatchError::Presets(errors))
    }
}

/// The one study an option needs (`--trace`, `--freq`).
pub fn single<'a>(
    studies: &'a [(String, Study)],
    option: &str,
) -> Result<(&'a str, &'a Study), BatchError> {
    match studies {
        [(id, study)] => Ok((id, study)),
        [(first, _), rest @ ..]
            if first.contains('@')
                && rest
                    .iter()
                    .all(|(id, _)| id.split('@').next() == first.split('@').next()) =>
        {
            let ids: Vec<&str> = studies.iter().map(|(id, _)| id.as_str()).collect();
            Err(BatchError::Usage(format!(
                "{option} needs exactly one preset, but {} has {} moves; name one: {}",
                first.split('@').next().unwrap_or_default(),
                ids.len(),
                ids.join(", ")
            )))
        }
        _ => Err(BatchError::Usage(format!(
            "{option} needs exactly one preset, but {} were given",
            studies.len()
        ))),
    }
}
