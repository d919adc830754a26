//! `rodnet bench`: speed against error on problems with closed forms.
//! The clamped-clamped elastica at Delta/L = 0.1, meshes 16..256 (16..64 with
//! --quick): force error against 16 K(k)^2, Newton iterations and wall time,
//! written as a Markdown table. Times are ratios within one run.

use crate::analytic::elastica::force_for_shortening;
use crate::cli::{EXIT_OK, EXIT_OTHER};
use crate::driver;
use std::fmt::Write as _;
use std::path::Path;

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

pub fn bench(out: &Path, quick: bool) -> i32 {
    let sizes: &[usize] = if quick {
        &[16, 32, 64]
    } else {
        &[16, 32, 64, 128, 256]
    };
    let delta = 0.1;
    let exact = force_for_shortening(delta);
    let mut md = String::from("# rodnet benchmarks\n\nClamped-clamped elastica, Delta/L = 0.1, 10 continuation steps, Newton.\n\n| edges | force error (relative) | Newton iterations | seconds | seconds per edge |\n|---|---|---|---|---|\n");
    for &n in sizes {
        let scene = match crate::scene::parse(elastica_scene(n, delta, 10, "newton").as_bytes()) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("bench scene: {e}");
                return EXIT_OTHER;
            }
        };
        let t = std::time::Instant::now();
        let r = match driver::solve(&scene, None, false, |_| {}) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("bench: {e}");
                return EXIT_OTHER;
            }
        };
        let secs = t.elapsed().as_secs_f64();
        let f = r.steps.last().and_then(|s| s.force).unwrap_or(f64::NAN);
        let its: usize = r.steps.iter().map(|s| s.iterations).sum();
        let _ = writeln!(
            md,
            "| {n} | {:.3e} | {its} | {secs:.4} | {:.3e} |",
            (f - exact).abs() / exact,
            secs / n as f64
        );
    }
    if let Err(e) = std::fs::write(out, &md) {
        eprintln!("{}: {e}", out.display());
        return EXIT_OTHER;
    }
    println!("{md}");
    EXIT_OK
}
