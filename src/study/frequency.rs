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

impl FrequencyResponses {
    /// The sensitivity `S = 1 / (1 + C P)` (`r → e`) at each frequency.
    pub fn sensitivity(&self) -> Vec<Complex64> {
        self.loop_gain.iter().map(|&l| (1.0 + l).inv()).collect()
    }

    /// The complementary sensitivity `T = C P / (1 + C P)` (`r → y`) at each frequency.
    pub fn complementary_sensitivity(&self) -> Vec<Complex64> {
        self.loop_gain.iter().map(|&l| l / (1.0 + l)).collect()
    }
}

impl Study {
    /// A log frequency grid of `n` points from `fs·10⁻⁴` to just below Nyquist.
    pub fn frequency_grid(&self, n: usize) -> Vec<f64> {
        let fs = self.fs();
        log_grid(fs * 1e-4, fs * 0.5 * (1.0 - 1e-6), n)
    }

    /// Loop gain and tracking responses of case `case` at `hz`. A bench without a loop
    /// has `L = 0` (no feedback: `S = 1`, `T = 0`) and tracks by `y = P·u_ff`.
    pub fn frequency_responses(&self, case: usize, hz: &[f64]) -> FrequencyResponses {
        let p = &self.cases()[case].plant;
        let (design, fs) = (self.design(), self.fs());
        let loop_gain = hz
            .iter()
            .map(|&f| {
                let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs);
                design
                    .compensator()
                    .map_or(Complex64::new(0.0, 0.0), |c| p.eval_z(z) * c.eval_z(z))
            })
            .collect();
        FrequencyResponses {
            hz: hz.to_vec(),
            loop_gain,
            tracking: PerArch::from_fn(|arch| design.tracking_response(arch, p, hz, fs)),
        }
    }

    /// Every gain and phase crossover of case `case`'s loop gain, its delay and
    /// modulus margins (none for a bench without a loop: `L = 0` crosses nothing).
    pub fn margins(&self, case: usize) -> Margins {
        let p = &self.cases()[case].plant;
        match self.design().compensator() {
            Some(c) => margins(&p.series(c), self.fs()),
            None => Margins::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{lti::Zpk, preset};

    /// `S` and `T` off the loop gain against the closed loop built independently, in
    /// factored form: `T = k q^d Π(1 − zᵢ q) / Π(1 − pⱼ q)` over the closed-loop poles the state-space
    /// eigenvalues give, polished and certified on the factored characteristic polynomial (the expanded polynomials lose digits near `z = 1`), `S + T = 1`,
    /// and `max |S|` against the margins' modulus margin, on every case of every
    /// built-in preset.
    #[test]
    fn sensitivities_agree_with_the_closed_loop_poles_and_the_modulus_margin() {
        let mut checked = 0;
        for source in preset::builtin() {
            let Ok(study) = source.load() else {
                continue;
            };
            for (i, case) in study.cases().iter().enumerate() {
                let hz = study.frequency_grid(400);
                let fr = study.frequency_responses(i, &hz);
                let c = study.design().compensator().expect("a loop");
                let g = case.plant.series(c);
                // The eigenvalues, polished on the factored characteristic polynomial
                // (certified simple roots; the rest of the realization's at the origin).
                let eig = crate::lti::ss::feedback_poles(&case.plant, c).expect("poles");
                let poles =
                    crate::lti::refine::feedback_poles_near(&case.plant, c, eig.len(), &eig)
                        .expect("certified closed-loop poles");
                // In q = 1/z: T = k q^d N(q) / (D(q) + k q^d N(q)), its denominator's
                // constant term 1, so its reciprocal roots (the nonzero closed-loop poles)
                // fix it whole.
                let t_poles = Zpk::new(g.zeros.clone(), poles, g.gain, g.delay);
                let (s, t) = (fr.sensitivity(), fr.complementary_sensitivity());
                for (j, &f) in hz.iter().enumerate() {
                    let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / study.fs());
                    let want = t_poles.eval_z(z);
                    assert!(
                        (t[j] - want).norm() <= 1e-8 * (1.0 + want.norm()),
                        "{}: T at {f} Hz: {} vs {want}",
                        case.name,
                        t[j]
                    );
                    assert!((s[j] + t[j] - 1.0).norm() <= 1e-9 * (1.0 + t[j].norm()));
                }
                if let Some(m) = study.margins(i).modulus {
                    // The grid's peak can only fall short of the refined minimum of |1 + L|.
                    let peak = s.iter().map(|z| z.norm()).fold(0.0, f64::max);
                    assert!(peak <= 1.0 / m.value * (1.0 + 1e-9), "{}", case.name);
                    let at = study.frequency_responses(i, &[m.hz]).sensitivity()[0].norm();
                    assert!((at * m.value - 1.0).abs() < 1e-9, "{}", case.name);
                }
                checked += 1;
            }
        }
        assert!(checked >= 8, "{checked} cases");
    }
}
