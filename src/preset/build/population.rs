//! A preset's `population`, checked: counts, bounds, mode indices.

use super::{R, finite, invalid};
use crate::limits::{MAX_MEMBER_SWEEP_POINTS, MAX_MEMBERS, MAX_ORDER};
use crate::{
    preset::schema::{Perturbation, PopulationSpec},
    study::{
        Family,
        population::{Distribution, Draw, ModeParam, Population},
    },
};

fn dist(path: &str, d: &Distribution, lowest: f64, highest: f64) -> R<Distribution> {
    let out = match *d {
        Distribution::Uniform { lo, hi } => {
            finite(&format!("{path}.lo"), lo)?;
            finite(&format!("{path}.hi"), hi)?;
            Distribution::Uniform { lo, hi }
        }
        Distribution::Normal { mean, sd, lo, hi } => {
            finite(&format!("{path}.mean"), mean)?;
            finite(&format!("{path}.sd"), sd)?;
            finite(&format!("{path}.lo"), lo)?;
            finite(&format!("{path}.hi"), hi)?;
            if sd < 0.0 {
                return Err(invalid(
                    format!("{path}.sd"),
                    format!("must be ≥ 0, but is {sd}"),
                ));
            }
            Distribution::Normal { mean, sd, lo, hi }
        }
    };
    let (lo, hi) = out.bounds();
    if lo > hi {
        return Err(invalid(path, format!("lo ({lo}) is above hi ({hi})")));
    }
    if lo < lowest || hi > highest {
        return Err(invalid(
            path,
            format!("[{lo}, {hi}] leaves the meaningful range [{lowest}, {highest}]"),
        ));
    }
    Ok(out)
}

fn mode_index(path: &str, family: &Family, mode: usize) -> R<()> {
    let n = family.mode_count();
    if mode >= n {
        return Err(invalid(
            format!("{path}.mode"),
            format!("mode {mode} does not exist: the nominal has {n} mode(s), numbered from 0"),
        ));
    }
    Ok(())
}

/// A draw of one parameter of a nominal mode, its distribution inside `range`.
fn mode_draw(
    path: &str,
    family: &Family,
    mode: usize,
    param: ModeParam,
    d: &Distribution,
    (lowest, highest): (f64, f64),
) -> R<Draw> {
    mode_index(path, family, mode)?;
    Ok(Draw::Mode {
        mode,
        param,
        dist: dist(&format!("{path}.{}", param.key()), d, lowest, highest)?,
    })
}

/// Check and convert a population spec.
pub(super) fn build(
    p: &PopulationSpec,
    family: &Family,
    fs: f64,
    sweep_points: usize,
) -> R<Population> {
    if p.count == 0 || p.count > MAX_MEMBERS {
        return Err(invalid(
            "population.count",
            format!("must be between 1 and {MAX_MEMBERS}, but is {}", p.count),
        ));
    }
    if p.count.saturating_mul(sweep_points) > MAX_MEMBER_SWEEP_POINTS {
        return Err(invalid(
            "population.count",
            format!(
                "{} members × {sweep_points} sweep points is above the limit of \
                 {MAX_MEMBER_SWEEP_POINTS} member-points; lower the count or coarsen the sweep",
                p.count
            ),
        ));
    }
    let nyquist = fs / 2.0 * (1.0 - 1e-9);
    let mut draws = Vec::with_capacity(p.draws.len());
    for (i, d) in p.draws.iter().enumerate() {
        let path = format!("population.draws[{i}]");
        draws.push(match d {
            Perturbation::ModeHz { mode, hz } => mode_draw(
                &path,
                family,
                *mode,
                ModeParam::Hz,
                hz,
                (f64::MIN_POSITIVE, nyquist),
            )?,
            Perturbation::ModeZeta { mode, zeta } => {
                mode_draw(&path, family, *mode, ModeParam::Zeta, zeta, (0.0, f64::MAX))?
            }
            Perturbation::ModeGain { mode, gain } => mode_draw(
                &path,
                family,
                *mode,
                ModeParam::Gain,
                gain,
                (f64::MIN, f64::MAX),
            )?,
            Perturbation::Gain(g) => {
                Draw::Gain(dist(&format!("{path}.Gain"), g, f64::MIN, f64::MAX)?)
            }
            Perturbation::Resonance { hz, zeta } => Draw::Resonance {
                hz: dist(&format!("{path}.hz"), hz, f64::MIN_POSITIVE, nyquist)?,
                zeta: dist(&format!("{path}.zeta"), zeta, 0.0, f64::MAX)?,
            },
            Perturbation::Delay { min, max } => {
                if min > max || *max > MAX_ORDER {
                    return Err(invalid(
                        path,
                        format!("delay must satisfy min ≤ max ≤ {MAX_ORDER}, but is {min}..{max}"),
                    ));
                }
                Draw::Delay {
                    min: *min,
                    max: *max,
                }
            }
        });
    }
    Ok(Population {
        count: p.count,
        seed: p.seed,
        draws,
    })
}
