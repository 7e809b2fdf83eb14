//! Step metrics against python-control's `step_info`: the committed fixture
//! (`tests/fixtures/python-control/step_info.json`, made by its `step_info.py` from the
//! `--trace` of each seek) holds python-control's figures for twelve seeks of six
//! presets (nonminimum-phase undershoot, unmodeled modes, an absolute band); here each
//! seek is simulated again and measured by seekbench's own [`StepInfo`] and settle time.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seekbench::{inverse::Arch, preset, seek::StepInfo};
use serde_json::Value;

fn fixture() -> Value {
    let path = format!(
        "{}/tests/fixtures/python-control/step_info.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * b.abs().max(1.0),
        "{what}: seekbench {a} against python-control {b}"
    );
}

#[test]
fn step_metrics_match_python_control() {
    let f = fixture();
    let seeks = f["seeks"].as_array().unwrap();
    assert_eq!(seeks.len(), 12);
    for s in seeks {
        let id = s["preset"].as_str().unwrap();
        let case = s["case"].as_str().unwrap();
        let what = format!("{id} / {case} / {}", s["arch"]);
        let study = preset::load_builtin(id).unwrap();
        let arch = Arch::from_key(s["arch"].as_str().unwrap()).unwrap();
        let i = study.case_index(case).unwrap();
        let seek = study.seek(i, arch, s["td"].as_f64().unwrap()).unwrap();
        let y = &seek.signals.y;
        assert_eq!(y.len() as u64, s["samples"].as_u64().unwrap(), "{what}");
        let target = s["target"].as_f64().unwrap();
        assert_eq!(target, study.distance(), "{what}");
        let m = StepInfo::of(y, target).unwrap();
        assert_eq!(
            m,
            seek.metrics.step.unwrap(),
            "{what}: the seek carries its metrics"
        );
        let p = &s["step_info"];
        let num = |k: &str| p[k].as_f64().unwrap();
        assert_eq!(
            m.rise_samples.map(|k| k as f64),
            Some(num("RiseTime")),
            "{what}"
        );
        assert_eq!(m.peak_samples as f64, num("PeakTime"), "{what}");
        close(m.peak, num("Peak"), &format!("{what} peak"));
        close(
            m.settling_min.unwrap(),
            num("SettlingMin"),
            &format!("{what} min"),
        );
        close(
            m.settling_max.unwrap(),
            num("SettlingMax"),
            &format!("{what} max"),
        );
        close(
            m.overshoot_pct,
            num("Overshoot"),
            &format!("{what} overshoot"),
        );
        close(
            m.undershoot_pct,
            num("Undershoot"),
            &format!("{what} undershoot"),
        );
        // python-control's settling time on the bench's band is seekbench's settle time.
        assert_eq!(
            seek.settle.samples().map(|k| k as f64),
            Some(num("SettlingTime")),
            "{what}"
        );
    }
    // The fixture exercises what the metrics are for.
    let any = |k: &str| {
        seeks
            .iter()
            .any(|s| s["step_info"][k].as_f64().unwrap() > 1.0)
    };
    assert!(any("Undershoot") && any("Overshoot"));
}

/// The batch's step metrics (every sweep point of every case, the feedforward shared by
/// the cases) are those of each seek simulated on its own.
#[test]
fn every_sweep_point_has_its_own_seeks_metrics() {
    for id in ["disk-drive", "wafer-stage", "nss-hdd@10"] {
        let study = preset::load_builtin(id).unwrap();
        let sweep = study.sweep().unwrap();
        let all = study.step_infos(&sweep).unwrap();
        assert_eq!(all.len(), study.cases().len());
        for (i, per_arch) in all.iter().enumerate() {
            let cl = study.case_loop(i).unwrap();
            for arch in Arch::ALL {
                assert_eq!(per_arch[arch].len(), sweep.values.len());
                for (&v, got) in sweep.values.iter().zip(&per_arch[arch]) {
                    let seek = study.seek_on(&cl, arch, v);
                    assert_eq!(*got, seek.metrics.step, "{id} case {i} {arch:?} at {v}");
                }
            }
        }
    }
}
