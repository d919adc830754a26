//! Why a solver stopped without converging: a typed reason whose `Display` is
//! the message written to results.json (`failure`, after the continuation's
//! own context).

use std::fmt;

/// The reason Newton's method or L-BFGS returned an unconverged state.
#[derive(Clone, Debug, PartialEq)]
pub enum SolverFailure {
    /// The scaled residual became NaN or infinite.
    NonFiniteResidual,
    /// The iteration limit was reached with this scaled residual.
    IterationLimit {
        /// Newton iterations taken.
        iterations: usize,
        /// Scaled residual (max norm) at the last iterate.
        residual: f64,
    },
    /// The KKT matrix could not be factored, even shifted.
    Singular,
    /// The Newton step has a NaN or infinite entry.
    NonFiniteStep,
    /// Eight line searches in a row cut the step below 1e-3 (the caller halves the load step).
    NotConverging {
        /// Scaled residual at the last iterate.
        residual: f64,
    },
    /// The line search found no decrease of the merit, above the residual's round-off floor.
    NoDecrease {
        /// Scaled residual at the last iterate.
        residual: f64,
    },
    /// L-BFGS could not be configured (argmin's message).
    LbfgsSetup(String),
    /// argmin's L-BFGS run returned an error (its message).
    LbfgsFailed(String),
    /// L-BFGS ran out of multiplier updates (the method of multipliers' outer loop).
    MultiplierUpdates {
        /// The number of outer updates allowed.
        updates: usize,
    },
    /// A stop was asked for (SIGINT/SIGTERM, [`crate::control::interrupt`]) before the
    /// next iteration.
    Interrupted,
    /// Under `on_saddle: leave`: the converged state is unstable and no stable state was
    /// reached from it (no candidate of the escape rule of `continuation::saddle` led to one).
    SaddleNotLeft {
        /// Negative eigenvalues of the state the step ended on.
        negative_eigenvalues: usize,
        /// Whether the descent converged (to a state that is still a saddle).
        descended: bool,
    },
}

impl fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFiniteResidual => write!(f, "the residual is not finite"),
            Self::Interrupted => write!(f, "interrupted"),
            Self::IterationLimit {
                iterations,
                residual,
            } => write!(
                f,
                "no convergence in {iterations} iterations (scaled residual {residual:.3e})"
            ),
            Self::Singular => write!(f, "the Newton system is singular"),
            Self::NonFiniteStep => write!(f, "the Newton step is not finite"),
            Self::NotConverging { residual } => write!(
                f,
                "Newton is not converging (8 line searches in a row cut the step below 1e-3; scaled residual {residual:.3e})"
            ),
            Self::NoDecrease { residual } => write!(
                f,
                "the line search found no decrease of the residual ({residual:.3e})"
            ),
            Self::LbfgsSetup(e) => write!(f, "L-BFGS set-up: {e}"),
            Self::LbfgsFailed(e) => write!(f, "L-BFGS failed: {e}"),
            Self::MultiplierUpdates { updates } => {
                write!(f, "L-BFGS: no convergence in {updates} multiplier updates")
            }
            Self::SaddleNotLeft {
                negative_eigenvalues,
                descended,
            } => write!(
                f,
                "`leave`: the state has {negative_eigenvalues} negative eigenvalue(s) and {}",
                if *descended {
                    "the descent along its lowest mode ended on a saddle too"
                } else {
                    "no escape (the lowest two modes, both signs, then a small push) reached a stable state"
                }
            ),
        }
    }
}

impl std::error::Error for SolverFailure {}
