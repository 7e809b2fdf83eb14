#![allow(missing_docs, clippy::unwrap_used)]
use seekbench::preset;
fn main() {
    let (_, text) = preset::BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    let s = preset::load_str(text).unwrap();
    let pop = s.population.clone().unwrap();
    for n in [1000usize, 10000] {
        let t0 = std::time::Instant::now();
        let r = s.run_population(&pop, n, 28).unwrap();
        println!("{n} members: {:?}  min PI {:?} CLI {:?} cli_vs_pi {:?}", t0.elapsed(), r.min_stats[0], r.min_stats[1], r.cli_vs_pi);
    }
}
