//! DIR/steps.jsonl: the append-only log of every accepted step of a run, and
//! `rodnet recover DIR`, which rebuilds results.json from it after a kill.
//!
//! Each line is one JSON object `{"branch": b, "step": {...}}`: `b` is 0 for the
//! primary path and a branch's id otherwise, `step` the entry as it stands in
//! results.json's `steps` (or the branch's `steps`). A line is written with a
//! single `write` call as soon as its step is accepted, so a killed process
//! loses no finished step; a partial last line (the kill landed inside that
//! call) is ignored when the log is read.

use super::StepOut;
use serde::Serialize;
use serde_json::Value;
use std::io::Write;
use std::path::Path;

/// The file name of the log in a run's directory.
pub const STEP_LOG: &str = "steps.jsonl";

/// The writer of DIR/steps.jsonl (created empty when the run starts).
pub struct StepLog {
    file: std::fs::File,
}

#[derive(Serialize)]
struct Line<'a> {
    branch: usize,
    step: &'a StepOut,
}

impl StepLog {
    /// Create (truncate) `dir`/steps.jsonl.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        Ok(StepLog {
            file: std::fs::File::create(dir.join(STEP_LOG))?,
        })
    }

    /// Append one accepted step of path `branch` (0: the primary path) as one line.
    pub fn append(&self, branch: usize, step: &StepOut) -> std::io::Result<()> {
        let mut line = serde_json::to_vec(&Line { branch, step }).map_err(std::io::Error::other)?;
        line.push(b'\n');
        (&self.file).write_all(&line)
    }
}

/// Read a step log: every complete line as (branch, step), in order. A last line
/// without its newline is a write cut short by a kill and is skipped; any other
/// line that is not a log entry is an error naming its line number.
pub fn read(path: &Path) -> Result<Vec<(usize, Value)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut out = vec![];
    for (k, line) in complete.lines().enumerate() {
        let bad = || format!("{}: line {}: not a step entry", path.display(), k + 1);
        let v: Value = serde_json::from_str(line).map_err(|_| bad())?;
        let branch = v["branch"].as_u64().ok_or_else(bad)? as usize;
        let step = v.get("step").filter(|s| s.is_object()).ok_or_else(bad)?;
        out.push((branch, step.clone()));
    }
    Ok(out)
}

/// What [`recover`] did.
#[derive(Debug, PartialEq, Eq)]
pub struct Recovered {
    /// Steps of the primary path in results.json before and after.
    pub primary: (usize, usize),
    /// Branches added from the log (unfinished when the run was killed).
    pub partial_branches: usize,
    /// The run had finished: results.json was left as it was.
    pub finished: bool,
}

/// `rodnet recover DIR`: rebuild DIR/results.json from DIR/steps.jsonl after a run
/// was killed. The primary path's `steps` become the log's (when it has more); a
/// branch in the log that results.json does not list (it was being traced) is
/// added with its id, its steps, status `incomplete` and failure "killed while
/// tracing"; the failure "in progress" of a killed run becomes "killed (recovered
/// from steps.jsonl)". `final` stays the state of the last rewrite (its `step`
/// says which). A finished run (status complete, or a failure other than "in
/// progress") is left unchanged. Written atomically.
pub fn recover(dir: &Path) -> Result<Recovered, String> {
    let path = dir.join("results.json");
    let text = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut results: Value = serde_json::from_slice(&text)
        .map_err(|e| format!("{}: not a results file: {e}", path.display()))?;
    let steps_now = results["steps"].as_array().map_or(0, Vec::len);
    let killed = results["status"] == "incomplete" && results["failure"] == "in progress";
    if !killed {
        return Ok(Recovered {
            primary: (steps_now, steps_now),
            partial_branches: 0,
            finished: true,
        });
    }
    let log = read(&dir.join(STEP_LOG))?;
    let primary: Vec<Value> = log
        .iter()
        .filter(|(b, _)| *b == 0)
        .map(|(_, s)| s.clone())
        .collect();
    let steps_after = steps_now.max(primary.len());
    if primary.len() > steps_now {
        results["steps"] = Value::Array(primary);
    }
    let known: Vec<u64> = results["branches"]
        .as_array()
        .map(|a| a.iter().filter_map(|b| b["id"].as_u64()).collect())
        .unwrap_or_default();
    let mut partial: Vec<(usize, Vec<Value>)> = vec![];
    for (b, s) in log.into_iter().filter(|(b, _)| *b != 0) {
        if known.contains(&(b as u64)) {
            continue;
        }
        match partial.iter_mut().find(|(id, _)| *id == b) {
            Some((_, v)) => v.push(s),
            None => partial.push((b, vec![s])),
        }
    }
    let partial_branches = partial.len();
    if !partial.is_empty() {
        if !results["branches"].is_array() {
            results["branches"] = Value::Array(vec![]);
        }
        if let Some(list) = results["branches"].as_array_mut() {
            for (id, steps) in partial {
                list.push(serde_json::json!({
                    "id": id,
                    "status": "incomplete",
                    "failure": "killed while tracing",
                    "steps": steps,
                }));
            }
        }
    }
    results["failure"] = Value::String("killed (recovered from steps.jsonl)".into());
    super::write_atomic(&path, &results).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Recovered {
        primary: (steps_now, steps_after),
        partial_branches,
        finished: false,
    })
}
