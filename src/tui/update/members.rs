//! Browsing the population's members on screen 5: the member cursor steps through them
//! in the order the plot on view draws them (by PI's minimum `ta` beside the
//! histograms, by the drawn parameter in a scatter), `Enter` opens the one under it in
//! the seek screen, and `n` turns the histograms into scatters against each drawn
//! parameter.

use super::{App, Message, open_member};
use crate::{inverse::Arch, population::PopulationResult, seek::SettleTime};

/// Member indices in the browse order of plot `plot` (0: histograms, by PI's minimum
/// `ta`, the members that never settle last; `j`: the scatter against drawn parameter
/// `j − 1`, by its value), ties by index.
pub fn browse_order(pop: &PopulationResult, plot: u8) -> Vec<usize> {
    let mut order: Vec<usize> = (0..pop.members.len()).collect();
    let m = &pop.members;
    if plot == 0 {
        let key = |i: usize| match m[i].min[Arch::Pi] {
            SettleTime::Settled(k) | SettleTime::Unconfirmed(k) => k,
            SettleTime::NotSettled => usize::MAX,
        };
        order.sort_by_key(|&i| (key(i), i));
    } else {
        let j = usize::from(plot - 1);
        let key = |i: usize| m[i].params.get(j).map_or(f64::NAN, |p| p.1);
        order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
    }
    order
}

/// The number of plots screen 5 cycles through: the histograms and a scatter per
/// drawn parameter.
pub fn plots(pop: &PopulationResult) -> u8 {
    let params = pop.members.first().map_or(0, |m| m.params.len());
    u8::try_from(params + 1).unwrap_or(u8::MAX)
}

/// Whether `msg` is the member cursor's: on screen 5 once the population has run, the
/// arrows, PgUp/PgDn, End, Enter and `n`.
pub fn takes(app: &App, msg: Message) -> bool {
    use super::Screen;
    app.ui.screen == Screen::Population
        && matches!(
            msg,
            Message::CycleFreqPlot
                | Message::ToggleFocus
                | Message::StepBack
                | Message::StepForward
                | Message::PageBack
                | Message::PageForward
                | Message::End
        )
        && app
            .results
            .as_ref()
            .is_some_and(|r| r.population.done().is_some())
}

/// The arrows, PgUp/PgDn and End on screen 5: the member cursor along the browse order;
/// `Enter` opens the member; `n` the next plot.
pub fn members_key(app: &mut App, msg: Message) {
    let Some(pop) = app
        .results
        .as_ref()
        .and_then(|r| r.population.done())
        .map(|p| p.result.clone())
    else {
        app.status = Some("the population has not run yet (see its screen)".into());
        return;
    };
    let n = pop.members.len();
    if n == 0 {
        return;
    }
    if msg == Message::CycleFreqPlot {
        app.ui.pop_plot = (app.ui.pop_plot + 1) % plots(&pop);
        app.status = Some(match app.ui.pop_plot {
            0 => "population: histograms of min ta; the member cursor by PI's min ta".into(),
            j => format!(
                "population: min ta against {}; the member cursor by its value",
                pop.members[0].params[usize::from(j - 1)].0
            ),
        });
        return;
    }
    let order = browse_order(&pop, app.ui.pop_plot);
    let current = app.member.filter(|&i| i < n);
    if msg == Message::ToggleFocus {
        match current {
            Some(i) => open_member(app, i),
            None => app.status = Some("no member under the cursor: Left/Right pick one".into()),
        }
        return;
    }
    let pos = current.and_then(|i| order.iter().position(|&o| o == i));
    let page = (n / 10).max(1);
    let next = match (msg, pos) {
        (Message::End, _) | (Message::StepBack | Message::PageBack, None) => n - 1,
        (Message::StepForward | Message::PageForward, None) => 0,
        (Message::StepBack, Some(p)) => p.saturating_sub(1),
        (Message::StepForward, Some(p)) => (p + 1).min(n - 1),
        (Message::PageBack, Some(p)) => p.saturating_sub(page),
        (Message::PageForward, Some(p)) => (p + page).min(n - 1),
        (_, Some(p)) => p,
        (_, None) => return,
    };
    app.member = Some(order[next]);
    app.status = Some(format!(
        "member #{} ({} of {n}); Enter opens it in the seek screen",
        order[next],
        next + 1
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        family::ParamId,
        inverse::PerArch,
        population::{MemberResult, MemberStatus},
    };

    fn member(index: usize, ta: Option<usize>, hz: f64) -> MemberResult {
        let t = ta.map_or(SettleTime::NotSettled, SettleTime::Settled);
        MemberResult {
            index,
            params: vec![(ParamId::LoopGainPercent, hz)],
            status: MemberStatus::Swept,
            min: PerArch::from_fn(|_| t),
            at_value: PerArch::from_fn(|_| t),
            between: None,
        }
    }

    #[test]
    fn the_browse_order_is_what_the_plot_draws() {
        let members = vec![
            member(0, Some(12), 3.0),
            member(1, None, 1.0),
            member(2, Some(9), 2.0),
            member(3, Some(12), 0.5),
        ];
        let pop = PopulationResult::from_members(0.0, members);
        // By PI's minimum ta, ties by index, the never-settling last.
        assert_eq!(browse_order(&pop, 0), [2, 0, 3, 1]);
        // By the drawn parameter.
        assert_eq!(browse_order(&pop, 1), [3, 1, 2, 0]);
        assert_eq!(plots(&pop), 2);
    }
}
