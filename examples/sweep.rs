//! The paper's study on the built-in disk drive: the shortest settle time each
//! architecture reaches on each true plant, and the desired settle times that reach it.
//!
//! `cargo run --release --example sweep` (the same numbers as `seekbench --batch disk-drive`).

use seekbench::{Arch, preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = preset::load_builtin("disk-drive")?;
    let sweep = study.sweep()?;
    let unit = study.time_unit();
    println!("{}: minimum settle time ta per case", study.name());
    for case in &sweep.cases {
        for arch in Arch::ALL {
            let text = match &case.arch[arch].minimum {
                Some(m) => {
                    let at: Vec<String> = m.at.iter().map(|v| format!("{v}")).collect();
                    format!(
                        "{:.2} units ({} samples) at td = {}",
                        m.samples as f64 / unit,
                        m.samples,
                        at.join(", ")
                    )
                }
                None => "never settles".to_string(),
            };
            println!("  {:<24} {:<3} {text}", case.case, arch.name());
        }
    }
    Ok(())
}
