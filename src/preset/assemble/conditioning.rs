//! Coefficients that barely define their roots: a warning naming the field and the digits
//! left, as multiple roots get one.

use num_complex::Complex64;

use crate::{
    lti::{Zpk, roots::Multiple},
    preset::schema::Coefficients,
};

/// Condition × ε above which a root given by coefficients is warned about: fewer than
/// six significant digits left.
const ILL_CONDITIONED: f64 = 1e-6;

/// The warnings of coefficients that barely define their roots: a simple root whose condition
/// times ε is above [`ILL_CONDITIONED`] keeps fewer than six of its digits, and every
/// figure that depends on it (the loop gain near it, a DC gain margin) as few.
pub(super) fn warnings(
    path: &str,
    c: &Coefficients,
    g: &Zpk,
    zeros: &[Multiple],
    poles: &[Multiple],
) -> Vec<String> {
    let mut out = Vec::new();
    let in_cluster = |r: &Complex64, m: &[Multiple]| m.iter().any(|m| (m.at - r).norm() < 1e-12);
    for (what, coeffs, roots, multiple) in [
        ("pole", &c.den, &g.poles, poles),
        ("zero", &c.num, &g.zeros, zeros),
    ] {
        let worst = roots
            .iter()
            .filter(|r| !in_cluster(r, multiple))
            .map(|&r| (crate::lti::roots::root_condition(coeffs, r), r))
            .filter(|(k, _)| k.is_finite())
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((k, r)) = worst.filter(|(k, _)| k * f64::EPSILON > ILL_CONDITIONED) {
            let digits = (-(k * f64::EPSILON).log10()).max(0.0);
            out.push(format!(
                "{path}: the coefficients define the {what} at z = {} only to about {:.0} \
                 significant digit(s) (condition {:.1e}); figures that depend on it, such as \
                 the loop gain near it and a DC gain margin, are as uncertain: give the \
                 model by its zeros and poles (ZerosPoles) or as a product of factors",
                crate::error::ZFmt(r),
                digits,
                k
            ));
        }
    }
    out
}
