//! The record of a converged step: energy, residual, the inertia of the
//! reduced Hessian (with the zero band widened by the residual), reactions,
//! the force conjugate to the prescribed motion, end forces and joint reactions.

use super::{ContinuationOptions, StepRecord};
use crate::evaluation::System;
use crate::evaluation::{Derivatives, Evaluation};
use crate::response;
use crate::structure::State;

/// Post-processing of a converged state; `ev` is its evaluation with Hessians
/// when the solver has it (else it is evaluated here).
pub fn record(
    sys: &mut System,
    st: &State,
    opts: &ContinuationOptions,
    ev: Option<Evaluation>,
) -> StepRecord {
    let s = sys.s;
    let ev = ev.unwrap_or_else(|| sys.evaluate(st, Derivatives::Hessian));
    let g = sys.lagrangian_gradient(&ev, &st.multipliers, 0.0);
    let reactions = response::reactions(s, st, &g);
    let force = response::move_force(s, &reactions);
    let r = sys.residual(&ev, &st.multipliers);
    let band = sys.zero_band(&r);
    let (neg, zero) = sys.inertia_within(&ev, &st.multipliers, band);
    let zero_modes = if zero > 0 {
        sys.zero_modes(&ev, &st.multipliers, band, zero)
    } else {
        Vec::new()
    };
    let min_eigenvalue = if opts.min_eigenvalue {
        sys.min_eigenvalue(&ev, &st.multipliers)
    } else {
        None
    };
    let residual = r.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
    let residual_floor = (residual > opts.newton.tolerance).then(|| sys.residual_floor(st, &ev));
    let grads = response::rod_gradients(s, &ev, &sys.layout);
    StepRecord {
        lambda: st.lambda,
        stage: 0,
        energy: ev.energy,
        potential: ev.energy + ev.load_potential,
        iterations: 0,
        residual,
        residual_history: vec![],
        residual_floor,
        constraint_violation: response::inextensibility_violation(s, st),
        negative_eigenvalues: neg,
        zero_eigenvalues: zero,
        zero_modes,
        min_eigenvalue,
        reactions,
        force,
        end_forces: response::end_forces(s, st, &ev, &grads),
        joint_reactions: response::joint_reactions(s, st, &ev, &grads),
        internal_forces: response::internal_forces(s, st, &ev),
        left_saddle: None,
        arclength: None,
        path: None,
        seconds: 0.0,
    }
}
