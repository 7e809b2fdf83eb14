//! A case's frequency responses as `--batch --freq` prints them and the bench's `e`
//! exports them: the loop gain `C P` with its phase, the sensitivities `|S|` and `|T|`,
//! and PI's and CLI's `yd → y` with the preview delay removed.

use std::io::{self, Write};

use serde::Serialize;

use super::fixed;
use crate::{
    lti::{Complex64, margins::wrap_degrees},
    study::{FrequencyResponses, Study},
};

/// The responses' schema, named in the CSV's first line and the JSON's `schema` (`/2`
/// appended `s_mag_db`, `t_mag_db` to `/1`'s columns, which keep their places).
pub const SCHEMA: &str = "seekbench.freq/2";

/// Points of the log grid `--freq` and the bench's export use.
pub const POINTS: usize = 400;

/// One case's frequency responses, in dB and degrees.
#[derive(Debug, Clone, Serialize)]
pub struct FreqReport {
    /// [`SCHEMA`].
    pub schema: &'static str,
    /// The preset's id.
    pub preset: String,
    /// The case's name.
    pub case: String,
    /// The inversion method's label.
    pub method: String,
    /// Frequencies, Hz.
    pub hz: Vec<f64>,
    /// `|C P|`, dB.
    pub loop_mag_db: Vec<f64>,
    /// `∠C P`, degrees in (−180, 180].
    pub loop_phase_deg: Vec<f64>,
    /// `|S| = |1 / (1 + C P)|`, dB.
    pub s_mag_db: Vec<f64>,
    /// `|T| = |C P / (1 + C P)|`, dB.
    pub t_mag_db: Vec<f64>,
    /// PI's `yd → y`, dB.
    pub pi_mag_db: Vec<f64>,
    /// PI's `yd → y`, degrees.
    pub pi_phase_deg: Vec<f64>,
    /// CLI's `yd → y`, dB.
    pub cli_mag_db: Vec<f64>,
    /// CLI's `yd → y`, degrees.
    pub cli_phase_deg: Vec<f64>,
}

fn db(v: &[Complex64]) -> Vec<f64> {
    v.iter().map(|z| 20.0 * z.norm().log10()).collect()
}

fn deg(v: &[Complex64]) -> Vec<f64> {
    v.iter()
        .map(|z| wrap_degrees(z.arg().to_degrees()))
        .collect()
}

impl FreqReport {
    /// The report of responses `fr` of case `case` of preset `id`'s `study`.
    pub fn new(id: &str, study: &Study, case: &str, fr: &FrequencyResponses) -> Self {
        Self {
            schema: SCHEMA,
            preset: id.to_string(),
            case: case.to_string(),
            method: study.design().method_label(),
            hz: fr.hz.clone(),
            loop_mag_db: db(&fr.loop_gain),
            loop_phase_deg: deg(&fr.loop_gain),
            s_mag_db: db(&fr.sensitivity()),
            t_mag_db: db(&fr.complementary_sensitivity()),
            pi_mag_db: db(&fr.tracking.pi),
            pi_phase_deg: deg(&fr.tracking.pi),
            cli_mag_db: db(&fr.tracking.cli),
            cli_phase_deg: deg(&fr.tracking.cli),
        }
    }

    /// The CSV: two comment lines (schema; preset, case, inversion), a header, a row per
    /// frequency.
    pub fn write_csv(&self, out: &mut dyn Write) -> io::Result<()> {
        let mut w = io::BufWriter::new(out);
        writeln!(w, "# seekbench frequency responses ({})", self.schema)?;
        writeln!(
            w,
            "# preset: {}; case: {}; inversion: {}",
            super::printable(&self.preset),
            super::printable(&self.case),
            self.method
        )?;
        writeln!(
            w,
            "hz,loop_mag_db,loop_phase_deg,pi_mag_db,pi_phase_deg,cli_mag_db,cli_phase_deg,\
             s_mag_db,t_mag_db"
        )?;
        for j in 0..self.hz.len() {
            let cols = [
                self.loop_mag_db[j],
                self.loop_phase_deg[j],
                self.pi_mag_db[j],
                self.pi_phase_deg[j],
                self.cli_mag_db[j],
                self.cli_phase_deg[j],
                self.s_mag_db[j],
                self.t_mag_db[j],
            ];
            write!(w, "{}", super::num(self.hz[j]))?;
            for c in cols {
                write!(w, ",{}", fixed(c, 6))?;
            }
            writeln!(w)?;
        }
        w.flush()
    }

    /// [`FreqReport::write_csv`] as bytes.
    pub fn csv_bytes(&self) -> Vec<u8> {
        let mut v = Vec::new();
        // Writing into memory cannot fail.
        let _ = self.write_csv(&mut v);
        v
    }
}
