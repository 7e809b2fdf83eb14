//! Small widgets of the bench.

pub mod plot;
