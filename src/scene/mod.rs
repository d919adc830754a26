//! The scene: its JSON format, reading with precise errors, semantic checks,
//! and the construction of the discrete structure it describes.

pub mod assembly;
pub mod build;
pub mod error;
pub mod format;
pub mod load;
pub mod material;
pub mod validate;
pub mod workloads;

pub use format::Scene;
pub use load::{load, parse, InputError, SceneError};
