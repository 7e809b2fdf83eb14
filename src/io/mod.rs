//! Files in and out, so that nothing is half-written, overwritten by accident, or read
//! without a bound.
//!
//! Everything is first written to a temporary file in the destination directory, flushed
//! and synced, then moved into place: `write_atomic` replaces one file, [`set::replace`]
//! replaces a set as one, through a journal (goldens), `write_new` refuses to
//! replace (exports: a hard link is created atomically and fails if the name exists, so a
//! race can never clobber a file). `read_regular` reads only regular files, and never
//! more than its limit, so `/dev/zero` or a FIFO cannot fill memory or hang a run.

use std::{
    fs::{self, File, OpenOptions},
    io::{self, Write},
    path::{Path, PathBuf},
    sync::atomic::{AtomicU64, Ordering},
};

pub mod set;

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

/// Stage `bytes` next to `dest` under a fresh hidden name, synced; the caller moves it.
pub fn stage(dest: &Path, bytes: &[u8]) -> io::Result<PathBuf> {
    write_temp(dest, plain, &mut |w| w.write_all(bytes))
}

/// Why a file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// It is not a regular file (a directory, FIFO, device or socket).
    #[error("is not a regular file ({0}); give a file")]
    NotRegular(&'static str),
    /// It is larger than the limit.
    #[error("is larger than the limit of {0} bytes")]
    TooLarge(u64),
    /// It is not UTF-8 text.
    #[error("is not UTF-8 text (first bad byte at offset {0})")]
    NotText(usize),
    /// The system refused.
    #[error("cannot read: {0}")]
    Io(#[from] io::Error),
}

fn kind_of(meta: &fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_symlink() {
        "a symbolic link"
    } else {
        special_kind(t)
    }
}

#[cfg(unix)]
fn special_kind(t: fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: fs::FileType) -> &'static str {
    "a special file"
}

/// Read a regular file as text, never more than `limit` bytes. The file is opened
/// without blocking on a FIFO (its type is checked before it is opened), and read with a
/// hard cap of `limit + 1` bytes, so a file that grows while it is read is refused too.
pub fn read_regular(path: &Path, limit: u64) -> Result<String, ReadError> {
    use std::io::Read;
    let meta = fs::metadata(path)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(kind_of(&meta)));
    }
    let f = open_nonblocking(path)?;
    if !f.metadata()?.is_file() {
        return Err(ReadError::NotRegular("a special file"));
    }
    let mut bytes = Vec::new();
    f.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge(limit));
    }
    String::from_utf8(bytes).map_err(|e| ReadError::NotText(e.utf8_error().valid_up_to()))
}

/// Open for reading without blocking, should the path have been replaced by a FIFO
/// since its type was checked (opening a FIFO blocks until a writer appears).
#[cfg(unix)]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    File::open(path)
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
    fn only_regular_files_are_read_and_never_past_the_limit() {
        let d = scratch_dir("read");
        let p = d.join("x.ron");
        fs::write(&p, "12345").unwrap();
        assert_eq!(read_regular(&p, 5).unwrap(), "12345");
        assert!(matches!(read_regular(&p, 4), Err(ReadError::TooLarge(4))));
        assert!(matches!(
            read_regular(&d, 4),
            Err(ReadError::NotRegular("a directory"))
        ));
        #[cfg(unix)]
        assert!(matches!(
            read_regular(Path::new("/dev/zero"), 4),
            Err(ReadError::NotRegular("a device"))
        ));
        fs::write(&p, [0x66, 0xff]).unwrap();
        assert!(matches!(read_regular(&p, 4), Err(ReadError::NotText(1))));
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
