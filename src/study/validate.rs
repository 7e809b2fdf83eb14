//! The invariants of a [`Study`](super::Study), checked once per quantity. Bench files
//! use the same checks (and add the field path), so a rule is written in one place.

use super::{StudyParts, SweepOf};
use crate::{
    error::{Error, Result},
    limits::{
        MAX_CASES, MAX_MEMBER_SWEEP_POINTS, MAX_MEMBERS, MAX_ORDER, MAX_SWEEP_POINTS,
        MAX_TRAJECTORY_SAMPLES,
    },
    seek::Profile,
};

pub use crate::limits::{DISTANCE_RANGE, SAMPLE_RATE_RANGE};

fn out_of_range(what: &str, expected: impl Into<String>, value: f64) -> Error {
    Error::OutOfRange {
        what: what.to_string(),
        expected: expected.into(),
        value,
    }
}

/// `v` finite and inside `[lo, hi]`.
pub(crate) fn within(what: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(out_of_range(
            what,
            format!(
                "between {} and {}{unit}",
                crate::error::Short(lo),
                crate::error::Short(hi)
            ),
            v,
        ))
    }
}

/// The sample rate.
pub(crate) fn sample_rate(fs: f64) -> Result<f64> {
    within("the sample rate", fs, SAMPLE_RATE_RANGE, " Hz")
}

/// Samples per normalized unit: at least one sample, so that a unit is a time the
/// loop can see.
pub(crate) fn time_unit(samples: f64) -> Result<f64> {
    within(
        "the time unit",
        samples,
        (1.0, MAX_TRAJECTORY_SAMPLES),
        " samples",
    )
}

/// The settle band, a fraction of the move.
pub(crate) fn band(beta: f64) -> Result<f64> {
    if beta.is_finite() && beta > 0.0 && beta < 1.0 {
        Ok(beta)
    } else {
        Err(out_of_range(
            "the settle band",
            "strictly between 0 and 1 (a fraction of the move)",
            beta,
        ))
    }
}

/// The move distance `D` (either sign).
pub(crate) fn distance(d: f64) -> Result<f64> {
    within("|distance|", d.abs(), DISTANCE_RANGE, "").map(|_| d)
}

/// The sweep values of a study: see [`sweep_values`].
fn sweep(p: &StudyParts) -> Result<()> {
    sweep_values(
        &p.sweep_values,
        p.time_unit,
        p.sweep_of,
        p.profile,
        p.band.fraction(p.distance),
    )
}

/// Sweep values: nonempty, within the point limit, long to short, the shortest at least
/// one sample and the longest trajectory within the limit.
pub(crate) fn sweep_values(
    v: &[f64],
    unit: f64,
    of: SweepOf,
    profile: Profile,
    band: f64,
) -> Result<()> {
    if v.is_empty() {
        return Err(Error::Invalid {
            what: "the sweep".into(),
            why: "has no values".into(),
        });
    }
    if v.len() > MAX_SWEEP_POINTS {
        return Err(Error::Invalid {
            what: "the sweep".into(),
            why: format!(
                "has {} points, above the limit of {MAX_SWEEP_POINTS}",
                v.len()
            ),
        });
    }
    if v.windows(2).any(|w| {
        w[0].partial_cmp(&w[1])
            .is_none_or(std::cmp::Ordering::is_lt)
    }) {
        return Err(Error::Invalid {
            what: "the sweep".into(),
            why: "must run from long to short".into(),
        });
    }
    let shortest = v[v.len() - 1];
    shaped_reach(shortest, unit, of, profile, band)?;
    if !(shortest.is_finite() && shortest * unit >= 1.0) {
        return Err(out_of_range(
            "the shortest sweep value",
            format!(
                "at least one sample ({} units at {unit} samples per unit)",
                1.0 / unit
            ),
            shortest,
        ));
    }
    let longest = profile.length(of.duration(v[0], unit, profile, band));
    if !(longest.is_finite() && longest <= MAX_TRAJECTORY_SAMPLES) {
        return Err(out_of_range(
            "the longest trajectory (samples)",
            format!(
                "at most {MAX_TRAJECTORY_SAMPLES} samples (half the {}-sample horizon cap)",
                crate::limits::HORIZON_CAP
            ),
            longest,
        ));
    }
    Ok(())
}

/// A desired settle time a shaped profile can give: at least its shaped step's entry
/// into the band (the shaper's impulses take that long however short the move).
fn shaped_reach(v: f64, unit: f64, of: SweepOf, profile: Profile, band: f64) -> Result<()> {
    let shortest = profile.shortest_desired_settle(band) / unit;
    if of == SweepOf::Duration || profile.shaper.is_none() || v >= shortest {
        return Ok(());
    }
    Err(out_of_range(
        "the desired settle time",
        format!(
            "at least {} units for {} (its shaped step enters the band then)",
            crate::error::Num(shortest, 4),
            profile.name()
        ),
        v,
    ))
}

/// One sweep value asked for on its own (`--trace --td`): a trajectory of at least one
/// sample and at most the limit, as every value of a sweep.
pub(crate) fn seek_value(
    v: f64,
    unit: f64,
    of: SweepOf,
    profile: Profile,
    band: f64,
) -> Result<()> {
    shaped_reach(v, unit, of, profile, band)?;
    let samples = profile.length(of.duration(v, unit, profile, band));
    if v.is_finite() && v * unit >= 1.0 && samples.is_finite() && samples <= MAX_TRAJECTORY_SAMPLES
    {
        return Ok(());
    }
    let longest = match of {
        SweepOf::Duration => MAX_TRAJECTORY_SAMPLES / unit,
        // The desired settle time of the longest trajectory allowed.
        SweepOf::DesiredSettle => {
            let tm = MAX_TRAJECTORY_SAMPLES - profile.length(0.0);
            profile.band_entry_time(tm, band) / unit
        }
    };
    Err(out_of_range(
        "the sweep value",
        format!(
            "from {} to {} units (one sample to the {MAX_TRAJECTORY_SAMPLES}-sample trajectory \
             limit at {} samples per unit)",
            crate::error::Num(1.0 / unit, 4),
            crate::error::Num(longest, 4),
            crate::error::Short(unit)
        ),
        v,
    ))
}

/// Cases: between one and the limit, unique nonempty names, finite plants of bounded
/// order.
pub(crate) fn cases(p: &StudyParts) -> Result<()> {
    let n = p.cases.len();
    if n == 0 || n > MAX_CASES {
        return Err(Error::Invalid {
            what: "the cases".into(),
            why: format!("there must be between 1 and {MAX_CASES}, but there are {n}"),
        });
    }
    for (i, c) in p.cases.iter().enumerate() {
        if c.name.trim().is_empty() {
            return Err(Error::Invalid {
                what: format!("case {i}"),
                why: "has an empty name".into(),
            });
        }
        if p.cases[..i].iter().any(|o| o.name == c.name) {
            return Err(Error::Invalid {
                what: format!("case {i}"),
                why: format!("\"{}\" is already the name of an earlier case", c.name),
            });
        }
        if !c.plant.is_finite() {
            return Err(Error::Invalid {
                what: format!("case \"{}\"", c.name),
                why: "the plant has non-finite zeros, poles or gain".into(),
            });
        }
        if c.plant.order() > MAX_ORDER {
            return Err(Error::Invalid {
                what: format!("case \"{}\"", c.name),
                why: format!(
                    "order {} is above the limit of {MAX_ORDER}",
                    c.plant.order()
                ),
            });
        }
    }
    Ok(())
}

/// Every invariant of a study.
pub(crate) fn study(p: &StudyParts) -> Result<()> {
    if p.name.trim().is_empty() {
        return Err(Error::Invalid {
            what: "the bench name".into(),
            why: "is empty".into(),
        });
    }
    sample_rate(p.fs)?;
    time_unit(p.time_unit)?;
    band(p.band.fraction(p.distance))?;
    distance(p.distance)?;
    sweep(p)?;
    cases(p)?;
    if let Some(pop) = &p.population {
        if pop.count == 0 || pop.count > MAX_MEMBERS {
            return Err(out_of_range(
                "the population's member count",
                format!("between 1 and {MAX_MEMBERS}"),
                pop.count as f64,
            ));
        }
        if pop.count.saturating_mul(p.sweep_values.len()) > MAX_MEMBER_SWEEP_POINTS {
            return Err(Error::Invalid {
                what: "the population".into(),
                why: format!(
                    "{} members × {} sweep points is above the limit of \
                     {MAX_MEMBER_SWEEP_POINTS} member-points",
                    pop.count,
                    p.sweep_values.len()
                ),
            });
        }
    }
    Ok(())
}
