//! Hostile-input support shared by the fuzz target (`fuzz/`) and the property tests:
//! byte-driven structural mutations of presets, and the one entry point both exercise.

use crate::inverse::Arch;

/// Apply byte-driven edits to a shipped preset: replace a number, cut a span, duplicate a
/// span, flip a character.
pub fn mutate(base: &str, ops: &[u8]) -> String {
    let mut s: Vec<u8> = base.as_bytes().to_vec();
    for chunk in ops.chunks(4) {
        if s.is_empty() {
            break;
        }
        let [op, a, b, c] = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
            *chunk.get(3).unwrap_or(&0),
        ];
        let pos = (usize::from(a) << 8 | usize::from(b)) % s.len();
        match op % 5 {
            0 => {
                // Replace the number at or after pos with a hostile one.
                const VALUES: [&str; 12] = [
                    "0.0",
                    "-1.0",
                    "1e308",
                    "-1e-308",
                    "NaN",
                    "inf",
                    "1e12",
                    "1e-12",
                    "0.999999999",
                    "1.0",
                    "40000.0",
                    "123456789",
                ];
                if let Some(start) = s[pos..]
                    .iter()
                    .position(u8::is_ascii_digit)
                    .map(|i| pos + i)
                {
                    let end = s[start..]
                        .iter()
                        .position(|ch| {
                            !(ch.is_ascii_digit() || *ch == b'.' || *ch == b'e' || *ch == b'-')
                        })
                        .map_or(s.len(), |i| start + i);
                    let v = VALUES[usize::from(c) % VALUES.len()].as_bytes();
                    s.splice(start..end, v.iter().copied());
                }
            }
            1 => {
                let end = (pos + usize::from(c)).min(s.len());
                s.drain(pos..end);
            }
            2 => {
                let end = (pos + usize::from(c) % 64).min(s.len());
                let piece: Vec<u8> = s[pos..end].to_vec();
                s.splice(pos..pos, piece);
            }
            3 => s[pos] = c,
            _ => {
                const TOKENS: [&str; 8] = [
                    "(",
                    ")",
                    "[",
                    "]",
                    ",",
                    ":",
                    "Nominal",
                    "Mode(hz: 1.0, zeta: 0.1)",
                ];
                let t = TOKENS[usize::from(c) % TOKENS.len()].as_bytes();
                s.splice(pos..pos, t.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

/// Decode a fuzz input: the first byte chooses raw text (even) or a mutation of a shipped
/// preset (odd, the preset chosen by the byte); the rest is the text or the edits.
pub fn decode(data: &[u8]) -> Option<String> {
    let (&mode, rest) = data.split_first()?;
    Some(if mode % 2 == 0 {
        String::from_utf8_lossy(rest).into_owned()
    } else {
        let (_, base) = super::BUILTIN[usize::from(mode / 2) % super::BUILTIN.len()];
        mutate(base, rest)
    })
}

/// Parse, validate, and when that succeeds run one seek of each architecture on the first
/// case at the sweep's most aggressive value. Returns the load error, if any.
pub fn exercise(text: &str) -> Result<(), super::PresetError> {
    let study = super::load_str(text)?;
    let v = *study.sweep_values().last().unwrap_or(&1.0);
    for arch in Arch::ALL {
        let _ = study.seek(0, arch, v);
    }
    Ok(())
}
