//! Newton's method on the equilibrium equations of the constrained potential,
//!   grad Pi(y) + A(y)^T mu = 0,   c(y) = 0,
//! with the exact Hessian of the Lagrangian and a backtracking line search.
//!
//! Two globalizations:
//! - [`Mode::Equilibrium`]: merit = norm of the scaled residual. Newton converges
//!   to the nearby equilibrium whatever its stability (`on_saddle: stay`); shifts
//!   sigma D are added only when the factorization breaks down.
//! - [`Mode::Descent`]: the reduced Hessian is shifted until positive definite and
//!   the merit is the augmented Lagrangian Pi + mu.c + rho/2 |c|^2, so iterates go
//!   downhill towards a minimum (used to leave a saddle); it ends with plain
//!   Newton iterations once the shift is no longer needed.
//!
//! The problem is any [`EquilibriumProblem`]; for the rod structure the scaled
//! residual is forces times L^2/B, moments times L/B, constraint values divided
//! by L (B the reference stiffness, L the reference length).
//!
//! Stopping rule: the scaled residual (max norm) is at most the tolerance, or
//! Newton has stagnated (less than a halving in one iteration) below the
//! round-off floor of the residual, eps sum_j |J_ij| |q_j| (scaled like the
//! residual): one unit in the last place of the positions changes a nodal force
//! by about B/l^3 ulp(x), so the floor grows like N^3 (about 1e-9 B/L^2 at 128
//! edges per unit length). Such a step is accepted and its `residual` says what
//! was reached.

use super::bordered::{self, Border};
use super::failure::SolverFailure;
use super::problem::{Derivatives, EquilibriumProblem};
pub use super::problem::{Mode, NewtonOptions, NewtonReport, CHORD_CONTRACTION};

/// The max norm of a vector (the scaled residual's norm in the stopping rule).
pub fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// The Euclidean norm |v|_2 (the merit of equilibrium mode, of the scaled residual).
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Newton's method from `st` (lambda and prescribed values already set) in the
/// mode asked: equilibrium iterations go through the problem's
/// [`EquilibriumProblem::equilibrium`] (which may run them on a reduced form),
/// descent iterations run on the problem itself.
pub fn solve<P: EquilibriumProblem>(
    p: &mut P,
    st: P::State,
    opts: &NewtonOptions,
    mode: Mode,
) -> (P::State, NewtonReport<P::Evaluation>) {
    match mode {
        Mode::Equilibrium => p.equilibrium(st, opts),
        Mode::Descent => iterate(p, st, opts, mode),
    }
}

/// The merit of Newton's equilibrium mode at a state: the 2-norm of the scaled residual.
pub fn residual_norm<P: EquilibriumProblem>(p: &P, st: &P::State) -> f64 {
    let ev = p.evaluate(st, Derivatives::Gradient);
    norm2(&p.residual(&ev, p.multipliers(st)))
}

/// The augmented Lagrangian Pi + mu.c + rho/2 |c|^2 at an evaluation, rho = `penalty`.
pub fn augmented_lagrangian<P: EquilibriumProblem>(
    p: &P,
    ev: &P::Evaluation,
    mult: &[f64],
    rho: f64,
) -> f64 {
    let mut v = p.potential(ev);
    for (c, &mu) in p.constraint_values(ev).iter().zip(mult) {
        v += mu * c + 0.5 * rho * c * c;
    }
    v
}

/// Augmented Lagrangian merit of descent mode at a state.
fn augmented<P: EquilibriumProblem>(p: &P, st: &P::State) -> f64 {
    let ev = p.evaluate(st, Derivatives::Energy);
    augmented_lagrangian(p, &ev, p.multipliers(st), p.penalty())
}

/// The state st + alpha dz: the step alpha dz[..n] applied to the unknowns and
/// alpha dz[n..] added to the multipliers.
pub fn trial<P: EquilibriumProblem>(p: &P, st: &P::State, dz: &[f64], alpha: f64) -> P::State {
    let n = p.n_unknowns();
    let dy: Vec<f64> = dz[..n].iter().map(|v| alpha * v).collect();
    let mut t = p.apply(st, &dy);
    for (m, d) in p.multipliers_mut(&mut t).iter_mut().zip(&dz[n..]) {
        *m += alpha * d;
    }
    t
}

/// The Newton step dz = J^-1 rhs with the factorization at `vals`, or with
/// phase conditions the solution of the bordered system
/// [[J, B], [B^T, 0]] [dz; y] = [rhs; 0], B = [b_i; 0] (`bordered`): the step
/// with b_i . dy = 0, the border's multipliers y absorbing the component of
/// rhs along the near-null directions. A non-finite vector when the bordered
/// system is singular. (Newton's steps, the tangent predictor and the
/// saddle's constraint restoration all solve through it.)
pub fn newton_step<P: EquilibriumProblem>(
    p: &mut P,
    vals: &[f64],
    rhs: &[f64],
    border: Option<&Border>,
) -> Vec<f64> {
    match border {
        None => p.factorization().solve(vals, rhs),
        Some(b) => {
            let g = vec![0.0; b.columns.len()];
            bordered::solve(p.factorization(), vals, b, rhs, &g)
                .map(|s| s.x)
                .unwrap_or_else(|| vec![f64::NAN])
        }
    }
}

/// The border of the phase conditions `phase` (rows on the n unknowns),
/// padded with zeros on the multipliers; None without them.
pub fn phase_border<P: EquilibriumProblem>(p: &P, phase: &[Vec<f64>]) -> Option<Border> {
    if phase.is_empty() {
        return None;
    }
    let m = p.n_constraints();
    let k = phase.len();
    Some(Border {
        rows: None,
        columns: phase
            .iter()
            .map(|b| {
                b.iter()
                    .copied()
                    .chain(std::iter::repeat_n(0.0, m))
                    .collect()
            })
            .collect(),
        corner: vec![0.0; k * k],
    })
}

/// Factor the KKT matrix, shifting by sigma D until it succeeds (and, in
/// descent mode, until the reduced Hessian is positive definite).
/// `proximal` >= 0 is a Levenberg-Marquardt shift +proximal D applied from the start.
pub fn factor_with_shift<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    mode: Mode,
    proximal: f64,
) -> Option<P::Values> {
    let m = p.n_constraints();
    let rho = p.penalty();
    let mut sigma = -proximal;
    let base = 1e-8f64.max(proximal);
    for _ in 0..60 {
        let vals = p.kkt_values(ev, mult, sigma, rho);
        let ok = p.factorization().factor(&vals).is_ok();
        if ok && (mode == Mode::Equilibrium || p.factorization().negative_pivots() == m) {
            return Some(vals);
        }
        sigma = if sigma == 0.0 { -base } else { sigma * 4.0 };
    }
    None
}

/// The Levenberg-Marquardt (proximal) shift of an iterate with scaled residual
/// `rn`: zero for a problem without flat directions; for a degenerate one
/// (e.g. Sadowsky with zeta = 0) sigma = min(rn, 1) in the metric D, which
/// keeps the Newton matrix regular and vanishes at convergence
/// (Yamashita-Fukushima: quadratic convergence to the solution set when the
/// shift is proportional to the residual).
pub(crate) fn proximal_shift<P: EquilibriumProblem>(p: &P, rn: f64) -> f64 {
    if p.degenerate() {
        rn.min(1.0)
    } else {
        0.0
    }
}

/// Round-off floor of the scaled residual: max_i scale_i eps sum_j |J_ij| |q_j|,
/// J the Jacobian of the equilibrium equations (Hessian of the Lagrangian and
/// constraint Jacobian, without penalty or shift), |q_j| the problem's
/// magnitudes of the unknowns and multipliers at `st`.
pub fn residual_floor<P: EquilibriumProblem>(p: &mut P, st: &P::State, ev: &P::Evaluation) -> f64 {
    let n = p.n_unknowns();
    let vals = p.kkt_values(ev, p.multipliers(st), 0.0, 0.0);
    let mag = p.magnitudes(st);
    let pat = &p.factorization().pattern;
    let mut acc = vec![0.0; pat.dim];
    for j in 0..pat.dim {
        for k in pat.col_ptr[j]..pat.col_ptr[j + 1] {
            let i = pat.row_idx[k];
            acc[i] += vals[k].abs() * mag[j];
            if i != j {
                acc[j] += vals[k].abs() * mag[i];
            }
        }
    }
    let scale = p.scale();
    let floor = (0..n).map(|i| acc[i] * scale[i]).fold(0.0, f64::max);
    floor * f64::EPSILON
}

/// Record the scaled residual `rn` of an iterate and decide whether to stop:
/// converged at the tolerance, or stagnated (less than a halving since the
/// last iterate) below the round-off floor (at least `method_floor`), or a
/// non-finite residual, or a stop request ([`crate::control::interrupted`])
/// before another iteration (not converged, with a message).
pub(crate) fn stop<P: EquilibriumProblem>(
    p: &mut P,
    st: &P::State,
    ev: &P::Evaluation,
    rn: f64,
    tolerance: f64,
    method_floor: f64,
    rep: &mut NewtonReport<P::Evaluation>,
) -> bool {
    rep.residuals.push(rn);
    crate::control::log_iteration(rep.residuals.len() - 1, rn);
    if !rn.is_finite() {
        rep.failure = Some(SolverFailure::NonFiniteResidual);
        return true;
    }
    if rn <= tolerance {
        rep.converged = true;
        return true;
    }
    if crate::control::interrupted() {
        rep.failure = Some(SolverFailure::Interrupted);
        return true;
    }
    let k = rep.residuals.len();
    if k >= 2 && rn > 0.5 * rep.residuals[k - 2] {
        rep.floor = residual_floor(p, st, ev).max(method_floor);
        if rn <= rep.floor {
            rep.converged = true;
            return true;
        }
    }
    false
}

/// The trial state st + alpha dz and its merit (the 2-norm of the scaled
/// residual, or the augmented Lagrangian in descent mode). The full step of
/// equilibrium mode is evaluated with Hessians and that evaluation returned:
/// it is usually accepted, and the next iteration (or the step record) reuses it.
fn trial_merit<P: EquilibriumProblem>(
    p: &P,
    st: &P::State,
    dz: &[f64],
    alpha: f64,
    mode: Mode,
) -> (P::State, f64, Option<P::Evaluation>) {
    let t = trial(p, st, dz, alpha);
    match mode {
        Mode::Equilibrium => {
            let order = if alpha == 1.0 {
                Derivatives::Hessian
            } else {
                Derivatives::Gradient
            };
            let e = p.evaluate(&t, order);
            let merit = norm2(&p.residual(&e, p.multipliers(&t)));
            let evt = (order == Derivatives::Hessian).then_some(e);
            (t, merit, evt)
        }
        Mode::Descent => {
            let merit = augmented(p, &t);
            (t, merit, None)
        }
    }
}

/// Newton iterations on the problem's own unknowns (no reduced form): the
/// globalization of `mode`, chord steps, the stopping rule above. A descent
/// whose downhill progress stalls (round-off in the merit) finishes with the
/// problem's equilibrium iterations.
pub fn iterate<P: EquilibriumProblem>(
    p: &mut P,
    mut st: P::State,
    opts: &NewtonOptions,
    mode: Mode,
) -> (P::State, NewtonReport<P::Evaluation>) {
    let mut rep = NewtonReport::default();
    let mut max_it = opts.max_iterations;
    let mut damped = 0usize;
    if mode == Mode::Descent {
        max_it *= 10;
    }
    // the evaluation at the accepted full step of the line search, at Hessian order
    let mut pending: Option<P::Evaluation> = None;
    // the KKT values of the last factorization, while a chord step may reuse it
    let mut chord: Option<P::Values> = None;
    let border = phase_border(p, &opts.phase);
    loop {
        let ev = pending
            .take()
            .unwrap_or_else(|| p.evaluate(&st, Derivatives::Hessian));
        let r = p.residual(&ev, p.multipliers(&st));
        let rn = max_norm(&r);
        if stop(p, &st, &ev, rn, opts.tolerance, 0.0, &mut rep) {
            if rep.converged {
                rep.evaluation = Some(ev);
            }
            return (st, rep);
        }
        if rep.iterations >= max_it {
            rep.failure = Some(SolverFailure::IterationLimit {
                iterations: rep.iterations,
                residual: rn,
            });
            return (st, rep);
        }
        rep.iterations += 1;
        let prox = proximal_shift(p, rn);
        let merit0 = match mode {
            Mode::Equilibrium => norm2(&r),
            Mode::Descent => augmented(p, &st),
        };
        let rhs = p.rhs(&ev, p.multipliers(&st));
        // a chord step with the last factorization, taken if it decreases the merit
        let k = rep.residuals.len();
        let fast = k >= 2 && rn <= CHORD_CONTRACTION * rep.residuals[k - 2];
        if let Some(vals) = chord.take().filter(|_| fast && prox == 0.0) {
            let dz = newton_step(p, &vals, &rhs, border.as_ref());
            if dz.iter().all(|v| v.is_finite()) {
                let (t, merit, evt) = trial_merit(p, &st, &dz, 1.0, mode);
                if merit.is_finite() && merit <= (1.0 - 1e-4) * merit0 {
                    st = t;
                    pending = evt;
                    chord = Some(vals);
                    continue;
                }
            }
        }
        let mult = p.multipliers(&st).to_vec();
        let Some(vals) = factor_with_shift(p, &ev, &mult, mode, prox) else {
            rep.failure = Some(SolverFailure::Singular);
            return (st, rep);
        };
        let dz = newton_step(p, &vals, &rhs, border.as_ref());
        if dz.iter().any(|v| !v.is_finite()) {
            rep.failure = Some(SolverFailure::NonFiniteStep);
            return (st, rep);
        }
        let mut alpha = 1.0;
        let mut accepted = None;
        let mut best: Option<(f64, P::State)> = None;
        for _ in 0..30 {
            let (t, merit, evt) = trial_merit(p, &st, &dz, alpha, mode);
            let ok = match mode {
                Mode::Equilibrium => merit <= (1.0 - 1e-4 * alpha) * merit0,
                Mode::Descent => merit <= merit0,
            };
            if ok && merit.is_finite() {
                accepted = Some(t);
                pending = evt;
                break;
            }
            if merit.is_finite() && best.as_ref().is_none_or(|b| merit < b.0) {
                best = Some((merit, t));
            }
            alpha *= 0.5;
        }
        if opts.reuse_factorization && mode == Mode::Equilibrium && alpha == 1.0 {
            chord = Some(vals);
        }
        // fail fast when the line search keeps cutting the step: the caller halves
        if mode == Mode::Equilibrium {
            damped = if alpha < 1e-3 { damped + 1 } else { 0 };
            if damped >= 8 {
                rep.failure = Some(SolverFailure::NotConverging { residual: rn });
                return (st, rep);
            }
        }
        st = match accepted {
            Some(t) => t,
            None => match best {
                Some((mer, t)) if mer < merit0 => t,
                _ if mode == Mode::Descent => {
                    // Downhill progress has stalled (round-off in the merit): finish with Newton.
                    return p.equilibrium(st, opts);
                }
                _ => {
                    // no decrease: converged if the residual is already at its round-off floor
                    rep.floor = residual_floor(p, &st, &ev);
                    if rn <= rep.floor {
                        rep.converged = true;
                    } else {
                        rep.failure = Some(SolverFailure::NoDecrease { residual: rn });
                    }
                    return (st, rep);
                }
            },
        };
    }
}
