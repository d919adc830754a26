//! Checkpoints and restart (`--checkpoints K`, `continuation.start_from`):
//! a run restarted from a checkpoint of its primary path or of a branch
//! reproduces the uninterrupted run's later steps (to 1e-12; measured:
//! bitwise), a restart from a critical point continues the path through it,
//! and a missing checkpoint, one of another scene, or a malformed
//! `start_from` exits 2 with its path.

use rodnet::driver::{self, Outputs};
use rodnet::results::{Results, StepOut};
use std::path::Path;

/// Greenhill's twisted rod (16 edges) by arc length, its bifurcated branch
/// traced for 30 steps; `extra` is added to `continuation`.
fn twisted(b3: f64, extra: &str) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0, 0, 0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped", "rotate": [17.5, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": {b3}, "rest": "straight"}},
 "mesh": {{"edges": 16}},
 "continuation": {{"method": "arclength", "steps": 12, "max_step": 1.0, "max_steps": 30,
                   "measure": {{"rod": "A", "s": 0.5, "component": "y"}}{extra}}},
 "solver": {{"on_saddle": "stay"}}}}"#
    )
}

const BRANCHES: &str = r#", "branches": {"mode": "switch", "max": 1}"#;

fn run(text: &str, out: Option<&Path>, checkpoints: Option<usize>) -> Results {
    let scene = rodnet::parse(text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    let pb = driver::problem(&scene).unwrap_or_else(|e| panic!("{e}"));
    let outputs = Outputs {
        states: false,
        checkpoints,
    };
    driver::solve_problem(&scene, pb, out, outputs, |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap()
}

/// The largest difference of lambda, energy, arc length, measure and force
/// between two runs of steps.
fn difference(a: &[StepOut], b: &[StepOut]) -> f64 {
    assert!(
        !a.is_empty() && a.len() <= b.len(),
        "{} {}",
        a.len(),
        b.len()
    );
    a.iter()
        .zip(b)
        .map(|(s, t)| {
            [
                s.lambda - t.lambda,
                s.energy - t.energy,
                s.arclength.unwrap() - t.arclength.unwrap(),
                s.measure.unwrap() - t.measure.unwrap(),
                s.reactions[1].moment[0] - t.reactions[1].moment[0],
            ]
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()))
        })
        .fold(0.0, f64::max)
}

/// Restarts from the primary path, from a branch, and from a critical point.
#[test]
fn a_restart_reproduces_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let full = run(&twisted(0.77, BRANCHES), Some(dir.path()), Some(5));
    assert_eq!(full.status, "complete", "{:?}", full.failure);
    let states = dir.path().join("states");
    for name in [
        "step_0005.state.json",
        "branch_01_step_0010.state.json",
        "critical_00.state.json",
    ] {
        assert!(states.join(name).exists(), "{name}");
    }
    assert!(!states.join("step_0004.state.json").exists());
    let results = dir.path().join("results.json");
    let from = |step: usize, branch: usize| {
        format!(
            r#", "start_from": {{"results": {:?}, "step": {step}, "branch": {branch}}}"#,
            results.display().to_string()
        )
    };
    // the primary path from its 5th step
    let again = run(&twisted(0.77, &from(5, 0)), None, None);
    assert_eq!(again.status, "complete");
    assert_eq!(again.steps.len(), full.steps.len() - 5);
    let d = difference(&again.steps, &full.steps[5..]);
    assert!(d <= 1e-12, "primary: {d:e}");
    // the branch from its 10th step: the 20 later steps
    let branch = &full.branches[0];
    assert_eq!(branch.steps.len(), 30);
    let again = run(&twisted(0.77, &from(10, 1)), None, None);
    let d = difference(&branch.steps[10..], &again.steps);
    assert!(d <= 1e-12, "branch: {d:e}");
    println!("restart differences: {d:e}");
    // from the critical point by its file: the path goes on through it
    let critical = states.join("critical_00.state.json");
    let text = twisted(
        0.77,
        &format!(
            r#", "start_from": {{"state": {:?}}}"#,
            critical.display().to_string()
        ),
    );
    let through = run(&text, None, None);
    assert_eq!(through.status, "complete", "{:?}", through.failure);
    let lambda_c = full.critical_points[0].lambda.unwrap();
    assert!(through.steps[0].lambda > lambda_c);
    assert!(through.steps.iter().all(|s| s.negative_eigenvalues == 2));
    assert!(through.critical_points.is_empty());
}

/// A missing checkpoint, one of another scene (B3 changed), and malformed
/// `start_from` blocks exit 2 with the path; a relative path is relative to
/// the scene file.
#[test]
fn bad_start_from_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    run(&twisted(0.77, ""), Some(dir.path()), Some(4));
    let file = dir.path().join("states").join("step_0004.state.json");
    assert!(file.exists());
    let state = |p: &str| format!(r#", "start_from": {{"state": {p:?}}}"#);
    let problem_error = |text: &str| match rodnet::parse(text.as_bytes()) {
        Err(e) => e.at,
        Ok(scene) => match driver::problem(&scene) {
            Err(e) => e.at,
            Ok(_) => "accepted".into(),
        },
    };
    let f = file.display().to_string();
    // it is accepted as it stands
    assert_eq!(problem_error(&twisted(0.77, &state(&f))), "accepted");
    let cases = [
        (
            twisted(0.77, &state("/nowhere/step_0001.state.json")),
            "continuation.start_from.state",
        ),
        (twisted(0.5, &state(&f)), "continuation.start_from.state"),
        (
            twisted(
                0.77,
                r#", "start_from": {"results": "/nowhere/results.json", "step": 3}"#,
            ),
            "continuation.start_from.results",
        ),
        (
            twisted(0.77, r#", "start_from": {"results": "r.json", "step": 0}"#),
            "continuation.start_from.step",
        ),
        (
            twisted(0.77, r#", "start_from": {"results": "r.json"}"#),
            "continuation.start_from.step",
        ),
        (
            twisted(
                0.77,
                r#", "start_from": {"results": "r.json", "step": 2, "branch": -1}"#,
            ),
            "continuation.start_from.branch",
        ),
        (
            twisted(
                0.77,
                &format!(r#", "start_from": {{"state": {f:?}, "results": "r.json"}}"#),
            ),
            "continuation.start_from.results",
        ),
        (
            twisted(0.77, r#", "start_from": {}"#),
            "continuation.start_from",
        ),
        (
            twisted(0.77, &state(&f)).replace(
                r#""method": "arclength", "steps": 12, "max_step": 1.0, "max_steps": 30,"#,
                r#""steps": 12,"#,
            ),
            "continuation.start_from",
        ),
    ];
    for (text, at) in cases {
        assert_eq!(problem_error(&text), at, "{text}");
    }
    // a file that is not a checkpoint
    let junk = dir.path().join("junk.state.json");
    std::fs::write(&junk, "{\"format\": 1}").unwrap();
    assert_eq!(
        problem_error(&twisted(0.77, &state(&junk.display().to_string()))),
        "continuation.start_from.state"
    );
    // relative to the scene file
    let scene_file = dir.path().join("restart.json");
    std::fs::write(
        &scene_file,
        twisted(0.77, &state("states/step_0004.state.json")),
    )
    .unwrap();
    let scene = rodnet::load(&scene_file).unwrap();
    assert!(driver::problem(&scene).is_ok());
}

/// The command line: `--checkpoints 4` writes them, a scene beside the run
/// continues from one by a relative path (exit 0), and one naming a missing
/// checkpoint exits 2 naming `continuation.start_from.state`, writing nothing.
#[test]
fn checkpoints_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let rodnet = |scene: &str, out: &str, extra: &[&str]| {
        let path = dir.path().join(scene);
        std::process::Command::new(env!("CARGO_BIN_EXE_rodnet"))
            .args(["run", path.to_str().unwrap(), "--out"])
            .arg(dir.path().join(out))
            .arg("--quiet")
            .args(extra)
            .output()
            .unwrap()
    };
    std::fs::write(dir.path().join("first.json"), twisted(0.77, "")).unwrap();
    let first = rodnet("first.json", "first", &["--checkpoints", "4"]);
    assert_eq!(first.status.code(), Some(0));
    let state = "first/states/step_0008.state.json";
    assert!(dir.path().join(state).exists());
    let from = |p: &str| twisted(0.77, &format!(r#", "start_from": {{"state": {p:?}}}"#));
    std::fs::write(dir.path().join("again.json"), from(state)).unwrap();
    let again = rodnet("again.json", "again", &[]);
    assert_eq!(
        again.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let a: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("first/results.json")).unwrap())
            .unwrap();
    let b: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("again/results.json")).unwrap())
            .unwrap();
    let (sa, sb) = (
        a["steps"].as_array().unwrap(),
        b["steps"].as_array().unwrap(),
    );
    assert_eq!(sb.len(), sa.len() - 8);
    assert_eq!(sb[0]["lambda"], sa[8]["lambda"]);
    std::fs::write(
        dir.path().join("missing.json"),
        from("first/states/step_0003.state.json"),
    )
    .unwrap();
    let missing = rodnet("missing.json", "missing", &[]);
    assert_eq!(missing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("continuation.start_from.state"), "{err}");
    assert!(!dir.path().join("missing").exists());
}
