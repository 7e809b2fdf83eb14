//! Linear time-invariant models in discrete time: polynomials in `q = z⁻¹`, transfer
//! functions (polynomial and factored), their realizations, continuous modal models with
//! ZOH discretization, frequency responses and stability margins.

pub mod continuous;
pub mod dd;
pub mod eigen;
pub mod filter;
pub mod intersample;
pub mod margins;
pub mod modal;
pub mod poly;
pub mod refine;
pub mod roots;
pub mod sampled;
pub mod sections;
pub mod ss;
pub mod tf;
pub mod zoh;
pub mod zpk;

pub use continuous::ContinuousZpk;
pub use filter::{Filter, RealizedFilter};
pub use intersample::Intersample;
pub use margins::{Crossing, Endpoint, Margins, Modulus, margins};
pub use modal::{ModalModel, ModalTerm};
pub use poly::Poly;
pub use sampled::{Augmented, SampledSs};
pub use sections::{Section, Sections};
pub use ss::Ss;
pub use tf::Tf;
pub use zpk::Zpk;

pub use num_complex::Complex64;

/// Logarithmically spaced frequencies from `lo` to `hi` Hz (inclusive), `n ≥ 2` points.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    let n = n.max(2);
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}
