//! Screen 8's work: the final-state-control seeks, started in the background.

use super::{App, refusal};
use crate::tui::{jobs::Start, results::Work};

impl App {
    /// Run the final-state-control seeks (if they have not run for this study), always in
    /// the background: feedforward alone (or through the loop, `f`), judged at the
    /// bench's `intersample` or 10 points per sample (at the samples for a plant given in
    /// discrete time), as `--batch --final-state [--open-loop]` runs them. A bench whose
    /// work is above the budget is told why.
    pub fn ensure_final_state(&mut self) -> Option<Start> {
        let r = self.results.as_mut()?;
        if !matches!(r.final_state, Work::NotRun) {
            return None;
        }
        let options = crate::feedforward::Options::for_study(&r.study, None, !self.ui.through_loop);
        let run = crate::feedforward::FeedforwardRun::new(&r.study, options);
        let work = match run.and_then(|run| run.work().map(|w| (w, run.judged_count()))) {
            Ok(w) => w,
            Err(e) => {
                let why = refusal(&e);
                self.status = Some(format!("final-state control: {why}"));
                r.final_state = Work::Refused(why);
                return None;
            }
        };
        if work.0 > self.budget {
            let why = refusal(&crate::error::Error::OverBudget {
                what: "the final-state seeks".into(),
                members: work.1,
                per_member: work.0 / work.1.max(1) as f64,
                work: work.0,
                budget: self.budget,
            });
            self.status = Some(format!("final-state control: {why}"));
            r.final_state = Work::Refused(why);
            return None;
        }
        self.status = Some("final-state control: running…".into());
        Some(Start::FinalState {
            study: r.study.clone(),
            options,
        })
    }

    /// Screen 8's seeks feedforward alone or through the loop (`f`); a bench without a
    /// loop (`feedback: false`) says so. The seeks run again in the other mode.
    pub fn toggle_feedback(&mut self) {
        let Some(r) = self.results.as_mut() else {
            return;
        };
        if !r.study.feedback() {
            self.status = Some(
                "this bench runs its seeks feedforward alone (feedback: false): it has no \
                 loop to run them through"
                    .into(),
            );
            return;
        }
        self.ui.through_loop = !self.ui.through_loop;
        r.final_state = Work::NotRun;
        self.status = Some(if self.ui.through_loop {
            "final-state seeks: through the loop (every member, r the nominal's response)".into()
        } else {
            "final-state seeks: feedforward alone (the members at loop gain 0 %)".into()
        });
    }
}
