//! One serializable record per preset: the data behind every batch format (table, JSON,
//! CSV), the goldens, and the bench's sweep export.
//!
//! JSON schema `seekbench.batch/1` (docs/formats.md): "not settled" is `null`; settle
//! times are given in samples, milliseconds and normalized units; margins are arrays over
//! every crossing in ascending frequency; per-architecture lists run PI then CLI.

use serde::{Deserialize, Serialize};

use super::{Analysis, population::PopulationReport};
use crate::{
    inverse::{Arch, PerArch},
    lti::{Endpoint, Margins},
    seek::SettleTime,
    study::{ArchSweep, BetweenSamples, CaseBetween, Study},
};

/// The JSON schema identifier.
pub const SCHEMA: &str = "seekbench.batch/1";

/// A whole batch run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// One entry per preset (and method, with `--method all`), in the order run.
    pub presets: Vec<PresetReport>,
    /// Methods that are undefined for a preset (with `--method all`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub undefined: Vec<UndefinedMethod>,
}

impl Report {
    /// A report of these presets.
    pub fn new(presets: Vec<PresetReport>) -> Self {
        Self {
            schema: SCHEMA.to_string(),
            presets,
            undefined: Vec::new(),
        }
    }

    /// The same report with every text that came from a file made safe for a terminal
    /// ([`super::printable`]): what the table prints. JSON and CSV keep the text as it is.
    #[must_use]
    pub fn printable(&self) -> Report {
        let safe = |s: &String| super::printable(s).into_owned();
        let mut r = self.clone();
        for p in &mut r.presets {
            p.id = safe(&p.id);
            p.name = safe(&p.name);
            p.warnings = p.warnings.iter().map(safe).collect();
            for c in &mut p.cases {
                c.name = safe(&c.name);
            }
        }
        for u in &mut r.undefined {
            u.preset = safe(&u.preset);
            u.why = safe(&u.why);
        }
        r
    }
}

/// A method that cannot invert a preset's nominal plant, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UndefinedMethod {
    /// Preset id.
    pub preset: String,
    /// Method name.
    pub method: String,
    /// Why.
    pub why: String,
}

/// One preset's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PresetReport {
    /// Preset id (file stem).
    pub id: String,
    /// Bench name.
    pub name: String,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per normalized unit.
    pub time_unit_samples: f64,
    /// Milliseconds per normalized unit.
    pub time_unit_ms: f64,
    /// Settle band, fraction of the move.
    pub settle_band: f64,
    /// The band's half-width in output units, when the bench gave it so.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub settle_band_absolute: Option<f64>,
    /// Trajectory profile name.
    pub trajectory: String,
    /// Move distance.
    pub distance: f64,
    /// `"td"` (desired settle time) or `"tm"` (duration).
    pub sweep_of: String,
    /// Sweep values, normalized units.
    pub sweep: Vec<f64>,
    /// The inverse design.
    pub model: ModelReport,
    /// Per true plant, the nominal case first when the preset lists it first.
    pub cases: Vec<CaseReport>,
    /// The population's results, for presets that declare one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationReport>,
    /// Grid points per sample of the between-sample judge, when above 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intersample: Option<usize>,
    /// What the user should be told about the bench (multiple roots its coefficients
    /// define), each naming its field.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// The nominal design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelReport {
    /// Inversion method.
    pub method: String,
    /// `n = deg Bu`.
    pub n: usize,
    /// Plant delay `d`.
    pub d: usize,
    /// Preview (wait) in samples.
    pub preview: usize,
    /// Uninvertible zeros `[re, im]` (conjugates listed once, `im ≥ 0`).
    pub uninvertible_zeros: Vec<[f64; 2]>,
    /// Radius ρ of the partition.
    pub uninvertible_radius: f64,
    /// For the series methods: the peak `|G·G† e^{jω·preview} − 1|`, measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_error: Option<f64>,
    /// For the series methods: the guaranteed bound on `tracking_error`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_bound: Option<f64>,
}

/// One case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseReport {
    /// Case name.
    pub name: String,
    /// False when the true closed loop is unstable (nothing settles).
    pub stable: bool,
    /// Samples simulated.
    pub horizon_samples: usize,
    /// True where the horizon cap bound.
    pub horizon_capped: bool,
    /// Loop margins.
    #[serde(rename = "loop")]
    pub loop_margins: LoopReport,
    /// Why the case is judged at the samples only although the bench asks for more
    /// points (its plant has no continuous model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_samples_only: Option<String>,
    /// PI then CLI.
    pub arch: PerArch<ArchReport>,
}

/// Margins over every crossing, ascending in frequency (what MATLAB's `allmargin` gives).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopReport {
    /// Phase margin at each gain crossover, degrees.
    pub phase_margin_deg: Vec<f64>,
    /// Each gain crossover, Hz.
    pub gain_crossover_hz: Vec<f64>,
    /// The delay margin of each gain crossover, samples: the extra delay that turns its
    /// phase margin to zero, `(PM mod 360°)/ωT`.
    #[serde(default)]
    pub delay_margin_samples: Vec<f64>,
    /// The same in seconds.
    #[serde(default)]
    pub delay_margin_s: Vec<f64>,
    /// Gain margin at each phase crossover, dB.
    pub gain_margin_db: Vec<f64>,
    /// Each phase crossover, Hz.
    pub phase_crossover_hz: Vec<f64>,
    /// `"dc"` or `"nyquist"` for a phase crossover at an end of the axis (`L` real
    /// there), `null` inside.
    #[serde(default)]
    pub phase_crossover_endpoint: Vec<Option<String>>,
    /// The modulus margin `min |1 + L|` (`null`: none found).
    #[serde(default)]
    pub modulus_margin: Option<f64>,
    /// Where, Hz.
    #[serde(default)]
    pub modulus_margin_hz: Option<f64>,
}

/// One architecture's sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchReport {
    /// `"pi"` or `"cli"`.
    pub arch: String,
    /// Settle time per sweep value, samples (`null`: not settled).
    pub ta_samples: Vec<Option<usize>>,
    /// Settle time per sweep value, normalized units (`null`: not settled).
    pub ta: Vec<Option<f64>>,
    /// Settle time per sweep value, ms (`null`: not settled).
    pub ta_ms: Vec<Option<f64>>,
    /// Where the horizon cap cut a seek short and the tail bound could not confirm its
    /// settle: the index from which it stays in the band as far as simulated, samples
    /// (its `ta_samples` is `null`). Absent when every settle is confirmed.
    #[serde(default, skip_serializing_if = "all_none")]
    pub unconfirmed_samples: Vec<Option<usize>>,
    /// Per sweep value: the settle time is decided at the band edge (a sample within
    /// 1e-9 of `β`; a knife edge, not a margin). Absent when none is.
    #[serde(default, skip_serializing_if = "none_true")]
    pub band_edge: Vec<bool>,
    /// Per sweep value, the settle time judged between the samples, samples (`None`:
    /// not settled); empty when judged at the samples only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ta_between_samples: Vec<Option<f64>>,
    /// Per sweep value, true when the samples call the seek settled sooner than the
    /// continuous output is; empty when judged at the samples only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub between_differs: Vec<bool>,
    /// The minimum, `null` when nothing settled.
    pub minimum: Option<MinimumReport>,
    /// Per sweep value, the seek's step metrics as `stepinfo` gives them (`null`: its
    /// response is not finite); absent where the case's loop was not simulated.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub step_info: Vec<Option<crate::seek::StepInfo>>,
}

/// The minimum achievable settle time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MinimumReport {
    /// Samples.
    pub samples: usize,
    /// Normalized units.
    pub ta: f64,
    /// Milliseconds.
    pub ms: f64,
    /// Every sweep value reaching it, longest first.
    pub at: Vec<f64>,
    /// True when a sweep value reaching it is decided at the band edge.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub at_band_edge: bool,
    /// True when the shortest sweep value reaches it: a shorter one might do better.
    #[serde(default)]
    pub at_sweep_limit: bool,
}

impl LoopReport {
    /// From margins, at sample rate `fs`.
    pub fn from_margins(m: &Margins, fs: f64) -> Self {
        let end = |e: Option<Endpoint>| {
            e.map(|e| {
                match e {
                    Endpoint::Dc => "dc",
                    Endpoint::Nyquist => "nyquist",
                }
                .to_string()
            })
        };
        Self {
            phase_margin_deg: m.gain_crossovers.iter().map(|c| c.margin).collect(),
            gain_crossover_hz: m.gain_crossovers.iter().map(|c| c.hz).collect(),
            delay_margin_samples: m.delay_margins.clone(),
            delay_margin_s: m.delay_margins.iter().map(|d| d / fs).collect(),
            gain_margin_db: m.phase_crossovers.iter().map(|c| c.margin).collect(),
            phase_crossover_hz: m.phase_crossovers.iter().map(|c| c.hz).collect(),
            phase_crossover_endpoint: m.phase_crossovers.iter().map(|c| end(c.endpoint)).collect(),
            modulus_margin: m.modulus.map(|x| x.value),
            modulus_margin_hz: m.modulus.map(|x| x.hz),
        }
    }
}

fn all_none(v: &[Option<usize>]) -> bool {
    v.iter().all(Option::is_none)
}

fn none_true(v: &[bool]) -> bool {
    !v.contains(&true)
}

impl ArchReport {
    fn new(arch: Arch, a: &ArchSweep, edge: &[bool], unit: f64, fs: f64) -> Self {
        Self {
            band_edge: edge.to_vec(),
            arch: arch.key().to_string(),
            ta_samples: a.ta.iter().map(|t| t.samples()).collect(),
            ta: a.ta.iter().map(|t| t.normalized(unit)).collect(),
            ta_ms: a.ta.iter().map(|t| t.ms(fs)).collect(),
            unconfirmed_samples: a.ta.iter().map(|t| t.unconfirmed()).collect(),
            ta_between_samples: Vec::new(),
            between_differs: Vec::new(),
            step_info: Vec::new(),
            minimum: a.minimum.as_ref().map(|m| MinimumReport {
                samples: m.samples,
                ta: m.samples as f64 / unit,
                ms: SettleTime::Settled(m.samples).ms(fs).unwrap_or(0.0),
                at: m.at.clone(),
                at_sweep_limit: m.at_sweep_limit,
                at_band_edge: a
                    .ta
                    .iter()
                    .zip(edge)
                    .any(|(t, &e)| e && t.samples() == Some(m.samples)),
            }),
        }
    }

    /// True when some settle time of this sweep is decided at the band edge.
    pub fn any_band_edge(&self) -> bool {
        self.band_edge.contains(&true)
    }
}

impl ModelReport {
    /// The design of `study`.
    pub fn of(study: &Study) -> Self {
        let design = study.design();
        let part = design.partition();
        Self {
            method: design.method_label(),
            n: design.n(),
            d: design.d(),
            preview: design.preview(),
            uninvertible_zeros: part
                .uninvertible
                .iter()
                .filter(|z| z.im >= 0.0)
                .map(|z| [z.re, z.im])
                .collect(),
            uninvertible_radius: part.radius,
            tracking_error: design
                .inverse()
                .error_bound()
                .map(|_| design.inverse().tracking_error()),
            error_bound: design.inverse().error_bound(),
        }
    }

    /// `; G·G† within 0.071 % of q^176 (bound 0.098 %)` for a series method, else empty.
    pub fn tracking_note(&self) -> String {
        match (self.tracking_error, self.error_bound) {
            (Some(e), Some(b)) => format!(
                "; G·G† within {} % of q^{} (bound {} %)",
                crate::report::percent(e),
                self.preview,
                crate::report::percent(b)
            ),
            _ => String::new(),
        }
    }
}

/// The step metrics of each minimum's seek only (at the longest sweep value reaching
/// it), the other sweep values `None`.
fn minima_steps(
    study: &Study,
    analysis: &Analysis,
) -> Vec<PerArch<Vec<Option<crate::seek::StepInfo>>>> {
    let values = &analysis.sweep.values;
    analysis
        .sweep
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let cl = study.case_loop(i).ok();
            c.arch.as_ref().map_with(|arch, a| {
                let mut row = vec![None; values.len()];
                let at = a.minimum.as_ref().and_then(|m| m.at.first().copied());
                if let (Some(cl), Some(v)) = (&cl, at)
                    && let Some(j) = values.iter().position(|&x| x == v)
                {
                    row[j] = study.seek_on(cl, arch, v).metrics.step;
                }
                row
            })
        })
        .collect()
}

impl PresetReport {
    /// The report of a study from its analysis, with the step metrics of every seek.
    pub fn new(id: &str, study: &Study, analysis: &Analysis) -> Self {
        Self::with_steps(id, study, analysis, true)
    }

    /// [`PresetReport::new`] with the step metrics of every seek (`every`), or only of
    /// each minimum's (the longest sweep value reaching it: what the table prints).
    pub fn with_steps(id: &str, study: &Study, analysis: &Analysis, every: bool) -> Self {
        let (unit, fs) = (study.time_unit(), study.fs());
        // Each seek simulated for its step metrics (the sweep itself convolves).
        let steps = if every {
            study.step_infos(&analysis.sweep).ok()
        } else {
            Some(minima_steps(study, analysis))
        };
        let cases = analysis
            .sweep
            .cases
            .iter()
            .zip(&analysis.margins)
            .zip(&analysis.band_edge)
            .enumerate()
            .map(|(i, ((c, m), edge))| {
                let between = analysis.between.as_ref().and_then(|b| b.cases.get(i));
                CaseReport {
                    name: c.case.clone(),
                    stable: !c.unstable,
                    horizon_samples: c.horizon.samples,
                    horizon_capped: c.horizon.capped,
                    loop_margins: LoopReport::from_margins(m, fs),
                    at_samples_only: match between {
                        Some(CaseBetween::AtSamplesOnly(why)) => Some(why.clone()),
                        _ => None,
                    },
                    arch: c.arch.as_ref().map_with(|arch, a| {
                        let mut r = ArchReport::new(arch, a, &edge[arch], unit, fs);
                        if let Some(s) = steps.as_ref().and_then(|s| s.get(i)) {
                            r.step_info.clone_from(&s[arch]);
                        }
                        if let Some(CaseBetween::Judged(t)) = between {
                            r.ta_between_samples.clone_from(&t[arch]);
                            r.between_differs =
                                a.ta.iter()
                                    .zip(&t[arch])
                                    .map(|(k, t)| BetweenSamples::differs(k.samples(), *t))
                                    .collect();
                        }
                        r
                    }),
                }
            })
            .collect();
        Self {
            id: id.to_string(),
            name: study.name().to_string(),
            sample_rate_hz: fs,
            time_unit_samples: unit,
            time_unit_ms: study.unit_ms(),
            settle_band: study.band(),
            settle_band_absolute: study.band_is_absolute().then(|| study.band_width()),
            trajectory: study.profile().name(),
            distance: study.distance(),
            sweep_of: analysis.sweep.of.key().to_string(),
            sweep: analysis.sweep.values.clone(),
            model: ModelReport::of(study),
            cases,
            population: None,
            intersample: analysis.between.as_ref().map(|b| b.per_sample),
            warnings: study.warnings(),
        }
    }

    /// The report of `arch` in case `case`.
    pub fn arch(&self, case: usize, arch: Arch) -> Option<&ArchReport> {
        self.cases.get(case).map(|c| &c.arch[arch])
    }
}
