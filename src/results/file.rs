//! Keeping results.json current during a run at a cost that does not grow with
//! the steps already written.
//!
//! Every accepted step goes to DIR/steps.jsonl at once ([`super::log`]); the whole
//! results.json is rewritten atomically (temporary file, fsync, rename) only when
//! [`ResultsFile::due`]: after the first step, whenever the number of steps has
//! doubled since the last rewrite, and whenever the time since the last rewrite
//! exceeds both [`MIN_REWRITE_INTERVAL`] and [`REWRITE_COST_FACTOR`] times what the
//! last rewrite took; and always at the end of the run (finished, failed or
//! interrupted). A run of n steps thus rewrites the file O(log n) times plus at
//! most once per interval, and the file is valid at every moment.

use super::Results;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// The shortest time between two rewrites due to time alone.
pub const MIN_REWRITE_INTERVAL: Duration = Duration::from_secs(2);

/// A rewrite due to time alone waits at least this many times the last rewrite's cost,
/// so rewrites take at most about 1/(1 + factor) of the run.
pub const REWRITE_COST_FACTOR: u32 = 20;

/// Write `value` as JSON to `path` atomically: a temporary file in the same
/// directory, flushed, then renamed over the target.
pub fn write_atomic<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    write_text_atomic(path, &[&text])
}

/// Write the concatenated `parts` and a final newline to `path` atomically.
pub(crate) fn write_text_atomic(path: &Path, parts: &[&str]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("results.json")
    ));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        for p in parts {
            f.write_all(p.as_bytes())?;
        }
        f.write_all(b"\n")?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// results.json of a run in progress: each step is serialized once, when it first
/// appears, and the file is assembled from those pieces and the rest of [`Results`]
/// (the same text as [`write_atomic`] of the whole). Steps already written must not
/// change afterwards.
pub struct ResultsFile {
    path: std::path::PathBuf,
    /// The steps serialized so far, each as it stands in the "steps" array
    /// (pretty-printed, indented to depth 2), with the separating commas.
    steps: String,
    written: usize,
    /// When the last rewrite finished, and what it cost (None before the first).
    last: Option<(Instant, Duration)>,
}

/// The top-level "steps" entry of pretty-printed [`Results`] with no steps: top-level
/// keys are indented by two spaces, nested ones by four or more, and JSON strings
/// hold no raw newline, so this text occurs once.
const EMPTY_STEPS: &str = "\n  \"steps\": [],";

impl ResultsFile {
    /// A writer of results.json at `path` (the file, not its directory); nothing is written
    /// before the first [`write`](Self::write).
    pub fn new(path: std::path::PathBuf) -> Self {
        ResultsFile {
            path,
            steps: String::new(),
            written: 0,
            last: None,
        }
    }

    /// Whether a run with `steps` accepted steps should rewrite the file now (the rule of
    /// the module doc): the first step, a doubling of the steps since the last
    /// rewrite, or enough time since it.
    pub fn due(&self, steps: usize) -> bool {
        let Some((at, cost)) = self.last else {
            return true;
        };
        if steps >= 2 * self.written.max(1) {
            return true;
        }
        let waited = at.elapsed();
        waited >= MIN_REWRITE_INTERVAL && waited >= cost * REWRITE_COST_FACTOR
    }

    /// Rewrite the file atomically from `results`, serializing only the steps not written yet.
    /// Steps already written must not have changed, and none may be removed (an error).
    /// `results.steps` is taken out and put back during the call.
    pub fn write(&mut self, results: &mut Results) -> std::io::Result<()> {
        let t0 = Instant::now();
        let done = self.assemble(results);
        self.last = Some((Instant::now(), t0.elapsed()));
        done
    }

    fn assemble(&mut self, results: &mut Results) -> std::io::Result<()> {
        for step in &results.steps[self.written.min(results.steps.len())..] {
            let text = serde_json::to_string_pretty(step).map_err(std::io::Error::other)?;
            self.steps.push_str(if self.written == 0 {
                "\n    "
            } else {
                ",\n    "
            });
            self.steps.push_str(&text.replace('\n', "\n    "));
            self.written += 1;
        }
        if self.written != results.steps.len() {
            return Err(std::io::Error::other("a written step was removed"));
        }
        let steps = std::mem::take(&mut results.steps);
        let head = serde_json::to_string_pretty(&*results);
        results.steps = steps;
        let head = head.map_err(std::io::Error::other)?;
        let at = head
            .find(EMPTY_STEPS)
            .ok_or_else(|| std::io::Error::other("no steps entry in results"))?;
        let split = at + EMPTY_STEPS.len() - 2;
        if self.written == 0 {
            write_text_atomic(&self.path, &[&head])
        } else {
            write_text_atomic(
                &self.path,
                &[&head[..split], &self.steps, "\n  ", &head[split..]],
            )
        }
    }
}
