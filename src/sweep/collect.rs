//! DIR/sweep.csv and DIR/sweep.jsonl: one row per point, in the sweep's order,
//! rebuilt from the points' directories (`rodnet sweep --collect DIR`).
//!
//! Columns: the varied values by their paths, then `id`, `status` (complete,
//! incomplete, unfinished), `failure`, `steps` (of the primary path),
//! `final_force` and `final_force_hat` (its last step), `extreme_force` and
//! `extreme_force_hat` (the step of largest |force|), `final_measure` (the scene's
//! `continuation.measure` at the last step), `first_negative_step` (the
//! first step, counted from 1, with negative eigenvalues), `critical_lambda` and
//! `critical_kind` (the first critical point: its located lambda, or the bracket's
//! end when only reported, and its kind), `richardson_force` and
//! `richardson_error` (on the row of mesh m when the sweep also holds the same
//! scene with mesh 2m: the final force extrapolated at second order, and the
//! estimated error of this row's force; `driver::richardson`), `rodnet_version`,
//! `seconds` (the solve's wall time). Empty cells in the CSV are nulls in JSON.

use super::index::Index;
use super::point::canonical;
use super::status::{self, State};
use serde_json::{Map, Value};
use std::path::Path;

/// The columns after the varied paths.
pub const COLUMNS: [&str; 17] = [
    "id",
    "status",
    "failure",
    "steps",
    "final_force",
    "final_force_hat",
    "extreme_force",
    "extreme_force_hat",
    "final_measure",
    "first_negative_step",
    "critical_lambda",
    "critical_kind",
    "richardson_force",
    "richardson_error",
    "rodnet_version",
    "seconds",
    "log",
];

/// One row: the varied values and the columns of [`COLUMNS`], by name.
pub type Row = Vec<(String, Value)>;

/// The rows of every point of the index, from DIR.
pub fn rows(dir: &Path, index: &Index) -> Vec<Row> {
    let statuses: Vec<status::PointStatus> = index
        .points
        .iter()
        .map(|p| status::read(dir, &p.id))
        .collect();
    // each point's scene, canonical with its mesh doubled, to pair meshes m and 2m
    let scenes: Vec<Option<Value>> = index
        .points
        .iter()
        .map(|p| {
            std::fs::read(status::point_dir(dir, &p.id).join("scene.json"))
                .ok()
                .and_then(|b| serde_json::from_slice(&b).ok())
        })
        .collect();
    let plain: Vec<Option<String>> = scenes.iter().map(|s| s.as_ref().map(canonical)).collect();
    index
        .points
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let mut row: Row = index
                .paths
                .iter()
                .cloned()
                .zip(p.values.iter().cloned())
                .collect();
            let st = &statuses[k];
            let r = st.results.as_ref();
            let steps = r.and_then(|r| r["steps"].as_array());
            let last = steps.and_then(|s| s.last());
            let extreme = steps.and_then(|s| {
                s.iter().filter(|x| x["force"].is_number()).max_by(|a, b| {
                    let f = |x: &Value| x["force"].as_f64().unwrap_or(0.0).abs();
                    f(a).total_cmp(&f(b))
                })
            });
            let first_negative = steps.and_then(|s| {
                s.iter()
                    .position(|x| x["negative_eigenvalues"].as_u64().unwrap_or(0) > 0)
                    .map(|i| Value::from(i + 1))
            });
            let critical = r
                .and_then(|r| r["critical_points"].as_array())
                .and_then(|c| c.first());
            let critical_lambda = critical.map(|c| {
                if c["lambda"].is_number() {
                    c["lambda"].clone()
                } else {
                    c["lambda_after"].clone()
                }
            });
            let fine = scenes[k]
                .as_ref()
                .and_then(doubled_mesh)
                .and_then(|d| plain.iter().position(|q| q.as_deref() == Some(d.as_str())));
            let rich = fine.and_then(|j| {
                let force = |s: &status::PointStatus| {
                    s.results
                        .as_ref()
                        .and_then(|r| r["steps"].as_array()?.last()?["force"].as_f64())
                };
                let ok = |s: &status::PointStatus| s.state == State::Done;
                (ok(st) && ok(&statuses[j]))
                    .then(|| Some(crate::driver::richardson(force(st)?, force(&statuses[j])?)))
                    .flatten()
            });
            let get = |v: Option<&Value>, k: &str| v.map_or(Value::Null, |v| v[k].clone());
            let cols: [Value; 17] = [
                Value::from(p.id.clone()),
                Value::from(match st.state {
                    State::Done => "complete",
                    State::Failed => "incomplete",
                    State::Unfinished => "unfinished",
                }),
                match st.state {
                    State::Unfinished => Value::Null,
                    _ => get(r, "failure"),
                },
                steps.map_or(Value::Null, |s| Value::from(s.len())),
                get(last, "force"),
                get(last, "force_hat"),
                get(extreme, "force"),
                get(extreme, "force_hat"),
                get(last, "measure"),
                first_negative.unwrap_or(Value::Null),
                critical_lambda.unwrap_or(Value::Null),
                get(critical, "kind"),
                rich.map_or(Value::Null, |(e, _)| Value::from(e)),
                rich.map_or(Value::Null, |(_, e)| Value::from(e)),
                get(r, "rodnet_version"),
                r.map_or(Value::Null, |r| r["statistics"]["seconds"].clone()),
                Value::from(format!("points/{}/log.txt", p.id)),
            ];
            row.extend(COLUMNS.iter().map(|c| c.to_string()).zip(cols));
            row
        })
        .collect()
}

/// The canonical JSON of a scene with its mesh doubled (`mesh.edges_between_joints`
/// or `mesh.edges`), if it has one of those.
fn doubled_mesh(scene: &Value) -> Option<String> {
    let mut s = scene.clone();
    let mesh = s.get_mut("mesh")?.as_object_mut()?;
    let key = ["edges_between_joints", "edges"]
        .into_iter()
        .find(|k| mesh.get(*k).is_some_and(Value::is_u64))?;
    let m = mesh[key].as_u64()?;
    mesh.insert(key.to_string(), Value::from(2 * m));
    Some(canonical(&s))
}

/// One CSV cell: strings quoted when they hold a comma, quote or newline; numbers as
/// JSON writes them; null empty; anything else as its JSON text, quoted as needed.
fn cell(v: &Value) -> String {
    let text = match v {
        Value::Null => return String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text
    }
}

/// The CSV text of the rows (a header from the first row's names).
pub fn csv(rows: &[Row], paths: &[String]) -> String {
    let header: Vec<String> = paths
        .iter()
        .cloned()
        .chain(COLUMNS.iter().map(|c| c.to_string()))
        .collect();
    let mut out = header
        .iter()
        .map(|h| cell(&Value::String(h.clone())))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for r in rows {
        out.push_str(&r.iter().map(|(_, v)| cell(v)).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    out
}

/// The JSON-lines text of the rows: one object per row, keys in column order.
pub fn jsonl(rows: &[Row]) -> String {
    let mut out = String::new();
    for r in rows {
        let mut line = String::from("{");
        for (k, (name, v)) in r.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            line.push_str(&Value::String(name.clone()).to_string());
            line.push(':');
            line.push_str(&v.to_string());
        }
        line.push('}');
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// Rebuild DIR/sweep.csv and DIR/sweep.jsonl from the index and the points on disk;
/// returns the rows.
pub fn collect(dir: &Path) -> Result<Vec<Row>, String> {
    let index = Index::read(dir)?;
    let rows = rows(dir, &index);
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        crate::results::file::write_text_atomic(&p, &[text.trim_end_matches('\n')])
            .map_err(|e| format!("{}: {e}", p.display()))
    };
    write("sweep.csv", &csv(&rows, &index.paths))?;
    write("sweep.jsonl", &jsonl(&rows))?;
    Ok(rows)
}

/// A row as a JSON object (for callers that look columns up by name).
pub fn object(row: &Row) -> Map<String, Value> {
    row.iter().cloned().collect()
}
