//! The tangent (Euler) predictor of a solution path z(lambda) of the KKT
//! equations F(z, lambda) = 0: dz/dlambda = -J^-1 dF/dlambda = J^-1 d(rhs)/dlambda,
//! J the KKT matrix at the current solution.

use super::buckling::rhs_rate;
use super::inertia::inertia;
use super::newton::{factor_with_shift, newton_step, phase_border, trial, Mode};
use super::problem::{Derivatives, EquilibriumProblem};

/// Tangent predictor from `st` to `target`: dz/dlambda = J^-1 d(rhs)/dlambda at
/// `st` (J the KKT matrix at `st`; the lambda-derivative of the right-hand side
/// by a central difference over +-1e-4 of the step, since moving what lambda
/// prescribes alone can be strongly nonlinear, e.g. in the edge lengths of an
/// almost flat helix), times (target - lambda), applied with the prescribed
/// values at `target`. It carries the whole state along to first order
/// (multipliers included). None if J cannot be factored or `st` is singular
/// (a zero eigenvalue of the reduced Hessian: the tangent is not unique),
/// unless `phase` holds a row per zero eigenvalue (b_i = D t_i, t_i the zero
/// modes): then the tangent is the one with b_i . dz = 0, from the bordered
/// system (`newton::phase_border`).
pub fn tangent_predictor<P: EquilibriumProblem>(
    p: &mut P,
    st: &P::State,
    target: f64,
    phase: &[Vec<f64>],
) -> Option<P::State> {
    let lambda = p.lambda(st);
    let dl = target - lambda;
    let ev0 = p.evaluate(st, Derivatives::Hessian);
    let mult = p.multipliers(st).to_vec();
    // at a singular state the tangent is not unique (it may be a mechanism,
    // e.g. the rigid tilt of a single stress-free helix in Case 3); at a
    // regular saddle it is, and it continues the branch (`on_saddle: stay`)
    if inertia(p, &ev0, &mult).1 > phase.len() {
        return None;
    }
    let vals = factor_with_shift(p, &ev0, &mult, Mode::Equilibrium, 0.0)?;
    let drhs = rhs_rate(p, st, dl);
    let border = phase_border(p, phase);
    let dz = newton_step(p, &vals, &drhs, border.as_ref());
    if dz.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut out = st.clone();
    p.set_lambda(&mut out, target);
    Some(trial(p, &out, &dz, dl))
}
