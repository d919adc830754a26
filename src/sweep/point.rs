//! One point of a sweep: the values it sets, the scene they make, and its id.
//!
//! The id is the SHA-256 (lower-case hex) of the point scene's canonical JSON:
//! object keys sorted at every level, no whitespace, numbers as serde_json
//! writes them (the shortest text that reads back to the same f64), strings
//! with JSON's escapes. The same scene has the same id on any machine, in any
//! run and in any version of rodnet, whichever sweep it came from.

use serde_json::Value;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;

/// A point: its id, the varied values by their paths (in the sweep's order), its scene.
#[derive(Clone, Debug)]
pub struct Point {
    /// SHA-256 of the canonical JSON of `scene` (64 hex digits).
    pub id: String,
    /// Each varied path and the value the point gives it.
    pub values: Vec<(String, Value)>,
    /// The scene (the base with the values put in).
    pub scene: Value,
    /// The text of DIR/points/<id>/scene.json: the scene with the file names it holds made
    /// absolute (`definition::runnable`), as checked before anything runs.
    pub text: String,
}

impl Point {
    /// A point from its values, its scene and its file's text; the id is computed here,
    /// from the scene.
    pub fn new(values: Vec<(String, Value)>, scene: Value, text: String) -> Self {
        Point {
            id: id(&scene),
            values,
            scene,
            text,
        }
    }
}

/// The canonical JSON text of a value (the module doc's rules).
pub fn canonical(v: &Value) -> String {
    let mut out = String::new();
    write_canonical(v, &mut out);
    out
}

fn write_canonical(v: &Value, out: &mut String) {
    match v {
        Value::Object(o) => {
            let mut keys: Vec<&String> = o.keys().collect();
            keys.sort();
            out.push('{');
            for (k, key) in keys.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*key).clone()).to_string());
                out.push(':');
                write_canonical(&o[*key], out);
            }
            out.push('}');
        }
        Value::Array(a) => {
            out.push('[');
            for (k, x) in a.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_canonical(x, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

/// The id of a scene: SHA-256 of its canonical JSON, in hex.
pub fn id(scene: &Value) -> String {
    let digest = Sha256::digest(canonical(scene).as_bytes());
    let mut hex = String::with_capacity(64);
    for b in digest {
        let _ = write!(hex, "{b:02x}");
    }
    hex
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_id_is_the_sha256_of_sorted_compact_json() {
        let v = json!({"b": 1, "a": [1.5, "x"]});
        assert_eq!(canonical(&v), r#"{"a":[1.5,"x"],"b":1}"#);
        // sha256 of the text above, by an independent implementation (Python's hashlib)
        assert_eq!(
            id(&v),
            "27edd5497e48a293750749399a10333aae187927cecaf38c5ac50f54bbaa13b7"
        );
        // key order does not matter; values do
        assert_eq!(id(&json!({"a": [1.5, "x"], "b": 1})), id(&v));
        assert_ne!(id(&json!({"a": [1.5, "x"], "b": 2})), id(&v));
    }
}
