//! Euler buckling under a dead load with `on_saddle: leave`: the straight state
//! becomes a saddle past the discrete Euler load, is left along its lowest mode,
//! and the buckled state's end shortening gives back the applied load through
//! the elastica's closed form.

mod common;
use common::*;
use rodnet::analytic::elastica::{force_for_shortening, modulus_for_shortening};
use std::f64::consts::PI;

const STEPS: usize = 15;

fn buckling(edges: usize) -> String {
    let p = 1.2 * 4.0 * PI * PI;
    straight_rod(
        [1.0, 0.0, 0.0],
        r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
           {"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped"}"#,
        &format!(
            r#""loads": [{{"rod": "A", "end": "end", "force": [{}, 0, 0]}}], "solver": {{"on_saddle": "leave"}},"#,
            -p
        ),
        edges,
        STEPS,
    )
}

/// Relative error of the load recovered from the end shortening.
fn load_error(edges: usize) -> f64 {
    let r = solve(&buckling(edges));
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let euler = 4.0 * PI * PI;
    let mut first_left = None;
    for (k, s) in r.steps.iter().enumerate() {
        let load = 1.2 * euler * s.lambda;
        if load < 0.97 * euler {
            assert!(
                s.left_saddle.is_none(),
                "left a saddle below the Euler load at step {k}"
            );
            assert_eq!(s.negative_eigenvalues, 0);
        }
        if s.left_saddle.is_some() && first_left.is_none() {
            first_left = Some(k);
        }
    }
    let k = first_left.expect("no saddle was left");
    let s = &r.steps[k];
    assert!(
        1.2 * euler * s.lambda > euler,
        "left at a load below 4 pi^2"
    );
    // B1 = B2: both bending planes buckle at once
    assert_eq!(s.left_saddle.as_ref().unwrap().negative_eigenvalues, 2);
    let last = r.steps.last().unwrap();
    assert_eq!((last.negative_eigenvalues, last.zero_eigenvalues), (0, 1));
    let pos = &r.final_state.rods[0].positions;
    let shortening = 1.0 - (pos.last().unwrap()[0] - pos[0][0]);
    let k_h = modulus_for_shortening(shortening);
    let p = force_for_shortening(shortening);
    let applied = 1.2 * euler;
    eprintln!("{edges} edges: shortening {shortening:.6}, k {k_h:.5}, load {p:.6} vs {applied:.6}");
    (p - applied).abs() / applied
}

#[test]
fn dead_load_buckling_leaves_the_saddle_and_matches_the_elastica() {
    let e: Vec<f64> = [32, 64, 128].iter().map(|&n| load_error(n)).collect();
    eprintln!("load errors {e:?}");
    assert!(e[1] < 5e-3, "error at 64 edges {}", e[1]);
    for w in e.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..=2.2).contains(&p), "order {p}");
    }
}

/// A hinged column (about_d2 ends, 64 edges) under a dead load ramped to
/// 3 pi^2 B1/L^2 in 60 steps, `on_saddle: leave`.
const HINGED_COLUMN: &str = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1, 0, 0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "about_d2"},
              {"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "about_d2"}],
 "loads": [{"rod": "A", "end": "end", "force": [-29.608813203268074, 0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "solver": {"on_saddle": "leave"},
 "mesh": {"edges": 64}, "continuation": {"steps": 60}}"#;

/// `leave` never accepts a saddle. (1) Two straight rods crossing at their
/// midpoints, pinned there, all four ends clamped, one end of each moved in by
/// 0.2 in 20 steps (B2 = 1.3 B1, 32 edges each): the first step lands on a
/// saddle with 13 negative eigenvalues and the descent from it ends on a
/// saddle too; the old rule accepted such steps (the run "completed" with 46
/// negative eigenvalues), now the step fails, is halved down to the minimum,
/// and the run stops, incomplete, with the reason. (A first step that finds
/// the stable dome is part of the issue "Any rod network, part 3".) (2) A
/// hinged column (about_d2 ends, 64 edges) under a dead load ramped to
/// 3 pi^2 B1/L^2 in 60 steps completes with every step stable, leaving the
/// straight state at the Euler load.
#[test]
fn leave_never_accepts_a_saddle() {
    let x = r#"{"rods": [{"name": "X", "shape": {"straight": {"from": [-0.5,0,0], "to": [0.5,0,0]}}},
          {"name": "Y", "shape": {"straight": {"from": [0,-0.5,0], "to": [0,0.5,0]}}}],
 "supports": [{"rod": "X", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "X", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.2, 0, 0]},
              {"rod": "Y", "end": "start", "translation": "fixed", "rotation": "clamped"},
              {"rod": "Y", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, -0.2, 0]}],
 "joints": [{"rods": ["X", "Y"], "s": [0.5, 0.5], "kind": "pin"}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.3, "B3": 0.77, "rest": "straight"},
 "solver": {"on_saddle": "leave"},
 "mesh": {"edges": 32}, "continuation": {"steps": 20}}"#;
    let r = solve(x);
    for s in &r.steps {
        assert_eq!(
            s.negative_eigenvalues, 0,
            "lambda {}: an accepted saddle",
            s.lambda
        );
    }
    if r.status != "complete" {
        let why = r.failure.as_deref().unwrap_or("");
        assert!(why.contains("`leave`: the state has"), "{why}");
    }
    let r = solve(HINGED_COLUMN);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    for s in &r.steps {
        assert_eq!(
            s.negative_eigenvalues, 0,
            "lambda {}: an accepted saddle",
            s.lambda
        );
    }
    // it left the straight state at the Euler load, and a saddle later
    let left: Vec<f64> = r
        .steps
        .iter()
        .filter(|s| s.left_saddle.is_some())
        .map(|s| s.lambda)
        .collect();
    assert!(left.len() >= 2, "{left:?}");
    // the escape says how it left: the lowest mode, one attempt, a push
    let first = r.steps.iter().find_map(|s| s.left_saddle.as_ref()).unwrap();
    assert_eq!((first.mode, first.attempts), (1, 1));
    assert!(first.push > 0.0 && first.sign.abs() == 1.0);
    assert!(
        (left[0] - 1.0 / 3.0).abs() <= 1.0 / 60.0 + 1e-12,
        "{left:?}"
    );
}

/// The hinged column of `leave_never_accepts_a_saddle` (about_d2 ends, 64
/// edges, dead load ramped to 3 pi^2 B1/L^2 in 60 steps, `leave`) against the
/// pinned elastica: from the end shortening Delta measured at each step, the
/// load P L^2/B1 = 4 K(k)^2 with Delta/L = 2 (1 - E(k)/K(k)) is recovered to
/// within 0.5% of the applied one at every buckled step until the ends meet
/// (Delta < L), every step stable. The first step after the escape (1.05
/// P_cr) starts from the escaped state grown along the mode by the normal
/// form's sqrt(mu_1/mu_0), its lengths restored with the amplitude held: it
/// takes at most 8 Newton iterations (measured 7; 48 from the tangent).
#[test]
fn a_hinged_column_follows_the_pinned_elastica() {
    let scene = rodnet::scene::parse(HINGED_COLUMN.as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let mut sys = rodnet::evaluation::System::new(&pb.structure);
    let opts = rodnet::driver::options(&scene);
    let pcr = std::f64::consts::PI.powi(2);
    let mut rows = vec![];
    let out = rodnet::continuation::run(&mut sys, pb.state.clone(), &opts, |st, rec, _| {
        let delta = 1.0 - st.x.last().unwrap()[0];
        rows.push((
            rec.lambda,
            delta,
            rec.negative_eigenvalues,
            rec.iterations,
            rec.left_saddle.is_some(),
        ));
        true
    });
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let mut worst: f64 = 0.0;
    let mut buckled = 0;
    for &(lambda, delta, neg, _, _) in &rows {
        assert_eq!(neg, 0, "lambda {lambda}: an accepted saddle");
        if delta > 1e-6 && delta < 1.0 {
            let p = 3.0 * pcr * lambda;
            let recovered = rodnet::analytic::elastica::force_for_shortening(delta) / 4.0;
            worst = worst.max((recovered - p).abs() / p);
            buckled += 1;
        }
    }
    let after = rows.iter().position(|r| r.4).map(|k| rows[k + 1]);
    eprintln!("hinged column: worst recovered load error {worst:.2e} over {buckled} buckled steps; the step after the escape {after:?}");
    assert!(buckled >= 10, "{buckled}");
    assert!(worst <= 5e-3, "{worst}");
    let (lambda, _, _, iterations, _) = after.expect("an escape");
    assert!((lambda - 0.35).abs() < 1e-9 && iterations <= 8, "{after:?}");
}
