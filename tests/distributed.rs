//! The uniform distributed dead load (`loads[].distributed`), the first energy
//! term added as a plug-in (`energy::term::EnergyTerm`, `loads::distributed`):
//! a cantilever against beam theory, and its bad input.

mod common;
use common::*;

/// A cantilever of length 1 along e1, clamped at s = 0, under q per unit length
/// along -e3 (B1 = B2 = 1: the bending plane does not matter).
fn cantilever(q: f64, edges: usize) -> String {
    straight_rod(
        [1.0, 0.0, 0.0],
        r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}"#,
        &format!(
            r#""loads": [{{"rod": "A", "distributed": [0, 0, {}]}}],"#,
            -q
        ),
        edges,
        2,
    )
}

fn tip_deflection(q: f64, edges: usize) -> f64 {
    let r = solve(&cantilever(q, edges));
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let s = r.steps.last().unwrap();
    assert_eq!(s.negative_eigenvalues, 0);
    // the load's work is not stored energy: potential = energy - work < 0
    assert!(s.energy > 0.0);
    -r.final_state.rods[0].positions.last().unwrap()[2]
}

/// Small deflection (q L^3/B1 = 1e-3): the tip moves by q L^4/(8 B1). The
/// discrete error: the load lumped as q l/2 at each edge end, O(h^2) (measured
/// below), plus the geometric nonlinearity, O((q L^3/B1)^2) = 1e-6 relative.
#[test]
fn cantilever_under_a_uniform_load_follows_beam_theory() {
    let q = 1e-3;
    let beam = q / 8.0;
    let errs: Vec<f64> = [16, 32, 64]
        .iter()
        .map(|&n| (tip_deflection(q, n) - beam).abs() / beam)
        .collect();
    eprintln!("tip deflection relative errors at 16, 32, 64 edges: {errs:?}");
    // measured 2.44e-4 (= 1/N^2: the lumped load), 3.9e-3 and 9.8e-4 at 16 and 32
    assert!(errs[2] <= 7.5e-4, "64 edges: {}", errs[2]);
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..=2.2).contains(&p), "order {p}: {errs:?}");
    }
}

#[test]
fn bad_distributed_loads_are_rejected_with_their_path() {
    let good = cantilever(1e-3, 8);
    for (text, needle) in [
        (
            good.replace(
                r#""distributed": [0, 0, -0.001]"#,
                r#""distributed": [0, 0, -0.001], "end": "end""#,
            ),
            "loads[0].distributed",
        ),
        (
            good.replace(
                r#""distributed": [0, 0, -0.001]"#,
                r#""distributed": [0, 0]"#,
            ),
            "loads[0].distributed",
        ),
        (
            good.replace(r#", "distributed": [0, 0, -0.001]"#, ""),
            "loads[0].end",
        ),
        (
            good.replace(r#""distributed": [0, 0, -0.001]"#, r#""end": "end""#),
            "loads[0].force",
        ),
        (
            good.replace(
                r#""distributed": [0, 0, -0.001]"#,
                r#""distributed": [0, 0, 1e999]"#,
            ),
            "line",
        ),
    ] {
        let (code, _, dir) = run_cli(&text, &[]);
        assert_eq!(code, Some(2), "{text}");
        assert!(!dir.path().join("out").exists());
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_rodnet"))
            .args(["validate", dir.path().join("scene.json").to_str().unwrap()])
            .output()
            .unwrap();
        let msg = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2));
        assert!(msg.contains(needle), "{needle:?} not in {msg}");
    }
}
