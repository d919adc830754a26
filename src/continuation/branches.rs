//! Branch switching (`continuation.branches: {"mode": "switch"}`): at each
//! located bifurcation point of a path, the bifurcated branch is started
//! along the null vector, both signs, and traced by arc length.
//!
//! **The switch (a perturbation rule, no bifurcation equation).** With phi
//! the null vector at the point x_c (unit in D, its sign fixed so that its
//! largest component is positive) and t the path's unit secant across the
//! point, the branch direction is b = (phi, 0) - <(phi, 0), t> t, the part of
//! phi orthogonal to the path, normalized in the arc-length metric. The
//! branch's first step predicts x_c + sign ds b and corrects on the
//! hyperplane <b, x - x_c> = sign ds, which the path crosses only at a
//! distance ds/|<b, t>| (never, to first order): the corrector can only land
//! on the other branch. This finds the bifurcated branch of a pitchfork
//! (tangent phi) and of a transcritical point (tangent in the plane of t and
//! phi) alike. ds is the bracketing step's length, capped by `max_step`, so
//! the branch's first state is one step from the point (no jump).
//!
//! The first step holds the zero modes of the step before the point (not the
//! null vector). Its tangent is oriented by b, and from it the branch is an
//! ordinary arc-length path: it ends at lambda = 1, at `max_steps`, or when
//! lambda leaves its range, and its own critical points are located
//! (the first step's count is the branch's start, so the point it came from
//! is not found again).
//!
//! **Double points** (multiplicity 2, the isotropic modes of B1 = B2 rods):
//! the kernel is a plane; the branch along the inverse iteration's null
//! vector is traced as a representative (by symmetry the others are its
//! rotations) and marked `representative`. Folds and nonsmooth points are
//! never switched at.
//!
//! **Closed loops and reconnections.** A branch that comes back to its
//! point ends there (`closed`); if it arrives from the other side of the
//! null vector, the loop is also the branch of the other sign, which is then
//! not traced again. A branch that comes within one step of another located
//! bifurcation of its parent ends there too (`closed`, reconnected): it is
//! that point's branch of the sign of the side it arrives from, traced the
//! other way, which is then not traced again (`covers`). A branch that comes
//! within one step of a located nonsmooth point of its parent ends there as
//! well (`closed`, reconnected at the kink: no branch starts there, so it
//! covers none).
//!
//! **Order and limits.** Branches are traced breadth first: the primary
//! path's bifurcations in order of lambda, + before -, then their own
//! bifurcations, down to `depth` levels (the primary path is level 0), at
//! most `max` branches in all.

use super::arclength::{trace, ArclengthOptions, PathStart};
use super::critical::{CriticalKind, CriticalPoint, Located};
use super::{ContinuationOptions, Outcome, StepRecord};
use crate::evaluation::System;
use crate::solver::arclength::{weights, Tangent};
use crate::structure::State;

/// The options of branch switching (scene `continuation.branches`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BranchOptions {
    /// Levels of branches traced (1: the primary path's bifurcated branches).
    pub depth: usize,
    /// Branches traced in all.
    pub max: usize,
}

/// A traced bifurcated branch.
pub struct Branch {
    /// Its id (1, 2, ...; the primary path is 0).
    pub id: usize,
    /// The branch it bifurcates from.
    pub parent: usize,
    /// The critical point it starts at: its index in the parent's
    /// `critical_points`.
    pub from_critical_point: usize,
    /// +1 along the null vector, -1 against it.
    pub sign: i32,
    /// The point's multiplicity (above 1: a representative branch of the kernel).
    pub multiplicity: usize,
    /// Its level (1 for a branch of the primary path).
    pub depth: usize,
    /// A closed loop back to the point from the other side of the null
    /// vector: it is the branch of both signs (the other is not traced).
    pub both_signs: bool,
    /// The branches (point index in the parent's critical points, sign) this
    /// one also is, traced the other way: the other sign of its own point
    /// (a loop), or the point it reconnects to, left on the side it arrived
    /// from. They are not traced again.
    pub covers: Vec<(usize, i32)>,
    /// Its steps, critical points and end.
    pub outcome: Outcome,
}

/// The branch's first predictor direction at a located point (module doc).
pub fn switch_direction(sys: &System, at: &Located) -> Tangent {
    let n = sys.n_unknowns();
    let w = weights(sys);
    let phi = &at.null_vector;
    let largest = (0..n).fold(0, |k, i| if phi[i].abs() > phi[k].abs() { i } else { k });
    let sign = if phi[largest] < 0.0 { -1.0 } else { 1.0 };
    let mut b = Tangent {
        z: phi[..n].iter().map(|v| sign * v).collect(),
        lambda: 0.0,
    };
    b.z.resize(at.path_direction.z.len(), 0.0);
    let t = &at.path_direction;
    let c = b.dot(t, &w);
    for (bz, tz) in b.z.iter_mut().zip(&t.z) {
        *bz -= c * tz;
    }
    b.lambda -= c * t.lambda;
    let norm = b.dot(&b, &w).sqrt();
    b.scale(1.0 / norm);
    b
}

/// The side of the point `at` (its switch direction's sign) from which the
/// state `end`, within a step of it, arrives.
fn arrival_side(sys: &System, at: &Located, end: &State) -> i32 {
    let b = switch_direction(sys, at);
    let d = super::predictor::difference(sys.s, &at.state, end);
    if d.dot(&b, &weights(sys)) < 0.0 {
        -1
    } else {
        1
    }
}

/// The start of the branch at `at` with `sign` (module doc); `others` are
/// the parent's other located critical points, where the branch ends.
fn branch_start(
    sys: &System,
    at: &Located,
    sign: i32,
    arc: &ArclengthOptions,
    others: Vec<(usize, State)>,
) -> PathStart {
    let mut tangent = switch_direction(sys, at);
    tangent.scale(sign as f64);
    PathStart {
        state: at.state.clone(),
        tangent,
        ds: at.step_length.min(arc.max_step),
        zero: at.persistent_modes.clone(),
        count: None,
        arclength: 0.0,
        closes: true,
        ends_at: others,
    }
}

/// The located critical points of `outcome` a branch can start or end at:
/// bifurcations (started at) and nonsmooth points (where a branch can meet
/// its parent again, as the zeta = 0 Sadowsky assembly's frayed branch meets
/// the cylinder at the kink; never started at).
fn meeting_points(outcome: &Outcome) -> Vec<(usize, Located)> {
    outcome
        .critical_points
        .iter()
        .enumerate()
        .filter_map(|(i, c): (usize, &CriticalPoint)| {
            let l = c.located.as_ref()?;
            matches!(l.kind, CriticalKind::Bifurcation | CriticalKind::Nonsmooth)
                .then(|| (i, l.clone()))
        })
        .collect()
}

/// A traced path's meeting points waiting for their branches: the path's id,
/// the children's level, and (index in the path's critical points, the point).
type Pending = (usize, usize, Vec<(usize, Located)>);

/// Trace the bifurcated branches of `primary` (module doc); `on_step` sees
/// each accepted step of each branch with the branch's id and may stop the
/// branch; `on_branch` sees each finished branch.
pub fn trace_branches(
    sys: &mut System,
    primary: &Outcome,
    opts: &ContinuationOptions,
    arc: &ArclengthOptions,
    branching: BranchOptions,
    mut on_step: impl FnMut(usize, &State, &StepRecord) -> bool,
    mut on_branch: impl FnMut(&Branch),
) -> Vec<Branch> {
    let mut branches: Vec<Branch> = Vec::new();
    // (parent, point, sign) of the branches already traced, one way or the other
    let mut covered: std::collections::HashSet<(usize, usize, i32)> = Default::default();
    // (parent id, depth of the children, the parent's meeting points), breadth first
    let mut queue: std::collections::VecDeque<Pending> = std::collections::VecDeque::new();
    queue.push_back((0, 1, meeting_points(primary)));
    while let Some((parent, depth, points)) = queue.pop_front() {
        if depth > branching.depth {
            continue;
        }
        let bifurcations = points
            .iter()
            .filter(|(_, l)| l.kind == CriticalKind::Bifurcation);
        for (index, at) in bifurcations {
            let (index, at) = (*index, at);
            let others: Vec<(usize, State)> = points
                .iter()
                .filter(|(i, _)| *i != index)
                .map(|(i, l)| (*i, l.state.clone()))
                .collect();
            for sign in [1, -1] {
                if branches.len() >= branching.max {
                    return branches;
                }
                if covered.contains(&(parent, index, sign)) {
                    continue;
                }
                let id = branches.len() + 1;
                let start = branch_start(sys, at, sign, arc, others.clone());
                let outcome = trace(sys, start, opts, arc, |st, rec, _| on_step(id, st, rec));
                let both_signs = matches!(
                    outcome.failure,
                    Some(super::Failure::Closed { side, target: None, .. }) if side < 0.0
                );
                let mut covers = Vec::new();
                if both_signs {
                    covers.push((index, -sign));
                }
                if let Some(super::Failure::Closed {
                    target: Some(k), ..
                }) = outcome.failure
                {
                    // reversed, it leaves point k (a bifurcation) on the side it arrived from
                    if let Some((_, end)) = points
                        .iter()
                        .find(|(i, l)| *i == k && l.kind == CriticalKind::Bifurcation)
                    {
                        covers.push((k, arrival_side(sys, end, &outcome.state)));
                    }
                }
                for &(k, s) in &covers {
                    covered.insert((parent, k, s));
                }
                let branch = Branch {
                    both_signs,
                    covers,
                    id,
                    parent,
                    from_critical_point: index,
                    sign,
                    multiplicity: at.multiplicity,
                    depth,
                    outcome,
                };
                on_branch(&branch);
                queue.push_back((id, depth + 1, meeting_points(&branch.outcome)));
                branches.push(branch);
            }
        }
    }
    branches
}
