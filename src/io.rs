//! Writing files so that nothing is ever half-written or overwritten by accident.
//!
//! Everything is first written to a temporary file in the destination directory, flushed
//! and synced, then moved into place: `write_atomic` replaces (goldens), `write_new`
//! refuses to replace (exports: a hard link is created atomically and fails if the name
//! exists, so a race can never clobber a file).

use std::{
    fs::{self, File, OpenOptions},
    io::{self, Write},
    path::{Path, PathBuf},
    sync::atomic::{AtomicU64, Ordering},
};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn plain(f: File) -> Box<dyn Write> {
    Box::new(io::BufWriter::new(f))
}

fn temp_path(dest: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = dest
        .file_name()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy().into_owned());
    dest.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Write through `write` into a fresh temporary file next to `dest`, the file wrapped by
/// `wrap` (buffering, or a test's failing writer).
fn write_temp(
    dest: &Path,
    wrap: fn(File) -> Box<dyn Write>,
    write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>,
) -> io::Result<PathBuf> {
    let tmp = temp_path(dest);
    let result = (|| {
        let f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        let sync = f.try_clone()?;
        let mut w = wrap(f);
        write(&mut w)?;
        w.flush()?;
        drop(w);
        sync.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Replace `dest` atomically with `bytes`.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = write_temp(dest, plain, &mut |w| w.write_all(bytes))?;
    fs::rename(&tmp, dest).inspect_err(|_| {
        let _ = fs::remove_file(&tmp);
    })
}

/// Create `dest` with what `write` produces, atomically, failing with
/// `AlreadyExists` rather than replacing an existing file. If `write` fails part-way,
/// nothing is left on disk.
pub fn write_new(
    dest: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    write_new_via(dest, plain, write)
}

/// [`write_new`] with the file wrapped by `wrap` before `write` sees it.
pub fn write_new_via(
    dest: &Path,
    wrap: fn(File) -> Box<dyn Write>,
    write: &mut dyn FnMut(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = write_temp(dest, wrap, write)?;
    let linked = fs::hard_link(&tmp, dest);
    let _ = fs::remove_file(&tmp);
    linked
}

/// The first of `stem.ext`, `stem-2.ext`, `stem-3.ext`, … in `dir` that does not exist.
pub fn fresh_name(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    let first = dir.join(format!("{stem}.{ext}"));
    if !first.exists() {
        return first;
    }
    (2..100_000)
        .map(|i| dir.join(format!("{stem}-{i}.{ext}")))
        .find(|p| !p.exists())
        .unwrap_or(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seekbench-io-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn write_new_never_overwrites() {
        let d = scratch_dir("new");
        let p = d.join("a.csv");
        write_new(&p, &mut |w| w.write_all(b"one")).unwrap();
        let e = write_new(&p, &mut |w| w.write_all(b"two")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert_eq!(fs::read_to_string(&p).unwrap(), "one");
        assert_eq!(
            fs::read_dir(&d).unwrap().count(),
            1,
            "no temporary left behind"
        );
        assert_eq!(fresh_name(&d, "a", "csv"), d.join("a-2.csv"));
    }

    #[test]
    fn a_writer_failing_part_way_leaves_nothing() {
        let d = scratch_dir("fail");
        let p = d.join("b.csv");
        let e = write_new(&p, &mut |w| {
            w.write_all(b"half a file")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
    }

    #[test]
    fn write_atomic_replaces() {
        let d = scratch_dir("atomic");
        let p = d.join("g.json");
        write_atomic(&p, b"1").unwrap();
        write_atomic(&p, b"2").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "2");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
    }
}
