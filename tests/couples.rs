//! Dead couples: at a free end (pure bending, past |psi| = pi towards the
//! ring) and inside a rod (on a body at its node), against closed forms; and
//! their bad input.

mod common;
use common::*;
use std::f64::consts::TAU;

/// A cantilever of length 1 along e1 (B1 = B2 = 1, B3 = 0.77), clamped at
/// s = 0, with the given loads and mesh and a tight Newton tolerance.
fn cantilever(loads: &str, mesh: &str, steps: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{loads}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "solver": {{"tolerance": 1e-13}},
  "mesh": {mesh}, "continuation": {{"steps": {steps}}}}}"#
    )
}

/// Pure bending: an end couple M about the rod's d1 (= e2 for this rod) bends
/// it into an arc of curvature kappa1 = M/B1 exactly, in the discrete model
/// too (every cell carries the same moment, and the couple's potential -M psi
/// is exact for a rotation about a fixed axis). Up to M L/B1 = 0.9 (2 pi): the
/// end frame turns by 5.65 rad, past pi, where the principal rotation vector
/// would flip; the continued one does not. At 8, 32 and 128 edges, every
/// sample's kappa1 L is M L/B1 to 10 times the step's residual (the solve stops
/// at its round-off floor or at 1e-13, whichever is higher); kappa2 and Omega
/// vanish to the same bound. (The planar arc is an equilibrium at every M, but
/// not always a stable one under this conservative couple: at B3/B1 = 0.77 one
/// negative eigenvalue appears near M L/B1 = 4.75 (128 edges), at B3/B1 = 0.3
/// near 2.26, at B3/B1 = 2 not up to 5.65; measured, see the README.)
#[test]
fn an_end_couple_bends_a_rod_into_an_arc_past_half_a_turn() {
    let m = 0.9 * TAU;
    for n in [8, 32, 128] {
        let r = solve(&cantilever(
            &format!(r#"{{"rod": "A", "end": "end", "moment": [0, {m}, 0]}}"#),
            &format!(r#"{{"edges": {n}}}"#),
            24,
        ));
        assert_eq!(r.status, "complete", "{n} edges: {:?}", r.failure);
        let last = r.steps.last().unwrap();
        let bound = 10.0 * last.residual.max(last.residual_floor.unwrap_or(0.0));
        let rod = &r.final_state.rods[0];
        let worst = rod.kappa1.iter().map(|k| (k - m).abs()).fold(0.0, f64::max);
        let off = rod
            .kappa2
            .iter()
            .chain(&rod.omega)
            .map(|k| k.abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{n} edges: max |kappa1 L - M L/B1| = {worst:e}, max |kappa2|, |Omega| = {off:e}, residual {:e}, floor {:?}",
            last.residual, last.residual_floor
        );
        assert!(
            worst <= bound && off <= bound,
            "{worst:e} {off:e} > {bound:e}"
        );
        assert_eq!(
            rod.kappa1.len(),
            n,
            "one sample per interior node and the clamp's half cell"
        );
        // the work of the couple: potential = E - M psi with psi the end edge's
        // rotation, kappa (L - h/2): E = M^2 (L - h/2)/(2 B1), so potential = -E
        let e = m * m * (1.0 - 0.5 / n as f64) / 2.0;
        let (energy, potential) = (last.energy, last.potential);
        assert!((energy - e).abs() <= 1e-9 * e, "energy {energy} vs {e}");
        assert!(
            (potential + e).abs() <= 1e-9 * e,
            "potential {potential} vs {}",
            -e
        );
    }
}

/// A cantilever (L = 1, B = 1) with a point force P along -e3 at s = 3/8 and a
/// couple C about e2 at s = 5/8 (P L^2/B = C L/B = 1e-3): beam theory
/// superposes P a^2 (3L - a)/(6B) + C c (L - c/2)/B (tip deflection) and
/// P a^2/(2B) + C c/B (tip rotation). Meshed by `edge_length` h = 1/16, 1/32,
/// 1/64 (nodes at both loads, nested meshes), the tip deflection converges at
/// order 2. The tip rotation is the sum of the cells' rotations, exact for the
/// piecewise linear moment: it matches beam theory at every mesh up to the
/// geometric nonlinearity of these loads (measured 5.3e-9 relative; bound
/// 2e-8). A couple smeared over a cell or moved by a node would leave an O(h)
/// error in both.
#[test]
fn an_interior_couple_and_force_follow_beam_theory_at_order_two() {
    let (p, a, c, cc): (f64, f64, f64, f64) = (1e-3, 0.375, 1e-3, 0.625);
    let loads = format!(
        r#"{{"rod": "A", "s": {a}, "force": [0, 0, -{p}]}},
           {{"rod": "A", "s": {cc}, "moment": [0, {c}, 0]}}"#
    );
    let defl = p * a * a * (3.0 - a) / 6.0 + c * cc * (1.0 - cc / 2.0);
    let rot = p * a * a / 2.0 + c * cc;
    let mut errs = vec![];
    for h in [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0] {
        let (d, t) = tip(&cantilever(
            &loads,
            &format!(r#"{{"edge_length": {h}}}"#),
            1,
        ));
        errs.push(((d - defl).abs() / defl, (t - rot).abs() / rot));
    }
    eprintln!("relative errors (deflection, rotation) at h = 1/16, 1/32, 1/64: {errs:?}");
    for w in errs.windows(2) {
        let o = order(w[0].0, w[1].0);
        assert!((1.9..=2.1).contains(&o), "order {o}: {errs:?}");
    }
    assert!(errs[2].0 <= 1e-4, "{errs:?}");
    assert!(errs.iter().all(|e| e.1 <= 2e-8), "{errs:?}");
}
