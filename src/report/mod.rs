//! `rodnet reproduce`: solve the shipped scenes and write report/REPORT.md.
//! (`rodnet bench`: speed against error, in [`bench`].)

pub mod bench;

use crate::cli::{EXIT_INCOMPLETE, EXIT_INVALID, EXIT_OK, EXIT_OTHER};
use crate::driver;
use crate::results::Results;
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The scenes shipped with rodnet (scenes/ next to Cargo.toml, or ./scenes).
pub fn scene_dir() -> PathBuf {
    let here = PathBuf::from("scenes");
    if here.is_dir() {
        return here;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// Coarser copy of a scene for `--quick`.
pub fn quick(mut s: Scene) -> Scene {
    if let Some(e) = s.mesh.edges.as_mut() {
        *e = (*e).min(16);
    }
    if let Some(m) = s.mesh.edges_between_joints.as_mut() {
        *m = (*m).min(4);
    }
    s.continuation.steps = s.continuation.steps.min(10);
    s
}

fn summary_row(name: &str, r: &Results) -> String {
    let last = r.steps.last();
    let f = last
        .and_then(|s| s.force)
        .map(|f| format!("{f:.6}"))
        .unwrap_or_else(|| "-".into());
    let res = r.steps.iter().map(|s| s.residual).fold(0.0, f64::max);
    let viol = r
        .steps
        .iter()
        .map(|s| s.constraint_violation)
        .fold(0.0, f64::max);
    let neg = last.map(|s| s.negative_eigenvalues).unwrap_or(0);
    format!(
        "| {name} | {} | {} | {f} | {:.3e} | {res:.1e} | {viol:.1e} | {neg} | {:.2} |",
        r.status,
        r.steps.len(),
        last.map(|s| s.energy).unwrap_or(0.0),
        r.statistics.seconds
    )
}

pub fn reproduce(out: &Path, quick_mode: bool) -> i32 {
    let dir = scene_dir();
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect(),
        Err(e) => {
            eprintln!("{}: {e}", dir.display());
            return EXIT_OTHER;
        }
    };
    files.sort();
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("{}: {e}", out.display());
        return EXIT_OTHER;
    }
    let mut md = String::from(
        "# rodnet report\n\nEvery scene shipped in scenes/, solved by `rodnet reproduce`",
    );
    md.push_str(if quick_mode {
        " --quick (coarse meshes, few steps).\n\n"
    } else {
        ".\n\n"
    });
    md.push_str("| scene | status | steps | final force | final energy | max residual | max constraint violation | negative eigenvalues (final) | seconds |\n|---|---|---|---|---|---|---|---|---|\n");
    let mut code = EXIT_OK;
    for f in &files {
        let name = f
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene")
            .to_string();
        let scene = match crate::scene::load(f) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                code = EXIT_INVALID;
                continue;
            }
        };
        let scene = if quick_mode { quick(scene) } else { scene };
        eprintln!("reproduce: {name}");
        match driver::solve(&scene, Some(&out.join(&name)), false, |_| {}) {
            Ok(r) => {
                if r.status != "complete" && code == EXIT_OK {
                    code = EXIT_INCOMPLETE;
                }
                let _ = writeln!(md, "{}", summary_row(&name, &r));
            }
            Err(e) => {
                eprintln!("{name}: {e}");
                code = EXIT_OTHER;
            }
        }
    }
    let report = out.join("REPORT.md");
    if let Err(e) = std::fs::write(&report, &md) {
        eprintln!("{}: {e}", report.display());
        return EXIT_OTHER;
    }
    println!("{md}");
    eprintln!("wrote {}", report.display());
    code
}

pub use bench::bench;
