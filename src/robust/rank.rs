//! The order of design points, and what a list of them yields: the optimum, the best of
//! each family and the Pareto front of the objective against peak `|u|`.

use super::{ArchDesign, DesignPoint};

/// The order of design points: within the limit first, then by objective (not settled
/// last), the other statistics in their tie-break order (p95 → mean → worst), peak `|u|`,
/// the longer sweep value (the least aggressive), the space's order.
fn rank(points: &[DesignPoint], i: usize, j: usize) -> std::cmp::Ordering {
    let (a, b) = (&points[i], &points[j]);
    let obj = |p: &DesignPoint| p.objective.unwrap_or(f64::INFINITY);
    let tie = |p: &DesignPoint, k: usize| p.tie_breaks[k].unwrap_or(f64::INFINITY);
    b.within_limit
        .cmp(&a.within_limit)
        .then(obj(a).total_cmp(&obj(b)))
        .then(tie(a, 0).total_cmp(&tie(b, 0)))
        .then(tie(a, 1).total_cmp(&tie(b, 1)))
        .then(a.peak_u.total_cmp(&b.peak_u))
        .then(b.value.total_cmp(&a.value))
        .then(i.cmp(&j))
}

/// The optimum, the best of each family and the Pareto front of a list of points.
pub(super) fn arch_design(points: Vec<DesignPoint>) -> ArchDesign {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| rank(&points, i, j));
    let optimum = order
        .first()
        .copied()
        .filter(|&i| points[i].within_limit && points[i].objective.is_some());
    let mut families: Vec<usize> = Vec::new();
    for &i in &order {
        let f = points[i].candidate.family();
        if points[i].objective.is_some()
            && !families.iter().any(|&j| points[j].candidate.family() == f)
        {
            families.push(i);
        }
    }
    // Pareto: by objective then peak; keep each point whose peak is below every earlier.
    let mut by_objective: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].objective.is_some())
        .collect();
    by_objective.sort_by(|&i, &j| {
        let (a, b) = (&points[i], &points[j]);
        a.objective
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.objective.unwrap_or(f64::INFINITY))
            .then(a.peak_u.total_cmp(&b.peak_u))
            .then(b.value.total_cmp(&a.value))
            .then(i.cmp(&j))
    });
    let mut pareto = Vec::new();
    let mut lowest = f64::INFINITY;
    for i in by_objective {
        if points[i].peak_u < lowest {
            lowest = points[i].peak_u;
            pareto.push(i);
        }
    }
    ArchDesign {
        points,
        optimum,
        families,
        pareto,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{seek::Profile, study::Objective};

    fn point(objective: Option<f64>, peak_u: f64, value: f64) -> DesignPoint {
        DesignPoint {
            candidate: Profile::BANG_BANG.into(),
            value,
            steps: None,
            objective,
            tie_breaks: [None, None],
            settled: 1,
            peak_u,
            peak_du: None,
            within_limit: peak_u <= 10.0,
        }
    }

    #[test]
    fn ties_in_the_objective_are_broken_by_the_next_statistics() {
        // Equal p95: the lower mean wins, whatever the peak |u| or td; equal mean too:
        // the lower worst.
        let with = |mean: f64, worst: f64, peak: f64, value: f64| DesignPoint {
            tie_breaks: [Some(mean), Some(worst)],
            ..point(Some(19.0), peak, value)
        };
        let d = arch_design(vec![with(12.5, 21.0, 1.0, 4.0), with(11.7, 22.0, 9.0, 1.0)]);
        assert_eq!(d.optimum, Some(1));
        let d = arch_design(vec![with(11.7, 22.0, 1.0, 4.0), with(11.7, 21.0, 9.0, 1.0)]);
        assert_eq!(d.optimum, Some(1));
        assert_eq!(
            Objective::Mean.tie_breaks().collect::<Vec<_>>(),
            [Objective::P95, Objective::Worst]
        );
    }

    #[test]
    fn the_optimum_respects_the_limit_and_the_front_is_non_dominated() {
        let points = vec![
            point(Some(9.0), 1.0, 8.0),
            point(Some(5.0), 20.0, 2.0), // best objective, over the limit
            point(Some(6.0), 4.0, 3.0),
            point(Some(6.0), 4.0, 4.0), // same, longer td: preferred
            point(Some(7.0), 5.0, 5.0), // dominated
            point(None, 0.5, 1.0),
        ];
        let d = arch_design(points);
        assert_eq!(d.optimum, Some(3));
        assert_eq!(d.pareto, vec![1, 3, 0]);
        for &i in &d.pareto {
            for (j, q) in d.points.iter().enumerate() {
                let p = &d.points[i];
                let better = q.objective.is_some()
                    && q.objective <= p.objective
                    && q.peak_u <= p.peak_u
                    && (q.objective < p.objective || q.peak_u < p.peak_u);
                assert!(!better, "{j} dominates {i}");
            }
        }
    }
}
