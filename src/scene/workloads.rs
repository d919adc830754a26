//! The scene texts of the standard workloads: the benchmarks (`rodnet bench`,
//! `benches/`) and the solver's unit tests solve these, so they live outside
//! the command line's modules.

/// The elastica scene used by the benchmark and tests.
pub fn elastica_scene(edges: usize, shortening: f64, steps: usize, method: &str) -> String {
    format!(
        r#"{{"name": "elastica", "rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1,0,0]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [{m}, 0, 0]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "mesh": {{"edges": {edges}}}, "continuation": {{"steps": {steps}}},
  "solver": {{"method": "{method}"}}}}"#,
        m = -shortening
    )
}

/// The paper's compression in a given end case (n = 1, h0 = 0.64 L, K3 = 0.769).
pub fn case_scene(case: u32, m: usize, steps: usize) -> String {
    format!(
        r#"{{"assembly": {{"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64}},
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}},
  "boundary": {{"case": {case}}}, "mesh": {{"edges_between_joints": {m}}},
  "continuation": {{"to_strain": -0.5, "steps": {steps}}}}}"#
    )
}

/// A helical rod of `edges` edges (one turn per 100 edges), clamped, its top moved down.
pub fn helix_rod_scene(edges: usize) -> String {
    let turns = edges as f64 / 100.0;
    format!(
        r#"{{"rods": [{{"name": "H", "shape": {{"helix": {{"radius": 0.1, "pitch": 0.3, "turns": {turns}}}}}}}],
  "supports": [{{"rod": "H", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "H", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, 0, -0.1]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial"}},
  "mesh": {{"edges": {edges}}}}}"#
    )
}

/// The clamped arc of the path-following tests: a stress-free circular arc
/// (radius 1, opening 1 rad, B2 = 100 B1), both ends clamped, under a dead load
/// at s = 0.3 L normal to the chord towards the centre, P = 40 at lambda = 1
/// (past the first limit load, about 32.67; `analytic::arc_fold` has the
/// shooting solution), `method` `natural` or `arclength`, in the strain measure
/// `measure` (`mesh.strain_measure`).
pub fn clamped_arc_scene(edges: usize, method: &str, measure: &str) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"arc": {{"center": [0, 0, 0], "radius": 1.0, "normal": [0, 0, 1],
        "start": [{}, {}, 0], "angle": 1.0}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "s": 0.3, "force": [0, -40.0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 100.0, "B3": 1.0, "rest": "initial"}},
 "mesh": {{"edges": {edges}, "strain_measure": "{measure}"}},
 "continuation": {{"steps": 20, "method": "{method}", "measure": {{"rod": "A", "s": 0.3, "component": "y"}}}},
 "solver": {{"on_saddle": "stay"}}}}"#,
        0.5f64.sin(),
        0.5f64.cos()
    )
}

/// `scene` (a scene text with a `"mesh": {` object) with `"strain_measure": measure`
/// added to its mesh; None when it has no mesh.
pub fn with_strain_measure(scene: &str, measure: &str) -> Option<String> {
    let out = scene.replacen(
        "\"mesh\": {",
        &format!("\"mesh\": {{\"strain_measure\": \"{measure}\", "),
        1,
    );
    (out != scene).then_some(out)
}
