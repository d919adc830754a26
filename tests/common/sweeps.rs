//! Helpers of the sweep and Slurm tests: a small study in a temporary directory,
//! the `rodnet` command, and what a sweep's directory holds.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A clamped-clamped elastica of 5 steps (about 5 ms a point): the base of the studies.
pub const BASE: &str = r#"{"name": "elastica",
 "rods": [{"name": "A", "shape": {"straight": {"from": [0, 0, 0], "to": [1, 0, 0]}}}],
 "supports": [
   {"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
   {"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.3, 0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 16}, "continuation": {"steps": 5}}"#;

/// Run `rodnet` with `args` and wait for it.
pub fn rodnet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(args)
        .output()
        .unwrap()
}

/// `rodnet sweep FILE --out DIR --quiet EXTRA...`, which must exit 0.
pub fn sweep_ok(file: &Path, dir: &Path, extra: &[&str]) {
    let mut args = vec!["sweep", s(file), "--out", s(dir), "--quiet"];
    args.extend_from_slice(extra);
    let o = rodnet(&args);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
}

/// A path as a string argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A directory with base.json and the sweep file `text`; returns (dir, sweep file).
pub fn study(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.json"), BASE).unwrap();
    let file = dir.path().join("sweep.json");
    std::fs::write(&file, text).unwrap();
    (dir, file)
}

/// A point's results.json, if it is there and parses.
pub fn results(dir: &Path, id: &str) -> Option<Value> {
    let b = std::fs::read(dir.join("points").join(id).join("results.json")).ok()?;
    serde_json::from_slice(&b).ok()
}

/// The ids of the points of the sweep in `dir`, in order.
pub fn ids(dir: &Path) -> Vec<String> {
    let v: Value = serde_json::from_slice(&std::fs::read(dir.join("index.json")).unwrap()).unwrap();
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap().to_string())
        .collect()
}

/// The points of `dir` whose results say complete.
pub fn complete(dir: &Path) -> Vec<String> {
    if !dir.join("index.json").exists() {
        return vec![];
    }
    ids(dir)
        .into_iter()
        .filter(|id| results(dir, id).is_some_and(|r| r["status"] == "complete"))
        .collect()
}

/// sweep.csv without its `seconds` column (the only one that differs between runs).
pub fn table_without_times(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "seconds").unwrap();
    std::iter::once(header.iter().map(|h| h.to_string()).collect())
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(k, _)| *k != col)
                .map(|(_, c)| c.to_string())
                .collect()
        }))
        .collect()
}
