//! The interactive bench: ratatui + crossterm, the only module that knows the terminal.
//!
//! - [`app`]: the state, plain data, its modes in [`modes`]; [`results`]: what is
//!   computed for it through the core and the report layer; [`update`]: messages change
//!   it; [`keymap`]: keys become messages through one table; [`view`]: pure rendering;
//!   [`effects`]: export and reload, the only disk access; [`jobs`]: background work,
//!   cancellable.
//! - [`run_app`] is generic over the backend and the event source, so tests drive it with
//!   a `TestBackend` and a scripted list of events.
//! - The terminal is always restored: on quit, on a panic (the hook restores it before
//!   color-eyre's report is printed), on Ctrl-C, and on SIGINT, SIGTERM and SIGHUP (the
//!   last one is a dropped SSH session).

pub mod app;
pub mod effects;
pub(crate) mod format;
pub mod jobs;
pub mod keymap;
pub mod knobs;
pub mod modes;
pub mod results;
pub mod theme;
pub mod update;
pub mod view;
pub mod widgets;

use std::{
    io,
    path::{Path, PathBuf},
    sync::{
        Arc,
        atomic::{AtomicBool, Ordering},
    },
    time::Duration,
};

use color_eyre::eyre::{Result, WrapErr, eyre};
use ratatui::{
    Terminal,
    backend::Backend,
    crossterm::event::{self, Event, KeyEventKind},
};

use crate::preset::{self, Source};
use app::{App, PresetEntry};
use keymap::{Message, message_for};

/// Frame period while the cursor plays.
pub const TICK: Duration = Duration::from_millis(33);
/// How often an idle bench wakes to look at the signal flags (it does not redraw).
pub const IDLE_WAKE: Duration = Duration::from_millis(250);

/// Where events come from: the terminal, or a test's script.
pub trait EventSource {
    /// The next event within `timeout`, or `None`.
    fn next(&mut self, timeout: Duration) -> io::Result<Option<Event>>;

    /// True when no event will ever come again (a finished script); the terminal never
    /// runs out.
    fn exhausted(&self) -> bool {
        false
    }

    /// True for a real terminal (a closed one ends the loop even while playing).
    fn is_terminal(&self) -> bool {
        true
    }

    /// True when another event is already waiting: the loop takes it before it draws, so
    /// that pasted text or key repeat costs one frame, not one per key.
    fn pending(&mut self) -> bool {
        false
    }
}

/// Events from the real terminal.
///
/// A hung-up terminal (a dropped SSH session whose SIGHUP never reached us, a killed
/// tmux server) reads as end-of-file forever, and crossterm's `poll` spins on it. Before
/// every poll the controlling terminal is asked whether it is still one: after a hangup
/// its ioctls fail, and the bench ends instead of burning a core.
pub struct TerminalEvents {
    tty: Option<std::fs::File>,
    closed: bool,
}

impl TerminalEvents {
    /// Events from the controlling terminal.
    pub fn new() -> Self {
        Self {
            tty: std::fs::File::open("/dev/tty").ok(),
            closed: false,
        }
    }

    fn alive(&self) -> bool {
        use std::io::IsTerminal;
        match &self.tty {
            Some(t) => t.is_terminal(),
            None => io::stdin().is_terminal(),
        }
    }
}

impl Default for TerminalEvents {
    fn default() -> Self {
        Self::new()
    }
}

impl EventSource for TerminalEvents {
    fn next(&mut self, timeout: Duration) -> io::Result<Option<Event>> {
        if !self.alive() {
            self.closed = true;
            return Ok(None);
        }
        if event::poll(timeout)? {
            event::read().map(Some)
        } else {
            Ok(None)
        }
    }

    fn exhausted(&self) -> bool {
        self.closed
    }

    fn pending(&mut self) -> bool {
        self.alive() && event::poll(Duration::ZERO).unwrap_or(false)
    }
}

/// A scripted event list (tests, benchmarks): returns its events in order, then asks to
/// quit by returning `None` forever.
pub struct ScriptedEvents {
    events: std::collections::VecDeque<Event>,
}

impl ScriptedEvents {
    /// A script.
    pub fn new(events: impl IntoIterator<Item = Event>) -> Self {
        Self {
            events: events.into_iter().collect(),
        }
    }

    /// True when every event was delivered.
    pub fn is_done(&self) -> bool {
        self.events.is_empty()
    }
}

impl EventSource for ScriptedEvents {
    fn next(&mut self, _timeout: Duration) -> io::Result<Option<Event>> {
        Ok(self.events.pop_front())
    }

    fn exhausted(&self) -> bool {
        self.is_done()
    }

    fn is_terminal(&self) -> bool {
        false
    }
}

/// The message of a terminal event (resizes redraw, other events are ignored).
pub fn message_of(ev: &Event) -> Option<Message> {
    match ev {
        Event::Key(k) if k.kind != KeyEventKind::Release => message_for(*k),
        _ => None,
    }
}

/// Most events taken between two frames while more are waiting.
const MAX_EVENTS_PER_FRAME: usize = 256;

/// Run the bench until quit, a stop signal, or the end of a scripted source.
/// `on_frame` sees every drawn frame (tests snapshot them; the real loop ignores it).
pub fn run_app<B, E>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &mut E,
    stop: &AtomicBool,
    mut on_frame: impl FnMut(&Terminal<B>),
) -> Result<()>
where
    B: Backend,
    B::Error: std::error::Error + Send + Sync + 'static,
    E: EventSource,
{
    // The background work the app asks for, owned here, not by the app state.
    let mut jobs = jobs::Jobs::default();
    let mut dirty = true;
    // Events taken since the last frame: waiting ones are taken first (one frame for a
    // paste), but never more than this many between two frames.
    let mut undrawn = 0;
    while !app.quit && !stop.load(Ordering::Relaxed) {
        if dirty && (undrawn >= MAX_EVENTS_PER_FRAME || !events.pending()) {
            terminal
                .draw(|f| view::render(app, f))
                .wrap_err("drawing the bench")?;
            on_frame(terminal);
            dirty = false;
            undrawn = 0;
        }
        undrawn += 1;
        let timeout = if app.cursor.playing || app.is_busy() {
            TICK
        } else {
            IDLE_WAKE
        };
        match events.next(timeout).wrap_err("reading the terminal")? {
            Some(Event::Resize(..)) => dirty = true,
            Some(Event::Key(key)) if app.prompt.is_some() => {
                // The path prompt takes every key until Enter or Esc.
                app.status = None;
                if let Some(effect) = update::prompt_key(app, key) {
                    effects::perform(app, &mut jobs, effect);
                }
                app.log_status(None);
                dirty = true;
            }
            Some(ev) => {
                if let Some(msg) = message_of(&ev) {
                    app.status = None;
                    if let Some(effect) = update::update(app, msg) {
                        effects::perform(app, &mut jobs, effect);
                    }
                    app.log_status(None);
                    dirty = true;
                }
            }
            None if app.cursor.playing => {
                if let Some(effect) = update::update(app, Message::Tick) {
                    effects::perform(app, &mut jobs, effect);
                }
                dirty = true;
            }
            None => {}
        }
        // The screen on view may need work no key asked for: a bench that opens on the
        // final-state screen (`feedback: false`), or one opened there with `o`.
        if app.ui.screen.has_work() && !app.is_busy() {
            effects::perform(app, &mut jobs, update::Effect::ScreenWork);
            dirty |= app.is_busy();
        }
        let before = app.status.clone();
        if app.poll_jobs(&mut jobs) {
            app.log_status(before.as_deref());
            dirty = true;
        }
        if events.exhausted() && (!app.cursor.playing || events.is_terminal()) {
            break;
        }
    }
    Ok(())
}

/// The presets the bench opens: with no paths, the built-ins and `./presets/*.ron` (a
/// file replaces the built-in of the same name); with paths, exactly those files (a
/// directory gives its `*.ron` files, a built-in's name that built-in), in the order
/// given.
pub fn sources(paths: &[PathBuf]) -> Result<Vec<Source>> {
    let say = |errors: Vec<preset::PresetError>| {
        eyre!(
            "{}",
            errors
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n")
        )
    };
    if paths.is_empty() {
        let local = Path::new("presets");
        let files = if local.is_dir() {
            let files = preset::ron_files(local).map_err(say)?;
            preset::resolve(&files, false).map_err(say)?
        } else {
            Vec::new()
        };
        return Ok(preset::merge(files));
    }
    preset::resolve(paths, true).map_err(say)
}

/// True when the locale says UTF-8 (`LC_ALL`, `LC_CTYPE`, `LANG`, first set wins).
pub fn locale_is_utf8() -> bool {
    ["LC_ALL", "LC_CTYPE", "LANG"]
        .iter()
        .find_map(|v| std::env::var(v).ok().filter(|s| !s.is_empty()))
        .is_some_and(|s| {
            let s = s.to_ascii_lowercase();
            s.contains("utf-8") || s.contains("utf8")
        })
}

/// What the terminal can show, from the environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// 7-bit ASCII only (no box drawing, no braille).
    pub ascii: bool,
    /// Colour.
    pub color: bool,
}

impl Capabilities {
    /// From `TERM`, `NO_COLOR` and whether the locale is UTF-8: `TERM=dumb` and the DEC
    /// VT terminals (`vt100`, `vt220`, …) get ASCII without colour, as does an unset
    /// `TERM`; `NO_COLOR` (non-empty) turns colour off; a locale that is not UTF-8 turns
    /// ASCII on.
    pub fn of(term: Option<&str>, no_color: Option<&str>, utf8_locale: bool) -> Self {
        let term = term.unwrap_or("").to_ascii_lowercase();
        let plain = term.is_empty() || term == "dumb" || term.starts_with("vt");
        Capabilities {
            ascii: plain || !utf8_locale,
            color: !plain && no_color.is_none_or(str::is_empty),
        }
    }

    /// Of this process's environment.
    pub fn from_env() -> Self {
        let term = std::env::var("TERM").ok();
        let no_color = std::env::var("NO_COLOR").ok();
        Self::of(term.as_deref(), no_color.as_deref(), locale_is_utf8())
    }
}

/// How the bench is opened.
#[derive(Debug, Clone)]
pub struct Options {
    /// Preset files, directories or built-in names (empty: built-ins and ./presets).
    pub paths: Vec<PathBuf>,
    /// Draw with ASCII only, whatever the terminal can do.
    pub ascii: bool,
    /// The population work budget.
    pub budget: f64,
}

/// Open the bench in the terminal.
pub fn run(opts: &Options) -> Result<()> {
    color_eyre::install()?;
    let presets: Vec<PresetEntry> = sources(&opts.paths)?
        .into_iter()
        .map(PresetEntry::load)
        .collect();
    let caps = Capabilities::from_env();
    let mut app = App::new(presets, opts.ascii || caps.ascii, caps.color);
    app.budget = opts.budget;

    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .wrap_err("installing signal handlers")?;
    }
    // ratatui's init installs a panic hook that restores the terminal, then calls the
    // previous hook (color-eyre's), so the report is printed on a sane terminal.
    let done = Arc::new(AtomicBool::new(false));
    spawn_watchdog(Arc::clone(&stop), Arc::clone(&done));
    // Fault injection for the restore tests: `SEEKBENCH_FAULT=panic` panics after the
    // first frame is on the screen.
    let inject_panic = std::env::var_os("SEEKBENCH_FAULT").is_some_and(|v| v == "panic");
    let mut terminal = ratatui::try_init().wrap_err("opening the terminal")?;
    let result = run_app(
        &mut terminal,
        &mut app,
        &mut TerminalEvents::new(),
        &stop,
        |_| {
            assert!(
                !inject_panic,
                "SEEKBENCH_FAULT=panic: a panic injected after the first frame"
            );
        },
    );
    ratatui::restore();
    done.store(true, Ordering::Relaxed);
    result
}

/// How often the watchdog looks at the terminal and the stop flag.
const WATCHDOG_PERIOD: Duration = Duration::from_millis(200);
/// How long the main thread gets to end by itself once it should stop.
const WATCHDOG_GRACE: Duration = Duration::from_secs(1);

/// A thread that ends the bench when its terminal is gone.
///
/// crossterm 0.29 spins forever inside `event::poll` once the tty hangs up (its read loop
/// retries on end-of-file; crossterm issue #793, fix pending in PR #1067), so neither the
/// SIGHUP flag nor a liveness check in the main loop is ever looked at again. The
/// watchdog raises the stop flag when the controlling terminal stops being one, and if
/// the main thread has not ended a second later, it restores what can be restored and
/// exits the process (status 0: a hangup is the user leaving, not a failure).
fn spawn_watchdog(stop: Arc<AtomicBool>, done: Arc<AtomicBool>) {
    use std::io::IsTerminal;
    let tty = std::fs::File::open("/dev/tty").ok();
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(WATCHDOG_PERIOD);
            if done.load(Ordering::Relaxed) {
                return;
            }
            if tty.as_ref().is_some_and(|t| !t.is_terminal()) {
                stop.store(true, Ordering::Relaxed);
            }
            if stop.load(Ordering::Relaxed) {
                let t0 = std::time::Instant::now();
                while t0.elapsed() < WATCHDOG_GRACE {
                    std::thread::sleep(WATCHDOG_PERIOD);
                    if done.load(Ordering::Relaxed) {
                        return;
                    }
                }
                let _ = ratatui::try_restore();
                std::process::exit(0);
            }
        }
    });
}
