//! Hostile input and faults, round two: every quantity bounded where it is read, every
//! exit code honest. One test per item of the list the bench was tried with; each
//! asserts the exit code and the message, or the absence of NaN, inf and -0 in every
//! format. Special files are made in a temporary directory.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::{
    fs,
    io::{BufRead, BufReader},
    path::PathBuf,
    process::{Command, Stdio},
    time::{Duration, Instant},
};

#[path = "support/cli.rs"]
mod cli;
use cli::*;

const POP: &str = "draws: [ModeHz(mode: 0, hz: Uniform(lo: 40.0, hi: 140.0))],";

fn draws(list: &str) -> String {
    format!("draws: [{list}],")
}

#[test]
fn command_line_methods_are_bounded_as_in_files() {
    for (m, why) in [
        ("preview=18446744073709551615", "from 1 to 4000"),
        ("series=4611686018427387904", "from 1 to 4000"),
        ("preview=100000000", "from 1 to 4000"),
        ("series=100000", "from 1 to 4000"),
        ("series=0", "from 1 to 4000"),
        ("preview=-3", "from 1 to 4000"),
        ("zpetc=5", "ZPETC takes no length"),
        ("zmetc=1", "ZMETC takes no length"),
        ("nonsense", "unknown method"),
    ] {
        refused(&run(&["--batch", "disk-drive", "--method", m]), &[why]);
    }
    // The same lengths are accepted where a file accepts them, for traces too.
    let o = run(&[
        "--batch",
        "disk-drive",
        "--method",
        "series=1000",
        "--trace",
        "nominal",
        "--arch",
        "pi",
        "--td",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(out(&o).contains("series N=1000"));
}

#[test]
fn population_draws_are_bounded() {
    let d = scratch("draws");
    let many_delays = vec!["Delay(min: 40, max: 40)"; 500].join(", ");
    let p = variant(&d, "delays.ron", &[(POP, &draws(&many_delays))]);
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["population.draws", "above the limit of 64"],
    );
    let some_delays = vec!["Delay(min: 0, max: 40)"; 50].join(", ");
    let p = variant(&d, "delays50.ron", &[(POP, &draws(&some_delays))]);
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["population.draws"],
    );
    let two = ["Delay(min: 0, max: 30)"; 2].join(", ");
    let p = variant(&d, "delays2.ron", &[(POP, &draws(&two))]);
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["60 samples of delay in all, above the limit of 40"],
    );
    let resonances =
        vec!["Resonance(hz: Uniform(lo: 100.0, hi: 200.0), zeta: Uniform(lo: 0.1, hi: 0.2))"; 20]
            .join(", ");
    let p = variant(&d, "resonances.ron", &[(POP, &draws(&resonances))]);
    refused(
        &run(&["--batch", p.to_str().unwrap()]),
        &["a member could have order 44", "above the limit of 40"],
    );
    let p = variant(
        &d,
        "fixed-delay.ron",
        &[(POP, &draws("Delay(min: 3, max: 3)"))],
    );
    refused(&run(&["--batch", p.to_str().unwrap()]), &["no spread"]);
}

#[test]
fn distributions_must_be_drawable() {
    let d = scratch("dist");
    for (draw, why) in [
        (
            "Gain(Uniform(lo: -1.7e308, hi: 1.7e308))",
            "population.draws[0].Gain: [-1.7e308, 1.7e308] leaves the meaningful range [1e-6, 1e6]",
        ),
        ("Gain(Uniform(lo: 1.2, hi: 1.2))", "has no spread"),
        (
            "Gain(Normal(mean: 100.0, sd: 0.0, lo: 0.5, hi: 1.5))",
            "population.draws[0].Gain.sd: must be > 0",
        ),
        (
            "Gain(Normal(mean: 100.0, sd: 1.0, lo: 0.5, hi: 1.5))",
            "Gain.mean: must lie inside [lo, hi] = [0.5, 1.5], but is 100",
        ),
        (
            "Gain(Normal(mean: 1.0, sd: 1000.0, lo: 0.5, hi: 1.5))",
            "only 0.04 % of the time",
        ),
        (
            "ModeZeta(mode: 0, zeta: Uniform(lo: 0.1, hi: 1e154))",
            "leaves the meaningful range [0, 1000]",
        ),
        (
            "ModeGain(mode: 0, gain: Uniform(lo: 1.0, hi: 1e300))",
            "leaves the meaningful range",
        ),
    ] {
        let p = variant(&d, "p.ron", &[(POP, &draws(draw))]);
        refused(&run(&["--batch", p.to_str().unwrap()]), &[why]);
    }
}

#[cfg(unix)]
#[test]
fn special_files_are_refused_without_reading_or_blocking() {
    let d = scratch("special");
    let fifo = d.join("fifo.ron");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    for args in [
        vec!["--batch", "/dev/zero"],
        vec!["--batch", fifo.to_str().unwrap()],
    ] {
        let child = Command::new(BIN)
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let o = finishes_within(child, Duration::from_secs(20));
        refused(&o, &["is not a regular file"]);
    }
    // A golden that is a FIFO.
    let g = scratch("special-golden");
    for e in fs::read_dir("tests/golden").unwrap() {
        let e = e.unwrap().path();
        if e.file_name().unwrap() != "disk-drive.json" {
            fs::copy(&e, g.join(e.file_name().unwrap())).unwrap();
        }
    }
    assert!(
        Command::new("mkfifo")
            .arg(g.join("disk-drive.json"))
            .status()
            .unwrap()
            .success()
    );
    let child = Command::new(BIN)
        .args(["--batch", "presets", "--golden", g.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = finishes_within(child, Duration::from_secs(30));
    refused(&o, &["disk-drive.json", "is not a regular file (a FIFO)"]);
    // The bench's start-up reads the same way.
    let child = Command::new(BIN)
        .arg(&fifo)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = finishes_within(child, Duration::from_secs(20));
    refused(&o, &["is not a regular file (a FIFO)"]);
}

#[test]
fn a_run_over_the_work_budget_is_refused_before_it_starts() {
    let d = scratch("budget");
    let text = fs::read_to_string("presets/flexible-arm.ron").unwrap();
    let text = text.trim_end().strip_suffix(')').unwrap().to_string()
        + "    population: (count: 1000, seed: 1, draws: [ModeHz(mode: 1, hz: Uniform(lo: 8.0, hi: 12.0))]),\n)\n";
    let p = d.join("flex.ron");
    fs::write(&p, text).unwrap();
    let t0 = Instant::now();
    let o = run(&["--batch", p.to_str().unwrap(), "--members", "1000000"]);
    refused(
        &o,
        &[
            "multiply-adds",
            "1000000 members",
            "above the budget of 2.50e11",
            "--budget",
        ],
    );
    assert!(
        t0.elapsed() < Duration::from_secs(30),
        "refused before the run, not after"
    );
    // The budget is the user's: lowered, the shipped population is refused too; the
    // estimate names the raise that would let it run.
    let o = run(&["--batch", "disk-drive", "--budget", "1e6"]);
    refused(&o, &["above the budget of 1.00e6"]);
    let e = err(&o);
    let raise = e
        .rsplit("--budget ")
        .next()
        .unwrap()
        .trim()
        .trim_end_matches(')');
    let o = run(&["--batch", "disk-drive", "--budget", raise]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    refused(
        &run(&["--batch", "disk-drive", "--budget", "-1"]),
        &["positive number"],
    );
    refused(
        &run(&["--batch", "disk-drive", "--budget", "inf"]),
        &["positive number"],
    );
}

#[cfg(unix)]
#[test]
fn exit_codes_hold_on_a_full_or_closed_output() {
    let full = || {
        Stdio::from(
            fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
    };
    // An error that cannot be printed still exits 2, never a panic's 101.
    let o = Command::new(BIN)
        .args(["--batch", "nonexistent"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // The bench's start-up error, too (not an abort's 134).
    let o = Command::new(BIN)
        .arg("nonexistent.ron")
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // Output to a full disk is an error, and help that cannot be written is not success.
    let o = Command::new(BIN)
        .args(["--batch", "disk-drive"])
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = Command::new(BIN)
        .arg("--help")
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));

    // Drift against goldens is 1 with the output closed after one line, or full.
    let g = scratch("closed");
    for e in fs::read_dir("tests/golden").unwrap() {
        let e = e.unwrap().path();
        fs::copy(&e, g.join(e.file_name().unwrap())).unwrap();
    }
    let gp = g.join("disk-drive.json");
    let mut v: serde_json::Value = serde_json::from_str(&fs::read_to_string(&gp).unwrap()).unwrap();
    let was = v["cases"][0]["arch"][0]["ta_samples"][0].as_u64().unwrap();
    v["cases"][0]["arch"][0]["ta_samples"][0] = serde_json::json!(was + 1);
    fs::write(&gp, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let args = ["--batch", "presets", "--golden", g.to_str().unwrap()];
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert_eq!(
        child.wait().unwrap().code(),
        Some(1),
        "drift with a closed output"
    );
    let o = Command::new(BIN)
        .args(args)
        .stdout(Stdio::null())
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "drift with a full stderr");

    // --bless with its output closed records the whole set all the same.
    let b = scratch("bless-closed");
    let mut child = Command::new(BIN)
        .args([
            "--batch",
            "presets",
            "--golden",
            b.to_str().unwrap(),
            "--bless",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(0));
    assert_eq!(
        fs::read_dir(&b).unwrap().count(),
        fs::read_dir("tests/golden").unwrap().count()
    );
    let o = run(&["--batch", "presets", "--golden", b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn bless_replaces_the_whole_set_or_nothing() {
    let g = scratch("bless-set");
    for e in fs::read_dir("tests/golden").unwrap() {
        let e = e.unwrap().path();
        fs::copy(&e, g.join(e.file_name().unwrap())).unwrap();
    }
    let before: Vec<(PathBuf, Vec<u8>)> = fs::read_dir(&g)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let b = fs::read(&p).unwrap();
            (p, b)
        })
        .collect();
    // A directory in the way of one target: nothing may change.
    fs::remove_file(g.join("wafer-stage.json")).unwrap();
    fs::create_dir(g.join("wafer-stage.json")).unwrap();
    let o = run(&[
        "--batch",
        "presets",
        "--golden",
        g.to_str().unwrap(),
        "--bless",
    ]);
    refused(&o, &["wafer-stage.json", "in the way", "unchanged"]);
    for (p, b) in &before {
        if !p.ends_with("wafer-stage.json") {
            assert_eq!(&fs::read(p).unwrap(), b, "{} changed", p.display());
        }
    }
    // A file given as the golden directory is named for what it is.
    let o = run(&[
        "--batch",
        "presets",
        "--golden",
        g.join("disk-drive.json").to_str().unwrap(),
        "--bless",
    ]);
    refused(&o, &["is a file; give the directory of the goldens"]);
}

#[cfg(unix)]
#[test]
fn empty_input_and_duplicate_ids_are_errors_naming_the_files() {
    let d = scratch("empty");
    refused(
        &run(&["--batch", d.to_str().unwrap()]),
        &[d.to_str().unwrap(), "holds no *.ron"],
    );
    refused(
        &run(&["--batch", d.to_str().unwrap(), "--golden", "tests/golden"]),
        &["holds no *.ron"],
    );
    std::os::unix::fs::symlink(d.join("gone.ron"), d.join("broken.ron")).unwrap();
    refused(
        &run(&["--batch", d.to_str().unwrap()]),
        &["broken.ron: is a symbolic link to a file that does not exist"],
    );
    let (a, b) = (scratch("dup-a"), scratch("dup-b"));
    fs::copy("presets/disk-drive.ron", a.join("x.ron")).unwrap();
    fs::copy("presets/minimum-phase.ron", b.join("x.ron")).unwrap();
    let o = run(&["--batch", a.to_str().unwrap(), b.to_str().unwrap()]);
    refused(
        &o,
        &[
            a.join("x.ron").to_str().unwrap(),
            b.join("x.ron").to_str().unwrap(),
            "same preset id \"x\"",
        ],
    );
}

#[cfg(unix)]
#[test]
fn paths_that_cannot_be_reached_say_why() {
    use std::os::unix::fs::PermissionsExt;
    let d = scratch("reach");
    std::os::unix::fs::symlink(d.join("b.ron"), d.join("a.ron")).unwrap();
    std::os::unix::fs::symlink(d.join("a.ron"), d.join("b.ron")).unwrap();
    let o = run(&["--batch", d.join("a.ron").to_str().unwrap()]);
    refused(&o, &["a.ron: cannot read:"]);
    assert!(!err(&o).contains("no such file"), "{}", err(&o));
    // A directory without search permission (meaningless for root, who may search it).
    let locked = d.join("locked");
    fs::create_dir(&locked).unwrap();
    fs::copy("presets/disk-drive.ron", locked.join("p.ron")).unwrap();
    fs::set_permissions(&locked, fs::Permissions::from_mode(0o000)).unwrap();
    let reachable = fs::metadata(locked.join("p.ron")).is_ok();
    let o = run(&["--batch", locked.join("p.ron").to_str().unwrap()]);
    fs::set_permissions(&locked, fs::Permissions::from_mode(0o755)).unwrap();
    if !reachable {
        refused(&o, &["p.ron: cannot read:", "ermission denied"]);
    }
}

#[test]
fn physical_ranges_are_checked_in_words() {
    let d = scratch("ranges");
    for (edit, why) in [
        (
            ("time_unit_samples: 4.0", "time_unit_samples: 5e-324"),
            "time_unit_samples: must be between 1 and 10000 samples",
        ),
        (
            ("sample_rate_hz: 15000.0", "sample_rate_hz: 5e-324"),
            "sample_rate_hz: must be between 0.001 and 1e10 Hz",
        ),
        (
            ("sample_rate_hz: 15000.0", "sample_rate_hz: 1e300"),
            "sample_rate_hz: must be between 0.001 and 1e10 Hz, but is 1e300",
        ),
        (
            ("distance: 1.0", "distance: 1e308"),
            "must be between 1e-12 and 1e12, but is 1e308",
        ),
        (
            ("distance: 1.0", "distance: 5e-324"),
            "must be between 1e-12 and 1e12",
        ),
        (
            ("Mode(hz: 90.0, zeta: 0.30)", "Mode(hz: 90.0, zeta: 1e154)"),
            "damping ratio 1e154 is above 1000",
        ),
        (
            (
                "sweep: (from: 8.0, to: 1.0, step: 0.25)",
                "sweep: (from: 0.3, to: 1e-300, step: 0.1)",
            ),
            "must be at least one sample",
        ),
    ] {
        let o = run(&["--batch", variant(&d, "p.ron", &[edit]).to_str().unwrap()]);
        refused(&o, &[why]);
        assert!(!err(&o).contains("-0"), "{}", err(&o));
    }
    for (td, why) in [
        ("1e308", "from 0.2500 to"),
        ("0.1", "but is 0.1"),
        ("-0", "not 0"),
    ] {
        let o = run(&[
            "--batch",
            "disk-drive",
            "--trace",
            "nominal",
            "--arch",
            "pi",
            "--td",
            td,
        ]);
        refused(&o, &[why]);
    }
    for hz in ["1e-160", "0", "7500.1", "NaN"] {
        refused(
            &run(&["--batch", "disk-drive", "--freq", "nominal", "--hz", hz]),
            &["a frequency must be from"],
        );
    }
    // Extreme but valid frequencies print as the numbers they are.
    let o = run(&[
        "--batch",
        "disk-drive",
        "--freq",
        "nominal",
        "--hz",
        "1e-7,3999.999999999,7500",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    let hz: Vec<&str> = rows.iter().map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(hz, ["1e-7", "3999.999999999", "7500"]);
}

/// No NaN, inf or negative zero anywhere in `text`.
fn clean(what: &str, text: &str) {
    for bad in ["NaN", "nan", "inf"] {
        let numeric = text.match_indices(bad).any(|(i, _)| {
            let before = text[..i].chars().next_back();
            let after = text[i + bad.len()..].chars().next();
            !before.is_some_and(|c| c.is_alphabetic() || c == '+')
                && !after.is_some_and(char::is_alphabetic)
        });
        assert!(!numeric, "{what}: {bad} in output");
    }
    let neg_zero = regex_free_negative_zero(text);
    assert!(neg_zero.is_none(), "{what}: negative zero {neg_zero:?}");
}

/// A token `-0`, `-0.0`, `-0.00…` (not `-0.5`, not `-0e…` parts of larger numbers).
fn regex_free_negative_zero(text: &str) -> Option<String> {
    let b = text.as_bytes();
    for i in 0..b.len() {
        if b[i] != b'-' || (i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.')) {
            continue;
        }
        let mut j = i + 1;
        while j < b.len() && (b[j] == b'0' || b[j] == b'.') {
            j += 1;
        }
        let token = &text[i..j];
        let ends = j == b.len() || !(b[j].is_ascii_digit() || b[j] == b'e' || b[j] == b'E');
        if token.len() > 1 && token[1..].starts_with('0') && ends {
            return Some(text[i.saturating_sub(10)..(j + 10).min(text.len())].to_string());
        }
    }
    None
}

#[test]
fn extreme_valid_benches_print_no_nan_inf_or_negative_zero() {
    let d = scratch("extreme");
    for (name, edits) in [
        ("negative.ron", vec![("distance: 1.0", "distance: -1.0")]),
        ("tiny.ron", vec![("distance: 1.0", "distance: -1e-12")]),
        ("huge.ron", vec![("distance: 1.0", "distance: 1e12")]),
        (
            "one-sample.ron",
            vec![("time_unit_samples: 4.0", "time_unit_samples: 1.0")],
        ),
    ] {
        let p = variant(&d, name, &edits);
        let p = p.to_str().unwrap();
        for format in ["table", "json", "csv"] {
            let o = run(&["--batch", p, "--format", format]);
            assert_eq!(o.status.code(), Some(0), "{name} {format}: {}", err(&o));
            clean(&format!("{name} {format}"), &out(&o));
        }
        for format in ["csv", "json"] {
            let o = run(&[
                "--batch", p, "--trace", "nominal", "--arch", "cli", "--td", "1", "--format",
                format,
            ]);
            assert_eq!(o.status.code(), Some(0), "{name} trace: {}", err(&o));
            clean(&format!("{name} trace {format}"), &out(&o));
            let o = run(&["--batch", p, "--freq", "nominal", "--format", format]);
            clean(&format!("{name} freq {format}"), &out(&o));
        }
    }
    assert!(regex_free_negative_zero("a -0.00 b").is_some());
    assert!(regex_free_negative_zero("a,-0,b").is_some());
    assert!(regex_free_negative_zero("-0.5 -10 1e-05 x-0").is_none());
}

#[test]
fn messages_point_the_right_way() {
    let d = scratch("messages");
    // A byte-order mark is read past.
    let mut bytes = vec![0xef, 0xbb, 0xbf];
    bytes.extend(fs::read("presets/disk-drive.ron").unwrap());
    fs::write(d.join("bom.ron"), bytes).unwrap();
    let o = run(&["--batch", d.join("bom.ron").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // Every mode spelling the template documents parses.
    let t = fs::read_to_string("presets/TEMPLATE.ron").unwrap();
    let t = t.replace(
        "modes: [Mode(hz: 400.0, zeta: 0.3)],  // mode 0",
        "modes: [Mode(hz: 400.0, zeta: 0.3), Lag(hz: 1000.0), Rigid()],",
    );
    let t = t.replace("dc_gain: 1.0,\n    ),", "gain: 0.01,\n    ),");
    fs::write(d.join("template-forms.ron"), t).unwrap();
    let o = run(&["--batch", d.join("template-forms.ron").to_str().unwrap()]);
    assert!(!err(&o).contains("Expected opening"), "{}", err(&o));
    assert!(
        fs::read_to_string("presets/TEMPLATE.ron")
            .unwrap()
            .contains("Rigid()],"),
        "the template documents the spelling that parses"
    );
    // The bench's start-up errors are one plain line, no colour, no source location.
    let o = run(&["nonexistent.ron"]);
    refused(&o, &["seekbench: error: nonexistent.ron: no such file"]);
    let e = err(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!e.contains('\u{1b}') && !e.contains("Location"), "{e}");
}

#[test]
fn control_characters_from_files_never_reach_the_terminal() {
    let d = scratch("control");
    let p = variant(
        &d,
        "ansi.ron",
        &[
            (
                "name: \"Disk drive, 4th-order NMP\"",
                "name: \"Disk \\u{1b}[31mred\\u{1b}[0m\\ndrive\"",
            ),
            (
                "(name: \"nominal\", plant: Nominal)",
                "(name: \"nom\\rinal\", plant: Nominal)",
            ),
        ],
    );
    for args in [
        vec!["--batch", p.to_str().unwrap()],
        vec!["--batch", p.to_str().unwrap(), "--population"],
        vec![
            "--batch",
            p.to_str().unwrap(),
            "--trace",
            "nom\rinal",
            "--arch",
            "pi",
            "--td",
            "1",
        ],
        vec!["--batch", p.to_str().unwrap(), "--freq", "nom\rinal"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", err(&o));
        let text = out(&o);
        assert!(
            !text.contains('\u{1b}') && !text.contains('\r'),
            "{args:?}: raw control characters"
        );
        if args.len() == 2 {
            assert!(
                text.contains("Disk \\u{1b}[31mred\\u{1b}[0m\\ndrive"),
                "{text}"
            );
        }
    }
    // JSON keeps the name exactly (escaped by JSON itself).
    let o = run(&["--batch", p.to_str().unwrap(), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&out(&o)).unwrap();
    assert_eq!(
        v["presets"][0]["name"],
        "Disk \u{1b}[31mred\u{1b}[0m\ndrive"
    );
    // An error naming a case escapes it too.
    let o = run(&[
        "--batch",
        p.to_str().unwrap(),
        "--trace",
        "x\u{1b}[2J",
        "--arch",
        "pi",
        "--td",
        "1",
    ]);
    refused(&o, &["no case named"]);
    assert!(!err(&o).contains('\u{1b}'), "{}", err(&o));
}

#[test]
fn progress_stays_off_a_stderr_that_is_not_a_terminal() {
    let o = run(&["--batch", "disk-drive", "--population", "--members", "5000"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).is_empty(), "{}", err(&o));
}
