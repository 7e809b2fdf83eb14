//! Hostile-input support shared by the fuzz target (`fuzz/`) and the property tests:
//! byte-driven structural mutations of presets, and the one entry point both exercise.

use crate::inverse::Arch;

/// Apply byte-driven edits to a shipped preset: replace a number, cut a span, duplicate a
/// span, flip a character.
pub fn mutate(base: &str, ops: &[u8]) -> String {
    let mut s: Vec<u8> = base.as_bytes().to_vec();
    for chunk in ops.chunks(4) {
        if s.is_empty() {
            break;
        }
        let [op, a, b, c] = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
            *chunk.get(3).unwrap_or(&0),
        ];
        let pos = (usize::from(a) << 8 | usize::from(b)) % s.len();
        match op % 5 {
            0 => {
                // Replace the number at or after pos with a hostile one.
                const VALUES: [&str; 12] = [
                    "0.0",
                    "-1.0",
                    "1e308",
                    "-1e-308",
                    "NaN",
                    "inf",
                    "1e12",
                    "1e-12",
                    "0.999999999",
                    "1.0",
                    "40000.0",
                    "123456789",
                ];
                if let Some(start) = s[pos..]
                    .iter()
                    .position(u8::is_ascii_digit)
                    .map(|i| pos + i)
                {
                    let end = s[start..]
                        .iter()
                        .position(|ch| {
                            !(ch.is_ascii_digit() || *ch == b'.' || *ch == b'e' || *ch == b'-')
                        })
                        .map_or(s.len(), |i| start + i);
                    let v = VALUES[usize::from(c) % VALUES.len()].as_bytes();
                    s.splice(start..end, v.iter().copied());
                }
            }
            1 => {
                let end = (pos + usize::from(c)).min(s.len());
                s.drain(pos..end);
            }
            2 => {
                let end = (pos + usize::from(c) % 64).min(s.len());
                let piece: Vec<u8> = s[pos..end].to_vec();
                s.splice(pos..pos, piece);
            }
            3 => s[pos] = c,
            _ => {
                const TOKENS: [&str; 20] = [
                    "(",
                    ")",
                    "[",
                    "]",
                    ",",
                    ":",
                    "Nominal",
                    "Mode(hz: 1.0, zeta: 0.1)",
                    "Residue(hz: 0.0, zeta: 0.0, gain: 1e308)",
                    "Residue(hz: 100.0, zeta: 0.1, gain: -1e308)",
                    "Lag(hz: 318.3)",
                    "Absolute(0.1)",
                    "Relative(0.05)",
                    "moves: [1e-13, 1e12],",
                    "input_delay_s: 1e-5,",
                    "Notch(hz: 4100.0, depth_db: -20.0, width: 0.15)",
                    "SCurve(distance: 1.0, jerk_fraction: 1e-9)",
                    "Shaped(profile: BangBang, shaper: EI, hz: [1e4], zeta: 0.99)",
                    "ContinuousZpk(zeros: [], poles: [(-1e300, 0.0)], gain: 1.0)",
                    "Continuous(num: [1e300], den: [1, 1e300, 0])",
                ];
                let t = TOKENS[usize::from(c) % TOKENS.len()].as_bytes();
                s.splice(pos..pos, t.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

/// Benches that exist only to be mutated: between them every form a bench file knows
/// that no shipped preset writes out (`Continuous`, `ContinuousZpk`, `Residue` modes with an
/// input delay, Lag factors, compensator stages, relative and absolute bands, moves,
/// S-curve and shaped moves, a variant table, design and adapt blocks).
pub const FUZZ_BASES: &[(&str, &str)] = &[
    (
        "continuous",
        include_str!("../../fuzz/bases/continuous.ron"),
    ),
    ("design", include_str!("../../fuzz/bases/design.ron")),
];

/// Every text a mutation starts from: the shipped presets, then [`FUZZ_BASES`].
pub fn bases() -> impl Iterator<Item = &'static str> {
    super::BUILTIN
        .iter()
        .chain(FUZZ_BASES)
        .map(|(_, text)| *text)
}

/// Decode a fuzz input: the first byte chooses raw text (even) or a mutation of a base
/// (odd, the base — a shipped preset or one of [`FUZZ_BASES`] — chosen by the byte); the
/// rest is the text or the edits.
pub fn decode(data: &[u8]) -> Option<String> {
    let (&mode, rest) = data.split_first()?;
    Some(if mode % 2 == 0 {
        String::from_utf8_lossy(rest).into_owned()
    } else {
        let count = super::BUILTIN.len() + FUZZ_BASES.len();
        let base = bases()
            .nth(usize::from(mode / 2) % count)
            .unwrap_or_default();
        mutate(base, rest)
    })
}

/// Parse, validate, and when that succeeds run what a user can ask of a bench (see
/// [`exercise_with`]) with no knobs.
pub fn exercise(text: &str) -> Result<(), super::PresetError> {
    exercise_with(text, &[])
}

/// Split a fuzz input into the preset text (as [`decode`]) and the knobs: the last 8
/// bytes choose the inversion method, the sweep values checked, a trace value, and
/// whether (and with what noise) a design and learning seeks are run.
pub fn decode_with_knobs(data: &[u8]) -> Option<(String, Vec<u8>)> {
    let cut = data.len().saturating_sub(8);
    let (body, knobs) = data.split_at(cut);
    Some((decode(body)?, knobs.to_vec()))
}

/// Work above which the full sweep is not run (cases × sweep points): a fuzz input
/// must stay quick, and the sweep's cost within the limits is not a bug.
const SWEEP_POINT_CASES: usize = 4000;

fn knob(knobs: &[u8], i: usize) -> u8 {
    knobs.get(i).copied().unwrap_or(0)
}

/// The method knob: the preset's own, or one of the five (lengths 1–64).
fn method(knobs: &[u8]) -> Option<crate::inverse::Method> {
    use crate::inverse::Method;
    let len = usize::from(knob(knobs, 1) % 64) + 1;
    match knob(knobs, 0) % 9 {
        0 => Some(Method::Zpetc),
        1 => Some(Method::NpzIgnore),
        2 => Some(Method::Zmetc),
        3 => Some(Method::TruncatedSeries { terms: Some(len) }),
        4 => Some(Method::Preview { samples: Some(len) }),
        8 => Some(Method::TruncatedSeries { terms: None }),
        _ => None,
    }
}

/// Parse and validate; when that succeeds, do what a user can ask of the bench and
/// check the invariants on the way (a panic is the finding):
/// - the inversion method chosen by the knobs, applied as `--method` applies it;
/// - margins and frequency responses of every case;
/// - the sweep, and for the sweep values the knobs pick, **the sweep's settle time
///   equals the directly simulated seek's** (the fast path's one promise);
/// - a trace at a value the knobs pick, on or off the grid, validated like `--td`;
/// - a few population members, each member's sweep against direct simulation.
///
/// Returns the load error, if any.
pub fn exercise_with(text: &str, knobs: &[u8]) -> Result<(), super::PresetError> {
    let mut study = super::load_str(text)?;
    if let Some(m) = method(knobs) {
        match study.with_method(m) {
            Ok(s) => study = s,
            Err(_) => return Ok(()),
        }
    }
    let cases = study.cases().len();
    for case in 0..cases {
        let _ = study.margins(case);
        let hz = study.frequency_grid(16);
        let fr = study.frequency_responses(case, &hz);
        assert_eq!(fr.hz.len(), hz.len());
    }
    let values = study.sweep_values().to_vec();
    if cases * values.len() <= SWEEP_POINT_CASES {
        if let Ok(sweep) = study.sweep() {
            sweep_matches_direct_simulation(&study, &sweep, knobs);
        }
    } else {
        let v = *values.last().unwrap_or(&1.0);
        for arch in Arch::ALL {
            let _ = study.seek(0, arch, v);
        }
    }
    // A trace value anywhere from a tenth of the shortest to ten times the longest.
    let shortest = values.last().copied().unwrap_or(1.0);
    let v = shortest * 0.1 * 100f64.powf(f64::from(knob(knobs, 3)) / 255.0);
    let _ = study.seek(usize::from(knob(knobs, 4)) % cases.max(1), Arch::Pi, v);
    population_members_match(&study);
    design_and_learning(&study, knobs);
    Ok(())
}

/// A robust design over a few members, and a few learning seeks, when the bench is small
/// enough for a fuzz input: neither may panic, hang or print a non-finite figure.
fn design_and_learning(study: &crate::study::Study, knobs: &[u8]) {
    // One input in four (knob 7), so that the other checks keep their rate.
    if !knob(knobs, 7).is_multiple_of(4)
        || study.sweep_values().len() > 16
        || study.cases().len() > 4
    {
        return;
    }
    let d = crate::robust::RobustSearch::new(study).run(4);
    for p in Arch::ALL.iter().flat_map(|&a| &d.arch[a].points) {
        assert!(
            p.objective.is_none_or(f64::is_finite),
            "design objective {p:?}"
        );
    }
    let Ok(ctx) = crate::adapt::Adaptation::new(study) else {
        return;
    };
    let opts = crate::adapt::AdaptOptions {
        seeks: 2,
        noise: [0.0, 1e-3, 1e300][usize::from(knob(knobs, 5)) % 3],
        seed: u64::from(knob(knobs, 6)),
        learners: vec![
            crate::adapt::Learner::Model,
            crate::adapt::Learner::Ilc,
            crate::adapt::Learner::Shaping,
        ],
        value: study.sweep_values().last().copied().unwrap_or(1.0),
        keep_signals: false,
    };
    if let Some(case) = study.cases().first() {
        let _ = ctx.run(&case.plant, None, &opts);
    }
}

fn sweep_matches_direct_simulation(
    study: &crate::study::Study,
    sweep: &crate::study::SweepResult,
    knobs: &[u8],
) {
    let values = study.sweep_values();
    let picks = [
        0,
        values.len() - 1,
        usize::from(knob(knobs, 2)) % values.len(),
    ];
    for (case, c) in sweep.cases.iter().enumerate() {
        if c.unstable {
            continue;
        }
        for arch in Arch::ALL {
            for &j in &picks {
                let Ok(direct) = study.seek(case, arch, values[j]) else {
                    continue;
                };
                assert_eq!(
                    c.arch[arch].ta[j], direct.settle,
                    "sweep and direct simulation disagree: case {case}, {arch:?}, value {}",
                    values[j]
                );
            }
        }
    }
}

fn population_members_match(study: &crate::study::Study) {
    let Some(pop) = study.population().cloned() else {
        return;
    };
    if study.sweep_values().len() > 64 {
        return;
    }
    for index in 0..pop.count.min(2) {
        let Ok(fast) = crate::population::PopulationRun::new(study, &pop).member_sweep(index)
        else {
            continue;
        };
        let Some(case) = study.population_case(index) else {
            continue;
        };
        let Ok(with) = study.with_case(case) else {
            continue;
        };
        let last = with.cases().len() - 1;
        for arch in Arch::ALL {
            for (j, &v) in with.sweep_values().iter().enumerate() {
                if let Ok(direct) = with.seek(last, arch, v) {
                    assert_eq!(
                        fast[arch][j], direct.settle,
                        "population member {index}, {arch:?}, value {v}: the member sweep and \
                         direct simulation disagree"
                    );
                }
            }
        }
    }
}
