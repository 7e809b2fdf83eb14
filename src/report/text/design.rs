//! The robust design as text (`--batch --design`).

use std::fmt::Write as _;

use crate::{
    error::Short,
    inverse::Arch,
    report::{
        self,
        design::{DesignReport, PointReport},
    },
};

/// The objective of a point, in samples and ms.
fn objective(p: &PointReport) -> (String, String) {
    match (p.objective_samples, p.objective_ms) {
        (Some(s), Some(ms)) => (report::fixed(s, 2), report::fixed(ms, 4)),
        _ => ("not settled".into(), String::new()),
    }
}

/// The statistics that break ties in `objective` (named as `--design` names them), in
/// their order, and a point's values of them.
fn tie_breaks(objective: &str) -> [&'static str; 2] {
    match objective {
        "mean" => ["p95", "worst"],
        "worst" => ["p95", "mean"],
        _ => ["mean", "worst"],
    }
}

/// A point's value of the statistic `name`, samples, as the table prints it.
fn stat(p: &PointReport, name: &str) -> String {
    let v = match name {
        "p95" => p.p95_samples,
        "mean" => p.mean_samples,
        _ => p.worst_samples,
    };
    v.map_or("-".into(), |v| report::fixed(v, 2))
}

/// What the search left out, added past the sweep, and how it judged.
fn notes(s: &mut String, r: &DesignReport) {
    let methods = r.final_state.as_ref().map_or(&[][..], |f| &f.methods[..]);
    let (fsc, profiles): (Vec<_>, Vec<_>) = r
        .unreachable
        .iter()
        .partition(|u| methods.contains(&u.profile));
    if !profiles.is_empty() {
        let _ = writeln!(
            s,
            "{} profile × {} pairs left out: the profile cannot reach that value",
            profiles.len(),
            r.sweep_of
        );
    }
    if !fsc.is_empty() {
        let _ = writeln!(
            s,
            "{} final-state method × {} pairs left out: N below the model's shortest, or an \
             input the method cannot design there",
            fsc.len(),
            r.sweep_of
        );
    }
    if let (Some(first), Some(last)) = (r.extended.first(), r.extended.last()) {
        let _ = writeln!(
            s,
            "an optimum sat at the sweep's end with the objective still improving: the search \
             went on past it, {} {} to {} ({} values added)",
            r.sweep_of,
            Short(*first),
            Short(*last),
            r.extended.len()
        );
    }
    if let Some(f) = &r.final_state {
        match (&f.left_out, f.steps.first(), f.steps.last()) {
            (Some(why), _, _) => {
                let _ = writeln!(s, "final-state methods not judged: {why}");
            }
            (None, Some(lo), Some(hi)) => {
                let _ = writeln!(
                    s,
                    "final-state methods {} in PI's table (u_ff the input, r the nominal's \
                     response): N = {lo} to {hi} samples (the model's shortest is {})",
                    f.methods.join(", "),
                    f.shortest_steps.map_or("-".into(), |n| n.to_string())
                );
            }
            _ => {}
        }
        if let (Some(first), Some(last)) = (f.extended.first(), f.extended.last()) {
            let _ = writeln!(
                s,
                "below the sweep's shortest N the final-state search went on to the model's \
                 shortest or until the limit bound: N {first} to {last} ({} added)",
                f.extended.len()
            );
        }
    }
    if let Some(b) = &r.between {
        let _ = writeln!(
            s,
            "judged between the samples, {} points per sample: {} member(s) on their \
             continuous models{}",
            b.per_sample,
            b.judged,
            match (&b.why_at_samples, b.at_samples) {
                (Some(why), n) if n > 0 => format!(", {n} at the samples only ({why})"),
                _ => String::new(),
            }
        );
    }
}

/// One preset's design as text.
pub fn table(r: &DesignReport) -> String {
    let mut s = String::new();
    let limit = r
        .actuator_limit
        .map_or("no actuator limit".to_string(), |l| {
            format!("actuator limit peak |u| ≤ {}", Short(l))
        });
    let limit = match r.slew_limit {
        Some(l) => format!("{limit}, slew limit peak |Δu| ≤ {} per sample", Short(l)),
        None => limit,
    };
    // The peak |Δu| column, with a slew limit.
    let slewed = r.slew_limit.is_some();
    let _ = writeln!(
        s,
        "{} — robust design over {} {} members ({})",
        report::printable(&r.name),
        r.members,
        r.members_of,
        r.method
    );
    let _ = writeln!(
        s,
        "objective {} of ta; {limit}; {} profiles × {} values of {}; {} unstable, {} invalid",
        r.objective,
        r.profiles.len(),
        r.arch.cli.points.len() / r.profiles.len().max(1),
        r.sweep_of,
        r.unstable,
        r.invalid
    );
    notes(&mut s, r);
    let head = format!("{} ta", r.objective);
    let ties = tie_breaks(&r.objective);
    for arch in Arch::ALL {
        let a = &r.arch[arch];
        let _ = writeln!(
            s,
            "\n{:<10} {:<34} {:>6}  {:>12}  {:>10}  {:>6}  {:>6}  {:>12}{}  {:>8}",
            arch.name(),
            "profile",
            r.sweep_of,
            format!("{head} [smp]"),
            "[ms]",
            ties[0],
            ties[1],
            "peak |u|",
            if slewed {
                format!("  {:>12}", "peak |Δu|")
            } else {
                String::new()
            },
            "settled"
        );
        let row = |s: &mut String, label: &str, p: &PointReport| {
            let (o, ms) = objective(p);
            let over = match (p.within_limit, p.at_sweep_limit) {
                (false, _) => " over the limit",
                (true, true) => " (sweep limit)",
                (true, false) => "",
            };
            let _ = writeln!(
                s,
                "{label:<10} {:<34} {:>6}  {o:>12}  {ms:>10}  {:>6}  {:>6}  {:>12}{}  {:>8}{over}",
                match p.steps {
                    Some(n) => format!("{} (N = {n})", report::printable(&p.profile)),
                    None => report::printable(&p.profile).into_owned(),
                },
                report::fixed(p.value, 2),
                stat(p, ties[0]),
                stat(p, ties[1]),
                report::magnitude(p.peak_u, 3),
                match (slewed, p.peak_du) {
                    (true, Some(d)) => format!("  {:>12}", report::magnitude(d, 3)),
                    (true, None) => format!("  {:>12}", "-"),
                    (false, _) => String::new(),
                },
                format!("{}/{}", p.settled, r.members),
            );
        };
        match &a.optimum {
            Some(p) => row(&mut s, "optimum", p),
            None => {
                let _ = writeln!(s, "optimum    none: no point settles within the limit");
            }
        }
        if let Some(p) = &a.bang_bang {
            row(&mut s, "bang-bang", p);
        }
        // The runners-up: the best of every other family.
        for p in a.families.iter().skip(1) {
            if Some(p) != a.bang_bang.as_ref() {
                row(&mut s, "runner-up", p);
            }
        }
        let _ = writeln!(s, "Pareto front ({head} against peak |u|):");
        for p in &a.pareto {
            row(&mut s, "", p);
        }
    }
    s
}
