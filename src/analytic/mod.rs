//! Closed forms: the Euler elastica, and the cylindrical deformations of helices
//! (paper Sect. 2.3, 3.4, with the corrected Eq. 42/48/49 of [`helix`]).

pub mod arc_fold;
pub mod cantilever;
pub mod elastica;
pub mod haringx;
pub mod helix;
