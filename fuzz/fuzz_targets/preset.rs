//! The preset loader under fuzzing: arbitrary bytes, and structured mutations of the
//! shipped presets, through parse + validate + one seek of each architecture
//! (`seekbench::preset::hostile`). Any panic, hang or abort is a bug; errors are the
//! expected outcome for most inputs.
//!
//! Run: `cargo fuzz run preset -s none` (from the repository root; stable toolchain).
#![no_main]

use libfuzzer_sys::fuzz_target;
use seekbench::preset::hostile;

fuzz_target!(|data: &[u8]| {
    if let Some(text) = hostile::decode(data) {
        let _ = hostile::exercise(&text);
    }
});
