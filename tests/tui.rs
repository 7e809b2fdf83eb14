//! The bench without a terminal: key handling on the app state, rendering into
//! ratatui's `TestBackend` (insta snapshots of every screen in ASCII at 80×24 and
//! 140×45), tiny areas, and the run loop driven by a scripted event source.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, poll_jobs, update};

use std::sync::atomic::AtomicBool;

use ratatui::{
    Terminal,
    backend::TestBackend,
    buffer::Buffer,
    crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers},
    layout::Rect,
    style::Color,
};
use seekbench::{
    inverse::Arch,
    preset,
    seek::SettleTime,
    tui::{
        ScriptedEvents,
        app::{App, ArchView, Focus, Overlay, PresetEntry, Screen, Zoom},
        keymap::{Message, message_for},
        run_app, view,
        widgets::plot::Markers,
    },
};

fn app(ascii: bool, color: bool) -> App {
    let presets = preset::builtin()
        .into_iter()
        .map(PresetEntry::load)
        .collect();
    App::new(presets, ascii, color)
}

fn key(c: char) -> Message {
    message_for(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)).unwrap()
}

fn render(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| view::render(app, f)).unwrap();
    t
}

fn text(t: &Terminal<TestBackend>) -> String {
    let buf = t.backend().buffer();
    let mut s = String::new();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            s.push_str(buf[(x, y)].symbol());
        }
        s.push('\n');
    }
    s
}

#[test]
fn opens_on_the_disk_drive_at_the_most_aggressive_td() {
    let a = app(true, false);
    let r = a.results.as_ref().unwrap();
    assert_eq!(r.study.name(), "Disk drive, 4th-order NMP");
    assert_eq!(a.sweep_value(), Some(1.0));
    assert_eq!(
        r.looped.as_ref().unwrap().seek(Arch::Cli).settle,
        SettleTime::Settled(9)
    );
    assert_eq!(
        r.looped.as_ref().unwrap().seek(Arch::Pi).settle,
        SettleTime::Settled(10)
    );
}

#[test]
fn keys_change_the_state() {
    let mut a = app(true, false);
    update(&mut a, key('a'));
    assert_eq!(a.ui.view, ArchView::Pi);
    update(&mut a, key('a'));
    assert_eq!(a.ui.view, ArchView::Cli);
    update(&mut a, key('a'));
    assert_eq!(a.ui.view, ArchView::Both);

    // td longer: re-simulated at once, the sweep's settle time at that td.
    update(&mut a, key(']'));
    assert_eq!(a.sweep_value(), Some(1.25));
    let r = a.results.as_ref().unwrap();
    let cs = &r.looped.as_ref().unwrap().analysis.sweep.cases[0];
    assert_eq!(
        r.looped.as_ref().unwrap().seek(Arch::Cli).settle,
        cs.arch[Arch::Cli].ta[27]
    );
    assert_eq!(
        r.looped
            .as_ref()
            .unwrap()
            .seek(Arch::Pi)
            .trajectory
            .duration,
        r.study.trajectory(1.25, r.study.sweep_of()).duration
    );
    update(&mut a, key('['));
    update(&mut a, key('['));
    assert_eq!(
        a.sweep_value(),
        Some(1.0),
        "no shorter td than the sweep's last"
    );
    // … and the bench says so instead of doing nothing.
    assert!(
        a.status
            .as_deref()
            .is_some_and(|s| s.contains("td 1 is the sweep's shortest value")),
        "{:?}",
        a.status
    );

    // Cursor stepping and play.
    update(&mut a, Message::StepForward);
    update(&mut a, Message::StepForward);
    update(&mut a, Message::StepForward);
    update(&mut a, Message::StepBack);
    assert_eq!(a.cursor.k, 2);
    update(&mut a, key('+'));
    update(&mut a, key('+'));
    assert_eq!(a.cursor.speed, 4);
    update(&mut a, Message::PlayPause);
    assert!(a.cursor.playing);
    update(&mut a, Message::Tick);
    update(&mut a, Message::Tick);
    assert_eq!(a.cursor.k, 10);
    update(&mut a, Message::PlayPause);
    assert!(!a.cursor.playing);
    update(&mut a, key('r'));
    assert_eq!(a.cursor.k, 0);

    // Band: ±5 % → ±2 % re-sweeps, and settle times can only grow.
    let before = a.looped().unwrap().seek(Arch::Cli).settle;
    update(&mut a, Message::BandTighter);
    assert!((a.band().unwrap() - 0.02).abs() < 1e-15);
    let after = a.looped().unwrap().seek(Arch::Cli).settle;
    assert!(after.samples().unwrap() >= before.samples().unwrap());
    update(&mut a, Message::BandWider);
    assert!((a.band().unwrap() - 0.05).abs() < 1e-15);

    // Screens, markers, help.
    update(&mut a, key('3'));
    assert_eq!(a.ui.screen, Screen::Frequency);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::PoleZero);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::Population);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::Design);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::Adapt);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::FinalState);
    update(&mut a, Message::NextScreen);
    assert_eq!(a.ui.screen, Screen::Seek);
    // ASCII mode stays ASCII: `m` cannot switch to glyphs the terminal cannot draw.
    update(&mut a, key('m'));
    assert_eq!(a.ui.markers, Markers::Ascii);
    assert!(a.status.as_deref().unwrap().contains("ASCII mode"));
    update(&mut a, key('?'));
    assert_eq!(a.ui.overlay, Overlay::Help);
    update(&mut a, Message::CloseOverlay);
    assert_eq!(a.ui.overlay, Overlay::None);

    // Lists: Enter moves the focus to the cases; ↓ selects the next case.
    update(&mut a, Message::ToggleFocus);
    assert_eq!(a.ui.focus, Focus::Cases);
    update(&mut a, Message::Down);
    assert_eq!(a.selection.case, 1);
    let r = a.results.as_ref().unwrap();
    assert_eq!(
        r.looped.as_ref().unwrap().seek(Arch::Pi).settle,
        r.looped.as_ref().unwrap().analysis.sweep.cases[1].arch[Arch::Pi].ta
            [a.selection.sweep_index]
    );
    update(&mut a, Message::ToggleFocus);
    update(&mut a, Message::Down);
    assert_eq!(a.selection.preset, 1);
    assert_eq!(a.selection.case, 0);
    update(&mut a, key('q'));
    assert!(a.quit);
}

#[test]
fn the_settle_marker_is_drawn_where_the_seek_settles() {
    let a = app(true, false);
    let t = text(&render(&a, 140, 45));
    assert!(t.contains('X'), "settle marker\n{t}");
    let r = a.results.as_ref().unwrap();
    assert_eq!(
        r.looped.as_ref().unwrap().seek(Arch::Cli).settle,
        SettleTime::Settled(9)
    );
    // The readout tells the settle time once the cursor has reached it.
    let mut a = a;
    assert!(text(&render(&a, 140, 45)).contains("settling"));
    for _ in 0..10 {
        update(&mut a, Message::StepForward);
    }
    let t = text(&render(&a, 140, 45));
    assert!(t.contains("settled: ta 2.25"), "{t}");
    assert!(t.contains("settled: ta 2.50"), "{t}");
}

fn assert_ascii(t: &Terminal<TestBackend>, what: &str) {
    let buf = t.backend().buffer();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            let s = buf[(x, y)].symbol();
            assert!(
                s.is_ascii(),
                "{what}: non-ASCII {s:?} at ({x}, {y})\n{}",
                text(t)
            );
        }
    }
}

#[test]
fn every_screen_snapshot_in_ascii() {
    let mut a = app(true, false);
    for (w, h) in [(80u16, 24u16), (140, 45)] {
        for s in Screen::ALL {
            update(&mut a, Message::Show(s));
            // The design runs in the background: snapshot it finished.
            while a.is_busy() {
                poll_jobs(&mut a);
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            let t = render(&a, w, h);
            assert_ascii(&t, &format!("{s:?} {w}x{h}"));
            insta::assert_snapshot!(format!("{s:?}_{w}x{h}").to_lowercase(), t.backend());
        }
    }
    a.ui.overlay = Overlay::Help;
    let t = render(&a, 80, 24);
    assert_ascii(&t, "help");
    insta::assert_snapshot!("help_80x24", t.backend());
}

#[test]
fn every_preset_and_case_renders_in_ascii() {
    let mut a = app(true, false);
    for p in 0..a.presets.len() {
        a.select_preset(p);
        let cases = a.results.as_ref().unwrap().study.cases().len();
        for c in 0..cases {
            a.selection.case = c;
            let sel = a.selection;
            a.results.as_mut().unwrap().reseek(&sel).unwrap();
            for s in Screen::ALL {
                a.ui.screen = s;
                assert_ascii(&render(&a, 80, 24), &format!("preset {p} case {c} {s:?}"));
            }
        }
    }
}

#[test]
fn small_terminals_say_so_and_tiny_areas_do_not_panic() {
    let mut a = app(false, true);
    let t = text(&render(&a, 60, 20));
    assert!(t.contains("terminal too small"), "{t}");
    for (w, h) in [
        (0u16, 0u16),
        (1, 1),
        (20, 5),
        (79, 24),
        (80, 23),
        (80, 24),
        (300, 100),
    ] {
        for s in Screen::ALL {
            a.ui.screen = s;
            let mut buf = Buffer::empty(Rect::new(0, 0, w, h));
            view::render_to(&a, buf.area, &mut buf);
        }
    }
}

#[test]
fn no_color_leaves_every_cell_uncoloured_and_pi_cli_apart() {
    let mut a = app(true, false);
    let t = render(&a, 140, 45);
    let buf = t.backend().buffer();
    for c in buf.content() {
        assert_eq!(c.fg, Color::Reset);
    }
    let s = text(&t);
    assert!(
        s.contains("* PI") && s.contains("o CLI"),
        "legend text tells them apart"
    );
    a.ui.color = true;
    let t = render(&a, 140, 45);
    assert!(
        t.backend()
            .buffer()
            .content()
            .iter()
            .any(|c| c.fg != Color::Reset)
    );
}

#[test]
fn the_run_loop_runs_a_scripted_session() {
    let mut a = app(true, false);
    let press = |c: KeyCode| Event::Key(KeyEvent::new(c, KeyModifiers::NONE));
    let mut events = ScriptedEvents::new([
        press(KeyCode::Char('2')),
        press(KeyCode::Char('a')),
        press(KeyCode::Char(']')),
        Event::Resize(100, 30),
        press(KeyCode::Char('1')),
        press(KeyCode::Char(' ')),
    ]);
    let mut t = Terminal::new(TestBackend::new(100, 30)).unwrap();
    let stop = AtomicBool::new(false);
    let mut frames = Vec::new();
    run_app(&mut t, &mut a, &mut events, &stop, |term| {
        frames.push(text(term));
    })
    .unwrap();
    assert_eq!(a.ui.view, ArchView::Pi);
    assert_eq!(a.sweep_value(), Some(1.25));
    assert_eq!(a.ui.screen, Screen::Seek);
    // Played to the end of the window, then stopped.
    assert!(!a.cursor.playing);
    assert_eq!(a.cursor.k, a.seek_window() - 1);
    assert!(frames.len() > 6, "one frame per change and per tick");
    assert!(frames[1].contains("ta against td"), "{}", frames[1]);
}

mod disk {
    use super::*;
    use seekbench::{
        preset::read_file,
        tui::{effects, update::Effect},
    };
    use std::{
        fs,
        io::{self, Write},
        path::PathBuf,
    };

    /// A message, and its effect carried out.
    fn press(a: &mut App, m: Message) {
        if let Some(e) = update(a, m) {
            perform(a, e);
        }
    }

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("seekbench-tui-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn files(d: &PathBuf) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn export_writes_new_files_and_never_overwrites() {
        let d = scratch("export");
        let mut a = app(true, false);
        a.export_dir = d.clone();
        press(&mut a, key('e'));
        press(&mut a, key('e'));
        assert!(
            a.status.as_deref().unwrap().starts_with("exported"),
            "{:?}",
            a.status
        );
        let f = files(&d);
        assert_eq!(
            f,
            [
                "seekbench-disk-drive-nominal-cli-td1-2.csv",
                "seekbench-disk-drive-nominal-cli-td1.csv",
                "seekbench-disk-drive-nominal-pi-td1-2.csv",
                "seekbench-disk-drive-nominal-pi-td1.csv",
                "seekbench-disk-drive-sweep-2.csv",
                "seekbench-disk-drive-sweep.csv",
            ]
        );
        let seek = fs::read_to_string(d.join(&f[3])).unwrap();
        let rows: Vec<&str> = seek.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(rows[0], "k,t_ms,yd,r,u_ff,u,y");
        let r = a.results.as_ref().unwrap();
        assert_eq!(
            rows.len(),
            r.looped.as_ref().unwrap().seek(Arch::Pi).signals.len() + 1
        );
        let sweep = fs::read_to_string(d.join(&f[5])).unwrap();
        assert!(sweep.contains("disk-drive,nominal,cli,td,1.0000,9,0.600000,2.2500,true,settled"));
    }

    /// The bench's export of a seek and `--trace` of the same seek are the same file.
    #[test]
    fn export_and_trace_of_the_same_seek_are_identical() {
        let d = scratch("same");
        let mut a = app(true, false);
        a.export_dir = d.clone();
        // Somewhere off the defaults: the third case, a longer td, a tighter band, ZMETC.
        update(&mut a, Message::ToggleFocus);
        update(&mut a, Message::Down);
        update(&mut a, Message::Down);
        for _ in 0..3 {
            update(&mut a, key(']'));
        }
        update(&mut a, key('{'));
        update(&mut a, key('i'));
        update(&mut a, key('i'));
        let r = a.results.as_ref().unwrap();
        assert_eq!(r.study.design().method().key(), "zmetc");
        let (band, td) = (r.study.band(), a.sweep_value().unwrap());
        assert_eq!((band, td), (0.02, 1.75));
        press(&mut a, key('e'));
        for arch in ["pi", "cli"] {
            let exported = fs::read(d.join(format!(
                "seekbench-disk-drive-unmodeled-3-5-khz-mode-{arch}-td1.75.csv"
            )))
            .unwrap();
            // The same bench from a file with that band, traced with that method.
            let preset = d.join("disk-drive.ron");
            fs::write(
                &preset,
                fs::read_to_string("presets/disk-drive.ron")
                    .unwrap()
                    .replace("settle_band: 0.05", "settle_band: 0.02"),
            )
            .unwrap();
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
                .args(["--batch", preset.to_str().unwrap(), "--trace"])
                .args(["unmodeled 3.5 kHz mode", "--arch", arch, "--td", "1.75"])
                .args(["--method", "zmetc"])
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(0));
            assert_eq!(
                String::from_utf8_lossy(&exported),
                String::from_utf8_lossy(&out.stdout),
                "{arch}"
            );
        }
    }

    /// On the frequency screen `e` adds the case's frequency responses, the very file
    /// `--batch --freq CASE` prints (with |S| and |T|), whichever plots are on view.
    #[test]
    fn export_on_the_frequency_screen_is_batch_freq_of_the_case() {
        let d = scratch("freq");
        let mut a = app(true, false);
        a.export_dir = d.clone();
        update(&mut a, Message::ToggleFocus);
        update(&mut a, Message::Down);
        press(&mut a, key('3'));
        press(&mut a, key('n'));
        assert_eq!(a.ui.screen, seekbench::tui::app::Screen::Frequency);
        press(&mut a, key('e'));
        let name = "seekbench-disk-drive-low-frequency-error-freq.csv";
        assert!(files(&d).contains(&name.to_string()), "{:?}", files(&d));
        assert!(
            a.status.as_deref().unwrap().contains(name),
            "{:?}",
            a.status
        );
        let exported = fs::read(d.join(name)).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_seekbench"))
            .args(["--batch", "disk-drive", "--freq", "low-frequency error"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        assert_eq!(
            String::from_utf8_lossy(&exported),
            String::from_utf8_lossy(&out.stdout)
        );
        let _ = fs::remove_dir_all(&d);
    }

    struct FailAfter {
        inner: fs::File,
        left: usize,
    }

    impl Write for FailAfter {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.left == 0 {
                return Err(io::Error::other("device full (injected)"));
            }
            let n = buf.len().min(self.left);
            self.left -= n;
            self.inner.write(&buf[..n])
        }
        fn flush(&mut self) -> io::Result<()> {
            self.inner.flush()
        }
    }

    fn failing(f: fs::File) -> Box<dyn Write> {
        Box::new(FailAfter {
            inner: f,
            left: 1000,
        })
    }

    #[test]
    fn a_failing_export_reports_and_leaves_nothing_on_disk() {
        let d = scratch("fail");
        fs::write(d.join("keep.txt"), "untouched").unwrap();
        let mut a = app(true, false);
        a.export_dir = d.clone();
        effects::perform_with(
            &mut a,
            &mut seekbench::tui::jobs::Jobs::default(),
            Effect::Export,
            failing,
        );
        let s = a.status.clone().unwrap();
        assert!(
            s.contains("export failed") && s.contains("device full (injected)"),
            "{s}"
        );
        assert_eq!(files(&d), ["keep.txt"], "nothing half-written");
        assert_eq!(fs::read_to_string(d.join("keep.txt")).unwrap(), "untouched");
    }

    #[test]
    fn a_large_population_runs_in_the_background_and_the_bench_stays_live() {
        let d = scratch("population");
        let p = d.join("disk-drive.ron");
        let text = fs::read_to_string("presets/disk-drive.ron")
            .unwrap()
            .replace("count: 1000,", "count: 3500,");
        fs::write(&p, &text).unwrap();
        let mut a = App::new(vec![PresetEntry::load(read_file(&p).unwrap())], true, false);
        update(&mut a, key('5'));
        assert!(
            a.is_busy(),
            "3500 members × 29 values run in the background"
        );
        let t = super::text(&super::render(&a, 100, 30));
        assert!(t.contains("Running 3500 members"), "{t}");
        // Keys are handled while it runs; the worst member is not there yet.
        update(&mut a, key('w'));
        assert_eq!(a.ui.screen, Screen::Population);
        assert!(a.status.as_deref().unwrap().contains("still running"));
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
        while a.is_busy() {
            poll_jobs(&mut a);
            assert!(
                std::time::Instant::now() < deadline,
                "the population never finished"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(!a.is_busy());
        let r = a.results.as_ref().unwrap();
        let got = r
            .population
            .done()
            .cloned()
            .expect("the population landed")
            .result;
        let pop = r.study.population().cloned().unwrap();
        let inline = seekbench::population::PopulationRun::new(&r.study, &pop)
            .run(pop.count, a.selection.sweep_index);
        assert_eq!(got, inline, "the same result as an inline run");
        assert_eq!(a.status.as_deref(), Some("population: 3500 members done"));
        // A band change (here from the seek screen) drops the result.
        update(&mut a, key('1'));
        update(&mut a, key('}'));
        assert!(a.results.as_ref().unwrap().population.done().is_none() && !a.is_busy());
    }

    /// A superseded population job stops at its next member: after the cancel, no more
    /// members finish than were under way (one per worker thread).
    #[test]
    fn a_superseded_population_job_stops_within_one_member() {
        use seekbench::tui::jobs::{Finished, Jobs};
        let study =
            preset::load_str(&fs::read_to_string("presets/disk-drive.ron").unwrap()).unwrap();
        let pop = study.population().cloned().unwrap();
        let mut jobs = Jobs::default();
        jobs.start_population(study.clone(), pop.clone(), 500_000, 28);
        let old = jobs.population().unwrap().0.watch();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
        while old.progress.done() == 0 {
            assert!(
                std::time::Instant::now() < deadline,
                "the job never started"
            );
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        // A new run of the same kind supersedes it.
        jobs.start_population(study, pop, 10, 28);
        assert!(old.progress.is_cancelled());
        let at_cancel = old.progress.done();
        while !old.finished.load(std::sync::atomic::Ordering::Acquire) {
            assert!(
                std::time::Instant::now() < deadline,
                "the old job never stopped"
            );
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let after = old.progress.done();
        let threads = rayon::current_num_threads();
        assert!(
            after <= at_cancel + threads,
            "{after} members done, {at_cancel} at the cancel, {threads} threads"
        );
        assert!(after < 500_000);
        // The new job runs to the end and is the one that lands.
        loop {
            assert!(
                std::time::Instant::now() < deadline,
                "the new job never ended"
            );
            match jobs.poll() {
                Some(Finished::Population(done)) => {
                    assert_eq!(done.result.members.len(), 10);
                    break;
                }
                Some(Finished::Failed(_, why)) => panic!("{why}"),
                Some(Finished::Design(_) | Finished::FinalState(_)) => {
                    panic!("no design or final-state job was started")
                }
                None => std::thread::sleep(std::time::Duration::from_millis(1)),
            }
        }
        assert!(!jobs.busy());
    }

    #[test]
    fn reload_takes_changes_and_keeps_the_last_good_bench() {
        let d = scratch("reload");
        let p = d.join("disk-drive.ron");
        let text = fs::read_to_string("presets/disk-drive.ron").unwrap();
        fs::write(&p, &text).unwrap();
        let mut a = App::new(vec![PresetEntry::load(read_file(&p).unwrap())], true, false);
        let before = a.looped().unwrap().analysis.sweep.clone();
        // A valid change: the pivot mode at 50 Hz instead of 40.
        fs::write(&p, text.replace("hz: 40.0", "hz: 50.0")).unwrap();
        press(&mut a, Message::Reload);
        assert_eq!(a.status.as_deref(), Some("reloaded"));
        assert_ne!(a.looped().unwrap().analysis.sweep, before);
        let good = a.results.clone();
        // A broken file: the error is shown, the last good bench stays.
        fs::write(&p, text.replace("settle_band: 0.05", "settle_band: 5.0")).unwrap();
        press(&mut a, Message::Reload);
        let s = a.status.clone().unwrap();
        assert!(
            s.contains("settle_band") && s.contains("kept the last good bench"),
            "{s}"
        );
        assert_eq!(a.results, good);
        // The file disappears: same.
        fs::remove_file(&p).unwrap();
        press(&mut a, Message::Reload);
        assert!(
            a.status.as_deref().unwrap().contains("cannot read"),
            "{:?}",
            a.status
        );
        assert_eq!(a.results, good);
        // The file is replaced by a FIFO: refused at once (no read that waits for a
        // writer), the last good bench kept.
        #[cfg(unix)]
        {
            let made = std::process::Command::new("mkfifo").arg(&p).status();
            assert!(made.is_ok_and(|s| s.success()));
            press(&mut a, Message::Reload);
            let s = a.status.clone().unwrap();
            assert!(s.contains("is not a regular file (a FIFO)"), "{s}");
            assert_eq!(a.results, good);
        }
    }
}

#[test]
fn methods_cycle_and_the_worst_member_opens_in_the_seek_screen() {
    let mut a = app(true, false);
    update(&mut a, key('i'));
    let r = a.results.as_ref().unwrap();
    assert_eq!(
        r.study.design().method(),
        seekbench::inverse::Method::NpzIgnore
    );
    assert_eq!(a.status.as_deref(), Some("inversion: NPZ-Ignore"));
    for _ in 0..4 {
        update(&mut a, key('i'));
    }
    assert_eq!(
        a.results.as_ref().unwrap().study.design().method(),
        seekbench::inverse::Method::Zpetc
    );

    update(&mut a, key('5'));
    assert_eq!(a.ui.screen, Screen::Population);
    let pop = a
        .results
        .as_ref()
        .unwrap()
        .population
        .done()
        .cloned()
        .expect("the population ran")
        .result;
    assert_eq!(pop.members.len(), 1000);
    let worst = pop.worst(Arch::Pi).unwrap().clone();
    let t = text(&render(&a, 140, 45));
    assert!(t.contains("PI min ta") && t.contains("CLI min ta"), "{t}");
    update(&mut a, key('w'));
    assert_eq!(a.ui.screen, Screen::Seek);
    let r = a.results.as_ref().unwrap();
    assert_eq!(
        r.study.cases()[a.selection.case].name,
        format!("population member #{}", worst.index)
    );
    // The opened member's seek has the population's settle time for it.
    let best_pi = r.looped.as_ref().unwrap().analysis.sweep.cases[a.selection.case].arch[Arch::Pi]
        .ta
        .iter()
        .copied()
        .min()
        .unwrap();
    assert_eq!(best_pi, worst.min[Arch::Pi]);
    assert!(text(&render(&a, 140, 45)).contains(&format!("population member #{}", worst.index)));
}

/// docs/gallery.md shows every screen at 110×32 in ASCII (the README the seek screen);
/// each block after a `<!-- screen: NAME -->` marker must be what the bench draws now
/// (trailing blanks trimmed, as a terminal capture has them). `SEEKBENCH_DOCS=bless`
/// rewrites them.
#[test]
fn the_gallery_is_what_the_bench_draws() {
    let mut a = app(true, false);
    // Play the seek cursor to its end, as a user does before reading the cursor panel.
    update(&mut a, Message::PlayPause);
    for _ in 0..10_000 {
        if !a.cursor.playing {
            break;
        }
        update(&mut a, Message::Tick);
    }
    assert!(!a.cursor.playing, "the cursor stops at the end of the seek");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut stale = Vec::new();
    for (file, screens) in [("README.md", 1), ("docs/gallery.md", Screen::ALL.len() + 2)] {
        let path = root.join(file);
        let doc = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = doc.lines().collect();
        let mut out: Vec<String> = Vec::new();
        let (mut at, mut shown) = (0, 0);
        for (i, line) in lines.iter().enumerate() {
            let Some(name) = line
                .strip_prefix("<!-- screen: ")
                .and_then(|r| r.strip_suffix(" -->"))
            else {
                continue;
            };
            // The settle zoom's two views are shown as screens of their own.
            let (screen, zoom) = match name {
                "zoom" => (Screen::Seek, Zoom::Linear),
                "zoom-log" => (Screen::Seek, Zoom::Log),
                _ => (
                    *Screen::ALL
                        .iter()
                        .find(|s| format!("{s:?}").to_lowercase() == name)
                        .unwrap_or_else(|| panic!("{file}: no screen {name:?}")),
                    Zoom::Off,
                ),
            };
            update(&mut a, Message::Show(screen));
            // The design runs in the background: show it finished.
            while a.is_busy() {
                poll_jobs(&mut a);
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            a.ui.zoom = zoom;
            let drawn: Vec<String> = text(&render(&a, 110, 32))
                .lines()
                .map(|l| l.trim_end().to_string())
                .collect();
            assert!(lines[i + 1].starts_with("```"), "{file} {name}: no fence");
            let end = (i + 2..lines.len())
                .find(|&j| lines[j].starts_with("```"))
                .unwrap();
            if lines[i + 2..end] != drawn {
                stale.push(format!("{file}: {name}"));
            }
            out.extend(lines[at..i + 2].iter().map(|s| (*s).to_string()));
            out.extend(drawn);
            at = end;
            shown += 1;
        }
        out.extend(lines[at..].iter().map(|s| (*s).to_string()));
        assert_eq!(shown, screens, "{file}: screens shown");
        if std::env::var("SEEKBENCH_DOCS").is_ok_and(|v| v == "bless") {
            std::fs::write(&path, out.join("\n") + "\n").unwrap();
        }
    }
    assert!(
        std::env::var("SEEKBENCH_DOCS").is_ok_and(|v| v == "bless") || stale.is_empty(),
        "differs from what the bench draws: {stale:?} (rerun with SEEKBENCH_DOCS=bless)"
    );
}

#[test]
fn a_population_over_the_work_budget_is_not_started_and_says_why() {
    let mut a = app(true, false);
    a.budget = 1e6;
    update(&mut a, Message::Show(Screen::Population));
    let r = a.results.as_ref().unwrap();
    assert!(r.population.done().is_none() && !a.is_busy());
    let why = r.population.refused().unwrap().to_string();
    assert!(why.contains("above the budget of 1.00e6"), "{why}");
    assert!(a.status.as_deref().unwrap().contains("budget"));
    let screen = text(&render(&a, 140, 45));
    assert!(screen.contains("The population was not run"), "{screen}");
    // Raised, it runs.
    a.budget = seekbench::limits::WORK_BUDGET;
    a.results.as_mut().unwrap().population = seekbench::tui::results::Work::NotRun;
    update(&mut a, Message::Show(Screen::Population));
    assert!(a.results.as_ref().unwrap().population.done().is_some());
}

#[test]
fn plain_terminals_get_the_ascii_colourless_bench() {
    use seekbench::tui::Capabilities;
    let caps = |term, no_color, utf8| Capabilities::of(term, no_color, utf8);
    let plain = Capabilities {
        ascii: true,
        color: false,
    };
    assert_eq!(caps(Some("dumb"), None, true), plain);
    assert_eq!(caps(Some("vt100"), None, true), plain);
    assert_eq!(caps(Some("vt220"), None, true), plain);
    assert_eq!(caps(None, None, true), plain);
    assert_eq!(
        caps(Some("xterm-256color"), None, true),
        Capabilities {
            ascii: false,
            color: true
        }
    );
    assert_eq!(
        caps(Some("xterm-256color"), Some("1"), true),
        Capabilities {
            ascii: false,
            color: false
        }
    );
    assert_eq!(
        caps(Some("screen"), Some(""), false),
        Capabilities {
            ascii: true,
            color: true
        }
    );
}

#[test]
fn names_with_control_characters_are_shown_escaped() {
    let ron = std::fs::read_to_string("presets/disk-drive.ron")
        .unwrap()
        .replace(
            "name: \"Disk drive, 4th-order NMP\"",
            "name: \"Disk \\u{1b}[31mred\"",
        );
    let study = preset::load_str(&ron).unwrap();
    assert!(study.name().contains('\u{1b}'));
    let entry = PresetEntry {
        source: preset::Source {
            id: "ansi".into(),
            origin: preset::Origin::Builtin,
            text: ron,
            select_move: None,
        },
        study: Ok(study),
    };
    let a = App::new(vec![entry], true, false);
    let screen = text(&render(&a, 140, 45));
    assert!(screen.contains("Disk \\u{1b}[31mred"), "{screen}");
}

#[test]
fn an_unstable_case_says_so_with_its_pole() {
    let ron = std::fs::read_to_string("presets/disk-drive.ron").unwrap().replace(
        "(name: \"nominal\", plant: Nominal),",
        "(name: \"nominal\", plant: Nominal),\n        (name: \"gain x10\", plant: NominalTimes(Gain(10.0))),",
    );
    let entry = PresetEntry {
        source: preset::Source {
            id: "unstable".into(),
            origin: preset::Origin::Builtin,
            text: ron.clone(),
            select_move: None,
        },
        study: Ok(preset::load_str(&ron).unwrap()),
    };
    let mut a = App::new(vec![entry], true, false);
    a.selection.case = 1;
    let sel = a.selection;
    a.results.as_mut().unwrap().reseek(&sel).unwrap();
    let t = render(&a, 140, 45);
    let screen = text(&t);
    assert!(
        screen.contains("unstable loop: case \"gain x10\""),
        "{screen}"
    );
    assert!(!screen.contains("inf"), "{screen}");
    assert_ascii(&t, "unstable");
    insta::assert_snapshot!("unstable_140x45", t.backend());
}

#[test]
fn poles_and_zeros_beyond_the_plot_are_named_on_its_edge() {
    let mut a = app(true, false);
    let fast = a
        .presets
        .iter()
        .position(|p| p.source.id == "fast-sampling")
        .unwrap();
    a.select_preset(fast);
    update(&mut a, Message::Show(Screen::PoleZero));
    let screen = text(&render(&a, 200, 60));
    assert!(
        screen.contains("off plot, on its edge: @ -3.590"),
        "{screen}"
    );
}

#[test]
fn playback_slower_than_a_sample_per_frame() {
    // Below one sample per frame: a sample every 2, 4, 8 frames.
    let mut slow = app(true, false);
    for _ in 0..3 {
        update(&mut slow, key('-'));
    }
    assert_eq!(
        (slow.cursor.rate(), slow.cursor.period),
        ("x1/8".to_string(), 8)
    );
    update(&mut slow, Message::PlayPause);
    for _ in 0..7 {
        update(&mut slow, Message::Tick);
    }
    assert_eq!(slow.cursor.k, 0, "seven frames: not yet a sample");
    update(&mut slow, Message::Tick);
    assert_eq!(slow.cursor.k, 1);
}

#[test]
fn markers_cycle_only_where_they_stay_distinct() {
    // In colour and UTF-8 the sets cycle; without colour only distinct glyphs remain.
    let mut c = app(false, true);
    assert_eq!(c.ui.markers, Markers::Braille);
    update(&mut c, key('m'));
    assert_eq!(c.ui.markers, Markers::HalfBlock);
    let mut plain = app(false, false);
    assert_eq!(
        plain.ui.markers,
        Markers::Ascii,
        "NO_COLOR: * and o, not dots"
    );
    update(&mut plain, key('m'));
    assert_eq!(plain.ui.markers, Markers::Ascii);
}

#[test]
fn the_population_summary_follows_td() {
    let mut a = app(true, false);
    update(&mut a, Message::Show(Screen::Population));
    let first = a.results.as_ref().unwrap().population.done().unwrap().index;
    assert_eq!(first, a.selection.sweep_index);
    update(&mut a, Message::LongerSweepValue);
    // Inline (1000 members) or in the background: wait for the job if there is one.
    let t0 = std::time::Instant::now();
    while a.is_busy() && t0.elapsed() < std::time::Duration::from_secs(60) {
        poll_jobs(&mut a);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let p = a.results.as_ref().unwrap().population.done().unwrap();
    assert_eq!(p.index, a.selection.sweep_index);
    assert_ne!(p.index, first);
    let screen = text(&render(&a, 140, 45));
    let td = a.sweep_value().unwrap();
    assert!(
        screen.contains(&format!("at td {}", seekbench::report::num(td))),
        "{screen}"
    );
}

#[test]
fn the_log_keeps_every_message_whole() {
    let mut a = app(true, false);
    let press = |c: KeyCode| Event::Key(KeyEvent::new(c, KeyModifiers::NONE));
    let mut events = ScriptedEvents::new([
        press(KeyCode::Char('m')),
        press(KeyCode::Char('i')),
        press(KeyCode::Char('i')),
        press(KeyCode::Char('l')),
    ]);
    let mut t = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let stop = AtomicBool::new(false);
    run_app(&mut t, &mut a, &mut events, &stop, |_| {}).unwrap();
    assert_eq!(a.ui.overlay, Overlay::Log);
    assert_eq!(a.log.len(), 3, "{:?}", a.log);
    a.ui.overlay = Overlay::None;
    assert!(a.log[0].starts_with("markers: ASCII"));
    assert!(a.log[1].starts_with("inversion: NPZ-Ignore"));
    // A message longer than the status line: the log shows it whole, wrapped.
    let long = "my.ron: population.draws[0].Gain.mean: must lie inside [lo, hi] = [0.5, 1.5], \
                but is 100 (kept the last good bench)"
        .to_string();
    a.status = Some(long.clone());
    a.log_status(None);
    let status_line = text(&render(&a, 80, 24));
    assert!(
        !status_line.contains("(kept the last good bench)"),
        "cut at 80 columns"
    );
    a.ui.overlay = Overlay::Log;
    let screen = text(&render(&a, 80, 24));
    let joined: String = screen.lines().map(str::trim).collect::<Vec<_>>().join(" ");
    assert!(screen.contains("Messages (l or Esc closes)"), "{screen}");
    for word in long.split_whitespace() {
        assert!(joined.contains(word), "{word:?} missing:\n{screen}");
    }
    update(&mut a, key('l'));
    assert_eq!(a.ui.overlay, Overlay::None);
}

#[test]
fn ascii_mode_spells_symbols_in_ascii() {
    assert_eq!(
        seekbench::report::ascii_fold("|z| ≥ 1 × 2 ± 3 Po†"),
        "|z| >= 1 x 2 +/- 3 Po~"
    );
    let mut a = app(true, false);
    a.status = Some("uninvertible zeros (|z| ≥ 0.99) × 2".into());
    let screen = text(&render(&a, 140, 45));
    assert!(screen.contains("(|z| >= 0.99) x 2"), "{screen}");
}

/// The number after `label ` in `line` (the readout's `dy 0.8214`).
fn value_after(line: &str, label: &str) -> f64 {
    let at = line
        .find(label)
        .unwrap_or_else(|| panic!("{label} in {line}"))
        + label.len();
    line[at..]
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("a number after {label} in {line}"))
}

#[test]
fn the_reference_cursor_measures_time_and_change_between_two_samples() {
    let mut a = app(true, false);
    for _ in 0..3 {
        update(&mut a, Message::StepForward);
    }
    update(&mut a, key('c'));
    assert_eq!(a.reference, Some(3));
    for _ in 0..7 {
        update(&mut a, Message::StepForward);
    }
    let t = text(&render(&a, 140, 45));
    // 7 samples at 4 samples a unit (the disk drive's td unit) = 1.75 units.
    let fs = a.results.as_ref().unwrap().study.fs();
    let ms = format!("{:.4} ms", 7000.0 / fs);
    assert!(t.contains("ref 3  dt 7 smp = "), "{t}");
    assert!(t.contains(&ms) && t.contains("= 1.75 units"), "{t}");
    let r = a.results.as_ref().unwrap();
    for arch in Arch::ALL {
        let s = &r.looped.as_ref().unwrap().seek(arch).signals;
        let line = t
            .lines()
            .find(|l| l.contains(&format!("{:<4}y ", arch.name())))
            .unwrap_or_else(|| panic!("{} readout\n{t}", arch.name()));
        // Four significant digits of the samples' own differences.
        let dy = s.y[10] - s.y[3];
        let du = s.u[10] - s.u[3];
        assert!(
            (value_after(line, "dy") - dy).abs() <= 5e-4 * dy.abs().max(1e-3),
            "{line}"
        );
        assert!(
            (value_after(line, "du") - du).abs() <= 5e-4 * du.abs().max(1e-3),
            "{line}"
        );
    }
    // c at the same sample clears it, and the readout is the plain one again.
    update(&mut a, Message::StepBack);
    update(&mut a, Message::StepForward);
    update(&mut a, key('c'));
    assert_eq!(a.reference, Some(10));
    update(&mut a, key('c'));
    assert_eq!(a.reference, None);
    let t = text(&render(&a, 140, 45));
    assert!(!t.contains("ref ") && t.contains("k 10 smp  t "), "{t}");
}

#[test]
fn n_shows_the_loop_and_its_nyquist_plot_with_readings_from_the_core() {
    use seekbench::tui::app::{FreqPlot, Screen};
    let mut a = app(true, false);
    update(&mut a, key('n'));
    assert_eq!(
        (a.ui.screen, a.ui.freq_plot),
        (Screen::Frequency, FreqPlot::Loop)
    );
    let f = a.freq_cursor_hz().unwrap();
    let r = a.results.as_ref().unwrap();
    let at = r.study.frequency_responses(a.selection.case, &[f]);
    let db = |z: seekbench::lti::Complex64| format!("{:.2}", 20.0 * z.norm().log10());
    let t = text(&render(&a, 100, 30));
    let s_line = format!(
        "|S| {} dB  |T| {} dB",
        db(at.sensitivity()[0]),
        db(at.complementary_sensitivity()[0])
    );
    assert!(t.contains(&s_line), "{s_line}\n{t}");
    assert!(
        t.contains("angle C P [deg]") && t.contains("Ms 4.45 dB"),
        "{t}"
    );
    insta::assert_snapshot!("frequency_loop_100x30", t);
    update(&mut a, key('n'));
    assert_eq!(a.ui.freq_plot, FreqPlot::Nyquist);
    let t = text(&render(&a, 100, 30));
    // The critical point, drawn where -1 is, and the modulus margin the metrics give.
    assert!(t.contains("Nyquist C P") && t.contains("MM 0.60"), "{t}");
    assert!(t.contains('X'), "{t}");
    insta::assert_snapshot!("frequency_nyquist_100x30", t);
    update(&mut a, key('n'));
    assert_eq!(a.ui.freq_plot, FreqPlot::Tracking);
    assert!(text(&render(&a, 100, 30)).contains("PI  yd->y"));
}

#[test]
fn x_and_shift_x_zoom_the_seek_window_and_shift_arrows_pan_it() {
    let mut a = app(true, false);
    let auto = a.seek_window();
    let len = a.seek_len();
    assert!(auto > 16 && auto < len, "{auto} of {len}");
    update(&mut a, key('x'));
    assert_eq!(a.seek_window(), auto / 2);
    assert!(
        a.status
            .as_deref()
            .unwrap()
            .contains(&format!("{} samples", auto / 2))
    );
    // Narrowest at eight samples, and it says so.
    for _ in 0..10 {
        update(&mut a, key('x'));
    }
    assert_eq!(a.seek_window(), seekbench::tui::app::MIN_WINDOW);
    assert!(
        a.status.as_deref().unwrap().contains("the narrowest"),
        "{:?}",
        a.status
    );
    // Widening doubles back to the automatic window, then on to the whole horizon.
    while a.seek_window() < auto {
        update(&mut a, key('X'));
    }
    assert_eq!(a.seek_window(), auto);
    for _ in 0..20 {
        update(&mut a, key('X'));
    }
    assert_eq!(a.seek_window(), len);
    assert!(a.status.as_deref().unwrap().contains("the whole horizon"));
    let t = text(&render(&a, 140, 45));
    // The time axis now spans the horizon (1007 samples = 251.75 units).
    assert!(t.contains(" 100 ") && t.contains(" 200 "), "{t}");
    // Back to a narrow window; S-Right pans it half a window at a time.
    while a.seek_window() > auto / 2 {
        update(&mut a, key('x'));
    }
    let w = a.seek_window();
    assert_eq!(a.seek_start(), 0);
    for _ in 0..4 {
        update(&mut a, Message::FineForward);
    }
    assert_eq!(a.cursor.k, 4 * (w / 2));
    let start = a.seek_start();
    assert!(start > 0 && start <= a.cursor.k && a.cursor.k < start + w);
    update(&mut a, Message::FineBack);
    assert_eq!(a.cursor.k, 3 * (w / 2));
}
