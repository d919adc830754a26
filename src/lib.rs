//! rodnet: static equilibria of networks of elastic rods with Discrete Elastic Rods.
//!
//! Architecture (one concept per module):
//! - [`geometry`]: vectors for differentiated stencils, parallel transport, rotations, curves.
//! - [`energy`]: material models (energy densities), the bending-twist stencil, exact derivatives.
//! - [`structure`]: points, edges, bodies (supports, joints), constraints, DOF numbering, state.
//! - [`loads`]: loads as energy terms on a built structure (the distributed dead load).
//! - [`evaluation`]: the energy, gradient and Hessian of every stencil and term, and the constraints.
//! - [`solver`]: sparse Newton-KKT with LDL^T and inertia; L-BFGS.
//! - [`continuation`]: load stepping with predictors, step halving, saddle policy.
//! - [`response`]: reactions, forces, strains of converged states; [`mode_shape`]: which way a
//!   critical mode of an assembly buckles.
//! - [`analytic`]: closed forms used by tests and the report; [`edge_layers`]: how far from
//!   its ends an assembly departs from the cylindrical state.
//! - [`scene`]: the scene JSON format, validation, and building a structure from it.
//! - [`results`]: the results.json record, the step log and recovery.
//! - [`sweep`]: parameter studies: points of a base scene, resumable, run in parallel, collected.
//! - [`driver`]: solving a scene end to end; [`checkpoint`]: restartable states of a path;
//!   [`control`]: the interrupt request the solvers honour within an iteration.
//! - `cli`: the command line and `report`: `reproduce` and `bench` (feature `cli`, on by default);
//!   [`exit`]: the command's exit codes.

// Index loops over small fixed-size stencils and sparse patterns read more
// clearly than iterator chains in this numerical code.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod analytic;
pub mod checkpoint;
#[cfg(feature = "cli")]
pub mod cli;
pub mod continuation;
pub mod control;
pub mod driver;
pub mod edge_layers;
pub mod energy;
pub mod evaluation;
pub mod exit;
pub mod geometry;
pub mod loads;
pub mod measure;
pub mod mode_shape;
pub mod proximity;
#[cfg(feature = "cli")]
pub mod report;
pub mod response;
pub mod results;
pub mod scene;
pub mod solver;
pub mod structure;
pub mod sweep;
#[doc(hidden)]
pub mod testing;
pub mod vtk;

// The main types at the root: read a scene, solve it, read the results; or
// build a structure, run the continuation and Newton yourself.
pub use continuation::{ContinuationOptions, Failure, Outcome};
pub use driver::{problem, solve, solve_problem, Problem, RunError};
pub use evaluation::System;
pub use results::Results;
pub use scene::{load, parse, Scene, SceneError};
pub use solver::{EquilibriumProblem, SolverFailure};
pub use structure::{State, Structure};
