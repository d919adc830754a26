//! Elastic energies: the material models (energy densities in the paper's
//! curvatures), the discrete bending-twist stencil between two frames, and
//! energy terms as plug-ins ([`term::EnergyTerm`]; the distributed dead load
//! of `loads` is one).

pub mod invariants;
pub mod jet;
pub mod measure;
pub mod model;
pub mod scalar;
pub mod section;
pub mod stencil;
pub mod term;
