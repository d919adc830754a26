//! Pseudo-arclength continuation (`continuation.method: "arclength"`): lambda
//! is an unknown, closed by the arc-length equation in the scaled unknowns
//! (`solver::arclength`: positions over L, angles in radians, lambda with
//! weight [`LAMBDA_WEIGHT`]), so the path goes round folds (lambda may
//! decrease).
//!
//! Each step predicts along the unit tangent at the last state (the bordered
//! system [J, -d(rhs)/dlambda; tau_old^T W, w tau_old_lambda] v = [0; 1],
//! oriented by <tau_new, tau_old> > 0), corrects on the hyperplane normal to
//! it, and adapts the step to Newton's iterations: ds <- ds clamp(target /
//! iterations, 1/2, 2), at least 3/2 ds when the corrector took no more
//! than the target, within [`ArclengthOptions::min_step`, `max_step`]; a
//! failed corrector, or a step over which the tangent turns by more than 60
//! degrees (the inner-product orientation would be fooled), halves ds down to
//! `min_step`. The run ends at lambda = 1 (the step that crosses it is landed
//! on 1 by Newton in lambda), after `max_steps` steps, or when lambda leaves
//! [`lambda_min`, `lambda_max`], or, on an assembly, when the height it
//! prescribes leaves (0, L) (incomplete, with the reason). Zero modes are
//! held by phase conditions, as in natural continuation. Only `on_saddle:
//! stay` is allowed (a saddle on the path is followed, not left). A branch
//! ([`PathStart::closes`]) also ends when it comes back to its start, within
//! one step after more than three steps' length (a closed loop), or within
//! one step of another critical point of its parent ([`PathStart::ends_at`]).
//! At a step where its own count changes, "one step" is the longest of its
//! last [`ENDS_AT_REACH`] steps: the frayed Sadowsky branch's cells pass
//! |kappa1| = |Omega| one after another as it nears the cylinder's kink, and
//! past a kink of its own, next to the cylinder's, its steps fall to 1e-6 and
//! it would creep on without ever coming within one of them.

use super::critical::{self, CriticalMode, CriticalPoint, Segment};
use super::zero_modes::ZeroModes;
use super::{record, ContinuationOptions, Failure, Outcome, StepRecord};
use crate::evaluation::System;
use crate::solver::arclength::{self, Tangent};
use crate::solver::{EquilibriumProblem, Mode, NewtonOptions, SolverFailure};
use crate::structure::State;
use std::time::Instant;

pub use crate::solver::arclength::LAMBDA_WEIGHT;

/// How many of the last accepted steps set the reach within which a branch
/// ends at another critical point of its parent (module doc).
pub const ENDS_AT_REACH: usize = 5;

/// The rest of an arc-length path's state at an accepted step, beyond the
/// state itself: what the next step starts from.
#[derive(Clone, Debug)]
pub struct PathPoint {
    /// The oriented unit tangent there.
    pub tangent: Tangent,
    /// The next step's arc length (adapted to this step's iterations).
    pub next_step: f64,
    /// The zero modes held by phase conditions on the next step.
    pub zero: ZeroModes,
}

/// The options of arc-length continuation (scene `continuation`).
#[derive(Clone, Debug, PartialEq)]
pub struct ArclengthOptions {
    /// The first step's arc length (1/steps).
    pub first_step: f64,
    /// The smallest step (a failure there ends the run).
    pub min_step: f64,
    /// The largest step.
    pub max_step: f64,
    /// The most steps.
    pub max_steps: usize,
    /// Newton iterations the step adaptation aims at.
    pub target_iterations: usize,
    /// The run stops when lambda falls below this.
    pub lambda_min: f64,
    /// ... or rises above this (and ends at lambda = 1 when it crosses it upwards).
    pub lambda_max: f64,
    /// Assemblies: the height lambda prescribes; the run also stops when it
    /// leaves (0, L) (a flat or inverted assembly, or one taller than its rods).
    pub height: Option<HeightLimits>,
}

/// The height h = h0 + lambda (h1 - h0) of an assembly
/// ([`crate::scene::assembly::height_at`]) and the open interval (0, L) it
/// must stay in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightLimits {
    /// h0, the height at lambda = 0.
    pub h0: f64,
    /// h1, the height at lambda = 1.
    pub h1: f64,
    /// L, the rods' length.
    pub length: f64,
}

impl HeightLimits {
    /// The height at `lambda`.
    pub fn at(&self, lambda: f64) -> f64 {
        crate::scene::assembly::height_at(self.h0, self.h1, lambda)
    }

    /// Whether the height at `lambda` lies in (0, L).
    pub fn contains(&self, lambda: f64) -> bool {
        let h = self.at(lambda);
        h > 0.0 && h < self.length
    }
}

/// The factor of the next step after a corrector of `iterations` Newton
/// iterations: target/iterations within [1/2, 2], and at least 3/2 when the
/// corrector took no more than the target (a step that converges at the
/// target grows: after a run of halvings, at a kink of the density, the
/// steps would otherwise stay small).
fn step_factor(target: usize, iterations: usize) -> f64 {
    let f = (target as f64 / iterations.max(1) as f64).clamp(0.5, 2.0);
    if iterations <= target {
        f.max(1.5)
    } else {
        f
    }
}

/// The cosine of the largest turn of the tangent accepted over one step (60 degrees).
const MAX_TURN_COSINE: f64 = 0.5;

/// Where a traced path starts (the equilibrium at lambda = 0 of [`run`], a
/// bifurcation point for a branch, or a checkpoint).
#[derive(Clone, Debug)]
pub struct PathStart {
    /// A converged state on the path.
    pub state: State,
    /// The direction of the first predictor (unit in the arc-length metric);
    /// it also orients the first tangent.
    pub tangent: Tangent,
    /// The first step's arc length.
    pub ds: f64,
    /// The zero modes held by phase conditions on the first step.
    pub zero: ZeroModes,
    /// Negative eigenvalues at the start; None at a singular start (a
    /// bifurcation point): the first step's count is taken, and no critical
    /// point is sought over the first step, nor its tangent's turn checked.
    pub count: Option<usize>,
    /// The scaled arc length already run to the start.
    pub arclength: f64,
    /// Stop when the path comes back to the start (a branch that is a closed
    /// loop): within one step of it, after more than three steps' length.
    pub closes: bool,
    /// Stop when the path comes within one step of one of these states (a
    /// branch reaching another critical point of its parent path), each with
    /// its index among the parent's critical points.
    pub ends_at: Vec<(usize, State)>,
}

/// Run arc-length continuation from `st` (module doc); `on_step` sees every
/// accepted step and may stop the run.
pub fn run(
    sys: &mut System,
    mut st: State,
    opts: &ContinuationOptions,
    arc: &ArclengthOptions,
    on_step: impl FnMut(&State, &StepRecord, &[StepRecord]) -> bool,
) -> Outcome {
    let plain = NewtonOptions {
        phase: Vec::new(),
        ..opts.newton.clone()
    };
    let (sol, rep) = sys.solve(st.clone(), &plain, Mode::Equilibrium);
    if rep.converged {
        st = sol;
    }
    let start_record = record(sys, &st, opts, None);
    let zero = ZeroModes::new(sys, start_record.zero_modes);
    let dim = sys.n_unknowns() + sys.n_constraints();
    let Some((tangent, _)) =
        arclength::tangent(sys, &st, &Tangent::along_lambda(dim), zero.phase_rows())
    else {
        return Outcome {
            steps: Vec::new(),
            state: st,
            failure: Some(Failure::StepFailed {
                target: 0.0,
                step: arc.first_step,
                consecutive: 1,
                cause: SolverFailure::Singular,
            }),
            critical_points: Vec::new(),
            symbolic_factorizations: sys.symbolic_factorizations(),
        };
    };
    let start = PathStart {
        state: st,
        tangent,
        ds: arc.first_step,
        zero,
        count: Some(start_record.negative_eigenvalues),
        arclength: 0.0,
        closes: false,
        ends_at: Vec::new(),
    };
    trace(sys, start, opts, arc, on_step)
}

/// Trace the path from `start` by arc length (module doc) until lambda = 1,
/// `max_steps`, or lambda leaves its range; `on_step` sees every accepted
/// step (its record's `path` holds the tangent there and the next step's
/// length, the restartable rest of the state; only the last record keeps it).
pub fn trace(
    sys: &mut System,
    start: PathStart,
    opts: &ContinuationOptions,
    arc: &ArclengthOptions,
    mut on_step: impl FnMut(&State, &StepRecord, &[StepRecord]) -> bool,
) -> Outcome {
    let s = sys.s;
    let mut steps: Vec<StepRecord> = Vec::new();
    let mut critical_points: Vec<CriticalPoint> = Vec::new();
    let mut failure = None;
    let plain = NewtonOptions {
        phase: Vec::new(),
        ..opts.newton.clone()
    };
    let PathStart {
        state: mut st,
        tangent: mut tau,
        ds,
        mut zero,
        count,
        arclength: mut arclength_so_far,
        closes,
        ends_at,
    } = start;
    let origin = closes.then(|| (st.clone(), tau.clone(), arclength_so_far));
    // the arc-length metric W (constant), and the scaled distance between two
    // states (unknowns by W, lambda by w_lambda)
    let w = arclength::weights(&*sys);
    let distance = |a: &State, b: &State| -> (Tangent, f64) {
        let d = super::predictor::difference(s, a, b);
        let n = d.dot(&d, &w).sqrt();
        (d, n)
    };
    let singular_start = count.is_none();
    let mut count = count.unwrap_or(0);
    let mut ds = ds.clamp(arc.min_step, arc.max_step);
    let mut failures = 0usize;
    // the lengths of the last accepted steps (the reach of `ends_at`)
    let mut recent: std::collections::VecDeque<f64> = Default::default();
    while steps.len() < arc.max_steps {
        let t0 = Instant::now();
        let phase = zero.phase_rows().to_vec();
        let newton = NewtonOptions {
            phase: phase.clone(),
            ..opts.newton.clone()
        };
        let mut predicted = st.clone();
        predicted.set_lambda(s, st.lambda + ds * tau.lambda);
        let predicted = crate::solver::newton::trial(&*sys, &predicted, &tau.z, ds);
        let (mut sol, mut rep) = arclength::correct(sys, predicted.clone(), 0.0, &tau, &newton);
        if !rep.converged && !phase.is_empty() {
            (sol, rep) = arclength::correct(sys, predicted, 0.0, &tau, &plain);
        }
        // a stop request ends the path within the iteration: the partial step is dropped
        if !rep.converged && crate::control::interrupted() {
            failure = Some(Failure::Interrupted);
            break;
        }
        let mut next = None;
        if rep.converged {
            let mut rec = record(sys, &sol, opts, rep.evaluation.take());
            let next_zero = ZeroModes::new(sys, std::mem::take(&mut rec.zero_modes));
            if let Some((t, _)) = arclength::tangent(sys, &sol, &tau, next_zero.phase_rows()) {
                let turn = t.dot(&tau, &w);
                let first_of_branch = singular_start && steps.is_empty();
                if first_of_branch || turn >= MAX_TURN_COSINE || ds <= arc.min_step * (1.0 + 1e-9) {
                    next = Some((rec, next_zero, t));
                }
            }
        }
        let Some((mut rec, next_zero, next_tau)) = next else {
            failures += 1;
            if ds <= arc.min_step * (1.0 + 1e-9) {
                failure = Some(Failure::StepFailed {
                    target: st.lambda + ds * tau.lambda,
                    step: ds,
                    consecutive: failures,
                    cause: rep.failure.clone().unwrap_or(SolverFailure::Singular),
                });
                break;
            }
            ds = (0.5 * ds).max(arc.min_step);
            continue;
        };
        failures = 0;
        // the step that crosses lambda = 1 upwards is landed on it by Newton in lambda
        let crosses_target = st.lambda < 1.0 - 1e-12 && sol.lambda >= 1.0 - 1e-12;
        if crosses_target {
            let t = (1.0 - st.lambda) / (sol.lambda - st.lambda);
            let mut start = super::predictor::blend(s, &st, &sol, t);
            start.set_lambda(s, 1.0);
            let (landed, lrep) = sys.solve(start, &newton, Mode::Equilibrium);
            if lrep.converged {
                let step = ds * t;
                sol = landed;
                rec = record(sys, &sol, opts, None);
                rec.zero_modes.clear();
                rec.iterations = lrep.iterations;
                rec.residual_history = lrep.residuals.clone();
                arclength_so_far += step;
            } else {
                rec.iterations = rep.iterations;
                rec.residual_history = rep.residuals.clone();
                arclength_so_far += ds;
            }
        } else {
            rec.iterations = rep.iterations;
            rec.residual_history = rep.residuals.clone();
            arclength_so_far += ds;
        }
        if sol.lambda < arc.lambda_min || sol.lambda > arc.lambda_max {
            failure = Some(Failure::LeftRange {
                lambda: sol.lambda,
                lambda_min: arc.lambda_min,
                lambda_max: arc.lambda_max,
            });
            break;
        }
        if let Some(h) = arc.height.filter(|h| !h.contains(sol.lambda)) {
            failure = Some(Failure::LeftHeight {
                height: h.at(sol.lambda),
                length: h.length,
            });
            break;
        }
        rec.arclength = Some(arclength_so_far);
        rec.seconds = t0.elapsed().as_secs_f64();
        if singular_start && steps.is_empty() {
            count = rec.negative_eigenvalues;
        }
        if opts.critical != CriticalMode::Off && rec.negative_eigenvalues != count {
            let located = (opts.critical == CriticalMode::Locate)
                .then(|| {
                    let seg = Segment::Arc {
                        tangent: &tau,
                        next: &next_tau,
                        ds,
                    };
                    critical::locate(sys, &seg, &st, &sol, count, &zero, opts)
                })
                .flatten();
            critical_points.push(CriticalPoint {
                step: steps.len(),
                lambda_before: st.lambda,
                lambda_after: sol.lambda,
                negative_before: count,
                negative_after: rec.negative_eigenvalues,
                located,
            });
        }
        let jumped = rec.negative_eigenvalues != count;
        count = rec.negative_eigenvalues;
        let taken = ds;
        recent.push_back(taken);
        if recent.len() > ENDS_AT_REACH {
            recent.pop_front();
        }
        let factor = step_factor(arc.target_iterations, rec.iterations);
        ds = (ds * factor).clamp(arc.min_step, arc.max_step);
        st = sol;
        zero = next_zero;
        tau = next_tau;
        rec.path = Some(PathPoint {
            tangent: tau.clone(),
            next_step: ds,
            zero: zero.clone(),
        });
        if let Some(last) = steps.last_mut() {
            last.path = None;
        }
        steps.push(rec);
        if !on_step(&st, steps.last().unwrap(), &steps) {
            failure = Some(Failure::Interrupted);
            break;
        }
        if crosses_target {
            break;
        }
        if let Some((o, direction, s0)) = &origin {
            let (back, d) = distance(o, &st);
            if arclength_so_far - s0 > 3.0 * taken && d <= taken {
                failure = Some(Failure::Closed {
                    steps: steps.len(),
                    side: back.dot(direction, &w).signum(),
                    target: None,
                });
                break;
            }
        }
        // within the last step; or, at a step whose count changed (a kink of
        // its own next to the parent's), within the longest of the last few
        let reach = if jumped {
            recent.iter().fold(taken, |m, &x| m.max(x))
        } else {
            taken
        };
        if let Some((k, _)) = ends_at.iter().find(|(_, e)| distance(e, &st).1 <= reach) {
            failure = Some(Failure::Closed {
                steps: steps.len(),
                side: 0.0,
                target: Some(*k),
            });
            break;
        }
    }
    if failure.is_none() && (st.lambda - 1.0).abs() > 1e-12 {
        failure = Some(Failure::MaxSteps {
            steps: arc.max_steps,
            lambda: st.lambda,
        });
    }
    Outcome {
        steps,
        state: st,
        failure,
        critical_points,
        symbolic_factorizations: sys.symbolic_factorizations(),
    }
}

#[cfg(test)]
mod tests {
    use super::step_factor;

    /// A corrector at the target grows the step (it would stall after a
    /// run of halvings otherwise); fewer iterations grow it up to 2x, more
    /// shrink it down to 1/2.
    #[test]
    fn steps_grow_at_the_target_and_shrink_above() {
        assert_eq!(step_factor(4, 4), 1.5);
        assert_eq!(step_factor(4, 1), 2.0);
        assert_eq!(step_factor(4, 3), 1.5);
        assert_eq!(step_factor(4, 5), 0.8);
        assert_eq!(step_factor(4, 20), 0.5);
    }
}
