//! The halving-exhausted failure path: a load step that no equilibrium can take.
//!
//! Two straight, stress-free rods of length 1/sqrt 2 form a triangle with the
//! base from (0,0,0) to (1,0,0): pinned to each other at the apex, and at the
//! base ends fixed in translation and free to turn only about d2 = e3. The base
//! end of B moves by 0.6 lambda along e1, so the rods stay straight (zero energy,
//! zero force) with the apex at (d/2, sqrt(1/2 - d^2/4), 0), d = 1 + 0.6 lambda,
//! until the triangle is flat at lambda* = (sqrt 2 - 1)/0.6 = 0.690356; beyond it
//! the base is longer than the two rods and there is no equilibrium. Every step
//! below lambda* converges and every step above it fails, so the continuation
//! (10 steps, a failed step halved down to 1/1024 of the grid step, doubled back
//! after a success) keeps the grid steps below lambda* and then the binary
//! bracketing of lambda* from below, and stops when the step of 1/1024 of the
//! grid step past the last converged one fails.

mod common;
use common::run_cli;

const SCENE: &str = r#"{"rods": [
   {"name": "A", "shape": {"straight": {"from": [0, 0, 0], "to": [0.5, 0.5, 0]}}},
   {"name": "B", "shape": {"straight": {"from": [0.5, 0.5, 0], "to": [1, 0, 0]}}}],
 "joints": [{"rods": ["A", "B"], "s": [0.7071067811865476, 0], "kind": "pin"}],
 "supports": [
   {"rod": "A", "end": "start", "translation": "fixed", "rotation": "about_d2"},
   {"rod": "B", "end": "end", "translation": "fixed", "rotation": "about_d2", "move": [0.6, 0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"},
 "mesh": {"edges": 4}, "continuation": {"steps": 10}}"#;

/// The lambdas the continuation must keep (module doc), computed from lambda*
/// alone, and the target of the step that fails at the minimum step.
fn expected_lambdas(lambda_star: f64) -> (Vec<f64>, f64) {
    let grid = 0.1;
    let mut kept: Vec<f64> = (1..=10)
        .map(|k| k as f64 * grid)
        .filter(|&l| l < lambda_star)
        .collect();
    let mut at = *kept.last().unwrap();
    for j in 1..=10 {
        let next = at + grid / f64::powi(2.0, j);
        if next < lambda_star {
            at = next;
            kept.push(at);
        }
    }
    (kept, at + grid / 1024.0)
}

#[test]
fn a_step_past_the_last_equilibrium_stops_incomplete_and_keeps_the_converged_steps() {
    let (code, v, _dir) = run_cli(SCENE, &[]);
    assert_eq!(code, Some(3), "exit code of an incomplete run");
    let v = v.expect("results.json is written");
    assert_eq!(v["status"], "incomplete");

    let lambda_star = (2f64.sqrt() - 1.0) / 0.6;
    let (kept, failed_target) = expected_lambdas(lambda_star);
    assert_eq!(kept.len(), 13); // 0.1 .. 0.6 and 7 halved steps up to 0.6903320
    let steps = v["steps"].as_array().unwrap();
    let lambdas: Vec<f64> = steps
        .iter()
        .map(|s| s["lambda"].as_f64().unwrap())
        .collect();
    assert_eq!(lambdas.len(), kept.len(), "kept steps {lambdas:?}");
    for (got, want) in lambdas.iter().zip(&kept) {
        assert!((got - want).abs() <= 1e-12, "lambda {got} against {want}");
    }

    // what the failure says: the step, the minimum step it failed at, and why
    let failure = v["failure"].as_str().unwrap();
    let prefix =
        format!("step to lambda = {failed_target:.6} failed at the minimum step 9.766e-5 (");
    assert_eq!(format!("{failed_target:.6}"), "0.690430");
    assert!(
        failure.starts_with(&prefix),
        "failure {failure:?} does not start with {prefix:?}"
    );
    let (count, reason) = failure[prefix.len()..]
        .split_once(" consecutive failures): ")
        .unwrap_or_else(|| panic!("failure {failure:?}"));
    assert!(count.parse::<u32>().unwrap() >= 1, "{failure:?}");
    assert!(
        reason.starts_with("Newton is not converging"),
        "reason {reason:?}"
    );

    // every kept step is a converged equilibrium on the closed-form path:
    // zero energy, zero force, exact lengths (measured at most 1.2e-22 B/L,
    // 7.9e-10 B/L^2, and 4.4e-11 near the flat triangle; bounds 3x above), stable
    for s in steps {
        assert!(s["residual"].as_f64().unwrap() <= 1e-10, "{s}");
        assert!(s["constraint_violation"].as_f64().unwrap() <= 1.5e-10);
        assert!(
            s["energy"].as_f64().unwrap().abs() <= 4e-22,
            "{}",
            s["energy"]
        );
        assert!(
            s["force"].as_f64().unwrap().abs() <= 2.5e-9,
            "{}",
            s["force"]
        );
        assert_eq!(s["negative_eigenvalues"], 0);
    }

    // the final state is the last kept step's: both rods straight from the
    // base ends to the apex of the triangle with base d (measured 1.4e-10: the
    // edge lengths' round-off, 9e-13, divided by the apex height 3.2e-3)
    let last = *kept.last().unwrap();
    let d = 1.0 + 0.6 * last;
    let apex = [d / 2.0, (0.5 - d * d / 4.0).sqrt(), 0.0];
    let rods = v["final"]["rods"].as_array().unwrap();
    let pos = |r: usize| -> Vec<[f64; 3]> {
        rods[r]["positions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [0, 1, 2].map(|k| p[k].as_f64().unwrap()))
            .collect()
    };
    let (a, b) = (pos(0), pos(1));
    let mut err = 0.0f64;
    for (k, p) in a.iter().enumerate() {
        let t = k as f64 / 4.0;
        for i in 0..3 {
            err = err.max((p[i] - t * apex[i]).abs());
        }
    }
    for (k, p) in b.iter().enumerate() {
        let t = k as f64 / 4.0;
        let end = [d, 0.0, 0.0];
        for i in 0..3 {
            err = err.max((p[i] - (apex[i] + t * (end[i] - apex[i]))).abs());
        }
    }
    eprintln!(
        "kept {} steps up to lambda {last} (lambda* {lambda_star}); apex error {err:e}; {failure}",
        lambdas.len()
    );
    assert!(err <= 4.5e-10, "positions off the closed form by {err:e}");
}
