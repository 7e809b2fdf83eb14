//! Numbers as the screens print them.

/// A float without trailing zeros (`5`, `0.5`, `2.25`).
pub(crate) fn trim_float(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A settle time as `2.50 (10)`, or `not settled`.
pub(crate) fn ta_text(t: crate::seek::SettleTime, unit: f64) -> String {
    match t {
        crate::seek::SettleTime::Settled(k) => format!("{:.2} ({k})", k as f64 / unit),
        crate::seek::SettleTime::Unconfirmed(k) => {
            format!("unconfirmed ({:.2}?)", k as f64 / unit)
        }
        crate::seek::SettleTime::NotSettled => "not settled".to_string(),
    }
}

/// Four significant digits.
pub(crate) fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 1e-12 {
        return "0".to_string();
    }
    if x.abs() < 1e-3 {
        return format!("{x:.2e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.digits$}")
}

/// A frequency as `600 Hz` or `2.53 kHz`.
pub(crate) fn hz(f: f64) -> String {
    if f >= 1000.0 {
        format!("{:.3} kHz", f / 1000.0)
    } else {
        format!("{f:.1} Hz")
    }
}
