//! The predictor of each continuation step: the quadratic through the last
//! three converged states, the secant through two, or on the first step (and
//! after a jump) the tangent of the path; on the first step the seeded start
//! of `onset` where the path leaves like sqrt(Delta lambda) (see the module
//! doc of [`super`]).

use super::Predictor;
use crate::evaluation::System;
use crate::geometry::rotation::log_map;
use crate::solver::arclength::Tangent;
use crate::structure::{State, Structure};

/// The predicted state for the step from `st` to `target`, given the last two
/// converged states on the branch (`prev`, `prev2`, None after a jump).
/// Prescribed values are set to `target` by the caller.
pub(super) fn predict(
    sys: &mut System,
    st: &State,
    prev: Option<&State>,
    prev2: Option<&State>,
    target: f64,
    predictor: Predictor,
    phase: &[Vec<f64>],
) -> State {
    let s = sys.s;
    let mut trial = st.clone();
    if predictor == Predictor::Secant {
        match prev {
            Some(p) => {
                let (x, h1) = (target - st.lambda, st.lambda - p.lambda);
                // quadratic through the last three converged states (Newton's
                // divided differences), or the secant through two
                let (dq, dm) = match prev2 {
                    Some(p2) => {
                        let h2 = p.lambda - p2.lambda;
                        let span = st.lambda - p2.lambda;
                        let c1 = x / h1 + x * (x + h1) / (span * h1);
                        let c2 = -x * (x + h1) / (span * h2);
                        let (a, am) = secant(s, p, st, c1);
                        let (b, bm) = secant(s, p2, p, c2);
                        (
                            a.iter().zip(&b).map(|(u, v)| u + v).collect::<Vec<_>>(),
                            am.iter().zip(&bm).map(|(u, v)| u + v).collect::<Vec<_>>(),
                        )
                    }
                    None => secant(s, p, st, x / h1),
                };
                trial = shifted(s, st, (&dq, &dm));
            }
            None => {
                // the tangent, unless the simple predictor starts closer to
                // equilibrium (near a singular state the tangent can be huge)
                let mut simple = st.apply(s, &first_predictor(s, st, target));
                simple.set_lambda(s, target);
                trial = match sys.tangent_predictor(st, target, phase) {
                    Some(t) => {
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
    }
    trial
}

/// Full-DOF secant increment from `prev` to `cur`, times `ratio`, on the unknowns
/// (prescribed coordinates and rotations are set by `State::set_lambda`); multipliers too.
pub(super) fn secant(s: &Structure, prev: &State, cur: &State, ratio: f64) -> (Vec<f64>, Vec<f64>) {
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

/// The state `base` moved by a full-DOF increment and a multiplier increment
/// (as [`secant`] returns them).
pub(super) fn shifted(s: &Structure, base: &State, (dq, dm): (&[f64], &[f64])) -> State {
    let mut out = base.apply(s, dq);
    for (m, d) in out.multipliers.iter_mut().zip(dm) {
        *m += d;
    }
    out
}

/// The state a fraction `t` of the way from `from` to `to` along their
/// secant (positions, angles, body rotations and multipliers), lambda as `from`'s.
pub(super) fn blend(s: &Structure, from: &State, to: &State, t: f64) -> State {
    let (dq, dm) = secant(s, from, to, t);
    shifted(s, from, (&dq, &dm))
}

/// `to` - `from` in the arc-length space of [`Tangent`]: the [`increment`]
/// on the unknowns, then the multipliers' change, and lambda's change.
pub(super) fn difference(s: &Structure, from: &State, to: &State) -> Tangent {
    let (dq, dm) = secant(s, from, to, 1.0);
    let mut z: Vec<f64> = s.dofs.free.iter().map(|&f| dq[f]).collect();
    z.extend(dm);
    Tangent {
        z,
        lambda: to.lambda - from.lambda,
    }
}

/// The increment from `from` to `to` on the unknowns (the full-DOF
/// [`secant`] restricted to the free DOFs; rotations as body rotation vectors).
pub(super) fn increment(s: &Structure, from: &State, to: &State) -> Vec<f64> {
    let (dq, _) = secant(s, from, to, 1.0);
    s.dofs.free.iter().map(|&f| dq[f]).collect()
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

/// Fallback predictor after a jump (when the tangent cannot be formed or starts
/// farther from equilibrium): prescribed end moves interpolated linearly in arc
/// length along each rod.
fn first_predictor(s: &Structure, st: &State, lambda: f64) -> Vec<f64> {
    let d = &s.dofs;
    let mut dq = vec![0.0; d.n_full()];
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
