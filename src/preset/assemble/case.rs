//! True plants, often written relative to the nominal.

use super::{
    R, invalid,
    plant::{Ctx, order_check},
};
use crate::{
    family::{Family, ModeChange, check_mode_with},
    lti::Zpk,
    preset::schema::CasePlant,
};

impl Ctx {
    /// The case's plant, and its physical model when it has one (a continuous one can
    /// be judged between the samples).
    pub(super) fn case(
        &self,
        path: &str,
        nominal: &(Zpk, Family),
        c: &CasePlant,
    ) -> R<(Zpk, Option<Family>)> {
        let (g, family) = match c {
            CasePlant::Nominal => (nominal.0.clone(), Some(nominal.1.clone())),
            CasePlant::NominalWithMode {
                mode,
                hz,
                zeta,
                gain,
            } => {
                let (g, f) = self.changed_mode(
                    path,
                    &nominal.1,
                    *mode,
                    &ModeChange {
                        hz: *hz,
                        zeta: *zeta,
                        gain: *gain,
                    },
                )?;
                (g, Some(f))
            }
            CasePlant::NominalTimes(f) => (nominal.0.series(&self.factor(path, f)?), None),
            CasePlant::Discrete(c) => (self.discrete(path, c)?, None),
            CasePlant::ZerosPoles(spec) => (self.zeros_poles(path, spec)?.0, None),
            CasePlant::Modal(spec) => some(self.modal(path, spec)?),
            CasePlant::Continuous(spec) => some(self.continuous_tf(path, spec)?),
            CasePlant::ContinuousZpk(spec) => some(self.continuous_zpk(path, spec)?),
        };
        order_check(path, &g)?;
        Ok((g, family))
    }

    fn changed_mode(
        &self,
        path: &str,
        family: &Family,
        mode: usize,
        change: &ModeChange,
    ) -> R<(Zpk, Family)> {
        let at = |field: &str| {
            if field == "mode" {
                format!("{path}.mode")
            } else {
                format!("{path}.{field}")
            }
        };
        let changed = family
            .with_mode(mode, change)
            .map_err(|e| invalid(at(e.field), e.message))?;
        if let Some(t) = changed.mode(mode) {
            let continuous = matches!(family, crate::study::Family::Modal { .. });
            check_mode_with(&t, self.fs, continuous)
                .map_err(|e| invalid(at(e.field), e.message))?;
        }
        Ok((self.family_zpk(path, &changed)?, changed))
    }
}

fn some((g, f): (Zpk, Family)) -> (Zpk, Option<Family>) {
    (g, Some(f))
}
