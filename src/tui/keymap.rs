//! Keys become messages through one table; the help overlay is that table.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::app::Screen;

/// Everything the user can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Message {
    /// Leave the bench.
    Quit,
    /// Go to a screen.
    Show(Screen),
    /// Next screen.
    NextScreen,
    /// Previous screen.
    PrevScreen,
    /// Move up in the focused list.
    Up,
    /// Move down in the focused list.
    Down,
    /// Switch focus between the preset and case lists.
    ToggleFocus,
    /// PI / CLI / both.
    ToggleArch,
    /// A shorter (more aggressive) sweep value (`td`, or `Tm` in duration sweeps).
    ShorterSweepValue,
    /// A longer sweep value.
    LongerSweepValue,
    /// A tighter settle band.
    BandTighter,
    /// A wider settle band.
    BandWider,
    /// Braille / half-block / ASCII.
    CycleMarkers,
    /// Write the current seek and sweep to CSV files.
    Export,
    /// Show or hide the key list.
    Help,
    /// Show or hide the message log.
    Log,
    /// Close the overlay.
    CloseOverlay,
    /// Play or pause the cursor.
    PlayPause,
    /// Cursor one sample back.
    StepBack,
    /// Cursor one sample forward.
    StepForward,
    /// Play faster.
    Faster,
    /// Play slower.
    Slower,
    /// Cursor back to the seek start.
    Restart,
    /// Reload the preset files from disk.
    Reload,
    /// Invert with the next method.
    CycleMethod,
    /// Judge between the samples (10 points per sample) or at them.
    CycleIntersample,
    /// Screen 8's seeks: feedforward alone, or through the loop.
    ToggleFeedback,
    /// Open the population's worst member in the seek screen.
    OpenWorst,
    /// The seek screen's settle zoom: off, `e` linear, `log |e|`.
    Zoom,
    /// The seek screen's lower plot: `u`, `u_ff`, `r`.
    CycleSignal,
    /// Narrow the seek screen's time window (half as many samples, around the cursor).
    TimeZoomIn,
    /// Widen it again (twice as many, up to the whole horizon).
    TimeZoomOut,
    /// The frequency screen's lower plots: `yd → y`, the loop, Nyquist.
    CycleFreqPlot,
    /// Pin the current seek for comparison.
    Pin,
    /// Drop the pinned seek.
    Unpin,
    /// Drop the reference cursor at the cursor (the scope's second cursor), or clear it.
    Reference,
    /// Open a preset file (a path prompt).
    OpenFile,
    /// Show or hide the knobs: the bench's numbers, to turn.
    Knobs,
    /// A tenth of a knob's step down (in the knobs).
    FineBack,
    /// A tenth of a knob's step up.
    FineForward,
    /// Write the bench as the knobs tuned it to a new file.
    WriteBench,
    /// Cursor to the end (the seek's horizon, the highest frequency, the shortest td).
    End,
    /// Cursor a long step back (a tenth of the seek window, a decade).
    PageBack,
    /// Cursor a long step forward.
    PageForward,
    /// A playback tick (from the clock, not a key).
    Tick,
}

/// One binding: the keys, the message, the help text.
pub struct Binding {
    /// Keys (code, required modifiers).
    pub keys: &'static [(KeyCode, KeyModifiers)],
    /// Display of the keys in help.
    pub label: &'static str,
    /// The message.
    pub message: Message,
    /// What it does.
    pub help: &'static str,
}

const NONE: KeyModifiers = KeyModifiers::NONE;
const SHIFT: KeyModifiers = KeyModifiers::SHIFT;
const CTRL: KeyModifiers = KeyModifiers::CONTROL;

/// The keymap, in help order.
pub const KEYMAP: &[Binding] = &[
    Binding {
        keys: &[(KeyCode::Char('1'), NONE)],
        label: "1",
        message: Message::Show(Screen::Seek),
        help: "seek: y, u, cursor",
    },
    Binding {
        keys: &[(KeyCode::Char('2'), NONE)],
        label: "2",
        message: Message::Show(Screen::Sweep),
        help: "sweep: ta against td",
    },
    Binding {
        keys: &[(KeyCode::Char('3'), NONE)],
        label: "3",
        message: Message::Show(Screen::Frequency),
        help: "frequency: loop gain, yd->y",
    },
    Binding {
        keys: &[(KeyCode::Char('4'), NONE)],
        label: "4",
        message: Message::Show(Screen::PoleZero),
        help: "poles & zeros, inverse filters",
    },
    Binding {
        keys: &[(KeyCode::Char('5'), NONE)],
        label: "5",
        message: Message::Show(Screen::Population),
        help: "population: ta histograms",
    },
    Binding {
        keys: &[(KeyCode::Char('6'), NONE)],
        label: "6",
        message: Message::Show(Screen::Design),
        help: "design: best profile and td, Pareto",
    },
    Binding {
        keys: &[(KeyCode::Char('7'), NONE)],
        label: "7",
        message: Message::Show(Screen::Adapt),
        help: "adapt: seeks that learn, this case",
    },
    Binding {
        keys: &[(KeyCode::Char('8'), NONE)],
        label: "8",
        message: Message::Show(Screen::FinalState),
        help: "final-state control, between samples",
    },
    Binding {
        keys: &[(KeyCode::Tab, NONE)],
        label: "Tab",
        message: Message::NextScreen,
        help: "next screen",
    },
    Binding {
        keys: &[(KeyCode::BackTab, SHIFT), (KeyCode::BackTab, NONE)],
        label: "S-Tab",
        message: Message::PrevScreen,
        help: "previous screen",
    },
    Binding {
        keys: &[(KeyCode::Up, NONE), (KeyCode::Char('k'), NONE)],
        label: "Up/k",
        message: Message::Up,
        help: "previous preset or case",
    },
    Binding {
        keys: &[(KeyCode::Down, NONE), (KeyCode::Char('j'), NONE)],
        label: "Down/j",
        message: Message::Down,
        help: "next preset or case",
    },
    Binding {
        keys: &[(KeyCode::Enter, NONE)],
        label: "Enter",
        message: Message::ToggleFocus,
        help: "preset/case list; sweep: open seek",
    },
    Binding {
        keys: &[(KeyCode::Char('a'), NONE)],
        label: "a",
        message: Message::ToggleArch,
        help: "show PI+CLI / PI / CLI",
    },
    Binding {
        keys: &[(KeyCode::Char('['), NONE)],
        label: "[",
        message: Message::ShorterSweepValue,
        help: "shorter td (more aggressive)",
    },
    Binding {
        keys: &[(KeyCode::Char(']'), NONE)],
        label: "]",
        message: Message::LongerSweepValue,
        help: "longer td",
    },
    Binding {
        keys: &[(KeyCode::Char('{'), NONE), (KeyCode::Char('{'), SHIFT)],
        label: "{",
        message: Message::BandTighter,
        help: "tighter settle band",
    },
    Binding {
        keys: &[(KeyCode::Char('}'), NONE), (KeyCode::Char('}'), SHIFT)],
        label: "}",
        message: Message::BandWider,
        help: "wider settle band",
    },
    Binding {
        keys: &[(KeyCode::Char(' '), NONE)],
        label: "Space",
        message: Message::PlayPause,
        help: "play / pause",
    },
    Binding {
        // `<` and `>` too: the ASCII footer draws the arrows as `<>`, and a terminal
        // without arrow keys still steps.
        keys: &[(KeyCode::Left, NONE), (KeyCode::Char('<'), NONE)],
        label: "Left <",
        message: Message::StepBack,
        help: "cursor back: sample, td, 1/24 dec",
    },
    Binding {
        keys: &[(KeyCode::Right, NONE), (KeyCode::Char('>'), NONE)],
        label: "Right >",
        message: Message::StepForward,
        help: "cursor forward (as Left)",
    },
    Binding {
        keys: &[(KeyCode::PageUp, NONE)],
        label: "PgUp",
        message: Message::PageBack,
        help: "cursor back 1/10 window, a decade",
    },
    Binding {
        keys: &[(KeyCode::PageDown, NONE)],
        label: "PgDn",
        message: Message::PageForward,
        help: "cursor forward (as PgUp)",
    },
    Binding {
        keys: &[(KeyCode::End, NONE)],
        label: "End",
        message: Message::End,
        help: "cursor to the end of the horizon",
    },
    Binding {
        keys: &[
            (KeyCode::Char('+'), NONE),
            (KeyCode::Char('+'), SHIFT),
            (KeyCode::Char('='), NONE),
        ],
        label: "+",
        message: Message::Faster,
        help: "play faster",
    },
    Binding {
        keys: &[(KeyCode::Char('-'), NONE)],
        label: "-",
        message: Message::Slower,
        help: "play slower",
    },
    Binding {
        keys: &[(KeyCode::Char('r'), NONE), (KeyCode::Home, NONE)],
        label: "r/Home",
        message: Message::Restart,
        help: "cursor to the seek start",
    },
    Binding {
        keys: &[(KeyCode::Char('z'), NONE)],
        label: "z",
        message: Message::Zoom,
        help: "settle zoom: e, log |e|, off",
    },
    Binding {
        keys: &[(KeyCode::Char('s'), NONE)],
        label: "s",
        message: Message::CycleSignal,
        help: "lower plot: u, u_ff, r",
    },
    Binding {
        keys: &[(KeyCode::Char('x'), NONE)],
        label: "x",
        message: Message::TimeZoomIn,
        help: "seek window: half the samples",
    },
    Binding {
        keys: &[(KeyCode::Char('X'), SHIFT), (KeyCode::Char('X'), NONE)],
        label: "X",
        message: Message::TimeZoomOut,
        help: "seek window: twice, up to all",
    },
    Binding {
        keys: &[(KeyCode::Char('n'), NONE)],
        label: "n",
        message: Message::CycleFreqPlot,
        help: "plots: freq yd->y/loop/Nyquist; pop",
    },
    Binding {
        keys: &[(KeyCode::Char('p'), NONE)],
        label: "p",
        message: Message::Pin,
        help: "pin this seek (up to 3) to compare",
    },
    Binding {
        keys: &[(KeyCode::Char('P'), SHIFT), (KeyCode::Char('P'), NONE)],
        label: "P",
        message: Message::Unpin,
        help: "drop the newest pin",
    },
    Binding {
        keys: &[(KeyCode::Char('c'), NONE)],
        label: "c",
        message: Message::Reference,
        help: "reference cursor here: dt, dy, du",
    },
    Binding {
        keys: &[(KeyCode::Char('m'), NONE)],
        label: "m",
        message: Message::CycleMarkers,
        help: "markers: braille/blocks/ASCII",
    },
    Binding {
        keys: &[(KeyCode::Char('i'), NONE)],
        label: "i",
        message: Message::CycleMethod,
        help: "next inversion method",
    },
    Binding {
        keys: &[(KeyCode::Char('I'), SHIFT), (KeyCode::Char('I'), NONE)],
        label: "I",
        message: Message::CycleIntersample,
        help: "judged between samples (10/smp) or at",
    },
    Binding {
        keys: &[(KeyCode::Char('f'), NONE)],
        label: "f",
        message: Message::ToggleFeedback,
        help: "screen 8: feedforward alone or via loop",
    },
    Binding {
        keys: &[(KeyCode::Char('w'), NONE)],
        label: "w",
        message: Message::OpenWorst,
        help: "open the worst member",
    },
    Binding {
        keys: &[(KeyCode::Char('e'), NONE)],
        label: "e",
        message: Message::Export,
        help: "export seek + sweep to CSV",
    },
    Binding {
        keys: &[(KeyCode::Char('R'), SHIFT), (KeyCode::Char('R'), NONE)],
        label: "R",
        message: Message::Reload,
        help: "reload preset files",
    },
    Binding {
        keys: &[(KeyCode::Char('o'), NONE)],
        label: "o",
        message: Message::OpenFile,
        help: "open a preset file (path)",
    },
    Binding {
        keys: &[(KeyCode::Char('t'), NONE)],
        label: "t",
        message: Message::Knobs,
        help: "knobs: turn the bench's numbers",
    },
    Binding {
        keys: &[(KeyCode::Left, SHIFT)],
        label: "S-Left",
        message: Message::FineBack,
        help: "knob -0.1 step; seek: pan back",
    },
    Binding {
        keys: &[(KeyCode::Right, SHIFT)],
        label: "S-Right",
        message: Message::FineForward,
        help: "knob +0.1 step; seek: pan on",
    },
    Binding {
        keys: &[(KeyCode::Char('W'), SHIFT), (KeyCode::Char('W'), NONE)],
        label: "W",
        message: Message::WriteBench,
        help: "write the tuned bench (new file)",
    },
    Binding {
        keys: &[(KeyCode::Char('l'), NONE)],
        label: "l",
        message: Message::Log,
        help: "message log (every message, whole)",
    },
    Binding {
        keys: &[(KeyCode::Char('?'), NONE), (KeyCode::Char('?'), SHIFT)],
        label: "?",
        message: Message::Help,
        help: "this help",
    },
    Binding {
        keys: &[(KeyCode::Esc, NONE)],
        label: "Esc",
        message: Message::CloseOverlay,
        help: "close the help or the log",
    },
    Binding {
        keys: &[(KeyCode::Char('q'), NONE), (KeyCode::Char('c'), CTRL)],
        label: "q/C-c",
        message: Message::Quit,
        help: "quit",
    },
];

/// The message of a key press, if any (releases and repeats of releases are ignored).
pub fn message_for(key: KeyEvent) -> Option<Message> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    // Terminals differ on whether Shift comes with shifted symbols; ignore it for chars.
    let mods = match key.code {
        KeyCode::Char(_) => key.modifiers - KeyModifiers::SHIFT,
        _ => key.modifiers,
    };
    KEYMAP
        .iter()
        .find(|b| {
            b.keys.iter().any(|&(code, m)| {
                let m = match code {
                    KeyCode::Char(_) => m - KeyModifiers::SHIFT,
                    _ => m,
                };
                code == key.code && m == mods
            })
        })
        .map(|b| b.message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ascii_arrows_step_as_the_arrow_keys_do() {
        let key = |c| KeyEvent::new(c, NONE);
        assert_eq!(
            message_for(key(KeyCode::Char('<'))),
            Some(Message::StepBack)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('>'))),
            Some(Message::StepForward)
        );
        let shifted = KeyEvent::new(KeyCode::Char('>'), SHIFT);
        assert_eq!(message_for(shifted), Some(Message::StepForward));
    }

    fn key(code: KeyCode, m: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, m)
    }

    #[test]
    fn keys_map_to_messages() {
        assert_eq!(
            message_for(key(KeyCode::Char('q'), NONE)),
            Some(Message::Quit)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('c'), CTRL)),
            Some(Message::Quit)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('c'), NONE)),
            Some(Message::Reference)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('{'), SHIFT)),
            Some(Message::BandTighter)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('R'), SHIFT)),
            Some(Message::Reload)
        );
        assert_eq!(
            message_for(key(KeyCode::Char('j'), NONE)),
            Some(Message::Down)
        );
        assert_eq!(
            message_for(key(KeyCode::BackTab, SHIFT)),
            Some(Message::PrevScreen)
        );
    }

    #[test]
    fn no_key_is_bound_twice() {
        let mut seen = Vec::new();
        for b in KEYMAP {
            for k in b.keys {
                assert!(!seen.contains(k), "{k:?} bound twice");
                seen.push(*k);
            }
        }
    }
}
