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
    r: &crate::study::population::PopulationResult,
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
