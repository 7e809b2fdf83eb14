//! One final-state (or PI) seek, point by point on the judge's grid: `--trace` with an
//! fsc method, or feedforward alone.

use super::{FeedforwardRun, Judged, SeekMethod, Setup, Trace, paper, result::verdict};
use crate::{
    error::{Error, Result},
    inverse::Arch,
};

impl FeedforwardRun<'_> {
    /// One seek, point by point on the judge's grid, on the judged member named `member`
    /// (its name, or its `#index`): a final-state method's input of `value` steps (a
    /// whole number of samples), or PI (CLI through the loop) with the bench's design at
    /// sweep value `value` (normalized units, on or off the grid).
    ///
    /// Errors: no such member (the message lists how they are named), a value the method
    /// cannot take, CLI without the loop, or an input the method cannot design.
    pub fn trace(&self, method: SeekMethod, member: &str, value: f64) -> Result<Trace> {
        let setup = self.setup()?;
        let m = self.member(&setup, member)?;
        let (y, u, verdict) = match method {
            SeekMethod::Fsc(fsc) => {
                if !(value.is_finite() && value >= 1.0 && value.fract() == 0.0) {
                    return Err(Error::Invalid {
                        what: format!("the steps N of an {} input", fsc.key()),
                        why: format!("must be a whole number of samples, but is {value}"),
                    });
                }
                let input = self.input(&setup, fsc, value as usize)?;
                let (y, u) = self.head(m, &setup.full, &input);
                let verdict = self.judge(m, &setup.full, &input);
                (y, u, verdict)
            }
            SeekMethod::Paper(arch) => {
                if self.options.open_loop && arch == Arch::Cli {
                    return Err(Error::Invalid {
                        what: "the CLI seek feedforward alone".into(),
                        why: paper::CLI_WITHOUT_LOOP.into(),
                    });
                }
                if !(value.is_finite() && value > 0.0) {
                    return Err(Error::Invalid {
                        what: format!("the {} seek's sweep value", arch.name()),
                        why: format!("must be a positive number, but is {value}"),
                    });
                }
                let len = self.paper_horizon(m, arch)?;
                let (y, u) = self.paper_head(m, arch, value, len);
                let verdict = verdict(
                    &y,
                    &u,
                    self.options.intersample,
                    self.study.distance(),
                    self.study.band_width(),
                );
                (y, u, verdict)
            }
        };
        Ok(Trace {
            member: m.name.clone(),
            per_sample: self.options.intersample,
            y,
            u,
            verdict,
        })
    }

    /// The judged member named `member`: its name, the first word of it (`#3`), or a
    /// case of the bench with the same plant (the NSS preset's "full order" is variant
    /// #0).
    fn member<'s>(&self, setup: &'s Setup, member: &str) -> Result<&'s Judged> {
        let case = self
            .study
            .case_index(member)
            .map(|i| &self.study.cases()[i].plant);
        setup
            .members
            .iter()
            .find(|m| {
                m.name == member
                    || m.name.split(' ').next() == Some(member)
                    || case.is_some_and(|p| *p == m.plant)
            })
            .ok_or_else(|| Error::Invalid {
                what: format!("the member {member:?}"),
                why: format!(
                    "is not one of the {} judged here{}: name one as {:?}, by its #index, or \
                     by a case with the same plant",
                    setup.members.len(),
                    if self.options.open_loop {
                        " (feedforward alone is judged at loop gain 0 %)"
                    } else {
                        ""
                    },
                    setup.members.first().map_or("", |m| m.name.as_str())
                ),
            })
    }
}
