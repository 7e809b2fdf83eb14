//! Typed errors of the simulation core. Every variant says, in plain words, what is wrong
//! with the model and why the computation cannot go on.

use num_complex::Complex64;
use thiserror::Error;

/// A z-plane point in words: `0.7010 ± 1.7268j` for a conjugate pair, `1.2` for a real
/// point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZFmt(pub Complex64);

impl std::fmt::Display for ZFmt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let z = self.0;
        if z.im == 0.0 {
            write!(f, "{}", Num(z.re, 6))
        } else {
            write!(f, "{} ± {}j", Num(z.re, 6), Num(z.im.abs(), 6))
        }
    }
}

/// A number in words: `.1` decimals in the ordinary range, scientific notation outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64, pub usize);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (x, p) = (self.0, self.1);
        if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
            write!(f, "{x:.p$}")
        } else {
            write!(f, "{x:.6e}")
        }
    }
}

/// A number in the shortest form that reads back to the same `f64`, with an exponent
/// outside the ordinary range (`1.5`, `0`, `1e300`, `5e-324`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 {
            f.write_str("0")
        } else if (1e-4..1e6).contains(&x.abs()) || !x.is_finite() {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// `x` rounded up to two significant digits (`1.2008e13` → `1.3e13`).
fn round_up(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(x.log10().floor() as i32 - 1);
    (x / scale).ceil() * scale
}

impl Error {
    /// The budget a refused run needs (its estimate rounded up to two significant
    /// digits), for front ends that can offer to raise it.
    pub fn budget_needed(&self) -> Option<f64> {
        match self {
            Error::OverBudget { work, .. } => Some(round_up(*work)),
            _ => None,
        }
    }
}

/// Result alias of the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can go wrong in the LTI, inversion and seek layers.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A polynomial with no coefficients at all.
    #[error("{what} is an empty polynomial: it needs at least one coefficient")]
    EmptyPolynomial {
        /// Which polynomial.
        what: String,
    },
    /// A polynomial whose coefficients are all zero.
    #[error("{what} is all zeros")]
    ZeroPolynomial {
        /// Which polynomial.
        what: String,
    },
    /// NaN or infinity in a coefficient or parameter.
    #[error("{what} is not a finite number ({value})")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// `den[0] = 0`: the model has a pure advance and cannot be simulated causally.
    #[error(
        "{what} is improper: its denominator's constant term (den[0], the coefficient of z⁰) \
         is zero, which is a pure advance; a causal model needs den[0] ≠ 0"
    )]
    Improper {
        /// Which model.
        what: String,
    },
    /// A zero at z = 1 among the uninvertible zeros makes `Bu(1) = 0`.
    #[error(
        "{what} has a zero at z = 1 among its uninvertible zeros, so Bu(1) = 0 and the \
         inverse ({method}) is undefined: a plant that differentiates cannot be made to \
         track a step"
    )]
    ZeroAtOne {
        /// Which model.
        what: String,
        /// The inversion method.
        method: String,
    },
    /// A bench that runs its seeks feedforward alone and names no compensator was asked
    /// for what needs its loop.
    #[error(
        "this bench has no loop: it runs its seeks feedforward alone (feedback: false) \
         and names no compensator, and {what} needs one"
    )]
    NoLoop {
        /// What needs the loop (`simulating the loop`).
        what: String,
    },
    /// The nominal closed loop `HCLo` has a pole on or outside the unit circle.
    #[error(
        "the nominal closed loop is unstable: pole at z = {} (|z| = {}); \
         the compensator does not stabilize the nominal plant", ZFmt(*pole), Num(*radius, 9)
    )]
    UnstableNominalLoop {
        /// The offending pole.
        pole: Complex64,
        /// Its radius.
        radius: f64,
    },
    /// A compensator zero on or outside the unit circle.
    #[error(
        "the compensator has a zero at z = {} (|z| = {}), on or outside the unit \
         circle: it must be minimum phase, because the closed-loop inverse inverts its zeros",
        ZFmt(*zero), Num(*radius, 6)
    )]
    NonMinimumPhaseCompensator {
        /// The offending zero.
        zero: Complex64,
        /// Its radius.
        radius: f64,
    },
    /// A compensator with a pure delay.
    #[error(
        "the compensator has a delay of {delay} sample(s) (num[0] = 0): it must have none, \
         because the closed-loop inverse divides by it"
    )]
    DelayedCompensator {
        /// Delay in samples.
        delay: usize,
    },
    /// An inversion method that is undefined for this model.
    #[error("{method} is undefined for {what}: {why}")]
    MethodUndefined {
        /// The method.
        method: String,
        /// Which model.
        what: String,
        /// Why.
        why: String,
    },
    /// A parameter outside its meaningful range.
    #[error("{what} must be {expected}, but is {}", Short(*value))]
    OutOfRange {
        /// Which parameter.
        what: String,
        /// What it must be.
        expected: String,
        /// What it is.
        value: f64,
    },
    /// A value that breaks a rule of the bench (a duplicate name, an empty list).
    #[error("{what}: {why}")]
    Invalid {
        /// What is wrong.
        what: String,
        /// Why, in plain words.
        why: String,
    },
    /// A run whose estimated work is above the budget.
    #[error(
        "{what} would take about {work:.2e} multiply-adds ({members} members × \
         {per_member:.2e} each, estimated from the first ones), above the budget of \
         {budget:.2e}; ask for fewer members, or raise the budget to {}",
        Short(round_up(*work))
    )]
    OverBudget {
        /// What would run.
        what: String,
        /// Members asked for.
        members: usize,
        /// Estimated work of one member.
        per_member: f64,
        /// Estimated work in all.
        work: f64,
        /// The budget.
        budget: f64,
    },
    /// A numerical computation that did not converge.
    #[error("{what} did not converge")]
    NoConvergence {
        /// Which computation.
        what: String,
    },
    /// An error an earlier run recorded (a population shard), its words kept.
    #[error("{0}")]
    Recorded(String),
}
