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
    pub(super) fn case(&self, path: &str, nominal: &(Zpk, Family), c: &CasePlant) -> R<Zpk> {
        let g = match c {
            CasePlant::Nominal => nominal.0.clone(),
            CasePlant::NominalWithMode {
                mode,
                hz,
                zeta,
                gain,
            } => self.changed_mode(
                path,
                &nominal.1,
                *mode,
                &ModeChange {
                    hz: *hz,
                    zeta: *zeta,
                    gain: *gain,
                },
            )?,
            CasePlant::NominalTimes(f) => nominal.0.series(&self.factor(path, f)?),
            CasePlant::Discrete(c) => self.discrete(path, c)?,
            CasePlant::ZerosPoles(spec) => self.zeros_poles(path, spec)?.0,
            CasePlant::Modal(spec) => self.modal(path, spec)?.0,
            CasePlant::Continuous(spec) => self.continuous_tf(path, spec)?.0,
            CasePlant::ContinuousZpk(spec) => self.continuous_zpk(path, spec)?.0,
        };
        order_check(path, &g)?;
        Ok(g)
    }

    fn changed_mode(
        &self,
        path: &str,
        family: &Family,
        mode: usize,
        change: &ModeChange,
    ) -> R<Zpk> {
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
        self.family_zpk(path, &changed)
    }
}
