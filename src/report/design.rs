//! A robust design's report: the optimum per architecture, the best of each profile
//! family, the Pareto front of objective against peak `|u|`, and every point.

use serde::{Deserialize, Serialize};

use crate::{
    inverse::{Arch, PerArch},
    robust::{ArchDesign, DesignPoint, RobustDesign},
    study::{Objective, Study},
};

/// One preset's robust design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignReport {
    /// Preset id.
    pub preset: String,
    /// Bench name.
    pub name: String,
    /// Inversion method.
    pub method: String,
    /// `p95`, `mean` or `worst` of the members' settle times.
    pub objective: String,
    /// Peak `|u|` allowed of any member, if limited.
    pub actuator_limit: Option<f64>,
    /// Peak `|Δu|` (from one sample to the next) allowed of any member, if limited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slew_limit: Option<f64>,
    /// `population` or `cases`.
    pub members_of: String,
    /// Members judged.
    pub members: usize,
    /// Of which unstable (never settle).
    pub unstable: usize,
    /// Of which invalid draws (never settle).
    pub invalid: usize,
    /// What the sweep values mean (`td` or `tm`).
    pub sweep_of: String,
    /// Milliseconds per normalized unit.
    pub unit_ms: f64,
    /// Profiles searched.
    pub profiles: Vec<String>,
    /// Final-state methods searched beside them, PI's architecture (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_state: Option<FinalStateReport>,
    /// Profile and sweep value pairs left out (the profile cannot reach that value).
    pub unreachable: Vec<Unreachable>,
    /// PI then CLI.
    pub arch: PerArch<ArchDesignReport>,
    /// Sweep values the search added past the sweep's end, where an optimum sat with
    /// the objective still improving (empty: the sweep decided it).
    pub extended: Vec<f64>,
    /// Where the settle times are judged between the samples (absent: at the samples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub between: Option<DesignBetweenReport>,
}

/// A design judged between the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignBetweenReport {
    /// Grid points per sample: settle times are in steps of `1/per_sample` sample.
    pub per_sample: usize,
    /// Stable members judged on the grid (their continuous models).
    pub judged: usize,
    /// Stable members judged at the samples only.
    pub at_samples: usize,
    /// Why the first of those is.
    pub why_at_samples: Option<String>,
}

/// What a design's final-state methods searched.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FinalStateReport {
    /// `fsc`, `fsc-shaped`, `fsc-robust`.
    pub methods: Vec<String>,
    /// The model's shortest steps `N` (`null`: not judged).
    pub shortest_steps: Option<usize>,
    /// The steps judged, shortest first.
    pub steps: Vec<usize>,
    /// Steps added below the sweep's shortest: down to the model's shortest, or until
    /// the actuator limit bound.
    pub extended: Vec<usize>,
    /// Why the methods were not judged (`null`: they were).
    pub left_out: Option<String>,
}

/// A profile that cannot reach a sweep value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unreachable {
    /// Profile name.
    pub profile: String,
    /// Sweep value.
    pub value: f64,
}

/// One architecture's design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchDesignReport {
    /// `pi` or `cli`.
    pub arch: String,
    /// The best point within the actuator limit (`null`: nothing settles within it).
    pub optimum: Option<PointReport>,
    /// The best bang-bang point (the paper's profile), if searched.
    pub bang_bang: Option<PointReport>,
    /// The best point of each profile family, best first (the optimum's family first).
    pub families: Vec<PointReport>,
    /// Points no other beats in both objective and peak `|u|`, by objective.
    pub pareto: Vec<PointReport>,
    /// Every point.
    pub points: Vec<PointReport>,
}

/// One design point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointReport {
    /// Profile name (with its parameter and shaper), or the final-state method.
    pub profile: String,
    /// Profile family (the method, for a final-state input).
    pub family: String,
    /// Sweep value, normalized units (a final-state input's steps in those units).
    pub value: f64,
    /// A final-state input's steps `N` (absent for a profile).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<usize>,
    /// The objective in samples (`null`: not settled).
    pub objective_samples: Option<f64>,
    /// The objective in milliseconds.
    pub objective_ms: Option<f64>,
    /// The members' 95th-percentile settle time, samples (`null`: not settled): the
    /// objective, or a statistic that breaks ties in it.
    pub p95_samples: Option<f64>,
    /// The members' mean settle time, samples (`null`: one does not settle).
    pub mean_samples: Option<f64>,
    /// The worst member's settle time, samples (`null`: one does not settle).
    pub worst_samples: Option<f64>,
    /// Members that settle.
    pub settled: usize,
    /// Largest peak `|u|` of any stable member.
    pub peak_u: f64,
    /// Largest peak `|Δu|` of any stable member (present with a slew limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_du: Option<f64>,
    /// Within the actuator and slew limits (always without them).
    pub within_limit: bool,
    /// True at the sweep's shortest value: the grid ends there, and a shorter value might
    /// do better.
    pub at_sweep_limit: bool,
}

impl DesignReport {
    /// The report of `design`, run on `study` (preset `id`).
    pub fn new(id: &str, study: &Study, design: &RobustDesign) -> Self {
        let ms = 1000.0 / study.fs();
        // The end of the search: the sweep's, or the last value it was extended to.
        let shortest = study
            .sweep_values()
            .iter()
            .chain(&design.extended)
            .copied()
            .fold(f64::INFINITY, f64::min);
        let fsc = design.final_state.as_ref();
        // A final-state input's search ends at the shortest N judged; only the model's
        // shortest N is its true end.
        let at_limit = |p: &DesignPoint| match p.steps {
            None => p.value == shortest,
            Some(n) => fsc
                .is_some_and(|f| f.steps.first() == Some(&n) && f.shortest.is_some_and(|s| n > s)),
        };
        // The objective and its tie-breaks, by statistic.
        let stat = |p: &DesignPoint, o: Objective| {
            if o == design.objective {
                return p.objective;
            }
            design
                .objective
                .tie_breaks()
                .zip(p.tie_breaks)
                .find_map(|(t, v)| (t == o).then_some(v))
                .flatten()
        };
        let point = |p: &DesignPoint| PointReport {
            profile: p.candidate.name(),
            family: p.candidate.family(),
            value: p.value,
            steps: p.steps,
            objective_samples: p.objective,
            objective_ms: p.objective.map(|o| o * ms),
            p95_samples: stat(p, Objective::P95),
            mean_samples: stat(p, Objective::Mean),
            worst_samples: stat(p, Objective::Worst),
            settled: p.settled,
            peak_u: p.peak_u,
            peak_du: p.peak_du,
            within_limit: p.within_limit,
            at_sweep_limit: at_limit(p),
        };
        let arch = |a: Arch, d: &ArchDesign| ArchDesignReport {
            arch: a.key().to_string(),
            optimum: d.best().map(point),
            bang_bang: d.bang_bang().map(point),
            families: d.families.iter().map(|&i| point(&d.points[i])).collect(),
            pareto: d.pareto.iter().map(|&i| point(&d.points[i])).collect(),
            points: d.points.iter().map(point).collect(),
        };
        Self {
            preset: id.to_string(),
            name: study.name().to_string(),
            method: study.design().method_label(),
            objective: design.objective.name().to_string(),
            actuator_limit: design.actuator_limit,
            slew_limit: design.slew_limit,
            members_of: if design.over_population {
                "population"
            } else {
                "cases"
            }
            .to_string(),
            members: design.members,
            unstable: design.unstable,
            invalid: design.invalid,
            sweep_of: study.sweep_of().key().to_string(),
            unit_ms: study.unit_ms(),
            profiles: study
                .design_space()
                .profiles
                .iter()
                .map(crate::seek::Profile::name)
                .collect(),
            final_state: fsc.map(|f| FinalStateReport {
                methods: f.methods.iter().map(|m| m.key().to_string()).collect(),
                shortest_steps: f.shortest,
                steps: f.steps.clone(),
                extended: f.extended.clone(),
                left_out: f.left_out.clone(),
            }),
            unreachable: design
                .unreachable
                .iter()
                .map(|(p, v)| Unreachable {
                    profile: p.name(),
                    value: *v,
                })
                .collect(),
            arch: PerArch::from_fn(|a| arch(a, &design.arch[a])),
            extended: design.extended.clone(),
            between: design.between.as_ref().map(|b| DesignBetweenReport {
                per_sample: b.per_sample,
                judged: b.judged,
                at_samples: b.at_samples,
                why_at_samples: b.why_at_samples.clone(),
            }),
        }
    }
}
