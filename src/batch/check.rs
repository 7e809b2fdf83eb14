//! The batch run's own check of what it reports: every minimum the fast sweep found is
//! simulated again directly, seek by seek, before anything is printed. A disagreement
//! is a bug in seekbench, said as one ("internal check failed"), never a result.

use super::BatchError;
use crate::{inverse::Arch, report::Analysis, study::Study};

/// Re-simulate every reported minimum of `analysis` (each case, each architecture, every
/// sweep value reaching it) and compare settle samples.
pub fn minima(id: &str, s: &Study, analysis: &Analysis) -> Result<usize, BatchError> {
    let mut checked = 0;
    for (case, c) in analysis.sweep.cases.iter().enumerate() {
        for arch in Arch::ALL {
            let Some(m) = &c.arch[arch].minimum else {
                continue;
            };
            for &v in &m.at {
                let direct = s
                    .seek(case, arch, v)
                    .map_err(|e| BatchError::core(id, e))?
                    .settle;
                if direct.samples() != Some(m.samples) {
                    return Err(BatchError::Internal(format!(
                        "{id}: case {:?}, {}, sweep value {v}: the sweep says {} samples, the \
                         seek simulated directly says {direct:?}",
                        c.case,
                        arch.name(),
                        m.samples
                    )));
                }
                checked += 1;
            }
        }
    }
    Ok(checked)
}

/// The worst member of each architecture (the population figures a user acts on),
/// swept again by direct simulation: its minimum must be the one reported.
pub fn worst_members(
    id: &str,
    s: &Study,
    r: &crate::population::PopulationResult,
) -> Result<(), BatchError> {
    for arch in Arch::ALL {
        let Some(worst) = r.worst(arch) else {
            continue;
        };
        let Some(case) = s.population_case(worst.index) else {
            continue;
        };
        let with = s.with_case(case).map_err(|e| BatchError::core(id, e))?;
        let last = with.cases().len() - 1;
        let mut best = crate::seek::SettleTime::NotSettled;
        for &v in with.sweep_values() {
            let t = with
                .seek(last, arch, v)
                .map_err(|e| BatchError::core(id, e))?
                .settle;
            best = best.min(t);
        }
        if best != worst.min[arch] {
            return Err(BatchError::Internal(format!(
                "{id}: population member #{}, {}: the population run says {:?}, direct \
                 simulation of its sweep says {best:?}",
                worst.index,
                arch.name(),
                worst.min[arch]
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk_drive() -> Study {
        let (_, text) = crate::preset::BUILTIN[0];
        crate::preset::load_str(text).unwrap()
    }

    #[test]
    fn every_minimum_of_a_shipped_preset_is_reproduced() {
        let s = disk_drive();
        let a = Analysis::of(&s).unwrap();
        assert!(minima("disk-drive", &s, &a).unwrap() >= 6);
    }

    #[test]
    fn a_sweep_that_disagrees_with_direct_simulation_fails_loudly() {
        let s = disk_drive();
        let mut a = Analysis::of(&s).unwrap();
        let m = a.sweep.cases[1].arch[Arch::Cli].minimum.as_mut().unwrap();
        m.samples -= 1;
        let e = minima("disk-drive", &s, &a).unwrap_err();
        assert!(matches!(e, BatchError::Internal(_)));
        let text = e.to_string();
        assert!(
            text.starts_with(
                "internal check failed: disk-drive: case \"low-frequency error\", CLI"
            ),
            "{text}"
        );
    }

    #[test]
    fn the_worst_members_of_a_population_are_reproduced() {
        let s = disk_drive();
        let pop = s.population().cloned().unwrap();
        let r = crate::population::PopulationRun::new(&s, &pop).run(50, s.sweep_values().len() - 1);
        worst_members("disk-drive", &s, &r).unwrap();
        // The worst PI member said one sample worse than it is: still the worst, and the
        // direct sweep disagrees.
        let worst = r.worst(Arch::Pi).unwrap().clone();
        let mut bad = r.clone();
        let m = std::sync::Arc::make_mut(&mut bad.members)
            .iter_mut()
            .find(|m| m.index == worst.index)
            .unwrap();
        m.min.pi = crate::seek::SettleTime::Settled(worst.min.pi.samples().unwrap() + 1);
        assert_eq!(bad.worst(Arch::Pi).unwrap().index, worst.index);
        let e = worst_members("disk-drive", &s, &bad).unwrap_err();
        assert!(
            e.to_string()
                .contains(&format!("population member #{}, PI", worst.index)),
            "{e}"
        );
    }
}
