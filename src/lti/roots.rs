//! Polynomial roots and matrix eigenvalues that always return, and roots that are those
//! of exactly the coefficients given.
//!
//! nalgebra's `complex_eigenvalues()` iterates without a cap and can loop forever on
//! companion matrices (nalgebra issue #611; `x¹⁰ − c` reproduces it). Here the companion
//! matrix is balanced (Parlett–Reinsch) and handed to `Schur::try_new` with an iteration
//! cap; if that gives up, the Aberth–Ehrlich simultaneous iteration in double takes over.
//!
//! Those estimates are then refined *together* by Aberth–Ehrlich steps whose residuals
//! `p(z)`, `p'(z)` are evaluated in double-double ([`super::dd`]): the correction of each
//! root accounts for every other, so a cluster keeps its symmetric spread (per-root
//! Newton in double breaks it), and the residual is exact to ~32 digits, so a pair
//! 1e-7 apart near z = 1 is resolved to the last bit of its doubles.
//!
//! A cluster that even the double-double residual cannot resolve — roots whose Newton
//! inclusion disks `|z − zᵢ| ≤ n·|p(zᵢ)|/|p'(zᵢ)|` overlap — is a multiple root of the
//! given coefficients to within what they define: it is returned as that many copies of
//! its mean (the mean of a cluster is well conditioned), and reported in
//! [`Roots::multiple`] so that the front ends can say so.

use nalgebra::DMatrix;
use num_complex::Complex64;

pub use super::eigen::{eigenvalues, pair_conjugates};
use super::{dd::DdPoly, poly::Poly};

/// Iteration cap for the Aberth–Ehrlich fallback in double.
const ABERTH_MAX_ITERATIONS: usize = 800;
/// Iteration cap for the double-double refinement (quadratic-to-cubic convergence from
/// the eigenvalue estimates; linear only on unresolvable clusters, which the cap stops).
const REFINE_MAX_ITERATIONS: usize = 200;

/// The condition of root `z` (z-plane) of the polynomial with coefficients `c` in
/// ascending powers of `q = z⁻¹` (leading zeros, pure delays, dropped): the relative
/// change of the root per relative change of the coefficients,
/// `Σ|cᵢ||q|ⁱ / (|q|·|c'(q)|)` at `q = 1/z` (Wilkinson). `log10` of it is the number of
/// digits the root loses to the coefficients' rounding; a multiple root's is infinite.
pub fn root_condition(c: &[f64], z: Complex64) -> f64 {
    let lead = c.iter().take_while(|x| **x == 0.0).count();
    let c = &c[lead..];
    if z.norm() == 0.0 || c.len() < 2 {
        return 1.0;
    }
    let q = z.inv();
    let (mut value, mut slope, mut scale) =
        (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0), 0.0);
    for &a in c.iter().rev() {
        slope = slope * q + value;
        value = value * q + a;
        scale = scale * q.norm() + a.abs();
    }
    let d = q.norm() * slope.norm();
    if d == 0.0 { f64::INFINITY } else { scale / d }
}

/// A root of multiplicity above one, as the coefficients define it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multiple {
    /// Where (the mean of the cluster).
    pub at: Complex64,
    /// How many roots sit there.
    pub count: usize,
}

/// The roots of a polynomial, and its multiple roots.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Roots {
    /// Every root, conjugates exactly paired, multiple roots repeated.
    pub roots: Vec<Complex64>,
    /// The clusters its coefficients cannot resolve, each returned as one multiple root.
    pub multiple: Vec<Multiple>,
}

/// Roots of `p(x) = Σ cᵢ xⁱ` (coefficients ascending). Exact zero roots are returned as
/// `0`; conjugate pairs are exact conjugates; the order is unspecified.
///
/// Returns an empty vector for a constant (or zero) polynomial.
pub fn roots(c: &[f64]) -> Vec<Complex64> {
    roots_of(&DdPoly::from_f64(c)).roots
}

/// The roots of a polynomial with double-double coefficients, refined against its
/// double-double residual, with its unresolvable clusters (see the module docs).
pub fn roots_of(p: &DdPoly) -> Roots {
    let mut c = p.c.clone();
    while c.len() > 1 && c.last().is_some_and(|x| x.hi == 0.0 && x.lo == 0.0) {
        c.pop();
    }
    if c.len() <= 1 {
        return Roots::default();
    }
    // Roots at the origin: leading zero coefficients.
    let zeros_at_origin = c.iter().take_while(|x| x.hi == 0.0 && x.lo == 0.0).count();
    let c = DdPoly {
        c: c[zeros_at_origin..].to_vec(),
    };
    let mut out = Roots {
        roots: vec![Complex64::new(0.0, 0.0); zeros_at_origin],
        multiple: Vec::new(),
    };
    if zeros_at_origin > 1 {
        out.multiple.push(Multiple {
            at: Complex64::new(0.0, 0.0),
            count: zeros_at_origin,
        });
    }
    let n = c.c.len() - 1;
    if n == 0 {
        return out;
    }
    if n == 1 {
        out.roots
            .push(Complex64::new((-(c.c[0] / c.c[1])).to_f64(), 0.0));
        return out;
    }
    let approx = c.to_f64();
    let mut z = if n == 2 {
        quadratic(approx[2], approx[1], approx[0]).to_vec()
    } else {
        companion_roots(&approx).unwrap_or_else(|| aberth(&Poly::new(approx.clone())))
    };
    refine(&c, &mut z);
    let merged = merge_clusters(&c, &z);
    out.roots.extend(pair_conjugates(&merged.roots));
    out.multiple.extend(merged.multiple);
    out
}

/// Aberth–Ehrlich steps on every root at once, residuals in double-double, until every
/// correction is below a few ulps (or the iteration cap, on unresolvable clusters).
fn refine(p: &DdPoly, z: &mut [Complex64]) {
    let n = z.len();
    // The iteration keeps whatever symmetry it starts with: two real estimates of a
    // complex pair would stay real, a conjugate pair of estimates of two real roots would
    // stay conjugate, coinciding estimates would move as one. Each estimate is moved off
    // by a tiny step in a direction of its own (the golden angle apart), so that the
    // roots, not the start, decide; simple roots pull the steps back in a few iterations.
    for (i, zi) in z.iter_mut().enumerate() {
        let angle = 0.3 + 2.399_963_229_728_653 * i as f64;
        *zi += Complex64::from_polar(1e-9 * (1.0 + zi.norm()), angle);
    }
    for _ in 0..REFINE_MAX_ITERATIONS {
        let mut converged = true;
        for i in 0..n {
            let (pv, dp, _) = p.eval_with_derivative(z[i]);
            let (pv, dp) = (pv.to_c64(), dp.to_c64());
            if pv == Complex64::new(0.0, 0.0) || dp == Complex64::new(0.0, 0.0) {
                continue;
            }
            let ratio = pv / dp;
            let sum: Complex64 = (0..n)
                .filter(|&j| j != i && z[j] != z[i])
                .map(|j| (z[i] - z[j]).inv())
                .sum();
            let step = ratio / (Complex64::new(1.0, 0.0) - ratio * sum);
            if !(step.re.is_finite() && step.im.is_finite()) {
                continue;
            }
            if step.norm() > 4.0 * f64::EPSILON * z[i].norm().max(f64::MIN_POSITIVE) {
                converged = false;
            }
            z[i] -= step;
        }
        if converged {
            break;
        }
    }
}

/// The center of a cluster of `k` roots: the root of `p⁽ᵏ⁻¹⁾` nearest their mean (a
/// `k`-fold root is a simple root of the `(k − 1)`-th derivative, and the mean of a
/// cluster is one to second order), found by Newton's method in double-double. A cluster
/// that straddles the real axis of a real polynomial has a real center.
fn cluster_center(p: &DdPoly, members: &[Complex64]) -> Complex64 {
    let k = members.len();
    let mut at = members.iter().sum::<Complex64>() / k as f64;
    let reach = members
        .iter()
        .map(|m| (m - at).norm())
        .fold(0.0_f64, f64::max);
    let straddles = members.iter().any(|m| m.im >= 0.0) && members.iter().any(|m| m.im <= 0.0);
    if straddles || at.im.abs() <= reach {
        at.im = 0.0;
    }
    let start = at;
    let mut d = p.clone();
    for _ in 1..k {
        d = d.derivative();
    }
    for _ in 0..40 {
        let (v, dv, _) = d.eval_with_derivative(at);
        let (v, dv) = (v.to_c64(), dv.to_c64());
        if v == Complex64::new(0.0, 0.0) || dv == Complex64::new(0.0, 0.0) {
            break;
        }
        let step = v / dv;
        if !(step.re.is_finite() && step.im.is_finite()) {
            break;
        }
        at -= step;
        if step.norm() <= 4.0 * f64::EPSILON * at.norm() {
            break;
        }
    }
    // Newton that wandered off the cluster found another root of the derivative.
    if (at - start).norm() <= 2.0 * reach + 8.0 * f64::EPSILON * start.norm() {
        at
    } else {
        start
    }
}

/// Merge every cluster of roots whose inclusion disks overlap into one multiple root at
/// its mean.
/// The root of `i`'s set in a union-find forest.
fn find(parent: &mut [usize], i: usize) -> usize {
    let mut r = i;
    while parent[r] != r {
        r = parent[r];
    }
    parent[i] = r;
    r
}

fn merge_clusters(p: &DdPoly, z: &[Complex64]) -> Roots {
    let n = z.len();
    let radius: Vec<f64> = z
        .iter()
        .map(|&zi| {
            let (pv, dp, bound) = p.eval_with_derivative(zi);
            let (pv, dp) = (pv.to_c64().norm(), dp.to_c64().norm());
            // The root as stored is a double: at least half an ulp from the true one.
            let stored = 0.5 * f64::EPSILON * zi.norm();
            if dp > 0.0 {
                n as f64 * (pv + bound) / dp + stored
            } else {
                f64::INFINITY
            }
        })
        .collect();
    // Union-find over overlapping disks.
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in i + 1..n {
            if (z[i] - z[j]).norm() <= radius[i] + radius[j] {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut root_of: Vec<usize> = Vec::new();
    for i in 0..n {
        let r = find(&mut parent, i);
        if let Some(g) = root_of.iter().position(|&x| x == r) {
            groups[g].push(i);
        } else {
            root_of.push(r);
            groups.push(vec![i]);
        }
    }
    let mut out = Roots::default();
    for g in groups {
        if g.len() == 1 {
            out.roots.push(z[g[0]]);
            continue;
        }
        let members: Vec<Complex64> = g.iter().map(|&i| z[i]).collect();
        let at = cluster_center(p, &members);
        out.roots.extend(std::iter::repeat_n(at, g.len()));
        out.multiple.push(Multiple { at, count: g.len() });
    }
    out
}

/// Roots of `a x² + b x + c` without cancellation (Numerical Recipes §5.6).
fn quadratic(a: f64, b: f64, c: f64) -> [Complex64; 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        if q == 0.0 {
            return [Complex64::new(0.0, 0.0); 2];
        }
        [Complex64::new(q / a, 0.0), Complex64::new(c / q, 0.0)]
    } else {
        let re = -b / (2.0 * a);
        let im = (-disc).sqrt() / (2.0 * a.abs());
        [Complex64::new(re, im), Complex64::new(re, -im)]
    }
}

/// Eigenvalues of the balanced companion matrix, or `None` if the capped QR iteration
/// did not converge.
fn companion_roots(c: &[f64]) -> Option<Vec<Complex64>> {
    let n = c.len() - 1;
    let lead = c[n];
    // Upper-Hessenberg companion of the monic xⁿ + (c_{n−1}/lead) xⁿ⁻¹ + … + c₀/lead.
    let mut m = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        m[(0, j)] = -c[n - 1 - j] / lead;
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    eigenvalues(m)
}

/// Aberth–Ehrlich simultaneous root iteration (cubic convergence for simple roots).
fn aberth(p: &Poly) -> Vec<Complex64> {
    let c = p.coeffs();
    let n = p.degree();
    // Initial guesses on a circle of the Fujiwara-bound radius, rotated off the axes.
    let lead = c[n].abs();
    let radius = (0..n)
        .map(|i| (c[i].abs() / lead).powf(1.0 / (n - i) as f64))
        .fold(0.0_f64, f64::max)
        .max(1e-3);
    let mut z: Vec<Complex64> = (0..n)
        .map(|k| {
            Complex64::from_polar(
                radius,
                std::f64::consts::TAU * (k as f64 + 0.25) / n as f64 + 0.4,
            )
        })
        .collect();
    for _ in 0..ABERTH_MAX_ITERATIONS {
        let mut max_step = 0.0_f64;
        for i in 0..n {
            let (pv, dp) = p.eval_with_derivative(z[i]);
            if pv == Complex64::new(0.0, 0.0) {
                continue;
            }
            let ratio = pv / dp;
            let sum: Complex64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| {
                    let d = z[i] - z[j];
                    if d == Complex64::new(0.0, 0.0) {
                        Complex64::new(0.0, 0.0)
                    } else {
                        d.inv()
                    }
                })
                .sum();
            let denom = Complex64::new(1.0, 0.0) - ratio * sum;
            let step = if denom.norm() == 0.0 {
                ratio
            } else {
                ratio / denom
            };
            if step.re.is_finite() && step.im.is_finite() {
                z[i] -= step;
                max_step = max_step.max(step.norm() / z[i].norm().max(1e-300));
            }
        }
        if max_step < 4.0 * f64::EPSILON {
            break;
        }
    }
    z
}

/// The real factors `(1 − r x)` and `(1 − 2Re(r) x + |r|² x²)` of `Π (1 − rᵢ x)`.
pub(crate) fn real_factors(roots: &[Complex64]) -> Vec<Poly> {
    pair_conjugates(roots)
        .into_iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            if z.im == 0.0 {
                Poly::new([1.0, -z.re])
            } else {
                Poly::new([1.0, -2.0 * z.re, z.norm_sqr()])
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    /// Each expected root has a computed root within `tol` relative.
    fn assert_roots_match(got: &[Complex64], want: &[Complex64], tol: f64) {
        assert_eq!(got.len(), want.len(), "root count");
        let mut pool: Vec<Complex64> = got.to_vec();
        for w in want {
            let (i, d) = pool
                .iter()
                .enumerate()
                .map(|(i, g)| (i, (g - w).norm() / w.norm().max(1e-300)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert!(d <= tol, "root {w} missed by relative {d:e}; got {got:?}");
            pool.swap_remove(i);
        }
    }

    #[test]
    fn x10_minus_c_returns() {
        // nalgebra issue #611: the uncapped iteration hangs on this companion matrix.
        for c in [1.0, 2.0, 0.5, 1e-6, 3.7] {
            let mut p = vec![0.0; 11];
            p[0] = -c;
            p[10] = 1.0;
            let r = roots(&p);
            let want: Vec<Complex64> = (0..10)
                .map(|k| {
                    Complex64::from_polar(c.powf(0.1), std::f64::consts::TAU * f64::from(k) / 10.0)
                })
                .collect();
            assert_roots_match(&r, &want, 1e-12);
        }
    }

    #[test]
    fn low_degrees_and_zero_roots() {
        assert!(roots(&[3.0]).is_empty());
        assert_eq!(roots(&[2.0, -1.0]), vec![Complex64::new(2.0, 0.0)]);
        let r = sorted(roots(&[0.0, 0.0, -1.0, 1.0]));
        assert_eq!(r.len(), 3);
        assert_eq!(r[0], Complex64::new(0.0, 0.0));
        assert_eq!(r[2], Complex64::new(1.0, 0.0));
        // Quadratic without cancellation: roots 1e8 and 1e-8.
        let r = sorted(roots(&[1.0, -(1e8 + 1e-8), 1.0]));
        assert!((r[0].re - 1e-8).abs() / 1e-8 < 1e-14);
    }

    #[test]
    fn well_separated_roots_up_to_degree_30() {
        // Deterministic pseudo-random roots (an LCG, so the test needs no RNG crate).
        let mut s: u64 = 0x2545_F491_4F6C_DD1D;
        let mut next = || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for degree in [3usize, 5, 8, 12, 17, 24, 30] {
            for _trial in 0..5 {
                let mut want: Vec<Complex64> = Vec::new();
                while want.len() < degree {
                    let r = 0.3 + 0.9 * next();
                    let th = std::f64::consts::PI * next();
                    let z = Complex64::from_polar(r, th);
                    let separated = |w: &Complex64| want.iter().all(|v| (v - w).norm() > 0.15);
                    if want.len() + 2 <= degree && z.im.abs() > 0.1 {
                        if separated(&z) && separated(&z.conj()) {
                            want.push(z);
                            want.push(z.conj());
                        }
                    } else {
                        let x = Complex64::new(if next() > 0.5 { r } else { -r }, 0.0);
                        if separated(&x) {
                            want.push(x);
                        }
                    }
                }
                let p = Poly::from_roots(&want);
                let got = p.roots();
                assert_roots_match(&got, &want, 1e-10);
                // Rebuilt polynomial has real coefficients by construction and matches.
                let back = Poly::from_roots(&got);
                for (a, b) in back.coeffs().iter().zip(p.coeffs()) {
                    assert!((a - b).abs() <= 1e-9 * p.max_abs_coeff());
                }
            }
        }
    }

    #[test]
    fn aberth_fallback_alone_finds_roots() {
        let want = [
            Complex64::new(0.5, 0.5),
            Complex64::new(0.5, -0.5),
            Complex64::new(-0.9, 0.0),
            Complex64::new(2.0, 0.0),
        ];
        let p = Poly::from_roots(&want);
        let mut got = aberth(&p);
        refine(&DdPoly::from_f64(p.coeffs()), &mut got);
        assert_roots_match(&pair_conjugates(&got), &want, 1e-12);
    }

    #[test]
    fn a_close_pair_near_one_is_resolved_symmetrically() {
        // (x − 1)² − δ² with δ² = 1 − c₂ exact: the roots are 1 ± √(1 − c₂) to the bit.
        let c2 = 1.0 - 2.004_889e-13;
        let r = roots_of(&DdPoly::from_f64(&[c2, -2.0, 1.0]));
        assert!(r.multiple.is_empty(), "{:?}", r.multiple);
        let d = (1.0 - c2).sqrt();
        let s = sorted(r.roots);
        assert!((s[0].re - (1.0 - d)).abs() <= f64::EPSILON, "{s:?}");
        assert!((s[1].re - (1.0 + d)).abs() <= f64::EPSILON, "{s:?}");
        // The same pair inside a quartic: the cluster is still resolved, root by root.
        let p = DdPoly::from_f64(&[c2, -2.0, 1.0]).mul(&DdPoly::from_f64(&[0.3, -1.1, 1.0]));
        let s = sorted(roots_of(&p).roots);
        assert!((s[2].re - (1.0 - d)).abs() <= 2.0 * f64::EPSILON, "{s:?}");
        assert!((s[3].re - (1.0 + d)).abs() <= 2.0 * f64::EPSILON, "{s:?}");
    }

    #[test]
    fn exact_multiple_roots_are_reported_as_such() {
        let r = roots_of(&DdPoly::from_f64(&[1.0, -2.0, 1.0]));
        assert_eq!(r.roots, vec![Complex64::new(1.0, 0.0); 2]);
        assert_eq!(r.multiple.len(), 1);
        assert_eq!(r.multiple[0].count, 2);
        // (1 + x)³⁹: one 39-fold root at −1, not 39 scattered ones.
        let mut p = DdPoly::one();
        for _ in 0..39 {
            p = p.mul(&DdPoly::from_f64(&[1.0, 1.0]));
        }
        let r = roots_of(&p);
        assert_eq!(r.multiple.len(), 1, "{:?}", r.multiple);
        assert_eq!(r.multiple[0].count, 39);
        assert!((r.multiple[0].at - Complex64::new(-1.0, 0.0)).norm() < 1e-12);
        assert!(r.roots.iter().all(|z| (z + 1.0).norm() < 1e-12));
    }

    #[test]
    fn conjugates_are_exact_pairs() {
        let r = pair_conjugates(&[
            Complex64::new(0.3, 0.4),
            Complex64::new(0.3 + 1e-15, -0.4),
            Complex64::new(0.9, 1e-20),
        ]);
        assert_eq!(r.len(), 3);
        assert!(r.contains(&Complex64::new(0.9, 0.0)));
        let up = r.iter().find(|z| z.im > 0.0).unwrap();
        assert!(r.contains(&up.conj()));
    }
}
