//! DIR/index.json: the expanded sweep as it was last run into DIR: the varied
//! paths in order and every point's id and values, so `--status`, `--collect`
//! and `--plot` work from the directory alone.

use super::definition::Sweep;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// The file name of the index in a sweep's DIR.
pub const INDEX: &str = "index.json";

/// The index: the varied paths and the points in the sweep's order.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Index {
    /// The varied paths, in the order written.
    pub paths: Vec<String>,
    /// Every point: its id and its value of each path (in `paths`' order).
    pub points: Vec<IndexPoint>,
}

/// One point of the index.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct IndexPoint {
    /// The point's id (its directory's name).
    pub id: String,
    /// Its values, in the order of [`Index::paths`].
    pub values: Vec<Value>,
}

impl Index {
    /// The index of an expanded sweep.
    pub fn of(sweep: &Sweep) -> Index {
        Index {
            paths: sweep.paths.clone(),
            // a path its block does not vary has the point's scene's value there
            points: sweep
                .points
                .iter()
                .map(|p| IndexPoint {
                    id: p.id.clone(),
                    values: sweep
                        .paths
                        .iter()
                        .map(|path| match p.values.iter().find(|(q, _)| q == path) {
                            Some((_, v)) => v.clone(),
                            None => super::path::get(&p.scene, path)
                                .cloned()
                                .unwrap_or(Value::Null),
                        })
                        .collect(),
                })
                .collect(),
        }
    }

    /// Write DIR/index.json atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        crate::results::write_text_atomic(
            &dir.join(INDEX),
            &[&text],
            crate::results::Durability::Unsynced,
        )
    }

    /// Read DIR/index.json.
    pub fn read(dir: &Path) -> Result<Index, String> {
        let p = dir.join(INDEX);
        let bytes = std::fs::read(&p)
            .map_err(|e| format!("{}: {e} (not a sweep's output directory?)", p.display()))?;
        serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", p.display()))
    }

    /// The position of `path` among the varied paths.
    pub fn column(&self, path: &str) -> Option<usize> {
        self.paths.iter().position(|p| p == path)
    }
}
