//! The disk drive's design against its uncertain population: 200 drives drawn around the
//! nominal (reproducibly, from the preset's seed), each swept with PI and CLI; the median,
//! 95th percentile and worst of their shortest settle times.
//!
//! `cargo run --release --example population`

use seekbench::{Arch, PopulationRun, SettleTime, preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = preset::load_builtin("disk-drive")?;
    let run = PopulationRun::of(&study).ok_or("the disk drive declares a population")?;
    let members = 200;
    let shortest = study.sweep_values().len() - 1;
    let result = run.run(members, shortest);
    let text = |t: SettleTime| t.samples().map_or("not settled".into(), |k| k.to_string());
    println!(
        "{}: {members} members, minimum ta over the sweep [samples]",
        study.name()
    );
    for arch in Arch::ALL {
        let s = &result.min_stats[arch];
        println!(
            "  {:<3} median {}  p95 {}  worst {}  ({} of {} settle)",
            arch.name(),
            text(s.median),
            text(s.p95),
            text(s.worst),
            s.settled,
            s.count
        );
    }
    println!("  unstable or never settling: {:?}", result.troubled());
    Ok(())
}
