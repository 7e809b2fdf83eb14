//! A population given as a table of variants, as published benchmarks give theirs (the
//! NSS HDD benchmark's `pert_idx`): rows of per-mode multiplicative changes in natural
//! frequency, damping and modal gain, every combination of one row of each, times a
//! loop-gain change. Member `i` is row `i` of that product (frequency rows slowest, loop
//! gain fastest), the same on every run; it is named by its rows.
//!
//! A frequency change keeps the mode's residue (its high-frequency gain), as the
//! benchmark's residue-form modes do; the gain change then scales the residue.

use serde::{Deserialize, Serialize};

use crate::{
    error::{Error, Result},
    family::{Family, ModeChange, ParamId},
};

/// The tables, in percent (`-2` is 2 % lower; `-200` flips a modal gain's sign).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Variants {
    /// Rows of per-mode frequency changes, %.
    pub hz_percent: Vec<Vec<f64>>,
    /// Rows of per-mode damping changes, %.
    pub zeta_percent: Vec<Vec<f64>>,
    /// Rows of per-mode modal-gain changes, %.
    pub gain_percent: Vec<Vec<f64>>,
    /// Loop-gain changes, % (the overall gain times `1 + k/100`).
    #[serde(default = "no_change")]
    pub loop_gain_percent: Vec<f64>,
}

fn no_change() -> Vec<f64> {
    vec![0.0]
}

/// Which rows make member `i`: `(hz, zeta, gain, loop gain)`, 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rows {
    /// Frequency row.
    pub hz: usize,
    /// Damping row.
    pub zeta: usize,
    /// Gain row.
    pub gain: usize,
    /// Loop-gain entry.
    pub loop_gain: usize,
}

impl Variants {
    /// Members: every combination (`usize::MAX` where the product overflows, which the
    /// bench file's check refuses; see [`Variants::checked_count`]).
    pub fn count(&self) -> usize {
        self.checked_count().unwrap_or(usize::MAX)
    }

    /// Members: every combination, or `None` where the product of the four table
    /// lengths does not fit a `usize`.
    pub fn checked_count(&self) -> Option<usize> {
        self.table_lengths()
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
    }

    /// The lengths of the four tables, in member order (frequency rows slowest).
    pub fn table_lengths(&self) -> [usize; 4] {
        [
            self.hz_percent.len(),
            self.zeta_percent.len(),
            self.gain_percent.len(),
            self.loop_gain_percent.len(),
        ]
    }

    /// The rows of member `i` (frequency slowest, loop gain fastest).
    pub fn rows(&self, i: usize) -> Option<Rows> {
        if i >= self.count() {
            return None;
        }
        let k = self.loop_gain_percent.len();
        let g = self.gain_percent.len();
        let z = self.zeta_percent.len();
        Some(Rows {
            loop_gain: i % k,
            gain: (i / k) % g,
            zeta: (i / (k * g)) % z,
            hz: i / (k * g * z),
        })
    }

    /// The member's name: `hz 2, zeta 3, gain 1, loop +5 %` (rows numbered from 1, as the
    /// benchmark numbers them).
    pub fn name(&self, i: usize) -> String {
        self.rows(i).map_or_else(String::new, |r| {
            format!(
                "hz {}, zeta {}, gain {}, loop {}{} %",
                r.hz + 1,
                r.zeta + 1,
                r.gain + 1,
                if self.loop_gain_percent[r.loop_gain] >= 0.0 {
                    "+"
                } else {
                    ""
                },
                crate::error::Short(self.loop_gain_percent[r.loop_gain])
            )
        })
    }

    /// What member `i` is, as `(name, value)` pairs: its rows and its loop-gain change.
    pub fn params(&self, i: usize) -> Vec<(ParamId, f64)> {
        self.rows(i).map_or_else(Vec::new, |r| {
            vec![
                (ParamId::HzRow, (r.hz + 1) as f64),
                (ParamId::ZetaRow, (r.zeta + 1) as f64),
                (ParamId::GainRow, (r.gain + 1) as f64),
                (
                    ParamId::LoopGainPercent,
                    self.loop_gain_percent[r.loop_gain],
                ),
            ]
        })
    }

    /// Member `i`'s family: each mode changed by its rows, then the loop gain.
    pub fn apply(&self, i: usize, family: &Family) -> Result<Family> {
        let r = self.rows(i).ok_or_else(|| Error::Invalid {
            what: "a variant".into(),
            why: format!("member {i} is beyond the table's {} rows", self.count()),
        })?;
        let mut fam = family.clone();
        let change = |what: &str, e: crate::family::ChangeError| Error::Invalid {
            what: format!("variant {}", self.name(i)),
            why: format!("{what}: {}", e.message),
        };
        for m in 0..family.mode_count() {
            let pct = |table: &[Vec<f64>], row: usize| table[row].get(m).copied().unwrap_or(0.0);
            let (dh, dz, dg) = (
                pct(&self.hz_percent, r.hz),
                pct(&self.zeta_percent, r.zeta),
                pct(&self.gain_percent, r.gain),
            );
            let Some(term) = fam.mode(m) else { continue };
            let (hz, zeta) = match term {
                crate::lti::ModalTerm::Mode { hz, zeta, .. } => (Some(hz), Some(zeta)),
                crate::lti::ModalTerm::Lag { hz, .. } => (Some(hz), None),
                crate::lti::ModalTerm::Rigid { .. } => (None, None),
            };
            // Frequency and damping first (the residue kept), then the residue scaled.
            let c = ModeChange {
                hz: (dh != 0.0)
                    .then(|| hz.map(|h| h * (1.0 + dh / 100.0)))
                    .flatten(),
                zeta: (dz != 0.0)
                    .then(|| zeta.map(|z| z * (1.0 + dz / 100.0)))
                    .flatten(),
                gain: None,
            };
            if c.hz.is_some() || c.zeta.is_some() {
                fam = fam
                    .with_mode(m, &c)
                    .map_err(|e| change("frequency or damping", e))?;
            }
            if dg != 0.0 {
                let Some(
                    crate::lti::ModalTerm::Mode { gain, .. }
                    | crate::lti::ModalTerm::Lag { gain, .. }
                    | crate::lti::ModalTerm::Rigid { gain },
                ) = fam.mode(m)
                else {
                    continue;
                };
                let c = ModeChange {
                    gain: Some(gain * (1.0 + dg / 100.0)),
                    ..ModeChange::default()
                };
                fam = fam.with_mode(m, &c).map_err(|e| change("gain", e))?;
            }
        }
        let k = self.loop_gain_percent[r.loop_gain];
        Ok(if k == 0.0 {
            fam
        } else {
            fam.scaled(1.0 + k / 100.0)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn members_enumerate_the_product_frequency_slowest() {
        let v = Variants {
            hz_percent: vec![vec![0.0], vec![1.0], vec![-2.0]],
            zeta_percent: vec![vec![0.0], vec![-50.0], vec![100.0]],
            gain_percent: vec![vec![0.0], vec![-200.0]],
            loop_gain_percent: vec![0.0, 5.0, -5.0],
        };
        assert_eq!(v.count(), 54);
        let r = v.rows(0).unwrap();
        assert_eq!((r.hz, r.zeta, r.gain, r.loop_gain), (0, 0, 0, 0));
        let r = v.rows(53).unwrap();
        assert_eq!((r.hz, r.zeta, r.gain, r.loop_gain), (2, 2, 1, 2));
        let r = v.rows(3).unwrap();
        assert_eq!((r.hz, r.zeta, r.gain, r.loop_gain), (0, 0, 1, 0));
        assert_eq!(v.name(4), "hz 1, zeta 1, gain 2, loop +5 %");
        assert!(v.rows(54).is_none());
    }
}
