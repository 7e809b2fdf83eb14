//! The robust design's space from its RON form: objective, profiles, final-state methods,
//! actuator and slew limits.

use super::{R, invalid, positive, trajectory};
use crate::{
    inverse::final_state::FscMethod,
    limits::MAX_DESIGN_PROFILES,
    preset::schema::{Bench, FinalStateSpec, ObjectiveSpec, ProfileGrid},
    seek::{Profile, Shape},
    study::{DesignSpace, Objective, default_profiles},
};

/// The design space of a bench at sample rate `fs`.
pub(super) fn space(b: &Bench, fs: f64) -> R<DesignSpace> {
    let actuator_limit = b
        .actuator_limit
        .map(|l| positive("actuator_limit", l))
        .transpose()?;
    let slew_limit = b
        .slew_limit
        .map(|l| positive("slew_limit", l))
        .transpose()?;
    let Some(spec) = &b.design else {
        return Ok(DesignSpace {
            actuator_limit,
            slew_limit,
            ..DesignSpace::default()
        });
    };
    let objective = match spec.objective {
        ObjectiveSpec::P95 => Objective::P95,
        ObjectiveSpec::Mean => Objective::Mean,
        ObjectiveSpec::Worst => Objective::Worst,
    };
    let profiles = if spec.profiles.is_empty() {
        default_profiles()
    } else {
        let mut out = Vec::new();
        for (i, g) in spec.profiles.iter().enumerate() {
            grid(g, fs, &format!("design.profiles[{i}]"), &mut out)?;
        }
        out
    };
    if profiles.len() > MAX_DESIGN_PROFILES {
        return Err(invalid(
            "design.profiles",
            format!(
                "give {} profiles, above the limit of {MAX_DESIGN_PROFILES}",
                profiles.len()
            ),
        ));
    }
    let mut final_state = Vec::new();
    for (i, f) in spec.final_state.iter().enumerate() {
        let method = match f {
            FinalStateSpec::Fsc => FscMethod::Fsc,
            FinalStateSpec::FscShaped => FscMethod::Shaped,
            FinalStateSpec::FscRobust => FscMethod::Robust,
        };
        if final_state.contains(&method) {
            return Err(invalid(
                format!("design.final_state[{i}]"),
                format!("names {f:?} a second time; give each method once"),
            ));
        }
        final_state.push(method);
    }
    Ok(DesignSpace {
        objective,
        profiles,
        final_state,
        actuator_limit,
        slew_limit,
    })
}

/// The profiles of one grid entry, appended to `out`.
fn grid(g: &ProfileGrid, fs: f64, path: &str, out: &mut Vec<Profile>) -> R<()> {
    let nonempty = |field: &str, v: &[f64]| {
        if v.is_empty() {
            Err(invalid(
                format!("{path}.{field}"),
                "is empty; give at least one value",
            ))
        } else {
            Ok(())
        }
    };
    match g {
        ProfileGrid::BangBang => out.push(Profile::BANG_BANG),
        ProfileGrid::MinimumJerk => out.push(Profile::new(Shape::MinimumJerk)),
        ProfileGrid::Cycloid => out.push(Profile::new(Shape::Cycloid)),
        ProfileGrid::SCurve { jerk_fraction } => {
            nonempty("jerk_fraction", jerk_fraction)?;
            for (j, &a) in jerk_fraction.iter().enumerate() {
                out.push(Profile::new(trajectory::s_curve(
                    a,
                    &format!("{path}.jerk_fraction[{j}]"),
                )?));
            }
        }
        ProfileGrid::Shaped {
            profile,
            shaper,
            hz,
            zeta,
        } => {
            nonempty("hz", hz)?;
            let shape = trajectory::shape(*profile, &format!("{path}.profile"))?;
            for (j, &f) in hz.iter().enumerate() {
                let s =
                    trajectory::input_shaper(*shaper, f, *zeta, fs, path).map_err(|mut e| {
                        if e.path.as_deref() == Some(&format!("{path}.hz")) {
                            e.path = Some(format!("{path}.hz[{j}]"));
                        }
                        e
                    })?;
                out.push(Profile::shaped(shape, s));
            }
        }
    }
    Ok(())
}
