//! The knobs (`t`): the bench's numbers listed by field, turned with the arrows and
//! re-simulated at once, invalid values refused with the file's message, and `W` writing
//! a new file that `--batch` runs to the numbers on screen — each on the app state,
//! without a terminal, and the panel as an insta snapshot.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, update};

use std::{fs, process::Command};

use ratatui::{
    Terminal,
    backend::TestBackend,
    crossterm::event::{KeyCode, KeyEvent, KeyModifiers},
};
use seekbench::{
    inverse::Arch,
    preset::{self, read_file},
    seek::SettleTime,
    tui::{
        app::{App, Overlay, PresetEntry},
        keymap::message_for,
        view,
    },
};

fn key(a: &mut App, code: KeyCode, mods: KeyModifiers) {
    let m = message_for(KeyEvent::new(code, mods)).unwrap();
    if let Some(e) = update(a, m) {
        perform(a, e);
    }
}

fn press(a: &mut App, code: KeyCode) {
    key(a, code, KeyModifiers::NONE);
}

/// Select the knob named `name` with Down (from the top).
fn select(a: &mut App, name: &str) {
    for _ in 0..200 {
        let p = a.knobs.as_ref().unwrap();
        if p.knobs[p.selected].name == name {
            return;
        }
        press(a, KeyCode::Down);
    }
    panic!("no knob {name}");
}

/// A bench on a copy of the disk drive's file in a scratch directory.
fn on_a_copy() -> (tempfile::TempDir, App) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("disk-drive.ron");
    fs::copy("presets/disk-drive.ron", &path).unwrap();
    let app = App::new(
        vec![PresetEntry::load(read_file(&path).unwrap())],
        true,
        false,
    );
    (dir, app)
}

/// The gain of the compensator of the bench on screen.
fn loop_gain(a: &App) -> f64 {
    a.study()
        .and_then(|s| s.design().compensator())
        .map(|c| c.gain)
        .expect("a bench with a loop")
}

fn pi_settle(a: &App) -> SettleTime {
    a.looped().unwrap().seek(Arch::Pi).settle
}

#[test]
fn t_lists_the_numbers_and_a_turn_resimulates_the_seek() {
    let (_dir, mut a) = on_a_copy();
    press(&mut a, KeyCode::Char('t'));
    assert_eq!(a.ui.overlay, Overlay::Knobs);
    let names: Vec<String> = a
        .knobs
        .as_ref()
        .unwrap()
        .knobs
        .iter()
        .map(|k| k.name.clone())
        .collect();
    for want in [
        "compensator.gain",
        "nominal.modes[0].hz",
        "sweep.to",
        "settle_band",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} in {names:?}");
    }
    select(&mut a, "compensator.gain");
    let (gain, ta) = (loop_gain(&a), pi_settle(&a));
    // Five turns up, 1 % each (six significant digits kept): the settle time moves.
    for _ in 0..5 {
        press(&mut a, KeyCode::Right);
    }
    let tuned = loop_gain(&a);
    assert!(
        (tuned / gain - 291.866 / 277.7).abs() < 1e-12,
        "{tuned} {gain}"
    );
    assert_ne!(pi_settle(&a), ta);
    // The seek on screen is the tuned bench's, as the core computes it.
    let text = a.knobs.as_ref().unwrap().text.clone();
    let fresh = preset::load_str(&text).unwrap();
    let direct = fresh.seek(0, Arch::Pi, a.sweep_value().unwrap()).unwrap();
    assert_eq!(pi_settle(&a), direct.settle);
    // Shift turns a tenth of a step; the panel marks the one knob tuned.
    key(&mut a, KeyCode::Left, KeyModifiers::SHIFT);
    let p = a.knobs.as_ref().unwrap();
    assert_eq!(p.knobs[p.selected].value, 291.574);
    assert_eq!((p.changes(), p.changed(p.selected)), (1, Some(277.7)));
    // t closes it; the tuned bench stays, and t reopens it as tuned.
    press(&mut a, KeyCode::Char('t'));
    assert_eq!(a.ui.overlay, Overlay::None);
    press(&mut a, KeyCode::Char('t'));
    assert_eq!(a.knobs.as_ref().unwrap().changes(), 1);
}

#[test]
fn an_invalid_value_is_refused_with_the_files_own_message() {
    let (_dir, mut a) = on_a_copy();
    press(&mut a, KeyCode::Char('t'));
    let before = a.knobs.as_ref().unwrap().text.clone();
    let band = a.study().unwrap().band();
    // The plant's delay, an integer, walked below zero: the third step is refused.
    select(&mut a, "nominal.delay");
    for _ in 0..3 {
        press(&mut a, KeyCode::Left);
    }
    let status = a.status.clone().unwrap();
    assert!(status.contains("nominal.delay -1"), "{status}");
    assert!(status.contains("disk-drive.ron"), "{status}");
    assert!(status.contains("not taken"), "{status}");
    // Two steps were taken (2 → 1 → 0), the third was not; the band is the file's.
    let p = a.knobs.as_ref().unwrap();
    assert_eq!(p.knobs[p.selected].value, 0.0);
    assert_ne!(p.text, before);
    assert_eq!(a.study().unwrap().band(), band);
}

#[test]
fn w_writes_a_new_file_that_batch_runs_to_the_numbers_on_screen() {
    let (dir, mut a) = on_a_copy();
    let original = fs::read_to_string(dir.path().join("disk-drive.ron")).unwrap();
    press(&mut a, KeyCode::Char('t'));
    select(&mut a, "nominal.modes[0].hz");
    for _ in 0..3 {
        press(&mut a, KeyCode::Left);
    }
    press(&mut a, KeyCode::Char('W'));
    let written = dir.path().join("disk-drive-tuned.ron");
    assert!(
        a.status
            .as_deref()
            .unwrap()
            .contains("disk-drive-tuned.ron"),
        "{:?}",
        a.status
    );
    // The file it came from is untouched; a second W never overwrites the first.
    assert_eq!(
        fs::read_to_string(dir.path().join("disk-drive.ron")).unwrap(),
        original
    );
    press(&mut a, KeyCode::Char('W'));
    assert!(dir.path().join("disk-drive-tuned-2.ron").exists());
    let text = fs::read_to_string(&written).unwrap();
    assert!(text.contains("Mode(hz: 87.3"), "{text}");
    // --batch on the written file: every case's ta at every td is the screen's sweep.
    let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(["--batch", written.to_str().unwrap(), "--format", "csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let study = a.study().unwrap();
    let sweep = &a.looped().unwrap().analysis.sweep;
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let c = study.cases().iter().position(|c| c.name == f[1]).unwrap();
        let arch = if f[2] == "pi" { Arch::Pi } else { Arch::Cli };
        let td: f64 = f[4].parse().unwrap();
        let j = study
            .sweep_values()
            .iter()
            .position(|v| (v - td).abs() < 1e-9)
            .unwrap();
        let want = match sweep.cases[c].arch[arch].ta[j] {
            SettleTime::Settled(k) => k.to_string(),
            _ => String::new(),
        };
        assert_eq!(f[5], want, "{line}");
        rows += 1;
    }
    assert_eq!(rows, study.cases().len() * 2 * study.sweep_values().len());
}

#[test]
fn the_knobs_panel_as_drawn() {
    let (_dir, mut a) = on_a_copy();
    press(&mut a, KeyCode::Char('t'));
    select(&mut a, "compensator.gain");
    press(&mut a, KeyCode::Right);
    for (w, h) in [(80, 24), (140, 45)] {
        let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
        t.draw(|f| view::render(&a, f)).unwrap();
        let buf = t.backend().buffer();
        let screen: Vec<String> = (0..buf.area.height)
            .map(|y| (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect())
            .collect();
        // The status line names the scratch directory: the panel is what is compared.
        let panel = screen[..screen.len() - 1].join("\n");
        insta::assert_snapshot!(format!("knobs_{w}x{h}"), panel);
    }
}

/// Keys into the open prompt, as the run loop hands them over.
fn type_in(a: &mut App, text: &str) {
    use seekbench::tui::update::prompt_key;
    let k = |c| KeyEvent::new(c, KeyModifiers::NONE);
    let _ = prompt_key(a, KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    for c in text.chars() {
        let _ = prompt_key(a, k(KeyCode::Char(c)));
    }
    let _ = prompt_key(a, k(KeyCode::Enter));
}

#[test]
fn enter_types_a_knob_value_checked_as_the_file_would_be() {
    let (_dir, mut a) = on_a_copy();
    press(&mut a, KeyCode::Char('t'));
    select(&mut a, "compensator.gain");
    let gain = loop_gain(&a);
    // Enter opens the prompt with the knob's value in it.
    press(&mut a, KeyCode::Enter);
    let p = a.prompt.clone().expect("the value prompt");
    assert_eq!(p.text, "277.7");
    let t = {
        let mut t = Terminal::new(TestBackend::new(100, 30)).unwrap();
        t.draw(|f| view::render(&a, f)).unwrap();
        format!("{:?}", t.backend().buffer())
    };
    assert!(t.contains("compensator.gain = 277.7_"), "{t}");
    type_in(&mut a, "300");
    assert!(a.prompt.is_none());
    let tuned = loop_gain(&a);
    assert!((tuned / gain - 300.0 / 277.7).abs() < 1e-12, "{tuned}");
    assert!(
        a.status.as_deref().unwrap().contains("277.7 -> 300"),
        "{:?}",
        a.status
    );
    // Not a number, not finite, a value the file refuses: each said, nothing taken.
    for (typed, says) in [
        ("fast", "is not a number (not taken)"),
        ("inf", "is not a finite number (not taken)"),
        ("-5", "(not taken)"),
    ] {
        press(&mut a, KeyCode::Enter);
        type_in(&mut a, typed);
        assert!(
            a.status.as_deref().unwrap().contains(says),
            "{typed}: {:?}",
            a.status
        );
        let now = loop_gain(&a);
        assert_eq!(now, tuned, "{typed}");
    }
    // An integer field takes integers only.
    let ints: Vec<String> = a
        .knobs
        .as_ref()
        .unwrap()
        .knobs
        .iter()
        .filter(|k| k.integer)
        .map(|k| k.name.clone())
        .collect();
    if let Some(name) = ints.first() {
        select_from_top(&mut a, name);
        press(&mut a, KeyCode::Enter);
        type_in(&mut a, "2.5");
        assert!(
            a.status.as_deref().unwrap().contains("an integer field"),
            "{:?}",
            a.status
        );
    }
    // Esc cancels.
    press(&mut a, KeyCode::Enter);
    let _ =
        seekbench::tui::update::prompt_key(&mut a, KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    assert!(a.prompt.is_none());
    assert_eq!(a.status.as_deref(), Some("knob value: cancelled"));
}

/// [`select`] from the first knob.
fn select_from_top(a: &mut App, name: &str) {
    for _ in 0..200 {
        press(a, KeyCode::Up);
    }
    select(a, name);
}
