//! The command line's progress bar for long population runs: drawn on stderr when it is
//! a terminal and the run's estimated work is above about a second's, from the run's
//! own count of finished members.

use crate::population::Progress;

/// Work above which a run shows its progress (about a second on two cores).
#[cfg(feature = "cli")]
const PROGRESS_WORK: f64 = 4e9;

/// Run `f` with a bar of `count` members labelled `label` when `work` is long enough to
/// want one and stderr is a terminal; `f` counts its members on the [`Progress`] it is
/// given.
#[cfg(feature = "cli")]
pub fn with_bar<T: Send>(
    count: usize,
    work: f64,
    label: &str,
    f: impl FnOnce(&Progress) -> T + Send,
) -> T {
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicBool, Ordering};
    let progress = Progress::default();
    if !std::io::stderr().is_terminal() || work <= PROGRESS_WORK {
        return f(&progress);
    }
    let finished = AtomicBool::new(false);
    let bar = indicatif::ProgressBar::new(count as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        // The label takes what the line leaves, cut to fit: a line wider than the
        // terminal wraps, and each redraw would then start a new line.
        "{wide_msg} [{bar:20}] {pos}/{len} members, {elapsed} (about {eta} left)",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(label.to_string());
    let result = std::thread::scope(|scope| {
        scope.spawn(|| {
            while !finished.load(Ordering::Relaxed) {
                bar.set_position(progress.done() as u64);
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
        });
        let r = f(&progress);
        finished.store(true, Ordering::Relaxed);
        r
    });
    bar.finish_and_clear();
    result
}

/// Without the command line there is no bar to draw: `f` alone.
#[cfg(not(feature = "cli"))]
pub fn with_bar<T: Send>(
    _count: usize,
    _work: f64,
    _label: &str,
    f: impl FnOnce(&Progress) -> T + Send,
) -> T {
    f(&Progress::default())
}
