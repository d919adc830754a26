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
use super::status::{self, State, StepSummary};
use serde_json::Value;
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

/// The rows of every point of the index, from DIR and the points' `statuses` (in the
/// index's order, [`status::read_all`]).
pub fn rows(dir: &Path, index: &Index, statuses: &[status::PointStatus]) -> Vec<Row> {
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
    let final_force = |s: &status::PointStatus| {
        s.results
            .as_ref()
            .filter(|_| s.state == State::Done)
            .and_then(|r| r.steps.last()?.force)
    };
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
            let steps = r.map(|r| &r.steps);
            let last = steps.and_then(|s| s.last());
            let extreme = steps.and_then(|s| {
                s.iter().filter(|x| x.force.is_some()).max_by(|a, b| {
                    let f = |x: &StepSummary| x.force.unwrap_or(0.0).abs();
                    f(a).total_cmp(&f(b))
                })
            });
            let first_negative = steps
                .and_then(|s| s.iter().position(|x| x.negative_eigenvalues > 0))
                .map(|i| i + 1);
            let critical = r.and_then(|r| r.critical_points.first());
            let fine = scenes[k]
                .as_ref()
                .and_then(doubled_mesh)
                .and_then(|d| plain.iter().position(|q| q.as_deref() == Some(d.as_str())));
            let rich = fine.and_then(|j| {
                Some(crate::driver::richardson(
                    final_force(st)?,
                    final_force(&statuses[j])?,
                ))
            });
            let num = |x: Option<f64>| x.map_or(Value::Null, Value::from);
            let cols: [Value; 17] = [
                Value::from(p.id.clone()),
                Value::from(match st.state {
                    State::Done => "complete",
                    State::Failed => "incomplete",
                    State::Unfinished => "unfinished",
                }),
                match st.state {
                    State::Failed => r
                        .and_then(|r| r.failure.clone())
                        .map_or(Value::Null, Value::from),
                    _ => Value::Null,
                },
                steps.map_or(Value::Null, |s| Value::from(s.len())),
                num(last.and_then(|x| x.force)),
                num(last.and_then(|x| x.force_hat)),
                num(extreme.and_then(|x| x.force)),
                num(extreme.and_then(|x| x.force_hat)),
                num(last.and_then(|x| x.measure)),
                first_negative.map_or(Value::Null, Value::from),
                num(critical.and_then(|c| c.lambda.or(c.lambda_after))),
                critical.and_then(|c| c.kind.clone()).unwrap_or(Value::Null),
                num(rich.map(|(e, _)| e)),
                num(rich.map(|(_, e)| e)),
                r.and_then(|r| r.rodnet_version.clone())
                    .map_or(Value::Null, Value::from),
                num(r.and_then(|r| r.statistics.seconds)),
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
pub fn collect(dir: &Path) -> Result<Collected, String> {
    let index = Index::read(dir)?;
    let statuses = status::read_all(dir, index.points.iter().map(|p| p.id.as_str()));
    let rows = rows(dir, &index, &statuses);
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        crate::results::write_text_atomic(
            &p,
            &[text.trim_end_matches('\n')],
            crate::results::Durability::Unsynced,
        )
        .map_err(|e| format!("{}: {e}", p.display()))
    };
    write("sweep.csv", &csv(&rows, &index.paths))?;
    write("sweep.jsonl", &jsonl(&rows))?;
    Ok(Collected {
        counts: status::Counts::of(&statuses),
        rows,
        index,
    })
}

/// What [`collect`] read and wrote.
pub struct Collected {
    /// The index of DIR.
    pub index: Index,
    /// The rows written.
    pub rows: Vec<Row>,
    /// The points' counts by status.
    pub counts: status::Counts,
}
