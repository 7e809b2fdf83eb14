//! End to end in a real pseudo-terminal: the release-like binary runs in tmux, keys are
//! sent, the pane is read back with `capture-pane`, and after the bench ends the
//! terminal must be out of the alternate screen and back in cooked mode — after `q`, and
//! after SIGTERM, SIGHUP (a dropped SSH session) and SIGINT.
//!
//! tmux is required under CI (`.ci/run` installs it, and a missing tmux fails the test
//! there); elsewhere a missing tmux is said on stderr and the test passes without running.
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::{
    process::Command,
    thread::sleep,
    time::{Duration, Instant},
};

struct Tmux {
    socket: String,
}

/// Whether tmux can run here. Without it the end-to-end tests say so and pass locally;
/// under CI (`CI` set, as `.ci/run` runs) a missing tmux fails them.
fn tmux_here() -> bool {
    let found = Command::new("tmux")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "tmux is required for the end-to-end test under CI (.ci/run installs it)"
        );
        eprintln!("SKIPPED: tmux is not installed, so the end-to-end terminal test did not run");
    }
    found
}

impl Tmux {
    fn new(tag: &str) -> Self {
        let t = Self {
            socket: format!("seekbench-test-{tag}-{}", std::process::id()),
        };
        let _ = t.cmd(&["kill-server"]);
        t
    }

    fn cmd(&self, args: &[&str]) -> String {
        let out = Command::new("tmux")
            .arg("-L")
            .arg(&self.socket)
            .args(args)
            .output()
            .expect("tmux must be installed for the end-to-end test (.ci/run installs it)");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Start the bench with `args` in a 100×30 pane; after it exits the shell prints its
    /// exit code and the terminal settings, then waits.
    fn start(&self, args: &str) {
        self.start_with_env("", args);
    }

    /// [`Tmux::start`] with environment assignments `env` (`A=1 B=2`).
    fn start_with_env(&self, env: &str, args: &str) {
        let bin = env!("CARGO_BIN_EXE_seekbench");
        let script = format!(
            "cd {dir} && env {env} {bin} {args}; echo EXIT=$?; stty -a | tr '\\n' ' '; echo; sleep 60",
            dir = env!("CARGO_MANIFEST_DIR")
        );
        self.cmd(&[
            "new-session",
            "-d",
            "-s",
            "e2e",
            "-x",
            "100",
            "-y",
            "30",
            "sh",
            "-c",
            &script,
        ]);
    }

    fn pane(&self) -> String {
        self.cmd(&["capture-pane", "-p", "-t", "e2e"])
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "e2e"];
        args.extend_from_slice(keys);
        self.cmd(&args);
    }

    fn wait_for(&self, needle: &str) -> String {
        self.wait_until(needle, |p| p.contains(needle))
    }

    /// Wait until the pane holds every one of `needles` at once: a title can be drawn
    /// before the rows below it, so a frame is judged only when it is whole.
    fn wait_all(&self, needles: &[&str]) -> String {
        self.wait_until(&format!("{needles:?}"), |p| {
            needles.iter().all(|n| p.contains(n))
        })
    }

    fn wait_until(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        self.wait_within(Duration::from_secs(15), what, ok)
    }

    /// [`Tmux::wait_until`] for work that takes longer (a robust design in the
    /// background), up to `limit`.
    fn wait_within(&self, limit: Duration, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let p = self.pane();
            if ok(&p) {
                return p;
            }
            assert!(t0.elapsed() < limit, "never saw {what}; pane:\n{p}");
            sleep(Duration::from_millis(100));
        }
    }

    fn alternate_on(&self) -> bool {
        self.cmd(&["display-message", "-p", "-t", "e2e", "#{alternate_on}"])
            .trim()
            == "1"
    }

    /// The bench's pid: the shell's child.
    fn bench_pid(&self) -> String {
        let shell = self.cmd(&["display-message", "-p", "-t", "e2e", "#{pane_pid}"]);
        let out = Command::new("pgrep")
            .args(["-P", shell.trim()])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .next()
            .expect("the bench runs")
            .to_string()
    }

    /// After the bench ended: out of the alternate screen, cooked mode, this exit code.
    fn assert_restored(&self, exit: &str) {
        let p = self.wait_all(&["EXIT=", "icanon", "extproc"]);
        assert!(p.contains(&format!("EXIT={exit}")), "exit code; pane:\n{p}");
        assert!(!self.alternate_on(), "still in the alternate screen:\n{p}");
        let stty = p
            .lines()
            .find(|l| l.contains("speed") || l.contains("icanon"))
            .unwrap_or("");
        let words: Vec<&str> = p.split_whitespace().collect();
        assert!(
            words.contains(&"icanon") && words.contains(&"echo"),
            "not cooked: {stty}\n{p}"
        );
        assert!(
            !words.contains(&"-icanon") && !words.contains(&"-echo"),
            "raw mode left on:\n{p}"
        );
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.cmd(&["kill-server"]);
    }
}

#[test]
fn the_bench_runs_in_a_real_terminal_and_restores_it() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("keys");
    t.start("--ascii");
    t.wait_all(&["Metrics", "1 Seek", "* PI", "o CLI"]);
    assert!(t.alternate_on());
    // Switch screen.
    t.keys(&["2"]);
    t.wait_for("ta against td");
    // Toggle the architecture: the header names the view.
    t.keys(&["a"]);
    let header_ends = |suffix: &'static str| {
        move |p: &str| {
            p.lines()
                .next()
                .is_some_and(|l| l.trim_end().ends_with(suffix))
        }
    };
    t.wait_until("the PI view", header_ends("band +/-5%  PI  ZPETC"));
    t.keys(&["a", "a", "1"]);
    t.wait_for("PI + CLI");
    // Play the cursor to the end of the window.
    t.keys(&["Space"]);
    t.wait_for("settled: ta 2.25");
    // Help opens (every key whole in two columns; its terms a page of their own at this
    // height) and closes.
    t.keys(&["?"]);
    t.wait_all(&[
        "Keys (? again: terms and glyphs; Esc closes)",
        "write the tuned bench",
    ]);
    t.keys(&["Escape"]);
    t.wait_until("the help closed", |p| !p.contains("Keys (? again"));
    // The message log keeps what the status line showed.
    t.keys(&["i"]);
    t.wait_for("inversion: NPZ-Ignore");
    t.keys(&["l"]);
    t.wait_all(&["Messages (l or Esc closes)", "> inversion: NPZ-Ignore"]);
    t.keys(&["l"]);
    t.wait_until("the log closed", |p| !p.contains("Messages (l or Esc"));
    // The settle zoom, linear then log, then off.
    t.keys(&["z"]);
    t.wait_all(&["e = y-D (band +/-0.05)", "0.05|", "-0.05|"]);
    t.keys(&["z"]);
    t.wait_for("log10 |y-D| (band 0.05)");
    t.keys(&["z"]);
    t.wait_until("the zoom closed", |p| !p.contains("log10 |y-D|"));
    // Pin the NPZ-Ignore seek, go back to ZPETC: both are named.
    t.keys(&["p"]);
    t.wait_for("pinned: nominal, NPZ-Ignore, td 1, band 5 %");
    t.keys(&["i", "i", "i", "i"]);
    t.wait_all(&["inversion: ZPETC", "% PI & CLI pinned: nominal, NPZ-Ignore"]);
    // The frequency cursor reads at 1 kHz, then a 1/24 decade higher.
    t.keys(&["3"]);
    t.wait_for("f 1.000 kHz  |C P| -4.25 dB  -130.08 deg");
    t.keys(&["Right"]);
    t.wait_for("f 1.101 kHz");
    // Open a preset file from a path typed at the prompt.
    t.keys(&["o"]);
    t.wait_for("open preset file: _");
    t.keys(&["-l", "presets/wafer-stage.ron"]);
    t.wait_for("open preset file: presets/wafer-stage.ron_");
    t.keys(&["Enter"]);
    t.wait_all(&["opened presets/wafer-stage.ron", "(file)"]);
    t.keys(&["q"]);
    t.assert_restored("0");
}

#[test]
fn a_panic_restores_the_terminal_before_the_report() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("panic");
    t.start_with_env(
        "SEEKBENCH_FAULT=panic RUST_BACKTRACE=0 RUST_LIB_BACKTRACE=0",
        "--ascii",
    );
    t.assert_restored("101");
    let p = t.cmd(&["capture-pane", "-p", "-S", "-500", "-t", "e2e"]);
    assert!(
        p.contains("panic injected after the first frame"),
        "color-eyre's report:\n{p}"
    );
}

#[test]
fn signals_restore_the_terminal() {
    if !tmux_here() {
        return;
    }
    for (tag, sig) in [("term", "TERM"), ("hup", "HUP"), ("int", "INT")] {
        let t = Tmux::new(tag);
        t.start("--ascii");
        t.wait_for("Metrics");
        let pid = t.bench_pid();
        let ok = Command::new("kill")
            .args([format!("-{sig}"), pid])
            .status()
            .unwrap();
        assert!(ok.success());
        t.assert_restored("0");
    }
}

#[test]
fn a_vanished_terminal_ends_the_bench_instead_of_spinning() {
    if !tmux_here() {
        return;
    }
    // tmux killed with the bench in it: the pty is gone and reads hit end-of-file forever.
    let t = Tmux::new("vanish");
    t.start("--ascii");
    t.wait_for("Metrics");
    let pid = t.bench_pid();
    t.cmd(&["kill-server"]);
    let t0 = Instant::now();
    while Command::new("kill")
        .args(["-0", &pid])
        .status()
        .unwrap()
        .success()
    {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "the bench outlived its terminal (pid {pid})"
        );
        sleep(Duration::from_millis(100));
    }
}

/// `TERM=vt100` (and `dumb`) get the ASCII bench without colour: the pane, read back
/// with its escape sequences (`capture-pane -e`), holds no colour and no character
/// outside 7-bit ASCII.
#[test]
fn a_vt100_gets_the_ascii_bench_without_colour() {
    if !tmux_here() {
        return;
    }
    for term in ["vt100", "dumb"] {
        let t = Tmux::new(&format!("plain-{term}"));
        t.start_with_env(&format!("TERM={term}"), "");
        t.wait_for("Metrics");
        let raw = t.cmd(&["capture-pane", "-e", "-p", "-t", "e2e"]);
        assert!(raw.is_ascii(), "{term}: non-ASCII cells:\n{raw}");
        // Every SGR sequence: bold and reverse video are fine, defaults (39, 49) too; a
        // foreground or background colour is not.
        for seq in raw.split("\u{1b}[").skip(1) {
            let Some(end) = seq.find('m') else { continue };
            for p in seq[..end].split(';').filter_map(|p| p.parse::<u32>().ok()) {
                let colour = matches!(p, 30..=38 | 40..=48 | 90..=97 | 100..=107);
                assert!(!colour, "{term}: colour {p} in\n{raw}");
            }
        }
        t.keys(&["q"]);
        t.assert_restored("0");
    }
}

/// A bench whose seeks run feedforward alone opens on the final-state screen, and its
/// seeks run with no key pressed (the run loop starts the screen's work by itself).
#[test]
fn a_bench_without_a_loop_opens_on_its_final_state_seeks() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("feedforward-alone");
    t.start("tests/fixtures/feedforward-alone.ron");
    let p = t.wait_all(&[
        "final-state control: feedforward alone on 3 members",
        "fsc-robust",
    ]);
    assert!(p.contains("8 FSC"), "{p}");
    t.keys(&["q"]);
    t.assert_restored("0");
}

#[test]
fn a_bench_without_a_compensator_opens_on_its_seeks_and_its_loop_screens_say_there_is_none() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("no-compensator");
    t.start("tests/fixtures/no-compensator.ron");
    t.wait_all(&[
        "final-state control: feedforward alone on 3 members",
        "fsc-robust",
    ]);
    t.keys(&["1"]);
    let p = t.wait_all(&["This bench has no loop", "no loop (feedback: false)"]);
    assert!(p.contains("Its seeks are on screen 8"), "{p}");
    t.keys(&["q"]);
    t.assert_restored("0");
}

/// A long batch run in a terminal draws its progress bar on stderr from the bar's own
/// thread, and ends: the bar moves, and the run's exit and output follow. (The batch
/// used to hold stderr locked for the whole run, so the bar's thread waited for it
/// forever at its first draw and the run, joining that thread, never ended.)
#[test]
fn a_long_batch_run_shows_its_progress_and_ends() {
    if !tmux_here() {
        return;
    }
    for (tag, args) in [
        (
            "adapt",
            "--batch disk-drive --adapt population --members 400 --seeks 10 --noise 0.001",
        ),
        (
            "population",
            "--batch disk-drive --population --members 600000",
        ),
    ] {
        let t = Tmux::new(&format!("bar-{tag}"));
        t.start(&format!("{args} > /dev/null"));
        let p = t.wait_until("the bar past its start", |p| {
            p.contains("members, ") && !p.contains(" 0/") || p.contains("EXIT=")
        });
        assert!(
            p.contains("members, ") || p.contains("EXIT=0"),
            "{tag}: no bar; pane:\n{p}"
        );
        // The test asks that the run ends (it used to hang), not how fast: a debug
        // build's 600 000 members take about 15 s on a 2-core machine.
        let p = t.wait_within(Duration::from_secs(180), "the run's end", |p| {
            p.contains("EXIT=")
        });
        assert!(p.contains("EXIT=0"), "{tag}: pane:\n{p}");
    }
}

/// The knobs in a real terminal: `t` lists the bench's numbers, Right on the loop gain
/// changes the ta readout, and `W` writes a file that `--batch` runs to the number the
/// screen shows.
#[test]
fn knobs_turn_the_loop_gain_and_w_writes_what_batch_runs() {
    if !tmux_here() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("disk-drive.ron");
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/disk-drive.ron"),
        &file,
    )
    .unwrap();
    let t = Tmux::new("knobs");
    t.start(file.to_str().unwrap());
    t.wait_all(&["ta at this td", "PI  2.50 (10)"]);
    t.keys(&["t"]);
    t.wait_all(&["Knobs 1/", "compensator.gain", "277.7"]);
    for _ in 0..10 {
        t.keys(&["Down"]);
    }
    t.wait_for("Knobs 11/");
    t.keys(&["Right", "Right", "Right", "Right", "Right"]);
    let p = t.wait_all(&["291.866 was 277.7", "PI  3.00 (12)"]);
    assert!(p.contains("*compensator.gain"), "{p}");
    t.keys(&["W"]);
    t.wait_for("disk-drive-tuned.ron (1 value changed");
    t.keys(&["q"]);
    t.assert_restored("0");
    let out = Command::new(env!("CARGO_BIN_EXE_seekbench"))
        .args(["--batch"])
        .arg(dir.path().join("disk-drive-tuned.ron"))
        .args(["--format", "csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.starts_with("disk-drive-tuned,nominal,pi,td,1.0000,12,")),
        "{csv}"
    );
}

#[test]
fn the_reference_cursor_and_the_loop_plots_in_a_real_terminal() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("scope");
    t.start("");
    t.wait_all(&["ta at this td", "PI  2.50 (10)"]);
    t.keys(&["Right", "Right", "Right", "c"]);
    t.wait_for("reference cursor at k 3");
    t.keys(&["Right", "Right", "Right", "Right"]);
    let p = t.wait_for("ref 3");
    assert!(
        p.contains("t 4 smp = ") && p.contains("= 1.00 units"),
        "{p}"
    );
    t.keys(&["n"]);
    t.wait_all(&["angle C P [deg]", "|S| ", "Ms 4.45 dB"]);
    t.keys(&["n"]);
    t.wait_all(&["Nyquist C P", "MM 0.60", "|1 + C P|"]);
    t.keys(&["q"]);
    t.assert_restored("0");
}

#[test]
fn the_nss_design_screen_at_80x24_reaches_both_architectures_with_peak_u_in_digits() {
    if !tmux_here() {
        return;
    }
    let t = Tmux::new("nss-design");
    t.start("");
    t.wait_all(&["ta at this td", "PI  2.50 (10)"]);
    t.cmd(&["resize-window", "-t", "e2e", "-x", "80", "-y", "24"]);
    t.wait_for("preset ◂ Disk drive");
    // The presets list: the NSS benchmark's 10-track move is the seventh.
    for _ in 0..6 {
        t.keys(&["Down"]);
    }
    t.wait_for("Move 10: NSS");
    t.keys(&["6"]);
    let needles = [
        "PI  optimum",
        "CLI optimum",
        "PI  bang-bang",
        "CLI bang-bang",
    ];
    let p = t.wait_within(Duration::from_secs(120), "both architectures' rows", |p| {
        needles.iter().all(|n| p.contains(n))
    });
    // Peak |u| of the bang-bang rows (about 0.006 A) in significant digits, never 0.
    let row = p.lines().find(|l| l.contains("PI  bang-bang")).unwrap();
    assert!(row.contains("0.006"), "{p}");
    t.keys(&["q"]);
    t.assert_restored("0");
}
