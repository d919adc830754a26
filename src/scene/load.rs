//! Reading a scene: size limit, JSON syntax (line:column), field types with the
//! JSON path of the bad field (serde_path_to_error), then semantic checks.

use super::format::Scene;
use std::path::Path;

/// Largest scene file accepted.
pub const MAX_SCENE_BYTES: u64 = 64 * 1024 * 1024;

pub use super::error::SceneError;

/// An invalid scene file: the file name and the error in it.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {error}")]
pub struct InputError {
    /// The scene file's path as given, which the message starts with.
    pub file: String,
    /// What is wrong in the file, and where.
    pub error: SceneError,
    /// The file could not be read (exit 1) rather than being invalid (exit 2).
    pub io: bool,
}

/// Where a typed JSON read failed: at the JSON path of the bad field (with its line and
/// column), or at `line L, column C` for a syntax error.
pub fn located(e: serde_path_to_error::Error<serde_json::Error>) -> SceneError {
    let inner = e.inner();
    let path = e.path().to_string();
    let loc = format!("line {}, column {}", inner.line(), inner.column());
    let msg = inner.to_string();
    // serde_json appends " at line L column C"; keep the message alone.
    let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
    if inner.is_syntax() || inner.is_eof() || path == "." {
        SceneError::new(loc, msg)
    } else {
        SceneError::new(path, format!("{msg} ({loc})"))
    }
}

/// Why a file's bytes were not taken: unreadable (`io`, exit 1), or over
/// [`MAX_SCENE_BYTES`] (invalid input, exit 2).
#[derive(Debug)]
pub struct ReadFailure {
    /// What went wrong, without the file's name.
    pub message: String,
    /// The file could not be read.
    pub io: bool,
}

/// Read a file of at most [`MAX_SCENE_BYTES`].
pub fn read_limited(path: &Path) -> Result<Vec<u8>, ReadFailure> {
    let io = |e: std::io::Error| ReadFailure {
        message: format!("cannot read: {e}"),
        io: true,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.len() > MAX_SCENE_BYTES {
        return Err(ReadFailure {
            message: format!(
                "file of {} bytes is over the limit of {} bytes (64 MiB)",
                meta.len(),
                MAX_SCENE_BYTES
            ),
            io: false,
        });
    }
    std::fs::read(path).map_err(io)
}

/// Parse and check a scene from its bytes.
pub fn parse(bytes: &[u8]) -> Result<Scene, SceneError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let scene: Scene = serde_path_to_error::deserialize(&mut de).map_err(located)?;
    de.end().map_err(|e| {
        SceneError::new(
            format!("line {}, column {}", e.line(), e.column()),
            "trailing characters after the scene",
        )
    })?;
    super::validate::validate(&scene)?;
    Ok(scene)
}

/// Read, parse and check a scene file.
pub fn load(path: &Path) -> Result<Scene, InputError> {
    let file = path.display().to_string();
    let fail = |error: SceneError| InputError {
        file: file.clone(),
        error,
        io: false,
    };
    let bytes = read_limited(path).map_err(|r| InputError {
        file: file.clone(),
        error: SceneError::new("", r.message),
        io: r.io,
    })?;
    let mut scene = parse(&bytes).map_err(fail)?;
    // a checkpoint's path is relative to the scene file
    if let (Some(f), Some(dir)) = (scene.continuation.start_from.as_mut(), path.parent()) {
        for p in [f.state.as_mut(), f.results.as_mut()].into_iter().flatten() {
            if Path::new(p.as_str()).is_relative() {
                *p = dir.join(p.as_str()).display().to_string();
            }
        }
    }
    Ok(scene)
}
