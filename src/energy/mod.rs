//! Elastic energies: the material models (energy densities in the paper's
//! curvatures) and the discrete bending-twist stencil between two frames.

pub mod jet;
pub mod model;
pub mod scalar;
pub mod stencil;
