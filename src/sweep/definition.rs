//! The sweep file: a base scene, the values to vary by their paths, and how they
//! combine; expanded into points, every one checked before anything runs.
//!
//! ```json
//! {"base": "case1.json",                  // relative to the sweep file, or an inline scene
//!  "vary": {"assembly.turns": [1, 2, 3],   // a list ...
//!           "assembly.height": {"from": 0.3, "to": 0.9, "count": 7}},  // ... or a range
//!  "combine": "product"}                   // or "zip"
//! ```
//!
//! A range gives from + i (to - from)/(count - 1), i = 0..count-1, rounded to 12
//! significant digits (count = 1 gives `from`); integers when `from` and `to` are
//! integers and the value is whole. `product` makes every combination, the first
//! path varying slowest (nested loops in the order written); `zip` takes the i-th
//! value of every path, which must all have as many values. A key of several paths
//! joined by commas (`"assembly.height,continuation.to_height"`) varies them together:
//! each of its values is a list of one value per path. `vary` may also be a list of
//! such blocks: the points of each block, one after the other (a study that is not
//! one product).

use super::path::{self, Placed};
use super::point::Point;
use crate::scene::load::{located, read_limited};
use serde::de::{MapAccess, Visitor};
use serde::Deserialize;
use serde_json::{Number, Value};
use std::path::Path;

/// How the varied values combine into points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination (the default).
    #[default]
    Product,
    /// The i-th value of every path together.
    Zip,
}

/// A sweep read and expanded: its points, in the order of the definition.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Every varied path, in the order first written.
    pub paths: Vec<String>,
    /// How they combine.
    pub combine: Combine,
    /// The points, every one a valid scene.
    pub points: Vec<Point>,
}

/// A bad sweep file: the file and what is wrong in it (naming the point and the path).
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct SweepError {
    /// The sweep file as given.
    pub file: String,
    /// What is wrong, and where.
    pub message: String,
    /// A file could not be read (exit 1) rather than being invalid (exit 2).
    pub io: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    base: Value,
    vary: VaryDef,
    #[serde(default)]
    combine: Combine,
}

/// `vary`: one block of paths, or a list of blocks whose points are concatenated.
#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "an object from paths to values, or a list of such objects"
)]
enum VaryDef {
    One(Ordered),
    Blocks(Vec<Ordered>),
}

/// A JSON object's entries in the order written (serde_json's map sorts its keys).
struct Ordered(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Ordered {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object from paths to values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Ordered, A::Error> {
                let mut v = vec![];
                while let Some((k, x)) = m.next_entry::<String, Value>()? {
                    v.push((k, x));
                }
                Ok(Ordered(v))
            }
        }
        d.deserialize_map(V)
    }
}

/// Read a sweep file and expand it ([`parse`]).
pub fn load(path: &Path) -> Result<Sweep, SweepError> {
    let file = path.display().to_string();
    let bytes = read_limited(path).map_err(|r| SweepError {
        file: file.clone(),
        message: r.message,
        io: r.io,
    })?;
    parse(&bytes, path.parent().unwrap_or(Path::new(".")), &file)
}

/// Parse a sweep file's bytes (`dir`: the directory a base file name is relative to,
/// `file`: the name for messages), expand its points and check every one: the values
/// are put in the base scene, which must then parse, pass the scene checks and build.
pub fn parse(bytes: &[u8], dir: &Path, file: &str) -> Result<Sweep, SweepError> {
    let fail = |message: String| SweepError {
        file: file.to_string(),
        message,
        io: false,
    };
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let def: SweepFile =
        serde_path_to_error::deserialize(&mut de).map_err(|e| fail(located(e).to_string()))?;
    let (base, base_dir) = match def.base {
        Value::String(name) => {
            let p = dir.join(&name);
            let bytes = read_limited(&p).map_err(|r| SweepError {
                file: file.to_string(),
                message: format!("base: {}: {}", p.display(), r.message),
                io: r.io,
            })?;
            let v: Value = serde_json::from_slice(&bytes).map_err(|e| {
                fail(format!(
                    "base: {}: line {}, column {}: not JSON",
                    p.display(),
                    e.line(),
                    e.column()
                ))
            })?;
            (v, p.parent().unwrap_or(dir).to_path_buf())
        }
        v @ Value::Object(_) => (v, dir.to_path_buf()),
        _ => {
            return Err(fail(
                "base: expected a scene file's name or an inline scene".into(),
            ))
        }
    };
    let blocks = match def.vary {
        VaryDef::One(b) => vec![b],
        VaryDef::Blocks(b) => b,
    };
    if blocks.is_empty() || blocks.iter().any(|b| b.0.is_empty()) {
        return Err(fail("vary: nothing to vary".into()));
    }
    let mut paths: Vec<String> = vec![];
    let mut points: Vec<Point> = vec![];
    for (bk, block) in blocks.into_iter().enumerate() {
        let at = |key: &str| {
            if bk == 0 {
                format!("vary.{key}")
            } else {
                format!("vary.{bk}.{key}")
            }
        };
        let mut vary = vec![];
        for (key, spec) in block.0 {
            let keys: Vec<String> = key.split(',').map(|k| k.trim().to_string()).collect();
            for k in &keys {
                path::segments(k).map_err(|m| fail(format!("{}: {m}", at(&key))))?;
                if !paths.contains(k) {
                    paths.push(k.clone());
                }
            }
            let vals = values(&spec).map_err(|m| fail(format!("{}: {m}", at(&key))))?;
            if keys.len() > 1 {
                if let Some(bad) = vals
                    .iter()
                    .find(|v| v.as_array().is_none_or(|a| a.len() != keys.len()))
                {
                    return Err(fail(format!(
                        "{}: each value of {} paths is a list of {} values, got {bad}",
                        at(&key),
                        keys.len(),
                        keys.len()
                    )));
                }
            }
            vary.push((keys, vals));
        }
        let combos = combinations(&vary, def.combine).map_err(fail)?;
        for combo in combos {
            let mut values: Vec<(String, Value)> = vec![];
            for ((keys, v), i) in vary.iter().zip(combo) {
                match keys.as_slice() {
                    [one] => values.push((one.clone(), v[i].clone())),
                    many => {
                        for (k, x) in many.iter().zip(v[i].as_array().into_iter().flatten()) {
                            values.push((k.clone(), x.clone()));
                        }
                    }
                }
            }
            push_point(&base, values, &base_dir, &mut points).map_err(fail)?;
        }
    }
    Ok(Sweep {
        paths,
        combine: def.combine,
        points,
    })
}

/// Make the next point and add it, unless it repeats one.
fn push_point(
    base: &Value,
    values: Vec<(String, Value)>,
    base_dir: &Path,
    points: &mut Vec<Point>,
) -> Result<(), String> {
    let k = points.len();
    let point = make_point(base, values, k, base_dir)?;
    if let Some(j) = points.iter().position(|q| q.id == point.id) {
        return Err(format!(
            "points {} and {} are the same scene ({})",
            j + 1,
            k + 1,
            label(&point.values)
        ));
    }
    points.push(point);
    Ok(())
}

/// The values of one path: a non-empty list, or a range.
fn values(spec: &Value) -> Result<Vec<Value>, String> {
    match spec {
        Value::Array(a) if a.is_empty() => Err("an empty list of values".into()),
        Value::Array(a) => Ok(a.clone()),
        Value::Object(o) => {
            for k in o.keys() {
                if !["from", "to", "count"].contains(&k.as_str()) {
                    return Err(format!("unknown key `{k}` in a range (from, to, count)"));
                }
            }
            let num = |k: &str| {
                o.get(k)
                    .and_then(Value::as_f64)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("a range needs a number `{k}`"))
            };
            let (from, to) = (num("from")?, num("to")?);
            let count = o
                .get("count")
                .and_then(Value::as_u64)
                .ok_or("a range needs a whole number `count`")?;
            if count == 0 {
                return Err("an empty range (count = 0)".into());
            }
            let integers = o["from"].is_i64() && o["to"].is_i64();
            Ok((0..count)
                .map(|i| {
                    let x = if count == 1 {
                        from
                    } else {
                        from + i as f64 * (to - from) / (count - 1) as f64
                    };
                    range_value(x, integers)
                })
                .collect())
        }
        _ => Err("expected a list of values or a range {\"from\", \"to\", \"count\"}".into()),
    }
}

/// A range's value rounded to 12 significant digits; an integer when the range's ends
/// are integers and the value is whole.
pub fn range_value(x: f64, integers: bool) -> Value {
    let r: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    if integers && r.fract() == 0.0 && r.abs() < 9.0e15 {
        return Value::Number((r as i64).into());
    }
    Number::from_f64(r).map_or(Value::Null, Value::Number)
}

/// The index of each path's value at every point.
fn combinations<K: std::fmt::Debug>(
    vary: &[(K, Vec<Value>)],
    combine: Combine,
) -> Result<Vec<Vec<usize>>, String> {
    match combine {
        Combine::Zip => {
            let n = vary[0].1.len();
            if let Some((p, v)) = vary.iter().find(|(_, v)| v.len() != n) {
                return Err(format!(
                    "combine zip: {:?} has {n} values, {p:?} has {}",
                    vary[0].0,
                    v.len()
                ));
            }
            Ok((0..n).map(|i| vec![i; vary.len()]).collect())
        }
        Combine::Product => {
            let mut out = vec![vec![]];
            for (_, v) in vary {
                out = out
                    .into_iter()
                    .flat_map(|prefix: Vec<usize>| {
                        (0..v.len()).map(move |i| {
                            let mut c = prefix.clone();
                            c.push(i);
                            c
                        })
                    })
                    .collect();
            }
            Ok(out)
        }
    }
}

/// `a = 1, b.c = "x"`: a point's values for messages.
pub fn label(values: &[(String, Value)]) -> String {
    values
        .iter()
        .map(|(p, v)| format!("{p} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Put the values in the base scene and check the result (the k-th point).
fn make_point(
    base: &Value,
    values: Vec<(String, Value)>,
    k: usize,
    base_dir: &Path,
) -> Result<Point, String> {
    let at = || format!("point {} ({})", k + 1, label(&values));
    let mut scene = base.clone();
    let mut added = vec![];
    for (p, v) in &values {
        match path::set(&mut scene, p, v.clone()) {
            Ok(Placed::Added) => added.push(p.clone()),
            Ok(Placed::Replaced) => {}
            Err(m) => return Err(format!("{}: {p}: {m}", at())),
        }
    }
    let checked = runnable(&scene, base_dir).and_then(|text| {
        crate::scene::parse(text.as_bytes())
            .and_then(|s| crate::driver::problem(&s).map(|_| ()))
            .map(|_| text)
            .map_err(|e| e.to_string())
    });
    let text = match checked {
        Ok(text) => text,
        Err(m) => {
            // the line and column are the generated point text's, which no file holds
            let m = match m.rfind(" (line ") {
                Some(i) if m.ends_with(')') => m[..i].to_string(),
                _ => m,
            };
            return Err(match added.first() {
                Some(p) if m.contains("unknown field") => format!(
                "{}: {p}: not in the base scene, and not a key the scene format has there ({m})",
                at()
            ),
                _ => format!("{}: {m}", at()),
            });
        }
    };
    Ok(Point::new(values, scene, text))
}

/// The text of a point's scene as written to DIR/points/<id>/scene.json: the scene
/// with the file names it holds (`continuation.start_from`) made absolute, since the
/// point's file lives elsewhere than the base.
fn runnable(scene: &Value, base_dir: &Path) -> Result<String, String> {
    let mut s = scene.clone();
    for key in ["state", "results"] {
        let p = format!("continuation.start_from.{key}");
        if let Some(Value::String(name)) = path::get(&s, &p) {
            if Path::new(name).is_relative() {
                let abs =
                    std::path::absolute(base_dir.join(name)).map_err(|e| format!("{p}: {e}"))?;
                path::set(&mut s, &p, Value::String(abs.display().to_string()))?;
            }
        }
    }
    serde_json::to_string_pretty(&s).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn ranges_are_rounded_to_twelve_digits_and_integers_stay_integers() {
        let v = values(&json!({"from": 0.3, "to": 0.9, "count": 7})).unwrap();
        assert_eq!(v, [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9].map(|x| json!(x)));
        let v = values(&json!({"from": 1, "to": 4, "count": 4})).unwrap();
        assert_eq!(v, vec![json!(1), json!(2), json!(3), json!(4)]);
        let v = values(&json!({"from": 1, "to": 2, "count": 3})).unwrap();
        assert_eq!(v, vec![json!(1), json!(1.5), json!(2)]);
        assert_eq!(
            values(&json!({"from": 2.5, "to": 9, "count": 1})).unwrap(),
            vec![json!(2.5)]
        );
        assert!(values(&json!({"from": 0, "to": 1, "count": 0}))
            .unwrap_err()
            .contains("empty range"));
        assert!(values(&json!([])).unwrap_err().contains("empty list"));
        assert!(values(&json!({"from": 0, "to": 1})).is_err());
        assert!(values(&json!(3)).is_err());
    }

    #[test]
    fn blocks_concatenate_and_joined_paths_vary_together() {
        let text = r#"{"base": {"rods": [{"name": "A", "shape": {"straight": {"from": [0, 0, 0], "to": [1, 0, 0]}}}],
            "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}],
            "loads": [{"rod": "A", "end": "end", "force": [0, -1.0, 0]}],
            "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
            "mesh": {"edges": 8}, "continuation": {"steps": 2}},
          "vary": [{"mesh.edges": [8, 16]},
                   {"model.B3,mesh.edges": [[0.5, 8], [0.6, 12]]}]}"#;
        let s = parse(text.as_bytes(), Path::new("."), "sweep.json").unwrap();
        assert_eq!(s.paths, vec!["mesh.edges", "model.B3"]);
        assert_eq!(s.points.len(), 4);
        assert_eq!(
            s.points[3].values,
            vec![
                ("model.B3".to_string(), json!(0.6)),
                ("mesh.edges".to_string(), json!(12))
            ]
        );
        // the index fills a path a block does not vary from the point's scene
        let index = super::super::index::Index::of(&s);
        assert_eq!(index.points[0].values, vec![json!(8), json!(0.77)]);
        assert_eq!(index.points[2].values, vec![json!(8), json!(0.5)]);
        let bad = text.replace("[0.6, 12]", "[0.6]");
        let e = parse(bad.as_bytes(), Path::new("."), "sweep.json").unwrap_err();
        assert!(
            e.message.contains("vary.1.model.B3,mesh.edges"),
            "{}",
            e.message
        );
    }

    #[test]
    fn product_varies_the_first_path_slowest_and_zip_pairs() {
        let vary = vec![
            ("a".to_string(), vec![json!(1), json!(2)]),
            ("b".to_string(), vec![json!(1), json!(2), json!(3)]),
        ];
        let p = combinations(&vary, Combine::Product).unwrap();
        assert_eq!(
            p,
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
        assert!(combinations(&vary, Combine::Zip)
            .unwrap_err()
            .contains("has 2 values"));
        let z = combinations(&vary[1..], Combine::Zip).unwrap();
        assert_eq!(z.len(), 3);
    }
}
