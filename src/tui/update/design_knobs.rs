//! The knobs that rebuild the study on screen: the inversion method and the judge's
//! points per sample.

use crate::{inverse::Method, study::Study, tui::app::App};

/// Invert with the next method that is defined for this preset, at the current band
/// (population members opened as cases are dropped: they belong to the previous
/// design's comparison).
pub(super) fn cycle_method(app: &mut App) {
    let (Some(base), Some(band)) = (app.preset_study().cloned(), app.band()) else {
        return;
    };
    let current = app
        .study()
        .map_or(base.design().method(), |s| s.design().method());
    let points = app.study().map_or(base.intersample(), Study::intersample);
    let all = Method::ALL;
    let start = all
        .iter()
        .position(|m| m.kind() == current.kind())
        .unwrap_or(all.len() - 1);
    let mut skipped = Vec::new();
    for step in 1..=all.len() {
        let m = all[(start + step) % all.len()];
        if let Ok(s) = base
            .with_band(band)
            .and_then(|s| s.with_method(m))
            .and_then(|s| s.with_intersample(points))
        {
            app.install(s);
            app.status = Some(if skipped.is_empty() {
                format!("inversion: {}", m.name())
            } else {
                format!(
                    "inversion: {} ({} undefined here)",
                    m.name(),
                    skipped.join(", ")
                )
            });
            return;
        }
        skipped.push(m.name());
    }
    app.status = Some("no other inversion method is defined for this plant".into());
}

/// Judge the seeks between the samples, 10 points per sample (or the bench's own
/// `intersample`), or at the samples again.
pub(super) fn cycle_intersample(app: &mut App) {
    let Some(study) = app.study().cloned() else {
        return;
    };
    let from_bench = app.preset_study().map_or(1, Study::intersample);
    let next = match study.intersample() {
        1 if from_bench > 1 => from_bench,
        1 => 10,
        _ => 1,
    };
    match study.with_intersample(next) {
        Ok(s) => {
            let judged = s
                .cases()
                .iter()
                .any(|c| c.family.as_ref().is_some_and(|f| f.sampled(s.fs()).is_ok()));
            app.install(s);
            app.status = Some(match (next, judged) {
                (1, _) => "judged at the samples".into(),
                (m, true) => format!(
                    "judged between the samples too, {m} points per sample (cases with a \
                     continuous model)"
                ),
                (m, false) => format!(
                    "{m} points per sample asked, but no case here has a continuous model: \
                     judged at the samples"
                ),
            });
        }
        Err(e) => app.status = Some(format!("cannot judge between the samples: {e}")),
    }
}
