//! Messages change the state. Pure except for the two effects that touch the disk,
//! which are returned to the caller and carried out by [`super::effects`].

use super::{
    app::{App, BANDS, Focus, Overlay, SPEEDS},
    keymap::Message,
};

/// Work that leaves the process: done by the run loop after `update`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Write the current seek and sweep to CSV.
    Export,
    /// Re-read the preset files.
    Reload,
}

/// Apply `msg` to the bench.
pub fn update(app: &mut App, msg: Message) -> Option<Effect> {
    if app.overlay == Overlay::Help
        && !matches!(
            msg,
            Message::Help | Message::CloseOverlay | Message::Quit | Message::Tick
        )
    {
        // Any other key closes the help first, as pagers do.
        app.overlay = Overlay::None;
        return None;
    }
    match msg {
        Message::Quit => app.quit = true,
        Message::Show(s) => app.screen = s,
        Message::NextScreen => app.screen = app.screen.next(),
        Message::PrevScreen => app.screen = app.screen.prev(),
        Message::CycleMethod => app.cycle_method(),
        Message::OpenWorst => open_worst(app),
        Message::Up => move_selection(app, -1),
        Message::Down => move_selection(app, 1),
        Message::ToggleFocus => {
            app.focus = match app.focus {
                Focus::Presets => Focus::Cases,
                Focus::Cases => Focus::Presets,
            };
        }
        Message::ToggleArch => app.view = app.view.next(),
        Message::TdShorter => step_td(app, true),
        Message::TdLonger => step_td(app, false),
        Message::BandTighter | Message::BandWider => {
            let next = if msg == Message::BandTighter {
                BANDS.iter().rev().find(|&&b| b < app.band - 1e-12)
            } else {
                BANDS.iter().find(|&&b| b > app.band + 1e-12)
            };
            if let Some(&b) = next {
                app.band = b;
                app.recompute_band();
                app.status = Some(format!("settle band ±{} %", 100.0 * app.band));
            }
        }
        Message::CycleMarkers => {
            app.markers = app.markers.next();
            app.status = Some(format!("markers: {}", app.markers.name()));
        }
        Message::Export => return Some(Effect::Export),
        Message::Reload => return Some(Effect::Reload),
        Message::Help => {
            app.overlay = if app.overlay == Overlay::Help {
                Overlay::None
            } else {
                Overlay::Help
            };
        }
        Message::CloseOverlay => app.overlay = Overlay::None,
        Message::PlayPause => {
            if !app.playing && app.cursor + 1 >= app.seek_window() {
                app.cursor = 0;
            }
            app.playing = !app.playing;
        }
        Message::StepBack => {
            app.playing = false;
            app.cursor = app.cursor.saturating_sub(1);
        }
        Message::StepForward => {
            app.playing = false;
            app.cursor = (app.cursor + 1).min(app.seek_len().saturating_sub(1));
        }
        Message::Faster | Message::Slower => {
            let i = SPEEDS.iter().position(|&s| s == app.speed).unwrap_or(0);
            let j = if msg == Message::Faster {
                (i + 1).min(SPEEDS.len() - 1)
            } else {
                i.saturating_sub(1)
            };
            app.speed = SPEEDS[j];
            app.status = Some(format!("speed: {} sample(s) per frame", app.speed));
        }
        Message::Restart => app.cursor = 0,
        Message::Tick => {
            if app.playing {
                let end = app.seek_window().saturating_sub(1);
                app.cursor = (app.cursor + app.speed).min(end);
                if app.cursor >= end {
                    app.playing = false;
                }
            }
        }
    }
    if app.screen == super::app::Screen::Population {
        app.ensure_population();
    }
    None
}

/// The next shorter (more aggressive) or longer `td` of the sweep, re-simulated.
fn step_td(app: &mut App, shorter: bool) {
    let n = app.results.as_ref().map_or(0, |r| r.study.sweep.len());
    // The sweep runs long to short: shorter td is the next index.
    let i = if shorter {
        (app.td_index + 1).min(n.saturating_sub(1))
    } else {
        app.td_index.saturating_sub(1)
    };
    if i != app.td_index {
        app.td_index = i;
        app.recompute_seeks();
    }
}

/// Open the population's worst PI member as a case in the seek screen.
fn open_worst(app: &mut App) {
    app.ensure_population();
    let worst = app
        .results
        .as_ref()
        .and_then(|r| r.population.as_ref())
        .and_then(|p| p.worst(crate::inverse::Arch::Pi))
        .map(|m| m.index);
    match worst {
        Some(i) => app.open_member(i),
        None if app.is_busy() => {
            app.status = Some("the population is still running; try again when it is done".into());
        }
        None if app
            .results
            .as_ref()
            .is_some_and(|r| r.study.population.is_some()) =>
        {
            app.status = Some("the population has no member to open".into());
        }
        None => app.status = Some("this preset declares no population".into()),
    }
}

fn move_selection(app: &mut App, step: isize) {
    match app.focus {
        Focus::Presets => {
            let n = app.presets.len();
            let i = (app.preset as isize + step).clamp(0, n as isize - 1) as usize;
            if i != app.preset {
                app.select_preset(i);
                app.cursor = 0;
            }
        }
        Focus::Cases => {
            let n = app.results.as_ref().map_or(0, |r| r.study.cases.len());
            if n == 0 {
                return;
            }
            let i = (app.case as isize + step).clamp(0, n as isize - 1) as usize;
            if i != app.case {
                app.case = i;
                app.recompute_seeks();
            }
        }
    }
}
