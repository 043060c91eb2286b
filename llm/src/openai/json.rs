//! A JSON tree whose objects keep their keys in the order they were built.
//!
//! `serde_json::Value` sorts object keys (the workspace does not enable serde_json's
//! `preserve_order`, and enabling it here would change every crate's output), but order
//! matters twice here: a grammar-constrained server (llama.cpp, vLLM) generates an
//! object's properties in the order its schema lists them, so `tool` must come before
//! `args`; and the normalised answer lists `tool`, `args`, `reason`, with `args` in the
//! tool's argument order.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};
use serde_json::Value;

/// A JSON value; objects are key-value pairs in insertion order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Json {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number.
    Number(serde_json::Number),
    /// A string.
    String(String),
    /// An array.
    Array(Vec<Json>),
    /// An object, keys in this order.
    Object(Vec<(String, Json)>),
}

impl Json {
    /// An object from its pairs, in order.
    pub(crate) fn object<K: Into<String>>(pairs: impl IntoIterator<Item = (K, Json)>) -> Self {
        Self::Object(pairs.into_iter().map(|(k, v)| (k.into(), v)).collect())
    }

    /// A string.
    pub(crate) fn str(text: impl Into<String>) -> Self {
        Self::String(text.into())
    }

    /// An integer.
    pub(crate) fn uint(n: u64) -> Self {
        Self::Number(n.into())
    }

    /// A floating-point number (`null` if it is not finite, as JSON has no such number).
    pub(crate) fn float(x: f64) -> Self {
        serde_json::Number::from_f64(x).map_or(Self::Null, Self::Number)
    }

    /// The compact JSON text.
    pub(crate) fn to_text(&self) -> String {
        // Serialising this tree cannot fail: every key is a string and every number finite.
        serde_json::to_string(self).unwrap_or_default()
    }
}

impl From<Value> for Json {
    /// Object keys come out in `Value`'s order (sorted).
    fn from(value: Value) -> Self {
        match value {
            Value::Null => Self::Null,
            Value::Bool(b) => Self::Bool(b),
            Value::Number(n) => Self::Number(n),
            Value::String(s) => Self::String(s),
            Value::Array(items) => Self::Array(items.into_iter().map(Self::from).collect()),
            Value::Object(map) => {
                Self::Object(map.into_iter().map(|(k, v)| (k, v.into())).collect())
            }
        }
    }
}

impl Serialize for Json {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Null => serializer.serialize_unit(),
            Self::Bool(b) => serializer.serialize_bool(*b),
            Self::Number(n) => n.serialize(serializer),
            Self::String(s) => serializer.serialize_str(s),
            Self::Array(items) => {
                let mut seq = serializer.serialize_seq(Some(items.len()))?;
                for item in items {
                    seq.serialize_element(item)?;
                }
                seq.end()
            }
            Self::Object(pairs) => {
                let mut map = serializer.serialize_map(Some(pairs.len()))?;
                for (key, value) in pairs {
                    map.serialize_entry(key, value)?;
                }
                map.end()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_keep_insertion_order() {
        let json = Json::object([
            ("tool", Json::str("direct_move")),
            (
                "args",
                Json::object([("y", Json::float(2.5)), ("x", Json::uint(1))]),
            ),
            ("reason", Json::str("a \"quoted\" reason")),
        ]);
        assert_eq!(
            json.to_text(),
            r#"{"tool":"direct_move","args":{"y":2.5,"x":1},"reason":"a \"quoted\" reason"}"#
        );
    }

    #[test]
    fn non_finite_floats_become_null() {
        assert_eq!(Json::float(f64::NAN), Json::Null);
    }
}
