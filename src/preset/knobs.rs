//! Knobs: every number a bench file writes, found in its RON text with the path of the
//! field it belongs to (`compensator.gain`, `nominal.modes[0].hz`), turned in steps that
//! suit its scale and written back into the text in place — comments, layout and every
//! other character kept — so the tuned text loads, validates and saves as the file would.

use std::{
    ops::Range,
    path::{Path, PathBuf},
};

/// One number of a bench's text.
#[derive(Debug, Clone, PartialEq)]
pub struct Knob {
    /// The field's path, as the file's errors name it (`cases[1].plant.hz`).
    pub name: String,
    /// Where the literal is in the text (bytes).
    pub span: Range<usize>,
    /// Its value.
    pub value: f64,
    /// Written without a fraction or exponent: turned in whole steps.
    pub integer: bool,
}

/// How far a turn goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// A step down (1 % of the value; 1 for an integer).
    Down,
    /// A step up.
    Up,
    /// A tenth of a step down (0.1 %; 1 for an integer).
    FineDown,
    /// A tenth of a step up.
    FineUp,
}

impl Knob {
    /// The value after `turn`: relative steps (1 %, or 0.1 % fine) rounded to six
    /// significant digits, so that a value keeps a short spelling; whole steps for an
    /// integer; from zero, steps of 0.01 (0.001 fine).
    pub fn turned(&self, turn: Turn) -> f64 {
        let sign = match turn {
            Turn::Down | Turn::FineDown => -1.0,
            Turn::Up | Turn::FineUp => 1.0,
        };
        if self.integer {
            return self.value + sign;
        }
        let fine = matches!(turn, Turn::FineDown | Turn::FineUp);
        let v = self.value;
        if v == 0.0 {
            return sign * if fine { 1e-3 } else { 1e-2 };
        }
        let step = if fine { 1e-3 } else { 1e-2 };
        round_significant(v + sign * step * v.abs(), 6)
    }

    /// The literal to write for `value`: an integer for an integer knob, else the
    /// shortest spelling that reads back as the same `f64`, with a fraction so that RON
    /// reads a float.
    pub fn literal(&self, value: f64) -> String {
        if self.integer && value.fract() == 0.0 && value.abs() < 9e15 {
            return format!("{}", value as i64);
        }
        let s = format!("{value}");
        if s.contains(['.', 'e', 'E']) || !value.is_finite() {
            s
        } else {
            format!("{s}.0")
        }
    }
}

/// `x` rounded to `digits` significant digits.
fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    let rounded = (x * scale).round() / scale;
    // Through the decimal spelling, so the value is the one its literal reads back as.
    format!("{rounded:.*e}", (digits - 1) as usize)
        .parse()
        .unwrap_or(rounded)
}

/// `text` with `knob`'s literal replaced by `value`'s (see [`Knob::literal`]).
pub fn with_value(text: &str, knob: &Knob, value: f64) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    out.push_str(&text[..knob.span.start]);
    out.push_str(&knob.literal(value));
    out.push_str(&text[knob.span.end..]);
    out
}

/// Write `text` as a new bench file in `dir`, named `<stem>-tuned.ron` (or
/// `<stem>-tuned-2.ron`, …: the first name not taken), atomically — the text goes to a
/// temporary file first, which is then linked under the new name, an operation that
/// fails rather than replace a file — so an existing file is never overwritten and a
/// reader never sees half a file. Returns the path written.
///
/// Errors: the directory cannot be written.
pub fn write_new(dir: &Path, stem: &str, text: &str) -> std::io::Result<PathBuf> {
    use std::io::{ErrorKind, Write};
    let tmp = dir.join(format!(".{stem}-tuned.{}.tmp", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
    }
    let result = (1..10_000)
        .map(|n| {
            dir.join(if n == 1 {
                format!("{stem}-tuned.ron")
            } else {
                format!("{stem}-tuned-{n}.ron")
            })
        })
        .find_map(|path| match std::fs::hard_link(&tmp, &path) {
            Ok(()) => Some(Ok(path)),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => None,
            Err(e) => Some(Err(e)),
        })
        .unwrap_or_else(|| Err(std::io::Error::other("every tuned name is taken")));
    let _ = std::fs::remove_file(&tmp);
    result
}

/// One open `(` or `[` of the text: how the numbers inside it are named.
struct Frame {
    /// The path up to this frame (`nominal.modes[0]`).
    path: String,
    /// A list (`[`): its elements are named by index.
    list: bool,
    /// A wrapper that adds nothing to the path (`Some(…)`).
    transparent: bool,
    /// The field being written (`key:` seen), in a struct.
    key: Option<String>,
    /// Elements (or positional fields) before the current one.
    index: usize,
}

impl Frame {
    /// The path of the value being written in this frame.
    fn child(&self) -> String {
        if self.transparent {
            return self.path.clone();
        }
        let join = |p: &str, k: &str| {
            if p.is_empty() {
                k.to_string()
            } else {
                format!("{p}.{k}")
            }
        };
        match (&self.key, self.list) {
            (_, true) => format!("{}[{}]", self.path, self.index),
            (Some(k), false) => join(&self.path, k),
            (None, false) => join(&self.path, &self.index.to_string()),
        }
    }
}

/// Every number literal of `text` with its field's path, in text order. Comments and
/// strings are skipped; the outermost struct (`Bench(…)`) names nothing. Text RON would
/// not parse gives whatever numbers stand where they could be read (the caller validates
/// the text itself).
pub fn knobs(text: &str) -> Vec<Knob> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    let mut last_ident: Option<(String, usize)> = None;
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = skip_block_comment(b, i);
                continue;
            }
            b'"' => {
                i = skip_string(b, i);
                last_ident = None;
                continue;
            }
            b'r' if matches!(b.get(i + 1), Some(b'"' | b'#')) => {
                i = skip_raw_string(b, i);
                last_ident = None;
                continue;
            }
            b'(' | b'[' => {
                let transparent =
                    c == b'(' && last_ident.as_ref().is_some_and(|(s, _)| s == "Some");
                let path = stack.last().map_or_else(String::new, Frame::child);
                stack.push(Frame {
                    path,
                    list: c == b'[',
                    transparent,
                    key: None,
                    index: 0,
                });
                last_ident = None;
            }
            b')' | b']' => {
                stack.pop();
                last_ident = None;
            }
            b',' => {
                if let Some(f) = stack.last_mut() {
                    f.index += 1;
                    f.key = None;
                }
                last_ident = None;
            }
            b':' => {
                if let (Some(f), Some((name, _))) = (stack.last_mut(), last_ident.take()) {
                    f.key = Some(name);
                }
            }
            _ if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                last_ident = Some((text[start..i].to_string(), start));
                continue;
            }
            _ if c.is_ascii_digit()
                || ((c == b'-' || c == b'+' || c == b'.')
                    && b.get(i + 1)
                        .is_some_and(|d| d.is_ascii_digit() || *d == b'.')) =>
            {
                let (end, integer) = number_end(b, i);
                if let (Some(f), Ok(value)) = (stack.last(), text[i..end].parse::<f64>())
                    && (stack.len() > 1 || f.key.is_some())
                {
                    out.push(Knob {
                        name: f.child(),
                        span: i..end,
                        value,
                        integer,
                    });
                }
                i = end;
                last_ident = None;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The end of the number starting at `i`, and whether it is written as an integer.
fn number_end(b: &[u8], mut i: usize) -> (usize, bool) {
    let mut integer = true;
    if matches!(b[i], b'-' | b'+') {
        i += 1;
    }
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'_') {
        i += 1;
    }
    if i < b.len() && b[i] == b'.' {
        integer = false;
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
    }
    if i < b.len() && matches!(b[i], b'e' | b'E') {
        let mut j = i + 1;
        if j < b.len() && matches!(b[j], b'-' | b'+') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            integer = false;
            i = j;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
    }
    (i, integer)
}

fn skip_block_comment(b: &[u8], mut i: usize) -> usize {
    // RON's block comments nest.
    let mut depth = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            depth += 1;
            i += 2;
        } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    i
}

fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

fn skip_raw_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    let mut hashes = 0;
    while i < b.len() && b[i] == b'#' {
        hashes += 1;
        i += 1;
    }
    if i >= b.len() || b[i] != b'"' {
        return i;
    }
    i += 1;
    while i < b.len() {
        if b[i] == b'"'
            && b[i + 1..]
                .iter()
                .take(hashes)
                .filter(|&&h| h == b'#')
                .count()
                == hashes
        {
            return i + 1 + hashes;
        }
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::{BUILTIN, load_str};

    fn disk_drive() -> &'static str {
        BUILTIN
            .iter()
            .find(|(id, _)| *id == "disk-drive")
            .map(|(_, t)| *t)
            .unwrap()
    }

    fn knob<'a>(all: &'a [Knob], name: &str) -> &'a Knob {
        all.iter().find(|k| k.name == name).unwrap_or_else(|| {
            panic!(
                "no knob {name} in {:?}",
                all.iter().map(|k| &k.name).collect::<Vec<_>>()
            )
        })
    }

    #[test]
    fn the_disk_drives_numbers_are_named_by_their_fields() {
        let all = knobs(disk_drive());
        assert_eq!(knob(&all, "sample_rate_hz").value, 15000.0);
        assert_eq!(knob(&all, "nominal.delay").value, 2.0);
        assert!(knob(&all, "nominal.delay").integer);
        assert_eq!(knob(&all, "nominal.zeros[0].0").value, -0.911);
        assert_eq!(knob(&all, "nominal.zeros[0].1").value, 0.556);
        assert_eq!(knob(&all, "nominal.modes[0].hz").value, 90.0);
        assert_eq!(knob(&all, "nominal.modes[1].zeta").value, 0.10);
        assert_eq!(knob(&all, "compensator.gain").value, 277.7);
        assert_eq!(knob(&all, "compensator.zeros_hz[2]").value, 693.1);
        assert_eq!(knob(&all, "trajectory.distance").value, 1.0);
        assert_eq!(knob(&all, "sweep.to").value, 1.0);
        assert_eq!(knob(&all, "cases[1].plant.hz").value, 40.0);
        assert_eq!(knob(&all, "actuator_limit").value, 64.0);
        // Every knob's span is its literal, and nothing in a comment or a string is one
        // (the comments name 45°, 8 dB, 3.5 kHz, 64.35 …).
        for k in &all {
            let lit = &disk_drive()[k.span.clone()];
            assert_eq!(lit.parse::<f64>().unwrap(), k.value, "{}", k.name);
        }
        assert!(
            !all.iter().any(|k| k.value == 64.35 || k.value == 45.0),
            "{all:?}"
        );
    }

    #[test]
    fn a_turned_knob_is_written_in_place_and_loads_with_the_new_value() {
        let text = disk_drive();
        let all = knobs(text);
        let gain = knob(&all, "compensator.gain");
        let v = gain.turned(Turn::Up);
        assert_eq!(v, 280.477);
        let tuned = with_value(text, gain, v);
        // Only the literal changed: the comments and layout are the file's.
        assert_eq!(tuned.replace("280.477", "277.7"), text);
        let (a, b) = (load_str(text).unwrap(), load_str(&tuned).unwrap());
        let ratio = b.design().compensator().expect("a loop").gain
            / a.design().compensator().expect("a loop").gain;
        assert!((ratio - 280.477 / 277.7).abs() < 1e-12, "{ratio}");
        // And the tuned text's knobs are the same fields, one value moved.
        let again = knobs(&tuned);
        assert_eq!(again.len(), all.len());
        assert_eq!(knob(&again, "compensator.gain").value, 280.477);
    }

    #[test]
    fn steps_suit_the_scale_and_integers_step_by_one() {
        let k = |value: f64, integer: bool| Knob {
            name: "x".into(),
            span: 0..1,
            value,
            integer,
        };
        assert_eq!(k(90.0, false).turned(Turn::Down), 89.1);
        assert_eq!(k(90.0, false).turned(Turn::FineUp), 90.09);
        assert_eq!(k(0.3, false).turned(Turn::Up), 0.303);
        assert_eq!(k(-0.911, false).turned(Turn::Up), -0.90189);
        assert_eq!(k(0.0, false).turned(Turn::Up), 0.01);
        assert_eq!(k(2.0, true).turned(Turn::FineDown), 1.0);
        assert_eq!(k(2.0, true).literal(3.0), "3");
        assert_eq!(k(2.0, false).literal(3.0), "3.0");
        assert_eq!(k(2.0, false).literal(2.5e-7), "0.00000025");
    }

    #[test]
    fn a_tuned_bench_is_written_under_a_new_name_and_never_over_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let first = write_new(dir.path(), "disk-drive", "one").unwrap();
        assert_eq!(first, dir.path().join("disk-drive-tuned.ron"));
        let second = write_new(dir.path(), "disk-drive", "two").unwrap();
        assert_eq!(second, dir.path().join("disk-drive-tuned-2.ron"));
        assert_eq!(std::fs::read_to_string(&first).unwrap(), "one");
        assert_eq!(std::fs::read_to_string(&second).unwrap(), "two");
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        // A directory that cannot be written says so.
        assert!(write_new(&dir.path().join("missing"), "x", "t").is_err());
    }

    #[test]
    fn comments_strings_and_some_do_not_confuse_the_names() {
        let text = r#"Bench(
            name: "a 3.5 kHz (test), [x]", // 1.5 here is a comment
            /* 2.0 /* nested 3.0 */ still 4.0 */
            limit: Some(30.0),
            list: [(a: 1, b: -2e3), (a: 3, b: .5)],
        )"#;
        let all = knobs(text);
        let names: Vec<(&str, f64)> = all.iter().map(|k| (k.name.as_str(), k.value)).collect();
        assert_eq!(
            names,
            [
                ("limit", 30.0),
                ("list[0].a", 1.0),
                ("list[0].b", -2000.0),
                ("list[1].a", 3.0),
                ("list[1].b", 0.5)
            ]
        );
    }
}
