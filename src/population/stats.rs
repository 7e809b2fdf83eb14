//! Summaries of a population the way a design review reads them.

use crate::seek::SettleTime;

/// Summary of one architecture over the population. Members that never settle count as
/// +∞, so a percentile can read "not settled".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArchStats {
    /// Members that settle somewhere.
    pub settled: usize,
    /// Members in all.
    pub count: usize,
    /// Mean over the settled members, samples.
    pub mean_settled: Option<f64>,
    /// Median (nearest rank).
    pub median: SettleTime,
    /// 95th percentile (nearest rank).
    pub p95: SettleTime,
    /// Worst member.
    pub worst: SettleTime,
}

impl ArchStats {
    /// Statistics of a list of settle times.
    pub fn of(values: &[SettleTime]) -> Self {
        Self::of_owned(values.to_vec())
    }

    /// [`ArchStats::of`], sorting `v` in place (a population of millions is not copied).
    pub fn of_owned(mut v: Vec<SettleTime>) -> Self {
        v.sort_unstable(); // Settled(k) < NotSettled: "not settled" sorts as +∞
        let n = v.len();
        let rank = |p: f64| -> SettleTime {
            if n == 0 {
                return SettleTime::NotSettled;
            }
            let r = ((p * n as f64).ceil() as usize).clamp(1, n);
            v[r - 1]
        };
        let (settled, sum) = v
            .iter()
            .filter_map(|t| t.samples())
            .fold((0usize, 0usize), |(n, s), k| (n + 1, s + k));
        Self {
            settled,
            count: n,
            mean_settled: (settled > 0).then(|| sum as f64 / settled as f64),
            median: rank(0.5),
            p95: rank(0.95),
            worst: v.last().copied().unwrap_or(SettleTime::NotSettled),
        }
    }
}

/// How CLI's minimum `ta` compares with PI's, over the members that were swept (stable,
/// valid plants); the others are counted apart, never as "equal".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Comparison {
    /// CLI strictly better.
    pub better: usize,
    /// Equal.
    pub equal: usize,
    /// CLI strictly worse.
    pub worse: usize,
    /// Members not compared (unstable or invalid).
    pub not_compared: usize,
}

impl Comparison {
    /// Count one member: `None` when it was not swept, else PI's and CLI's minima.
    pub fn count(&mut self, minima: Option<(SettleTime, SettleTime)>) {
        match minima {
            None => self.not_compared += 1,
            Some((pi, cli)) => match cli.cmp(&pi) {
                std::cmp::Ordering::Less => self.better += 1,
                std::cmp::Ordering::Equal => self.equal += 1,
                std::cmp::Ordering::Greater => self.worse += 1,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_count_never_settled_as_infinite() {
        let s = |k| SettleTime::Settled(k);
        let v = [s(10), s(12), s(11), SettleTime::NotSettled];
        let st = ArchStats::of(&v);
        assert_eq!(st.settled, 3);
        assert_eq!(st.median, s(11));
        assert_eq!(st.p95, SettleTime::NotSettled);
        assert_eq!(st.worst, SettleTime::NotSettled);
        assert_eq!(st.mean_settled, Some(11.0));
    }

    #[test]
    fn unswept_members_are_not_equal() {
        let mut c = Comparison::default();
        c.count(None);
        c.count(Some((SettleTime::Settled(3), SettleTime::Settled(3))));
        c.count(Some((SettleTime::Settled(3), SettleTime::Settled(2))));
        assert_eq!((c.better, c.equal, c.worse, c.not_compared), (1, 1, 0, 1));
    }
}

/// Summary of one architecture's settle times judged between the samples (samples on
/// the grid, `None`: never settles, counted as +∞).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridStats {
    /// Members that settle.
    pub settled: usize,
    /// Members judged.
    pub count: usize,
    /// Mean over the settled members, samples.
    pub mean_settled: Option<f64>,
    /// Median (nearest rank; `None`: not settled).
    pub median: Option<f64>,
    /// 95th percentile (nearest rank).
    pub p95: Option<f64>,
    /// Worst member.
    pub worst: Option<f64>,
}

impl GridStats {
    /// Statistics of a list of settle times on the grid.
    pub fn of(values: &[Option<f64>]) -> Self {
        let mut v: Vec<f64> = values.iter().map(|t| t.unwrap_or(f64::INFINITY)).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let finite = |x: f64| x.is_finite().then_some(x);
        let rank = |p: f64| -> Option<f64> {
            if n == 0 {
                return None;
            }
            let r = ((p * n as f64).ceil() as usize).clamp(1, n);
            finite(v[r - 1])
        };
        let settled: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        Self {
            settled: settled.len(),
            count: n,
            mean_settled: (!settled.is_empty())
                .then(|| settled.iter().sum::<f64>() / settled.len() as f64),
            median: rank(0.5),
            p95: rank(0.95),
            worst: v.last().copied().and_then(finite),
        }
    }
}
