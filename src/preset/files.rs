//! Which preset files a run reads: paths resolved to sources, each file read as a
//! bounded regular file, every failure named with its path.
//!
//! The rules, shared by the bench and `--batch`:
//! - a directory gives its `*.ron` entries; one that holds none is an error, as is an
//!   entry that is a broken link or not a regular file;
//! - a path that does not exist may be a built-in id (where the caller allows that);
//! - a path that exists but cannot be reached (a symlink loop, a directory without
//!   search permission) says the system's reason, never "no such file";
//! - two sources with the same id are an error naming both, never a silent drop.

use std::{
    io::ErrorKind,
    path::{Path, PathBuf},
};

use super::{BUILTIN, Origin, PresetError, Source, builtin};
use crate::{io, limits::MAX_FILE_BYTES};

/// Read a preset file: a regular file of at most [`MAX_FILE_BYTES`], UTF-8 text.
pub fn read_file(path: &Path) -> Result<Source, PresetError> {
    let name = path.display().to_string();
    let text = io::read_regular(path, MAX_FILE_BYTES).map_err(|e| {
        PresetError::file(
            name.clone(),
            match &e {
                io::ReadError::TooLarge(limit) => {
                    format!("is larger than the limit of {limit} bytes for a preset")
                }
                other => other.to_string(),
            },
        )
        .caused_by(e)
    })?;
    let id = path
        .file_stem()
        .map_or_else(|| name.clone(), |s| s.to_string_lossy().into_owned());
    Ok(Source {
        id,
        origin: Origin::File(path.to_path_buf()),
        text,
        select_move: None,
    })
}

/// The `*.ron` entries of a directory, sorted by name. Entries that are not regular
/// files (a broken link, a directory named `x.ron`) are errors naming them.
pub fn ron_files(dir: &Path) -> Result<Vec<PathBuf>, Vec<PresetError>> {
    let name = dir.display().to_string();
    let rd = std::fs::read_dir(dir)
        .map_err(|e| vec![PresetError::file(name.clone(), format!("cannot list: {e}"))])?;
    let mut files = Vec::new();
    let mut errors = Vec::new();
    for entry in rd {
        let path = match entry {
            Ok(e) => e.path(),
            Err(e) => {
                errors.push(PresetError::file(name.clone(), format!("cannot list: {e}")));
                continue;
            }
        };
        if path.extension().is_none_or(|x| x != "ron") {
            continue;
        }
        match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => files.push(path),
            Ok(_) => errors.push(PresetError::file(
                path.display().to_string(),
                "is not a regular file".into(),
            )),
            Err(e) => errors.push(unreachable(&path, &e)),
        }
    }
    if errors.is_empty() {
        files.sort();
        Ok(files)
    } else {
        Err(errors)
    }
}

/// Why an existing path cannot be used, in the system's words; a dangling symbolic link
/// is said as such.
fn unreachable(path: &Path, e: &std::io::Error) -> PresetError {
    let dangling = e.kind() == ErrorKind::NotFound
        && std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    PresetError::file(
        path.display().to_string(),
        if dangling {
            "is a symbolic link to a file that does not exist".into()
        } else {
            format!("cannot read: {e}")
        },
    )
    // The kind and words of the system's error (an io::Error is not Clone).
    .caused_by(std::io::Error::new(e.kind(), e.to_string()))
}

fn builtin_ids() -> String {
    BUILTIN
        .iter()
        .map(|(id, _)| *id)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Resolve paths to sources, in the order given: a directory gives its `*.ron` files, a
/// file itself, and (when `builtin_names`) a path that does not exist but is a built-in
/// id gives that built-in. Every failure is collected; duplicate ids are failures.
pub fn resolve(paths: &[PathBuf], builtin_names: bool) -> Result<Vec<Source>, Vec<PresetError>> {
    let mut out: Vec<Source> = Vec::new();
    let mut errors = Vec::new();
    let mut add_one = |s: Source, errors: &mut Vec<PresetError>| {
        if let Some(first) = out.iter().find(|o| o.id == s.id) {
            errors.push(PresetError::file(
                s.display_name(),
                format!(
                    "has the same preset id {:?} as {}; rename one of them",
                    s.id,
                    first.display_name()
                ),
            ));
        } else {
            out.push(s);
        }
    };
    // A bench with several moves stands for one source per move.
    let mut add = |s: Source, errors: &mut Vec<PresetError>| {
        for one in s.expand() {
            add_one(one, errors);
        }
    };
    for p in paths {
        match std::fs::metadata(p) {
            Ok(m) if m.is_dir() => match ron_files(p) {
                Ok(files) if files.is_empty() => errors.push(PresetError::file(
                    p.display().to_string(),
                    "is a directory that holds no *.ron preset file".into(),
                )),
                Ok(files) => {
                    for f in files {
                        match read_file(&f) {
                            Ok(s) => add(s, &mut errors),
                            Err(e) => errors.push(e),
                        }
                    }
                }
                Err(e) => errors.extend(e),
            },
            Ok(_) => match read_file(p) {
                Ok(s) => add(s, &mut errors),
                Err(e) => errors.push(e),
            },
            Err(e) if e.kind() == ErrorKind::NotFound && file_move(p).is_some() => {
                match file_move(p).unwrap_or_else(|| Err(Vec::new())) {
                    Ok(one) => add(one, &mut errors),
                    Err(e) => errors.extend(e),
                }
            }
            Err(e) if e.kind() == ErrorKind::NotFound => {
                let dangling = std::fs::symlink_metadata(p).is_ok();
                // `id` or `id@D` (one move of a built-in bench with several).
                let named = p.to_str().unwrap_or_default();
                let found = builtin().into_iter().find_map(|b| {
                    if Path::new(&b.id) == p {
                        return Some(b);
                    }
                    named.strip_prefix(b.id.as_str())?.strip_prefix('@')?;
                    b.expand().into_iter().find(|m| m.id == named)
                });
                match found {
                    Some(b) if builtin_names && !dangling => add(b, &mut errors),
                    _ if dangling => errors.push(unreachable(p, &e)),
                    _ => errors.push(PresetError::file(
                        p.display().to_string(),
                        if builtin_names {
                            format!(
                                "no such file, directory or built-in preset (built-in: {})",
                                builtin_ids()
                            )
                        } else {
                            "no such file or directory".into()
                        },
                    )),
                }
            }
            Err(e) => errors.push(unreachable(p, &e)),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// `FILE@D`: move `D` of the bench file `FILE` (a path that does not exist as given, but
/// whose part before its last `@` is a file). `None` when the path is not of that form.
fn file_move(p: &Path) -> Option<Result<Source, Vec<PresetError>>> {
    let named = p.to_str()?;
    let (file, _) = named.rsplit_once('@')?;
    let file = Path::new(file);
    if !std::fs::metadata(file).is_ok_and(|m| m.is_file()) {
        return None;
    }
    Some(read_file(file).map_err(|e| vec![e]).and_then(|s| {
        let stem = s.id.clone();
        let moves = s.expand();
        let wanted = format!("{stem}{}", &named[file.as_os_str().len()..]);
        let ids: Vec<String> = moves.iter().map(|m| m.id.clone()).collect();
        moves.into_iter().find(|m| m.id == wanted).ok_or_else(|| {
            vec![PresetError::file(
                named.to_string(),
                format!(
                    "{} has no such move; its moves are {}",
                    file.display(),
                    ids.join(", ")
                ),
            )]
        })
    }))
}

/// Built-in presets merged with files: a file replaces the built-in of the same id (in its
/// place); other files follow in the order given.
pub fn merge(files: Vec<Source>) -> Vec<Source> {
    let mut out = super::expand(builtin());
    for f in files {
        if let Some(slot) = out.iter_mut().find(|s| s.id == f.id) {
            *slot = f;
        } else {
            out.push(f);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seekbench-files-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap_or_default();
        d
    }

    fn messages(r: Result<Vec<Source>, Vec<PresetError>>) -> Vec<String> {
        r.err()
            .unwrap_or_default()
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    #[test]
    fn an_empty_directory_is_an_error_naming_it() {
        let d = scratch("empty");
        let m = messages(resolve(std::slice::from_ref(&d), true));
        assert_eq!(m.len(), 1);
        assert!(m[0].contains(&d.display().to_string()) && m[0].contains("holds no *.ron"));
    }

    #[test]
    fn two_files_with_one_stem_are_an_error_naming_both() {
        let (a, b) = (scratch("dup-a"), scratch("dup-b"));
        let text = BUILTIN[0].1;
        for d in [&a, &b] {
            std::fs::write(d.join("x.ron"), text).unwrap_or_default();
        }
        let m = messages(resolve(&[a.clone(), b.clone()], true));
        assert_eq!(m.len(), 1, "{m:?}");
        assert!(m[0].contains(&a.join("x.ron").display().to_string()));
        assert!(m[0].contains(&b.join("x.ron").display().to_string()));
    }

    #[test]
    fn a_built_in_name_and_a_missing_path_differ() {
        assert!(resolve(&[PathBuf::from("disk-drive")], true).is_ok());
        let m = messages(resolve(&[PathBuf::from("disk-drive")], false));
        assert!(m[0].contains("no such file or directory"), "{m:?}");
    }

    #[cfg(unix)]
    #[test]
    fn links_that_lead_nowhere_say_so() {
        let d = scratch("links");
        let _ = std::os::unix::fs::symlink(d.join("missing.ron"), d.join("dangling.ron"));
        let _ = std::os::unix::fs::symlink(d.join("loop-b.ron"), d.join("loop-a.ron"));
        let _ = std::os::unix::fs::symlink(d.join("loop-a.ron"), d.join("loop-b.ron"));
        let m = messages(resolve(std::slice::from_ref(&d), true)).join("\n");
        assert!(m.contains("dangling.ron: is a symbolic link to a file that does not exist"));
        assert!(m.contains("loop-a.ron: cannot read:") && !m.contains("loop-a.ron: no such"));
        let m = messages(resolve(&[d.join("dangling.ron")], true)).join("\n");
        assert!(
            m.contains("is a symbolic link to a file that does not exist"),
            "{m}"
        );
    }
}
