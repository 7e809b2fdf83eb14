//! The two feedforward architectures of the paper, designed once from the nominal model.
//!
//! | | `u_ff` | `r` |
//! |---|---|---|
//! | PI (eq. 1)  | `Po† · yd` | `q^(n+d) · yd` |
//! | CLI (eq. 2) | `0` | `HCLo† · yd` |
//!
//! The CLI filter is built in its well-conditioned form (C minimum phase, no delay):
//!
//! ```text
//! HCLo† = C⁻¹ · Po†  +  Po · Po†        (= C⁻¹·Po† + q^d·Bu·Bu*/Bu(1)² for ZPETC)
//! ```
//!
//! so that `HCLo · HCLo† = Po · Po†` exactly: CLI's `r` is the PI feedforward through
//! `C⁻¹`, plus the output the inverse expects. The multiplied-out form
//! ([`Design::cli_filter_multiplied_out`]) is kept only to test this one against.

use num_complex::Complex64;

use super::{Arch, Inverse, Method, Partition};
use crate::{
    error::{Error, Result},
    lti::{Filter, RealizedFilter, Tf, Zpk, ss::feedback_poles},
};

/// Poles within this distance of the unit circle count as unstable.
pub const STABILITY_TOL: f64 = 1e-9;
/// Compensator zeros within this distance of the unit circle count as on it.
pub const COMPENSATOR_ZERO_TOL: f64 = 1e-9;

/// Options of the inverse design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignOptions {
    /// Plant zeros with `|z| ≥ ρ` are not inverted.
    pub uninvertible_radius: f64,
    /// The stable inversion method.
    pub method: Method,
}

impl Default for DesignOptions {
    fn default() -> Self {
        Self {
            uninvertible_radius: super::DEFAULT_UNINVERTIBLE_RADIUS,
            method: Method::Zpetc,
        }
    }
}

/// Both feedforward designs for a nominal plant `Po` and compensator `C` — or, for a
/// bench that runs feedforward alone and names no compensator, PI's `Po†` alone
/// ([`Design::feedforward_alone`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    nominal: Zpk,
    inverse: Inverse,
    options: DesignOptions,
    pi_ff: RealizedFilter,
    residual: RealizedFilter,
    /// The loop's part: `C`, `C⁻¹·Po†` and `HCLo`'s poles (`None` without a loop).
    closed: Option<Closed>,
}

/// What the compensator adds to a design.
#[derive(Debug, Clone, PartialEq)]
struct Closed {
    compensator: Zpk,
    cli_ff: Filter,
    cli_ff_realized: RealizedFilter,
    nominal_loop_poles: Vec<Complex64>,
}

impl Design {
    /// Design PI and CLI for `Po` and `C`.
    ///
    /// Errors: a compensator with a delay or with a zero on or outside the unit circle,
    /// an unstable nominal closed loop, or `Bu(1) = 0`.
    pub fn new(nominal: &Zpk, compensator: &Zpk, options: DesignOptions) -> Result<Self> {
        check_compensator(compensator)?;
        let mut design = Self::feedforward_alone(nominal, options)?;
        let nominal_loop_poles = feedback_poles(nominal, compensator)?;
        if let Some(p) = nominal_loop_poles
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .filter(|p| p.norm() >= 1.0 - STABILITY_TOL)
        {
            return Err(Error::UnstableNominalLoop {
                pole: p,
                radius: p.norm(),
            });
        }
        let c_inv = compensator.inverse().ok_or(Error::DelayedCompensator {
            delay: compensator.delay,
        })?;
        let cli_ff = design.inverse.filter.series(&c_inv);
        design.closed = Some(Closed {
            compensator: compensator.clone(),
            cli_ff_realized: cli_ff.realize(),
            cli_ff,
            nominal_loop_poles,
        });
        Ok(design)
    }

    /// PI's plant inverse `Po†` alone, for seeks that run feedforward alone on a bench
    /// without a compensator (`u = u_ff = Po†·yd`). It has no loop: CLI, which shapes
    /// only `r`, has nothing to drive, and what needs `C` says so
    /// ([`Design::compensator_for`]).
    ///
    /// Errors: a zero gain, or `Bu(1) = 0`.
    pub fn feedforward_alone(nominal: &Zpk, options: DesignOptions) -> Result<Self> {
        if nominal.gain == 0.0 {
            return Err(Error::ZeroPolynomial {
                what: "the nominal plant's numerator".into(),
            });
        }
        let partition = Partition::of(nominal, options.uninvertible_radius);
        let inverse = options
            .method
            .invert(nominal, &partition, "the nominal plant")?;
        Ok(Self {
            nominal: nominal.clone(),
            pi_ff: inverse.filter.realize(),
            residual: inverse.residual.realize(),
            inverse,
            options,
            closed: None,
        })
    }

    /// The same plant and compensator inverted by another method.
    pub fn with_method(&self, method: Method) -> Result<Self> {
        let options = DesignOptions {
            method,
            ..self.options
        };
        match self.compensator() {
            Some(c) => Design::new(&self.nominal, c, options),
            None => Design::feedforward_alone(&self.nominal, options),
        }
    }

    /// The same compensator and options on another nominal plant.
    pub fn on(&self, nominal: &Zpk) -> Result<Self> {
        match self.compensator() {
            Some(c) => Design::new(nominal, c, self.options),
            None => Design::feedforward_alone(nominal, self.options),
        }
    }

    /// The nominal plant `Po`.
    pub fn nominal(&self) -> &Zpk {
        &self.nominal
    }

    /// The compensator `C` (`None`: the design has no loop).
    pub fn compensator(&self) -> Option<&Zpk> {
        self.closed.as_ref().map(|c| &c.compensator)
    }

    /// The compensator `C`, for `what` (`simulating the loop`), which needs it.
    ///
    /// Errors: the design has no loop ([`Error::NoLoop`], naming `what`).
    pub fn compensator_for(&self, what: &str) -> Result<&Zpk> {
        self.compensator()
            .ok_or_else(|| Error::NoLoop { what: what.into() })
    }

    /// Whether the design has a loop (a compensator).
    pub fn has_loop(&self) -> bool {
        self.closed.is_some()
    }

    /// `Po†` with its method, partition, preview and residual `Po·Po†`.
    pub fn inverse(&self) -> &Inverse {
        &self.inverse
    }

    /// The inversion method as asked for (a series method's length may be `None`: the
    /// default from the accuracy). [`Design::inverse`]'s method has the length chosen.
    pub fn method(&self) -> Method {
        self.options.method
    }

    /// The method as a user reads it: `ZPETC`, `series N=16`, and for a length chosen
    /// from the accuracy, `series N=173 (auto)`.
    pub fn method_label(&self) -> String {
        let auto = matches!(
            self.options.method,
            Method::TruncatedSeries { terms: None } | Method::Preview { samples: None }
        );
        let name = self.inverse.name();
        if auto { format!("{name} (auto)") } else { name }
    }

    /// What the design's own numbers say a user should know: an explicit series or
    /// preview length whose guaranteed tracking error is above the accuracy the default
    /// meets (with the length that would meet it).
    pub fn warnings(&self) -> Vec<String> {
        use super::methods::{SERIES_ACCURACY, default_preview_samples, default_series_terms};
        let zeros = &self.inverse.partition.uninvertible;
        let default = match self.options.method {
            Method::TruncatedSeries { terms: Some(_) } => default_series_terms(zeros).0,
            Method::Preview { samples: Some(_) } => default_preview_samples(zeros).0,
            _ => return Vec::new(),
        };
        let Some(bound) = self.inverse.error_bound() else {
            return Vec::new();
        };
        if bound <= SERIES_ACCURACY {
            return Vec::new();
        }
        vec![format!(
            "inversion: {} leaves G·G† up to {:.1} % from a pure delay (its guaranteed \
             bound: {:.1} %); the default length, {default}, keeps it within {} %",
            self.inverse.name(),
            100.0 * self.inverse.tracking_error(),
            100.0 * bound,
            crate::error::Short(100.0 * SERIES_ACCURACY)
        )]
    }

    /// `C⁻¹ · Po†`, the IIR part of `HCLo†` (`None` without a loop).
    pub fn cli_ff(&self) -> Option<&Filter> {
        self.closed.as_ref().map(|c| &c.cli_ff)
    }

    /// Poles of the nominal closed loop `HCLo` (none without a loop).
    pub fn nominal_loop_poles(&self) -> &[Complex64] {
        self.closed
            .as_ref()
            .map_or(&[], |c| c.nominal_loop_poles.as_slice())
    }

    /// The options it was designed with.
    pub fn options(&self) -> DesignOptions {
        self.options
    }

    /// `n = deg Bu`.
    pub fn n(&self) -> usize {
        self.inverse.partition.n()
    }

    /// `d`, the nominal plant's delay.
    pub fn d(&self) -> usize {
        self.inverse.partition.d()
    }

    /// The preview (wait before the seek moves), `n + d` for ZPETC.
    pub fn preview(&self) -> usize {
        self.inverse.preview
    }

    /// The zero partition of `Po`.
    pub fn partition(&self) -> &Partition {
        &self.inverse.partition
    }

    /// Poles of the feedforward filter of `arch` (PI: `Po†`; CLI: `HCLo†`, without a
    /// loop its `Po·Po†` term alone).
    pub fn feedforward_poles(&self, arch: Arch) -> Vec<Complex64> {
        match arch {
            Arch::Pi => self.inverse.filter.poles().to_vec(),
            Arch::Cli => {
                let mut p = self.cli_ff().map_or(Vec::new(), |f| f.poles().to_vec());
                p.extend_from_slice(self.inverse.residual.poles());
                p
            }
        }
    }

    /// The exogenous inputs `(r, u_ff)` of a seek along `yd` (all three the same length).
    /// `scratch` is reused storage. Without a loop CLI's `r` is its `Po·Po†·yd` term
    /// alone (`C⁻¹` is undefined) and its `u_ff` zero: it drives nothing.
    pub fn feedforward(
        &self,
        arch: Arch,
        yd: &[f64],
        r: &mut [f64],
        u_ff: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        match arch {
            Arch::Pi => {
                self.pi_ff.filter_into(yd, u_ff, scratch);
                let p = self.preview().min(yd.len());
                r[..p].fill(0.0);
                r[p..].copy_from_slice(&yd[..yd.len() - p]);
            }
            Arch::Cli => {
                u_ff.fill(0.0);
                // r = C⁻¹·Po†·yd + Po·Po†·yd; u_ff doubles as storage for the second term.
                match &self.closed {
                    Some(c) => c.cli_ff_realized.filter_into(yd, r, scratch),
                    None => r.fill(0.0),
                }
                self.residual.filter_into(yd, u_ff, scratch);
                for (a, b) in r.iter_mut().zip(u_ff.iter_mut()) {
                    *a += *b;
                    *b = 0.0;
                }
            }
        }
    }

    /// `yd → y` frequency response of `arch` with the true plant `p`, with the preview's
    /// linear phase removed (the paper's Figs. 10, 13), at frequencies `hz`.
    pub fn tracking_response(&self, arch: Arch, p: &Zpk, hz: &[f64], fs: f64) -> Vec<Complex64> {
        let n = self.preview() as u32;
        hz.iter()
            .map(|&f| {
                let z = Complex64::from_polar(1.0, std::f64::consts::TAU * f / fs);
                self.tracking_at(arch, p, z) * z.powu(n)
            })
            .collect()
    }

    /// `G(z) = y/yd` of `arch` with the true plant `p`, at any `z` off its poles.
    /// Without a loop `y = P·u_ff`: PI's `P·Po†`, CLI's zero.
    pub fn tracking_at(&self, arch: Arch, p: &Zpk, z: Complex64) -> Complex64 {
        let n = self.preview() as u32;
        let pz = p.eval_z(z);
        let Some(closed) = &self.closed else {
            return match arch {
                Arch::Pi => pz * self.inverse.filter.eval_z(z),
                Arch::Cli => Complex64::new(0.0, 0.0),
            };
        };
        let cz = closed.compensator.eval_z(z);
        let hcl = pz * cz / (1.0 + pz * cz);
        let pdag = self.inverse.filter.eval_z(z);
        match arch {
            // y/yd = HCL · (q^(n+d) + C⁻¹ Po†)
            Arch::Pi => hcl * (z.powu(n).inv() + pdag / cz),
            // y/yd = HCL · HCLo†,  HCLo† = C⁻¹ Po† + Po Po†
            Arch::Cli => hcl * (pdag / cz + self.inverse.residual.eval_z(z)),
        }
    }

    /// `(A, B)` with `y/yd = HCL·A + P/(1 + PC)·B` (and `u/yd = C/(1 + PC)·A +
    /// 1/(1 + PC)·B`) for `arch`, the form [`Design::tracking_at`] evaluates: PI's
    /// `A = q^n` (the preview) and `B = Po†`; CLI's `A = Po·Po†` and `B = Po†` (its
    /// `C⁻¹` cancels against the loop's `C`).
    pub fn tracking_parts(&self, arch: Arch) -> (std::borrow::Cow<'_, Filter>, &Filter) {
        let b = &self.inverse.filter;
        match arch {
            Arch::Pi => (
                std::borrow::Cow::Owned(Filter {
                    zpk: Zpk::gain_only(1.0),
                    fir: crate::lti::Poly::monomial(self.preview()),
                }),
                b,
            ),
            Arch::Cli => (std::borrow::Cow::Borrowed(&self.inverse.residual), b),
        }
    }

    /// `HCLo†` in the general, multiplied-out ZPETC form
    /// `(A·CD + q^d·B·CN)·Bu* / (Bc·CN·Bu(1)²)`, for cross-checking the well-conditioned
    /// form. Do not simulate with it at high sample rates.
    ///
    /// Errors: the design has no loop.
    pub fn cli_filter_multiplied_out(&self) -> Result<Tf> {
        let part = self.partition();
        let a = self.nominal.den_poly();
        let b = self.nominal.num_poly();
        let c = self.compensator_for("the closed-loop inverse")?;
        let cn = c.num_poly();
        let cd = c.den_poly();
        let char_poly = &(&a * &cd) + &(&b * &cn).shift(self.d());
        let bu1 = part.bu_at_one();
        let num = &char_poly * &part.bu_star();
        let den = (&part.bc() * &cn).scale(bu1 * bu1);
        Ok(Tf::from_parts(num, den, 0))
    }
}

fn check_compensator(c: &Zpk) -> Result<()> {
    if c.delay != 0 {
        return Err(Error::DelayedCompensator { delay: c.delay });
    }
    if c.gain == 0.0 {
        return Err(Error::ZeroPolynomial {
            what: "the compensator's numerator".into(),
        });
    }
    if let Some(z) = c
        .zeros
        .iter()
        .copied()
        .filter(|z| z.norm() >= 1.0 - COMPENSATOR_ZERO_TOL)
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
    {
        return Err(Error::NonMinimumPhaseCompensator {
            zero: z,
            radius: z.norm(),
        });
    }
    Ok(())
}
