//! The numerics tests' independent reference: arbitrary precision (astro-float, 192-bit
//! mantissas, about 57 significant digits), sharing no code with the core.
//!
//! - `M`, `C`: real and complex numbers with the arithmetic operators.
//! - Polynomials in q evaluated on the unit circle, their roots by Newton–Aberth steps at
//!   full precision, the closed loop simulated as two direct-form difference equations.
//! - ZPETC's inputs, CLI's from ZPETC applied to the closed loop as a whole (not the
//!   core's `C⁻¹·G† + G·G†` shortcut).
//! - Proven on known answers first (`tests/reference.rs`): closed-form ZOH of `1/s²`,
//!   `1/(s + a)` and a damped oscillator, roots of a polynomial built from its roots, a
//!   one-zero ZPETC whose output is known in closed form.
//! - ZOH: `Φ`, `Γ` of `[[A, B], [0, 0]]·T` by a Taylor series with scaling and squaring,
//!   and the frequency response `C (zI − Φ)⁻¹ Γ` by Gaussian elimination.
#![allow(
    dead_code,
    clippy::needless_range_loop,
    clippy::suspicious_arithmetic_impl,
    clippy::type_complexity,
    clippy::cast_lossless,
    clippy::expect_used
)]

use std::{
    cell::RefCell,
    ops::{Add, Div, Mul, Neg, Sub},
};

use astro_float::{BigFloat, Consts, Radix, RoundingMode};
use seekbench::lti::Complex64;

/// Mantissa bits.
pub const P: usize = 192;
const RM: RoundingMode = RoundingMode::ToEven;

thread_local! {
    static CC: RefCell<Consts> = RefCell::new(Consts::new().expect("astro-float constants"));
}

/// A real number at `P` bits.
#[derive(Debug, Clone)]
pub struct M(pub BigFloat);

impl M {
    pub fn f(x: f64) -> M {
        M(BigFloat::from_f64(x, P))
    }

    pub fn zero() -> M {
        M::f(0.0)
    }

    pub fn one() -> M {
        M::f(1.0)
    }

    /// The nearest double (through its decimal digits).
    pub fn to_f64(&self) -> f64 {
        if self.0.is_zero() {
            return 0.0;
        }
        CC.with(|cc| {
            let s = self
                .0
                .format(Radix::Dec, RM, &mut cc.borrow_mut())
                .expect("format");
            s.parse::<f64>().expect("parse")
        })
    }

    pub fn abs(&self) -> M {
        M(self.0.abs())
    }

    pub fn sqrt(&self) -> M {
        M(self.0.sqrt(P, RM))
    }

    pub fn exp(&self) -> M {
        CC.with(|cc| M(self.0.exp(P, RM, &mut cc.borrow_mut())))
    }

    pub fn sin(&self) -> M {
        CC.with(|cc| M(self.0.sin(P, RM, &mut cc.borrow_mut())))
    }

    pub fn cos(&self) -> M {
        CC.with(|cc| M(self.0.cos(P, RM, &mut cc.borrow_mut())))
    }

    pub fn pi() -> M {
        CC.with(|cc| M(cc.borrow_mut().pi(P, RM)))
    }

    pub fn gt(&self, o: &M) -> bool {
        self.0.cmp(&o.0).is_some_and(|c| c > 0)
    }
}

impl Add for &M {
    type Output = M;
    fn add(self, o: &M) -> M {
        M(self.0.add(&o.0, P, RM))
    }
}
impl Sub for &M {
    type Output = M;
    fn sub(self, o: &M) -> M {
        M(self.0.sub(&o.0, P, RM))
    }
}
impl Mul for &M {
    type Output = M;
    fn mul(self, o: &M) -> M {
        M(self.0.mul(&o.0, P, RM))
    }
}
impl Div for &M {
    type Output = M;
    fn div(self, o: &M) -> M {
        M(self.0.div(&o.0, P, RM))
    }
}
impl Neg for &M {
    type Output = M;
    fn neg(self) -> M {
        M(self.0.clone().neg())
    }
}

/// A complex number at `P` bits.
#[derive(Debug, Clone)]
pub struct C {
    pub re: M,
    pub im: M,
}

impl C {
    pub fn new(re: M, im: M) -> C {
        C { re, im }
    }

    pub fn f(z: Complex64) -> C {
        C::new(M::f(z.re), M::f(z.im))
    }

    pub fn real(x: M) -> C {
        C::new(x, M::zero())
    }

    pub fn zero() -> C {
        C::real(M::zero())
    }

    pub fn one() -> C {
        C::real(M::one())
    }

    /// `e^{jθ}`.
    pub fn unit(theta: &M) -> C {
        C::new(theta.cos(), theta.sin())
    }

    /// `e^{x + jy}`.
    pub fn exp(&self) -> C {
        let r = self.re.exp();
        C::new(&r * &self.im.cos(), &r * &self.im.sin())
    }

    pub fn norm_sqr(&self) -> M {
        &(&self.re * &self.re) + &(&self.im * &self.im)
    }

    pub fn norm(&self) -> M {
        self.norm_sqr().sqrt()
    }

    pub fn inv(&self) -> C {
        let d = self.norm_sqr();
        C::new(&self.re / &d, &(-&self.im) / &d)
    }

    pub fn to_c64(&self) -> Complex64 {
        Complex64::new(self.re.to_f64(), self.im.to_f64())
    }

    /// `|self − o| / |o|` as a double.
    pub fn rel_diff(&self, o: &C) -> f64 {
        (&(self - o).norm() / &o.norm()).to_f64()
    }
}

impl Add for &C {
    type Output = C;
    fn add(self, o: &C) -> C {
        C::new(&self.re + &o.re, &self.im + &o.im)
    }
}
impl Sub for &C {
    type Output = C;
    fn sub(self, o: &C) -> C {
        C::new(&self.re - &o.re, &self.im - &o.im)
    }
}
impl Mul for &C {
    type Output = C;
    fn mul(self, o: &C) -> C {
        C::new(
            &(&self.re * &o.re) - &(&self.im * &o.im),
            &(&self.re * &o.im) + &(&self.im * &o.re),
        )
    }
}
impl Div for &C {
    type Output = C;
    fn div(self, o: &C) -> C {
        self * &o.inv()
    }
}

/// `Σ cᵢ xⁱ` at `x` (coefficients ascending, exact doubles).
pub fn eval(c: &[f64], x: &C) -> C {
    c.iter()
        .rev()
        .fold(C::zero(), |acc, &ci| &(&acc * x) + &C::real(M::f(ci)))
}

/// `num(q)/den(q)` (ascending powers of q = z⁻¹) at `z = e^{jθ}`.
pub fn tf_at(num: &[f64], den: &[f64], theta: &M) -> C {
    let q = C::unit(&-theta);
    &eval(num, &q) / &eval(den, &q)
}

/// The roots of `Σ cᵢ xⁱ` (exact doubles) to full precision, by simultaneous
/// Newton–Aberth steps from `start` (any estimate of every root).
pub fn roots(c: &[f64], start: &[Complex64]) -> Vec<C> {
    let n = c.len() - 1;
    assert_eq!(start.len(), n);
    let dc: Vec<f64> = (1..=n).map(|i| c[i] * i as f64).collect();
    // A nudge off the estimates so that equal starting points separate.
    let mut z: Vec<C> = start
        .iter()
        .enumerate()
        .map(|(i, s)| C::f(*s + Complex64::from_polar(1e-9 * (1.0 + s.norm()), i as f64)))
        .collect();
    let tiny = M(BigFloat::from_f64(2f64.powi(-170), P));
    for _ in 0..400 {
        let mut biggest = M::zero();
        for i in 0..n {
            let p = eval(c, &z[i]);
            let dp = eval(&dc, &z[i]);
            let ratio = &p / &dp;
            let mut sum = C::zero();
            for j in 0..n {
                if j != i {
                    sum = &sum + &(&z[i] - &z[j]).inv();
                }
            }
            let step = &ratio / &(&C::one() - &(&ratio * &sum));
            let rel = &step.norm() / &z[i].norm().add_tiny();
            if rel.gt(&biggest) {
                biggest = rel;
            }
            z[i] = &z[i] - &step;
        }
        if !biggest.gt(&tiny) {
            break;
        }
    }
    z
}

impl M {
    fn add_tiny(&self) -> M {
        self + &M::f(1e-300)
    }
}

/// A square matrix at `P` bits, row-major.
#[derive(Debug, Clone)]
pub struct Mat {
    pub n: usize,
    pub a: Vec<M>,
}

impl Mat {
    pub fn zeros(n: usize) -> Mat {
        Mat {
            n,
            a: vec![M::zero(); n * n],
        }
    }

    pub fn identity(n: usize) -> Mat {
        let mut m = Mat::zeros(n);
        for i in 0..n {
            m.a[i * n + i] = M::one();
        }
        m
    }

    pub fn at(&self, i: usize, j: usize) -> &M {
        &self.a[i * self.n + j]
    }

    pub fn mul(&self, o: &Mat) -> Mat {
        let n = self.n;
        let mut out = Mat::zeros(n);
        for i in 0..n {
            for j in 0..n {
                let mut s = M::zero();
                for k in 0..n {
                    s = &s + &(self.at(i, k) * o.at(k, j));
                }
                out.a[i * n + j] = s;
            }
        }
        out
    }

    fn scale(&self, k: &M) -> Mat {
        Mat {
            n: self.n,
            a: self.a.iter().map(|x| x * k).collect(),
        }
    }

    fn add(&self, o: &Mat) -> Mat {
        Mat {
            n: self.n,
            a: self.a.iter().zip(&o.a).map(|(x, y)| x + y).collect(),
        }
    }

    fn max_abs(&self) -> f64 {
        self.a.iter().map(|x| x.to_f64().abs()).fold(0.0, f64::max)
    }

    /// `e^self` by scaling, 60 Taylor terms and squaring.
    pub fn exp(&self) -> Mat {
        let norm = self.max_abs() * self.n as f64;
        let sq = if norm > 0.25 {
            (norm / 0.25).log2().ceil() as i32
        } else {
            0
        };
        let m = self.scale(&M::f(2f64.powi(-sq)));
        let mut sum = Mat::identity(self.n);
        let mut term = Mat::identity(self.n);
        for k in 1..60 {
            // 1/k at full precision (as a double it would round the series to 1e-17).
            term = term.mul(&m).scale(&(&M::one() / &M::f(k as f64)));
            sum = sum.add(&term);
        }
        for _ in 0..sq {
            sum = sum.mul(&sum);
        }
        sum
    }
}

/// A continuous state space `(A, B, C)` (doubles, exact) discretized by ZOH at `t`:
/// `(Φ, Γ)` at full precision.
pub fn zoh(a: &[Vec<f64>], b: &[f64], t: f64) -> (Mat, Vec<M>) {
    let n = a.len();
    let mut m = Mat::zeros(n + 1);
    let tt = M::f(t);
    for i in 0..n {
        for j in 0..n {
            m.a[i * (n + 1) + j] = &M::f(a[i][j]) * &tt;
        }
        m.a[i * (n + 1) + n] = &M::f(b[i]) * &tt;
    }
    let e = m.exp();
    let mut phi = Mat::zeros(n);
    for i in 0..n {
        for j in 0..n {
            phi.a[i * n + j] = e.at(i, j).clone();
        }
    }
    let gamma = (0..n).map(|i| e.at(i, n).clone()).collect();
    (phi, gamma)
}

/// `c (zI − Φ)⁻¹ Γ + d` at `z`, by Gaussian elimination with partial pivoting.
pub fn ss_at(phi: &Mat, gamma: &[M], c: &[f64], d: f64, z: &C) -> C {
    let n = phi.n;
    let mut a: Vec<Vec<C>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let p = C::real(-phi.at(i, j));
                    if i == j { &p + z } else { p }
                })
                .collect()
        })
        .collect();
    let mut x: Vec<C> = gamma.iter().map(|g| C::real(g.clone())).collect();
    for k in 0..n {
        let piv = (k..n)
            .max_by(|&i, &j| a[i][k].norm().to_f64().total_cmp(&a[j][k].norm().to_f64()))
            .unwrap_or(k);
        a.swap(k, piv);
        x.swap(k, piv);
        for i in k + 1..n {
            let f = &a[i][k] / &a[k][k];
            for j in k..n {
                let v = &a[i][j] - &(&f * &a[k][j]);
                a[i][j] = v;
            }
            let v = &x[i] - &(&f * &x[k]);
            x[i] = v;
        }
    }
    for k in (0..n).rev() {
        let mut s = x[k].clone();
        for j in k + 1..n {
            s = &s - &(&a[k][j] * &x[j]);
        }
        x[k] = &s / &a[k][k];
    }
    (0..n).fold(C::real(M::f(d)), |acc, i| {
        &acc + &(&C::real(M::f(c[i])) * &x[i])
    })
}

/// The loop `y = P u, u = C(r − y) + u_ff` as direct-form difference equations at full
/// precision: plant `num/den` with `num[0] = 0` (a delay), compensator `cn/cd`, every
/// coefficient an exact double (ascending powers of q). Returns `y`.
pub fn simulate_loop(
    (pn, pd): (&[f64], &[f64]),
    (cn, cd): (&[f64], &[f64]),
    r: &[f64],
    u_ff: &[f64],
) -> Vec<f64> {
    let n = r.len();
    let norm = |c: &[f64], d0: f64| -> Vec<M> { c.iter().map(|&x| &M::f(x) / &M::f(d0)).collect() };
    let (pn, pd) = (norm(pn, pd[0]), norm(pd, pd[0]));
    let (cn, cd) = (norm(cn, cd[0]), norm(cd, cd[0]));
    let (mut u, mut y, mut e, mut uc) = (
        vec![M::zero(); n],
        vec![M::zero(); n],
        vec![M::zero(); n],
        vec![M::zero(); n],
    );
    let conv = |c: &[M], x: &[M], k: usize, from: usize| {
        let mut s = M::zero();
        for (i, ci) in c.iter().enumerate().skip(from) {
            if i > k {
                break;
            }
            s = &s + &(ci * &x[k - i]);
        }
        s
    };
    for k in 0..n {
        y[k] = &conv(&pn, &u, k, 1) - &conv(&pd, &y, k, 1);
        e[k] = &M::f(r[k]) - &y[k];
        uc[k] = &conv(&cn, &e, k, 0) - &conv(&cd, &uc, k, 1);
        u[k] = &uc[k] + &M::f(u_ff[k]);
    }
    y.iter().map(M::to_f64).collect()
}

/// Real polynomials at full precision, ascending powers.
pub fn poly_mul(a: &[M], b: &[M]) -> Vec<M> {
    let mut c = vec![M::zero(); a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] = &c[i + j] + &(x * y);
        }
    }
    c
}

/// Sum of real polynomials at full precision, ascending powers.
pub fn poly_add(a: &[M], b: &[M]) -> Vec<M> {
    (0..a.len().max(b.len()))
        .map(|i| match (a.get(i), b.get(i)) {
            (Some(x), Some(y)) => x + y,
            (Some(x), None) | (None, Some(x)) => x.clone(),
            (None, None) => M::zero(),
        })
        .collect()
}

/// `Π (1 − rᵢ q)` for z-plane roots `rᵢ` given with their conjugates (real parts kept).
pub fn from_reciprocal_roots(roots: &[C]) -> Vec<M> {
    let mut p = vec![C::one()];
    for r in roots {
        let mut next = vec![C::zero(); p.len() + 1];
        for (i, c) in p.iter().enumerate() {
            next[i] = &next[i] + c;
            next[i + 1] = &next[i + 1] - &(c * r);
        }
        p = next;
    }
    p.into_iter().map(|c| c.re).collect()
}

/// `num(q)/den(q)` applied to `x` from rest (direct form, `den[0] ≠ 0`).
pub fn filter(num: &[M], den: &[M], x: &[M]) -> Vec<M> {
    let mut y: Vec<M> = Vec::with_capacity(x.len());
    for k in 0..x.len() {
        let mut s = M::zero();
        for (i, b) in num.iter().enumerate().take(k + 1) {
            s = &s + &(b * &x[k - i]);
        }
        for (i, a) in den.iter().enumerate().skip(1).take(k) {
            s = &s - &(a * &y[k - i]);
        }
        y.push(&s / &den[0]);
    }
    y
}

pub fn to_m(x: &[f64]) -> Vec<M> {
    x.iter().map(|&v| M::f(v)).collect()
}

/// The ZPETC seek inputs `(r, u_ff)` of PI and CLI for `yd`, computed at full precision
/// from a plant given by exact double coefficients `(num, den)` (ascending powers of q,
/// leading zeros of `num` its delay) and a compensator `(cn, cd)`, the plant's zeros
/// found at full precision from `zero_estimates` (one per zero) and partitioned at
/// radius `rho`. Returns `[(r, u_ff) PI, (r, u_ff) CLI]`, and `n + d`.
pub fn zpetc_inputs(
    (num, den): (&[f64], &[f64]),
    (cn, cd): (&[f64], &[f64]),
    zero_estimates: &[Complex64],
    rho: f64,
    yd: &[f64],
) -> ([(Vec<f64>, Vec<f64>); 2], usize) {
    let d = num.iter().take_while(|&&x| x == 0.0).count();
    let b = &num[d..];
    // Zeros in z: roots of b reversed.
    let mut rev = b.to_vec();
    rev.reverse();
    let zeros = roots(&rev, zero_estimates);
    let (unv, inv): (Vec<C>, Vec<C>) = zeros.into_iter().partition(|z| z.norm().to_f64() >= rho);
    let n = unv.len();
    let bu = from_reciprocal_roots(&unv);
    let mut bu_star = bu.clone();
    bu_star.reverse();
    let bu1 = bu.iter().fold(M::zero(), |s, c| &s + c);
    let k = M::f(b[0]);
    let bc: Vec<M> = from_reciprocal_roots(&inv).iter().map(|c| c * &k).collect();
    let a = to_m(den);
    let bu1sq = &bu1 * &bu1;
    // G† = A·Bu*/(Bc·Bu(1)²); G·G† = q^d Bu Bu*/Bu(1)².
    let gdag_num = poly_mul(&a, &bu_star);
    let gdag_den: Vec<M> = bc.iter().map(|c| c * &bu1sq).collect();
    let ydm = to_m(yd);
    let uff = filter(&gdag_num, &gdag_den, &ydm);
    let delay = n + d;
    let shifted: Vec<f64> = (0..yd.len())
        .map(|k| if k >= delay { yd[k - delay] } else { 0.0 })
        .collect();
    // CLI from the general form: ZPETC applied to the closed loop itself,
    // HCLo = q^d·B·Cn / (A·Cd + q^d·B·Cn) with the same uninvertible zeros Bu (the
    // compensator's are invertible), so HCLo† = (A·Cd + q^d·B·Cn)·Bu* / (Bc·Cn·Bu(1)²),
    // not the core's shortcut C⁻¹·G† + G·G† (equal to it in exact arithmetic).
    let mut qd_b = vec![M::zero(); d];
    qd_b.extend(to_m(b));
    let d_cl = poly_add(&poly_mul(&a, &to_m(cd)), &poly_mul(&qd_b, &to_m(cn)));
    let hcl_num = poly_mul(&d_cl, &bu_star);
    let hcl_den: Vec<M> = poly_mul(&bc, &to_m(cn))
        .iter()
        .map(|c| c * &bu1sq)
        .collect();
    let r_cli: Vec<f64> = filter(&hcl_num, &hcl_den, &ydm)
        .iter()
        .map(M::to_f64)
        .collect();
    let uff: Vec<f64> = uff.iter().map(M::to_f64).collect();
    ([(shifted, uff), (r_cli, vec![0.0; yd.len()])], delay)
}
