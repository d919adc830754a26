#![allow(dead_code)]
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
