//! Numbers as the bench prints them: the one place the TUI formats a number (screens,
//! status lines and exports alike).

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

/// Four significant digits, counted on the value as rounded (so that `1 − 1e-15` and
/// `1 + 1e-15` both print `1.000`, and `9.9996` prints `10.00`).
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
    // The decimal exponent of x rounded to four significant digits.
    let rounded = format!("{x:.3e}");
    let exponent: i32 = rounded
        .rsplit('e')
        .next()
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    let digits = (3 - exponent).clamp(0, 6) as usize;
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

/// Five significant digits without trailing zeros (`139.05`, `0.00312`): drawn
/// parameters as a user would write them.
pub(crate) fn sig5(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return sig(x);
    }
    let digits = (4 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Two decimals, never `-0.00`.
pub(crate) fn fixed2(x: f64) -> String {
    let s = format!("{x:.2}");
    if s == "-0.00" { "0.00".to_string() } else { s }
}

/// Four significant digits without trailing zeros (`0.05`, `-0.15`, `1.2e-5`).
pub(crate) fn sig_trim(x: f64) -> String {
    let s = sig(x);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_print_as_read() {
        assert_eq!(super::sig_trim(0.05), "0.05");
        assert_eq!(super::sig_trim(0.05 * 3.0), "0.15");
        assert_eq!(super::sig_trim(100.0), "100");
        assert_eq!(super::sig_trim(1.25e-5), "1.25e-5");
        assert_eq!(super::trim_float(-0.00001), "0");
        assert_eq!(super::fixed2(-0.001), "0.00");
        assert_eq!(super::sig5(139.051_234), "139.05");
        assert_eq!(super::sig5(0.003_12), "0.00312");
        assert_eq!(super::sig5(12_345_678.0), "12345678");
        assert_eq!(super::fixed2(-6.928_776), "-6.93");
    }

    #[test]
    fn four_significant_digits_do_not_depend_on_the_last_bit() {
        for x in [1.0 - 1e-15, 1.0, 1.0 + 1e-15, 0.999_96] {
            assert_eq!(super::sig(x), "1.000", "{x:e}");
        }
        assert_eq!(super::sig(-(1.0 - 1e-15)), "-1.000");
        assert_eq!(super::sig(9.999_6), "10.00");
        assert_eq!(super::sig(0.999_4), "0.9994");
        assert_eq!(super::sig(64.35), "64.35");
        assert_eq!(super::sig(12_345.0), "12345");
        assert_eq!(super::sig(0.000_5), "5.00e-4");
    }
}
