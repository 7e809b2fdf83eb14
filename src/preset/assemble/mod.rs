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
mod conditioning;
mod design;
mod plant;
mod population;
mod trajectory;

use std::collections::HashSet;

use super::{
    PresetError,
    schema::{Band, BandSpec, Bench, MethodSpec, SweepKind},
};
use crate::{
    error::Error,
    inverse::{Design, DesignOptions, Method},
    study::{Case, SettleBand, Study, StudyParts, SweepOf, validate},
};
use plant::Ctx;

pub(super) use crate::limits::{MAX_CASES, MAX_ORDER, MAX_SERIES_LENGTH, MAX_SWEEP_POINTS};

pub(super) type R<T> = Result<T, PresetError>;

pub(super) fn invalid(path: impl Into<String>, message: impl Into<String>) -> PresetError {
    PresetError::invalid(path.into(), message.into())
}

pub(super) fn finite(path: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(
            path,
            format!("must be a finite number, not {}", crate::error::Short(v)),
        ))
    }
}

pub(super) fn positive(path: &str, v: f64) -> R<f64> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            path,
            format!("must be positive, but is {}", crate::error::Short(v)),
        ))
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
    // A last value that rounding put just below `to` (0.3 − 3·0.1 = −5.6e-17) is `to`.
    Ok((0..count as usize)
        .map(|i| (s.from - i as f64 * s.step).max(s.to))
        .collect())
}

/// A core rule's verdict at a field path.
pub(super) fn rule<T>(path: &str, r: crate::error::Result<T>) -> R<T> {
    r.map_err(|e| match e {
        Error::OutOfRange {
            expected, value, ..
        } => invalid(
            path,
            format!("must be {expected}, but is {}", crate::error::Short(value)),
        ),
        Error::Invalid { why, .. } => invalid(path, why),
        other => invalid(path, other.to_string()),
    })
}

/// A bench's `moves`: at most [`MAX_MOVES`](crate::limits::MAX_MOVES), each a distance
/// within range.
fn moves(list: &[f64]) -> R<()> {
    let max = crate::limits::MAX_MOVES;
    if list.len() > max {
        return Err(invalid(
            "moves",
            format!("has {} moves, above the limit of {max}", list.len()),
        ));
    }
    for (i, &d) in list.iter().enumerate() {
        rule(&format!("moves[{i}]"), validate::distance(d))?;
    }
    Ok(())
}

/// Validate a bench and build its study.
pub fn build(b: &Bench) -> R<Study> {
    if b.name.trim().is_empty() {
        return Err(invalid("name", "is empty"));
    }
    let fs = rule("sample_rate_hz", validate::sample_rate(b.sample_rate_hz))?;
    let ctx = Ctx::new(fs);
    let time_unit = time_unit(b, fs)?;
    let profile = trajectory::profile(&b.trajectory, fs, "trajectory")?;
    moves(&b.moves)?;
    let distance = rule(
        "trajectory.distance",
        validate::distance(b.trajectory.distance()),
    )?;
    let band = settle_band(b.settle_band, distance)?;
    let sweep_of = match b.sweep.of {
        SweepKind::DesiredSettle => SweepOf::DesiredSettle,
        SweepKind::Duration => SweepOf::Duration,
    };
    let sweep_values = sweep_values(&b.sweep)?;
    rule(
        "sweep",
        validate::sweep_values(
            &sweep_values,
            time_unit,
            sweep_of,
            profile,
            band.fraction(distance),
        ),
    )?;
    let nominal = ctx.nominal("nominal", &b.nominal)?;
    let comp = compensator(b, &ctx)?;
    let design = design(b, &nominal.0, comp.as_ref())?;
    let cases = cases(b, &ctx, &nominal, comp.as_ref())?;
    let population = b
        .population
        .as_ref()
        .map(|p| {
            let base = p
                .plant
                .as_ref()
                .map(|pl| ctx.nominal("population.plant", pl))
                .transpose()?
                .map(|(_, f)| f);
            let mut pop = population::build(
                p,
                base.as_ref().unwrap_or(&nominal.1),
                fs,
                sweep_values.len(),
            )?;
            pop.base = base;
            Ok(pop)
        })
        .transpose()?;
    let adapt_draws = b
        .adapt
        .as_ref()
        .map(|a| population::draws(&a.params, &nominal.1, fs, "adapt.params"))
        .transpose()?;
    let intersample = b.intersample.unwrap_or(1);
    crate::lti::sampled::check_points(intersample)
        .map_err(|e| invalid("intersample", e.to_string()))?;
    if !b.feedback {
        // Feedforward alone is final-state control's setting: its inputs steer the
        // plant's state (its continuous model sampled, or its z-model realized).
        nominal.1.realization(fs).map_err(|e| {
            invalid(
                "feedback",
                format!(
                    "false runs the seeks feedforward alone, designed on the plant's state \
                     space, but {e}"
                ),
            )
        })?;
    }
    rule(
        "",
        Study::new(StudyParts {
            name: b.name.clone(),
            fs,
            time_unit,
            design,
            cases,
            profile,
            distance,
            band,
            sweep_values,
            sweep_of,
            family: nominal.1,
            population,
            design_space: design::space(b, fs)?,
            adapt_draws,
            intersample,
            feedback: b.feedback,
            warnings: ctx.warnings.take(),
        }),
    )
}

/// The band in the units the bench gave it, validated as a fraction of the move.
fn settle_band(spec: BandSpec, distance: f64) -> R<SettleBand> {
    match spec {
        BandSpec::Fraction(beta) | BandSpec::Given(Band::Relative(beta)) => Ok(
            SettleBand::Relative(rule("settle_band", validate::band(beta))?),
        ),
        BandSpec::Given(Band::Absolute(width)) => {
            let path = "settle_band.Absolute";
            finite(path, width)?;
            if width <= 0.0 {
                return Err(invalid(
                    path,
                    format!("is {width}; a band's half-width in output units must be above 0"),
                ));
            }
            let beta = width / distance.abs();
            if beta >= 1.0 {
                return Err(invalid(
                    path,
                    format!(
                        "±{} is {} % of the move of {}: a band at least as wide as the move \
                         is settled before the move starts",
                        crate::error::Short(width),
                        crate::error::Short(100.0 * beta),
                        crate::error::Short(distance)
                    ),
                ));
            }
            rule(path, validate::band(beta))?;
            Ok(SettleBand::Absolute(width))
        }
    }
}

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
        (Some(s), None) => rule("time_unit_samples", validate::time_unit(s)),
        (None, Some(ms)) => rule(
            "time_unit_ms",
            validate::time_unit(positive("time_unit_ms", ms)? * fs / 1000.0),
        ),
    }
}

/// PI and CLI designed on the nominal; core errors mapped to the field they concern.
/// The bench's compensator, `None` on a bench that runs feedforward alone without one.
fn compensator(b: &Bench, ctx: &Ctx) -> R<Option<crate::lti::Zpk>> {
    match (&b.compensator, b.feedback) {
        (Some(c), _) => Ok(Some(ctx.compensator(c)?)),
        (None, false) => Ok(None),
        (None, true) => Err(invalid(
            "compensator",
            "is missing: the bench's seeks run through its loop (feedback: true, the \
             default), and the loop needs the compensator C that closes it; a bench whose \
             seeks run feedforward alone says feedback: false",
        )),
    }
}

/// The bench's design: PI and CLI through its compensator, or PI's inverse alone on a
/// bench without one.
fn design(b: &Bench, nominal: &crate::lti::Zpk, comp: Option<&crate::lti::Zpk>) -> R<Design> {
    let radius = finite(
        "inversion.uninvertible_radius",
        b.inversion.uninvertible_radius,
    )?;
    if !(radius > 0.5 && radius <= 1.0) {
        return Err(invalid(
            "inversion.uninvertible_radius",
            format!(
                "must be in (0.5, 1], but is {}",
                crate::error::Short(radius)
            ),
        ));
    }
    let method = match b.inversion.method {
        MethodSpec::Zpetc => Method::Zpetc,
        MethodSpec::NpzIgnore => Method::NpzIgnore,
        MethodSpec::Zmetc => Method::Zmetc,
        MethodSpec::TruncatedSeries { terms } => {
            if let Some(n) = terms {
                series_length("inversion.method.terms", n)?;
            }
            Method::TruncatedSeries { terms }
        }
        MethodSpec::Preview { samples } => {
            if let Some(n) = samples {
                series_length("inversion.method.samples", n)?;
            }
            Method::Preview { samples }
        }
    };
    let options = DesignOptions {
        uninvertible_radius: radius,
        method,
    };
    match comp {
        Some(c) => Design::new(nominal, c, options),
        None => Design::feedforward_alone(nominal, options),
    }
    .map_err(|e| {
        // Without a compensator every error is the plant's.
        let path = match e {
            Error::ZeroAtOne { .. } | Error::MethodUndefined { .. } => "nominal",
            _ if comp.is_none() => "nominal",
            _ => "compensator",
        };
        invalid(path, e.to_string())
    })
}

/// The true plants, with unique names.
fn cases(
    b: &Bench,
    ctx: &Ctx,
    nominal: &(crate::lti::Zpk, crate::study::Family),
    comp: Option<&crate::lti::Zpk>,
) -> R<Vec<Case>> {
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
        let (plant, family) = ctx.case(&format!("{path}.plant"), nominal, &c.plant)?;
        // Its loop must be one the bench can analyse (closed-loop poles found).
        if let Some(comp) = comp {
            crate::study::CaseLoop::new(&plant, comp).map_err(|e| {
                invalid(format!("{path}.plant"), format!("case \"{}\": {e}", c.name))
            })?;
        }
        cases.push(Case {
            name: c.name.clone(),
            plant,
            family,
        });
    }
    Ok(cases)
}
