//! Cascaded second-order sections: the realization every simulation runs through.
//!
//! A factored model `k · q^d · Π(1 − zᵢq)/Π(1 − pⱼq)` is grouped into real sections
//! `(1 + b₁q + b₂q²)/(1 + a₁q + a₂q²)`, each run in transposed direct form II. With every
//! section's `b₀ = 1`, the cascade's direct feedthrough is exactly the gain `k` and its
//! free response is the sum of the sections' first states, which makes the closed-loop
//! algebra (and an algebraic loop, when `d = 0`) cheap. Poles are paired with their
//! nearest zeros (as scipy's `zpk2sos`), which keeps the intermediate signals small.

use num_complex::Complex64;

use super::{poly::Poly, roots::pair_conjugates, zpk::Zpk};

/// One real section `(1 + b₁q + b₂q²) / (1 + a₁q + a₂q²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `q` coefficient.
    pub b1: f64,
    /// Numerator `q²` coefficient.
    pub b2: f64,
    /// Denominator `q` coefficient.
    pub a1: f64,
    /// Denominator `q²` coefficient.
    pub a2: f64,
}

impl Biquad {
    /// One transposed-direct-form-II step: returns the output and updates `s`.
    #[inline]
    pub fn step(&self, x: f64, s: &mut [f64; 2]) -> f64 {
        let y = x + s[0];
        s[0] = self.b1 * x - self.a1 * y + s[1];
        s[1] = self.b2 * x - self.a2 * y;
        y
    }
}

/// `k · q^d · Π sections`: a cascade realization of a [`Zpk`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sections {
    /// Input gain `k`.
    pub gain: f64,
    /// Input delay `d` in samples.
    pub delay: usize,
    /// The sections, run in order.
    pub biquads: Vec<Biquad>,
}

/// A real factor: one real root or a conjugate pair, as `(c₁, c₂)` of `1 + c₁q + c₂q²`.
#[derive(Debug, Clone, Copy)]
struct Factor {
    c1: f64,
    c2: f64,
    /// A representative root, for pairing.
    root: Complex64,
    /// How many roots (1 or 2).
    count: usize,
}

fn factors(roots: &[Complex64]) -> Vec<Factor> {
    let paired = pair_conjugates(roots);
    let mut reals: Vec<f64> = paired
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| z.re)
        .collect();
    let mut out: Vec<Factor> = paired
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| Factor {
            c1: -2.0 * z.re,
            c2: z.norm_sqr(),
            root: *z,
            count: 2,
        })
        .collect();
    // Real roots: pair neighbours (sorted), the odd one out stays first order.
    reals.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    let mut it = reals.chunks(2);
    for ch in it.by_ref() {
        match *ch {
            [r1, r2] => out.push(Factor {
                c1: -(r1 + r2),
                c2: r1 * r2,
                root: Complex64::new(r1, 0.0),
                count: 2,
            }),
            [r] => out.push(Factor {
                c1: -r,
                c2: 0.0,
                root: Complex64::new(r, 0.0),
                count: 1,
            }),
            _ => {}
        }
    }
    out
}

impl Sections {
    /// The cascade realization of `g`: pole factors taken closest to the unit circle
    /// first, each with the nearest remaining zero factor.
    pub fn from_zpk(g: &Zpk) -> Self {
        let mut pf = factors(&g.poles);
        pf.sort_by(|a, b| b.root.norm().total_cmp(&a.root.norm()));
        let mut zf = factors(&g.zeros);
        let mut biquads = Vec::with_capacity(pf.len().max(zf.len()));
        for p in &pf {
            let best = zf
                .iter()
                .enumerate()
                .min_by(|(_, a), (_, b)| {
                    (a.root - p.root)
                        .norm()
                        .total_cmp(&(b.root - p.root).norm())
                })
                .map(|(i, _)| i);
            let (b1, b2) = match best {
                Some(i) => {
                    let z = zf.swap_remove(i);
                    (z.c1, z.c2)
                }
                None => (0.0, 0.0),
            };
            biquads.push(Biquad {
                b1,
                b2,
                a1: p.c1,
                a2: p.c2,
            });
        }
        // Leftover zeros become FIR sections, two roots at a time.
        let mut pending: Option<Factor> = None;
        for z in zf {
            if z.count == 1 {
                if let Some(prev) = pending.take() {
                    let poly = &Poly::new([1.0, prev.c1]) * &Poly::new([1.0, z.c1]);
                    biquads.push(Biquad {
                        b1: poly.coeff(1),
                        b2: poly.coeff(2),
                        a1: 0.0,
                        a2: 0.0,
                    });
                } else {
                    pending = Some(z);
                }
            } else {
                biquads.push(Biquad {
                    b1: z.c1,
                    b2: z.c2,
                    a1: 0.0,
                    a2: 0.0,
                });
            }
        }
        if let Some(z) = pending {
            biquads.push(Biquad {
                b1: z.c1,
                b2: 0.0,
                a1: 0.0,
                a2: 0.0,
            });
        }
        Self {
            gain: g.gain,
            delay: g.delay,
            biquads,
        }
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.biquads.len()
    }

    /// True for a pure gain and delay.
    pub fn is_empty(&self) -> bool {
        self.biquads.is_empty()
    }

    /// Filter a whole signal from rest: `y = k q^d Π sections · x`. `y` must be as long
    /// as `x`. Runs one section at a time over the whole signal (cache friendly).
    pub fn filter_into(&self, x: &[f64], y: &mut [f64]) {
        let n = x.len().min(y.len());
        let d = self.delay.min(n);
        y[..d].fill(0.0);
        for (yk, &xk) in y[d..n].iter_mut().zip(x) {
            *yk = self.gain * xk;
        }
        for bq in &self.biquads {
            let mut s = [0.0; 2];
            for v in &mut y[d..n] {
                *v = bq.step(*v, &mut s);
            }
        }
    }

    /// Filter a whole signal from rest into a new vector.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        self.filter_into(x, &mut y);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::tf::Tf;

    /// Direct-form difference equation, for comparison on well-conditioned models.
    fn direct_form(tf: &Tf, x: &[f64]) -> Vec<f64> {
        let b = tf.delayed_num();
        let a = tf.den();
        let mut y = vec![0.0; x.len()];
        for k in 0..x.len() {
            let mut acc = 0.0;
            for (i, &bi) in b.coeffs().iter().enumerate() {
                if k >= i {
                    acc += bi * x[k - i];
                }
            }
            for (i, &ai) in a.coeffs().iter().enumerate().skip(1) {
                if k >= i {
                    acc -= ai * y[k - i];
                }
            }
            y[k] = acc;
        }
        y
    }

    #[test]
    fn cascade_matches_direct_form() {
        let g = Zpk::new(
            vec![
                Complex64::new(-0.9, 0.3),
                Complex64::new(-0.9, -0.3),
                Complex64::new(0.4, 0.0),
                Complex64::new(-2.0, 0.0),
                Complex64::new(1.3, 0.0),
            ],
            vec![
                Complex64::new(0.95, 0.1),
                Complex64::new(0.95, -0.1),
                Complex64::new(0.7, 0.0),
            ],
            0.3,
            2,
        );
        let s = Sections::from_zpk(&g);
        let x: Vec<f64> = (0..200).map(|k| f64::from((k * 7919) % 13) - 6.0).collect();
        let y = s.filter(&x);
        let want = direct_form(&g.to_tf(), &x);
        let peak = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in y.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-12 * peak, "{a} vs {b}");
        }
    }

    #[test]
    fn pure_gain_and_delay() {
        let s = Sections::from_zpk(&Zpk::new(vec![], vec![], 2.0, 3));
        assert!(s.is_empty());
        assert_eq!(
            s.filter(&[1.0, 2.0, 3.0, 4.0, 5.0]),
            vec![0.0, 0.0, 0.0, 2.0, 4.0]
        );
    }
}
