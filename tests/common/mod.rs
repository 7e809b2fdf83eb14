//! Test oracles shared by the integration tests.
//!
//! - `Dd`: double-double arithmetic (≈ 32 significant digits, the `twofloat` crate's:
//!   not the core's `lti::dd`), so that the reference
//!   simulation is a slow, obviously-correct direct-form difference equation whose rounding
//!   is far below the f64 simulator's: polynomials are multiplied out from the model's
//!   roots in `Dd`, and filtered in `Dd`.
//! - Seeded random models for the identities: stable plants of order 2–8 with 0–3 NMP
//!   zeros, radii up to 0.999, lightly damped pairs, and stabilizing minimum-phase
//!   compensators.
#![allow(dead_code)]

pub mod mp;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use seekbench::lti::{Complex64, Zpk};
use twofloat::TwoFloat;

/// A double-double number `hi + lo`, `|lo| ≤ ulp(hi)/2`.
/// A double-double number from the `twofloat` crate (Joldes, Muller & Popescu's
/// double-word algorithms), an implementation independent of the core's `lti::dd`, with
/// the few operations the oracles use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dd(pub TwoFloat);

impl Dd {
    pub const ZERO: Dd = Dd(TwoFloat::from_f64(0.0));

    pub fn from(x: f64) -> Dd {
        Dd(TwoFloat::from_f64(x))
    }

    pub fn to_f64(self) -> f64 {
        self.0.hi() + self.0.lo()
    }

    pub fn hi(self) -> f64 {
        self.0.hi()
    }

    pub fn lo(self) -> f64 {
        self.0.lo()
    }

    pub fn add(self, o: Dd) -> Dd {
        Dd(self.0 + o.0)
    }

    pub fn neg(self) -> Dd {
        Dd(-self.0)
    }

    pub fn sub(self, o: Dd) -> Dd {
        Dd(self.0 - o.0)
    }

    pub fn mul(self, o: Dd) -> Dd {
        Dd(self.0 * o.0)
    }

    pub fn div(self, o: Dd) -> Dd {
        // twofloat 0.8.4's `TwoFloat / TwoFloat` forms 1 − b·(1/b) without a fused
        // multiply-add; when b·(1/b) rounds to 1 that residual is 0 and the quotient is
        // only a double (1/3 comes out as 0.333…33 + 0). Its `TwoFloat / f64` is sound,
        // so: q₁ = a/b in doubles, then q = q₁ + (a − b·q₁)/b_hi, the residual in
        // twofloat's exact products (the error is O(u²·|q|)).
        let q1 = self.0.hi() / o.0.hi();
        let r = self.0 - o.0 * q1;
        Dd(r / o.0.hi() + q1)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct DdPoly(pub Vec<Dd>);

impl DdPoly {
    pub fn one() -> Self {
        DdPoly(vec![Dd::from(1.0)])
    }

    pub fn mul(&self, o: &DdPoly) -> DdPoly {
        let mut c = vec![Dd::ZERO; self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                c[i + j] = c[i + j].add(a.mul(*b));
            }
        }
        DdPoly(c)
    }

    pub fn add(&self, o: &DdPoly) -> DdPoly {
        let n = self.0.len().max(o.0.len());
        DdPoly(
            (0..n)
                .map(|i| {
                    let a = self.0.get(i).copied().unwrap_or(Dd::ZERO);
                    let b = o.0.get(i).copied().unwrap_or(Dd::ZERO);
                    a.add(b)
                })
                .collect(),
        )
    }

    pub fn scale(&self, k: Dd) -> DdPoly {
        DdPoly(self.0.iter().map(|c| c.mul(k)).collect())
    }

    pub fn shift(&self, d: usize) -> DdPoly {
        let mut c = vec![Dd::ZERO; d];
        c.extend_from_slice(&self.0);
        DdPoly(c)
    }

    /// `Π (1 − rᵢ q)` for a conjugate-symmetric root list, multiplied out in `Dd`.
    pub fn from_reciprocal_roots(roots: &[Complex64]) -> DdPoly {
        let mut p = DdPoly::one();
        for z in roots {
            if z.im > 0.0 {
                let re = Dd::from(z.re);
                let im = Dd::from(z.im);
                let c1 = re.add(re).neg();
                let c2 = re.mul(re).add(im.mul(im));
                p = p.mul(&DdPoly(vec![Dd::from(1.0), c1, c2]));
            } else if z.im == 0.0 {
                p = p.mul(&DdPoly(vec![Dd::from(1.0), Dd::from(-z.re)]));
            }
        }
        p
    }

    /// `k q^d Π(1 − zᵢq)` and `Π(1 − pⱼq)` of a model.
    pub fn of(g: &Zpk) -> (DdPoly, DdPoly) {
        let num = DdPoly::from_reciprocal_roots(&g.zeros)
            .scale(Dd::from(g.gain))
            .shift(g.delay);
        (num, DdPoly::from_reciprocal_roots(&g.poles))
    }
}

/// Direct-form filter `y = (num/den) x` from rest, in `Dd`.
pub fn dd_filter(num: &DdPoly, den: &DdPoly, x: &[Dd]) -> Vec<Dd> {
    let a0 = den.0[0];
    let mut y = vec![Dd::ZERO; x.len()];
    for k in 0..x.len() {
        let mut acc = Dd::ZERO;
        for (i, b) in num.0.iter().enumerate() {
            if k >= i {
                acc = acc.add(b.mul(x[k - i]));
            }
        }
        for (i, a) in den.0.iter().enumerate().skip(1) {
            if k >= i {
                acc = acc.sub(a.mul(y[k - i]));
            }
        }
        y[k] = acc.div(a0);
    }
    y
}

/// The closed loop `y = P u, u = C(r − y) + u_ff` as two direct-form difference equations
/// in `Dd` (a separate realization from the simulator's sections). `P` needs a delay.
pub fn dd_loop(p: &Zpk, c: &Zpk, r: &[f64], u_ff: &[f64]) -> (Vec<f64>, Vec<f64>) {
    assert!(p.delay >= 1, "the reference loop needs a plant delay");
    dd_loop_poly(&DdPoly::of(p), &DdPoly::of(c), r, u_ff)
}

/// [`dd_loop`] on polynomials in q⁻¹: plant `(num, den)` with `num[0] = 0` (a delay),
/// compensator `(num, den)`, both with `den[0] = 1`. Returns `(y, u)`.
pub fn dd_loop_poly(
    (pn, pd): &(DdPoly, DdPoly),
    (cn, cd): &(DdPoly, DdPoly),
    r: &[f64],
    u_ff: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let n = r.len();
    let (mut u, mut y, mut e, mut uc) = (
        vec![Dd::ZERO; n],
        vec![Dd::ZERO; n],
        vec![Dd::ZERO; n],
        vec![Dd::ZERO; n],
    );
    // Σ_{i ≥ from} c_i · x(k − i) over the past samples there are.
    let conv = |c: &DdPoly, x: &[Dd], k: usize, from: usize| {
        c.0.iter()
            .enumerate()
            .skip(from)
            .take_while(|(i, _)| *i <= k)
            .fold(Dd::ZERO, |acc, (i, b)| acc.add(b.mul(x[k - i])))
    };
    for k in 0..n {
        // y(k) depends on u up to k − 1 (pn[0] = 0 since the plant has a delay).
        y[k] = conv(pn, &u, k, 1).sub(conv(pd, &y, k, 1));
        e[k] = Dd::from(r[k]).sub(y[k]);
        uc[k] = conv(cn, &e, k, 0).sub(conv(cd, &uc, k, 1));
        u[k] = uc[k].add(Dd::from(u_ff[k]));
    }
    (
        y.iter().map(|v| v.to_f64()).collect(),
        u.iter().map(|v| v.to_f64()).collect(),
    )
}

pub fn to_dd(x: &[f64]) -> Vec<Dd> {
    x.iter().map(|&v| Dd::from(v)).collect()
}

pub fn from_dd(x: &[Dd]) -> Vec<f64> {
    x.iter().map(|v| v.to_f64()).collect()
}

pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// Largest `|a − b|` over the signals, relative to `scale`.
pub fn max_rel_diff(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0_f64, f64::max)
        / scale.max(f64::MIN_POSITIVE)
}

/// Seeded generator of random bench models.
pub struct Models {
    pub rng: ChaCha8Rng,
}

/// A random bench: nominal plant, compensator, true plant.
#[derive(Debug, Clone)]
pub struct RandomBench {
    pub nominal: Zpk,
    pub compensator: Zpk,
    pub truth: Zpk,
    pub nmp_zeros: usize,
}

impl Models {
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    fn pole_pair(&mut self, max_radius: f64) -> [Complex64; 2] {
        // Lightly damped pairs among them: radius close to the cap.
        let r = if self.rng.random_bool(0.4) {
            max_radius - self.rng.random_range(0.0..0.01)
        } else {
            self.rng.random_range(0.2..max_radius)
        };
        // Resonances up to 80% of Nyquist: a pole pair at z ≈ −1 with zeros far away gives
        // a plant whose high-frequency gain dwarfs its DC gain by 10⁸, which is conditioning,
        // not a servo loop.
        let th = self.rng.random_range(0.02..2.5);
        let z = Complex64::from_polar(r, th);
        [z, z.conj()]
    }

    /// Stable plant poles: `order` of them, radii ≤ 0.999.
    pub fn poles(&mut self, order: usize) -> Vec<Complex64> {
        let mut p = Vec::new();
        while p.len() + 2 <= order && self.rng.random_bool(0.75) {
            p.extend(self.pole_pair(0.999));
        }
        while p.len() < order {
            if self.rng.random_bool(0.8) {
                p.push(Complex64::new(self.rng.random_range(0.05..0.999), 0.0));
            } else {
                p.push(Complex64::new(-self.rng.random_range(0.05..0.7), 0.0));
            }
        }
        p
    }

    /// `nmp` zeros outside the unit circle (real and complex) plus minimum-phase ones,
    /// `total` in all (`nmp ≤ total`).
    pub fn zeros(&mut self, total: usize, nmp: usize) -> Vec<Complex64> {
        let mut z = Vec::new();
        let mut outside = 0;
        while outside < nmp {
            if nmp - outside >= 2 && self.rng.random_bool(0.5) {
                let r = self.rng.random_range(1.05..2.5);
                let th = self.rng.random_range(0.3..2.9);
                let c = Complex64::from_polar(r, th);
                z.push(c);
                z.push(c.conj());
                outside += 2;
            } else {
                let s = if self.rng.random_bool(0.6) { -1.0 } else { 1.0 };
                let r = self.rng.random_range(1.05..3.0);
                z.push(Complex64::new(s * r, 0.0));
                outside += 1;
            }
        }
        while z.len() < total {
            z.push(Complex64::new(self.rng.random_range(-0.9..0.9), 0.0));
        }
        z
    }

    /// A random minimum-phase compensator (optionally with an integrator), scaled until
    /// the nominal loop is stable.
    pub fn compensator(&mut self, po: &Zpk) -> Option<Zpk> {
        let integrator = self.rng.random_bool(0.5);
        let nz = self.rng.random_range(0..=2usize);
        let mut zeros = Vec::new();
        for _ in 0..nz {
            zeros.push(Complex64::new(self.rng.random_range(0.3..0.98), 0.0));
        }
        let mut poles = Vec::new();
        if integrator {
            poles.push(Complex64::new(1.0, 0.0));
        }
        for _ in 0..self.rng.random_range(0..=2usize) {
            poles.push(Complex64::new(self.rng.random_range(-0.5..0.9), 0.0));
        }
        let shape = Zpk::new(zeros, poles, 1.0, 0);
        // Scale to a fraction of the gain that makes |C Po| = 1 at its peak.
        let hz: Vec<f64> = (1..400).map(|i| 0.5 * f64::from(i) / 400.0).collect();
        let l = po.series(&shape);
        let peak = l
            .freq_response(&hz, 1.0)
            .iter()
            .map(|v| v.norm())
            .fold(0.0_f64, f64::max);
        let mut k = self.rng.random_range(0.2..0.9) / peak.max(1e-12);
        for _ in 0..30 {
            let c = shape.scaled(k);
            let cl = seekbench::lti::ss::feedback_poles(po, &c).ok()?;
            if cl.iter().all(|p| p.norm() < 0.9995) {
                return Some(c);
            }
            k *= 0.5;
        }
        None
    }

    /// A perturbed copy of `po` (poles, zeros, gain), optionally with an extra resonance.
    pub fn perturb(&mut self, po: &Zpk) -> Zpk {
        let scale_root = |z: &Complex64, rng: &mut ChaCha8Rng, cap: f64| {
            let r = (z.norm() * rng.random_range(0.97..1.03)).min(cap);
            let th = z.arg() * rng.random_range(0.9..1.1);
            Complex64::from_polar(r, th)
        };
        let perturb_list = |list: &[Complex64], rng: &mut ChaCha8Rng, cap: f64| -> Vec<Complex64> {
            let mut out = Vec::new();
            for z in list {
                if z.im > 0.0 {
                    let w = scale_root(z, rng, cap);
                    out.push(w);
                    out.push(w.conj());
                } else if z.im == 0.0 {
                    let r = (z.re.abs() * rng.random_range(0.97..1.03)).min(cap);
                    out.push(Complex64::new(r.copysign(z.re), 0.0));
                }
            }
            out
        };
        let poles = perturb_list(&po.poles, &mut self.rng, 0.999);
        let zeros = perturb_list(&po.zeros, &mut self.rng, 10.0);
        let mut p = Zpk::new(
            zeros,
            poles,
            po.gain * self.rng.random_range(0.8..1.2),
            po.delay,
        );
        if self.rng.random_bool(0.3) {
            let z = Complex64::from_polar(
                self.rng.random_range(0.9..0.99),
                self.rng.random_range(0.5..2.5),
            );
            let res = Zpk::new(vec![], vec![z, z.conj()], 1.0, 0);
            p = p.series(&res.scaled(1.0 / res.dc_gain()));
        }
        p
    }

    /// A random bench whose nominal and true loops are stable; `nmp` uninvertible zeros.
    pub fn bench(&mut self, nmp: usize) -> RandomBench {
        loop {
            let order = self.rng.random_range(2..=8usize);
            let nz = self.rng.random_range(nmp..=(order - 1).max(nmp));
            let delay = self.rng.random_range(1..=3usize);
            let zeros = self.zeros(nz, nmp);
            let poles = self.poles(order);
            let mut po = Zpk::new(zeros, poles, 1.0, delay);
            po.gain = 1.0 / po.dc_gain();
            if !po.gain.is_finite() {
                continue;
            }
            let Some(c) = self.compensator(&po) else {
                continue;
            };
            for _ in 0..10 {
                let truth = self.perturb(&po);
                let Ok(cl) = seekbench::lti::ss::feedback_poles(&truth, &c) else {
                    continue;
                };
                if cl.iter().all(|p| p.norm() < 0.9995) {
                    return RandomBench {
                        nominal: po,
                        compensator: c,
                        truth,
                        nmp_zeros: nmp,
                    };
                }
            }
        }
    }
}

/// `HCL · w` for the true plant `truth` in the loop with `c` (eq. 17's right-hand side
/// for the inverse error `w`), with `HCL = PC/(1 + PC)` multiplied out in Dd.
pub fn hcl_times(truth: &Zpk, c: &Zpk, w: &[Dd]) -> Vec<f64> {
    let (pn, pd) = DdPoly::of(truth);
    let (cn, cd) = DdPoly::of(c);
    let num = pn.mul(&cn);
    let den = pd.mul(&cd).add(&num);
    from_dd(&dd_filter(&num, &den, w))
}

/// `a − b`, sample by sample.
pub fn difference(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// A robust design's statistic of settle times `ta` (samples, `f64::INFINITY` for a
/// member that never settles), from its definition: the 95th percentile by nearest rank,
/// the worst, or the mean; `None` when it is "not settled".
pub fn statistic(o: seekbench::study::Objective, ta: &[f64]) -> Option<f64> {
    use seekbench::study::Objective;
    let mut v = ta.to_vec();
    v.sort_by(f64::total_cmp);
    let x = match o {
        Objective::P95 => v[(0.95 * v.len() as f64).ceil() as usize - 1],
        Objective::Worst => v[v.len() - 1],
        Objective::Mean => v.iter().sum::<f64>() / v.len() as f64,
    };
    x.is_finite().then_some(x)
}
