//! Hostile input: every input the fuzzer ever crashed on stays a regression test, and a
//! seeded proptest throws random RON-ish text and random mutations of the shipped presets
//! at the loader. Nothing may panic; what fails must say where.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::{prelude::*, test_runner::Config};
use seekbench::preset::{self, hostile};

#[test]
fn fuzz_regressions_load_or_fail_cleanly() {
    let dir = std::path::Path::new("tests/fuzz-regressions");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let data = std::fs::read(e.unwrap().path()).unwrap();
        // As the fuzzer read them then (all text), and as it reads them now (knobs last).
        if let Some(text) = hostile::decode(&data) {
            let _ = hostile::exercise(&text);
        }
        if let Some((text, knobs)) = hostile::decode_with_knobs(&data) {
            let _ = hostile::exercise_with(&text, &knobs);
        }
        n += 1;
    }
    assert!(n > 0, "keep the fuzzer's crashes as regressions");
}

/// A load error must name a location: a line and column, or a field path, or the file.
fn names_a_location(e: &preset::PresetError) -> bool {
    e.position.is_some() || e.path.is_some()
}

fn ronish() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("Bench(".to_string()),
        Just(")".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just(",".to_string()),
        Just(":".to_string()),
        Just("name".to_string()),
        Just("sample_rate_hz".to_string()),
        Just("nominal".to_string()),
        Just("Discrete(num: [0.0, 1.0], den: [1.0, -0.5])".to_string()),
        Just("Nominal".to_string()),
        Just("\"x\"".to_string()),
        Just("NaN".to_string()),
        Just("-inf".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z_]{1,12}",
        "[ -~]{0,6}",
    ];
    prop::collection::vec(token, 0..60).prop_map(|v| v.join(" "))
}

proptest! {
    #![proptest_config(Config { cases: 400, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed), ..Config::default() })]

    #[test]
    fn random_ronish_text_never_panics(text in ronish()) {
        if let Err(e) = hostile::exercise(&text) {
            prop_assert!(names_a_location(&e), "no location in: {e}");
        }
    }

    /// Mutated presets through everything a user can ask (methods, margins, sweeps
    /// checked against direct simulation, traces, population members).
    #[test]
    fn mutations_of_shipped_presets_never_panic(
        which in 0usize..9,
        ops in prop::collection::vec(any::<u8>(), 0..48),
        knobs in prop::collection::vec(any::<u8>(), 8),
    ) {
        let bases: Vec<&str> = hostile::bases().collect();
        let base = bases[which % bases.len()];
        let text = hostile::mutate(base, &ops);
        if let Err(e) = hostile::exercise_with(&text, &knobs) {
            prop_assert!(names_a_location(&e), "no location in: {e}");
        }
    }
}

/// The fuzzer's seeds start from working benches: every raw seed (a shipped preset
/// followed by its 8 knob bytes) loads and runs everything the target runs.
#[test]
fn the_fuzz_seeds_are_valid_benches() {
    let dir = std::path::Path::new("fuzz/seeds/preset");
    let mut raw = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        let (text, knobs) = hostile::decode_with_knobs(&data).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("raw-") || name.starts_with("base-") {
            let r = hostile::exercise_with(&text, &knobs);
            assert!(r.is_ok(), "{name}: {r:?}");
            raw += 1;
        }
    }
    assert!(raw >= 4);
}

/// Every fuzz base (the forms no shipped preset writes out) is a working bench, and the
/// seeds reach each of them unmutated.
#[test]
fn every_fuzz_base_is_a_valid_bench_with_a_seed() {
    for (name, text) in hostile::FUZZ_BASES {
        let r = hostile::exercise(text);
        assert!(r.is_ok(), "{name}: {r:?}");
        let seed = std::path::Path::new("fuzz/seeds/preset").join(format!("base-{name}"));
        let (decoded, _) = hostile::decode_with_knobs(&std::fs::read(&seed).unwrap()).unwrap();
        assert_eq!(&decoded, text, "{}", seed.display());
    }
}
