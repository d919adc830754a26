#![allow(dead_code)]
pub mod sweeps;
use rodnet::results::Results;

/// Parse a scene given as JSON text and solve it (no output files).
pub fn solve(json: &str) -> Results {
    let scene = rodnet::scene::parse(json.as_bytes()).unwrap_or_else(|e| panic!("scene: {e}"));
    rodnet::driver::solve(&scene, None, false, |_| {}).unwrap_or_else(|e| panic!("solve: {e}"))
}

/// Observed order of convergence from errors at meshes N and 2N.
pub fn order(e_coarse: f64, e_fine: f64) -> f64 {
    (e_coarse / e_fine).log2()
}

pub fn straight_rod(
    axis: [f64; 3],
    supports: &str,
    extra: &str,
    edges: usize,
    steps: usize,
) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [{}, {}, {}]}}}}}}],
  "supports": [{supports}], {extra}
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "mesh": {{"edges": {edges}}}, "continuation": {{"steps": {steps}}}"#,
        axis[0], axis[1], axis[2]
    ) + "}"
}

/// `rodnet run` on a scene text in a fresh directory (results in DIR/out), with
/// extra flags: the exit code, the parsed results.json if written, and the directory.
pub fn run_cli(
    scene: &str,
    flags: &[&str],
) -> (Option<i32>, Option<serde_json::Value>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, scene).unwrap();
    let out = dir.path().join("out");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(flags)
        .status()
        .unwrap();
    let results = std::fs::read(out.join("results.json"))
        .ok()
        .map(|b| serde_json::from_slice(&b).unwrap());
    (status.code(), results, dir)
}

/// (tip deflection along -e3, tip rotation about e2, positive downwards) of a
/// solved rod along e1, from its last edge; the run must be complete.
pub fn tip(text: &str) -> (f64, f64) {
    let r = solve(text);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let p = &r.final_state.rods[0].positions;
    let (a, b) = (p[p.len() - 2], p[p.len() - 1]);
    (-b[2], (a[2] - b[2]).atan2(b[0] - a[0]))
}

/// Each case, a variation of the scene `good`, is refused by the parser with
/// its error at the JSON path given (and differs from `good`).
pub fn rejected_at(good: &str, cases: &[(String, &str)]) {
    for (text, path) in cases {
        assert_ne!(text, good, "the case for {path} changed nothing");
        let e = rodnet::parse(text.as_bytes()).expect_err(path);
        assert_eq!(e.at, *path, "{e}");
    }
}
