//! Frequency-domain views of a study: loop gains (the paper's Fig. 5), `yd → y` for PI and
//! CLI with the preview's linear phase removed (Figs. 10, 13), and stability margins.

use num_complex::Complex64;

use super::Study;
use crate::{
    inverse::PerArch,
    lti::{Margins, log_grid, margins},
};

/// Frequency responses of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponses {
    /// Frequencies, Hz.
    pub hz: Vec<f64>,
    /// Loop gain `C·P`.
    pub loop_gain: Vec<Complex64>,
    /// `yd → y` per architecture, preview delay removed.
    pub tracking: PerArch<Vec<Complex64>>,
}

impl Study {
    /// A log frequency grid of `n` points from `fs·10⁻⁴` to just below Nyquist.
    pub fn frequency_grid(&self, n: usize) -> Vec<f64> {
        let fs = self.fs();
        log_grid(fs * 1e-4, fs * 0.5 * (1.0 - 1e-6), n)
    }

    /// Loop gain and tracking responses of case `case` at `hz`.
    pub fn frequency_responses(&self, case: usize, hz: &[f64]) -> FrequencyResponses {
        let p = &self.cases()[case].plant;
        let (design, fs) = (self.design(), self.fs());
        let c = &design.compensator();
        let loop_gain = hz
            .iter()
            .map(|&f| {
                let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs);
                p.eval_z(z) * c.eval_z(z)
            })
            .collect();
        FrequencyResponses {
            hz: hz.to_vec(),
            loop_gain,
            tracking: PerArch::from_fn(|arch| design.tracking_response(arch, p, hz, fs)),
        }
    }

    /// Every gain and phase crossover of case `case`'s loop gain, its delay and
    /// modulus margins.
    pub fn margins(&self, case: usize) -> Margins {
        let p = &self.cases()[case].plant;
        margins(&p.series(self.design().compensator()), self.fs())
    }
}
