//! CSV output: one row per (preset, case, arch, sweep value); empty settle fields mean
//! "not settled". Fixed precision: sweep values and `ta` to 4 decimals, `ta_ms` to 6.

use std::fmt::Write;

use super::report::Report;

/// The header row.
pub const HEADER: &str = "preset,case,arch,sweep_of,td,ta_samples,ta_ms,ta,stable";

/// Quote a field if it needs it (RFC 4180).
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Render the whole report.
pub fn render(rep: &Report) -> String {
    render_rows(rep, false)
}

/// Render with a `method` column after `arch` (`--method all`).
pub fn render_with_methods(rep: &Report) -> String {
    render_rows(rep, true)
}

fn render_rows(rep: &Report, with_method: bool) -> String {
    let mut o = String::new();
    if with_method {
        o.push_str(&HEADER.replace(",arch,", ",arch,method,"));
    } else {
        o.push_str(HEADER);
    }
    o.push('\n');
    for p in &rep.presets {
        for c in &p.cases {
            for a in &c.arch {
                for (j, v) in p.sweep.iter().enumerate() {
                    let samples = a.ta_samples.get(j).copied().flatten();
                    let ms = a.ta_ms.get(j).copied().flatten();
                    let ta = a.ta.get(j).copied().flatten();
                    let arch = if with_method {
                        format!("{},{}", a.arch, field(&p.model.method))
                    } else {
                        a.arch.clone()
                    };
                    let _ = writeln!(
                        o,
                        "{},{},{},{},{v:.4},{},{},{},{}",
                        field(&p.id),
                        field(&c.name),
                        arch,
                        p.sweep_of,
                        samples.map(|k| k.to_string()).unwrap_or_default(),
                        ms.map(|x| format!("{x:.6}")).unwrap_or_default(),
                        ta.map(|x| format!("{x:.4}")).unwrap_or_default(),
                        c.stable
                    );
                }
            }
        }
    }
    o
}

/// `--population --format csv`: one row per member.
pub fn render_population(
    pops: &[(String, String, f64, super::report::PopulationReport)],
) -> String {
    let mut o = String::from(
        "preset,member,params,status,pi_min_samples,cli_min_samples,pi_min,cli_min,td,pi_at_td_samples,cli_at_td_samples\n",
    );
    let opt = |v: Option<usize>| v.map(|k| k.to_string()).unwrap_or_default();
    let units = |v: Option<usize>, unit: f64| {
        v.map(|k| format!("{:.4}", k as f64 / unit))
            .unwrap_or_default()
    };
    for (id, _, unit, p) in pops {
        for m in p.members.iter().flatten() {
            let params = m
                .params
                .iter()
                .map(|(n, v)| format!("{n}={v}"))
                .collect::<Vec<_>>()
                .join(";");
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{:.4},{},{}",
                field(id),
                m.index,
                field(&params),
                field(&m.status),
                opt(m.min_samples[0]),
                opt(m.min_samples[1]),
                units(m.min_samples[0], *unit),
                units(m.min_samples[1], *unit),
                p.td,
                opt(m.at_td_samples[0]),
                opt(m.at_td_samples[1]),
            );
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::field;

    #[test]
    fn quoting() {
        assert_eq!(field("plain"), "plain");
        assert_eq!(field("a, b"), "\"a, b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
