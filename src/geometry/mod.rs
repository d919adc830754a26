//! Geometry: vectors for differentiated stencils, parallel transport, rotations,
//! and the curves (helices, lines, polylines) rods are built from.

pub mod curves;
pub mod rotation;
pub mod vec3;
