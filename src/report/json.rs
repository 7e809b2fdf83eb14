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

/// Indented JSON text of `v` written to `w` as it is serialized (no value tree, no
/// text held in memory): the same text as [`to_string_pretty`], for outputs as large
/// as a population's every member.
pub fn to_writer_pretty(w: impl std::io::Write, v: &impl Serialize) -> serde_json::Result<()> {
    let mut ser = serde_json::Serializer::with_formatter(w, Plain(PrettyFormatter::new()));
    v.serialize(&mut ser)
}

use serde_json::ser::{Formatter, PrettyFormatter};

/// [`PrettyFormatter`] writing every negative zero as `0.0` (`serde_json` writes
/// non-finite numbers as `null` itself).
struct Plain<'a>(PrettyFormatter<'a>);

impl Formatter for Plain<'_> {
    fn write_f64<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: f64) -> std::io::Result<()> {
        self.0.write_f64(w, if v == 0.0 { 0.0 } else { v })
    }
    fn write_f32<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: f32) -> std::io::Result<()> {
        self.0.write_f32(w, if v == 0.0 { 0.0 } else { v })
    }
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_array(w)
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array(w)
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_array_value(w, first)
    }
    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array_value(w)
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object(w)
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object(w)
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_object_key(w, first)
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object_value(w)
    }
    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object_value(w)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_streamed_text_is_the_pretty_text() {
        #[derive(serde::Serialize)]
        struct Doc {
            z: f64,
            a: Vec<Option<f64>>,
            nan: f64,
            inner: Vec<(String, f64)>,
            empty: Vec<u8>,
            none: Option<u8>,
        }
        let doc = Doc {
            z: -0.0,
            a: vec![Some(-0.0), None, Some(1.5e-300), Some(-2.0)],
            nan: f64::NAN,
            inner: vec![("mode0.hz".into(), 119.220_854_552_177_14)],
            empty: vec![],
            none: None,
        };
        let mut streamed = Vec::new();
        super::to_writer_pretty(&mut streamed, &doc).unwrap();
        assert_eq!(
            String::from_utf8(streamed).unwrap(),
            super::to_string_pretty(&doc).unwrap()
        );
    }

    #[test]
    fn negative_zeros_are_written_as_zero_everywhere() {
        let v = serde_json::json!({"a": [-0.0, 1.5, {"b": -0.0}], "c": -0.0, "d": -2.0});
        let s = super::to_string(&v).unwrap();
        assert!(!s.contains("-0"), "{s}");
        assert!(s.contains("-2.0"));
    }
}
