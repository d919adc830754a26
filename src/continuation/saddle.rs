//! The saddle policy `leave`: a converged state with negative eigenvalues of
//! the reduced Hessian is left towards a minimum of the total potential
//! Pi = elastic energy - work of the dead loads, at the same lambda.
//!
//! The rule, in order:
//! 1. Directions: the lowest two modes of the reduced Hessian (inverse
//!    iteration from fixed start vectors, the second kept D-orthogonal to the
//!    first), the lowest first.
//! 2. Along a mode v and a sign, the curve t -> R(x + t v) (R restores the
//!    constraints: two Newton projections with the positive definite KKT
//!    matrix) is searched for the least potential: t starts at the push
//!    1e-2 L (largest nodal displacement), doubles while Pi decreases (up to
//!    L), and the best point is refined by a parabola through its neighbours.
//! 3. Of the two signs the one with the lower potential at its best point
//!    goes first (on a tie within 1e-12 of |Pi|, the sign whose mode has a
//!    positive projection on the uniform e3 field, else e2, else e1).
//! 4. From that point Newton descends (`Mode::Descent`, shifted until the
//!    reduced Hessian is positive definite, then plain Newton). The escape is
//!    accepted when it converges to a state with no negative eigenvalue;
//!    otherwise the next candidate is tried: the other sign, then the second
//!    mode's two signs, then the first mode with a push ten times smaller
//!    (no search).
//!
//! The escape reports which mode, sign and push it took and its iterations.

use super::onset::{largest_displacement, reference_fields};
use super::predictor::increment;
use super::ContinuationOptions;
use crate::evaluation::Derivatives;
use crate::evaluation::System;
use crate::solver::buckling::{dot_in, reference_sign};
use crate::solver::newton::{factor_with_shift, newton_step, phase_border};
use crate::solver::{EquilibriumProblem, Mode};
use crate::structure::State;

/// How a saddle was left.
pub(super) struct Escape {
    /// The re-converged state (no negative eigenvalue).
    pub state: State,
    /// The mode taken: 1 the lowest.
    pub mode: usize,
    /// The sign taken (+1 or -1) of the mode as the inverse iteration gives it.
    pub sign: f64,
    /// The largest nodal displacement of the escape's start from the saddle.
    pub push: f64,
    /// The candidates tried, the accepted one included.
    pub attempts: usize,
    /// Newton iterations of the accepted descent.
    pub iterations: usize,
}

/// Restore the constraints at `st`: two Newton projections dx = argmin
/// 1/2 dx^T K dx subject to A dx = -c (K the descent-shifted KKT block).
fn restore(sys: &mut System, st: State) -> State {
    restore_keeping(sys, st, &[])
}

/// Restore the constraints as [`restore`] does, with each step kept
/// orthogonal to the `rows` (phase conditions: the amplitudes they measure
/// stay; `newton::phase_border`); none: the plain projections.
fn restore_keeping(sys: &mut System, mut st: State, rows: &[Vec<f64>]) -> State {
    let n = sys.n_unknowns();
    let border = phase_border(&*sys, rows);
    for _ in 0..2 {
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        let mult = st.multipliers.clone();
        let Some(vals) = factor_with_shift(sys, &ev, &mult, Mode::Descent, 0.0) else {
            return st;
        };
        let mut rhs = vec![0.0; n];
        rhs.extend(ev.constraints.iter().map(|c| -c.value));
        let dz = newton_step(sys, &vals, &rhs, border.as_ref());
        if dz.iter().any(|v| !v.is_finite()) {
            return st;
        }
        st = EquilibriumProblem::apply(&*sys, &st, &dz[..n]);
    }
    st
}

/// The total potential at a state.
fn potential(sys: &System, st: &State) -> f64 {
    let ev = sys.evaluate(st, Derivatives::Energy);
    ev.energy + ev.load_potential
}

/// The restored state at x + t v and its potential.
fn along(sys: &mut System, st: &State, v: &[f64], t: f64) -> (State, f64) {
    let dy: Vec<f64> = v.iter().map(|x| t * x).collect();
    let moved = restore(sys, EquilibriumProblem::apply(&*sys, st, &dy));
    let pi = potential(sys, &moved);
    (moved, if pi.is_finite() { pi } else { f64::INFINITY })
}

/// The least-potential point of the search along `v` (rule 2): (state,
/// potential, t).
fn search(sys: &mut System, st: &State, v: &[f64], t0: f64, tmax: f64) -> (State, f64, f64) {
    let mut ts = vec![0.0, t0];
    let mut pis = vec![potential(sys, st)];
    let (mut best, pi0) = along(sys, st, v, t0);
    pis.push(pi0);
    let mut t = t0;
    while 2.0 * t <= tmax {
        let (x, pi) = along(sys, st, v, 2.0 * t);
        ts.push(2.0 * t);
        pis.push(pi);
        if pi >= pis[pis.len() - 2] {
            break;
        }
        best = x;
        t *= 2.0;
    }
    // the best sampled point and a parabola through it and its neighbours
    let k = (1..pis.len())
        .min_by(|&i, &j| pis[i].total_cmp(&pis[j]))
        .unwrap_or(1);
    let mut out = (best, pis[k], ts[k]);
    if k + 1 < pis.len() {
        let (a, b, c) = (ts[k - 1], ts[k], ts[k + 1]);
        let (fa, fb, fc) = (pis[k - 1], pis[k], pis[k + 1]);
        let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
        if den.abs() > 0.0 {
            let tp = b - 0.5 * ((b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa)) / den;
            if tp > a && tp < c {
                let (x, pi) = along(sys, st, v, tp);
                if pi < out.1 {
                    out = (x, pi, tp);
                }
            }
        }
    }
    out
}

/// The sign rule on a tie: the mode's D-projection on the uniform e3 field,
/// else e2, else e1, positive (`solver::buckling::reference_sign`, the first
/// step's rule).
fn preferred_sign(sys: &System, v: &[f64]) -> f64 {
    reference_sign(&sys.metric, v, &reference_fields(sys.s))
}

/// Leave the saddle `st` (rule of the module doc); None if no candidate
/// reaches a stable state.
pub(super) fn leave_saddle(
    sys: &mut System,
    st: &State,
    opts: &ContinuationOptions,
) -> Option<Escape> {
    let s = sys.s;
    let l = s.reference_length;
    let ev = sys.evaluate(st, Derivatives::Hessian);
    let lmin = sys.min_eigenvalue(&ev, &st.multipliers)?;
    let sigma = lmin - 1e-3 * lmin.abs().max(1e-6);
    let modes = sys.lowest_modes(&ev, &st.multipliers, sigma, 2);
    let mut attempts = 0;
    for (i, v) in modes.iter().enumerate() {
        let size = largest_displacement(s, &sys.to_full(v));
        if size <= 0.0 {
            continue;
        }
        let t0 = 1e-2 * l / size;
        let tmax = l / size;
        let minus: Vec<f64> = v.iter().map(|x| -x).collect();
        let (xp, pp, tp) = search(sys, st, v, t0, tmax);
        let (xm, pm, tm) = search(sys, st, &minus, t0, tmax);
        let tie = (pp - pm).abs() <= 1e-12 * pp.abs().max(pm.abs());
        let plus_first = if tie {
            preferred_sign(sys, v) > 0.0
        } else {
            pp < pm
        };
        let mut order = [(xp, 1.0, tp), (xm, -1.0, tm)];
        if !plus_first {
            order.swap(0, 1);
        }
        for (x, sign, t) in order {
            attempts += 1;
            if let Some(e) = descend(sys, opts, x, i + 1, sign, t * size) {
                return Some(Escape { attempts, ..e });
            }
        }
    }
    // a small push along the lowest mode, without the search
    let v = modes.first()?;
    let size = largest_displacement(s, &sys.to_full(v));
    let t = 1e-3 * l / size;
    let dy: Vec<f64> = v.iter().map(|x| t * x).collect();
    let start = EquilibriumProblem::apply(&*sys, st, &dy);
    descend(sys, opts, start, 1, 1.0, 1e-3 * l).map(|e| Escape {
        attempts: attempts + 1,
        ..e
    })
}

/// The growth r = sqrt(mu_1/mu_0) of the amplitude below which the step after
/// an escape predicts as usual: the escape was not near the bifurcation.
const NEAR_ONSET: f64 = 2.0;

/// The start of the first step after an escape from `saddle` (the state
/// left) to `escaped` (where the descent ended), for the step to `target`.
/// Past a symmetric (pitchfork) bifurcation the amplitude grows like
/// sqrt(lambda - lambda_c), and extrapolating from the escaped state (whose
/// tangent is nearly vertical there) starts far off. The normal form
/// Pi = mu a^2/2 + beta a^4/4 of the amplitude a along the saddle's lowest mode
/// v, mu the lowest eigenvalue of the reduced Hessian on the branch left,
/// puts the stable state at a^2 = -mu/beta, and the rest of the displacement
/// on the centre manifold is quadratic in a. So the escape's displacement
/// d = escaped - saddle, split as a v + w (a = v . D d), becomes
/// r a v + r^2 w: the escaped state moves by (r - 1) a v + (r^2 - 1) w, with
/// r = sqrt(mu_1/mu_0), mu_0 at the saddle and mu_1 on the same branch carried
/// to `target` (Newton from its tangent); the lengths of the grown shape are
/// then restored by two projections that keep v . D dx = 0 (the amplitude).
/// None when that branch cannot be followed, mu is not negative at both ends,
/// or r < 2 (an escape far from the bifurcation): the step then predicts as usual.
pub(super) fn after_escape(
    sys: &mut System,
    saddle: &State,
    escaped: &State,
    target: f64,
    opts: &ContinuationOptions,
) -> Option<State> {
    let s = sys.s;
    let mut start = sys
        .tangent_predictor(saddle, target, &[])
        .unwrap_or_else(|| saddle.clone());
    start.set_lambda(s, target);
    let (branch, rep) = sys.solve(start, &opts.newton, Mode::Equilibrium);
    if !rep.converged {
        return None;
    }
    let ev = sys.evaluate(saddle, Derivatives::Hessian);
    let mu0 = sys.min_eigenvalue(&ev, &saddle.multipliers)?;
    let ev1 = sys.evaluate(&branch, Derivatives::Hessian);
    let mu1 = sys.min_eigenvalue(&ev1, &branch.multipliers)?;
    if !(mu0 < 0.0 && mu1 < 0.0) {
        return None;
    }
    let r = (mu1 / mu0).sqrt();
    // far past the bifurcation (the escape a jump to another branch, mu
    // barely changing) the normal form says nothing: predict as usual
    if r < NEAR_ONSET {
        return None;
    }
    let v = sys.lowest_mode(&ev, &saddle.multipliers, mu0 - 1e-3 * mu0.abs())?;
    let d = increment(s, saddle, escaped);
    let a = dot_in(&sys.metric, &v, &d);
    // the mode's part grows with the amplitude, the rest (the centre
    // manifold's graph: the end shortening, the axial strain) with its square
    let dy: Vec<f64> = v
        .iter()
        .zip(&d)
        .map(|(vi, di)| (r - 1.0) * a * vi + (r * r - 1.0) * (di - a * vi))
        .collect();
    let mut out = EquilibriumProblem::apply(&*sys, escaped, &dy);
    out.set_lambda(s, target);
    // the grown shape's lengths are off at fourth order in a (1.9% for the
    // hinged column at 1.05 P_cr): restore them, the amplitude held
    let row: Vec<f64> = v.iter().zip(&sys.metric).map(|(x, w)| x * w).collect();
    Some(restore_keeping(sys, out, &[row]))
}

/// Rule 4 from one candidate start: the escape if Newton's descent converges
/// to a state without negative eigenvalues.
fn descend(
    sys: &mut System,
    opts: &ContinuationOptions,
    start: State,
    mode: usize,
    sign: f64,
    push: f64,
) -> Option<Escape> {
    let (out, rep) = sys.solve(start, &opts.newton, Mode::Descent);
    if !rep.converged {
        return None;
    }
    let ev = sys.evaluate(&out, Derivatives::Hessian);
    let tau = sys.zero_band(&sys.residual(&ev, &out.multipliers));
    let (neg, _) = sys.inertia_within(&ev, &out.multipliers, tau);
    (neg == 0).then_some(Escape {
        state: out,
        mode,
        sign,
        push,
        attempts: 1,
        iterations: rep.iterations,
    })
}
