//! Closed forms: the Euler elastica, and (errata.md) the cylindrical deformations
//! of helices.

pub mod cantilever;
pub mod elastica;
pub mod helix;
