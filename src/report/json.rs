//! JSON as every output writes it: numbers in the shortest form that reads back, never
//! a negative zero (`-0.0` becomes `0.0`), non-finite numbers as `null`.

use serde::Serialize;

/// `v` as a JSON value with every negative zero made positive.
pub fn value(v: &impl Serialize) -> serde_json::Result<serde_json::Value> {
    let mut v = serde_json::to_value(v)?;
    plain_zeros(&mut v);
    Ok(v)
}

fn plain_zeros(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Number(n) => {
            if n.as_f64().is_some_and(|x| x == 0.0 && x.is_sign_negative()) {
                *v = Value::from(0.0);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(plain_zeros),
        Value::Object(map) => map.values_mut().for_each(plain_zeros),
        Value::Null | Value::Bool(_) | Value::String(_) => {}
    }
}

/// Compact JSON text of `v`.
pub fn to_string(v: &impl Serialize) -> serde_json::Result<String> {
    serde_json::to_string(&value(v)?)
}

/// Indented JSON text of `v`.
pub fn to_string_pretty(v: &impl Serialize) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&value(v)?)
}

#[cfg(test)]
mod tests {
    #[test]
    fn negative_zeros_are_written_as_zero_everywhere() {
        let v = serde_json::json!({"a": [-0.0, 1.5, {"b": -0.0}], "c": -0.0, "d": -2.0});
        let s = super::to_string(&v).unwrap();
        assert!(!s.contains("-0"), "{s}");
        assert!(s.contains("-2.0"));
    }
}
