//! The golden gate's comparison: the recorded JSON tree and the fresh one walked side by
//! side, so that every field a report records is compared, including the next one added.
//!
//! - integers (settle times in samples, counts, orders) must be equal;
//! - other numbers agree to [`RELATIVE_TOLERANCE`];
//! - strings, booleans and `null` must be equal;
//! - a field or element present on one side only is named;
//! - arrays whose elements are named (`name`, `arch` or `id`) are matched by name, so a
//!   case added or removed is one line, not a shift of every case after it.
//!
//! Each difference is one line naming its path, e.g.
//! `disk-drive: cases["nominal"].arch["pi"].ta_samples[3] (td 7.25): 9 → 10`.

use std::fmt::Write as _;

use serde_json::Value;

/// Relative tolerance for every number that is not an integer (margins come from a
/// bisection refined to machine precision, so 1e-9 leaves only rounding differences
/// between platforms).
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// Absolute difference below which two numbers agree whatever their size: a quantity that
/// is zero in exact arithmetic (the overshoot of CLI's FIR response on its nominal plant)
/// comes out as the rounding of the numbers it is computed from (about 1e-13 % of the
/// move), which no relative tolerance absorbs. 1e-12 is far below the resolution of every
/// number a report holds (ms, samples, dB, degrees, % of the move).
pub const ABSOLUTE_FLOOR: f64 = 1e-12;

/// Most lines reported for one preset; the rest are counted.
const MAX_LINES: usize = 200;

/// The sweep of the fresh report, to name the sweep value of an array element.
struct Sweep<'a> {
    of: &'a str,
    values: Vec<f64>,
}

struct Walk<'a> {
    sweep: Option<Sweep<'a>>,
    out: Vec<String>,
    more: usize,
}

/// Every difference between a golden tree `old` and a fresh one `new` of preset `id`.
pub fn diff(id: &str, old: &Value, new: &Value) -> Vec<String> {
    let sweep = new.get("sweep").and_then(Value::as_array).map(|v| Sweep {
        of: new
            .get("sweep_of")
            .and_then(Value::as_str)
            .unwrap_or("sweep"),
        values: v.iter().filter_map(Value::as_f64).collect(),
    });
    let mut w = Walk {
        sweep,
        out: Vec::new(),
        more: 0,
    };
    w.value(&format!("{id}: "), "", old, new);
    if w.more > 0 {
        w.out
            .push(format!("{id}: … and {} more difference(s)", w.more));
    }
    w.out
}

/// Whether two numbers agree: integers exactly, others to the relative tolerance or the
/// absolute floor.
fn numbers_agree(a: &serde_json::Number, b: &serde_json::Number) -> bool {
    let int = |n: &serde_json::Number| n.is_i64() || n.is_u64();
    if int(a) && int(b) {
        return a == b;
    }
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => {
            let off = (x - y).abs();
            x == y || off <= ABSOLUTE_FLOOR || off <= RELATIVE_TOLERANCE * x.abs().max(y.abs())
        }
        _ => false,
    }
}

/// A value as a line shows it: scalars as JSON, containers by their size.
fn show(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("[{} item(s)]", a.len()),
        Value::Object(m) => format!("{{{} field(s)}}", m.len()),
        other => other.to_string(),
    }
}

/// The name an array element is matched by, if it has one.
fn element_name(v: &Value) -> Option<&str> {
    ["name", "arch", "id"]
        .iter()
        .find_map(|k| v.get(k).and_then(Value::as_str))
}

/// The names of every element, if every element has one and none repeats.
fn names(items: &[Value]) -> Option<Vec<&str>> {
    let names: Option<Vec<&str>> = items.iter().map(element_name).collect();
    let names = names?;
    let mut sorted = names.clone();
    sorted.sort_unstable();
    sorted.dedup();
    (sorted.len() == names.len()).then_some(names)
}

impl Walk<'_> {
    fn push(&mut self, line: String) {
        if self.out.len() < MAX_LINES {
            self.out.push(line);
        } else {
            self.more += 1;
        }
    }

    /// `prefix` is `id: `; `path` the path so far (empty at the root).
    fn value(&mut self, prefix: &str, path: &str, old: &Value, new: &Value) {
        let at = |p: &str| at(prefix, p);
        match (old, new) {
            (Value::Object(o), Value::Object(n)) => {
                for (k, ov) in o {
                    let p = join_key(path, k);
                    match n.get(k) {
                        Some(nv) => self.value(prefix, &p, ov, nv),
                        None => self.push(format!("{} removed (was {})", at(&p), show(ov))),
                    }
                }
                for (k, nv) in n {
                    if !o.contains_key(k) {
                        let p = join_key(path, k);
                        self.push(format!("{} new (not in the golden): {}", at(&p), show(nv)));
                    }
                }
            }
            (Value::Array(o), Value::Array(n)) => self.array(prefix, path, o, n),
            (Value::Number(a), Value::Number(b)) if numbers_agree(a, b) => {}
            (a, b) if a == b => {}
            (a, b) => self.push(format!("{} {} → {}", at(path), show(a), show(b))),
        }
    }

    fn array(&mut self, prefix: &str, path: &str, old: &[Value], new: &[Value]) {
        if let (Some(on), Some(nn)) = (names(old), names(new)) {
            for (ov, name) in old.iter().zip(&on) {
                let p = format!("{path}[{name:?}]");
                match nn.iter().position(|m| m == name) {
                    Some(j) => self.value(prefix, &p, ov, &new[j]),
                    None => self.push(format!("{} removed", at(prefix, &p))),
                }
            }
            for name in nn.iter().filter(|m| !on.contains(m)) {
                let p = format!("{path}[{name:?}]");
                self.push(format!("{} new (not in the golden)", at(prefix, &p)));
            }
            return;
        }
        if old.len() != new.len() {
            self.push(format!(
                "{} {} item(s) → {}",
                at(prefix, path),
                old.len(),
                new.len()
            ));
        }
        let sweep_aligned = !path.ends_with("sweep")
            && self
                .sweep
                .as_ref()
                .is_some_and(|s| s.values.len() == new.len() && new.len() > 1);
        for (i, (ov, nv)) in old.iter().zip(new).enumerate() {
            let mut p = format!("{path}[{i}]");
            if let (true, Some(s)) = (sweep_aligned, &self.sweep) {
                let _ = write!(p, " ({} {})", s.of, crate::error::Short(s.values[i]));
            }
            self.value(prefix, &p, ov, nv);
        }
    }
}

/// `id: path:`, or `id:` at the root.
fn at(prefix: &str, path: &str) -> String {
    if path.is_empty() {
        prefix.trim_end_matches(' ').to_string()
    } else {
        format!("{prefix}{path}:")
    }
}

fn join_key(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::diff;

    #[test]
    fn equal_trees_have_no_difference() {
        let v = json!({"a": [1, 2.5, {"name": "x", "b": null}], "c": true});
        assert!(diff("p", &v, &v).is_empty());
    }

    #[test]
    fn every_kind_of_change_is_named_by_its_path() {
        let old = json!({
            "sweep_of": "td", "sweep": [2.0, 1.0],
            "cases": [{"name": "nominal", "ta": [3, null], "m": 1.0}, {"name": "gone"}],
            "flag": false, "old_field": 1
        });
        let new = json!({
            "sweep_of": "td", "sweep": [2.0, 1.0],
            "cases": [{"name": "nominal", "ta": [4, null], "m": 1.0 + 1e-12}, {"name": "added"}],
            "flag": true, "new_field": "x"
        });
        let d = diff("p", &old, &new);
        assert_eq!(
            d,
            [
                r#"p: cases["nominal"].ta[0] (td 2): 3 → 4"#,
                r#"p: cases["gone"]: removed"#,
                r#"p: cases["added"]: new (not in the golden)"#,
                "p: flag: false → true",
                "p: old_field: removed (was 1)",
                r#"p: new_field: new (not in the golden): "x""#,
            ]
        );
    }

    #[test]
    fn integers_are_exact_and_floats_agree_to_the_tolerance() {
        assert_eq!(diff("p", &json!({"k": 10}), &json!({"k": 11})).len(), 1);
        assert!(diff("p", &json!({"x": 1.0}), &json!({"x": 1.0 + 1e-12})).is_empty());
        assert_eq!(
            diff("p", &json!({"x": 1.0}), &json!({"x": 1.0 + 1e-6})).len(),
            1
        );
        assert_eq!(diff("p", &json!([1, 2]), &json!([1, 2, 3])).len(), 1);
    }

    #[test]
    fn the_rounding_of_a_zero_agrees_and_a_small_number_that_moved_does_not() {
        // An overshoot of 0 % computed as rounding, two ways.
        let (a, b) = (6.661_338_147_750_939e-14, 1.110_223_024_625_156_5e-13);
        assert!(diff("p", &json!({"o": a}), &json!({"o": b})).is_empty());
        assert!(diff("p", &json!({"o": 0.0}), &json!({"o": b})).is_empty());
        // Above the floor the relative tolerance rules again.
        assert_eq!(
            diff("p", &json!({"o": 1e-11}), &json!({"o": 2e-11})).len(),
            1
        );
        assert_eq!(
            diff("p", &json!({"o": 1e-3}), &json!({"o": 1e-3 + 1e-11})).len(),
            1
        );
    }
}
