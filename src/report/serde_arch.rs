//! [`PerArch`] in files: a two-element list, PI then CLI (the order of every table).

use serde::{Deserialize, Deserializer, Serialize, Serializer, ser::SerializeSeq};

use crate::inverse::PerArch;

impl<T: Serialize> Serialize for PerArch<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(2))?;
        seq.serialize_element(&self.pi)?;
        seq.serialize_element(&self.cli)?;
        seq.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for PerArch<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let [pi, cli] = <[T; 2]>::deserialize(d)?;
        Ok(PerArch { pi, cli })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_element_list() {
        let v = PerArch::new(Some(3_usize), None);
        let s = serde_json::to_string(&v).unwrap_or_default();
        assert_eq!(s, "[3,null]");
        let back: PerArch<Option<usize>> = serde_json::from_str(&s).unwrap_or_default();
        assert_eq!(back, v);
        assert!(serde_json::from_str::<PerArch<usize>>("[1]").is_err());
    }
}
