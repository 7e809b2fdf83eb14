//! What a population member's drawn parameters are: a typed identity with the key the
//! machine formats use (`mode0.hz`, JSON and CSV) and the name the screens print
//! (`mode 0 Hz`).

use std::fmt;

use super::population::ModeParam;

/// Which parameter a member drew (or a variant table row it took).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamId {
    /// One parameter of a nominal mode.
    Mode {
        /// Mode index.
        mode: usize,
        /// Which parameter.
        param: ModeParam,
    },
    /// The overall gain's multiplier.
    Gain,
    /// The extra resonance's natural frequency, Hz.
    ResonanceHz,
    /// The extra resonance's damping ratio.
    ResonanceZeta,
    /// Extra delay, samples.
    Delay,
    /// A variant table's frequency row (1-based).
    HzRow,
    /// A variant table's damping row (1-based).
    ZetaRow,
    /// A variant table's modal-gain row (1-based).
    GainRow,
    /// A variant table's loop-gain change, percent.
    LoopGainPercent,
}

impl ParamId {
    /// The key of JSON, CSV and shard files: `mode0.hz`, `gain`, `resonance.zeta`,
    /// `delay`, `hz_row`, `loop_gain_percent`.
    pub fn key(self) -> String {
        match self {
            ParamId::Mode { mode, param } => format!("mode{mode}.{}", param.key()),
            ParamId::Gain => "gain".into(),
            ParamId::ResonanceHz => "resonance.hz".into(),
            ParamId::ResonanceZeta => "resonance.zeta".into(),
            ParamId::Delay => "delay".into(),
            ParamId::HzRow => "hz_row".into(),
            ParamId::ZetaRow => "zeta_row".into(),
            ParamId::GainRow => "gain_row".into(),
            ParamId::LoopGainPercent => "loop_gain_percent".into(),
        }
    }
}

/// The name a screen prints: `mode 0 Hz`, `mode 1 ζ`, `gain ×`, `loop gain %`.
impl fmt::Display for ParamId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamId::Mode { mode, param } => {
                let p = match param {
                    ModeParam::Hz => "Hz",
                    ModeParam::Zeta => "ζ",
                    ModeParam::Gain => "gain",
                };
                write!(f, "mode {mode} {p}")
            }
            ParamId::Gain => f.write_str("gain ×"),
            ParamId::ResonanceHz => f.write_str("resonance Hz"),
            ParamId::ResonanceZeta => f.write_str("resonance ζ"),
            ParamId::Delay => f.write_str("delay [samples]"),
            ParamId::HzRow => f.write_str("Hz row"),
            ParamId::ZetaRow => f.write_str("ζ row"),
            ParamId::GainRow => f.write_str("gain row"),
            ParamId::LoopGainPercent => f.write_str("loop gain %"),
        }
    }
}

/// A member's parameters with their keys, as the machine formats write them.
pub fn keyed(params: &[(ParamId, f64)]) -> Vec<(String, f64)> {
    params.iter().map(|&(p, v)| (p.key(), v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_files_and_names_the_screens() {
        let p = ParamId::Mode {
            mode: 0,
            param: ModeParam::Hz,
        };
        assert_eq!(p.key(), "mode0.hz");
        assert_eq!(p.to_string(), "mode 0 Hz");
        assert_eq!(ParamId::LoopGainPercent.key(), "loop_gain_percent");
        assert_eq!(
            keyed(&[(ParamId::Gain, 1.5)]),
            vec![("gain".to_string(), 1.5)]
        );
    }
}
