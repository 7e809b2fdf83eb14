//! A set of files in one directory replaced as one (the goldens), so that a run killed at
//! any instant leaves either the whole old set or the whole new one, and the next run
//! says which.
//!
//! The protocol is a write-ahead journal:
//! 1. take the directory's lock (an advisory `flock`, released by the kernel when the
//!    process dies, so a killed run never leaves a stale lock);
//! 2. finish or discard what an earlier, interrupted run left ([`Recovery`]);
//! 3. stage every new file under a temporary name, each synced;
//! 4. write the journal — the list of renames — atomically: **the commit point**;
//! 5. rename every staged file into place, then remove the journal.
//!
//! Killed before step 4, the staged files are leftovers and the old set stands; killed
//! after it, the journal names every rename still to do and the new set is completed.

use std::{
    fs::{self, File},
    io,
    path::{Path, PathBuf},
};

use serde::{Deserialize, Serialize};

/// The journal's file name inside the directory.
pub const JOURNAL: &str = ".seekbench-journal.json";

/// What an interrupted earlier run had left, and what was done about it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Recovery {
    /// It had committed (its journal was written): its remaining renames were done, the
    /// directory holds its whole new set.
    Completed {
        /// The process that had written the set.
        pid: u32,
        /// Files still to move when it stopped.
        renamed: usize,
    },
    /// It had not committed: its staged files were removed, the old set stands.
    Discarded {
        /// Staged files removed.
        removed: usize,
    },
}

impl std::fmt::Display for Recovery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Completed { pid, renamed } => write!(
                f,
                "an interrupted write of this set (process {pid}) had committed; its last \
                 {renamed} file(s) were moved into place: the directory holds its new set whole"
            ),
            Self::Discarded { removed } => write!(
                f,
                "an interrupted write of this set had not committed; its {removed} staged \
                 file(s) were removed: the directory holds the old set whole"
            ),
        }
    }
}

/// Why a set could not be written or recovered.
#[derive(Debug, thiserror::Error)]
pub enum SetError {
    /// Another process holds the directory's lock.
    #[error("another seekbench is writing the set in {} right now; wait for it and run again", .0.display())]
    Busy(PathBuf),
    /// A destination exists and is not a regular file.
    #[error("{} is in the way: it exists and is not a regular file", .0.display())]
    InTheWay(PathBuf),
    /// The system refused.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The system's error.
        #[source]
        source: io::Error,
    },
}

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> SetError {
    let what = what.into();
    move |source| SetError::Io { what, source }
}

#[derive(Debug, Serialize, Deserialize)]
struct Journal {
    pid: u32,
    /// `(staged, destination)` file names inside the directory.
    renames: Vec<(String, String)>,
}

/// The directory's lock, held while it lives.
struct Lock(#[allow(dead_code)] File);

fn lock(dir: &Path) -> Result<Lock, SetError> {
    let f = File::open(dir).map_err(io_err(format!("cannot open {}", dir.display())))?;
    match f.try_lock() {
        Ok(()) => Ok(Lock(f)),
        Err(fs::TryLockError::WouldBlock) => Err(SetError::Busy(dir.to_path_buf())),
        Err(fs::TryLockError::Error(e)) => Err(io_err(format!("cannot lock {}", dir.display()))(e)),
    }
}

/// A staged file's name: hidden, with the process and a counter, as `io` stages them.
fn is_staged(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp-")
}

/// Make the renames inside `dir` durable.
fn sync_dir(dir: &Path) -> Result<(), SetError> {
    // A directory opened read-only can be synced on Unix; elsewhere this is a no-op.
    #[cfg(unix)]
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io_err(format!("cannot sync {}", dir.display())))?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Finish or discard what an interrupted run left in `dir` (the lock held).
fn recover_locked(dir: &Path) -> Result<Option<Recovery>, SetError> {
    let journal = dir.join(JOURNAL);
    let mut outcome = None;
    if journal.exists() {
        let text = fs::read_to_string(&journal)
            .map_err(io_err(format!("cannot read {}", journal.display())))?;
        let j: Journal = serde_json::from_str(&text).map_err(|e| SetError::Io {
            what: format!(
                "{} is not a seekbench journal; remove it by hand",
                journal.display()
            ),
            source: io::Error::other(e),
        })?;
        let mut renamed = 0;
        for (staged, dest) in &j.renames {
            let from = dir.join(staged);
            if from.exists() {
                fs::rename(&from, dir.join(dest))
                    .map_err(io_err(format!("cannot move {} into place", from.display())))?;
                renamed += 1;
            }
        }
        sync_dir(dir)?;
        fs::remove_file(&journal)
            .map_err(io_err(format!("cannot remove {}", journal.display())))?;
        outcome = Some(Recovery::Completed {
            pid: j.pid,
            renamed,
        });
    }
    let mut removed = 0;
    for entry in fs::read_dir(dir).map_err(io_err(format!("cannot list {}", dir.display())))? {
        let entry = entry.map_err(io_err(format!("cannot list {}", dir.display())))?;
        if entry.file_name().to_str().is_some_and(is_staged) && entry.path().is_file() {
            fs::remove_file(entry.path())
                .map_err(io_err(format!("cannot remove {}", entry.path().display())))?;
            removed += 1;
        }
    }
    if outcome.is_none() && removed > 0 {
        outcome = Some(Recovery::Discarded { removed });
    }
    Ok(outcome)
}

/// Finish or discard what an interrupted write left in `dir`, under its lock. A missing
/// directory has nothing to recover.
pub fn recover(dir: &Path) -> Result<Option<Recovery>, SetError> {
    if !dir.is_dir() {
        return Ok(None);
    }
    let _lock = lock(dir)?;
    recover_locked(dir)
}

/// Test support: `SEEKBENCH_FAULT=set-abort-after-stage:N` or `set-abort-after-rename:N`
/// aborts the process (as a `kill -9` would) after the N-th file staged or renamed.
fn fault(phase: &str, done: usize) {
    let Some(v) = std::env::var_os("SEEKBENCH_FAULT") else {
        return;
    };
    let v = v.to_string_lossy();
    let Some(n) = v
        .strip_prefix("set-abort-after-")
        .and_then(|rest| rest.strip_prefix(phase))
        .and_then(|rest| rest.strip_prefix(':'))
        .and_then(|n| n.parse::<usize>().ok())
    else {
        return;
    };
    if n == done {
        std::process::abort();
    }
}

/// Replace the files `(name, bytes)` of `dir` as one set (see the module's protocol).
/// Returns what an earlier interrupted write had left, if anything.
pub fn replace(dir: &Path, items: &[(String, Vec<u8>)]) -> Result<Option<Recovery>, SetError> {
    fs::create_dir_all(dir).map_err(io_err(format!("cannot create {}", dir.display())))?;
    let _lock = lock(dir)?;
    let recovered = recover_locked(dir)?;
    for (name, _) in items {
        let dest = dir.join(name);
        if fs::symlink_metadata(&dest).is_ok_and(|m| !m.is_file()) {
            return Err(SetError::InTheWay(dest));
        }
    }
    let mut staged: Vec<PathBuf> = Vec::with_capacity(items.len());
    let discard = |staged: &[PathBuf]| {
        for s in staged {
            let _ = fs::remove_file(s);
        }
    };
    for (name, bytes) in items {
        match super::stage(&dir.join(name), bytes) {
            Ok(tmp) => staged.push(tmp),
            Err(e) => {
                discard(&staged);
                return Err(io_err(format!("cannot write {}", dir.join(name).display()))(e));
            }
        }
        fault("stage", staged.len());
    }
    let file_name = |p: &Path| {
        p.file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    };
    let journal = Journal {
        pid: std::process::id(),
        renames: staged
            .iter()
            .zip(items)
            .map(|(s, (name, _))| (file_name(s), name.clone()))
            .collect(),
    };
    let text = serde_json::to_vec(&journal).map_err(|e| SetError::Io {
        what: "cannot encode the journal".into(),
        source: io::Error::other(e),
    })?;
    if let Err(e) = super::write_atomic(&dir.join(JOURNAL), &text)
        .and_then(|()| File::open(dir).and_then(|d| d.sync_all()))
    {
        discard(&staged);
        let _ = fs::remove_file(dir.join(JOURNAL));
        return Err(io_err("cannot commit the set")(e));
    }
    // Committed: from here on an interruption is completed by the next run.
    for (i, (tmp, (name, _))) in staged.iter().zip(items).enumerate() {
        fs::rename(tmp, dir.join(name)).map_err(io_err(format!(
            "cannot move {} into place (the next run completes the set)",
            dir.join(name).display()
        )))?;
        fault("rename", i + 1);
    }
    sync_dir(dir)?;
    fs::remove_file(dir.join(JOURNAL)).map_err(io_err("cannot remove the journal"))?;
    Ok(recovered)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seekbench-set-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn set(v: &str) -> Vec<(String, Vec<u8>)> {
        ["a.json", "b.json", "c.json"]
            .iter()
            .map(|n| ((*n).to_string(), v.as_bytes().to_vec()))
            .collect()
    }

    fn contents(d: &Path) -> Vec<String> {
        ["a.json", "b.json", "c.json"]
            .iter()
            .map(|n| fs::read_to_string(d.join(n)).unwrap_or_default())
            .collect()
    }

    #[test]
    fn a_set_is_replaced_whole() {
        let d = scratch("whole");
        assert_eq!(replace(&d, &set("1")).unwrap(), None);
        assert_eq!(replace(&d, &set("2")).unwrap(), None);
        assert_eq!(contents(&d), ["2", "2", "2"]);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 3, "nothing else is left");
    }

    #[test]
    fn a_destination_in_the_way_leaves_the_old_set() {
        let d = scratch("way");
        replace(&d, &set("1")).unwrap();
        fs::remove_file(d.join("c.json")).unwrap();
        fs::create_dir(d.join("c.json")).unwrap();
        let e = replace(&d, &set("2")).unwrap_err();
        assert!(matches!(e, SetError::InTheWay(_)), "{e}");
        assert_eq!(&contents(&d)[..2], ["1", "1"]);
    }

    #[test]
    fn staged_files_without_a_journal_are_discarded() {
        let d = scratch("discard");
        replace(&d, &set("1")).unwrap();
        // What a run killed while staging leaves: two staged files, no journal.
        fs::write(d.join(".a.json.tmp-1-0"), "2").unwrap();
        fs::write(d.join(".b.json.tmp-1-1"), "2").unwrap();
        assert_eq!(
            recover(&d).unwrap(),
            Some(Recovery::Discarded { removed: 2 })
        );
        assert_eq!(contents(&d), ["1", "1", "1"]);
        assert_eq!(recover(&d).unwrap(), None, "nothing left to do");
    }

    #[test]
    fn a_committed_journal_is_completed() {
        let d = scratch("complete");
        replace(&d, &set("1")).unwrap();
        // What a run killed after its first rename leaves: the journal, two staged files.
        fs::write(d.join("a.json"), "2").unwrap();
        fs::write(d.join(".b.json.tmp-7-1"), "2").unwrap();
        fs::write(d.join(".c.json.tmp-7-2"), "2").unwrap();
        let j = Journal {
            pid: 7,
            renames: vec![
                (".a.json.tmp-7-0".into(), "a.json".into()),
                (".b.json.tmp-7-1".into(), "b.json".into()),
                (".c.json.tmp-7-2".into(), "c.json".into()),
            ],
        };
        fs::write(d.join(JOURNAL), serde_json::to_vec(&j).unwrap()).unwrap();
        assert_eq!(
            recover(&d).unwrap(),
            Some(Recovery::Completed { pid: 7, renamed: 2 })
        );
        assert_eq!(contents(&d), ["2", "2", "2"]);
        assert!(!d.join(JOURNAL).exists());
    }

    #[test]
    fn a_held_lock_is_reported_busy() {
        let d = scratch("busy");
        let held = lock(&d).unwrap();
        let e = replace(&d, &set("1")).unwrap_err();
        assert!(matches!(e, SetError::Busy(_)), "{e}");
        assert!(e.to_string().contains("another seekbench"), "{e}");
        drop(held);
        replace(&d, &set("1")).unwrap();
    }
}
