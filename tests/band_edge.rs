//! The sweep finds knife-edge settle times (decided at the band edge: a band 1e-9
//! narrower settles later) in its own convolution scans; here every shipped preset's
//! flags, case by case and td by td, are checked against direct simulation.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seekbench::{inverse::Arch, preset, seek};

#[test]
fn the_sweeps_band_edge_flags_equal_direct_simulation() {
    let mut flagged = 0;
    let mut checked = 0;
    for src in preset::expand(preset::builtin()) {
        let study = src.load().unwrap();
        let sweep = study.sweep().unwrap();
        for (i, c) in sweep.cases.iter().enumerate() {
            for a in Arch::ALL {
                for (j, &v) in sweep.values.iter().enumerate() {
                    let s = study.seek(i, a, v).unwrap();
                    let direct = s.settle.is_settled()
                        && seek::decided_at_band_edge(&s.signals.y, study.distance(), study.band());
                    assert_eq!(
                        c.arch[a].band_edge[j], direct,
                        "{} case {} {a:?} td {v}",
                        src.id, c.case
                    );
                    assert_eq!(
                        c.arch[a].ta[j], s.settle,
                        "{} case {} {a:?} td {v}",
                        src.id, c.case
                    );
                    flagged += usize::from(direct);
                    checked += 1;
                }
            }
        }
    }
    // The shipped presets hold knife edges (the minimum-phase stage's nominal among them).
    assert!(flagged > 0 && checked > 1000, "{flagged} of {checked}");
}
