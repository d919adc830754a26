//! The first step of a continuation from its initial equilibrium: the rule
//! for a state where the path leaves like sqrt(Delta lambda) (straight rods
//! whose held ends approach, in any network), and the user's imperfection.
//!
//! At the initial state the rate problem (`solver::buckling::rate`) tells
//! whether a first-order motion can follow the prescribed rate. When it
//! cannot (a self-stress y of the constraints is asked to change: the chains
//! of edges between held points must shorten), the first step is seeded
//! with the lowest mode v of the whole structure's pencil
//! (Z^T K Z, Z^T G Z), G = -sum_j y_j Hess c_j the geometric stiffness of
//! the self-stress the prescribed moves build up, at the amplitude whose
//! second-order change of y . c cancels the first-order one the step asks
//! for: y . c(z1) + (a^2/2) v^T G_y v = 0 (z1 the state moved by the regular
//! part of the rate), with the multipliers at the critical load, mu0 - P1 y.
//! Inside a multiple lowest eigenvalue (isotropic rods) the mode is the
//! projection of the uniform field e3 on every node's position, else e2,
//! else e1; its sign makes that projection positive: where it can, the
//! structure buckles towards +e3. Newton then converges from there.
//!
//! `imperfection: {mode: k, amplitude: a}` replaces the rule: the k-th mode
//! of the same pencil (on a regular path, G = dK/dlambda along the tangent:
//! linear buckling), scaled so that its largest nodal displacement is |a|
//! (scene length units), with the sign of a, added to the first step.

use super::Imperfection;
use crate::evaluation::{Derivatives, System};
use crate::solver::buckling::{self, BucklingMode};
use crate::solver::newton::trial;
use crate::solver::EquilibriumProblem;
use crate::structure::{State, Structure};

/// The largest nodal displacement of a full-DOF increment.
pub(super) fn largest_displacement(s: &Structure, dq: &[f64]) -> f64 {
    (0..s.n_points)
        .map(|p| (dq[3 * p].powi(2) + dq[3 * p + 1].powi(2) + dq[3 * p + 2].powi(2)).sqrt())
        .fold(0.0, f64::max)
}

/// The reference fields of the mode choice: uniform e3, e2, e1 displacements
/// of every node, on the unknowns.
fn reference_fields(s: &Structure) -> Vec<Vec<f64>> {
    [2, 1, 0]
        .iter()
        .map(|&k| {
            let mut f = vec![0.0; s.dofs.n_full()];
            for p in 0..s.n_points {
                f[s.dofs.pos(p, k)] = 1.0;
            }
            s.dofs.gather(&f)
        })
        .collect()
}

/// The seeded first step from the equilibrium `st` to `target`, or None when
/// the rule does not apply (a regular rate problem and no imperfection) or
/// the pencil has no positive critical load.
pub(super) fn first_step(
    sys: &mut System,
    st: &State,
    target: f64,
    imperfection: Option<&Imperfection>,
) -> Option<State> {
    let s = sys.s;
    let dl = target - st.lambda;
    let ev = sys.evaluate(st, Derivatives::Hessian);
    let drhs = buckling::rhs_rate(&*sys, st, dl);
    let rate = buckling::rate(sys, &ev, &st.multipliers, &drhs)?;
    if rate.self_stress.is_none() && imperfection.is_none() {
        return None;
    }
    let g = match &rate.self_stress {
        Some(y) => {
            let dmult: Vec<f64> = y.iter().map(|v| -v).collect();
            buckling::multiplier_pencil(&*sys, &ev, &st.multipliers, &dmult)
        }
        None => buckling::path_pencil(&*sys, st, &rate.dz),
    };
    let k = imperfection.map_or(1, |i| i.mode);
    let modes = buckling::buckling_modes(sys, &ev, &st.multipliers, &g, k, &reference_fields(s));
    let BucklingMode { load, mode } = modes.get(k - 1)?.clone();
    // the regular part of the rate, then the mode
    let mut out = st.clone();
    sys.set_lambda(&mut out, target);
    let mut out = trial(&*sys, &out, &rate.dz, dl);
    let amplitude = match (imperfection, &rate.self_stress) {
        (Some(i), _) => i.amplitude / largest_displacement(s, &sys.to_full(&mode)),
        (None, Some(y)) => {
            let ev1 = sys.evaluate(&out, Derivatives::Gradient);
            let yc: f64 = ev1
                .constraints
                .iter()
                .zip(y)
                .map(|(c, y)| c.value * y)
                .sum();
            // v^T G v with G = -G_y
            let gv: f64 = buckling::primal_product(sys, &g, &mode)
                .iter()
                .zip(&mode)
                .map(|(a, b)| a * b)
                .sum();
            let a2 = 2.0 * yc / gv;
            if !(a2.is_finite() && a2 > 0.0) {
                return None;
            }
            a2.sqrt()
        }
        (None, None) => unreachable!("returned above"),
    };
    let dy: Vec<f64> = mode.iter().map(|v| amplitude * v).collect();
    out = sys.apply(&out, &dy);
    if let Some(y) = &rate.self_stress {
        // the multipliers at the critical load: the start of the buckled branch
        for (m, (m0, yj)) in out.multipliers.iter_mut().zip(st.multipliers.iter().zip(y)) {
            *m = m0 - load * yj;
        }
    }
    Some(out)
}
