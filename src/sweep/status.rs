//! Where each point of a sweep stands, read from its directory
//! DIR/points/<id>/ (scene.json, results.json, log.txt).
//!
//! - done: results.json says `complete`;
//! - failed: `incomplete` with a reason of its own (the solver stopped and said why);
//! - unfinished: never run, or stopped from outside: no results.json, one that does
//!   not parse, or a failure of "in progress" (killed), "interrupted" (SIGINT/SIGTERM)
//!   or "killed ..." (recovered);
//! - stale (besides done or failed): the results came from another rodnet version.

use serde_json::Value;
use std::path::{Path, PathBuf};

/// The points' directory of a sweep's output DIR.
pub fn points_dir(dir: &Path) -> PathBuf {
    dir.join("points")
}

/// One point's directory.
pub fn point_dir(dir: &Path, id: &str) -> PathBuf {
    points_dir(dir).join(id)
}

/// A point's state on disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Complete.
    Done,
    /// Incomplete with a failure reason.
    Failed,
    /// Not run to an end of its own.
    Unfinished,
}

/// A point's state and its results (when they parse).
#[derive(Clone, Debug)]
pub struct PointStatus {
    /// Done, failed or unfinished.
    pub state: State,
    /// The results came from another version of rodnet.
    pub stale: bool,
    /// results.json, when it exists and parses.
    pub results: Option<Value>,
}

/// Failures that mean the run was stopped from outside, not by the solver.
fn stopped_from_outside(failure: &str) -> bool {
    failure == "in progress" || failure == "interrupted" || failure.starts_with("killed")
}

/// Read the status of point `id` in `dir`.
pub fn read(dir: &Path, id: &str) -> PointStatus {
    let path = point_dir(dir, id).join("results.json");
    let results: Option<Value> = std::fs::read(&path)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    let Some(r) = results else {
        return PointStatus {
            state: State::Unfinished,
            stale: false,
            results: None,
        };
    };
    let state = match (r["status"].as_str(), r["failure"].as_str()) {
        (Some("complete"), _) => State::Done,
        (Some("incomplete"), Some(f)) if !stopped_from_outside(f) => State::Failed,
        _ => State::Unfinished,
    };
    let stale =
        state != State::Unfinished && r["rodnet_version"].as_str() != Some(crate::results::VERSION);
    PointStatus {
        state,
        stale,
        results: Some(r),
    }
}

/// Counts over a sweep's points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Complete.
    pub done: usize,
    /// Incomplete with a reason.
    pub failed: usize,
    /// Never run or stopped from outside.
    pub unfinished: usize,
    /// Done or failed with results from another version.
    pub stale: usize,
}

impl Counts {
    /// Count the statuses.
    pub fn of<'a>(statuses: impl IntoIterator<Item = &'a PointStatus>) -> Counts {
        let mut c = Counts::default();
        for s in statuses {
            match s.state {
                State::Done => c.done += 1,
                State::Failed => c.failed += 1,
                State::Unfinished => c.unfinished += 1,
            }
            c.stale += usize::from(s.stale);
        }
        c
    }
}

/// Whether a point runs now: unfinished always, failed with `retry`, stale ones with
/// `rerun_stale`, done ones never otherwise.
pub fn should_run(s: &PointStatus, retry: bool, rerun_stale: bool) -> bool {
    match s.state {
        State::Unfinished => true,
        State::Failed if retry => true,
        _ => rerun_stale && s.stale,
    }
}
