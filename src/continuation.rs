//! Continuation in the load parameter lambda from 0 to 1.
//!
//! The initial state is first brought to equilibrium at lambda = 0 (Newton; not
//! recorded as a step): naturally straight rods built in a helical shape are
//! not in discrete equilibrium there.
//! lambda advances in `steps` equal increments; a failed step is retried with
//! half the increment (down to 2^-max_halvings of it, 1/1024 by default), and
//! the increment doubles back after a success, always landing on the grid k/steps. Each step starts from a
//! predictor (`secant`): the quadratic through the last three converged states
//! (positions, angles, body rotations, multipliers; with lambda_k the last one
//! and x the step, increment c1 (y_k - y_k-1) + c2 (y_k-1 - y_k-2) with
//! c1 = x/h1 + x (x + h1)/((lambda_k - lambda_k-2) h1), c2 = -x (x + h1)/((lambda_k - lambda_k-2) h2),
//! h1, h2 the last two increments; 8% fewer Newton iterations than the secant on
//! the Fig. 9 cases), the secant through the last two when only two are on the
//! branch, or, on the first step (and after a jump), the tangent of the path
//! (`System::tangent_predictor`; the prescribed end moves interpolated linearly
//! in arc length along each rod if that starts closer to equilibrium).
//!
//! Straight rods under prescribed shortening: the straight state is singular
//! (lateral motion changes lengths only at second order), so on the first step a
//! rod that is straight and whose fixed ends approach each other gets a seed
//! w(s) = A sin^2(pi s/L) along its first edge's d1, with A = (2/pi) sqrt(Delta L),
//! the amplitude whose shortening equals the step's Delta (a documented rule).
//!
//! A step that changes the regime of the density (the Sadowsky ribbon's
//! |kappa1| = |Omega| line) is bisected up to 3 times, so steps bracket the kink.
//!
//! `on_saddle: leave`: a converged state with negative eigenvalues is left along
//! its lowest mode (inverse iteration from a fixed start vector), scaled to a
//! largest displacement of 1e-2 L, with the sign that lowers the energy (plus if
//! equal), and re-converged at the same lambda by descent; the saddle is recorded.
//! With `leave`, a step on which Newton fails is retried by descent from the
//! same predictor (a branch of stable states may end at a bifurcation).

use crate::geometry::rotation::log_map;
use crate::response::{self, Reaction};
use crate::solver::{Mode, NewtonOptions, SolverFailure, System};
use crate::structure::{State, Structure};
use crate::system::{Evaluation, Order};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnSaddle {
    Stay,
    Leave,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Predictor {
    Secant,
    None,
}

/// The solver of each step's equilibrium.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Sparse Newton on the KKT system (exact Hessian, line search).
    Newton,
    /// L-BFGS on the augmented Lagrangian (method of multipliers).
    Lbfgs,
}

#[derive(Clone, Debug)]
pub struct ContinuationOptions {
    pub steps: usize,
    pub newton: NewtonOptions,
    pub on_saddle: OnSaddle,
    pub predictor: Predictor,
    pub min_eigenvalue: bool,
    /// Halvings allowed before giving up.
    pub max_halvings: u32,
    /// Newton (default) or L-BFGS for each step's equilibrium.
    pub method: Method,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct LeftSaddle {
    pub negative_eigenvalues: usize,
    pub energy: f64,
}

#[derive(Clone, Debug)]
pub struct StepRecord {
    pub lambda: f64,
    pub energy: f64,
    pub iterations: usize,
    pub residual: f64,
    pub residual_history: Vec<f64>,
    /// The residual's round-off floor, when Newton stopped on it above the tolerance.
    pub residual_floor: Option<f64>,
    pub constraint_violation: f64,
    pub negative_eigenvalues: usize,
    pub zero_eigenvalues: usize,
    pub min_eigenvalue: Option<f64>,
    pub reactions: Vec<Reaction>,
    pub force: Option<f64>,
    pub end_forces: Vec<[f64; 3]>,
    /// Per joint, per rod: force and moment the joint exerts on the rod.
    pub joint_reactions: Vec<[[f64; 6]; 2]>,
    pub left_saddle: Option<LeftSaddle>,
    pub seconds: f64,
}

/// Why a continuation stopped before lambda = 1. `Display` gives the message
/// written to results.json's `failure`.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The step to `target` failed at the smallest step the halving allows.
    StepFailed {
        /// The lambda the failed step aimed at.
        target: f64,
        /// The step length at the last attempt (the grid step / 2^max_halvings).
        step: f64,
        /// Failed attempts in a row, the last one included.
        consecutive: usize,
        /// Why the solver failed at the last attempt.
        cause: SolverFailure,
    },
    /// The per-step observer asked to stop (SIGINT or SIGTERM in `rodnet run`).
    Interrupted,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::StepFailed {
                target,
                step,
                consecutive,
                cause,
            } => write!(
                f,
                "step to lambda = {target:.6} failed at the minimum step {step:.3e} ({consecutive} consecutive failures): {cause}"
            ),
            Self::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for Failure {}

pub struct Outcome {
    pub steps: Vec<StepRecord>,
    pub state: State,
    pub failure: Option<Failure>,
    pub symbolic_factorizations: usize,
}

/// Post-processing of a converged state; `ev` is its evaluation with Hessians
/// when the solver has it (else it is evaluated here).
pub fn record(
    sys: &mut System,
    st: &State,
    opts: &ContinuationOptions,
    ev: Option<Evaluation>,
) -> StepRecord {
    let s = sys.s;
    let ev = ev.unwrap_or_else(|| sys.evaluate(st, Order::Hessian));
    let g = sys.lagrangian_gradient(&ev, &st.multipliers, 0.0);
    let reactions = response::reactions(s, st, &g);
    let force = response::move_force(s, &reactions);
    let r = sys.residual(&ev, &st.multipliers);
    let band = sys.zero_band(&r);
    let (neg, zero) = sys.inertia_within(&ev, &st.multipliers, band);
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
        energy: ev.energy,
        iterations: 0,
        residual,
        residual_history: vec![],
        residual_floor,
        constraint_violation: response::inextensibility_violation(s, st),
        negative_eigenvalues: neg,
        zero_eigenvalues: zero,
        min_eigenvalue,
        reactions,
        force,
        end_forces: response::end_forces(s, st, &ev, &grads),
        joint_reactions: response::joint_reactions(s, st, &ev, &grads),
        left_saddle: None,
        seconds: 0.0,
    }
}

/// Full-DOF secant increment from `prev` to `cur`, times `ratio`, on the unknowns
/// (prescribed coordinates and rotations are set by `State::set_lambda`); multipliers too.
fn secant(s: &Structure, prev: &State, cur: &State, ratio: f64) -> (Vec<f64>, Vec<f64>) {
    let d = &s.dofs;
    let mut dq = vec![0.0; d.n_full()];
    for p in 0..s.n_points {
        for k in 0..3 {
            dq[d.pos(p, k)] = ratio * (cur.x[p][k] - prev.x[p][k]);
        }
    }
    for e in 0..s.edges.len() {
        dq[d.theta(e)] = ratio * (cur.theta[e] - prev.theta[e]);
    }
    for b in 0..s.bodies.len() {
        let f = cur.body_frames[b];
        let w = log_map(&(f * prev.body_frames[b].transpose()));
        let wb = f.transpose() * w;
        // only free rotation components: prescribed ones follow `set_lambda`
        for k in 0..3 {
            if d.unknown[d.body(b, k)].is_some() {
                dq[d.body(b, k)] = ratio * wb[k];
            }
        }
        dq[d.body(b, 3)] = ratio * (cur.pin_angles[b] - prev.pin_angles[b]);
    }
    let dm = cur
        .multipliers
        .iter()
        .zip(&prev.multipliers)
        .map(|(c, p)| ratio * (c - p))
        .collect();
    (dq, dm)
}

/// The prescribed moves from `st` to `lambda` at one point.
fn prescribed_move(s: &Structure, point: usize, dl: f64) -> nalgebra::Vector3<f64> {
    let mut v = nalgebra::Vector3::zeros();
    for p in &s.prescribed {
        if p.dof / 3 == point {
            v[p.dof % 3] = dl * p.delta;
        }
    }
    v
}

/// Fallback first-step predictor (when the tangent cannot be formed): prescribed
/// end moves interpolated linearly in arc length along each rod, plus the seed
/// for straight rods under shortening.
fn first_predictor(s: &Structure, st: &State, lambda: f64) -> Vec<f64> {
    let d = &s.dofs;
    let mut dq = straight_seed(s, st, lambda);
    let dl = lambda - st.lambda;
    for rod in &s.rods {
        let (p0, p1) = (rod.points[0], *rod.points.last().unwrap());
        let (u0, u1) = (prescribed_move(s, p0, dl), prescribed_move(s, p1, dl));
        for (i, &p) in rod.points.iter().enumerate() {
            let t = rod.s_nodes[i] / rod.length;
            let u = u0 * (1.0 - t) + u1 * t;
            for k in 0..3 {
                if d.unknown[d.pos(p, k)].is_some() {
                    dq[d.pos(p, k)] += u[k];
                }
            }
        }
    }
    dq
}

/// The seed for a straight rod whose fixed ends approach each other (module doc):
/// the straight state is singular, so the tangent has no lateral part.
fn straight_seed(s: &Structure, st: &State, lambda: f64) -> Vec<f64> {
    let d = &s.dofs;
    let mut dq = vec![0.0; d.n_full()];
    let dl = lambda - st.lambda;
    for (r, rod) in s.rods.iter().enumerate() {
        let (p0, p1) = (rod.points[0], *rod.points.last().unwrap());
        let (u0, u1) = (prescribed_move(s, p0, dl), prescribed_move(s, p1, dl));
        let len = rod.length;
        let straight = s
            .stencils
            .iter()
            .enumerate()
            .filter(|(_, x)| x.rod == r)
            .all(|(i, _)| {
                let k = st.strains(s, i);
                k[0].abs() + k[1].abs() < 1e-12 / len
            });
        let fixed = |p: usize| (0..3).all(|k| d.unknown[d.pos(p, k)].is_none());
        if straight && fixed(p0) && fixed(p1) {
            let before = (st.x[p1] - st.x[p0]).norm();
            let after = (st.x[p1] + u1 - st.x[p0] - u0).norm();
            let shortening = before - after;
            if shortening > 0.0 {
                let amp = 2.0 / std::f64::consts::PI * (shortening * len).sqrt();
                let e0 = rod.edges[0];
                let dir = st.u_ref[e0] * st.theta[e0].cos()
                    + st.t_ref[e0].cross(&st.u_ref[e0]) * st.theta[e0].sin();
                for (i, &p) in rod.points.iter().enumerate() {
                    let w = amp * (std::f64::consts::PI * rod.s_nodes[i] / len).sin().powi(2);
                    for k in 0..3 {
                        if d.unknown[d.pos(p, k)].is_some() {
                            dq[d.pos(p, k)] += w * dir[k];
                        }
                    }
                }
            }
        }
    }
    dq
}

/// Halvings of a step that changes the regime of the density (see [`degenerate_cells`]).
const KINK_HALVINGS: i32 = 3;

/// The number of samples in the degenerate branch of the density
/// (Sadowsky: |kappa1| < |Omega|; always 0 for Kirchhoff rods). A step that
/// changes it crosses the kink of the force curve and is bisected, so that the
/// kink is bracketed by steps at most 1/8 of the grid step apart.
fn degenerate_cells(s: &Structure, st: &State) -> usize {
    if !matches!(s.material, crate::energy::model::Material::Sadowsky { .. }) {
        return 0;
    }
    (0..s.stencils.len())
        .filter(|&i| s.material.in_degenerate_branch(st.strains(s, i)))
        .count()
}

/// Leave a saddle along its lowest mode and descend to a state of lower energy.
fn leave_saddle(sys: &mut System, st: &State, opts: &ContinuationOptions) -> Option<State> {
    let s = sys.s;
    let ev = sys.evaluate(st, Order::Hessian);
    let lmin = sys.min_eigenvalue(&ev, &st.multipliers)?;
    let sigma = lmin - 1e-3 * lmin.abs().max(1e-6);
    let v = sys.lowest_mode(&ev, &st.multipliers, sigma)?;
    let dq = sys.to_full(&v);
    let maxpos = (0..s.n_points)
        .map(|p| (dq[3 * p].powi(2) + dq[3 * p + 1].powi(2) + dq[3 * p + 2].powi(2)).sqrt())
        .fold(0.0, f64::max);
    let scale = if maxpos > 0.0 {
        1e-2 * s.reference_length / maxpos
    } else {
        1e-2
    };
    let energy = |x: &State| {
        let e = sys.evaluate(x, Order::Energy);
        e.energy + e.load_potential
    };
    let plus = st.apply(s, &dq.iter().map(|v| v * scale).collect::<Vec<_>>());
    let minus = st.apply(s, &dq.iter().map(|v| -v * scale).collect::<Vec<_>>());
    let start = if energy(&minus) < energy(&plus) {
        minus
    } else {
        plus
    };
    let (out, rep) = sys.solve(start, &opts.newton, Mode::Descent);
    rep.converged.then_some(out)
}

/// Run the continuation; `on_step` sees every accepted step (for incremental output).
pub fn run(
    sys: &mut System,
    mut st: State,
    opts: &ContinuationOptions,
    mut on_step: impl FnMut(&State, &StepRecord, &[StepRecord]) -> bool,
) -> Outcome {
    let s = sys.s;
    let dl0 = 1.0 / opts.steps as f64;
    let mut dl = dl0;
    let mut prev: Option<State> = None;
    let mut prev2: Option<State> = None;
    let mut steps: Vec<StepRecord> = Vec::new();
    let mut failure = None;
    let mut halvings = 0u32;
    // equilibrate the initial state at its own lambda first (it is one already
    // when the rods are stress-free in it); the tangent predictor then starts
    // from an equilibrium. If this fails, the first step does it.
    if opts.method == Method::Newton {
        let (sol, rep) = sys.solve(st.clone(), &opts.newton, Mode::Equilibrium);
        if rep.converged {
            st = sol;
        }
    }
    // the regime count of the current state (kept, not recomputed per attempt)
    let mut st_degenerate = degenerate_cells(s, &st);
    while st.lambda < 1.0 - 1e-14 {
        let t0 = Instant::now();
        // next target: not past the next grid point
        let next_grid = ((st.lambda / dl0 + 1e-9).floor() + 1.0) * dl0;
        let target = (st.lambda + dl).min(next_grid).min(1.0);
        let mut trial = st.clone();
        if opts.predictor == Predictor::Secant {
            match &prev {
                Some(p) => {
                    let (x, h1) = (target - st.lambda, st.lambda - p.lambda);
                    // quadratic through the last three converged states (Newton's
                    // divided differences), or the secant through two
                    let (dq, dm) = match &prev2 {
                        Some(p2) => {
                            let h2 = p.lambda - p2.lambda;
                            let span = st.lambda - p2.lambda;
                            let c1 = x / h1 + x * (x + h1) / (span * h1);
                            let c2 = -x * (x + h1) / (span * h2);
                            let (a, am) = secant(s, p, &st, c1);
                            let (b, bm) = secant(s, p2, p, c2);
                            (
                                a.iter().zip(&b).map(|(u, v)| u + v).collect::<Vec<_>>(),
                                am.iter().zip(&bm).map(|(u, v)| u + v).collect::<Vec<_>>(),
                            )
                        }
                        None => secant(s, p, &st, x / h1),
                    };
                    trial = st.apply(s, &dq);
                    for (m, d) in trial.multipliers.iter_mut().zip(dm) {
                        *m += d;
                    }
                }
                None => {
                    // the tangent, unless the simple predictor starts closer to
                    // equilibrium (near a singular state the tangent can be huge)
                    let mut simple = st.apply(s, &first_predictor(s, &st, target));
                    simple.set_lambda(s, target);
                    trial = match sys.tangent_predictor(&st, target) {
                        Some(t) => {
                            let t = t.apply(s, &straight_seed(s, &st, target));
                            if sys.residual_norm(&t) <= sys.residual_norm(&simple) {
                                t
                            } else {
                                simple
                            }
                        }
                        None => simple,
                    }
                }
            }
        } else if prev.is_none() && steps.is_empty() {
            // even without a predictor the straight-rod seed is needed
            trial = st.apply(s, &first_predictor(s, &st, target));
        }
        trial.set_lambda(s, target);
        // `leave`: a branch of stable states may end (it merges with another at a
        // bifurcation); when Newton cannot follow it, descend to a minimum instead
        let descent_start = (opts.on_saddle == OnSaddle::Leave && opts.method == Method::Newton)
            .then(|| trial.clone());
        let (mut sol, mut rep) = match opts.method {
            Method::Newton => sys.solve(trial, &opts.newton, Mode::Equilibrium),
            Method::Lbfgs => crate::solver::lbfgs::solve(sys, trial, &opts.newton),
        };
        let mut descended = false;
        if let (false, Some(start)) = (rep.converged, descent_start) {
            let (s2, r2) = sys.solve(start, &opts.newton, Mode::Descent);
            if r2.converged {
                (sol, rep, descended) = (s2, r2, true);
            }
        }
        if !rep.converged {
            // the smallest step is the grid step / 2^max_halvings
            if dl <= dl0 / f64::powi(2.0, opts.max_halvings as i32) * (1.0 + 1e-9) {
                failure = Some(Failure::StepFailed {
                    target,
                    step: dl,
                    consecutive: halvings as usize + 1,
                    // every unconverged return of the solvers names its reason
                    cause: rep
                        .failure
                        .clone()
                        .unwrap_or(SolverFailure::IterationLimit {
                            iterations: rep.iterations,
                            residual: rep.residuals.last().copied().unwrap_or(f64::NAN),
                        }),
                });
                break;
            }
            halvings += 1;
            dl *= 0.5;
            continue;
        }
        // resolve a change of regime of the density (the Sadowsky kink) by
        // bisecting the step that crosses it, down to grid step / 2^KINK_HALVINGS
        if dl > dl0 / f64::powi(2.0, KINK_HALVINGS) * (1.0 + 1e-9)
            && degenerate_cells(s, &sol) != st_degenerate
        {
            dl *= 0.5;
            continue;
        }
        halvings = 0;
        let mut rec = record(sys, &sol, opts, rep.evaluation.take());
        let mut iterations = rep.iterations;
        let mut history = rep.residuals.clone();
        if opts.on_saddle == OnSaddle::Leave && rec.negative_eigenvalues > 0 {
            let saddle = LeftSaddle {
                negative_eigenvalues: rec.negative_eigenvalues,
                energy: rec.energy,
            };
            if let Some(left) = leave_saddle(sys, &sol, opts) {
                sol = left;
                rec = record(sys, &sol, opts, None);
                rec.left_saddle = Some(saddle);
                iterations += 1;
                history.push(rec.residual);
                // the secant through a jump is meaningless: restart the predictor here
                prev = None;
                prev2 = None;
            }
        }
        rec.iterations = iterations;
        // the solver's own floor (L-BFGS) may lie above the round-off floor
        rec.residual_floor = rec.residual_floor.map(|f| f.max(rep.floor));
        rec.residual_history = history;
        rec.seconds = t0.elapsed().as_secs_f64();
        let jumped = rec.left_saddle.is_some() || descended;
        if !jumped {
            prev2 = prev.take();
            prev = Some(st.clone());
        }
        st = sol;
        st_degenerate = degenerate_cells(s, &st);
        steps.push(rec);
        if !on_step(&st, steps.last().unwrap(), &steps) {
            failure = Some(Failure::Interrupted);
            break;
        }
        if jumped {
            prev = None;
            prev2 = None;
        }
        dl = (dl * 2.0).min(dl0);
    }
    Outcome {
        steps,
        state: st,
        failure,
        symbolic_factorizations: sys.symbolic_factorizations(),
    }
}
