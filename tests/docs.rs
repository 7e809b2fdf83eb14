//! Every command output pasted in the README and docs is rerun here and must match.
//!
//! A pasted block is announced by a marker line just before its fence:
//!
//! ```text
//! <!-- output: --batch disk-drive --method all -->
//! <!-- output, excerpt: --batch disk-drive -->
//! ```
//!
//! An excerpt is as many lines as the block has, from the first output line equal to the
//! block's first line. The arguments are those of `seekbench` (single quotes group words). With
//! `SEEKBENCH_DOCS=bless` the blocks are rewritten from the commands instead of checked.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::{fs, path::PathBuf, process::Command};

/// One pasted block: the file, the line of its marker, its command and its text.
struct Block {
    args: Vec<String>,
    excerpt: bool,
    /// Line indices of the block's text (between the fences).
    body: std::ops::Range<usize>,
}

fn split_args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in s.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

fn blocks(lines: &[&str]) -> Vec<Block> {
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = line.trim().strip_prefix("<!-- output") else {
            continue;
        };
        let rest = rest.strip_suffix("-->").expect("marker ends with -->");
        let (spec, args) = rest.split_once(':').expect("marker has a ':'");
        let excerpt = match spec.trim() {
            "" => false,
            ", excerpt" => true,
            other => panic!("unknown marker {other:?}"),
        };
        assert!(lines[i + 1].starts_with("```"), "marker not before a fence");
        let end = (i + 2..lines.len())
            .find(|&j| lines[j].starts_with("```"))
            .expect("closing fence");
        out.push(Block {
            args: split_args(args),
            excerpt,
            body: i + 2..end,
        });
    }
    out
}

fn run(args: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(args)
        .output()
        .expect("run seekbench");
    assert!(out.status.success(), "seekbench {args:?}: {:?}", out.status);
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

#[test]
fn pasted_outputs_are_what_the_commands_print() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let bless = std::env::var("SEEKBENCH_DOCS").is_ok_and(|v| v == "bless");
    let mut checked = 0;
    let mut stale = Vec::new();
    for file in files {
        let text = fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let found = blocks(&lines);
        if found.is_empty() {
            continue;
        }
        let mut new: Vec<String> = Vec::new();
        let mut at = 0;
        for b in &found {
            let printed = run(&b.args);
            let mut want: Vec<&str> = printed.lines().collect();
            let have = &lines[b.body.clone()];
            if b.excerpt {
                let first = have.first().expect("an excerpt is not empty");
                let from = want.iter().position(|l| l == first).unwrap_or_else(|| {
                    panic!("{}: {first:?} is not in the output", file.display())
                });
                want = want[from..(from + have.len()).min(want.len())].to_vec();
            }
            if have != want.as_slice() {
                stale.push(format!(
                    "{} line {}: {:?}",
                    file.display(),
                    b.body.start,
                    b.args
                ));
            }
            new.extend(lines[at..b.body.start].iter().map(|s| (*s).to_string()));
            new.extend(want.iter().map(|s| (*s).to_string()));
            at = b.body.end;
            checked += 1;
        }
        new.extend(lines[at..].iter().map(|s| (*s).to_string()));
        if bless {
            fs::write(&file, new.join("\n") + "\n").unwrap();
        }
    }
    assert!(checked >= 3, "only {checked} pasted outputs found");
    assert!(
        bless || stale.is_empty(),
        "pasted output differs from the command (rerun with SEEKBENCH_DOCS=bless):\n{}",
        stale.join("\n")
    );
}

#[test]
fn markers_parse_quoted_arguments() {
    assert_eq!(
        split_args(" --batch disk-drive --freq 'low-frequency error' --hz 1000 "),
        [
            "--batch",
            "disk-drive",
            "--freq",
            "low-frequency error",
            "--hz",
            "1000"
        ]
    );
}

/// The README's key table names every key of the keymap, by the label help shows.
#[cfg(feature = "tui")]
#[test]
fn the_readme_key_table_lists_every_key() {
    let readme =
        fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let table: String = readme
        .lines()
        .skip_while(|l| !l.starts_with("| key | does |"))
        .take_while(|l| l.starts_with('|'))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(!table.is_empty(), "README has no key table");
    let missing: Vec<&str> = seekbench::tui::keymap::KEYMAP
        .iter()
        .map(|b| b.label)
        .filter(|l| {
            // `1`–`8` names the eight screen keys.
            !(table.contains(&format!("`{l}`"))
                || ["1", "2", "3", "4", "5", "6", "7", "8"].contains(l)
                    && table.contains("`1`–`8`"))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "keys missing from the README's table: {missing:?}"
    );
}
