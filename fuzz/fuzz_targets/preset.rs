//! The bench under fuzzing: arbitrary bytes, and structured mutations of the shipped
//! presets, through parse and validate, then what a user can ask of a bench (methods,
//! margins, frequency responses, sweeps, traces, population members), with the
//! invariant "a sweep's settle time equals the directly simulated seek's" checked on
//! the way (`seekbench::preset::hostile::exercise_with`). Any panic, hang or abort is a
//! bug; errors are the expected outcome for most inputs.
//!
//! Run: `cargo fuzz run preset -s none` (from the repository root; stable toolchain).
#![no_main]

use libfuzzer_sys::fuzz_target;
use seekbench::preset::hostile;

fuzz_target!(|data: &[u8]| {
    if let Some((text, knobs)) = hostile::decode_with_knobs(data) {
        let _ = hostile::exercise_with(&text, &knobs);
    }
});
