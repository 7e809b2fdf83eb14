//! The members' plant inputs in a basis of their mean and leading directions of
//! scatter, and each member's place in it.

use nalgebra::{DMatrix, SymmetricEigen};

use super::{PlantInput, RANK};

/// The members' scatter in few directions, and each member's place in it.
pub(super) struct Basis {
    /// Samples covered.
    pub(super) len: usize,
    pub(super) mean: Vec<f64>,
    pub(super) vectors: Vec<Vec<f64>>,
    /// Leading samples equal, bit for bit, on every member fitted.
    pub(super) common: usize,
    /// Those samples.
    pub(super) common_samples: Vec<f64>,
    /// The largest `|U|` of a fitted member: the scale of the sums' rounding.
    pub(super) scale: f64,
    /// The least and largest first coefficient `c_m1` of the fitted members.
    pub(super) first_range: Option<(f64, f64)>,
    /// Per member, what its bound reads (kept together, so the bounds of a point read
    /// the members in one sweep); `None` for a member not fitted (no input, or not
    /// finite).
    pub(super) fits: Vec<Option<Fit>>,
}

/// A member's place in the basis.
pub(super) struct Fit {
    /// `c_mr`, zero for a direction the basis lacks.
    pub(super) coefficients: [f64; RANK],
    /// `ρ_m`.
    pub(super) residual: f64,
    /// `U(∞)` as the peak scan takes it.
    pub(super) final_value: f64,
    /// Its envelope over the basis's samples within the horizon.
    pub(super) envelope: Vec<f64>,
}

impl Basis {
    /// The basis of the finite inputs over `len` samples (each past its horizon held at
    /// its final value).
    pub(super) fn new(inputs: &[Option<&PlantInput>], len: usize) -> Self {
        let fitted: Vec<usize> = (0..inputs.len())
            .filter(|&i| {
                inputs[i].is_some_and(|p| {
                    !p.unit.is_empty()
                        && p.final_value.is_finite()
                        && p.unit.iter().all(|v| v.is_finite())
                })
            })
            .collect();
        let row = |i: usize| -> Vec<f64> {
            let Some(p) = inputs[i] else {
                return Vec::new();
            };
            (0..len)
                .map(|j| p.unit.get(j).copied().unwrap_or(p.final_value))
                .collect()
        };
        let rows: Vec<Vec<f64>> = fitted.iter().map(|&i| row(i)).collect();
        let mut fits: Vec<Option<Fit>> = (0..inputs.len()).map(|_| None).collect();
        let Some(first) = rows.first() else {
            return Self {
                len,
                mean: vec![0.0; len],
                vectors: Vec::new(),
                common: 0,
                common_samples: Vec::new(),
                scale: 0.0,
                first_range: None,
                fits,
            };
        };
        let shortest = fitted
            .iter()
            .filter_map(|&i| inputs[i].map(|p| p.unit.len()))
            .min()
            .unwrap_or(0);
        let common = (0..shortest.min(len))
            .take_while(|&j| rows.iter().all(|r| r[j].to_bits() == first[j].to_bits()))
            .count();
        let common_samples = first[..common].to_vec();
        let count = rows.len() as f64;
        let mean: Vec<f64> = (0..len)
            .map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / count)
            .collect();
        let scatter = DMatrix::from_fn(rows.len(), len, |m, j| rows[m][j] - mean[j]);
        let gram = scatter.transpose() * &scatter;
        let eigen = SymmetricEigen::new(gram);
        let mut order: Vec<usize> = (0..len).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let vectors: Vec<Vec<f64>> = order
            .iter()
            .take(RANK.min(rows.len()))
            .map(|&c| eigen.eigenvectors.column(c).iter().copied().collect())
            .collect();
        let mut scale = 0.0_f64;
        for (&i, r) in fitted.iter().zip(&rows) {
            let Some(p) = inputs[i] else { continue };
            let d: Vec<f64> = r.iter().zip(&mean).map(|(x, m)| x - m).collect();
            let coefficients: [f64; RANK] = std::array::from_fn(|c| {
                vectors
                    .get(c)
                    .map_or(0.0, |v| v.iter().zip(&d).map(|(a, b)| a * b).sum())
            });
            // ρ over the simulated samples only: past the horizon the tail bound serves.
            let residual = (0..p.unit.len().min(len))
                .map(|j| {
                    let fit: f64 = vectors
                        .iter()
                        .zip(&coefficients)
                        .map(|(v, c)| c * v[j])
                        .sum();
                    (d[j] - fit).abs()
                })
                .fold(0.0_f64, f64::max);
            scale = p
                .unit
                .iter()
                .fold(scale.max(p.final_value.abs()), |m, v| m.max(v.abs()));
            // The samples its scan reads: the shorter of its input and envelope.
            let horizon = p.unit.len().min(p.envelope.len());
            fits[i] = Some(Fit {
                coefficients,
                residual,
                final_value: p.final_value,
                envelope: p.envelope[..horizon.min(len)].to_vec(),
            });
        }
        let first_range = fits.iter().flatten().fold(None, |r, f| {
            let c = f.coefficients[0];
            Some(r.map_or((c, c), |(lo, hi): (f64, f64)| (lo.min(c), hi.max(c))))
        });
        Self {
            len,
            mean,
            vectors,
            common,
            common_samples,
            scale,
            first_range,
            fits,
        }
    }
}
