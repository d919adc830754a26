//! The two discrete strain measures (`mesh.strain_measure`, `energy::measure`):
//! the rotation vector (default) and Bergou's curvature binormal with the
//! parallel-transport twist. Both converge at second order to the closed forms,
//! in plane (the cantilever's tip) and in space (a helix against the corrected
//! Eq. 49, Greenhill's critical twist), with different constants; on the
//! zero-stiffness design (naturally straight, K3 = 1) the rotation vector is
//! exact and Bergou's measure has an O(h^2) force (errata.md).

mod common;
use common::*;
use rodnet::analytic::helix::{straight_force, stress_free_force};

const MEASURES: [&str; 2] = ["rotation", "bergou"];

/// `text` with `"strain_measure": measure` added to its mesh.
fn with_measure(text: &str, measure: &str) -> String {
    rodnet::scene::workloads::with_strain_measure(text, measure).expect("the scene has no mesh")
}

/// Numbers in scientific notation, for the printouts.
fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Prints `what`'s errors on meshes that halve h (named `meshes`) and their
/// observed orders, and asserts every order in [1.8, 2.2].
fn assert_order_two(what: &str, meshes: &str, errs: &[f64]) {
    let o: Vec<f64> = errs.windows(2).map(|w| order(w[0], w[1])).collect();
    eprintln!("{what}: errors at {meshes} {}, orders {o:.3?}", sci(errs));
    assert!(
        o.iter().all(|p| (1.8..=2.2).contains(p)),
        "{what}: {errs:?}"
    );
}

/// The large-deflection cantilever under a tip load
/// (scenes/cantilever-tip-load.json) against the shooting solution of
/// theta'' = -(P/B) cos theta (`analytic::cantilever`): the tip error falls at
/// order 2 in both measures, below 1e-4 L at 64 edges (rotation: 5.7e-4, 1.4e-4, 3.5e-5 at
/// 16, 32, 64 edges; Bergou: 4.1e-4, 9.9e-5, 2.4e-5).
#[test]
fn cantilever_tip_at_order_two_in_both_measures() {
    let (xe, ye) = rodnet::analytic::cantilever::tip(1.0);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/cantilever-tip-load.json"
    ))
    .unwrap();
    for measure in MEASURES {
        let errs: Vec<f64> = [16, 32, 64]
            .iter()
            .map(|n| {
                let t = text.replace("\"edges\": 64", &format!("\"edges\": {n}"));
                let r = solve(&with_measure(&t, measure));
                assert_eq!(r.status, "complete");
                let p = r.final_state.rods[0].positions.last().unwrap();
                (p[0] - xe).hypot(p[1] - ye)
            })
            .collect();
        assert_order_two(
            &format!("{measure}: cantilever tip"),
            "16, 32, 64 edges",
            &errs,
        );
        assert!(errs[2] <= 1e-4, "{measure}: {errs:?}");
    }
}

/// One helix of the paper's assembly (n = 1, L = 1, Case 3), its model, h0 and
/// strain, with m edges between joints.
fn helix(model: &str, h0: f64, strain: f64, m: usize, measure: &str) -> String {
    format!(
        r#"{{"assembly": {{"pairs": 4, "turns": 1, "length": 1.0, "height": {h0}, "only": ["R0"]}},
  "model": {model}, "boundary": {{"case": 3}},
  "mesh": {{"edges_between_joints": {m}, "strain_measure": "{measure}"}},
  "continuation": {{"to_strain": {strain}, "steps": 10}}}}"#
    )
}

/// The largest |F^ - exact(h)| over the steps, over `norm` (or the largest
/// |exact|).
fn force_error(r: &rodnet::results::Results, exact: impl Fn(f64) -> f64, norm: Option<f64>) -> f64 {
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    r.max_force_error(exact, norm)
}

/// A stress-free helix (K3 = 0.769, h0 = 0.64) compressed to eps = -0.5 in
/// Case 3, against the corrected Eq. 49: order 2 in both measures (measured
/// errors below); and the naturally straight K3 = 1 helix: the rotation vector's
/// force is zero to round-off (its bending and twist add up to the rotation
/// angle, constant on a discrete helix), Bergou's is an O(h^2) error.
#[test]
fn helices_at_order_two_and_the_zero_stiffness_design() {
    let stress_free =
        r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}"#;
    for measure in MEASURES {
        let errs: Vec<f64> = [4, 8, 16]
            .iter()
            .map(|&m| {
                let r = solve(&helix(stress_free, 0.64, -0.5, m, measure));
                force_error(&r, |h| stress_free_force(1.0, 0.769, 0.64, h), None)
            })
            .collect();
        assert_order_two(&format!("{measure}: Eq. 49"), "m = 4, 8, 16", &errs);
        assert!(errs[1] <= 5e-3, "{measure}: {errs:?}");
    }
    let straight = r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 1.0, "rest": "straight"}"#;
    // normalised by 4 pi^2 n^2 (the force scale of Eq. 57)
    let scale = Some(4.0 * std::f64::consts::PI.powi(2));
    let plateau = |m: usize, measure: &str| {
        let r = solve(&helix(straight, 0.64, -0.5, m, measure));
        force_error(&r, |h| straight_force(1.0, 1.0, h), scale)
    };
    let rotation: Vec<f64> = [4, 8].iter().map(|&m| plateau(m, "rotation")).collect();
    let bergou: Vec<f64> = [4, 8, 16].iter().map(|&m| plateau(m, "bergou")).collect();
    eprintln!("K3 = 1: rotation force errors {}", sci(&rotation));
    assert_order_two("K3 = 1, Bergou", "m = 4, 8, 16", &bergou);
    assert!(rotation.iter().all(|&e| e < 1e-9), "{rotation:?}");
    assert!(bergou[1] > 1e-5, "{bergou:?}");
}

/// Greenhill's critical twist of a clamped rod (the far end clamped in
/// rotation, free to slide along the rod): M L/B1 = x with tan(x/2) = x/2,
/// located by the inertia count and bisection, at order 2 in both measures.
#[test]
fn greenhill_critical_twist_at_order_two_in_both_measures() {
    const GREENHILL: f64 = 8.986_818_915_818_1;
    let twist = 1.5 * GREENHILL / 0.77;
    for measure in MEASURES {
        let errs: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|&edges| {
                let r = solve(&format!(
                    r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped", "rotate": [{twist}, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}, "strain_measure": "{measure}"}},
 "continuation": {{"steps": 12, "critical_points": "locate"}},
 "solver": {{"on_saddle": "stay"}}}}"#
                ));
                let c = r
                    .critical_points
                    .first()
                    .unwrap_or_else(|| panic!("{measure} {edges}: no critical point"));
                (c.lambda.unwrap() * 1.5 - 1.0).abs()
            })
            .collect();
        assert_order_two(&format!("{measure}: Greenhill"), "32, 64, 128 edges", &errs);
    }
}

/// A welded L-frame (two unit rods along e1 and e2, clamped at the origin)
/// under an out-of-plane dead load at its tip, P L^2/B1 = 2: bending and
/// torsion together, no closed form. Both measures converge at order 2 to the
/// same tip: Richardson's extrapolations from 64 and 128 edges per rod agree
/// within 5e-7 relative (measured 1.1e-7; from 32 and 64 edges they differ by
/// 1.1e-6, and their O(h^4) remainder falls 16x per halving).
#[test]
fn both_measures_converge_to_the_same_l_frame() {
    let tip = |edges: usize, measure: &str| {
        let r = solve(&format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}},
          {{"name": "B", "shape": {{"straight": {{"from": [1, 0, 0], "to": [1, 1, 0]}}}}}}],
 "joints": [{{"rods": ["A", "B"], "s": [1.0, 0.0], "kind": "weld"}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "B", "end": "end", "force": [0, 0, -2.0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": {edges}, "strain_measure": "{measure}"}}, "continuation": {{"steps": 8}}}}"#
        ));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        r.final_state.rods[1].positions.last().unwrap()[2]
    };
    let mut extrapolated = vec![];
    for measure in MEASURES {
        let z: Vec<f64> = [32, 64, 128].iter().map(|&n| tip(n, measure)).collect();
        let d = [z[0] - z[1], z[1] - z[2]];
        let o = order(d[0].abs(), d[1].abs());
        let ext = z[2] - d[1] / 3.0;
        eprintln!("{measure}: L-frame tip z {z:?}, order {o:.3}, extrapolated {ext:.9}");
        assert!((1.8..=2.2).contains(&o), "{measure}: {z:?}");
        extrapolated.push(ext);
    }
    let rel = (extrapolated[0] - extrapolated[1]).abs() / extrapolated[0].abs();
    assert!(rel < 5e-7, "{extrapolated:?}: {rel:e}");
}
