//! Path following, part 2: branch switching at located bifurcations. The
//! clamped-sliding Euler column traced onto its elastica (the load recovered
//! from the end shortening), Greenhill's twisted rod (the critical twist at
//! order 2 and its subcritical branch traced from the point), and the bad
//! input of `branches`.

mod common;

use common::{order, rejected_at, solve};
use rodnet::analytic::elastica::force_for_shortening;
use rodnet::continuation::CriticalKind;
use std::f64::consts::PI;

/// The dead load at lambda = 1 over the column's critical load 4 pi^2 B1.
const OVERLOAD: f64 = 1.5;

/// A column of length 1 along e1, clamped at the start, the far end clamped
/// in rotation, fixed across the column and free along it, under a dead
/// compressive end load OVERLOAD 4 pi^2 B1; B2 = 1.5 B1 (a simple
/// bifurcation in the weak plane). The measure is the end's x displacement.
fn sliding_column(edges: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [{}, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.5, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}},
 "continuation": {{"steps": 12, "measure": {{"rod": "A", "s": 1.0, "component": "x"}},
                   "branches": {{"mode": "switch", "max": 2}}}},
 "solver": {{"on_saddle": "stay"}}}}"#,
        -OVERLOAD * 4.0 * PI * PI
    )
}

/// The Euler column under a dead load, traced through its bifurcation onto
/// the buckled branch, both signs: on it the load recovered from the end
/// shortening through the elastica (P L^2/B1 = 16 K(k)^2, Delta/L = 2 (1 -
/// E/K)) matches the applied load to 0.5% at 64 edges (measured 8.7e-4, and
/// 3.5e-3 at 32: order 2); the branch is stable, the two signs are mirror
/// images (same shortening and energy, opposite lateral deflection), and the
/// straight path past the critical load is unstable.
#[test]
fn the_sliding_column_is_traced_onto_its_elastica() {
    let mut worst = vec![];
    for edges in [32, 64] {
        let r = solve(&sliding_column(edges));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let c = &r.critical_points[0];
        assert_eq!(c.kind, Some(CriticalKind::Bifurcation));
        assert_eq!(c.branch, 0);
        let lambda_c = c.lambda.unwrap();
        // 4 pi^2 B1 to the O(h^2) error of the mesh (3.2e-3 at 32 edges, 8.0e-4 at 64)
        assert!((lambda_c * OVERLOAD - 1.0).abs() < 4e-3, "{lambda_c}");
        // the straight path past the critical load is unstable
        for s in r.steps.iter().filter(|s| s.lambda > lambda_c) {
            assert!(s.negative_eigenvalues >= 1, "lambda {}", s.lambda);
            assert!(
                s.measure.unwrap().abs() < 1e-9,
                "the primary path stays straight"
            );
        }
        assert_eq!(r.branches.len(), 2);
        let mut errors = 0.0f64;
        for (b, sign) in r.branches.iter().zip([1, -1]) {
            assert_eq!((b.parent, b.from_critical_point, b.sign), (0, c.id, sign));
            assert_eq!((b.multiplicity, b.representative), (1, false));
            assert_eq!(b.status, "complete", "{:?}", b.failure);
            assert!(b.steps.len() >= 5, "{} steps", b.steps.len());
            assert!((b.steps.last().unwrap().lambda - 1.0).abs() < 1e-12);
            for s in &b.steps {
                assert_eq!(s.negative_eigenvalues, 0, "the buckled branch is stable");
                let shortening = -s.measure.unwrap();
                let applied = s.lambda * OVERLOAD * 4.0 * PI * PI;
                let recovered = force_for_shortening(shortening);
                errors = errors.max((recovered / applied - 1.0).abs());
            }
            // the first step is one step from the point (no jump)
            let first = &b.steps[0];
            assert!(first.lambda > lambda_c && first.lambda - lambda_c < 1.0 / 12.0);
            assert!(-first.measure.unwrap() < 0.1);
        }
        // mirror images: the same path, opposite deflection at mid-span
        let (b1, b2) = (&r.branches[0], &r.branches[1]);
        for (s1, s2) in b1.steps.iter().zip(&b2.steps) {
            assert!((s1.lambda - s2.lambda).abs() < 1e-9 && (s1.energy - s2.energy).abs() < 1e-8);
        }
        let mid = |b: &rodnet::results::BranchOut| {
            let p = &b.final_state.rods[0].positions;
            p[p.len() / 2]
        };
        let (m1, m2) = (mid(b1), mid(b2));
        let lateral = (m1[1].powi(2) + m1[2].powi(2)).sqrt();
        assert!(lateral > 0.1, "buckled: {m1:?}");
        assert!((m1[1] + m2[1]).abs() < 1e-8 && (m1[2] + m2[2]).abs() < 1e-8);
        println!("sliding column, {edges} edges: largest load error on the branch {errors:.3e}");
        worst.push(errors);
    }
    assert!(worst[1] <= 5e-3, "64 edges: {:.3e}", worst[1]);
    let p = order(worst[0], worst[1]);
    assert!(p > 1.8, "order {p}");
}

/// Greenhill's critical twist of a clamped rod whose other end is clamped in
/// rotation and free to slide axially: M L/B1 = x, the root of tan(x/2) = x/2.
const GREENHILL: f64 = 8.986_818_915_818_1;

/// A straight rod (L = 1, B1 = B2 = 1, B3 = 0.77) twisted by its far end,
/// clamped in rotation, fixed across the rod and free along it, to 1.5 times
/// the critical twist angle GREENHILL B1/B3.
fn greenhill(edges: usize) -> String {
    let twist = 1.5 * GREENHILL / 0.77;
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped", "rotate": [{twist}, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}}},
 "continuation": {{"steps": 12, "max_steps": 12, "measure": {{"rod": "A", "s": 0.5, "component": "y"}},
                   "branches": {{"mode": "switch", "max": 1}}}},
 "solver": {{"on_saddle": "stay"}}}}"#
    )
}

/// Greenhill: the critical twist located (a double point: B1 = B2), at order
/// 2 against GREENHILL B1/B3 (errors 3.3e-4, 7.4e-5, 1.6e-5 at 16, 32, 64
/// edges); the bifurcated branch traced from it (one representative of the
/// kernel): subcritical and unstable, its first state one step from the
/// critical one, with its energy and end moment reported and falling as the
/// twist comes down.
#[test]
fn greenhill_critical_twist_at_order_two_and_its_branch() {
    let exact = 1.0 / 1.5;
    let mut errors = vec![];
    for edges in [16, 32, 64] {
        let r = solve(&greenhill(edges));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        let c = &r.critical_points[0];
        assert_eq!(c.kind, Some(CriticalKind::Bifurcation));
        assert_eq!(c.multiplicity, Some(2));
        let lambda_c = c.lambda.unwrap();
        errors.push((lambda_c - exact).abs() / exact);
        let b = &r.branches[0];
        assert_eq!((b.parent, b.from_critical_point, b.sign), (0, c.id, 1));
        assert!(b.representative && b.multiplicity == 2);
        assert_eq!(b.steps.len(), 12, "max_steps");
        assert_eq!(b.status, "incomplete");
        // one step from the critical state: lambda within one primary step,
        // the deflection small and growing
        let first = &b.steps[0];
        assert!(
            (first.lambda - lambda_c).abs() < 1.0 / 12.0,
            "{}",
            first.lambda
        );
        let deflection: Vec<f64> = b.steps.iter().map(|s| s.measure.unwrap().abs()).collect();
        assert!(
            deflection[0] > 1e-3 && deflection[0] < 0.2,
            "{deflection:?}"
        );
        assert!(deflection[3] > deflection[0]);
        // subcritical and unstable: the twist falls along it, with the energy and the end moment
        let moment = |s: &rodnet::results::StepOut| s.reactions[1].moment[0];
        let critical_moment = GREENHILL;
        for w in b.steps.windows(2).take(6) {
            assert!(w[1].lambda < w[0].lambda && w[1].energy < w[0].energy);
            assert!(moment(&w[1]).abs() < moment(&w[0]).abs());
        }
        assert!(b.steps.iter().take(6).all(|s| s.negative_eigenvalues == 1));
        // the axial end moment starts below the critical one (7.85 against 8.98
        // at 32 edges, one step of 0.1 away) and falls
        assert!(
            moment(first).abs() < critical_moment && moment(first).abs() > 0.8 * critical_moment
        );
        println!(
            "Greenhill {edges} edges: lambda_c {lambda_c:.10} error {:.3e}; branch from lambda {:.5} moment {:.5}",
            errors.last().unwrap(),
            first.lambda,
            moment(first)
        );
    }
    for w in errors.windows(2) {
        let p = order(w[0], w[1]);
        assert!(p > 1.8, "order {p} from {errors:?}");
    }
}

/// `branches`: depth < 0, max < 1, a report-only critical mode, an unknown key.
#[test]
fn bad_branches_are_refused_with_their_path() {
    let good = sliding_column(8);
    let with = |from: &str, to: &str| good.replace(from, to);
    rejected_at(
        &good,
        &[
            (
                with(r#""max": 2}"#, r#""max": 2, "depth": -1}"#),
                "continuation.branches.depth",
            ),
            (
                with(r#""max": 2"#, r#""max": 0"#),
                "continuation.branches.max",
            ),
            (
                with(
                    r#""steps": 12,"#,
                    r#""steps": 12, "critical_points": "report","#,
                ),
                "continuation.critical_points",
            ),
            (
                with(r#""max": 2"#, r#""max": 2, "levels": 3"#),
                "continuation.branches.levels",
            ),
            (
                with(r#""mode": "switch""#, r#""mode": "jump""#),
                "continuation.branches.mode",
            ),
        ],
    );
}
