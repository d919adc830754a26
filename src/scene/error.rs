//! The error of an invalid scene: the JSON path of the bad field and why.

use std::fmt;

/// An invalid input: where (JSON path or line:column) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// JSON path of the bad field (e.g. `boundary.case`, `rods[1].shape`), or
    /// `line L, column C` for a syntax error; empty for the whole document.
    pub at: String,
    /// What is wrong, in words for the user (e.g. `expected 1..4, got 7`).
    pub message: String,
}

impl SceneError {
    /// An error at `at` (a JSON path, `line L, column C`, or empty for the whole document)
    /// saying `message`.
    pub fn new(at: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            at: at.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.at.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.at, self.message)
        }
    }
}

impl std::error::Error for SceneError {}
