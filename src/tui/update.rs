//! Messages change the state. Pure except for the two effects that touch the disk,
//! which are returned to the caller and carried out by [`super::effects`].

use std::path::PathBuf;

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::widgets::plot::Markers;
use super::{
    app::{App, BANDS, FREQ_STEPS_PER_DECADE, Focus, Overlay, Pinned, Prompt, SPEEDS, Screen},
    keymap::Message,
    modes::PromptFor,
};
use crate::inverse::{Arch, PerArch};

mod design_knobs;
mod members;
mod seek_view;

use design_knobs::{cycle_intersample, cycle_method};
pub use members::browse_order;
use seek_view::{pan, seek_view, time_zoom};

/// What `update` asks the run loop to do: work that leaves the process (files) or takes
/// longer than a key press should (populations, designs, learning seeks). `update` itself
/// only changes the state in memory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Effect {
    /// Start (or run, when small) what the screen on view needs: the population, the
    /// design, or the seeks that learn.
    ScreenWork,
    /// Write the current seeks and the sweep to CSV.
    Export,
    /// Re-read the preset files.
    Reload,
    /// Read a preset file and show it.
    Open(PathBuf),
}

/// A key while the path prompt is open: typed into it, `Enter` opens the file, `Esc`
/// (or Ctrl-C) closes the prompt.
pub fn prompt_key(app: &mut App, key: KeyEvent) -> Option<Effect> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let prompt = app.prompt.as_mut()?;
    match key.code {
        KeyCode::Esc => cancel_prompt(app),
        KeyCode::Char('c') if key.modifiers.contains(KeyModifiers::CONTROL) => cancel_prompt(app),
        KeyCode::Char('u') if key.modifiers.contains(KeyModifiers::CONTROL) => {
            prompt.text.clear();
        }
        KeyCode::Backspace => {
            prompt.text.pop();
        }
        KeyCode::Enter if prompt.purpose == PromptFor::KnobValue => {
            let text = std::mem::take(&mut prompt.text);
            app.prompt = None;
            super::knobs::set_typed(app, &text);
        }
        KeyCode::Enter => {
            let text = prompt.text.trim().to_string();
            app.prompt = None;
            if text.is_empty() {
                app.status = Some("open: no path given".into());
                return None;
            }
            return Some(Effect::Open(expand_home(&text)));
        }
        KeyCode::Char(c) if !c.is_control() => {
            if prompt.text.chars().count() < crate::limits::MAX_PROMPT_CHARS {
                prompt.text.push(c);
            } else {
                app.status = Some(format!(
                    "open: a path is at most {} characters; the rest of the input is dropped",
                    crate::limits::MAX_PROMPT_CHARS
                ));
            }
        }
        _ => {}
    }
    None
}

/// `~/x` as the shell would read it.
fn expand_home(text: &str) -> PathBuf {
    match (text.strip_prefix("~/"), std::env::var_os("HOME")) {
        (Some(rest), Some(home)) => PathBuf::from(home).join(rest),
        _ => PathBuf::from(text),
    }
}

/// Up/Down and PgUp/PgDn while the help is open scroll its key table where it is
/// taller than the terminal (the view clamps); true when `msg` did.
fn scroll_help(app: &mut App, msg: Message) -> bool {
    let by = match msg {
        Message::Up => -1,
        Message::Down => 1,
        Message::PageBack => -10,
        Message::PageForward => 10,
        _ => return false,
    };
    if app.ui.overlay != Overlay::Help {
        return false;
    }
    app.ui.help_scroll = app.ui.help_scroll.saturating_add_signed(by);
    true
}

/// The knobs panel's keys while it is open: Up/Down select, Left/Right turn
/// (Shift: a tenth of the step), `W` writes, `t` closes; any other key goes on (and
/// closes it, as any overlay). `t` and `W` work from anywhere.
fn knobs_key(app: &mut App, msg: Message) -> bool {
    use crate::preset::knobs::Turn;
    match msg {
        Message::Knobs => super::knobs::toggle(app),
        Message::WriteBench => super::knobs::write(app),
        _ if app.ui.overlay != Overlay::Knobs => return false,
        Message::Up => super::knobs::select(app, -1),
        Message::Down => super::knobs::select(app, 1),
        Message::PageBack => super::knobs::select(app, -10),
        Message::PageForward => super::knobs::select(app, 10),
        Message::StepBack => super::knobs::turn(app, Turn::Down),
        Message::StepForward => super::knobs::turn(app, Turn::Up),
        Message::FineBack => super::knobs::turn(app, Turn::FineDown),
        Message::FineForward => super::knobs::turn(app, Turn::FineUp),
        Message::ToggleFocus => super::knobs::type_value(app),
        _ => return false,
    }
    true
}

/// Esc or Ctrl-C in a prompt: closed, nothing done.
fn cancel_prompt(app: &mut App) {
    let what = match app.prompt.take().map(|p| p.purpose) {
        Some(PromptFor::KnobValue) => "knob value",
        _ => "open",
    };
    app.status = Some(format!("{what}: cancelled"));
}

/// `?` opens the keys (at their top), then the terms, then closes.
fn help_pages(app: &mut App) {
    app.ui.overlay = match app.ui.overlay {
        Overlay::Help => Overlay::Terms,
        Overlay::Terms => Overlay::None,
        _ => Overlay::Help,
    };
    app.ui.help_scroll = 0;
}

/// Apply `msg` to the bench.
pub fn update(app: &mut App, msg: Message) -> Option<Effect> {
    if taken_by_a_panel(app, msg) {
        return None;
    }
    if app.ui.overlay != Overlay::None
        && !matches!(
            msg,
            Message::Help | Message::Log | Message::CloseOverlay | Message::Quit | Message::Tick
        )
    {
        // Any other key closes the overlay first, as pagers do.
        app.ui.overlay = Overlay::None;
        return None;
    }
    match msg {
        Message::Quit => app.quit = true,
        Message::Show(s) => app.ui.screen = s,
        Message::NextScreen => app.ui.screen = app.ui.screen.next(),
        Message::PrevScreen => app.ui.screen = app.ui.screen.prev(),
        Message::CycleMethod => cycle_method(app),
        Message::CycleIntersample => cycle_intersample(app),
        Message::ToggleFeedback => app.toggle_feedback(),
        Message::OpenWorst => open_worst(app),
        Message::Zoom
        | Message::CycleSignal
        | Message::Pin
        | Message::Unpin
        | Message::Reference => {
            seek_view(app, msg);
        }
        Message::CycleFreqPlot => cycle_freq_plot(app),
        Message::TimeZoomIn | Message::TimeZoomOut => time_zoom(app, msg),
        Message::OpenFile => app.prompt = Some(Prompt::default()),
        Message::Up => move_selection(app, -1),
        Message::Down => move_selection(app, 1),
        Message::ToggleFocus if app.ui.screen == Screen::Sweep => open_sweep_seek(app),
        Message::ToggleFocus => {
            app.ui.focus = match app.ui.focus {
                Focus::Presets => Focus::Cases,
                Focus::Cases => Focus::Presets,
            };
        }
        Message::ToggleArch => app.ui.view = app.ui.view.next(),
        Message::ShorterSweepValue => step_sweep(app, true),
        Message::LongerSweepValue => step_sweep(app, false),
        Message::BandTighter => step_band(app, true),
        Message::BandWider => step_band(app, false),
        Message::CycleMarkers => cycle_markers(app),
        Message::Export => return Some(Effect::Export),
        Message::Reload => return Some(Effect::Reload),
        Message::Help => help_pages(app),
        Message::Log => {
            app.ui.overlay = if app.ui.overlay == Overlay::Log {
                Overlay::None
            } else {
                Overlay::Log
            }
        }
        Message::CloseOverlay => app.ui.overlay = Overlay::None,
        // Outside the knobs panel a fine step pans the seek window.
        Message::FineBack | Message::FineForward => pan(app, msg == Message::FineForward),
        // The knobs' keys (knobs_key has them).
        Message::Knobs | Message::WriteBench => {}
        Message::StepBack
        | Message::StepForward
        | Message::PageBack
        | Message::PageForward
        | Message::End
            if app.ui.screen == Screen::Sweep =>
        {
            sweep_cursor(app, msg);
        }
        Message::StepBack
        | Message::StepForward
        | Message::PageBack
        | Message::PageForward
        | Message::End
            if app.ui.screen == Screen::Frequency =>
        {
            freq_cursor(app, msg);
        }
        Message::StepBack | Message::StepForward | Message::End
            if app.ui.screen == Screen::Adapt =>
        {
            adapt_cursor(app, msg);
        }
        Message::PlayPause
        | Message::StepBack
        | Message::StepForward
        | Message::PageBack
        | Message::PageForward
        | Message::End
        | Message::Faster
        | Message::Slower
        | Message::Restart
        | Message::Tick => cursor(app, msg),
    }
    app.ui.screen.has_work().then_some(Effect::ScreenWork)
}

/// The keys a panel takes before the screens see them: the help's scrolling, the
/// knobs', screen 5's member cursor.
fn taken_by_a_panel(app: &mut App, msg: Message) -> bool {
    if scroll_help(app, msg) || knobs_key(app, msg) {
        return true;
    }
    if app.ui.overlay == Overlay::None && members::takes(app, msg) {
        members::members_key(app, msg);
        return true;
    }
    false
}

/// The td under the sweep cursor, opened in the seek screen (`Enter` on screen 2).
fn open_sweep_seek(app: &mut App) {
    app.ui.screen = Screen::Seek;
    app.cursor.k = 0;
    if let Some(v) = app.sweep_value() {
        app.status = Some(format!("seek at td {}", super::format::trim_float(v)));
    }
}

/// The frequency screen's lower plots (`n`), shown.
fn cycle_freq_plot(app: &mut App) {
    app.ui.freq_plot = app.ui.freq_plot.next();
    app.ui.screen = Screen::Frequency;
    app.status = Some(format!("frequency plots: {}", app.ui.freq_plot.name()));
}

/// The learning screen's arrows: the seek of the repetition shown.
fn adapt_cursor(app: &mut App, msg: Message) {
    let last = super::app::ADAPT_SEEKS - 1;
    app.adapt_seek = match msg {
        Message::StepBack => app.adapt_seek.saturating_sub(1),
        Message::StepForward => (app.adapt_seek + 1).min(last),
        _ => last,
    };
}

/// The next marker set, where it stays distinct.
fn cycle_markers(app: &mut App) {
    // Braille and half blocks draw every series with the same glyph: without
    // colour they cannot tell PI from CLI, and in ASCII mode they cannot be drawn.
    if app.ui.ascii || !app.ui.color {
        app.ui.markers = Markers::Ascii;
        app.status = Some(if app.ui.ascii {
            "markers: ASCII (the bench is in ASCII mode)".into()
        } else {
            "markers: ASCII (without colour only distinct glyphs tell the series apart)".into()
        });
    } else {
        app.ui.markers = app.ui.markers.next();
        app.status = Some(format!("markers: {}", app.ui.markers.name()));
    }
}

/// The cursor messages.
fn cursor(app: &mut App, msg: Message) {
    let (window, len) = (app.seek_window(), app.seek_len());
    let c = &mut app.cursor;
    match msg {
        Message::PlayPause => {
            if !c.playing && c.k + 1 >= window {
                c.k = 0;
            }
            c.playing = !c.playing;
        }
        Message::StepBack => {
            c.playing = false;
            c.k = c.k.saturating_sub(1);
        }
        Message::StepForward => {
            c.playing = false;
            c.k = (c.k + 1).min(len.saturating_sub(1));
        }
        Message::PageBack => {
            c.playing = false;
            c.k = c.k.saturating_sub((window / 10).max(1));
        }
        Message::PageForward => {
            c.playing = false;
            c.k = (c.k + (window / 10).max(1)).min(len.saturating_sub(1));
        }
        Message::End => {
            c.playing = false;
            c.k = len.saturating_sub(1);
        }
        Message::Faster | Message::Slower => {
            let i = SPEEDS
                .iter()
                .position(|&s| s == (c.speed, c.period))
                .unwrap_or(3);
            let j = if msg == Message::Faster {
                (i + 1).min(SPEEDS.len() - 1)
            } else {
                i.saturating_sub(1)
            };
            (c.speed, c.period) = SPEEDS[j];
            c.ticks = 0;
            app.status = Some(if c.period > 1 {
                format!("speed: a sample every {} frames", c.period)
            } else {
                format!("speed: {} sample(s) per frame", c.speed)
            });
        }
        Message::Restart => c.k = 0,
        Message::Tick if c.playing => {
            c.ticks += 1;
            if c.ticks < c.period {
                return;
            }
            c.ticks = 0;
            // Playback stops where the plot's window ends, or at the horizon once the
            // cursor has been moved past the window.
            let end = if c.k + 1 < window {
                window.saturating_sub(1)
            } else {
                len.saturating_sub(1)
            };
            c.k = (c.k + c.speed).min(end);
            if c.k >= end {
                c.playing = false;
            }
        }
        _ => {}
    }
}

/// The sweep screen's td cursor: Left/Right one sweep value, PgUp/PgDn a tenth of the
/// sweep, End the shortest td.
fn sweep_cursor(app: &mut App, msg: Message) {
    let n = app.study().map_or(0, |s| s.sweep_values().len());
    if n == 0 {
        return;
    }
    let cur = app.selection.sweep_index;
    let page = (n / 10).max(1);
    // The sweep runs from long to short td; the plot's axis from short to long, so
    // Right (towards longer td) is a lower index.
    let i = match msg {
        Message::StepBack => (cur + 1).min(n - 1),
        Message::StepForward => cur.saturating_sub(1),
        Message::PageBack => (cur + page).min(n - 1),
        Message::PageForward => cur.saturating_sub(page),
        _ => n - 1,
    };
    if i != cur {
        app.selection.sweep_index = i;
        reseek(app);
    }
}

/// The frequency screen's cursor: Left/Right 1/24 decade, PgUp/PgDn a decade, End
/// Nyquist; the steps count from 1 kHz, so decades from it are hit exactly.
fn freq_cursor(app: &mut App, msg: Message) {
    let Some(grid) = app.looped().and_then(|l| l.freq.first()) else {
        return;
    };
    let (Some(&lo), Some(&hi)) = (grid.hz.first(), grid.hz.last()) else {
        return;
    };
    let per = f64::from(FREQ_STEPS_PER_DECADE);
    // The steps that keep the cursor inside the grid.
    let min = ((lo / 1000.0).log10() * per).ceil() as i32;
    let max = ((hi / 1000.0).log10() * per).floor() as i32;
    let step = match msg {
        Message::StepBack => app.freq_step - 1,
        Message::StepForward => app.freq_step + 1,
        Message::PageBack => app.freq_step - FREQ_STEPS_PER_DECADE,
        Message::PageForward => app.freq_step + FREQ_STEPS_PER_DECADE,
        _ => max,
    };
    app.freq_step = step.clamp(min.min(max), max);
}

/// Re-simulate the seeks after a selection change, reporting a failure.
fn reseek(app: &mut App) {
    let sel = app.selection;
    if let Some(r) = app.results.as_mut()
        && let Err(e) = r.reseek(&sel)
    {
        app.status = Some(format!("simulation failed: {e}"));
    }
    app.cursor.k = app.cursor.k.min(app.seek_len().saturating_sub(1));
}

/// The next shorter (more aggressive) or longer sweep value, re-simulated.
fn step_sweep(app: &mut App, shorter: bool) {
    let n = app.study().map_or(0, |s| s.sweep_values().len());
    let cur = app.selection.sweep_index;
    // The sweep runs long to short: shorter is the next index.
    let i = if shorter {
        (cur + 1).min(n.saturating_sub(1))
    } else {
        cur.saturating_sub(1)
    };
    if i != cur {
        app.selection.sweep_index = i;
        reseek(app);
    } else if n > 0 {
        // At the end of the grid: say so rather than do nothing.
        let (v, which) = (
            app.sweep_value().unwrap_or(0.0),
            if shorter { "shortest" } else { "longest" },
        );
        app.status = Some(format!(
            "td {} is the sweep's {which} value; the knobs (t) turn the sweep's ends \
             (sweep.from, sweep.to) and step to go past it",
            super::format::trim_float(v)
        ));
    }
}

/// A tighter or wider settle band: the sweep and the seeks again.
fn step_band(app: &mut App, tighter: bool) {
    let Some(band) = app.band() else {
        return;
    };
    let next = if tighter {
        BANDS.iter().rev().find(|&&b| b < band - 1e-12)
    } else {
        BANDS.iter().find(|&&b| b > band + 1e-12)
    };
    let (Some(&b), Some(r)) = (next, app.results.take()) else {
        return;
    };
    let keep = r.clone();
    match r.with_band(b, &app.selection) {
        Ok(r) => {
            app.results = Some(r);
            app.status = Some(format!("settle band ±{} %", 100.0 * b));
        }
        Err(e) => {
            app.results = Some(keep);
            app.status = Some(format!("band ±{} % refused: {e}", 100.0 * b));
        }
    }
}

/// Open population member `index` as a case of its own in the seek screen.
pub fn open_member(app: &mut App, index: usize) {
    let Some(r) = app.results.as_ref() else {
        return;
    };
    let Some(case) = r.study.population_case(index) else {
        app.status = Some(format!("member #{index} has no valid plant"));
        return;
    };
    let name = case.name.clone();
    if let Some(i) = r.study.case_index(&name) {
        app.selection.case = i;
    } else {
        match r.clone().with_case(case) {
            Ok(mut r) => {
                app.selection.case = r.study.cases().len() - 1;
                r.member_cases.push((app.selection.case, index));
                app.results = Some(r);
            }
            Err(e) => {
                app.status = Some(format!("cannot open member #{index}: {e}"));
                return;
            }
        }
    }
    app.ui.screen = Screen::Seek;
    app.cursor.k = 0;
    reseek(app);
    let drawn = app
        .study()
        .and_then(|s| s.population_member(index))
        .map(|m| {
            m.params
                .iter()
                .map(|(p, v)| format!("{p} = {}", super::format::sig5(*v)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    app.status = Some(if drawn.is_empty() {
        format!("opened {name}")
    } else {
        format!("opened {name}: {drawn}")
    });
}

/// Open the population's worst PI member as a case in the seek screen.
fn open_worst(app: &mut App) {
    app.ensure_population();
    let worst = app
        .results
        .as_ref()
        .and_then(|r| r.population.done())
        .and_then(|p| p.result.worst(Arch::Pi))
        .map(|m| m.index);
    match worst {
        Some(i) => open_member(app, i),
        None if app.is_busy() => {
            app.status = Some("the population is still running; try again when it is done".into());
        }
        None if app.study().is_some_and(|s| s.population().is_some()) => {
            app.status = Some("the population has no member to open".into());
        }
        None => app.status = Some("this preset declares no population".into()),
    }
}

fn move_selection(app: &mut App, step: isize) {
    match app.ui.focus {
        Focus::Presets => {
            let n = app.presets.len();
            let i = (app.selection.preset as isize + step).clamp(0, n as isize - 1) as usize;
            if i != app.selection.preset {
                app.select_preset(i);
                app.cursor.k = 0;
            }
        }
        Focus::Cases => {
            let n = app.study().map_or(0, |s| s.cases().len());
            if n == 0 {
                return;
            }
            let i = (app.selection.case as isize + step).clamp(0, n as isize - 1) as usize;
            if i != app.selection.case {
                app.selection.case = i;
                reseek(app);
            }
        }
    }
}
