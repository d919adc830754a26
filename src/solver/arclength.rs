//! Pseudo-arclength continuation of a problem's solution path (Keller 1977):
//! the load parameter lambda is an unknown, and the equilibrium equations
//! G(z, lambda) = -rhs(z, lambda) = 0 are closed by the arc-length equation
//!
//!   N(z, lambda) = <tau_y, u>_W + w_lambda tau_lambda (lambda - lambda_0) - ds = 0,
//!
//! u the displacement of the unknowns from the anchor (z_0, lambda_0) (the
//! multipliers stay out of the norm), tau = (tau_z, tau_lambda) the unit
//! tangent at the anchor, W the scaled metric of the unknowns (the problem's
//! D over its potential unit: for rods, positions over L and angles in
//! radians, each weighted by its share of the length) and w_lambda the weight
//! of lambda ([`LAMBDA_WEIGHT`]). Newton's step solves
//!
//! ```text
//!   [ J            -d(rhs)/dlambda    B ] [dz     ]   [rhs]
//!   [ W tau_y^T    w_lambda tau_lambda 0 ] [dlambda] = [-N ]
//!   [ B^T           0                  0 ] [y      ]   [ 0 ]
//! ```
//!
//! (B the phase conditions, if any) by block elimination with J's LDL^T and
//! two rounds of iterative refinement on the whole bordered residual
//! (`bordered::solve_refined`), which stays accurate at folds where J is
//! singular. N is linear in the increments, so it is tracked exactly as
//! N <- N + <tau_y, alpha dy>_W + w_lambda tau_lambda alpha dlambda.

use super::bordered::{self, Border, BorderedSolution};
use super::buckling::rhs_rate;
use super::failure::SolverFailure;
use super::newton::{
    factor_with_shift, max_norm, norm2, proximal_shift, residual_floor, stop, Mode, NewtonOptions,
    NewtonReport,
};
use super::problem::{Derivatives, EquilibriumProblem};

/// The weight w_lambda of lambda in the arc length (lambda is dimensionless,
/// like the scaled unknowns): ds^2 = |dz|_W^2 + w_lambda dlambda^2.
pub const LAMBDA_WEIGHT: f64 = 1.0;

/// Rounds of iterative refinement of each bordered solve (BEC+2).
const REFINEMENT_ROUNDS: usize = 2;

/// A unit tangent of the path, (tau_z, tau_lambda): tau_z on the KKT unknowns
/// (the unknowns, then the multipliers' rates), |tau_y|_W^2 + w_lambda tau_lambda^2 = 1.
#[derive(Clone, Debug)]
pub struct Tangent {
    /// dz/ds on the unknowns and the multipliers (n + m values).
    pub z: Vec<f64>,
    /// dlambda/ds.
    pub lambda: f64,
}

impl Tangent {
    /// The tangent of the load direction alone, (0, 1/sqrt(w_lambda)): the
    /// orientation of a path's first tangent (lambda increasing).
    pub fn along_lambda(dim: usize) -> Self {
        Tangent {
            z: vec![0.0; dim],
            lambda: 1.0 / LAMBDA_WEIGHT.sqrt(),
        }
    }

    /// Multiply every component by `c`.
    pub fn scale(&mut self, c: f64) {
        self.z.iter_mut().for_each(|v| *v *= c);
        self.lambda *= c;
    }

    /// <self, other> in the arc-length metric (unknowns by W, lambda by w_lambda).
    pub fn dot(&self, other: &Tangent, weights: &[f64]) -> f64 {
        weighted(weights, &self.z, &other.z) + LAMBDA_WEIGHT * self.lambda * other.lambda
    }
}

/// The scaled metric W of the arc length on the unknowns: the problem's
/// metric D over its potential unit.
pub fn weights<P: EquilibriumProblem>(p: &P) -> Vec<f64> {
    let unit = p.potential_unit();
    p.metric().iter().map(|d| d / unit).collect()
}

/// <a, b>_W over the first W.len() entries (the unknowns).
fn weighted(w: &[f64], a: &[f64], b: &[f64]) -> f64 {
    w.iter().zip(a).zip(b).map(|((w, x), y)| w * x * y).sum()
}

/// The arc-length step's bordered matrix at an evaluation: the columns
/// [phase rows..., -d(rhs)/dlambda], the rows [phase rows..., W tau_y] and
/// the corner w_lambda tau_lambda.
fn border<P: EquilibriumProblem>(
    p: &P,
    rate: &[f64],
    tangent: &Tangent,
    weights: &[f64],
    phase: &[Vec<f64>],
) -> Border {
    let (n, m) = (p.n_unknowns(), p.n_constraints());
    let pad = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .copied()
            .chain(std::iter::repeat_n(0.0, n + m - v.len()))
            .collect()
    };
    let mut columns: Vec<Vec<f64>> = phase.iter().map(|b| pad(b)).collect();
    let mut rows = columns.clone();
    columns.push(rate.iter().map(|v| -v).collect());
    rows.push(pad(&weights
        .iter()
        .zip(&tangent.z)
        .map(|(w, t)| w * t)
        .collect::<Vec<_>>()));
    let k = columns.len();
    let mut corner = vec![0.0; k * k];
    corner[k * k - 1] = LAMBDA_WEIGHT * tangent.lambda;
    Border {
        columns,
        rows: Some(rows),
        corner,
    }
}

/// The arc-length equation's row: the tangent, the metric and the phase rows.
struct Hyperplane<'a> {
    tangent: &'a Tangent,
    weights: &'a [f64],
    phase: &'a [Vec<f64>],
}

/// Solve the arc-length step's bordered system at `st` (evaluated in `ev`)
/// for the right-hand sides (f, g_N): the KKT increment and dlambda.
fn bordered_step<P: EquilibriumProblem>(
    p: &mut P,
    st: &P::State,
    ev: &P::Evaluation,
    plane: &Hyperplane,
    (f, g_n): (&[f64], f64),
    proximal: f64,
) -> Option<(Vec<f64>, f64, BorderedSolution)> {
    let mult = p.multipliers(st).to_vec();
    let vals = factor_with_shift(p, ev, &mult, Mode::Equilibrium, proximal)?;
    let rate = rhs_rate(p, st, 1.0);
    let b = border(p, &rate, plane.tangent, plane.weights, plane.phase);
    let mut g = vec![0.0; plane.phase.len()];
    g.push(g_n);
    let sol = bordered::solve_refined(p.factorization(), &vals, &b, f, &g, REFINEMENT_ROUNDS)?;
    let dl = *sol.y.last()?;
    Some((sol.x.clone(), dl, sol))
}

/// The unit tangent at the converged state `st`, oriented along `previous`:
/// the solution of [J, -d(rhs)/dlambda; W previous_y^T, w_lambda previous_lambda] v = [0; 1]
/// (with the phase conditions), normalized. It is regular at a fold (J
/// singular, dlambda/ds = 0) and at a simple state; <v, previous> = 1 > 0 keeps
/// the orientation, so the path goes round folds. Also returns the sign of
/// the bordered matrix's determinant, sign det J * sign det S (the classical
/// test function of bifurcation points). None if the system is singular.
pub fn tangent<P: EquilibriumProblem>(
    p: &mut P,
    st: &P::State,
    previous: &Tangent,
    phase: &[Vec<f64>],
) -> Option<(Tangent, f64)> {
    let w = weights(p);
    let ev = p.evaluate(st, Derivatives::Hessian);
    let dim = p.n_unknowns() + p.n_constraints();
    let zero = vec![0.0; dim];
    let plane = Hyperplane {
        tangent: previous,
        weights: &w,
        phase,
    };
    let (dz, dl, sol) = bordered_step(p, st, &ev, &plane, (&zero, 1.0), 0.0)?;
    let norm = (weighted(&w, &dz, &dz) + LAMBDA_WEIGHT * dl * dl).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let det_j = if p.factorization().negative_pivots().is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    Some((
        Tangent {
            z: dz.iter().map(|v| v / norm).collect(),
            lambda: dl / norm,
        },
        det_j * sol.schur_determinant_sign,
    ))
}

/// Newton's iterations on the equilibrium equations and the arc-length
/// equation from `st` (lambda and prescribed values set), where N = `n0`:
/// the line search on sqrt(|r|^2 + N^2) (r the scaled residual), converged
/// when the scaled residual meets the tolerance (or its round-off floor) and
/// |N| <= tolerance. Returns the state (its lambda found) and the report.
pub fn correct<P: EquilibriumProblem>(
    p: &mut P,
    mut st: P::State,
    n0: f64,
    tangent: &Tangent,
    opts: &NewtonOptions,
) -> (P::State, NewtonReport<P::Evaluation>) {
    let w = weights(p);
    let n = p.n_unknowns();
    let mut rep = NewtonReport::default();
    let mut big_n = n0;
    let plane = Hyperplane {
        tangent,
        weights: &w,
        phase: &opts.phase,
    };
    let mut pending: Option<P::Evaluation> = None;
    loop {
        let ev = pending
            .take()
            .unwrap_or_else(|| p.evaluate(&st, Derivatives::Hessian));
        let r = p.residual(&ev, p.multipliers(&st));
        let rn = max_norm(&r);
        if stop(p, &st, &ev, rn, opts.tolerance, 0.0, &mut rep) && big_n.abs() <= opts.tolerance {
            if rep.converged {
                rep.evaluation = Some(ev);
            }
            return (st, rep);
        }
        if rep.failure.is_some() {
            return (st, rep);
        }
        rep.converged = false;
        if rep.iterations >= opts.max_iterations {
            rep.failure = Some(SolverFailure::IterationLimit {
                iterations: rep.iterations,
                residual: rn,
            });
            return (st, rep);
        }
        rep.iterations += 1;
        let prox = proximal_shift(p, rn);
        let rhs = p.rhs(&ev, p.multipliers(&st));
        let Some((dz, dl, _)) = bordered_step(p, &st, &ev, &plane, (&rhs, -big_n), prox) else {
            rep.failure = Some(SolverFailure::Singular);
            return (st, rep);
        };
        if dz.iter().any(|v| !v.is_finite()) || !dl.is_finite() {
            rep.failure = Some(SolverFailure::NonFiniteStep);
            return (st, rep);
        }
        let dn = weighted(&w, &tangent.z[..n], &dz[..n]) + LAMBDA_WEIGHT * tangent.lambda * dl;
        let merit0 = (norm2(&r).powi(2) + big_n * big_n).sqrt();
        let lambda = p.lambda(&st);
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let mut t = st.clone();
            p.set_lambda(&mut t, lambda + alpha * dl);
            let t = super::newton::trial(p, &t, &dz, alpha);
            let order = if alpha == 1.0 {
                Derivatives::Hessian
            } else {
                Derivatives::Gradient
            };
            let e = p.evaluate(&t, order);
            let nt = big_n + alpha * dn;
            let merit = (norm2(&p.residual(&e, p.multipliers(&t))).powi(2) + nt * nt).sqrt();
            if merit.is_finite() && merit <= (1.0 - 1e-4 * alpha) * merit0 {
                accepted = Some((t, nt, (order == Derivatives::Hessian).then_some(e)));
                break;
            }
            alpha *= 0.5;
        }
        match accepted {
            Some((t, nt, e)) => {
                st = t;
                big_n = nt;
                pending = e;
            }
            None => {
                // no decrease: converged if the residual is at its round-off floor
                rep.floor = residual_floor(p, &st, &ev);
                if rn <= rep.floor && big_n.abs() <= opts.tolerance {
                    rep.converged = true;
                    rep.evaluation = Some(ev);
                } else {
                    rep.failure = Some(SolverFailure::NoDecrease { residual: rn });
                }
                return (st, rep);
            }
        }
    }
}
