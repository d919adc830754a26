//! Parameter studies: a sweep file varies values of a base scene by their paths
//! ([`definition`], [`path`]); every point is a scene with a stable id
//! ([`point`]) in DIR/points/<id>/; runs are resumable from what is on disk
//! ([`status`], [`index`]); the local executor runs points in parallel as
//! child processes ([`executor`]); the results are collected into one table
//! ([`collect`]) and drawn ([`plot`]); or the points run as Slurm job arrays
//! ([`slurm`]). `rodnet sweep` is [`command`].

pub mod collect;
#[cfg(feature = "cli")]
pub mod command;
pub mod definition;
#[cfg(feature = "cli")]
pub mod executor;
pub mod index;
pub mod path;
#[cfg(feature = "cli")]
pub mod plot;
pub mod point;
#[cfg(feature = "cli")]
pub mod slurm;
pub mod status;

pub use definition::{load, parse, Sweep, SweepError};
pub use point::Point;
