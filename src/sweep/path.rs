//! Dotted paths into a scene's JSON: `assembly.turns`, `loads.0.force.1`,
//! `materials.steel.E`. A segment that is a number indexes an array; any other
//! segment names an object's key.

use serde_json::{Map, Value};

/// How a path met the scene when a value was put there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placed {
    /// The path existed: its value was replaced.
    Replaced,
    /// A key on the path was missing and was added (valid only if the scene then
    /// parses: the scene format rejects unknown keys).
    Added,
}

/// The segments of a dotted path (an error for an empty path or segment).
pub fn segments(path: &str) -> Result<Vec<&str>, String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("a path is keys and indices joined by dots, none empty".into());
    }
    Ok(parts)
}

/// The value at `path`, if there is one.
pub fn get<'v>(root: &'v Value, path: &str) -> Option<&'v Value> {
    let mut at = root;
    for seg in segments(path).ok()? {
        at = match at {
            Value::Array(a) => a.get(seg.parse::<usize>().ok()?)?,
            Value::Object(o) => o.get(seg)?,
            _ => return None,
        };
    }
    Some(at)
}

/// Put `value` at `path`, adding missing object keys on the way (intermediate ones
/// as empty objects). Errors: an index into an array that is out of range or not a
/// number, or a path that goes through a number, string, boolean or null.
pub fn set(root: &mut Value, path: &str, value: Value) -> Result<Placed, String> {
    let segs = segments(path)?;
    let mut placed = Placed::Replaced;
    let mut at = root;
    for (k, seg) in segs.iter().enumerate() {
        let last = k + 1 == segs.len();
        at = match at {
            Value::Array(a) => {
                let i: usize = seg
                    .parse()
                    .map_err(|_| format!("`{seg}` indexes an array: expected a number"))?;
                let len = a.len();
                a.get_mut(i).ok_or_else(|| {
                    format!("index {i} out of range (the array has {len} elements)")
                })?
            }
            Value::Object(o) => {
                if !o.contains_key(*seg) {
                    placed = Placed::Added;
                    let fresh = if last {
                        Value::Null
                    } else {
                        Value::Object(Map::new())
                    };
                    o.insert(seg.to_string(), fresh);
                }
                o.get_mut(*seg).expect("inserted above")
            }
            other => {
                return Err(format!(
                    "`{}` is {}, not an object or array",
                    segs[..k].join("."),
                    kind(other)
                ))
            }
        };
    }
    *at = value;
    Ok(placed)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn paths_replace_index_and_add() {
        let mut v = json!({"a": {"b": 1}, "l": [{"f": [0, 1, 2]}]});
        assert_eq!(set(&mut v, "a.b", json!(2)), Ok(Placed::Replaced));
        assert_eq!(set(&mut v, "l.0.f.1", json!(5)), Ok(Placed::Replaced));
        assert_eq!(set(&mut v, "a.c.d", json!(true)), Ok(Placed::Added));
        assert_eq!(
            v,
            json!({"a": {"b": 2, "c": {"d": true}}, "l": [{"f": [0, 5, 2]}]})
        );
        assert_eq!(get(&v, "l.0.f.2"), Some(&json!(2)));
        assert_eq!(get(&v, "l.1"), None);
        assert!(set(&mut v, "l.3.f", json!(1))
            .unwrap_err()
            .contains("out of range"));
        assert!(set(&mut v, "l.x", json!(1))
            .unwrap_err()
            .contains("expected a number"));
        assert!(set(&mut v, "a.b.c", json!(1))
            .unwrap_err()
            .contains("a number"));
        assert!(set(&mut v, "a..b", json!(1)).is_err());
    }
}
