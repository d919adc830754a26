//! Solvers behind a problem interface ([`EquilibriumProblem`]): Newton on the
//! KKT system with its sparse factorization and inertia, the tangent
//! predictor, dense bordering, and an L-BFGS alternative on an augmented
//! Lagrangian. Nothing here knows rods: the rod structure is one
//! implementation of the interface (`evaluation::System`).

pub mod arclength;
pub mod bordered;
pub mod buckling;
pub mod failure;
pub mod inertia;
pub mod kkt;
pub mod lbfgs;
pub mod newton;
pub mod problem;
pub mod tangent;
#[cfg(test)]
mod tests;

pub use failure::SolverFailure;
pub use newton::{Mode, NewtonOptions, NewtonReport};
pub use problem::{Derivatives, EquilibriumProblem};
