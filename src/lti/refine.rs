//! Closed-loop poles found from nearby ones: a population member's from its nominal
//! loop's, without an eigenvalue iteration.
//!
//! The nonzero poles are the roots of the characteristic polynomial in `z`,
//!
//! ```text
//! χ(z) = z^(D−n_p) · Π(z − pⱼ) + k_P k_C · z^(D−n_z−d) · Π(z − zᵢ)
//! ```
//!
//! (`pⱼ`, `zᵢ` the plant's and the compensator's nonzero poles and zeros, `d` their
//! delays, `D` its degree), always evaluated from those factors, never from expanded
//! coefficients, so a cluster of poles near `z = 1` keeps its accuracy. Weierstrass
//! (Durand–Kerner) steps `zᵢ ← zᵢ − Wᵢ`, `Wᵢ = χ(zᵢ) / (lead · Π_{j≠i} (zᵢ − zⱼ))`,
//! start from the nominal's poles and converge quadratically to simple roots. The result
//! is certified: the disks `|z − zᵢ| ≤ D·(|Wᵢ| + rounding)` contain every root, and a
//! disk disjoint from all the others contains exactly one (Braess–Hadeler). Where they
//! are not all disjoint (clustered roots), the steps do not converge, or the starting
//! poles do not match, there is no answer here and the eigenvalue route is taken.

use num_complex::Complex64;

use super::{Zpk, eigen::pair_conjugates};

/// Most Weierstrass sweeps.
const MAX_SWEEPS: usize = 40;
/// Converged when every step is below this (relative to its root).
const CONVERGED: f64 = 4.0 * f64::EPSILON;

/// The poles of the loop of `plant` and `comp` whose realization has `order` states (as
/// [`super::ss::feedback_poles`] lists them: that realization's poles at the origin
/// included) from the nearby poles `guess`, certified simple; `None` when they cannot be.
pub fn feedback_poles_near(
    plant: &Zpk,
    comp: &Zpk,
    order: usize,
    guess: &[Complex64],
) -> Option<Vec<Complex64>> {
    let chi = Characteristic::of(plant, comp)?;
    let degree = chi.degree;
    if degree == 0 || degree > order {
        return None;
    }
    // The guess's `degree` largest poles (its others are its realization's at the origin).
    let mut z: Vec<Complex64> = guess.to_vec();
    z.sort_by(|a, b| b.norm_sqr().sqrt().total_cmp(&a.norm_sqr().sqrt()));
    z.truncate(degree);
    if z.len() < degree {
        return None;
    }
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        let mut largest = 0.0_f64;
        for i in 0..degree {
            let w = chi.correction(&z, i)?;
            z[i] -= w;
            largest =
                largest.max(w.norm_sqr().sqrt() / z[i].norm_sqr().sqrt().max(f64::MIN_POSITIVE));
        }
        if largest <= CONVERGED {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    // The inclusion disks, rounding of χ included.
    let radii: Option<Vec<f64>> = (0..degree)
        .map(|i| {
            let (value, rounding) = chi.eval(z[i]);
            let others = product_of_differences(&z, i);
            let w = (value.norm_sqr().sqrt() + rounding)
                / (chi.lead.norm_sqr().sqrt() * others.norm_sqr().sqrt());
            w.is_finite().then_some(degree as f64 * w)
        })
        .collect();
    let radii = radii?;
    for i in 0..degree {
        for j in i + 1..degree {
            if (z[i] - z[j]).norm_sqr().sqrt() <= radii[i] + radii[j] {
                return None;
            }
        }
    }
    let mut poles = pair_conjugates(&z);
    poles.resize(order, Complex64::new(0.0, 0.0));
    Some(poles)
}

/// `χ` in factored form.
struct Characteristic {
    poles: Vec<Complex64>,
    zeros: Vec<Complex64>,
    /// `k_P k_C`.
    gain: f64,
    /// `D − n_p`, `D − n_z − d`.
    pole_shift: i32,
    zero_shift: i32,
    degree: usize,
    /// The coefficient of `z^D`.
    lead: Complex64,
}

impl Characteristic {
    fn of(plant: &Zpk, comp: &Zpk) -> Option<Self> {
        let nonzero = |v: &[Complex64], w: &[Complex64]| -> Vec<Complex64> {
            v.iter()
                .chain(w)
                .copied()
                .filter(|p| p.norm_sqr().sqrt() > 0.0)
                .collect()
        };
        let poles = nonzero(&plant.poles, &comp.poles);
        let zeros = nonzero(&plant.zeros, &comp.zeros);
        let gain = plant.gain * comp.gain;
        let delay = plant.delay + comp.delay;
        let (den, num) = (poles.len(), zeros.len() + delay);
        if den == num {
            // χ(0) = Π(−pⱼ) + k_P k_C Π(−zᵢ) could cancel (a root at the origin): leave
            // that to the eigenvalues.
            let a: Complex64 = poles.iter().map(|p| -p).product();
            let b: Complex64 = zeros.iter().map(|q| -q).product::<Complex64>() * gain;
            if (a + b).norm_sqr().sqrt() <= 1e-9 * (a.norm_sqr().sqrt() + b.norm_sqr().sqrt()) {
                return None;
            }
        }
        let degree = den.max(num);
        let lead = if delay == 0 { 1.0 + gain } else { 1.0 };
        if !(gain.is_finite() && lead != 0.0) {
            return None;
        }
        Some(Self {
            pole_shift: i32::try_from(degree - den).ok()?,
            zero_shift: i32::try_from(degree - num).ok()?,
            poles,
            zeros,
            gain,
            degree,
            lead: Complex64::new(lead, 0.0),
        })
    }

    /// `χ(z)` and a bound on its rounding.
    fn eval(&self, z: Complex64) -> (Complex64, f64) {
        let a = z.powi(self.pole_shift) * self.poles.iter().map(|p| z - p).product::<Complex64>();
        let b = z.powi(self.zero_shift)
            * self.zeros.iter().map(|q| z - q).product::<Complex64>()
            * self.gain;
        let factors = (self.poles.len() + self.zeros.len() + self.degree) as f64;
        let rounding =
            8.0 * (factors + 4.0) * f64::EPSILON * (a.norm_sqr().sqrt() + b.norm_sqr().sqrt());
        (a + b, rounding)
    }

    /// The Weierstrass correction of root `i` of the current approximations `z`.
    fn correction(&self, z: &[Complex64], i: usize) -> Option<Complex64> {
        let w = self.eval(z[i]).0 / (self.lead * product_of_differences(z, i));
        (w.re.is_finite() && w.im.is_finite()).then_some(w)
    }
}

/// `Π_{j≠i} (zᵢ − zⱼ)`.
fn product_of_differences(z: &[Complex64], i: usize) -> Complex64 {
    z.iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(_, zj)| z[i] - zj)
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss::feedback_poles;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    #[test]
    fn a_perturbed_loop_has_the_eigenvalues_poles() {
        let comp = Zpk::new(vec![c(0.95, 0.0)], vec![c(0.3, 0.0)], 2.5, 0);
        let plant = |w: f64| {
            Zpk::new(
                vec![c(-0.8, 0.0)],
                vec![c(1.0, 0.0), c(w, 0.3), c(w, -0.3)],
                0.02,
                2,
            )
        };
        let nominal = feedback_poles(&plant(0.6), &comp).unwrap_or_default();
        let member = plant(0.63);
        let order = crate::seek::Loop::new(&member, &comp).states();
        let near = feedback_poles_near(&member, &comp, order, &nominal);
        let Some(near) = near else {
            panic!("certified poles expected")
        };
        let eig = feedback_poles(&member, &comp).unwrap_or_default();
        assert_eq!(near.len(), eig.len());
        for (a, b) in sorted(near).iter().zip(sorted(eig)) {
            if b.norm() < 1e-4 {
                // The eigenvalues put the realization's double pole at the origin at ±√ε.
                assert!(a.norm() == 0.0 && b.norm() < 1e-7, "{a} vs {b}");
            } else {
                assert!((a - b).norm() < 1e-12 * b.norm(), "{a} vs {b}");
            }
        }
    }

    #[test]
    fn a_double_root_is_not_certified() {
        // χ(z) = (z − 0.5)² · ((z − 0.2)(z − 0.1) + 0.01 z): a double root at 0.5.
        let plant = Zpk::new(
            vec![c(0.5, 0.0), c(0.5, 0.0)],
            vec![c(0.5, 0.0), c(0.5, 0.0), c(0.2, 0.0), c(0.1, 0.0)],
            0.01,
            1,
        );
        let comp = Zpk::gain_only(1.0);
        let guess = [c(0.52, 0.01), c(0.52, -0.01), c(0.25, 0.0), c(0.05, 0.0)];
        assert!(feedback_poles_near(&plant, &comp, 4, &guess).is_none());
    }
}
