//! Keeping results.json current during a run at a cost that does not grow with
//! the steps already written.
//!
//! Every accepted step goes to DIR/steps.jsonl at once ([`super::log`]); the whole
//! results.json is rewritten atomically (temporary file, rename; the last rewrite
//! with an fsync before the rename, [`Durability`]) only when
//! [`ResultsFile::due`]: after the first step, and then whenever the time since the
//! last rewrite exceeds both [`MIN_REWRITE_INTERVAL`] and [`REWRITE_COST_FACTOR`]
//! times what the last rewrite took (intervals that grow with the file); and always
//! at the end of the run (finished, failed or interrupted). Rewrites thus take at
//! most about 1/(1 + factor) of a long run and nothing of a short one beyond the
//! first step and the end, and the file is valid at every moment.

use super::Results;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// The shortest time between two rewrites after the first step.
pub const MIN_REWRITE_INTERVAL: Duration = Duration::from_secs(1);

/// A rewrite waits at least this many times the last rewrite's cost, so rewrites take
/// at most about 1/(1 + factor) of the run.
pub const REWRITE_COST_FACTOR: u32 = 20;

/// Whether an atomic write also waits for the data to reach the disk (fsync) before the
/// rename. The rename alone keeps the file whole whenever the process is killed; the
/// fsync also keeps it through a crash of the machine, at a cost of about 0.5 ms here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// fsync before the rename: a run's last results.json, a recovered one.
    Synced,
    /// No fsync: rewrites during a run, files derived from others (a sweep's table).
    Unsynced,
}

/// Write `value` as JSON to `path` atomically: a temporary file in the same
/// directory, flushed to the disk, then renamed over the target.
pub fn write_atomic<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    write_text_atomic(path, &[&text], Durability::Synced)
}

/// Write the concatenated `parts` and a final newline to `path` atomically.
pub fn write_text_atomic(
    path: &Path,
    parts: &[&str],
    durability: Durability,
) -> std::io::Result<()> {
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
        let f = f.into_inner().map_err(|e| e.into_error())?;
        if durability == Durability::Synced {
            f.sync_all()?;
        }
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
    /// the module doc): the first step, or enough time since the last rewrite.
    pub fn due(&self, steps: usize) -> bool {
        let Some((at, cost)) = self.last else {
            return true;
        };
        if self.written == 0 && steps >= 1 {
            return true;
        }
        let waited = at.elapsed();
        waited >= MIN_REWRITE_INTERVAL && waited >= cost * REWRITE_COST_FACTOR
    }

    /// Rewrite the file atomically from `results`, serializing only the steps not written yet.
    /// Steps already written must not have changed, and none may be removed (an error).
    /// `results.steps` is taken out and put back during the call.
    pub fn write(&mut self, results: &mut Results) -> std::io::Result<()> {
        self.timed(results, Durability::Unsynced)
    }

    /// The run's last rewrite, as [`write`](Self::write) but flushed to the disk.
    pub fn finish(&mut self, results: &mut Results) -> std::io::Result<()> {
        self.timed(results, Durability::Synced)
    }

    fn timed(&mut self, results: &mut Results, durability: Durability) -> std::io::Result<()> {
        let t0 = Instant::now();
        let done = self.assemble(results, durability);
        self.last = Some((Instant::now(), t0.elapsed()));
        done
    }

    fn assemble(&mut self, results: &mut Results, durability: Durability) -> std::io::Result<()> {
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
            write_text_atomic(&self.path, &[&head], durability)
        } else {
            write_text_atomic(
                &self.path,
                &[&head[..split], &self.steps, "\n  ", &head[split..]],
                durability,
            )
        }
    }
}
