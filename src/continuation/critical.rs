//! Critical points between two accepted steps: where the count of negative
//! eigenvalues of the reduced Hessian changes, the point where an eigenvalue
//! crosses zero, located and classified.
//!
//! **Location.** The segment of the path between the steps a and b is
//! parametrized by sigma in [0, sigma_b]: lambda - lambda_a for natural
//! continuation, the arc length along a's tangent (the same hyperplanes as
//! the step's corrector) for arc length. The test function f(sigma) is the
//! eigenvalue of the reduced Hessian nearest zero at the solved state, from
//! inverse iteration without shift on the KKT matrix bordered by a's phase
//! rows (`solver::inertia::nearest_eigenpair`): persistent zero modes (a
//! ring's rotation about its clamp, the bending plane of an isotropic rod)
//! are excluded from it, as they are from the count (they lie in the zero
//! band). f changes sign across the bracket; the Illinois variant of regula
//! falsi keeps the bracket and converges superlinearly where f is smooth (in
//! one step where it is linear, as on the straight column's path). It stops
//! when two successive points differ by at most `tolerance` relative, in
//! lambda and in sigma (over the segment; at a fold lambda is flat in sigma,
//! and the test function must still come to zero to tell a smooth crossing
//! from a jump), or the bracket has shrunk to that. Where f has the same sign at both ends (two
//! eigenvalues crossed, or a crossing undone), the bracket is bisected on
//! the inertia instead.
//!
//! **Classification.** On an arc-length path a point is a fold (limit
//! point) where dlambda/ds changes sign between the steps' tangents, else a
//! bifurcation. With phi the null vector (unit in D) and g =
//! d(rhs)/dlambda on the unknowns at the point, the load cosine
//! a = (g . phi)/(|g|_(D^-1) |phi|_D) measures whether the load does work on
//! the mode (recorded; near zero at a bifurcation, where the mode is
//! orthogonal to the load, as every symmetric buckling): on a natural path,
//! which cannot pass a fold, |a| > [`FOLD_COSINE`] is a fold. Where f jumps through zero without crossing it
//! (the Sadowsky kink |kappa1| = |Omega|, a C^1 energy), the bracket shrinks
//! onto the jump while |f| stays of the order of the jump: |f| at the final
//! point above [`SMOOTH_RESIDUE`] of its values at the steps makes it
//! `nonsmooth`. The multiplicity is the number of eigenvalues within
//! +-1e-3 min(|f_a|, |f_b|) at the point (two inertia counts), less the
//! persistent zero modes; 0 at a nonsmooth point (no eigenvalue is zero
//! there: the counts before and after say how many jumped).
//!
//! **Where a trial point starts.** On an arc-length path each trial point
//! starts from the blend of the solved states at the bracket's current ends,
//! so its start closes in on the path as the bracket shrinks (the extended
//! system is regular at a fold). On a natural path, where a count change is a
//! bifurcation or a kink, it starts from the blend of the two steps: solved
//! states next to a bifurcation carry round-off along the near-null vector,
//! amplified by the inverse of the eigenvalue, which the steps' blend (on the
//! symmetric path, far from it) does not (the Fig. 3 assemblies' points took
//! 2 to 3 times the factorizations from the bracket's ends). A trial point
//! that cannot be solved from one start is tried from the other, then at the
//! bracket's midpoint.
//!
//! **A jump of the state is not a point of the path.** Near a degenerate
//! bifurcation (the twisted ring at Michell's twist) Newton can land on
//! another solution: f then jumps, as at a kink, but the two end states stay
//! apart. A would-be nonsmooth point whose end states are further apart than
//! [`JUMP_FRACTION`] of the step (arc-length metric) once the bracket is below
//! 1e-3 of it is not located (None): the count changed between solutions the
//! path does not join.

use super::predictor::{blend, difference};
use super::zero_modes::ZeroModes;
use super::{critical_count as count, ContinuationOptions, StepRecord};
use crate::evaluation::{Derivatives, System};
use crate::solver::arclength::{self, Tangent};
use crate::solver::buckling::rhs_rate;
use crate::solver::inertia::nearest_eigenpair;
use crate::solver::{EquilibriumProblem, Mode, NewtonOptions};
use crate::structure::State;

/// The load cosine above which a critical point is a fold.
pub const FOLD_COSINE: f64 = 1e-3;

/// |f| at the located point, relative to max(|f_lo|, |f_hi|), above which the
/// crossing is a jump (nonsmooth).
pub const SMOOTH_RESIDUE: f64 = 1e-4;

/// The distance of the solved states at the two ends of a shrunken bracket,
/// relative to the bracketing step's, above which the state jumps there (module doc).
pub const JUMP_FRACTION: f64 = 0.1;

/// What is done where the count of negative eigenvalues changes (scene
/// `continuation.critical_points`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CriticalMode {
    /// Nothing.
    Off,
    /// Record the bracket (the two steps' lambdas and counts), no extra solves.
    Report,
    /// Locate the crossing and classify it.
    Locate,
}

/// The kind of a located critical point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CriticalKind {
    /// A limit point of the load: the null vector does work with the load.
    Fold,
    /// A bifurcation: the null vector is orthogonal to the load rate.
    Bifurcation,
    /// The eigenvalue jumps through zero (a kink of the energy density).
    Nonsmooth,
}

/// A critical point located on the segment between two steps.
#[derive(Clone, Debug)]
pub struct Located {
    /// lambda at the point.
    pub lambda: f64,
    /// Its kind.
    pub kind: CriticalKind,
    /// Eigenvalues within the slice at the point, persistent zero modes excluded.
    pub multiplicity: usize,
    /// The test function there: the eigenvalue nearest zero (units B/L, metric D).
    pub eigenvalue: f64,
    /// The load cosine a (module doc).
    pub load_cosine: f64,
    /// The null vector phi on the unknowns (unit in D).
    pub null_vector: Vec<f64>,
    /// The state at the point.
    pub state: State,
    /// Its record (force, reactions, ...).
    pub record: StepRecord,
    /// Numeric factorizations spent locating it (the record's excluded).
    pub factorizations: usize,
    /// Solves of the path (points of the test function) used.
    pub evaluations: usize,
    /// The path's direction across the point: the unit secant from the step
    /// before to the step after (arc-length metric).
    pub path_direction: Tangent,
    /// The scaled arc length of that secant (the bracketing step's length).
    pub step_length: f64,
    /// The zero modes of the step before (persistent: the null vector is not among them).
    pub persistent_modes: ZeroModes,
}

/// A change of the count between two accepted steps (results.json `critical_points[]`).
#[derive(Clone, Debug)]
pub struct CriticalPoint {
    /// The index (from 0) in `steps` of the step after the point.
    pub step: usize,
    /// lambda of the step before and of the step after.
    pub lambda_before: f64,
    /// lambda of the step after.
    pub lambda_after: f64,
    /// Negative eigenvalues at the step before.
    pub negative_before: usize,
    /// Negative eigenvalues at the step after.
    pub negative_after: usize,
    /// The located point (`locate` mode), None in `report` mode or if locating failed.
    pub located: Option<Located>,
}

/// The segment of the path between two accepted steps.
pub(super) enum Segment<'a> {
    /// Natural continuation: sigma = lambda - lambda_a.
    Natural,
    /// Arc length: sigma the arc length along `tangent` (a's), b at `ds`.
    Arc {
        /// The unit tangent at a.
        tangent: &'a Tangent,
        /// The unit tangent at b (oriented along the path).
        next: &'a Tangent,
        /// b's arc length from a.
        ds: f64,
    },
}

/// Where the segment ends in sigma.
fn sigma_end(seg: &Segment, a: &State, b: &State) -> f64 {
    match seg {
        Segment::Natural => b.lambda - a.lambda,
        Segment::Arc { ds, .. } => *ds,
    }
}

/// Two solved states and their sigmas, whose blend starts a trial point's
/// Newton or corrector iteration: the bracket's current ends, or the two
/// steps a at 0 and b at sigma_end.
struct BracketEnds<'s> {
    lo: (f64, &'s State),
    hi: (f64, &'s State),
}

/// The state at sigma on the segment, from the blend of `ends`: Newton at
/// lambda_a + sigma (natural) or the arc-length corrector on a's hyperplane at
/// sigma (arc length), with a's phase rows.
fn point_at(
    sys: &mut System,
    seg: &Segment,
    a: &State,
    ends: &BracketEnds,
    sigma: f64,
    newton: &NewtonOptions,
) -> Option<State> {
    let s = sys.s;
    let ((s_lo, lo), (s_hi, hi)) = (ends.lo, ends.hi);
    let t = (sigma - s_lo) / (s_hi - s_lo);
    let mut start = blend(s, lo, hi, t);
    match seg {
        Segment::Natural => {
            start.set_lambda(s, a.lambda + sigma);
            let (sol, rep) = sys.solve(start, newton, Mode::Equilibrium);
            rep.converged.then_some(sol)
        }
        Segment::Arc { tangent, .. } => {
            start.set_lambda(s, lo.lambda + t * (hi.lambda - lo.lambda));
            let w = arclength::weights(&*sys);
            let n0 = tangent.dot(&difference(s, a, &start), &w) - sigma;
            let (sol, rep) = arclength::correct(sys, start, n0, tangent, newton);
            rep.converged.then_some(sol)
        }
    }
}

/// The test function at a converged state: the eigenvalue nearest zero and its mode.
fn test_function(sys: &mut System, st: &State, phase: &[Vec<f64>]) -> Option<(f64, Vec<f64>)> {
    let ev = sys.evaluate(st, Derivatives::Hessian);
    nearest_eigenpair(sys, &ev, &st.multipliers, phase)
}

/// Locate and classify the crossing between the accepted steps `a` and `b`
/// (module doc); `negative_before` is a's count, `zero` holds a's zero modes. A
/// trial point that cannot be solved is replaced by the bracket's midpoint;
/// None if that cannot be solved either, or the test function cannot be evaluated.
pub(super) fn locate(
    sys: &mut System,
    seg: &Segment,
    a: &State,
    b: &State,
    negative_before: usize,
    zero: &ZeroModes,
    opts: &ContinuationOptions,
) -> Option<Located> {
    let f0 = sys.numeric_factorizations();
    let phase = zero.phase_rows().to_vec();
    let newton = NewtonOptions {
        phase: phase.clone(),
        ..opts.newton.clone()
    };
    let tol = opts.critical_tolerance;
    let (fa, _) = test_function(sys, a, &phase)?;
    let (fb, _) = test_function(sys, b, &phase)?;
    let sb = sigma_end(seg, a, b);
    let (mut lo, mut hi) = (0.0, sb);
    let (mut flo, mut fhi) = (fa, fb);
    // the solved states at lo and hi
    let (mut lo_state, mut hi_state) = (a.clone(), b.clone());
    let mut side = 0i32;
    let mut last: Option<(f64, f64)> = None;
    let mut found: Option<(State, f64, Vec<f64>)> = None;
    let mut evaluations = 0;
    // the crossing eigenvalue at the ends of the bracket where regula falsi starts
    let mut ends: Option<(f64, f64)> = None;
    for _ in 0..80 {
        // regula falsi while the ends' nearest eigenvalues have opposite
        // signs; bisection on the inertia while they do not (far from the
        // crossing another eigenvalue can be nearer zero)
        let secant = flo.signum() != fhi.signum();
        if secant && ends.is_none() {
            ends = Some((flo.abs().min(fhi.abs()), flo.abs().max(fhi.abs())));
        }
        let sigma = if secant {
            (lo * fhi - hi * flo) / (fhi - flo)
        } else {
            0.5 * (lo + hi)
        };
        // the trial point from the bracket's ends (arc length) or the two
        // steps (natural), else from the other; one that cannot be solved
        // from either (near a kink the bordered system can be singular there)
        // is replaced by the bracket's midpoint
        let ends = BracketEnds {
            lo: (lo, &lo_state),
            hi: (hi, &hi_state),
        };
        let steps = BracketEnds {
            lo: (0.0, a),
            hi: (sb, b),
        };
        let starts = match seg {
            Segment::Arc { .. } => [ends, steps],
            Segment::Natural => [steps, ends],
        };
        let mid = 0.5 * (lo + hi);
        let (sigma, st) = [sigma, mid]
            .into_iter()
            .flat_map(|x| starts.iter().map(move |e| (x, e)))
            .find_map(|(x, start)| point_at(sys, seg, a, start, x, &newton).map(|st| (x, st)))?;
        evaluations += 1;
        let (f, phi) = test_function(sys, &st, &phase)?;
        let at_a_side = if secant {
            f.signum() == flo.signum()
        } else {
            count(sys, &st) == negative_before
        };
        let lambda = st.lambda;
        let done = last.is_some_and(|(l, s)| {
            (lambda - l).abs() <= tol * lambda.abs().max(f64::MIN_POSITIVE)
                && (sigma - s).abs() <= tol * sb.abs()
        }) || (hi - lo).abs() <= tol * sb.abs();
        last = Some((lambda, sigma));
        if at_a_side {
            lo_state = st.clone();
        } else {
            hi_state = st.clone();
        }
        found = Some((st, f, phi));
        if done {
            break;
        }
        if at_a_side {
            lo = sigma;
            flo = f;
            if side == -1 && secant {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = sigma;
            fhi = f;
            if side == 1 && secant {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    let (st, f, phi) = found?;
    let factorizations = sys.numeric_factorizations() - f0;
    // classification: the load cosine, the residue of f, the slice count
    let rate = rhs_rate(&*sys, &st, 1.0);
    let metric = sys.metric().to_vec();
    let n = sys.n_unknowns();
    let g_phi: f64 = (0..n).map(|i| rate[i] * phi[i]).sum();
    let g_norm = (0..n)
        .map(|i| rate[i] * rate[i] / metric[i])
        .sum::<f64>()
        .sqrt();
    let phi_norm = (0..n)
        .map(|i| phi[i] * phi[i] * metric[i])
        .sum::<f64>()
        .sqrt();
    let load_cosine = if g_norm > 0.0 {
        g_phi / (g_norm * phi_norm)
    } else {
        0.0
    };
    let (small, large) = ends.unwrap_or((flo.abs().min(fhi.abs()), flo.abs().max(fhi.abs())));
    let (path_direction, step_length) = secant_direction(sys, a, b);
    let kind = if f.abs() > SMOOTH_RESIDUE * large {
        let (_, apart) = secant_direction(sys, &lo_state, &hi_state);
        if (hi - lo).abs() <= 1e-3 * sb.abs() && apart > JUMP_FRACTION * step_length {
            return None;
        }
        CriticalKind::Nonsmooth
    } else if match seg {
        Segment::Arc { tangent, next, .. } => tangent.lambda * next.lambda < 0.0,
        Segment::Natural => load_cosine.abs() > FOLD_COSINE,
    } {
        CriticalKind::Fold
    } else {
        CriticalKind::Bifurcation
    };
    let slice = (1e-3 * small).max(10.0 * f.abs());
    let ev = sys.evaluate(&st, Derivatives::Hessian);
    let below = sys.count_below(&ev, &st.multipliers, slice);
    let above = sys.count_below(&ev, &st.multipliers, -slice);
    let multiplicity = match (kind, below, above) {
        // no eigenvalue is zero at a jump: the count changes by the eigenvalues that jumped
        (CriticalKind::Nonsmooth, _, _) => 0,
        (_, Some(b), Some(a)) => b.saturating_sub(a).saturating_sub(phase.len()).max(1),
        _ => 1,
    };
    let record = super::record(sys, &st, opts, None);
    Some(Located {
        lambda: st.lambda,
        kind,
        multiplicity,
        eigenvalue: f,
        load_cosine,
        null_vector: phi,
        state: st,
        record,
        factorizations,
        evaluations,
        path_direction,
        step_length,
        persistent_modes: zero.clone(),
    })
}

/// The unit secant from `a` to `b` in the arc-length metric (unknowns by W,
/// lambda by w_lambda; the multipliers' rates carried along) and its length.
fn secant_direction(sys: &System, a: &State, b: &State) -> (Tangent, f64) {
    let mut t = difference(sys.s, a, b);
    let w = arclength::weights(sys);
    let length = t.dot(&t, &w).sqrt();
    t.scale(1.0 / length);
    (t, length)
}
