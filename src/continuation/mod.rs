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
//! The first step from a state where the path leaves like sqrt(Delta lambda)
//! (straight rods whose held ends approach, in any network) is seeded by the
//! whole structure's linear buckling modes (`onset`); `imperfection` replaces
//! that rule by a mode and amplitude of the user's.
//!
//! A step that changes the regime of the density (the Sadowsky ribbon's
//! |kappa1| = |Omega| line) is bisected up to 3 times, so steps bracket the kink.
//!
//! `on_saddle: leave`: a converged state with negative eigenvalues is left
//! towards a minimum of the total potential by the rule of `saddle` (the
//! lowest two modes, both signs, a search along each, Newton's descent); a
//! step whose state stays unstable fails (halving, then the run stops with
//! the reason). The step after an escape starts from the escaped state with
//! its amplitude along the saddle's lowest mode grown by
//! r = sqrt(mu(target)/mu(lambda)) of the branch left and the rest of the
//! escape's displacement by r^2 (`saddle::after_escape`), and the branch is
//! extrapolated afresh from the step after it.
//!
//! Zero modes of the reduced Hessian at the last converged state are removed
//! from every predictor and held by phase conditions in the corrector
//! (`zero_modes`): continuation does not drift along them.
//!
//! With `leave`, a step on which Newton fails is retried by descent from the
//! same predictor (a branch of stable states may end at a bifurcation).

pub mod arclength;
pub mod branches;
pub mod critical;
pub mod linear_buckling;
mod onset;
mod predictor;
mod record;
mod saddle;
mod steps;
pub mod zero_modes;

pub use arclength::{ArclengthOptions, PathPoint, PathStart};
pub use branches::{Branch, BranchOptions};
pub use critical::{CriticalKind, CriticalMode, CriticalPoint, Located};
pub use record::record;

use crate::evaluation::System;
use crate::response::Reaction;
use crate::solver::{Mode, NewtonOptions, SolverFailure};
use crate::structure::State;
use std::time::Instant;

/// What a converged step with negative eigenvalues of the reduced Hessian (a
/// saddle of the energy on the constraint manifold) does (scene `solver.on_saddle`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnSaddle {
    /// Keep the saddle: the step is recorded as converged, with its
    /// `negative_eigenvalues`, and the branch is followed on.
    Stay,
    /// Never accept a saddle: leave it towards a minimum of the total potential
    /// at the same lambda (the rule of `saddle`), restart the predictor there,
    /// and fail a step that stays unstable; also retry by descent a step that
    /// Newton cannot follow.
    Leave,
}

/// The starting guess of each step's solve (scene `solver.predictor`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Predictor {
    /// Extrapolation on the branch: the quadratic through the last three
    /// converged states, the secant through two, or the tangent of the path
    /// (K dz/dlambda = d rhs/dlambda) on the first step and after a jump.
    Secant,
    /// Start each step from the last converged state (with only the straight-rod
    /// seed on the first step); the prescribed values are still set to the target.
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

/// The options of a continuation run from lambda = 0 to 1.
#[derive(Clone, Debug)]
pub struct ContinuationOptions {
    /// Number of equal increments of lambda (the grid k/steps every run lands on), in the
    /// first load stage (the only one, without stages).
    pub steps: usize,
    /// The counts of the later load stages 1, 2, ... (`Structure::stages`); a stage
    /// without one takes `steps`.
    pub later_stages: Vec<usize>,
    /// Tolerance on the scaled residual (max norm), iteration limit and chord
    /// steps of each solve (L-BFGS uses the tolerance and the limit too).
    pub newton: NewtonOptions,
    /// What a converged saddle does: stay on it, or leave it by descent.
    pub on_saddle: OnSaddle,
    /// The starting guess of each step: extrapolation or the last state.
    pub predictor: Predictor,
    /// Also compute the smallest eigenvalue of the reduced Hessian at every step
    /// (bisection on the inertia, extra factorizations) into
    /// [`StepRecord::min_eigenvalue`].
    pub min_eigenvalue: bool,
    /// Halvings allowed before giving up.
    pub max_halvings: u32,
    /// Newton (default) or L-BFGS for each step's equilibrium.
    pub method: Method,
    /// The user's imperfection of the first step (scene `imperfection`),
    /// replacing the first-step rule (`onset`).
    pub imperfection: Option<Imperfection>,
    /// Arc-length continuation instead of natural (`arclength`), with its options.
    pub arclength: Option<ArclengthOptions>,
    /// What is done where the count of negative eigenvalues changes between steps.
    pub critical: CriticalMode,
    /// The relative tolerance in lambda of a located critical point.
    pub critical_tolerance: f64,
}

/// An imperfection added to the first step: a mode of the linear buckling
/// pencil at the initial equilibrium (scene `imperfection`).
#[derive(Clone, Debug, PartialEq)]
pub struct Imperfection {
    /// Which mode, 1 the lowest critical load.
    pub mode: usize,
    /// Its largest nodal displacement (scene length units); the sign flips the mode.
    pub amplitude: f64,
}

/// The saddle a step left under `on_saddle: leave` (results.json
/// `steps[].left_saddle`): the converged state before the descent.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LeftSaddle {
    /// Eigenvalues of the reduced Hessian of the Lagrangian below -tau at the
    /// saddle (its number of unstable modes).
    pub negative_eigenvalues: usize,
    /// Elastic energy at the saddle (without the loads' potential), in the
    /// scene's units (B per unit length).
    pub energy: f64,
    /// Total potential at the saddle: elastic energy minus the work of the dead loads.
    pub potential: f64,
    /// The mode of the reduced Hessian the escape followed (1 the lowest; `saddle`).
    pub mode: usize,
    /// Its sign (+1 or -1) relative to the inverse iteration's mode.
    pub sign: f64,
    /// The largest nodal displacement from the saddle to the descent's start
    /// (scene length units).
    pub push: f64,
    /// Candidates (mode, sign, push) tried, the accepted one included.
    pub attempts: usize,
    /// Newton iterations of the descent from the accepted start.
    pub iterations: usize,
}

/// What a converged step records ([`record`]); results.json's `steps[]` is made
/// from it.
#[derive(Clone, Debug)]
pub struct StepRecord {
    /// The load parameter of the step, in (0, 1]: the ramp of its stage (the
    /// prescribed moves and the loads of the stage are lambda times their full
    /// values; the earlier stages' are full, the later ones' zero).
    pub lambda: f64,
    /// The load stage the step belongs to (0 without stages); `lambda` is its ramp.
    pub stage: usize,
    /// Elastic energy: the sum of l W(kappa1, kappa2, Omega) over the stencils plus
    /// the energy terms' elastic part, without the dead loads' potential.
    pub energy: f64,
    /// Total potential: `energy` minus the work of the dead loads on the
    /// displacement from the initial state (lambda F . (x - x0) for point loads,
    /// the distributed loads' and gravity's likewise, lambda M . psi for couples),
    /// the quantity an equilibrium makes stationary.
    pub potential: f64,
    /// Solver iterations of the step's last attempt (Newton or L-BFGS), plus the
    /// when a saddle was left.
    pub iterations: usize,
    /// Max norm of the scaled residual at the recorded state: forces times
    /// L^2/B, moments times L/B, constraint values over L (L the longest rod,
    /// B = B1); dimensionless.
    pub residual: f64,
    /// The scaled residual after each iteration of the step's last attempt (and
    /// the recorded state's after leaving a saddle).
    pub residual_history: Vec<f64>,
    /// The residual's round-off floor, when Newton stopped on it above the tolerance.
    pub residual_floor: Option<f64>,
    /// Largest relative edge-length error max |(|e| - l)/l| over all edges.
    pub constraint_violation: f64,
    /// Eigenvalues of the reduced Hessian of the Lagrangian Z^T (Hess Pi +
    /// sum mu Hess c) Z below -tau in the metric D (from the KKT inertia,
    /// Sylvester), tau = 1e-6 B/L widened by |r|_1; 0 for a stable state.
    pub negative_eigenvalues: usize,
    /// Eigenvalues of the same reduced Hessian within +-tau (neutral modes, e.g.
    /// a rigid motion left free or a symmetry of the energy).
    pub zero_eigenvalues: usize,
    /// The eigenvectors of those zero eigenvalues (unknown-space, D-orthonormal;
    /// `solver::inertia::zero_modes`): the next step's phase conditions
    /// (`zero_modes`). Not written to results.json.
    pub zero_modes: Vec<Vec<f64>>,
    /// The smallest eigenvalue of the reduced Hessian in the metric D (units
    /// B/L), when [`ContinuationOptions::min_eigenvalue`] asks for it and the
    /// bisection finds it.
    pub min_eigenvalue: Option<f64>,
    /// Force and moment each support exerts on its rod, R = dL/dx_p on the
    /// prescribed coordinates (global frame).
    pub reactions: Vec<Reaction>,
    /// The generalized force conjugate to the prescribed moves,
    /// sum (R . move)/max |move| = dE/d(lambda max |move|): positive when the
    /// structure resists the moves; None when nothing moves. (For assemblies
    /// results.json's `force` is instead F = dE/dh, the top ends' e3 reactions.)
    pub force: Option<f64>,
    /// Per rod, the force its own terms put on its last point,
    /// d(E_r + mu.c_r)/dx_p (global frame): its internal force in the last cell.
    pub end_forces: Vec<[f64; 3]>,
    /// Per joint, per rod: force and moment the joint exerts on the rod.
    pub joint_reactions: Vec<Vec<[f64; 6]>>,
    /// Per rod, per edge: the internal force n (world axes) that the part beyond
    /// the edge exerts on the part before it (`response::internal_forces`).
    pub internal_forces: Vec<Vec<[f64; 3]>>,
    /// The saddle this step left (`on_saddle: leave`), None otherwise.
    pub left_saddle: Option<LeftSaddle>,
    /// Arc-length continuation: the scaled arc length from the start.
    pub arclength: Option<f64>,
    /// Arc length: the tangent and the next step there (what a restart needs
    /// beyond the state); only the last accepted step keeps it.
    pub path: Option<arclength::PathPoint>,
    /// Wall-clock time of the step, all attempts and the record included, in seconds.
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
    /// Arc length: lambda left [lambda_min, lambda_max].
    LeftRange {
        /// The lambda reached (not recorded as a step).
        lambda: f64,
        /// The range's lower end.
        lambda_min: f64,
        /// The range's upper end.
        lambda_max: f64,
    },
    /// Arc length on an assembly: the height left (0, L) (not recorded as a step).
    LeftHeight {
        /// The height reached.
        height: f64,
        /// L, the rods' length.
        length: f64,
    },
    /// A branch came back to its bifurcation point (a closed loop), or
    /// reached another critical point of its parent path.
    Closed {
        /// Its steps.
        steps: usize,
        /// Back at its own point: +1 if it arrives from the side it left
        /// along, -1 from the other (0 at another point).
        side: f64,
        /// The other point reached (its index among the parent's critical
        /// points), None for its own.
        target: Option<usize>,
    },
    /// Arc length: `max_steps` steps without reaching lambda = 1.
    MaxSteps {
        /// The limit.
        steps: usize,
        /// lambda at the last step.
        lambda: f64,
    },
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
            Self::LeftRange {
                lambda,
                lambda_min,
                lambda_max,
            } => write!(
                f,
                "lambda left [lambda_min, lambda_max] = [{lambda_min}, {lambda_max}] at lambda = {lambda:.6}"
            ),
            Self::LeftHeight { height, length } => write!(
                f,
                "the height left (0, L) = (0, {length}) at h = {height:.6}"
            ),
            Self::Closed {
                steps,
                side,
                target: None,
            } => write!(
                f,
                "the branch closed on itself: after {steps} steps it came back to its bifurcation point, from the {} side of the null vector",
                if *side < 0.0 { "opposite" } else { "same" }
            ),
            Self::Closed {
                steps,
                target: Some(k),
                ..
            } => write!(
                f,
                "the branch reached another critical point of its parent path (the parent's point {k}, counted from 0 on that path) after {steps} steps"
            ),
            Self::MaxSteps { steps, lambda } => write!(
                f,
                "max_steps = {steps} steps taken without reaching lambda = 1 (at lambda = {lambda:.6})"
            ),
        }
    }
}

impl std::error::Error for Failure {}

/// The result of [`run`]: the accepted steps and where the run ended.
pub struct Outcome {
    /// The record of every accepted step, in order of lambda.
    pub steps: Vec<StepRecord>,
    /// The last accepted state (if no step converged, the initial state,
    /// equilibrated at lambda = 0 when Newton could).
    pub state: State,
    /// Why the run stopped before lambda = 1; None if it reached 1.
    pub failure: Option<Failure>,
    /// Where the count of negative eigenvalues changed between accepted steps
    /// (bracketed, or located and classified: `ContinuationOptions::critical`).
    pub critical_points: Vec<CriticalPoint>,
    /// Symbolic analyses of the KKT pattern over the run (the whole structure's
    /// and the symmetry cell's, one each when the pattern never changed).
    pub symbolic_factorizations: usize,
}

/// Run the continuation; `on_step` sees every accepted step (for incremental output).
pub fn run(
    sys: &mut System,
    mut st: State,
    opts: &ContinuationOptions,
    mut on_step: impl FnMut(&State, &StepRecord, &[StepRecord]) -> bool,
) -> Outcome {
    if let Some(arc) = &opts.arclength {
        return arclength::run(sys, st, opts, arc, on_step);
    }
    let s = sys.s;
    let mut critical_points: Vec<CriticalPoint> = Vec::new();
    let mut prev: Option<State> = None;
    let mut prev2: Option<State> = None;
    let mut steps: Vec<StepRecord> = Vec::new();
    let mut failure = None;
    let mut onset: Option<Option<onset::Onset>> = None;
    // equilibrate the initial state at its own lambda first (it is one already
    // when the rods are stress-free in it); the tangent predictor then starts
    // from an equilibrium. If this fails, the first step does it.
    if opts.method == Method::Newton {
        let (sol, rep) = sys.solve(st.clone(), &opts.newton, Mode::Equilibrium);
        if rep.converged {
            st = sol;
        }
    }
    // the zero modes of the current state: removed from each predictor, and
    // the corrector's phase conditions (`zero_modes`)
    let mut zero = zero_modes::ZeroModes::at(sys, &st);
    // the count of negative eigenvalues at the current state (critical points)
    let mut negative = if opts.critical == CriticalMode::Off {
        0
    } else {
        critical_count(sys, &st)
    };
    // the saddle last left and the escape's end, for the next step's start
    let mut escaped: Option<(State, State)> = None;
    // the regime count of the current state (kept, not recomputed per attempt)
    let mut st_degenerate = steps::degenerate_cells(s, &st);
    // stage k ramps while lambda goes from k to k + 1, on its own grid
    'stages: for stage in 0..s.stages.max(1) {
        let count = match stage {
            0 => opts.steps,
            k => opts.later_stages.get(k - 1).copied().unwrap_or(opts.steps),
        };
        let mut control = steps::StepControl::new(count, opts.max_halvings);
        let start = stage as f64;
        if stage > 0 {
            // the path has a kink where the stages meet: no extrapolation across it
            prev = None;
            prev2 = None;
        }
        while st.lambda - start < 1.0 - 1e-14 {
            let t0 = Instant::now();
            // next target: not past the next grid point
            let target = start + control.target(st.lambda - start);
            // the first step: the rule of `onset` where it applies (prepared once)
            let seeded = if steps.is_empty() && prev.is_none() && stage == 0 {
                onset
                    .get_or_insert_with(|| {
                        onset::Onset::prepare(sys, &st, target, opts.imperfection.as_ref())
                    })
                    .as_ref()
                    .map(|o| o.seed(sys, &st, target))
            } else {
                None
            };
            let phase = zero.phase_rows().to_vec();
            let mut from_escape = false;
            // the predicted state, and the same without its zero-mode components
            let (mut raw, mut trial) = match seeded {
                Some(seed) => (None, seed),
                None => {
                    let after = escaped.as_ref().and_then(|(saddle, left)| {
                        saddle::after_escape(sys, saddle, left, target, opts)
                    });
                    from_escape = after.is_some();
                    let predicted = match after {
                        Some(start) => start,
                        None => predictor::predict(
                            sys,
                            &st,
                            prev.as_ref(),
                            prev2.as_ref(),
                            target,
                            opts.predictor,
                            &phase,
                        ),
                    };
                    if phase.is_empty() {
                        (None, predicted)
                    } else {
                        let projected = zero.remove_from(sys, &st, predicted.clone());
                        (Some(predicted), projected)
                    }
                }
            };
            trial.set_lambda(s, target);
            if let Some(r) = raw.as_mut() {
                r.set_lambda(s, target);
            }
            let newton = crate::solver::NewtonOptions {
                phase,
                ..opts.newton.clone()
            };
            // `leave`: a branch of stable states may end (it merges with another at a
            // bifurcation); when Newton cannot follow it, descend to a minimum instead
            let descent_start = (opts.on_saddle == OnSaddle::Leave
                && opts.method == Method::Newton)
                .then(|| raw.clone().unwrap_or_else(|| trial.clone()));
            let (mut sol, mut rep) = match opts.method {
                Method::Newton => sys.solve(trial, &newton, Mode::Equilibrium),
                Method::Lbfgs => sys.solve_lbfgs(trial, &opts.newton),
            };
            // a zero mode that is no symmetry of the path (a mechanism the load
            // stiffens: the rigid tilt of a stress-free helix) leaves a residual
            // along it that the phase condition forbids Newton to remove: retry
            // from the predictor as it was, without phase conditions
            if let (false, Some(start), Method::Newton) = (rep.converged, raw, opts.method) {
                (sol, rep) = sys.solve(start, &opts.newton, Mode::Equilibrium);
            }
            let mut descended = false;
            if let (false, Some(start)) = (rep.converged, descent_start) {
                let (s2, r2) = sys.solve(start, &opts.newton, Mode::Descent);
                if r2.converged {
                    (sol, rep, descended) = (s2, r2, true);
                }
            }
            // a stop request ends the run within the iteration: the partial step is dropped
            if !rep.converged && crate::control::interrupted() {
                failure = Some(Failure::Interrupted);
                break 'stages;
            }
            if !rep.converged {
                if control.at_minimum() {
                    failure = Some(Failure::StepFailed {
                        target,
                        step: control.step(),
                        consecutive: control.failures(),
                        // every unconverged return of the solvers names its reason
                        cause: rep
                            .failure
                            .clone()
                            .unwrap_or(SolverFailure::IterationLimit {
                                iterations: rep.iterations,
                                residual: rep.residuals.last().copied().unwrap_or(f64::NAN),
                            }),
                    });
                    break 'stages;
                }
                control.failed();
                continue;
            }
            // resolve a change of regime of the density (the Sadowsky kink) by
            // bisecting the step that crosses it
            if control.can_bisect_kink() && steps::degenerate_cells(s, &sol) != st_degenerate {
                control.bisect();
                continue;
            }
            let mut rec = record(sys, &sol, opts, rep.evaluation.take());
            rec.stage = stage;
            rec.lambda = sol.lambda - start;
            let mut iterations = rep.iterations;
            let mut history = rep.residuals.clone();
            let mut escape_from: Option<State> = None;
            if opts.on_saddle == OnSaddle::Leave && rec.negative_eigenvalues > 0 {
                let saddle = LeftSaddle {
                    negative_eigenvalues: rec.negative_eigenvalues,
                    energy: rec.energy,
                    potential: rec.potential,
                    mode: 0,
                    sign: 0.0,
                    push: 0.0,
                    attempts: 0,
                    iterations: 0,
                };
                if let Some(esc) = saddle::leave_saddle(sys, &sol, opts) {
                    escape_from = Some(sol.clone());
                    sol = esc.state;
                    rec = record(sys, &sol, opts, None);
                    rec.stage = stage;
                    rec.lambda = sol.lambda - start;
                    rec.left_saddle = Some(LeftSaddle {
                        mode: esc.mode,
                        sign: esc.sign,
                        push: esc.push,
                        attempts: esc.attempts,
                        iterations: esc.iterations,
                        ..saddle
                    });
                    iterations += esc.iterations;
                    history.push(rec.residual);
                    // the secant through a jump is meaningless: restart the predictor here
                    prev = None;
                    prev2 = None;
                }
                // `leave` never accepts a saddle: a step that stays on one fails
                // (halved, then the run stops with the reason)
                if rec.negative_eigenvalues > 0 {
                    if control.at_minimum() {
                        failure = Some(Failure::StepFailed {
                            target,
                            step: control.step(),
                            consecutive: control.failures(),
                            cause: SolverFailure::SaddleNotLeft {
                                negative_eigenvalues: rec.negative_eigenvalues,
                                descended: rec.left_saddle.is_some(),
                            },
                        });
                        break 'stages;
                    }
                    control.failed();
                    continue;
                }
            }
            control.converged();
            rec.iterations = iterations;
            // the solver's own floor (L-BFGS) may lie above the round-off floor
            rec.residual_floor = rec.residual_floor.map(|f| f.max(rep.floor));
            rec.residual_history = history;
            rec.seconds = t0.elapsed().as_secs_f64();
            // (a secant through the escaped state, next to the bifurcation,
            // would extrapolate the sqrt growth linearly: the step after an
            // escape starts the branch afresh too)
            let jumped = rec.left_saddle.is_some() || descended || from_escape;
            // a change of the count on the branch followed (with `leave`, the
            // saddle's count, before the escape): a critical point between
            if opts.critical != CriticalMode::Off && !descended && stage == 0 {
                let (after, b) = match (&rec.left_saddle, &escape_from) {
                    (Some(ls), Some(saddle)) => (ls.negative_eigenvalues, saddle),
                    _ => (rec.negative_eigenvalues, &sol),
                };
                if after != negative {
                    let located = (opts.critical == CriticalMode::Locate)
                        .then(|| {
                            critical::locate(
                                sys,
                                &critical::Segment::Natural,
                                &st,
                                b,
                                negative,
                                &zero,
                                opts,
                            )
                        })
                        .flatten();
                    critical_points.push(CriticalPoint {
                        step: steps.len(),
                        lambda_before: st.lambda,
                        lambda_after: b.lambda,
                        negative_before: negative,
                        negative_after: after,
                        located,
                    });
                }
            }
            negative = rec.negative_eigenvalues;
            if !jumped {
                prev2 = prev.take();
                prev = Some(st.clone());
            }
            // the first step after an escape starts from the escape's mode, grown
            escaped = escape_from.map(|saddle| (saddle, sol.clone()));
            st = sol;
            zero = zero_modes::ZeroModes::new(sys, std::mem::take(&mut rec.zero_modes));
            st_degenerate = steps::degenerate_cells(s, &st);
            steps.push(rec);
            if !on_step(&st, steps.last().unwrap(), &steps) {
                failure = Some(Failure::Interrupted);
                break 'stages;
            }
            if jumped {
                prev = None;
                prev2 = None;
            }
            control.accepted();
        }
    }
    Outcome {
        steps,
        state: st,
        failure,
        critical_points,
        symbolic_factorizations: sys.symbolic_factorizations(),
    }
}

/// The count of negative eigenvalues at a state (the record's rule).
pub(super) fn critical_count(sys: &mut System, st: &State) -> usize {
    let ev = sys.evaluate(st, crate::evaluation::Derivatives::Hessian);
    let r = sys.residual(&ev, &st.multipliers);
    let band = sys.zero_band(&r);
    sys.inertia_within(&ev, &st.multipliers, band).0
}
