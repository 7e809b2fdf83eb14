//! Final-state control, beside PI and CLI, on the NSS benchmark's 10-track seek,
//! feedforward alone (or `loop`), judged between the samples
//! (`cargo run --release --example final_state`).

use seekbench::{FeedforwardRun, SeekMethod, feedforward::Options, preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let study = preset::load_builtin("nss-hdd@10")?;
    let open = std::env::args().nth(1).as_deref() != Some("loop");
    let run = FeedforwardRun::new(
        &study,
        Options {
            intersample: 10,
            open_loop: open,
        },
    )?;
    let res = run.run()?;
    for r in &res.rows {
        println!(
            "{:<10} N {:>3}  worst {:>7}  median {:>7}  sampled {:>4}  over {:.3}  |u| {:.4}  |du| {:.4}",
            r.method.key(),
            r.steps,
            r.worst().map_or("-".into(), |w| format!("{w:.1}")),
            r.median().map_or("-".into(), |w| format!("{w:.1}")),
            r.worst_sampled().map_or("-".into(), |w| w.to_string()),
            r.overshoot(),
            r.peak_u(),
            r.peak_du()
        );
    }
    for m in SeekMethod::ALL {
        if let Some(b) = res.best(m, None) {
            println!("best {} N {} worst {:?}", m.key(), b.steps, b.worst());
        }
    }
    Ok(())
}
