//! The seek screen's views: the settle zoom, the lower plot's signal, pinned seeks, the
//! reference cursor, and the time window's zoom and pan.

use super::{App, Message, PerArch, Pinned, Screen};
use crate::tui::app::{PINS, Zoom};

/// The seek window narrowed (`x`) or widened (`X`), the seek screen shown.
pub(super) fn time_zoom(app: &mut App, msg: Message) {
    app.ui.screen = Screen::Seek;
    let zoom_in = msg == Message::TimeZoomIn;
    let moved = app.zoom_time(zoom_in);
    let (window, len) = (app.seek_window(), app.seek_len());
    app.status = Some(match (moved, zoom_in) {
        (true, _) => format!(
            "seek window: {window} samples of {len} from k {} (x narrows, X widens; \
             the window follows the cursor, S-Left/S-Right pan it)",
            app.seek_start()
        ),
        (false, true) => format!("seek window: {window} samples, the narrowest"),
        (false, false) => format!("seek window: {window} samples, the whole horizon"),
    });
}

/// Pan the seek window half its width, the cursor carried along (the window follows
/// the cursor).
pub(super) fn pan(app: &mut App, forward: bool) {
    if app.ui.screen != Screen::Seek {
        return;
    }
    let (window, len) = (app.seek_window(), app.seek_len());
    let step = (window / 2).max(1);
    let c = &mut app.cursor;
    c.playing = false;
    c.k = if forward {
        (c.k + step).min(len.saturating_sub(1))
    } else {
        c.k.saturating_sub(step)
    };
    app.status = Some(format!(
        "seek window: k {} to {} of {len}",
        app.seek_start(),
        (app.seek_start() + window).min(len)
    ));
}

/// The seek screen's views: zoom, lower signal, pinning.
pub(super) fn seek_view(app: &mut App, msg: Message) {
    match msg {
        Message::Zoom => {
            app.ui.zoom = app.ui.zoom.next();
            app.ui.screen = Screen::Seek;
            app.status = Some(
                match app.ui.zoom {
                    Zoom::Off => "settle zoom off",
                    Zoom::Linear => "settle zoom: e = y - D around the band",
                    Zoom::Log => "settle zoom: log10 |e|",
                }
                .into(),
            );
        }
        Message::CycleSignal => {
            app.ui.signal = app.ui.signal.next();
            app.ui.screen = Screen::Seek;
            app.status = Some(format!("lower plot: {}", app.ui.signal.name()));
        }
        Message::Pin => pin(app),
        Message::Reference => {
            let k = app.cursor.k;
            app.ui.screen = Screen::Seek;
            app.status = Some(if app.reference == Some(k) {
                app.reference = None;
                "reference cursor cleared".into()
            } else {
                app.reference = Some(k);
                format!(
                    "reference cursor at k {k}: the readout gives dt, dy, du from it (c here \
                     again clears it)"
                )
            });
        }
        Message::Unpin => {
            app.status = Some(match (app.pinned.pop(), app.pinned.len()) {
                (Some(_), 0) => "pinned seek dropped".into(),
                (Some(p), left) => format!("pin {} dropped ({}); {left} left", left + 1, p.label),
                (None, _) => "nothing is pinned".into(),
            });
        }
        _ => {}
    }
}

/// Pin the current seek (the architectures shown) for comparison.
fn pin(app: &mut App) {
    let (Some(r), Some(l), Some(label)) = (app.results.as_ref(), app.looped(), app.seek_label())
    else {
        app.status = Some("nothing to pin".into());
        return;
    };
    if l.unstable_pole().is_some() {
        app.status = Some("an unstable seek cannot be pinned".into());
        return;
    }
    if app.pinned.iter().any(|p| p.label == label) {
        app.status = Some(format!("already pinned: {label}"));
        return;
    }
    let view = app.ui.view;
    let signals = PerArch::from_fn(|a| view.shows(a).then(|| l.seek(a).signals.clone()));
    let distance = r.study.distance();
    let dropped = if app.pinned.len() >= PINS {
        Some(app.pinned.remove(0).label)
    } else {
        None
    };
    app.pinned.push(Pinned {
        label: label.clone(),
        signals,
        distance,
    });
    let n = app.pinned.len();
    app.status = Some(match dropped {
        Some(old) => format!("pinned ({n}): {label}; the oldest pin dropped: {old}"),
        None if n == 1 => format!("pinned: {label}"),
        None => format!("pinned ({n} of {PINS}): {label}"),
    });
}
