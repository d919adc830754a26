//! Where each point of a sweep stands, read from its directory
//! DIR/points/<id>/ (scene.json, results.json, log.txt).
//!
//! - done: results.json says `complete`;
//! - failed: `incomplete` with a reason of its own (the solver stopped and said why);
//! - unfinished: never run, or stopped from outside: no results.json, one that does
//!   not parse, or a failure of "in progress" (killed), "interrupted" (SIGINT/SIGTERM)
//!   or "killed ..." (recovered);
//! - stale (besides done or failed): the results came from another rodnet version.

use serde::Deserialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What the table needs of a point's results.json, read without building the rest
/// (the final state, the reactions) in memory.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct PointResults {
    /// `complete` or `incomplete`.
    #[serde(default)]
    pub status: String,
    /// Why the run stopped, if it did not complete.
    #[serde(default)]
    pub failure: Option<String>,
    /// The version of rodnet that wrote the file.
    #[serde(default)]
    pub rodnet_version: Option<String>,
    /// The primary path's steps (what the table uses of them).
    #[serde(default)]
    pub steps: Vec<StepSummary>,
    /// The critical points (the table uses the first).
    #[serde(default)]
    pub critical_points: Vec<CriticalSummary>,
    /// Solver statistics (the table uses the wall time).
    #[serde(default)]
    pub statistics: Seconds,
}

/// A step of [`PointResults`].
#[derive(Clone, Debug, Default, Deserialize)]
pub struct StepSummary {
    /// The step's force (null where none is defined).
    #[serde(default)]
    pub force: Option<f64>,
    /// The step's F^.
    #[serde(default)]
    pub force_hat: Option<f64>,
    /// The scene's measure at the step.
    #[serde(default)]
    pub measure: Option<f64>,
    /// Negative eigenvalues of the reduced Hessian at the step.
    #[serde(default)]
    pub negative_eigenvalues: usize,
}

/// A critical point of [`PointResults`].
#[derive(Clone, Debug, Default, Deserialize)]
pub struct CriticalSummary {
    /// The located lambda (null when only bracketed).
    #[serde(default)]
    pub lambda: Option<f64>,
    /// The bracket's upper end.
    #[serde(default)]
    pub lambda_after: Option<f64>,
    /// fold, bifurcation, nonsmooth (null when only bracketed).
    #[serde(default)]
    pub kind: Option<Value>,
}

/// `statistics.seconds` of [`PointResults`].
#[derive(Clone, Debug, Default, Deserialize)]
pub struct Seconds {
    /// The run's wall time.
    #[serde(default)]
    pub seconds: Option<f64>,
}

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
    pub results: Option<PointResults>,
}

/// Failures that mean the run was stopped from outside, not by the solver.
fn stopped_from_outside(failure: &str) -> bool {
    failure == "in progress" || failure == "interrupted" || failure.starts_with("killed")
}

/// Read the status of every point of `ids` in `dir`.
pub fn read_all<'a>(dir: &Path, ids: impl IntoIterator<Item = &'a str>) -> Vec<PointStatus> {
    ids.into_iter().map(|id| read(dir, id)).collect()
}

/// Read the status of point `id` in `dir`.
pub fn read(dir: &Path, id: &str) -> PointStatus {
    let path = point_dir(dir, id).join("results.json");
    let results: Option<PointResults> = std::fs::read(&path)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    let Some(r) = results else {
        return PointStatus {
            state: State::Unfinished,
            stale: false,
            results: None,
        };
    };
    let state = match (r.status.as_str(), r.failure.as_deref()) {
        ("complete", _) => State::Done,
        ("incomplete", Some(f)) if !stopped_from_outside(f) => State::Failed,
        _ => State::Unfinished,
    };
    let stale =
        state != State::Unfinished && r.rodnet_version.as_deref() != Some(crate::results::VERSION);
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
