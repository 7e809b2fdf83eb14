//! Driving the bench's app state as its run loop does, without a terminal: messages go
//! through `update`, the work they ask for is performed with the test's own background
//! jobs (each test runs on a thread of its own, so each has its own), and finished jobs
//! are taken as the loop takes them between frames.
#![allow(dead_code)]

use std::cell::RefCell;

use seekbench::tui::{
    app::{App, PresetEntry},
    effects,
    jobs::Jobs,
    keymap::Message,
    update::{self, Effect},
};

thread_local! {
    /// The test's background jobs, owned here as the run loop owns them.
    pub static JOBS: RefCell<Jobs> = RefCell::new(Jobs::default());
}

/// A message as the run loop handles it: `update`, then the screen's work it asks for
/// (other effects are returned to the test, which performs them or not).
pub fn update(a: &mut App, m: Message) -> Option<Effect> {
    match update::update(a, m) {
        Some(Effect::ScreenWork) => {
            perform(a, Effect::ScreenWork);
            None
        }
        other => other,
    }
}

/// Carry out `e` as the run loop does, with the test's jobs.
pub fn perform(a: &mut App, e: Effect) {
    JOBS.with(|j| effects::perform(a, &mut j.borrow_mut(), e));
}

/// Take finished background work, as the run loop does between frames.
pub fn poll_jobs(a: &mut App) -> bool {
    JOBS.with(|j| a.poll_jobs(&mut j.borrow_mut()))
}

/// What the bench draws on a `w`×`h` terminal, row by row (rows joined by newlines).
pub fn screen_text(a: &App, w: u16, h: u16) -> String {
    use ratatui::{Terminal, backend::TestBackend};
    let mut t = Terminal::new(TestBackend::new(w, h)).expect("a test terminal");
    t.draw(|f| seekbench::tui::view::render(a, f))
        .expect("a frame");
    let buf = t.backend().buffer();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The bench, ASCII and without colour, on one preset given by its id and text.
pub fn app_of(id: &str, text: String) -> App {
    let study = seekbench::preset::load_str(&text).expect("the preset loads");
    let entry = PresetEntry {
        source: seekbench::preset::Source {
            id: id.into(),
            origin: seekbench::preset::Origin::Builtin,
            text,
            select_move: None,
        },
        study: Ok(study),
    };
    App::new(vec![entry], true, false)
}

/// The bench on one move of a built-in preset (`nss-hdd@10`), as the bench lists it.
pub fn app_on_move(id: &str) -> App {
    let src = seekbench::preset::expand(seekbench::preset::builtin())
        .into_iter()
        .find(|s| s.id == id)
        .expect("a built-in move");
    let study = src.load();
    App::new(vec![PresetEntry { source: src, study }], true, false)
}

/// Take finished background work until `done` holds, as the run loop does between
/// frames (a tick at a time, so the screen's work starts as it would on a terminal);
/// `what` names it if it never does.
pub fn wait_until(a: &mut App, what: &str, done: impl Fn(&App) -> bool) {
    let mut polls = 0;
    while !done(a) {
        if let Some(e) = update(a, Message::Tick) {
            perform(a, e);
        }
        poll_jobs(a);
        std::thread::sleep(std::time::Duration::from_millis(10));
        polls += 1;
        assert!(polls < 60_000, "{what} never finished");
    }
}

/// The bench on the disk drive's preset file with its population cut to `count`
/// members (a design or population that runs at once in a test).
pub fn disk_drive_with(count: usize) -> App {
    let ron = std::fs::read_to_string("presets/disk-drive.ron")
        .expect("the disk drive's preset")
        .replace("count: 1000,", &format!("count: {count},"));
    app_of("disk-drive", ron)
}
