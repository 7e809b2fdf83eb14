//! Which presets a batch run loads: files, directories of them, or built-in ids.

use std::path::{Path, PathBuf};

use super::BatchError;
use crate::{
    preset::{self, PresetError, Source},
    study::Study,
};

/// Resolve paths to preset sources: a directory gives its `*.ron` files, a file itself,
/// and a name that is neither but is a built-in id gives that built-in. No paths: every
/// built-in.
pub fn sources(paths: &[PathBuf]) -> Result<Vec<Source>, BatchError> {
    if paths.is_empty() {
        return Ok(preset::builtin());
    }
    let mut out: Vec<Source> = Vec::new();
    let mut errors: Vec<PresetError> = Vec::new();
    let mut push = |s: Source| {
        if let Some(slot) = out.iter_mut().find(|o| o.id == s.id) {
            *slot = s;
        } else {
            out.push(s);
        }
    };
    for p in paths {
        if p.is_dir() {
            match preset::ron_files(p) {
                Ok(files) => {
                    for f in files {
                        match preset::read_file(&f) {
                            Ok(s) => push(s),
                            Err(e) => errors.push(e),
                        }
                    }
                }
                Err(e) => errors.push(e),
            }
        } else if p.exists() {
            match preset::read_file(p) {
                Ok(s) => push(s),
                Err(e) => errors.push(e),
            }
        } else if let Some(b) = preset::builtin()
            .into_iter()
            .find(|b| Path::new(&b.id) == p.as_path())
        {
            push(b);
        } else {
            errors.push(PresetError::file(
                p.display().to_string(),
                format!(
                    "no such file, directory or built-in preset (built-in: {})",
                    preset::BUILTIN
                        .iter()
                        .map(|(id, _)| *id)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(BatchError::Presets(errors))
    }
}

/// Load every source; all failures are reported together.
pub fn load_all(sources: &[Source]) -> Result<Vec<(String, Study)>, BatchError> {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for s in sources {
        match s.load() {
            Ok(study) => ok.push((s.id.clone(), study)),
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
        _ => Err(BatchError::Usage(format!(
            "{option} needs exactly one preset, but {} were given",
            studies.len()
        ))),
    }
}
