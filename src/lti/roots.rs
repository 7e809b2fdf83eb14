//! Polynomial roots and matrix eigenvalues that always return.
//!
//! nalgebra's `complex_eigenvalues()` iterates without a cap and can loop forever on
//! companion matrices (nalgebra issue #611; `x¹⁰ − c` reproduces it). Here the companion
//! matrix is balanced (Parlett–Reinsch) and handed to `Schur::try_new` with an iteration
//! cap; if that gives up, the Aberth–Ehrlich simultaneous iteration takes over. Either way
//! every root is polished by Newton's method on the original polynomial, and conjugates
//! are paired exactly so that polynomials rebuilt from the roots have real coefficients.

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;

use super::poly::Poly;

/// Iterations per unit of dimension allowed to the QR (Schur) iteration.
const SCHUR_ITERATIONS_PER_DIM: usize = 60;
/// Iteration cap for the Aberth–Ehrlich fallback.
const ABERTH_MAX_ITERATIONS: usize = 800;
/// Newton polishing steps per root.
const NEWTON_STEPS: usize = 4;

/// Roots of `p(x) = Σ cᵢ xⁱ` (coefficients ascending). Exact zero roots are returned as
/// `0`; conjugate pairs are exact conjugates; the order is unspecified.
///
/// Returns an empty vector for a constant (or zero) polynomial.
pub fn roots(c: &[f64]) -> Vec<Complex64> {
    let mut c: Vec<f64> = c.to_vec();
    while c.len() > 1 && c.last() == Some(&0.0) {
        c.pop();
    }
    if c.len() <= 1 {
        return Vec::new();
    }
    // Roots at the origin: leading zero coefficients.
    let zeros_at_origin = c.iter().take_while(|&&x| x == 0.0).count();
    let c = &c[zeros_at_origin..];
    let mut out = vec![Complex64::new(0.0, 0.0); zeros_at_origin];
    let n = c.len() - 1;
    match n {
        0 => {}
        1 => out.push(Complex64::new(-c[0] / c[1], 0.0)),
        2 => out.extend(quadratic(c[2], c[1], c[0])),
        _ => {
            let p = Poly::new(c.to_vec());
            let mut r = companion_roots(c).unwrap_or_else(|| aberth(&p));
            for z in &mut r {
                *z = polish(&p, *z);
            }
            out.extend(pair_conjugates(&r));
        }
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

/// Eigenvalues of a real square matrix, `None` if the capped iteration gives up.
///
/// The matrix is balanced first; the Schur iteration is capped at
/// `60 · dim` iterations.
pub fn eigenvalues(mut m: DMatrix<f64>) -> Option<Vec<Complex64>> {
    let n = m.nrows();
    if n == 0 {
        return Some(Vec::new());
    }
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    // Scale by a power of two (exact) so that no entry is near overflow or underflow;
    // the eigenvalues scale with it.
    let big = m.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    if big == 0.0 {
        return Some(vec![Complex64::new(0.0, 0.0); n]);
    }
    let scale = 2f64.powi(-(big.log2().round() as i32));
    if scale != 1.0 {
        m *= scale;
    }
    balance(&mut m);
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(m, f64::EPSILON, SCHUR_ITERATIONS_PER_DIM * n.max(4))?;
    let ev: Vec<Complex64> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z / scale)
        .collect();
    if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(pair_conjugates(&ev))
    } else {
        None
    }
}

/// Parlett–Reinsch balancing by powers of two (exact in floating point): makes row and
/// column norms comparable, which is what keeps companion eigenvalues accurate.
fn balance(m: &mut DMatrix<f64>) {
    const RADIX: f64 = 2.0;
    let n = m.nrows();
    let mut converged = false;
    let mut sweeps = 0;
    while !converged && sweeps < 100 {
        converged = true;
        sweeps += 1;
        for i in 0..n {
            let mut col = 0.0;
            let mut row = 0.0;
            for j in 0..n {
                if j != i {
                    col += m[(j, i)].abs();
                    row += m[(i, j)].abs();
                }
            }
            if col == 0.0 || row == 0.0 || !(col.is_finite() && row.is_finite()) {
                continue;
            }
            let total = col + row;
            let mut f = 1.0;
            let mut g = row / RADIX;
            while col < g {
                f *= RADIX;
                col *= RADIX * RADIX;
            }
            g = row * RADIX;
            while col > g {
                f /= RADIX;
                col /= RADIX * RADIX;
            }
            if (col + row) / f < 0.95 * total {
                converged = false;
                for j in 0..n {
                    m[(i, j)] /= f;
                }
                for j in 0..n {
                    m[(j, i)] *= f;
                }
            }
        }
    }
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

/// A few Newton steps on the original polynomial, kept only while the residual drops.
fn polish(p: &Poly, mut z: Complex64) -> Complex64 {
    let mut best = p.eval_complex(z).norm();
    for _ in 0..NEWTON_STEPS {
        let (pv, dp) = p.eval_with_derivative(z);
        if dp.norm() == 0.0 || pv.norm() == 0.0 {
            break;
        }
        let cand = z - pv / dp;
        let r = p.eval_complex(cand).norm();
        if r.is_finite() && r < best {
            best = r;
            z = cand;
        } else {
            break;
        }
    }
    z
}

/// Make a root list exactly conjugate-symmetric: near-real roots become real, and each
/// root in the upper half plane is matched with its nearest partner in the lower half
/// plane and the pair replaced by an exact conjugate pair.
pub fn pair_conjugates(roots: &[Complex64]) -> Vec<Complex64> {
    let is_real = |z: &Complex64| z.im.abs() <= 64.0 * f64::EPSILON * z.norm().max(1e-300);
    let mut out: Vec<Complex64> = Vec::with_capacity(roots.len());
    let mut upper: Vec<Complex64> = Vec::new();
    let mut lower: Vec<Complex64> = Vec::new();
    for z in roots {
        if is_real(z) {
            out.push(Complex64::new(z.re, 0.0));
        } else if z.im > 0.0 {
            upper.push(*z);
        } else {
            lower.push(*z);
        }
    }
    for u in upper {
        let best = lower
            .iter()
            .enumerate()
            .min_by(|(_, a), (_, b)| (**a - u.conj()).norm().total_cmp(&(**b - u.conj()).norm()))
            .map(|(i, _)| i);
        if let Some(i) = best {
            let l = lower.swap_remove(i);
            let m = (u + l.conj()) * 0.5;
            out.push(m);
            out.push(m.conj());
        } else {
            // An unmatched complex root cannot come from a real polynomial; keep its
            // real part so the rebuilt polynomial stays real.
            out.push(Complex64::new(u.re, 0.0));
        }
    }
    for l in lower {
        out.push(Complex64::new(l.re, 0.0));
    }
    out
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
        let got = pair_conjugates(
            &aberth(&p)
                .into_iter()
                .map(|z| polish(&p, z))
                .collect::<Vec<_>>(),
        );
        assert_roots_match(&got, &want, 1e-12);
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

    #[test]
    fn eigenvalues_of_a_rotation() {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
        let ev = sorted(eigenvalues(m).unwrap());
        assert!((ev[0] - Complex64::new(0.0, -1.0)).norm() < 1e-15);
        assert!((ev[1] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    }
}
