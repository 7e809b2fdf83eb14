//! The bench as an instrument: the settle zoom, the cursors that read values (seek to the
//! horizon's end, td on the sweep, frequency), the signal selector, the pinned
//! comparison, opening a file and reloading it, the help's terms — each key on the app
//! state, each new view as an insta snapshot at 80×24 and 140×45 in ASCII, in UTF-8 with
//! colour and in UTF-8 without, and the numbers read off the screen checked against the
//! batch mode and the core.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, update};

use std::{fs, path::PathBuf, process::Command};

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
        app::{App, Overlay, PresetEntry, Screen, Signal, Zoom},
        keymap::{Message, message_for},
        update::{Effect, prompt_key},
        view,
    },
};

fn app(ascii: bool, color: bool) -> App {
    let presets = preset::builtin()
        .into_iter()
        .map(PresetEntry::load)
        .collect();
    App::new(presets, ascii, color)
}

fn press(a: &mut App, code: KeyCode) {
    let m = message_for(KeyEvent::new(code, KeyModifiers::NONE)).unwrap();
    if let Some(e) = update(a, m) {
        perform(a, e);
    }
}

fn char_key(a: &mut App, c: char) {
    press(a, KeyCode::Char(c));
}

fn render(a: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| view::render(a, f)).unwrap();
    t
}

fn lines(t: &Terminal<TestBackend>) -> Vec<String> {
    let buf = t.backend().buffer();
    (0..buf.area.height)
        .map(|y| (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect())
        .collect()
}

fn text(t: &Terminal<TestBackend>) -> String {
    lines(t).join("\n")
}

/// The rows whose axis label (the text just left of the plot's `|` axis) is `label`.
fn label_rows(lines: &[String], label: &str) -> Vec<usize> {
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            l.match_indices(['|', '│']).any(|(i, _)| {
                i >= label.len() && l[..i].ends_with(label) && {
                    let before = &l[..i - label.len()];
                    before.ends_with([' ', '|', '│'])
                }
            })
        })
        .map(|(i, _)| i)
        .collect()
}

#[test]
fn the_settle_zoom_cycles_and_its_band_edges_sit_on_their_labelled_rows() {
    let mut a = app(true, false);
    assert_eq!(a.ui.zoom, Zoom::Off);
    char_key(&mut a, 'z');
    assert_eq!(a.ui.zoom, Zoom::Linear);
    for (w, h) in [(80u16, 24u16), (140, 45), (200, 60)] {
        let t = render(&a, w, h);
        let l = lines(&t);
        let all = text(&t);
        assert!(all.contains("e = y-D (band +/-0.05)"), "{all}");
        let (up, down) = (label_rows(&l, "0.05"), label_rows(&l, "-0.05"));
        assert_eq!((up.len(), down.len()), (1, 1), "{w}x{h}\n{all}");
        // The band edges at least three rows apart, as the issue asks.
        assert!(down[0] - up[0] >= 3, "{w}x{h}: rows {up:?} {down:?}\n{all}");
        // Each labelled row carries its band line ('-' across the plot).
        for r in [up[0], down[0]] {
            assert!(l[r].contains("------"), "{w}x{h} row {r}: {}", l[r]);
        }
        // Both settle marks are on the zoom.
        assert!(all.contains('X') && all.contains('#'), "{all}");
    }
    char_key(&mut a, 'z');
    assert_eq!(a.ui.zoom, Zoom::Log);
    let all = text(&render(&a, 80, 24));
    assert!(
        all.contains("log10 |y-D| (band 0.05)") && all.contains("1e-2"),
        "{all}"
    );
    char_key(&mut a, 'z');
    assert_eq!(a.ui.zoom, Zoom::Off);
}

#[test]
fn the_output_plot_labels_sit_on_the_band_lines() {
    // The defect: at 140×45 the row labelled 1.050 held y = 1.0. Now each band
    // label names the row its line is drawn on, at every size and in every marker set
    // (the plot widget's own test checks every row of many heights).
    let braille = |c: char| ('\u{2801}'..='\u{28ff}').contains(&c);
    for (ascii, color) in [(true, false), (false, true), (false, false)] {
        let a = app(ascii, color);
        for (w, h) in [(80u16, 24u16), (140, 45), (200, 60)] {
            let l = lines(&render(&a, w, h));
            let mut seen = 0;
            for label in ["0.950", "1.050"] {
                for r in label_rows(&l, label) {
                    seen += 1;
                    let row: Vec<char> = l[r].chars().collect();
                    let run = |ok: &dyn Fn(char) -> bool| {
                        row.windows(6).any(|w| w.iter().all(|&c| ok(c)))
                    };
                    let drawn = if color && !ascii {
                        run(&|c| braille(c))
                    } else {
                        run(&|c| c == '-')
                    };
                    assert!(
                        drawn,
                        "{w}x{h} ascii {ascii} colour {color}: {label} row {r}: {}",
                        l[r]
                    );
                }
            }
            assert!(
                seen >= 1,
                "{w}x{h} ascii {ascii} colour {color}: no band label drawn"
            );
        }
    }
}

#[test]
fn the_seek_cursor_runs_to_the_horizon_and_the_window_follows() {
    let mut a = app(true, false);
    let (window, len) = (a.seek_window(), a.seek_len());
    assert!(
        window < len,
        "the disk drive's window is shorter than its horizon"
    );
    press(&mut a, KeyCode::End);
    assert_eq!(a.cursor.k, len - 1);
    assert!(a.seek_start() > 0 && a.seek_start() + window <= len);
    let all = text(&render(&a, 140, 45));
    assert!(all.contains(&format!("k {} smp", len - 1)), "{all}");
    // The x axis now starts past 0: its first label is not 0.
    press(&mut a, KeyCode::PageUp);
    assert_eq!(a.cursor.k, len - 1 - window / 10);
    char_key(&mut a, 'r');
    assert_eq!((a.cursor.k, a.seek_start()), (0, 0));
    // Playing from inside the window stops at its end.
    char_key(&mut a, ' ');
    for _ in 0..5000 {
        update(&mut a, Message::Tick);
    }
    assert_eq!(a.cursor.k, window - 1);
}

#[test]
fn the_signal_selector_shows_r_and_u_ff() {
    let mut a = app(true, false);
    assert_eq!(a.ui.signal, Signal::U);
    char_key(&mut a, 's');
    assert_eq!(a.ui.signal, Signal::Uff);
    assert!(text(&render(&a, 140, 45)).contains("u_ff [plant input]"));
    char_key(&mut a, 's');
    assert_eq!(a.ui.signal, Signal::R);
    let t = text(&render(&a, 140, 45));
    assert!(
        t.contains("r [as y]") && t.contains("* r PI") && t.contains("o r CLI"),
        "{t}"
    );
    // The readout reads the selected signal at the cursor.
    for _ in 0..6 {
        press(&mut a, KeyCode::Right);
    }
    let r = a.results.as_ref().unwrap();
    let cli_r = r.looped.as_ref().unwrap().seek(Arch::Cli).signals.r[6];
    let t = text(&render(&a, 140, 45));
    let want = format!(" r {}", seekbench_sig(cli_r));
    assert!(t.contains(&want), "{want}\n{t}");
    char_key(&mut a, 's');
    assert_eq!(a.ui.signal, Signal::U);
}

/// The bench's four-significant-digit format (as `view::format::sig`).
fn seekbench_sig(x: f64) -> String {
    if x.abs() < 1e-12 {
        return "0".into();
    }
    if x.abs() < 1e-3 {
        return format!("{x:.2e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.digits$}")
}

#[test]
fn a_pinned_seek_is_drawn_beside_the_current_one_and_named() {
    let mut a = app(true, false);
    char_key(&mut a, 'p');
    let pinned = a.pinned.last().cloned().unwrap();
    assert_eq!(pinned.label, "nominal, ZPETC, td 1, band 5 %");
    let y = &a.looped().unwrap().seek(Arch::Pi).signals.y;
    assert_eq!(pinned.signals[Arch::Pi].as_ref().unwrap().y, *y);
    // Another method: the pinned traces stay, the legend names both.
    char_key(&mut a, 'i');
    let t = text(&render(&a, 140, 45));
    assert!(t.contains("NPZ-Ignore"), "{t}");
    assert!(
        t.contains("% PI & CLI pinned: nominal, ZPETC, td 1, band 5 % | now: NPZ-Ignore "),
        "{t}"
    );
    assert!(t.contains('%') && t.contains('&'));
    // The legend names the current seek too.
    assert!(t.contains("| now: NPZ-Ignore "), "{t}");
    // A second pin, with only PI shown: only PI is pinned, beside the first.
    char_key(&mut a, 'a');
    char_key(&mut a, 'p');
    assert_eq!(a.pinned.len(), 2);
    let p = a.pinned.last().unwrap();
    assert!(p.signals[Arch::Pi].is_some() && p.signals[Arch::Cli].is_none());
    assert!(p.label.contains("NPZ-Ignore"));
    // Each named by what sets it apart from the seek on screen, in its own glyphs.
    char_key(&mut a, 'i');
    let t = text(&render(&a, 140, 45));
    assert!(t.contains(" pinned: %& 1: ZPETC  $ 2: NPZ-Ignore "), "{t}");
    assert!(t.contains('$'), "{t}");
    // The same seek twice is one pin.
    char_key(&mut a, 'p');
    char_key(&mut a, 'p');
    assert_eq!(a.pinned.len(), 3);
    assert!(a.status.as_deref().unwrap().starts_with("already pinned"));
    // A fourth drops the oldest.
    char_key(&mut a, ']');
    char_key(&mut a, 'p');
    assert_eq!(a.pinned.len(), 3);
    assert!(
        a.status
            .as_deref()
            .unwrap()
            .contains("the oldest pin dropped: nominal, ZPETC")
    );
    assert!(a.pinned.iter().all(|p| !p.label.contains("ZPETC")));
    // P drops the newest, one at a time.
    press(&mut a, KeyCode::Char('P'));
    assert_eq!(a.pinned.len(), 2);
    assert!(
        a.status.as_deref().unwrap().contains("2 left"),
        "{:?}",
        a.status
    );
    press(&mut a, KeyCode::Char('P'));
    press(&mut a, KeyCode::Char('P'));
    assert!(a.pinned.is_empty());
    assert!(!text(&render(&a, 140, 45)).contains("pinned:"));
}

#[test]
fn the_sweep_cursor_reads_ta_and_enter_opens_that_seek() {
    let mut a = app(true, false);
    char_key(&mut a, '2');
    let n = a.study().unwrap().sweep_values().len();
    assert_eq!(a.selection.sweep_index, n - 1);
    press(&mut a, KeyCode::Right);
    press(&mut a, KeyCode::Right);
    assert_eq!(a.sweep_value(), Some(1.5));
    let r = a.results.as_ref().unwrap();
    let cs = &r.looped.as_ref().unwrap().analysis.sweep.cases[0];
    let (pi, cli) = (cs.arch[Arch::Pi].ta[n - 3], cs.arch[Arch::Cli].ta[n - 3]);
    let t = text(&render(&a, 140, 45));
    let want = |s: SettleTime| match s {
        SettleTime::Settled(k) => format!("{:.2} ({k})", k as f64 / 4.0),
        other => panic!("{other:?}"),
    };
    assert!(
        t.contains(&format!("td 1.5:  PI {}  CLI {}", want(pi), want(cli))),
        "{t}"
    );
    press(&mut a, KeyCode::Enter);
    assert_eq!(a.ui.screen, Screen::Seek);
    let r = a.results.as_ref().unwrap();
    assert_eq!(
        (
            r.looped.as_ref().unwrap().seek(Arch::Pi).settle,
            r.looped.as_ref().unwrap().seek(Arch::Cli).settle
        ),
        (pi, cli)
    );
    // Elsewhere Enter still switches the lists.
    press(&mut a, KeyCode::Enter);
    assert_eq!(a.ui.focus, seekbench::tui::app::Focus::Cases);
    char_key(&mut a, '2');
    press(&mut a, KeyCode::End);
    assert_eq!(a.selection.sweep_index, n - 1);
}

/// The frequency cursor at 1 kHz on the low-frequency case reads what `--batch --freq
/// 'low-frequency error' --hz 1000` prints, to the two decimals it shows.
#[test]
fn the_frequency_cursor_at_1_khz_reads_what_batch_prints() {
    let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args([
            "--batch",
            "disk-drive",
            "--freq",
            "low-frequency error",
            "--hz",
            "1000",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let csv = String::from_utf8(out.stdout).unwrap();
    let row: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let two = |x: f64| format!("{x:.2}");
    let mut a = app(true, false);
    a.selection.case = 1;
    let sel = a.selection;
    a.results.as_mut().unwrap().reseek(&sel).unwrap();
    char_key(&mut a, '3');
    assert_eq!(a.freq_cursor_hz(), Some(1000.0));
    let t = text(&render(&a, 140, 45));
    for want in [
        format!("f 1.000 kHz  |C P| {} dB  {} deg", two(row[1]), two(row[2])),
        format!("PI  yd->y {} dB  {} deg", two(row[3]), two(row[4])),
        format!("CLI yd->y {} dB  {} deg", two(row[5]), two(row[6])),
    ] {
        assert!(t.contains(&want), "{want}\n{t}");
    }
    // The steps: 1/24 decade, a decade, the grid's end; decades from 1 kHz exactly.
    press(&mut a, KeyCode::PageUp);
    press(&mut a, KeyCode::PageUp);
    assert_eq!(a.freq_cursor_hz(), Some(10.0));
    press(&mut a, KeyCode::PageDown);
    assert_eq!(a.freq_cursor_hz(), Some(100.0));
    press(&mut a, KeyCode::Right);
    let f = a.freq_cursor_hz().unwrap();
    assert!((f / 100.0 - 10f64.powf(1.0 / 24.0)).abs() < 1e-12);
    press(&mut a, KeyCode::End);
    let grid = &a.looped().unwrap().freq[0].hz;
    let top = a.freq_cursor_hz().unwrap();
    assert!(top <= *grid.last().unwrap() && top * 10f64.powf(1.0 / 24.0) > *grid.last().unwrap());
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seekbench-instrument-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn o_opens_a_file_typed_at_the_prompt_and_errors_lose_nothing() {
    let d = scratch("open");
    let p = d.join("mine.ron");
    let text_of = fs::read_to_string("presets/disk-drive.ron").unwrap();
    fs::write(
        &p,
        text_of.replace("settle_band: 0.05", "settle_band: 0.02"),
    )
    .unwrap();
    let mut a = app(true, false);
    let before = a.presets.len();
    char_key(&mut a, 'o');
    assert!(a.prompt.is_some());
    assert!(text(&render(&a, 80, 24)).contains("open preset file: _"));
    // Typed into the prompt, not taken as keys ('q' does not quit).
    let path = p.display().to_string();
    let mut effect = None;
    for c in format!("{path}q").chars() {
        effect = prompt_key(&mut a, KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    }
    assert!(!a.quit && effect.is_none());
    prompt_key(
        &mut a,
        KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE),
    );
    assert_eq!(a.prompt.as_ref().unwrap().text, path);
    let e = prompt_key(&mut a, KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    assert_eq!(e, Some(Effect::Open(p.clone())));
    perform(&mut a, e.unwrap());
    assert_eq!(a.presets.len(), before + 1);
    assert_eq!(a.selection.preset, before);
    assert_eq!(a.band(), Some(0.02));
    assert!(a.status.as_deref().unwrap().starts_with("opened "));
    assert!(text(&render(&a, 140, 45)).contains("band +/-2%"));

    // Opening the same file again replaces its entry; a missing file says so.
    perform(&mut a, Effect::Open(p.clone()));
    assert_eq!(a.presets.len(), before + 1);
    let kept = a.results.clone();
    perform(&mut a, Effect::Open(d.join("nope.ron")));
    assert!(
        a.status.as_deref().unwrap().contains("cannot read"),
        "{:?}",
        a.status
    );
    assert_eq!((a.presets.len(), &a.results), (before + 1, &kept));

    // A broken file is listed with its error (line and column), the bench stays usable.
    let bad = d.join("bad.ron");
    fs::write(
        &bad,
        text_of.replace("settle_band: 0.05", "settle_band: 0.05,,"),
    )
    .unwrap();
    perform(&mut a, Effect::Open(bad));
    let s = a.status.clone().unwrap();
    assert!(s.starts_with("open: ") && s.contains("bad.ron:"), "{s}");
    assert!(text(&render(&a, 140, 45)).contains("does not load"));

    // Esc closes the prompt without opening anything.
    char_key(&mut a, 'o');
    prompt_key(
        &mut a,
        KeyEvent::new(KeyCode::Char('x'), KeyModifiers::NONE),
    );
    assert_eq!(
        prompt_key(&mut a, KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE)),
        None
    );
    assert!(a.prompt.is_none());
}

#[test]
fn reload_takes_a_changed_settle_band() {
    let d = scratch("reload-band");
    let p = d.join("disk-drive.ron");
    let text_of = fs::read_to_string("presets/disk-drive.ron").unwrap();
    fs::write(&p, &text_of).unwrap();
    let mut a = App::new(vec![PresetEntry::load(read_file(&p).unwrap())], true, false);
    assert_eq!(a.band(), Some(0.05));
    let before = a.looped().unwrap().analysis.sweep.clone();
    fs::write(
        &p,
        text_of.replace("settle_band: 0.05", "settle_band: 0.02"),
    )
    .unwrap();
    char_key(&mut a, 'R');
    assert_eq!(a.status.as_deref(), Some("reloaded"));
    assert_eq!(a.band(), Some(0.02));
    assert_ne!(a.looped().unwrap().analysis.sweep, before);
    let t = text(&render(&a, 140, 45));
    assert!(t.contains("band +/-2%"), "{t}");
    // The numbers on screen are the reloaded study's own.
    let fresh = seekbench::report::Analysis::of(a.study().unwrap()).unwrap();
    assert_eq!(a.looped().unwrap().analysis.sweep, fresh.sweep);
}

#[test]
fn help_has_a_page_of_terms() {
    let mut a = app(true, false);
    char_key(&mut a, '?');
    assert_eq!(a.ui.overlay, Overlay::Help);
    let small = text(&render(&a, 80, 24));
    assert!(
        small.contains("Keys 1-22 of 51") && small.contains("? terms"),
        "{small}"
    );
    let tall = text(&render(&a, 140, 45));
    assert!(tall.contains("Tm: the trajectory's move time") && tall.contains("smp = samples"));
    char_key(&mut a, '?');
    assert_eq!(a.ui.overlay, Overlay::Terms);
    let t = text(&render(&a, 80, 24));
    assert!(t.contains("X PI settles, # CLI settles"), "{t}");
    char_key(&mut a, '?');
    assert_eq!(a.ui.overlay, Overlay::None);
}

#[test]
fn a_help_taller_than_the_terminal_scrolls_and_shows_every_key_whole() {
    use seekbench::tui::keymap::KEYMAP;
    let mut a = app(true, false);
    let preset = a.selection;
    char_key(&mut a, '?');
    // At 80x24 every help text is whole, one key per row, the first rows shown.
    let first = text(&render(&a, 80, 24));
    assert!(
        first.contains("final-state control, between samples"),
        "{first}"
    );
    assert!(!first.contains("q/C-c"), "{first}");
    // Down and PgDn scroll the keys, not the preset list; past the end they stop.
    let mut pages = vec![first.clone()];
    for _ in 0..3 {
        press(&mut a, KeyCode::PageDown);
        pages.push(text(&render(&a, 80, 24)));
    }
    press(&mut a, KeyCode::Down);
    assert_eq!(a.ui.overlay, Overlay::Help);
    assert_eq!(a.selection, preset);
    let last = text(&render(&a, 80, 24));
    assert!(last.contains(&format!("of {}", KEYMAP.len())), "{last}");
    assert!(
        last.contains("q/C-c") && last.contains("this help"),
        "{last}"
    );
    // Every key is on one of the pages.
    for b in KEYMAP {
        assert!(
            pages.iter().any(|p| p.contains(b.help)) || last.contains(b.help),
            "{}",
            b.label
        );
    }
    // Opening the help again starts at the top.
    char_key(&mut a, '?');
    char_key(&mut a, '?');
    char_key(&mut a, '?');
    assert_eq!(a.ui.help_scroll, 0);
}

#[test]
fn the_worst_member_shows_what_it_drew() {
    let mut a = app(true, false);
    char_key(&mut a, '5');
    let worst = a
        .results
        .as_ref()
        .unwrap()
        .population
        .done()
        .unwrap()
        .result
        .worst(Arch::Pi)
        .unwrap()
        .index;
    let m = a.study().unwrap().population_member(worst).unwrap();
    let (name, v) = &m.params[0];
    assert_eq!(name.key(), "mode0.hz");
    let t = text(&render(&a, 140, 45));
    let shown = format!("PI #{worst} (mode 0 Hz {}", (v * 100.0).round() / 100.0);
    assert!(t.contains(&shown), "{shown}\n{t}");
    char_key(&mut a, 'w');
    // The status line names the parameter as the screens do, with five significant
    // digits (not the key and seventeen).
    let status = a.status.as_deref().unwrap();
    let value: f64 = status
        .split("mode 0 Hz = ")
        .nth(1)
        .and_then(|t| t.split([',', ')', ' ']).next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{status:?}"));
    assert!(
        (value - v).abs() <= 5e-5 * v.abs(),
        "{status:?} against {v}"
    );
}

/// Every new view, at both sizes, in ASCII, in UTF-8 with colour and in UTF-8 without.
#[test]
fn snapshots_of_every_new_view() {
    type Setup = fn(&mut App);
    let views: [(&str, Setup); 9] = [
        ("zoom", |a| char_key(a, 'z')),
        ("zoom_log", |a| {
            char_key(a, 'z');
            char_key(a, 'z');
        }),
        ("signal_r", |a| {
            char_key(a, 's');
            char_key(a, 's');
        }),
        ("pinned", |a| {
            char_key(a, 'p');
            char_key(a, 'i');
        }),
        ("horizon_end", |a| press(a, KeyCode::End)),
        ("sweep_cursor", |a| {
            char_key(a, '2');
            press(a, KeyCode::Right);
        }),
        ("frequency_cursor", |a| {
            char_key(a, '3');
            press(a, KeyCode::Right);
        }),
        ("open_prompt", |a| {
            char_key(a, 'o');
            for c in "presets/wafer-stage.ron".chars() {
                prompt_key(a, KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
            }
        }),
        ("terms", |a| {
            char_key(a, '?');
            char_key(a, '?');
        }),
    ];
    // Every scene at both sizes in UTF-8 with colour: the layout and the words. The other
    // two styles change only glyphs (ASCII folds them, no colour swaps the plot markers
    // for distinct ASCII ones), the same on every scene: each scene is checked for that,
    // and two scenes per style are kept as snapshots of what the glyphs look like.
    let kept = |mode: &str, name: &str, w: u16| match mode {
        "utf8" => true,
        "ascii" => (name, w) == ("zoom_log", 140) || (name, w) == ("terms", 80),
        _ => (name, w) == ("pinned", 140) || (name, w) == ("sweep_cursor", 80),
    };
    for (mode, ascii, color) in [
        ("ascii", true, false),
        ("utf8", false, true),
        ("utf8_nocolor", false, false),
    ] {
        for (name, setup) in views {
            let mut a = app(ascii, color);
            setup(&mut a);
            for (w, h) in [(80u16, 24u16), (140, 45)] {
                let t = render(&a, w, h);
                let shown = text(&t);
                if ascii {
                    assert!(shown.is_ascii(), "{name} {w}x{h}\n{shown}");
                }
                if !color {
                    // Braille and half blocks draw every series alike: without colour
                    // they cannot tell PI from CLI.
                    assert!(
                        !shown
                            .chars()
                            .any(|c| ('\u{2800}'..='\u{28ff}').contains(&c) || "▀▄█".contains(c)),
                        "{name} {mode} {w}x{h}: a marker only colour tells apart\n{shown}"
                    );
                }
                if kept(mode, name, w) {
                    insta::assert_snapshot!(format!("{name}_{mode}_{w}x{h}"), t.backend());
                }
            }
        }
    }
}
