//! A preset's `population`, checked: counts, bounds, mode indices.

use super::{R, finite, invalid};
use crate::error::Short;
use crate::limits::{
    GAIN_FACTOR_RANGE, MAX_DRAWN_DELAY, MAX_DRAWS, MAX_MEMBER_SWEEP_POINTS, MAX_MEMBERS, MAX_ORDER,
    MAX_ZETA, MODAL_GAIN_MAX,
};
use crate::{
    family::{Distribution, Draw, Family, ModeParam, Population, Variants},
    preset::schema::{Perturbation, PopulationSpec},
};

/// A distribution's rule, in words: finite numbers inside `[lowest, highest]`, a
/// spread (a zero-spread draw gives every member the same value: that is a case, not a
/// population), and for a normal a window it lands in often enough to be drawn from.
fn dist(path: &str, d: &Distribution, lowest: f64, highest: f64) -> R<Distribution> {
    let at = |field: &str| format!("{path}.{field}");
    match *d {
        Distribution::Uniform { lo, hi } => {
            finite(&at("lo"), lo)?;
            finite(&at("hi"), hi)?;
        }
        Distribution::Normal { mean, sd, lo, hi } => {
            finite(&at("mean"), mean)?;
            finite(&at("sd"), sd)?;
            finite(&at("lo"), lo)?;
            finite(&at("hi"), hi)?;
            if sd <= 0.0 {
                return Err(invalid(
                    at("sd"),
                    format!(
                        "must be > 0, but is {sd}: a draw without spread gives every member \
                         the same value (make it a case instead)"
                    ),
                ));
            }
            if !(lo..=hi).contains(&mean) {
                return Err(invalid(
                    at("mean"),
                    format!(
                        "must lie inside [lo, hi] = [{}, {}], but is {}",
                        Short(lo),
                        Short(hi),
                        Short(mean)
                    ),
                ));
            }
        }
    }
    let (lo, hi) = d.bounds();
    if lo > hi {
        return Err(invalid(
            path,
            format!("lo ({}) is above hi ({})", Short(lo), Short(hi)),
        ));
    }
    if lo < lowest || hi > highest {
        return Err(invalid(
            path,
            format!(
                "[{}, {}] leaves the meaningful range [{}, {}]",
                Short(lo),
                Short(hi),
                Short(lowest),
                Short(highest)
            ),
        ));
    }
    if lo == hi {
        return Err(invalid(
            path,
            format!(
                "has no spread (lo = hi = {}): every member would get the same value \
                 (make it a case instead)",
                Short(lo)
            ),
        ));
    }
    if let Distribution::Normal { sd, .. } = *d {
        let mass = d.probability_inside();
        if mass < MIN_NORMAL_MASS {
            return Err(invalid(
                path,
                format!(
                    "a normal with sd {} lands inside [{}, {}] only {:.2} % of the time \
                     (at least {} % is needed): give a smaller sd, or Uniform(lo, hi)",
                    Short(sd),
                    Short(lo),
                    Short(hi),
                    100.0 * mass,
                    100.0 * MIN_NORMAL_MASS
                ),
            ));
        }
    }
    Ok(*d)
}

/// Least probability a bounded normal's window must hold (so redrawing finds it).
const MIN_NORMAL_MASS: f64 = 0.01;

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

/// The largest member the draws can make stays within the order limit: the nominal's
/// poles, two per drawn resonance, and every drawn delay at its longest.
fn member_order(p: &PopulationSpec, family: &Family, fs: f64) -> R<()> {
    let nominal = family.zpk(fs).map_or(0, |g| g.order());
    let mut order = nominal;
    let mut delay = 0;
    for d in &p.draws {
        match d {
            Perturbation::Resonance { .. } => order += 2,
            Perturbation::Delay { max, .. } => delay += max,
            _ => {}
        }
    }
    if delay > MAX_DRAWN_DELAY {
        return Err(invalid(
            "population.draws",
            format!(
                "draw up to {delay} samples of delay in all, above the limit of {MAX_DRAWN_DELAY}"
            ),
        ));
    }
    if order + delay > MAX_ORDER {
        return Err(invalid(
            "population.draws",
            format!(
                "a member could have order {} (the nominal's {} poles, two per resonance, \
                 {delay} samples of delay), above the limit of {MAX_ORDER}",
                order + delay,
                nominal
            ),
        ));
    }
    Ok(())
}

/// Members × sweep points within [`MAX_MEMBER_SWEEP_POINTS`]; `fewer` says how to get
/// fewer members.
fn member_points(path: &str, count: usize, sweep_points: usize, fewer: &str) -> R<()> {
    if count.saturating_mul(sweep_points) > MAX_MEMBER_SWEEP_POINTS {
        return Err(invalid(
            path,
            format!(
                "{count} members × {sweep_points} sweep points is above the limit of \
                 {MAX_MEMBER_SWEEP_POINTS} member-points; {fewer} or coarsen the sweep"
            ),
        ));
    }
    Ok(())
}

/// Check and convert a population spec.
pub(super) fn build(
    p: &PopulationSpec,
    family: &Family,
    fs: f64,
    sweep_points: usize,
) -> R<Population> {
    if let Some(v) = &p.variants {
        return variants(p, v, family, sweep_points);
    }
    let Some(count) = p.count else {
        return Err(invalid(
            "population.count",
            "missing: give count (with draws), or variants",
        ));
    };
    if count == 0 || count > MAX_MEMBERS {
        return Err(invalid(
            "population.count",
            format!("must be between 1 and {MAX_MEMBERS}, but is {count}"),
        ));
    }
    member_points("population.count", count, sweep_points, "lower the count")?;
    if p.draws.len() > MAX_DRAWS {
        return Err(invalid(
            "population.draws",
            format!(
                "has {} draws, above the limit of {MAX_DRAWS}",
                p.draws.len()
            ),
        ));
    }
    member_order(p, family, fs)?;
    let draws = draws(&p.draws, family, fs, "population.draws")?;
    Ok(Population {
        count,
        seed: p.seed,
        draws,
        variants: None,
        base: None,
    })
}

/// A variant table, checked: no draws beside it, every table non-empty, every row one
/// entry per nominal mode, changes that leave frequencies and damping positive, a rigid
/// body's frequency and damping unchanged.
fn variants(
    p: &PopulationSpec,
    v: &Variants,
    family: &Family,
    sweep_points: usize,
) -> R<Population> {
    if !p.draws.is_empty() {
        return Err(invalid(
            "population.draws",
            "give draws (random members) or variants (a table), not both",
        ));
    }
    let modes = family.mode_count();
    if modes == 0 {
        return Err(invalid(
            "population.variants",
            "the nominal has no modes to vary (give it as Modal or ZerosPoles with modes)",
        ));
    }
    variant_rows(v, family, modes)?;
    if v.loop_gain_percent.is_empty() {
        return Err(invalid(
            "population.variants.loop_gain_percent",
            "is empty: give [0] for the nominal loop gain",
        ));
    }
    for (i, &k) in v.loop_gain_percent.iter().enumerate() {
        let ep = format!("population.variants.loop_gain_percent[{i}]");
        finite(&ep, k)?;
        if k <= -100.0 {
            return Err(invalid(
                ep,
                format!("is {k} %: the loop gain would be zero or negative"),
            ));
        }
    }
    let [h, z, g, k] = v.table_lengths();
    let product = format!(
        "{h} hz_percent × {z} zeta_percent × {g} gain_percent × {k} loop_gain_percent rows"
    );
    let count = match v.checked_count() {
        Some(c) if c <= MAX_MEMBERS => c,
        Some(c) => {
            return Err(invalid(
                "population.variants",
                format!("{product} combine to {c} members, above the limit of {MAX_MEMBERS}"),
            ));
        }
        None => {
            return Err(invalid(
                "population.variants",
                format!(
                    "{product} combine to more than {} members, above the limit of {MAX_MEMBERS}",
                    usize::MAX
                ),
            ));
        }
    };
    member_points(
        "population.variants",
        count,
        sweep_points,
        "shorten the tables",
    )?;
    if let Some(c) = p.count
        && c != count
    {
        return Err(invalid(
            "population.count",
            format!("is {c}, but the variant table combines to {count} members (leave count out)"),
        ));
    }
    Ok(Population {
        count,
        seed: p.seed,
        draws: Vec::new(),
        variants: Some(v.clone()),
        base: None,
    })
}

/// Every row of the three per-mode tables: one entry per mode, finite, above its floor, a
/// rigid body's frequency and damping unchanged.
fn variant_rows(v: &Variants, family: &Family, modes: usize) -> R<()> {
    for (name, table, floor) in [
        ("hz_percent", &v.hz_percent, -100.0),
        ("zeta_percent", &v.zeta_percent, -100.0),
        ("gain_percent", &v.gain_percent, f64::NEG_INFINITY),
    ] {
        let path = format!("population.variants.{name}");
        if table.is_empty() {
            return Err(invalid(
                path,
                "is empty: give at least one row ([0, …] for no change)",
            ));
        }
        for (r, row) in table.iter().enumerate() {
            let rp = format!("{path}[{r}]");
            if row.len() != modes {
                return Err(invalid(
                    rp,
                    format!(
                        "has {} entries, but the plant it varies has {modes} mode(s): one change per mode, in its order",
                        row.len()
                    ),
                ));
            }
            for (m, &x) in row.iter().enumerate() {
                let ep = format!("{rp}[{m}]");
                finite(&ep, x)?;
                if x <= floor {
                    return Err(invalid(
                        ep,
                        format!(
                            "is {x} %: a change of -100 % or less leaves no frequency or damping"
                        ),
                    ));
                }
                let rigid = matches!(family.mode(m), Some(crate::lti::ModalTerm::Rigid { .. }));
                if rigid && x != 0.0 && name != "gain_percent" {
                    return Err(invalid(
                        ep,
                        format!(
                            "is {x} %, but mode {m} is a rigid body, which has no frequency or damping to change (write 0)"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Draws from their RON form; errors name `at[i]`.
pub(super) fn draws(list: &[Perturbation], family: &Family, fs: f64, at: &str) -> R<Vec<Draw>> {
    let nyquist = fs / 2.0 * (1.0 - 1e-9);
    let mut draws = Vec::with_capacity(list.len());
    for (i, d) in list.iter().enumerate() {
        let path = format!("{at}[{i}]");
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
                mode_draw(&path, family, *mode, ModeParam::Zeta, zeta, (0.0, MAX_ZETA))?
            }
            Perturbation::ModeGain { mode, gain } => mode_draw(
                &path,
                family,
                *mode,
                ModeParam::Gain,
                gain,
                (-MODAL_GAIN_MAX, MODAL_GAIN_MAX),
            )?,
            Perturbation::Gain(g) => Draw::Gain(dist(
                &format!("{path}.Gain"),
                g,
                GAIN_FACTOR_RANGE.0,
                GAIN_FACTOR_RANGE.1,
            )?),
            Perturbation::Resonance { hz, zeta } => Draw::Resonance {
                hz: dist(&format!("{path}.hz"), hz, f64::MIN_POSITIVE, nyquist)?,
                zeta: dist(&format!("{path}.zeta"), zeta, 0.0, MAX_ZETA)?,
            },
            Perturbation::Delay { min, max } => {
                if min >= max || *max > MAX_DRAWN_DELAY {
                    return Err(invalid(
                        path,
                        format!(
                            "delay must satisfy min < max ≤ {MAX_DRAWN_DELAY}, but is \
                             {min}..{max}{}",
                            if min == max {
                                " (no spread: make it a case, NominalTimes(Delay(n)))"
                            } else {
                                ""
                            }
                        ),
                    ));
                }
                Draw::Delay {
                    min: *min,
                    max: *max,
                }
            }
        });
    }
    Ok(draws)
}
