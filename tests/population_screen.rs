//! Screen 5's members: the member cursor walks them in the order the plot draws them,
//! Enter opens the one under it in the seek screen, and `n` plots each member's minimum
//! `ta` against what it drew (snapshot).
#![cfg(feature = "tui")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/bench.rs"]
mod bench;
use bench::{perform, update};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use seekbench::{
    inverse::Arch,
    tui::{
        app::{App, Screen},
        keymap::{Message, message_for},
        update::browse_order,
    },
};

fn app(count: usize) -> App {
    bench::disk_drive_with(count)
}

fn press(a: &mut App, m: Message) {
    if let Some(e) = update(a, m) {
        perform(a, e);
    }
}

fn key(a: &mut App, c: char) {
    press(
        a,
        message_for(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)).unwrap(),
    );
}

#[test]
fn the_member_cursor_walks_the_plot_order_and_enter_opens_the_member() {
    let mut a = app(40);
    key(&mut a, '5');
    let pop = a
        .results
        .as_ref()
        .unwrap()
        .population
        .done()
        .unwrap()
        .result
        .clone();
    // By PI's minimum ta: End is the slowest member, Left the one before it.
    let order = browse_order(&pop, 0);
    press(&mut a, Message::End);
    assert_eq!(a.member, Some(order[39]));
    let worst = pop.members[order[39]].min[Arch::Pi].samples().unwrap();
    assert!(
        pop.members
            .iter()
            .all(|m| m.min[Arch::Pi].samples().unwrap() <= worst)
    );
    press(&mut a, Message::StepBack);
    assert_eq!(a.member, Some(order[38]));
    let screen = bench::screen_text(&a, 120, 40);
    assert!(
        screen.contains(&format!("#{} mode 0 Hz", order[38])),
        "{screen}"
    );
    // n: the scatter against the drawn mode frequency, the cursor now in its order.
    key(&mut a, 'n');
    assert_eq!(a.ui.pop_plot, 1);
    let by_hz = browse_order(&pop, 1);
    let hz = |i: usize| pop.members[i].params[0].1;
    assert!(by_hz.windows(2).all(|w| hz(w[0]) <= hz(w[1])));
    press(&mut a, Message::PageForward);
    let at = by_hz.iter().position(|&i| Some(i) == a.member).unwrap();
    assert_eq!(by_hz[at], a.member.unwrap());
    let screen = bench::screen_text(&a, 100, 30);
    assert!(
        screen.contains("min ta [units] against mode 0 Hz"),
        "{screen}"
    );
    insta::assert_snapshot!("population_scatter_100x30", screen);
    // Enter opens it: the seek screen, on that member's plant.
    let member = a.member.unwrap();
    press(&mut a, Message::ToggleFocus);
    assert_eq!(a.ui.screen, Screen::Seek);
    let r = a.results.as_ref().unwrap();
    let case = &r.study.cases()[a.selection.case];
    let want = r.study.population_case(member).unwrap();
    assert_eq!(case.plant, want.plant);
    assert!(
        a.status.as_deref().unwrap().contains(&format!("#{member}")),
        "{:?}",
        a.status
    );
    // n again from the seek screen is the frequency screen's, as before.
    key(&mut a, '5');
    key(&mut a, 'n');
    assert_eq!(a.ui.pop_plot, 0);
}
