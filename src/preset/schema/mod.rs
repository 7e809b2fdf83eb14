//! The RON schema of a bench file, as users write it. Every struct denies unknown fields;
//! `presets/TEMPLATE.ron` documents every field.

use serde::{Deserialize, Serialize};

mod design;
mod population;
pub use design::{DesignSpec, FinalStateSpec, ObjectiveSpec, ProfileGrid};
pub use population::{Distribution, Perturbation, PopulationSpec};

/// A complex number `(re, im)`; with `im ≠ 0` it stands for the conjugate pair.
pub type ZPlane = (f64, f64);

/// One bench file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Bench {
    /// Display name.
    pub name: String,
    /// What the bench shows (free text).
    #[serde(default)]
    pub description: String,
    /// Sample rate in Hz.
    pub sample_rate_hz: f64,
    /// Samples per normalized time unit (give this or `time_unit_ms`).
    #[serde(default)]
    pub time_unit_samples: Option<f64>,
    /// Milliseconds per normalized time unit (give this or `time_unit_samples`).
    #[serde(default)]
    pub time_unit_ms: Option<f64>,
    /// The nominal plant `Po` the inverses are designed on.
    pub nominal: Plant,
    /// The fixed compensator `C`. A bench that runs its seeks feedforward alone
    /// (`feedback: false`) may leave it out: it then has no loop.
    #[serde(default)]
    pub compensator: Option<Compensator>,
    /// The move.
    pub trajectory: TrajectorySpec,
    /// More move distances: when given, the bench is run once per distance (each listed
    /// as a bench of its own, `id@D`), the trajectory's own distance replaced; with an
    /// `Absolute` band the same band in output units for every move.
    #[serde(default)]
    pub moves: Vec<f64>,
    /// Settle band: a fraction of the move (`0.05` or `Relative(0.05)` = ±5 %), or a
    /// half-width in output units (`Absolute(0.1)`: ±0.1 track whatever the move).
    pub settle_band: BandSpec,
    /// The sweep, long to short, normalized units.
    pub sweep: SweepSpec,
    /// Inversion options.
    #[serde(default)]
    pub inversion: InversionSpec,
    /// The true plants.
    pub cases: Vec<CaseSpec>,
    /// An optional uncertain plant population.
    #[serde(default)]
    pub population: Option<PopulationSpec>,
    /// The largest peak |u| a design may ask of the actuator (the robust design's
    /// constraint), in the plant input's units.
    #[serde(default)]
    pub actuator_limit: Option<f64>,
    /// The largest `|Δu|` from one sample to the next a design may ask of the actuator
    /// (its slew, the robust design's second constraint), in the plant input's units.
    #[serde(default)]
    pub slew_limit: Option<f64>,
    /// The robust design's objective and search space.
    #[serde(default)]
    pub design: Option<DesignSpec>,
    /// What seeks that learn estimate, for a bench without a population (or instead of
    /// its draws).
    #[serde(default)]
    pub adapt: Option<AdaptSpec>,
    /// Grid points per sample on which settle time, overshoot and peak are judged for
    /// cases with a continuous model (1, the default: at the samples only).
    #[serde(default)]
    pub intersample: Option<usize>,
    /// `false`: the bench's seeks run feedforward alone (`u = u_ff`, the compensator
    /// left out), as the NSS benchmark's example runs them: its batch job and the bench's
    /// final-state screen run without the loop, and the jobs that study the loop refuse.
    /// A plant given in discrete time is steered through its z-model and judged at the
    /// samples. Default `true`.
    #[serde(default = "feedback_default")]
    pub feedback: bool,
}

fn feedback_default() -> bool {
    true
}

/// The settle band as a bench file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum BandSpec {
    /// A bare number: a fraction of the move.
    Fraction(f64),
    /// `Relative(β)` or `Absolute(width)`.
    Given(Band),
}

/// A settle band with its units.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub enum Band {
    /// A fraction of the move, `|y − D| ≤ β|D|`.
    Relative(f64),
    /// A half-width in output units, `|y − D| ≤ width`.
    Absolute(f64),
}

/// Polynomial coefficients in ascending powers of z⁻¹: `num(z⁻¹)/den(z⁻¹)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Coefficients {
    /// Numerator, ascending powers of z⁻¹ (leading zeros are delays).
    pub num: Vec<f64>,
    /// Denominator, ascending powers of z⁻¹ (`den[0] ≠ 0`).
    pub den: Vec<f64>,
}

/// z-plane zeros and poles, poles also as modes in Hz and ζ mapped by `z = e^{sT}`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ZerosPolesSpec {
    /// Pure delay in samples.
    #[serde(default)]
    pub delay: usize,
    /// z-plane zeros.
    #[serde(default)]
    pub zeros: Vec<ZPlane>,
    /// z-plane poles.
    #[serde(default)]
    pub poles: Vec<ZPlane>,
    /// Pole pairs given as continuous modes, mapped by `z = e^{sT}`.
    #[serde(default)]
    pub modes: Vec<ModeSpec>,
    /// Scale the model to this DC gain (give this or `gain`).
    #[serde(default)]
    pub dc_gain: Option<f64>,
    /// Or give `k = B(0)/A(0)` directly.
    #[serde(default)]
    pub gain: Option<f64>,
}

/// A continuous sum of modes with signed modal gains, discretized by ZOH.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModalSpec {
    /// Overall gain (multiplies every mode).
    #[serde(default = "one")]
    pub gain: f64,
    /// The modes, summed.
    pub modes: Vec<ModeSpec>,
    /// Continuous factors in series with the sum (e.g. an actuator `Lag`), each with
    /// its own gain (default 1 = unit DC gain).
    #[serde(default)]
    pub times: Vec<ModeSpec>,
    /// Computation delay in samples, on top of the ZOH's one.
    #[serde(default)]
    pub delay: usize,
    /// Input delay in seconds, any value ≥ 0 (e.g. 10e-6 at Ts = 37.879 µs: 0.264 of a
    /// sample), discretized exactly with the ZOH.
    #[serde(default)]
    pub input_delay_s: f64,
    /// Scale the model to this DC gain (not with a rigid-body mode).
    #[serde(default)]
    pub dc_gain: Option<f64>,
}

/// A continuous transfer function `num(s)/den(s)`, coefficients in descending powers of s
/// as MATLAB's `tf` and python-control's `TransferFunction` take them.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuousSpec {
    /// Numerator, descending powers of s.
    pub num: Vec<f64>,
    /// Denominator, descending powers of s (degree ≥ the numerator's).
    pub den: Vec<f64>,
    /// Computation delay in samples, on top of the ZOH's one.
    #[serde(default)]
    pub delay: usize,
    /// Input delay in seconds, any value ≥ 0.
    #[serde(default)]
    pub input_delay_s: f64,
}

/// A continuous transfer function `k Π(s − zᵢ)/Π(s − pⱼ)`; an entry `(re, im)` with
/// `im ≠ 0` stands for the conjugate pair.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuousZpkSpec {
    /// s-plane zeros.
    #[serde(default)]
    pub zeros: Vec<ZPlane>,
    /// s-plane poles.
    pub poles: Vec<ZPlane>,
    /// `k`.
    pub gain: f64,
    /// Computation delay in samples, on top of the ZOH's one.
    #[serde(default)]
    pub delay: usize,
    /// Input delay in seconds, any value ≥ 0.
    #[serde(default)]
    pub input_delay_s: f64,
}

/// A plant model.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub enum Plant {
    /// Coefficients in ascending powers of z⁻¹.
    Discrete(Coefficients),
    /// z-plane zeros and poles (and modes mapped to poles).
    #[serde(alias = "ZerosModes")]
    ZerosPoles(ZerosPolesSpec),
    /// A continuous modal sum, ZOH-discretized.
    Modal(ModalSpec),
    /// A continuous transfer function by coefficients, ZOH-discretized.
    Continuous(ContinuousSpec),
    /// A continuous transfer function by zeros, poles and gain, ZOH-discretized.
    ContinuousZpk(ContinuousZpkSpec),
}

fn one() -> f64 {
    1.0
}

/// A mode of a modal model, or a pole pair of a z-plane model.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ModeSpec {
    /// Rigid body `K/s²` (z-plane: a double pole at z = 1).
    Rigid {
        /// `K` (modal plants only).
        #[serde(default = "one")]
        gain: f64,
    },
    /// First-order lag `K ω/(s + ω)` (z-plane: the real pole `e^{−ωT}`).
    Lag {
        /// Corner frequency, Hz.
        hz: f64,
        /// DC gain `K` (modal plants only).
        #[serde(default = "one")]
        gain: f64,
    },
    /// Residue form `g/(s² + 2ζωₙ s + ωₙ²)`, as the NSS HDD benchmark and MATLAB's
    /// `make_plant` write modes (`hz: 0, zeta: 0` is the rigid body `g/s²`); modal plants
    /// only.
    Residue {
        /// Natural frequency, Hz (0 for the rigid body).
        hz: f64,
        /// Damping ratio ζ ≥ 0.
        zeta: f64,
        /// The residue `g` (signed).
        gain: f64,
    },
    /// `K ωₙ²/(s² + 2ζωₙ s + ωₙ²)` (z-plane: the pole pair `e^{sT}`).
    Mode {
        /// Natural frequency, Hz (below Nyquist).
        hz: f64,
        /// Damping ratio ζ ≥ 0.
        zeta: f64,
        /// DC gain `K` (modal plants only; signed).
        #[serde(default = "one")]
        gain: f64,
    },
}

/// The compensator `C`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Compensator {
    /// Coefficients in ascending powers of z⁻¹.
    Discrete(Coefficients),
    /// z-plane zeros and poles with `k = C(q = 0)`.
    ZerosPoles {
        /// z-plane zeros.
        #[serde(default)]
        zeros: Vec<ZPlane>,
        /// z-plane poles.
        #[serde(default)]
        poles: Vec<ZPlane>,
        /// `k`, the direct feedthrough.
        gain: f64,
    },
    /// Stages in series (a PID and its notch filters), each any compensator form.
    Series(Vec<Compensator>),
    /// A notch `(s² + 2ζ_z ω s + ω²)/(s² + 2ζ_p ω s + ω²)` at `hz`, `depth_db` deep at its
    /// centre (`ζ_z = ζ_p · 10^{depth/20}`), `width` its pole damping `ζ_p` (wider with
    /// more); zeros and poles mapped by `z = e^{sT}` (the notch stays at `hz` however near
    /// Nyquist), unit DC gain.
    Notch {
        /// Centre frequency, Hz (below Nyquist).
        hz: f64,
        /// Depth at the centre, dB (negative).
        depth_db: f64,
        /// Pole damping ratio `ζ_p` (e.g. 0.2).
        width: f64,
    },
    /// A second-order low-pass `ω²/(s² + 2ζωs + ω²)`: poles mapped by `z = e^{sT}`, no
    /// zeros (the closed-loop inverse needs the compensator's zeros inside the unit
    /// circle), unit DC gain.
    LowPass {
        /// Corner, Hz (below Nyquist).
        hz: f64,
        /// Damping ratio.
        zeta: f64,
    },
    /// Corner frequencies: `K Π(1 − e^{−2πf_zT} q) / ((1 − q)? Π(1 − e^{−2πf_pT} q))`.
    Corners {
        /// `K`.
        gain: f64,
        /// Include the integrator `1/(1 − q)`.
        #[serde(default)]
        integrator: bool,
        /// Real zeros, Hz (the integrator's zero among them).
        #[serde(default)]
        zeros_hz: Vec<f64>,
        /// Real poles, Hz.
        #[serde(default)]
        poles_hz: Vec<f64>,
    },
}

/// The move.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum TrajectorySpec {
    /// The paper's bang-bang acceleration profile.
    BangBang {
        /// Move distance `D`.
        distance: f64,
    },
    /// Jerk-limited: each half's acceleration a trapezoid.
    SCurve {
        /// Move distance `D`.
        distance: f64,
        /// Fraction of each half spent ramping the acceleration, in `(0, 1]`.
        jerk_fraction: f64,
    },
    /// The minimum-jerk polynomial.
    MinimumJerk {
        /// Move distance `D`.
        distance: f64,
    },
    /// The cycloid (sinusoidal acceleration).
    Cycloid {
        /// Move distance `D`.
        distance: f64,
    },
    /// A profile convolved with an input shaper tuned to a mode.
    Shaped {
        /// Move distance `D`.
        distance: f64,
        /// The profile shaped.
        profile: ShapeSpec,
        /// The shaper.
        shaper: ShaperSpec,
        /// The mode's frequency, Hz.
        hz: f64,
        /// The mode's damping ratio.
        zeta: f64,
    },
}

impl TrajectorySpec {
    /// The move distance.
    pub fn distance(&self) -> f64 {
        match *self {
            TrajectorySpec::BangBang { distance }
            | TrajectorySpec::SCurve { distance, .. }
            | TrajectorySpec::MinimumJerk { distance }
            | TrajectorySpec::Cycloid { distance }
            | TrajectorySpec::Shaped { distance, .. } => distance,
        }
    }

    /// The move distance, to change.
    pub fn distance_mut(&mut self) -> &mut f64 {
        match self {
            TrajectorySpec::BangBang { distance }
            | TrajectorySpec::SCurve { distance, .. }
            | TrajectorySpec::MinimumJerk { distance }
            | TrajectorySpec::Cycloid { distance }
            | TrajectorySpec::Shaped { distance, .. } => distance,
        }
    }
}

/// The parameters an adaptation estimates.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptSpec {
    /// Written as a population's draws (`ModeHz(mode: 0, hz: Uniform(lo: 40.0, hi: 140.0))`,
    /// `Gain(Uniform(…))`): the distribution's bounds bound the estimate.
    pub params: Vec<Perturbation>,
}

/// A profile's shape, without its distance.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ShapeSpec {
    /// Bang-bang.
    BangBang,
    /// Jerk-limited.
    SCurve {
        /// Fraction of each half spent ramping the acceleration, in `(0, 1]`.
        jerk_fraction: f64,
    },
    /// Minimum-jerk.
    MinimumJerk,
    /// Cycloid.
    Cycloid,
}

/// An input shaper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum ShaperSpec {
    /// Zero vibration (two impulses).
    ZV,
    /// Zero vibration and derivative (three impulses).
    ZVD,
    /// Extra-insensitive, 5 % at the mode (three impulses).
    EI,
}

/// What the sweep values mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum SweepKind {
    /// Desired settle time `td` (default).
    #[default]
    DesiredSettle,
    /// Trajectory duration `Tm`.
    Duration,
}

/// `from`, `from − step`, … down to `to`, normalized units.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The longest value.
    pub from: f64,
    /// The shortest value.
    pub to: f64,
    /// Step (positive).
    pub step: f64,
    /// What the values mean.
    #[serde(default)]
    pub of: SweepKind,
}

/// The stable inversion method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum MethodSpec {
    /// Zero phase error tracking controller.
    #[default]
    Zpetc,
    /// The uninvertible zeros ignored (DC gain kept).
    NpzIgnore,
    /// Zero magnitude error tracking (uninvertible zeros reflected).
    Zmetc,
    /// Truncated noncausal series of `1/Bu`.
    TruncatedSeries {
        /// Number of terms (default: the shortest that meets the stated accuracy).
        #[serde(default)]
        terms: Option<usize>,
    },
    /// Preview-based stable inversion.
    Preview {
        /// Preview length in samples (default: the shortest that meets the accuracy).
        #[serde(default)]
        samples: Option<usize>,
    },
}

/// Inversion options.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InversionSpec {
    /// Plant zeros with `|z| ≥` this are not inverted (default `1 − 1e-9`).
    #[serde(default = "default_radius")]
    pub uninvertible_radius: f64,
    /// The method.
    #[serde(default)]
    pub method: MethodSpec,
}

fn default_radius() -> f64 {
    crate::inverse::DEFAULT_UNINVERTIBLE_RADIUS
}

impl Default for InversionSpec {
    fn default() -> Self {
        Self {
            uninvertible_radius: default_radius(),
            method: MethodSpec::Zpetc,
        }
    }
}

/// One true plant.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Unique name.
    pub name: String,
    /// The plant.
    pub plant: CasePlant,
}

/// A true plant, often written relative to the nominal.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum CasePlant {
    /// `P = Po`.
    Nominal,
    /// The nominal with one mode's frequency, ζ or modal gain changed; the numerator and
    /// the nominal's gain normalization are kept.
    NominalWithMode {
        /// Index into the nominal's `modes` (0 = first).
        mode: usize,
        /// New natural frequency, Hz.
        #[serde(default)]
        hz: Option<f64>,
        /// New damping ratio.
        #[serde(default)]
        zeta: Option<f64>,
        /// New modal (DC) gain (modal plants only).
        #[serde(default)]
        gain: Option<f64>,
    },
    /// The nominal times an extra factor.
    NominalTimes(Factor),
    /// A full plant, coefficients.
    Discrete(Coefficients),
    /// A full plant, z-plane.
    #[serde(alias = "ZerosModes")]
    ZerosPoles(ZerosPolesSpec),
    /// A full plant, modal.
    Modal(ModalSpec),
    /// A full plant, continuous coefficients.
    Continuous(ContinuousSpec),
    /// A full plant, continuous zeros, poles and gain.
    ContinuousZpk(ContinuousZpkSpec),
}

/// An extra factor multiplied into the nominal.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Factor {
    /// ZOH of `ω²/(s² + 2ζωs + ω²)`, unit DC gain (adds one sample of delay).
    Resonance {
        /// Hz.
        hz: f64,
        /// ζ.
        zeta: f64,
    },
    /// A gain.
    Gain(f64),
    /// Extra delay samples.
    Delay(usize),
    /// A discrete factor.
    Discrete(Coefficients),
}
