//! `--loops`: every loop of a preset — its cases and its population's members — with its
//! stability and margins, and PI against CLI where it counts for a product: at the `td`
//! that gives each architecture its shortest *worst-case* settle time over all the loops
//! (a robust choice, not the nominal's optimum), the settle time, overshoot and peak
//! `|u|` of every loop, and their median and worst. With `--intersample M` (or the
//! bench's `intersample: M`) each loop with a continuous model is judged on the head
//! between the samples, the robust `td` chosen on those verdicts; a loop known by its
//! samples only is judged at them and marked.
//!
//! ```text
//! loop                     stable  GM [dB] @ Hz     PM [deg] @ Hz    MM @ Hz  PI ta  …
//! full order               yes      4.38 @ 2489.4   49.20 @ 1075.9     11      10
//! variant #0 (hz 1, …)     yes      …
//! ```

use std::{fmt::Write as _, io::Write};

use super::{BatchError, io_error};
use crate::{
    error::Short,
    family::Family,
    inverse::{Arch, PerArch},
    lti::{Intersample, Zpk, margins},
    seek::{Seek, SettleTime, settle_time::settle_on_grid},
    study::{CaseLoop, Study},
};

/// One loop: a case or a population member.
struct LoopRow {
    name: String,
    cl: Option<CaseLoop>,
    why_not: Option<String>,
    /// Where the bench judges between the samples: the loop's grid, or why it is judged
    /// at the samples.
    grid: Option<Result<Intersample, String>>,
}

/// One seek as the table gives it: settle time in samples (+∞: never), overshoot in
/// output units, peak `|u|`; on the grid where the loop has one.
#[derive(Debug, Clone, Copy)]
struct Verdict {
    ta: f64,
    overshoot: f64,
    peak_u: f64,
}

impl Verdict {
    /// `seek` on `row`'s loop: between the samples where the row has a grid.
    fn of(study: &Study, row: &LoopRow, seek: &Seek) -> Self {
        let d = study.distance();
        let at_samples = Self {
            ta: samples(seek.settle),
            overshoot: seek.metrics.overshoot_pct / 100.0 * d.abs(),
            peak_u: seek.metrics.peak_u,
        };
        let Some(Ok(grid)) = &row.grid else {
            return at_samples;
        };
        let y = grid.output(&seek.signals.u);
        let m = study.intersample();
        let ta = settle_on_grid(&y, m, d, study.band_width()).unwrap_or(f64::INFINITY);
        // Overshoot: the furthest the head goes past the target, in the move's direction.
        let overshoot = y.iter().fold(0.0_f64, |a, v| a.max((v - d) * d.signum()));
        Self {
            ta,
            overshoot,
            ..at_samples
        }
    }
}

/// The cases' loops and those of members `0..members` of the population.
fn loops(study: &Study, comp: &Zpk, members: usize) -> Vec<LoopRow> {
    let mut out = Vec::new();
    let between = study.intersample() > 1;
    let mut push = |name: String, plant: crate::error::Result<Zpk>, family: Option<&Family>| {
        let (cl, why_not) = match plant.and_then(|p| CaseLoop::new(&p, comp)) {
            Ok(cl) => (Some(cl), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let grid = cl
            .as_ref()
            .filter(|_| between)
            .map(|cl| study.grid_for(family, &cl.plant));
        out.push(LoopRow {
            name,
            cl,
            why_not,
            grid,
        });
    };
    for c in study.cases() {
        push(
            crate::report::printable(&c.name).into_owned(),
            Ok(c.plant.clone()),
            c.family.as_ref(),
        );
    }
    if let Some(pop) = study.population() {
        for i in 0..members {
            let Some(m) = study.population_member(i) else {
                break;
            };
            let name = match &pop.variants {
                Some(v) => format!("variant #{i} ({})", v.name(i)),
                None => format!("member #{i}"),
            };
            let family = between
                .then(|| pop.member_family(i, study.family(), study.fs()).ok())
                .flatten();
            push(name, m.plant, family.as_ref());
        }
    }
    out
}

/// Samples of a settle time; never settling is +∞.
fn samples(t: SettleTime) -> f64 {
    t.samples().map_or(f64::INFINITY, |k| k as f64)
}

/// For each architecture, the sweep value whose worst settle time over the stable loops
/// is shortest (the longest such value on a tie), and the seeks there, judged as the
/// table gives them ([`Verdict::of`]).
fn robust(study: &Study, rows: &[LoopRow], arch: Arch) -> (f64, Vec<Option<Verdict>>) {
    let values = study.sweep_values();
    let stable = |r: &&LoopRow| r.cl.as_ref().is_some_and(|cl| cl.unstable_pole.is_none());
    let judge =
        |r: &LoopRow, cl: &CaseLoop, v: f64| Verdict::of(study, r, &study.seek_on(cl, arch, v));
    let mut best: Option<(f64, f64)> = None;
    for &v in values {
        let worst = rows
            .iter()
            .filter(stable)
            .filter_map(|r| Some(judge(r, r.cl.as_ref()?, v).ta))
            .fold(0.0_f64, f64::max);
        if best.is_none_or(|(w, _)| worst < w) {
            best = Some((worst, v));
        }
    }
    let v = best.map_or(values[0], |(_, v)| v);
    let seeks = rows
        .iter()
        .map(|r| {
            r.cl.as_ref()
                .filter(|cl| cl.unstable_pole.is_none())
                .map(|cl| judge(r, cl, v))
        })
        .collect();
    (v, seeks)
}

fn median_worst(mut v: Vec<f64>) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[v.len() - 1])
}

/// Four significant digits (`0.005310`, `66.14`).
fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "never".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.digits$}")
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "never".into()
    }
}

type Runs = PerArch<(f64, Vec<Option<Verdict>>)>;

/// Median and worst of settle time, overshoot and peak `|u|` over the stable loops.
fn summary(o: &mut String, runs: &Runs, unit: f64) {
    let _ = writeln!(o, "  over the stable loops (median / worst):");
    for a in Arch::ALL {
        let seeks: Vec<&Verdict> = runs[a].1.iter().flatten().collect();
        let (ta_m, ta_w) = median_worst(seeks.iter().map(|s| s.ta / unit).collect());
        let (ov_m, ov_w) = median_worst(seeks.iter().map(|s| s.overshoot).collect());
        let (u_m, u_w) = median_worst(seeks.iter().map(|s| s.peak_u).collect());
        let _ = writeln!(
            o,
            "    {:<4} ta {} / {}   overshoot {} / {} (output units)   peak |u| {} / {}",
            a.name(),
            num(ta_m),
            num(ta_w),
            num(ov_m),
            num(ov_w),
            sig(u_m),
            sig(u_w)
        );
    }
}

/// The work of the run over `rows`: every sweep value and the chosen one, both
/// architectures, each seek simulated directly (and, judged between the samples, its
/// head computed at M points per sample, each about a loop sample's work).
fn work(study: &Study, rows: &[LoopRow]) -> f64 {
    let grid = if study.intersample() > 1 {
        1.0 + study.intersample() as f64
    } else {
        1.0
    };
    let seeks = (study.sweep_values().len() + 1) as f64 * grid;
    rows.iter()
        .filter_map(|r| r.cl.as_ref())
        .map(|cl| {
            Arch::ALL
                .iter()
                .map(|&a| study.seek_work(cl, a))
                .sum::<f64>()
                * seeks
        })
        .sum()
}

/// The loops of `study`, `members` of its population's (its own count unless given),
/// refused before the run when their work is above `budget` (estimated from the cases
/// and the first members).
fn within_budget(
    id: &str,
    study: &Study,
    members: Option<usize>,
    budget: f64,
) -> Result<Vec<LoopRow>, BatchError> {
    let count = study.population().map_or(0, |p| members.unwrap_or(p.count));
    let comp = study
        .design()
        .compensator_for("--loops")
        .map_err(|e| BatchError::core(id, e))?;
    let pilot = loops(study, comp, count.min(crate::population::PILOT_MEMBERS));
    let total = study.cases().len() + count;
    let estimate = work(study, &pilot) / pilot.len().max(1) as f64 * total as f64;
    if estimate > budget {
        return Err(BatchError::core(
            id,
            crate::error::Error::OverBudget {
                what: format!(
                    "--loops over the {total} loops (cases and members) of {:?}",
                    study.name()
                ),
                members: total,
                per_member: estimate / total.max(1) as f64,
                work: estimate,
                budget,
            },
        ));
    }
    Ok(if count > crate::population::PILOT_MEMBERS {
        loops(study, comp, count)
    } else {
        pilot
    })
}

/// The table's first lines: the preset, its loops, how they are judged, and each
/// architecture's robust sweep value.
fn intro(o: &mut String, id: &str, study: &Study, count: usize, runs: &Runs) {
    let unit = study.time_unit();
    let _ = writeln!(o, "{id} — {}", study.name());
    let _ = writeln!(
        o,
        "  {} loops; band {}; {}; times in units (1 unit = {})",
        count,
        study.band_label(),
        study.design().method_label(),
        crate::report::samples(unit)
    );
    if study.intersample() > 1 {
        let _ = writeln!(
            o,
            "  judged between the samples, {} points per sample, on each loop's continuous \
             model (settle time, overshoot; the robust value chosen on them)",
            study.intersample()
        );
    }
    for a in Arch::ALL {
        let _ = writeln!(
            o,
            "  {} at {} {} (the shortest worst-case settle time over the stable loops)",
            a.name(),
            study.sweep_of().key(),
            Short(runs[a].0)
        );
    }
}

/// The table's column header, the loop names `w` wide.
fn header(o: &mut String, w: usize) {
    let _ = writeln!(
        o,
        "  {:<w$}  stable  {:>18}  {:>18}  {:>13}  {:>7}  {:>7}  {:>9}  {:>9}  {:>9}  {:>9}",
        "loop",
        "GM [dB] @ Hz",
        "PM [deg] @ Hz",
        "MM @ Hz",
        "PI ta",
        "CLI ta",
        "PI over",
        "CLI over",
        "PI |u|",
        "CLI |u|"
    );
}

/// Print every loop of `study` (preset `id`) and the PI/CLI summary: its cases and
/// `members` of its population (its own count unless given), within `budget`.
pub fn print(
    id: &str,
    study: &Study,
    members: Option<usize>,
    budget: f64,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let rows = within_budget(id, study, members, budget)?;
    let fs = study.fs();
    let unit = study.time_unit();
    let runs = PerArch::from_fn(|a| robust(study, &rows, a));
    let mut o = String::new();
    intro(&mut o, id, study, rows.len(), &runs);
    let w = rows
        .iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(4);
    header(&mut o, w);
    let crossing = |c: Option<crate::lti::Crossing>| {
        c.map_or_else(
            || "none".to_string(),
            |c| format!("{:.2} @ {:.1}", c.margin, c.hz),
        )
    };
    // The smallest modulus margin min |1 + L| of the stable loops: the nearest the
    // Nyquist curve comes to −1, the loop's real weak point when it is not at a crossover.
    let mut weakest: Option<(f64, f64, &str)> = None;
    for (i, r) in rows.iter().enumerate() {
        let Some(cl) = &r.cl else {
            let _ = writeln!(
                o,
                "  {:<w$}  invalid: {}",
                r.name,
                r.why_not.as_deref().unwrap_or("")
            );
            continue;
        };
        let m = margins(&cl.plant.series(&cl.compensator), fs);
        let stable = if cl.unstable_pole.is_none() {
            "yes"
        } else {
            "NO"
        };
        let cell = |a: Arch, f: &dyn Fn(&Verdict) -> f64| {
            runs[a].1[i].as_ref().map_or("-".to_string(), |s| num(f(s)))
        };
        let ta = |s: &Verdict| s.ta / unit;
        // Overshoot in output units (the benchmark asks for less than 0.5 track).
        let over = |s: &Verdict| s.overshoot;
        let cell_sig = |a: Arch| {
            runs[a].1[i]
                .as_ref()
                .map_or("-".to_string(), |s| sig(s.peak_u))
        };
        let modulus = m.modulus.map_or("none".to_string(), |mm| {
            if cl.unstable_pole.is_none() && weakest.is_none_or(|w| mm.value < w.0) {
                weakest = Some((mm.value, mm.hz, r.name.as_str()));
            }
            format!("{:.2} @ {:.0}", mm.value, mm.hz)
        });
        let _ = writeln!(
            o,
            "  {:<w$}  {stable:<6}  {:>18}  {:>18}  {:>13}  {:>7}  {:>7}  {:>9}  {:>9}  {:>9}  {:>9}",
            r.name,
            crossing(m.gain_margin()),
            crossing(m.phase_margin()),
            modulus,
            cell(Arch::Pi, &ta),
            cell(Arch::Cli, &ta),
            cell(Arch::Pi, &over),
            cell(Arch::Cli, &over),
            cell_sig(Arch::Pi),
            cell_sig(Arch::Cli),
        );
    }
    summary(&mut o, &runs, unit);
    let at_samples: Vec<String> = rows
        .iter()
        .filter_map(|r| match &r.grid {
            Some(Err(why)) => Some(format!("{} ({why})", r.name)),
            _ => None,
        })
        .collect();
    if !at_samples.is_empty() {
        let _ = writeln!(
            o,
            "  judged at the samples only: {}",
            crate::report::printable(&at_samples.join("; "))
        );
    }
    if let Some((value, hz, name)) = weakest {
        let _ = writeln!(
            o,
            "  smallest modulus margin min |1 + L|: {value:.2} at {hz:.0} Hz ({name})"
        );
    }
    let unstable = rows
        .iter()
        .filter(|r| r.cl.as_ref().is_none_or(|cl| cl.unstable_pole.is_some()))
        .count();
    let _ = writeln!(o, "  {unstable} loop(s) unstable or invalid");
    out.write_all(o.as_bytes()).map_err(io_error)
}
