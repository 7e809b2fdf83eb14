//! The interactive bench (ratatui + crossterm).

use std::path::PathBuf;

/// Open the bench.
pub fn run(_paths: &[PathBuf], _ascii: bool) -> color_eyre::Result<()> {
    Err(color_eyre::eyre::eyre!(
        "the interactive bench is not built yet"
    ))
}
