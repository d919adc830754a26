//! Solvers: the sparse Newton-KKT method with its factorization and inertia,
//! and an L-BFGS alternative on an augmented Lagrangian.

pub mod failure;
pub mod inertia;
pub mod kkt;
pub mod lbfgs;
pub mod newton;
pub mod scatter;

pub use failure::SolverFailure;
pub use newton::{Mode, NewtonOptions, NewtonReport, System};
