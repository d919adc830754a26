//! `rodnet reproduce`: solve the shipped scenes and write report/REPORT.md,
//! with the stability studies of [`stability`].
//! (`rodnet bench`: speed against error, in [`bench`].)

pub mod bench;
pub mod diagram;
pub mod edge_layers;
pub mod figures;
pub mod plot;
pub mod stability;

use crate::driver;
use crate::exit::{EXIT_INCOMPLETE, EXIT_INVALID, EXIT_OK, EXIT_OTHER};
use crate::results::Results;
use crate::scene::format::Steps;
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
    s.continuation.steps = Steps::Count(s.continuation.steps.count().min(10));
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

/// Solve one scene with a progress bar (terminal) or plain lines, and its
/// initial configuration for the 3D views.
fn run_scene(name: &str, scene: &Scene, dir: &Path) -> Result<figures::Run, String> {
    use std::io::IsTerminal;
    let pb = driver::problem(scene).map_err(|e| e.to_string())?;
    let no_reactions: Vec<Vec<[f64; 6]>> = pb
        .structure
        .joints
        .iter()
        .map(|j| vec![[0.0; 6]; j.rods.len()])
        .collect();
    let initial = crate::results::final_out(&pb.structure, &pb.state, &[], &no_reactions, &[]);
    let terminal = std::io::stderr().is_terminal();
    let bar = indicatif::ProgressBar::new(scene.continuation.steps.count() as u64);
    if terminal {
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg:40} [{bar:30}] {pos}/{len} steps {elapsed}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(name.to_string());
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
        eprintln!("reproduce: {name}");
    }
    let steps = scene.continuation.steps.count() as f64;
    let results = driver::solve(scene, Some(dir), false, |s| {
        bar.set_position((s.lambda * steps).round() as u64)
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    if !terminal {
        eprintln!(
            "reproduce: {name}: {} in {:.2} s",
            results.status, results.statistics.seconds
        );
    }
    Ok(figures::Run {
        scene: scene.clone(),
        results,
        initial,
    })
}

/// Whether a scene's figure needs a Richardson error estimate (no closed form:
/// the compression of Cases 1, 2, 4).
fn needs_richardson(name: &str, scene: &Scene) -> bool {
    name.starts_with("fig6-9")
        && !matches!(
            scene.boundary,
            Some(crate::scene::format::Boundary::Case { case: 3 })
        )
}

/// `rodnet reproduce`: solve every scene of [`scene_dir`] into `out/NAME/` (with a
/// solve on the doubled mesh where a figure needs a Richardson estimate), draw
/// the figures and write `out/REPORT.md` (summary of measured errors, figures,
/// per-scene table). `quick_mode` solves [`quick`] copies instead. Returns the
/// exit code: 0, 2 for a scene that does not load, 3 for an incomplete run or
/// figure, 1 for I/O and solver errors.
pub fn reproduce(out: &Path, quick_mode: bool) -> i32 {
    let t0 = std::time::Instant::now();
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
    let mut table = String::from("| scene | status | steps | final force | final energy | max residual | max constraint violation | negative eigenvalues (final) | seconds |\n|---|---|---|---|---|---|---|---|---|\n");
    let mut code = EXIT_OK;
    let mut runs = std::collections::BTreeMap::new();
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
        match run_scene(&name, &scene, &out.join(&name)) {
            Ok(mut run) => {
                if run.results.status != "complete" && code == EXIT_OK {
                    code = EXIT_INCOMPLETE;
                }
                if needs_richardson(&name, &scene) {
                    let fine = driver::refined(&scene)
                        .map_err(|e| e.to_string())
                        .and_then(|s| {
                            run_scene(
                                &format!("{name} (2m)"),
                                &s,
                                &out.join(format!("{name}-refined")),
                            )
                        });
                    match fine {
                        Ok(fine) => driver::add_richardson(&mut run.results, &fine.results),
                        Err(e) => eprintln!("{name}: Richardson: {e}"),
                    }
                }
                let _ = writeln!(table, "{}", summary_row(&name, &run.results));
                runs.insert(name, run);
            }
            Err(e) => {
                eprintln!("{name}: {e}");
                code = EXIT_OTHER;
            }
        }
    }
    let solve_seconds = t0.elapsed().as_secs_f64();
    let figs = figures::all(&runs, out);
    let mut md = String::from("# rodnet report: the paper's figures\n\n");
    let _ = writeln!(
        md,
        "Made by `rodnet reproduce{}` from the scenes in scenes/ (n = 1, h0 = 0.64 L, K3 = 0.769, B2 = B1, m = 8 unless a scene says otherwise). Errors: the maximum over the steps of |F^ - F^exact| / max |F^exact| where a closed form exists (the paper's, with Eq. 42/48/49 corrected: docs/numerics.md), else the Richardson estimate max |F_2m extrapolated - F_m| / max |F_m| from a solve on the doubled mesh.\n",
        if quick_mode { " --quick (coarse meshes, few steps)" } else { "" }
    );
    md.push_str("## Summary\n\n| figure | scenes | measured error |\n|---|---|---|\n");
    for f in figs.iter().flatten() {
        let _ = writeln!(
            md,
            "| Fig. {} | {} | {} |",
            f.number,
            f.scenes.join(", "),
            f.error.replace('|', "\\|")
        );
    }
    for f in figs.iter().filter_map(|f| f.as_ref().err()) {
        let _ = writeln!(md, "| {f} | | not drawn |");
        eprintln!("{f}");
        if code == EXIT_OK {
            code = EXIT_INCOMPLETE;
        }
    }
    md.push('\n');
    for f in figs.iter().flatten() {
        let _ = writeln!(
            md,
            "## Fig. {}\n\n![Fig. {}]({})\n\n{} Scene files: {}. Error: {}.\n",
            f.number,
            f.number,
            f.file,
            f.caption,
            f.scenes
                .iter()
                .map(|s| format!("scenes/{s}.json"))
                .collect::<Vec<_>>()
                .join(", "),
            f.error
        );
    }
    // the stability studies (issue "Path following, part 2")
    let settings = if quick_mode {
        stability::Settings::quick()
    } else {
        stability::Settings::full()
    };
    let studies = [
        stability::Study::Fig3,
        stability::Study::Cases,
        stability::Study::Sadowsky,
    ];
    match stability::run(out, &studies, &settings) {
        Ok(text) => {
            md.push_str(
                "# Stability

",
            );
            md.push_str(&text);
            md.push('\n');
        }
        Err(e) => {
            eprintln!("stability: {e}");
            let _ = writeln!(md, "# Stability\n\nNot run: {e}\n");
            if code == EXIT_OK {
                code = EXIT_INCOMPLETE;
            }
        }
    }
    // the edge-layer study (issue "The paper's open question"): a sweep, resumed in
    // out/edge-layers-study when it is there
    let study = scene_dir().join("studies").join(if quick_mode {
        edge_layers::QUICK_STUDY
    } else {
        edge_layers::STUDY
    });
    let study_dir = out.join("edge-layers-study");
    let t_study = std::time::Instant::now();
    let swept = crate::sweep::command::sweep(
        &study,
        &study_dir,
        &crate::sweep::command::Selection::default(),
        &crate::sweep::command::Run {
            quiet: true,
            ..Default::default()
        },
    );
    match edge_layers::section(&study_dir, out) {
        Ok(text) => {
            md.push_str(
                "# Edge layers

",
            );
            let _ = writeln!(
                md,
                "The sweep `{}` (`rodnet sweep {} --out {}`; {:.0} s here, reusing the points already in that directory).\n",
                study.display(),
                study.display(),
                study_dir.display(),
                t_study.elapsed().as_secs_f64()
            );
            md.push_str(&text);
        }
        Err(e) => {
            eprintln!("edge layers: {e}");
            let _ = writeln!(
                md,
                "# Edge layers

Not run: {e}
"
            );
        }
    }
    if swept != EXIT_OK && code == EXIT_OK {
        code = EXIT_INCOMPLETE;
    }
    let total = t0.elapsed().as_secs_f64();
    let _ = writeln!(
        md,
        "## Runs\n\n{table}\nTotal: {total:.1} s ({solve_seconds:.1} s solving, {:.1} s drawing) on this machine.",
        total - solve_seconds
    );
    let report = out.join("REPORT.md");
    if let Err(e) = std::fs::write(&report, &md) {
        eprintln!("{}: {e}", report.display());
        return EXIT_OTHER;
    }
    eprintln!("wrote {} in {total:.1} s", report.display());
    code
}

pub use bench::bench;
