//! Linear buckling analysis (`rodnet run --buckling K`): the K lowest
//! critical load factors of the linearized eigenproblem at the initial
//! equilibrium, as finite-element codes report them.
//!
//! At the equilibrium z0 (lambda = 0) the path's rate dz/dlambda solves
//! J dz = d(rhs)/dlambda, and the load stiffness is G = dK/dlambda along it:
//! sum_j (dmu_j/dlambda) Hess c_j for the multipliers (exact) plus the
//! difference of the Hessian along the rate of the positions and angles
//! (`solver::buckling::path_pencil`). The factors are the loads P of the
//! pencil (Z^T K Z + P Z^T G Z) v = 0, Z a basis of ker A (subspace iteration,
//! `solver::buckling::buckling_modes`): the loads at which K + lambda G, the
//! stiffness extrapolated linearly from lambda = 0, turns singular. They
//! are the nonlinear critical points only as far as the prebuckling path is
//! linear; the continuation, not this estimate, decides (the clamped-free
//! column's are pi^2/4 and 9 pi^2/4 in units of the scene's load, exactly the
//! bifurcations of its straight path).
//!
//! Where the moves ask more than any first-order motion can give (straight
//! inextensible rods whose held ends approach: the rate problem is
//! inconsistent) there is no load factor: the analysis says so.

use super::onset::reference_fields;
use crate::evaluation::{Derivatives, System};
use crate::solver::buckling;
use crate::solver::newton::factor_with_shift;
use crate::solver::{EquilibriumProblem, Mode};
use crate::structure::State;

/// One critical load factor of the linearized problem and its mode.
#[derive(Clone, Debug)]
pub struct CriticalFactor {
    /// The load factor lambda_cr: the critical load over the scene's load at lambda = 1.
    pub factor: f64,
    /// The mode on the unknowns (unit norm in the metric D).
    pub mode: Vec<f64>,
}

/// Why there are no load factors.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LinearBucklingError {
    /// The moves shorten inextensible chains: no first-order motion exists.
    #[error("the prescribed moves shorten straight inextensible rods: the path leaves like sqrt(lambda) and has no linear load factor")]
    Inconsistent,
    /// The KKT matrix at the initial state cannot be factored.
    #[error("the initial state is singular")]
    Singular,
}

/// The `count` lowest positive load factors at the equilibrium `st`.
pub fn linear_buckling(
    sys: &mut System,
    st: &State,
    count: usize,
) -> Result<Vec<CriticalFactor>, LinearBucklingError> {
    let ev = sys.evaluate(st, Derivatives::Hessian);
    let drhs = buckling::rhs_rate(&*sys, st, 1.0);
    let n = sys.n_unknowns();
    // prescribed moves rate the constraints: the rate problem may be
    // inconsistent (`buckling::rate` tells); loads alone never make it so
    let rated = if drhs[n..].iter().any(|v| *v != 0.0) {
        let rate = buckling::rate(sys, &ev, &st.multipliers, &drhs)
            .ok_or(LinearBucklingError::Singular)?;
        if rate.self_stress.is_some() {
            return Err(LinearBucklingError::Inconsistent);
        }
        Some(rate.dz)
    } else {
        None
    };
    // K, factored once: the rate under loads and the pencil's solves use it
    let kvals = factor_with_shift(sys, &ev, &st.multipliers, Mode::Equilibrium, 0.0)
        .ok_or(LinearBucklingError::Singular)?;
    let dz = match rated {
        Some(dz) => dz,
        None => {
            let dz = sys.factorization().solve(&kvals, &drhs);
            if dz.iter().any(|v| !v.is_finite()) {
                return Err(LinearBucklingError::Singular);
            }
            dz
        }
    };
    // G = dK/dlambda: the multipliers' part sum dmu_j Hess c_j exactly (it is
    // linear in them), the positions' and angles' part by a difference of the
    // Hessian along the primal rate (zero for a straight column under a dead
    // load; the difference along the whole rate at once lost 4% of the first
    // factor at 128 edges)
    let mut primal = dz.clone();
    primal[n..].iter_mut().for_each(|v| *v = 0.0);
    let moved = buckling::path_pencil(&*sys, st, &primal);
    let multipliers = buckling::multiplier_pencil(&*sys, &ev, &st.multipliers, &dz[n..]);
    let g: Vec<f64> = moved.iter().zip(&multipliers).map(|(a, b)| a + b).collect();
    let reference = reference_fields(sys.s);
    let modes = buckling::buckling_modes_factored(sys, &kvals, &g, count, &reference);
    Ok(modes
        .into_iter()
        .take(count)
        .map(|m| CriticalFactor {
            factor: m.load,
            mode: m.mode,
        })
        .collect())
}
