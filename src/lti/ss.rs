//! Discrete state-space models `x⁺ = A x + B u, y = C x + D u`, assembled from the
//! section realization. Used where a matrix view is the well-conditioned one: the poles of
//! a closed loop are the eigenvalues of its state matrix, never the roots of a
//! multiplied-out characteristic polynomial (DESIGN, "Known traps").

use nalgebra::{DMatrix, DVector, RowDVector};
use num_complex::Complex64;

use super::{roots, sections::Sections};
use crate::error::{Error, Result};

/// A SISO discrete state-space model.
#[derive(Debug, Clone, PartialEq)]
pub struct Ss {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input vector.
    pub b: DVector<f64>,
    /// Output row.
    pub c: RowDVector<f64>,
    /// Feedthrough.
    pub d: f64,
}

impl Ss {
    /// The static gain `k` (no states).
    pub fn gain(k: f64) -> Self {
        Self {
            a: DMatrix::zeros(0, 0),
            b: DVector::zeros(0),
            c: RowDVector::zeros(0),
            d: k,
        }
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Series connection: `self` then `next`.
    #[must_use]
    pub fn then(&self, next: &Ss) -> Ss {
        let (n1, n2) = (self.order(), next.order());
        let n = n1 + n2;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        a.view_mut((n1, 0), (n2, n1))
            .copy_from(&(&next.b * &self.c));
        let mut b = DVector::zeros(n);
        b.rows_mut(0, n1).copy_from(&self.b);
        b.rows_mut(n1, n2).copy_from(&(&next.b * self.d));
        let mut c = RowDVector::zeros(n);
        c.columns_mut(0, n1).copy_from(&(&self.c * next.d));
        c.columns_mut(n1, n2).copy_from(&next.c);
        Ss {
            a,
            b,
            c,
            d: self.d * next.d,
        }
    }

    /// The realization of a section cascade (each section's two TDF-II states; the
    /// delay as a shift register at the input).
    pub fn from_sections(s: &Sections) -> Ss {
        let mut out = Ss::gain(s.gain);
        if s.delay > 0 {
            let d = s.delay;
            let mut a = DMatrix::zeros(d, d);
            for i in 1..d {
                a[(i, i - 1)] = 1.0;
            }
            let mut b = DVector::zeros(d);
            b[0] = 1.0;
            let mut c = RowDVector::zeros(d);
            c[d - 1] = 1.0;
            out = out.then(&Ss { a, b, c, d: 0.0 });
        }
        for section in &s.sections {
            // y = x + C s, s⁺ = A s + B x (the section's own states).
            let (a, b, c, n) = section.matrices();
            let sec = Ss {
                a: DMatrix::from_row_slice(2, 2, &a)
                    .view((0, 0), (n, n))
                    .into_owned(),
                b: DVector::from_column_slice(&b[..n]),
                c: RowDVector::from_row_slice(&c[..n]),
                d: 1.0,
            };
            out = out.then(&sec);
        }
        out
    }

    /// The state matrix of the loop `u = C(r − y)`, `y = P u` (`self` is the plant).
    ///
    /// Errors when `1 + D_P D_C = 0` (an ill-posed algebraic loop).
    pub fn closed_loop_matrix(&self, comp: &Ss) -> Result<DMatrix<f64>> {
        let (np, nc) = (self.order(), comp.order());
        let den = 1.0 + self.d * comp.d;
        if den == 0.0 {
            return Err(Error::OutOfRange {
                what: "the loop's direct feedthrough 1 + P(∞)·C(∞)".into(),
                expected: "nonzero (a well-posed loop)".into(),
                value: den,
            });
        }
        // With r = u_ff = 0:  y = (C_P x_P + D_P C_C x_C)/den,  u = C_C x_C − D_C y.
        let cy_p = &self.c / den;
        let cy_c = &comp.c * (self.d / den);
        let mut a = DMatrix::zeros(np + nc, np + nc);
        let app = &self.a - &self.b * (&cy_p * comp.d);
        let apc = &self.b * (&comp.c - &cy_c * comp.d);
        let acp = -(&comp.b * &cy_p);
        let acc = &comp.a - &comp.b * &cy_c;
        a.view_mut((0, 0), (np, np)).copy_from(&app);
        a.view_mut((0, np), (np, nc)).copy_from(&apc);
        a.view_mut((np, 0), (nc, np)).copy_from(&acp);
        a.view_mut((np, np), (nc, nc)).copy_from(&acc);
        Ok(a)
    }

    /// Eigenvalues of `A` (the poles, including those at the origin from delays).
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        matrix_poles(&self.a)
    }
}

/// Eigenvalues of a state matrix, with a capped iteration that always returns.
pub fn matrix_poles(a: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    roots::eigenvalues(a.clone()).ok_or_else(|| Error::NoConvergence {
        what: "the eigenvalue iteration for the closed-loop poles".into(),
    })
}

/// Poles of the negative-feedback loop `y = P u, u = C(r − y)`: the eigenvalues of the
/// closed-loop state matrix built from both section realizations. Includes the poles at
/// the origin that the delays contribute.
///
/// Where the capped eigenvalue iteration gives up (a long pure delay under a small gain
/// makes a nearly nilpotent matrix it cannot split), the poles are the roots of the
/// characteristic polynomial `A_P·C_D + q^d·B_P·C_N`, formed in double-double from the
/// factors and refined against its double-double residual.
pub fn feedback_poles(plant: &super::Zpk, comp: &super::Zpk) -> Result<Vec<Complex64>> {
    let p = Ss::from_sections(&Sections::from_zpk(plant));
    let c = Ss::from_sections(&Sections::from_zpk(comp));
    match matrix_poles(&p.closed_loop_matrix(&c)?) {
        Ok(poles) => Ok(poles),
        Err(e) => characteristic_poles(plant, comp).ok_or(e),
    }
}

/// The closed-loop poles as the roots of `A_P(q)·C_D(q) + q^{d_P + d_C}·B_P(q)·C_N(q)`
/// (in z: the polynomial's coefficients reversed).
fn characteristic_poles(plant: &super::Zpk, comp: &super::Zpk) -> Option<Vec<Complex64>> {
    use super::dd::{Dd, DdPoly};
    let num = |g: &super::Zpk| {
        let mut p = DdPoly::from_reciprocal_roots(&g.zeros);
        for c in &mut p.c {
            *c = c.mul_f64(g.gain);
        }
        p
    };
    let den = |g: &super::Zpk| DdPoly::from_reciprocal_roots(&g.poles);
    let mut feedback = num(plant).mul(&num(comp));
    let mut shifted = vec![Dd::ZERO; plant.delay + comp.delay];
    shifted.append(&mut feedback.c);
    feedback.c = shifted;
    let mut chi = den(plant).mul(&den(comp)).add(&feedback);
    while chi.c.len() > 1 && chi.c.last().is_some_and(|x| x.hi == 0.0) {
        chi.c.pop();
    }
    chi.c.reverse();
    let roots = super::roots::roots_of(&chi).roots;
    roots
        .iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(roots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::zpk::Zpk;

    #[test]
    fn section_realization_has_the_model_poles() {
        let g = Zpk::new(
            vec![Complex64::new(-0.5, 0.0)],
            vec![
                Complex64::new(0.9, 0.2),
                Complex64::new(0.9, -0.2),
                Complex64::new(0.5, 0.0),
            ],
            1.5,
            1,
        );
        let ss = Ss::from_sections(&Sections::from_zpk(&g));
        let p = ss.poles().unwrap();
        for want in &g.poles {
            assert!(
                p.iter().any(|z| (z - want).norm() < 1e-12),
                "{want} not in {p:?}"
            );
        }
        // Impulse response of the state-space equals the cascade's.
        let s = Sections::from_zpk(&g);
        let mut imp = vec![0.0; 30];
        imp[0] = 1.0;
        let want = s.filter(&imp);
        let mut x = DVector::zeros(ss.order());
        for (k, w) in want.iter().enumerate() {
            let u = imp[k];
            let y = (&ss.c * &x)[0] + ss.d * u;
            assert!((y - w).abs() < 1e-14);
            x = &ss.a * &x + &ss.b * u;
        }
    }

    #[test]
    fn closed_loop_of_an_integrator_under_gain() {
        // P = q/(1 − q), C = 0.5: closed-loop pole at z = 1 − 0.5.
        let p = Ss::from_sections(&Sections::from_zpk(&Zpk::new(
            vec![],
            vec![Complex64::new(1.0, 0.0)],
            1.0,
            1,
        )));
        let c = Ss::gain(0.5);
        let a = p.closed_loop_matrix(&c).unwrap();
        let poles = matrix_poles(&a).unwrap();
        assert!(
            poles
                .iter()
                .any(|z| (z - Complex64::new(0.5, 0.0)).norm() < 1e-14)
        );
    }
}
