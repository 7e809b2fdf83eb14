//! Eigenvalues of real matrices that always return: balanced (Parlett–Reinsch, by powers
//! of two), then nalgebra's Schur iteration with an iteration cap — its uncapped
//! `complex_eigenvalues()` can loop forever on companion matrices (nalgebra issue #611;
//! `x¹⁰ − c` reproduces it). Conjugates come back as exact pairs.

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;

/// Iterations per unit of dimension allowed to the QR (Schur) iteration.
const SCHUR_ITERATIONS_PER_DIM: usize = 60;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<Complex64>) -> Vec<Complex64> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    #[test]
    fn eigenvalues_of_a_rotation() {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
        let ev = sorted(eigenvalues(m).unwrap());
        assert!((ev[0] - Complex64::new(0.0, -1.0)).norm() < 1e-15);
        assert!((ev[1] - Complex64::new(0.0, 1.0)).norm() < 1e-15);
    }
}
