//! From a parsed [`Bench`] to a validated [`Study`]: every check names the field.
//!
//! Conventions (written in `presets/TEMPLATE.ron` too):
//! - a complex zero or pole `(re, im)` with `im ≠ 0` stands for the conjugate pair;
//! - gain normalization (`dc_gain`) is applied once, to the nominal; a case that changes a
//!   mode keeps the nominal's numerator and gain (a shifted modal frequency keeps the
//!   mode's residue `K ωₙ²`, i.e. its high-frequency gain, and changes its DC gain);
//! - a continuous modal plant is a sum of modes with signed modal gains;
//! - an extra resonance (`NominalTimes(Resonance(..))`) is the ZOH discretization of
//!   `ω²/(s² + 2ζωs + ω²)`, unit DC gain.

mod case;
mod compensator;
mod plant;
mod population;
pub use population::{MAX_MEMBER_SWEEP_POINTS, MAX_MEMBERS};

use std::collections::HashSet;

use super::{
    PresetError,
    schema::{Bench, MethodSpec, SweepKind, TrajectorySpec},
};
use crate::{
    error::Error,
    inverse::{Design, DesignOptions, Method},
    seek::Profile,
    study::{Case, Study, SweepOf},
};
use plant::Ctx;

/// Largest model order accepted (poles, or zeros plus delay).
pub const MAX_ORDER: usize = 40;
/// Most sweep points accepted.
pub const MAX_SWEEP_POINTS: usize = 2000;
/// Most cases accepted.
pub const MAX_CASES: usize = 64;

pub(super) type R<T> = Result<T, PresetError>;

pub(super) fn invalid(path: impl Into<String>, message: impl Into<String>) -> PresetError {
    PresetError::invalid(path.into(), message.into())
}

pub(super) fn finite(path: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be a finite number, not {v}")))
    }
}

pub(super) fn positive(path: &str, v: f64) -> R<f64> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be positive, but is {v}")))
    }
}

pub(super) fn coefficients(path: &str, c: &[f64]) -> R<()> {
    if c.is_empty() {
        return Err(invalid(
            path,
            "is empty: a polynomial needs at least one coefficient",
        ));
    }
    for (i, &v) in c.iter().enumerate() {
        finite(&format!("{path}[{i}]"), v)?;
    }
    if c.iter().all(|&v| v == 0.0) {
        return Err(invalid(path, "is all zeros"));
    }
    Ok(())
}

/// The sweep values `from, from − step, …` down to `to` (inclusive within 1e-9·step).
fn sweep_values(s: &super::schema::SweepSpec) -> R<Vec<f64>> {
    positive("sweep.step", s.step)?;
    positive("sweep.from", s.from)?;
    positive("sweep.to", s.to)?;
    if s.from < s.to {
        return Err(invalid(
            "sweep",
            format!(
                "is inverted: it runs from long to short, so from ({}) must be ≥ to ({})",
                s.from, s.to
            ),
        ));
    }
    let count = ((s.from - s.to) / s.step + 1e-9).floor() + 1.0;
    if count > MAX_SWEEP_POINTS as f64 {
        return Err(invalid(
            "sweep",
            format!("has {count} points, above the limit of {MAX_SWEEP_POINTS}"),
        ));
    }
    Ok((0..count as usize)
        .map(|i| s.from - i as f64 * s.step)
        .collect())
}

/// Validate a bench and build its study.
pub fn build(b: &Bench) -> R<Study> {
    if b.name.trim().is_empty() {
        return Err(invalid("name", "is empty"));
    }
    let fs = positive("sample_rate_hz", b.sample_rate_hz)?;
    let ctx = Ctx { fs };
    let time_unit = time_unit(b, fs)?;
    finite("settle_band", b.settle_band)?;
    if !(b.settle_band > 0.0 && b.settle_band < 1.0) {
        return Err(invalid(
            "settle_band",
            format!(
                "must be strictly between 0 and 1 (a fraction of the move), but is {}",
                b.settle_band
            ),
        ));
    }
    let (profile, distance) = match b.trajectory {
        TrajectorySpec::BangBang { distance } => (Profile::BangBang, distance),
        TrajectorySpec::MinimumJerk { distance } => (Profile::MinimumJerk, distance),
    };
    finite("trajectory.distance", distance)?;
    if distance == 0.0 {
        return Err(invalid(
            "trajectory.distance",
            "is zero: a seek needs a move",
        ));
    }
    let sweep = sweep_values(&b.sweep)?;
    check_trajectory_length(&b.sweep, time_unit, profile, b.settle_band)?;
    let nominal = ctx.nominal("nominal", &b.nominal)?;
    let comp = ctx.compensator(&b.compensator)?;
    let design = design(b, &nominal.0, &comp)?;
    let cases = cases(b, &ctx, &nominal)?;
    let population = b
        .population
        .as_ref()
        .map(|p| population::build(p, &nominal.1, fs, sweep.len()))
        .transpose()?;
    Ok(Study {
        name: b.name.clone(),
        fs,
        time_unit,
        design,
        cases,
        profile,
        distance,
        band: b.settle_band,
        sweep,
        sweep_of: match b.sweep.of {
            SweepKind::DesiredSettle => SweepOf::DesiredSettle,
            SweepKind::Duration => SweepOf::Duration,
        },
        family: nominal.1,
        population,
    })
}

/// Longest trajectory accepted, in samples (half the horizon cap, so that every seek
/// has room to settle inside the horizon).
pub const MAX_TRAJECTORY_SAMPLES: f64 = (crate::seek::HORIZON_CAP / 2) as f64;

/// The sweep's longest trajectory must fit the horizon.
fn check_trajectory_length(
    s: &super::schema::SweepSpec,
    unit: f64,
    profile: Profile,
    band: f64,
) -> R<()> {
    let samples = s.from * unit;
    let duration = match s.of {
        SweepKind::DesiredSettle => profile.duration_for_desired_settle(samples, band),
        SweepKind::Duration => samples,
    };
    if !(duration.is_finite() && duration <= MAX_TRAJECTORY_SAMPLES) {
        return Err(invalid(
            "sweep.from",
            format!(
                "the longest trajectory would last {duration:.0} samples, above the limit of \
                 {MAX_TRAJECTORY_SAMPLES} (half the {}-sample horizon cap); lower sweep.from or \
                 the time unit",
                crate::seek::HORIZON_CAP
            ),
        ));
    }
    Ok(())
}

/// Longest series or preview accepted.
pub const MAX_SERIES_LENGTH: usize = 1000;

fn series_length(path: &str, n: usize) -> R<()> {
    if n == 0 || n > MAX_SERIES_LENGTH {
        return Err(invalid(
            path,
            format!("must be between 1 and {MAX_SERIES_LENGTH}, but is {n}"),
        ));
    }
    Ok(())
}

/// Samples per normalized unit, from `time_unit_samples` or `time_unit_ms`.
fn time_unit(b: &Bench, fs: f64) -> R<f64> {
    match (b.time_unit_samples, b.time_unit_ms) {
        (Some(_), Some(_)) => Err(invalid(
            "time_unit_samples",
            "give time_unit_samples or time_unit_ms, not both",
        )),
        (None, None) => Err(invalid(
            "time_unit_samples",
            "missing: give time_unit_samples or time_unit_ms",
        )),
        (Some(s), None) => positive("time_unit_samples", s),
        (None, Some(ms)) => Ok(positive("time_unit_ms", ms)? * fs / 1000.0),
    }
}

/// PI and CLI designed on the nominal; core errors mapped to the field they concern.
fn design(b: &Bench, nominal: &crate::lti::Zpk, comp: &crate::lti::Zpk) -> R<Design> {
    let radius = finite(
        "inversion.uninvertible_radius",
        b.inversion.uninvertible_radius,
    )?;
    if !(radius > 0.5 && radius <= 1.0) {
        return Err(invalid(
            "inversion.uninvertible_radius",
            format!("must be in (0.5, 1], but is {radius}"),
        ));
    }
    let method = match b.inversion.method {
        MethodSpec::Zpetc => Method::Zpetc,
        MethodSpec::NpzIgnore => Method::NpzIgnore,
        MethodSpec::Zmetc => Method::Zmetc,
        MethodSpec::TruncatedSeries { terms } => {
            series_length("inversion.method.terms", terms)?;
            Method::TruncatedSeries { terms }
        }
        MethodSpec::Preview { samples } => {
            series_length("inversion.method.samples", samples)?;
            Method::Preview { samples }
        }
    };
    Design::new(
        nominal,
        comp,
        DesignOptions {
            uninvertible_radius: radius,
            method,
        },
    )
    .map_err(|e| {
        let path = match e {
            Error::ZeroAtOne { .. } | Error::MethodUndefined { .. } => "nominal",
            _ => "compensator",
        };
        invalid(path, e.to_string())
    })
}

/// The true plants, with unique names.
fn cases(b: &Bench, ctx: &Ctx, nominal: &(crate::lti::Zpk, crate::study::Family)) -> R<Vec<Case>> {
    if b.cases.is_empty() {
        return Err(invalid(
            "cases",
            "is empty: give at least one true plant (e.g. Nominal)",
        ));
    }
    if b.cases.len() > MAX_CASES {
        return Err(invalid(
            "cases",
            format!(
                "has {} cases, above the limit of {MAX_CASES}",
                b.cases.len()
            ),
        ));
    }
    let mut seen = HashSet::new();
    let mut cases = Vec::with_capacity(b.cases.len());
    for (i, c) in b.cases.iter().enumerate() {
        let path = format!("cases[{i}]");
        if c.name.trim().is_empty() {
            return Err(invalid(format!("{path}.name"), "is empty"));
        }
        if !seen.insert(c.name.clone()) {
            return Err(invalid(
                format!("{path}.name"),
                format!("\"{}\" is already the name of an earlier case", c.name),
            ));
        }
        let plant = ctx.case(&format!("{path}.plant"), nominal, &c.plant)?;
        cases.push(Case {
            name: c.name.clone(),
            plant,
        });
    }
    Ok(cases)
}
