//! The move's profile from its RON form: shape, jerk fraction, shaper.

use super::{R, invalid};
use crate::{
    preset::schema::{ShapeSpec, ShaperSpec, TrajectorySpec},
    seek::{InputShaper, Profile, Shape, ShaperKind},
};

/// The profile of `trajectory` at sample rate `fs`; errors name the field under `path`.
pub(super) fn profile(spec: &TrajectorySpec, fs: f64, path: &str) -> R<Profile> {
    Ok(match *spec {
        TrajectorySpec::BangBang { .. } => Profile::BANG_BANG,
        TrajectorySpec::SCurve { jerk_fraction, .. } => {
            Profile::new(s_curve(jerk_fraction, &format!("{path}.jerk_fraction"))?)
        }
        TrajectorySpec::MinimumJerk { .. } => Profile::new(Shape::MinimumJerk),
        TrajectorySpec::Cycloid { .. } => Profile::new(Shape::Cycloid),
        TrajectorySpec::Shaped {
            profile,
            shaper,
            hz,
            zeta,
            ..
        } => Profile::shaped(
            shape(profile, &format!("{path}.profile"))?,
            input_shaper(shaper, hz, zeta, fs, path)?,
        ),
    })
}

/// A shape from its RON form.
pub(super) fn shape(spec: ShapeSpec, path: &str) -> R<Shape> {
    Ok(match spec {
        ShapeSpec::BangBang => Shape::BangBang,
        ShapeSpec::SCurve { jerk_fraction } => {
            s_curve(jerk_fraction, &format!("{path}.jerk_fraction"))?
        }
        ShapeSpec::MinimumJerk => Shape::MinimumJerk,
        ShapeSpec::Cycloid => Shape::Cycloid,
    })
}

/// An S-curve of jerk fraction `a`, in `(0, 1]`.
pub(super) fn s_curve(a: f64, path: &str) -> R<Shape> {
    if a.is_finite() && a > 0.0 && a <= 1.0 {
        Ok(Shape::SCurve { jerk_fraction: a })
    } else {
        Err(invalid(
            path,
            format!(
                "is {}; the fraction of each half of the move spent ramping the acceleration \
                 must be above 0 and at most 1",
                crate::error::Short(a)
            ),
        ))
    }
}

/// A shaper tuned to `hz`, `zeta`; errors name `path.hz` or `path.zeta`.
pub(super) fn input_shaper(
    kind: ShaperSpec,
    hz: f64,
    zeta: f64,
    fs: f64,
    path: &str,
) -> R<InputShaper> {
    let kind = match kind {
        ShaperSpec::ZV => ShaperKind::Zv,
        ShaperSpec::ZVD => ShaperKind::Zvd,
        ShaperSpec::EI => ShaperKind::Ei,
    };
    InputShaper::new(kind, hz, zeta, fs).map_err(|e| {
        let field = if hz.is_finite() && hz > 0.0 {
            "zeta"
        } else {
            "hz"
        };
        invalid(format!("{path}.{field}"), e.to_string())
    })
}
