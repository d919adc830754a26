//! `rodnet bench`: speed against error, written to BENCHMARKS.md (with a plot
//! beside it). Every number is measured in the run that writes it; times are
//! medians of repeated runs on this machine, to be read as ratios.
//!
//! - Case 3 compression of the assembly (eps = -0.5, 25 steps), m = 2..64:
//!   unknowns, time, Newton iterations, error against the corrected Eq. 49.
//! - The clamped-clamped elastica at Delta/L = 0.1, 16..256 edges, against 16 K(k)^2.
//! - One Newton iteration split into assembly, numeric factorization and solve,
//!   per unknown, for a helical rod of 1e3..1e5 edges, on 1 and 2 threads.
//! - Newton against L-BFGS on the same elastica (64 edges) to the same tolerance.
//! - The Fig. 9 workload (Cases 1-4, eps 0 -> -0.5 in 50 steps, m = 8) on one thread.
//! - Richardson extrapolation on Case 3: the estimate against the true error.
//! - The large-deflection cantilever: edges for a 1e-4 L tip error, and the wall
//!   time of the whole `rodnet run` process.
//! - The two strain measures (`mesh.strain_measure`): error and time of the
//!   clamped arc's first limit load (arc length) and of Case 3 against Eq. 49.
//! - The cost of a point: `rodnet run` against the in-process solve (Fig. 9 Case 1,
//!   the 40-edge cantilever), and the sweep executor's speed-up on 2 cores.

use super::plot::{Chart, Figure, Panel, Series, Style, BLUE_C, ORANGE};
use crate::analytic::elastica::force_for_shortening;
use crate::analytic::helix;
use crate::driver;
use crate::evaluation::Derivatives;
use crate::evaluation::System;
use crate::exit::{EXIT_OK, EXIT_OTHER};
use crate::results::Results;
use crate::scene::workloads::{
    case_scene, clamped_arc_scene, elastica_scene, helix_rod_scene, with_strain_measure,
};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

fn run(text: &str) -> Result<(Results, f64), String> {
    let scene = crate::scene::parse(text.as_bytes()).map_err(|e| e.to_string())?;
    let t = Instant::now();
    let r = driver::solve(&scene, None, false, |_| {}).map_err(|e| e.to_string())?;
    Ok((r, t.elapsed().as_secs_f64()))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time of `reps` runs of `f`.
fn timed(reps: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn on_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> Result<T, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map(|p| p.install(f))
        .map_err(|e| e.to_string())
}

/// (assembly, factorization, solve) seconds of one Newton iteration, medians.
fn newton_split(text: &str, reps: usize) -> Result<(usize, [f64; 3]), String> {
    let scene = crate::scene::parse(text.as_bytes()).map_err(|e| e.to_string())?;
    let pb = driver::problem(&scene).map_err(|e| e.to_string())?;
    let mut st = pb.state.clone();
    st.set_lambda(&pb.structure, 0.1);
    let mut sys = System::new(&pb.structure);
    let mut vals = crate::evaluation::Buffer::unpooled(vec![]);
    let mut rhs = vec![];
    let assembly = timed(reps, || {
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        vals = sys.kkt_values(&ev, &st.multipliers, 0.0);
        rhs = sys.rhs(&ev, &st.multipliers);
    });
    let factor = timed(reps, || {
        let _ = sys.fact.factor(&vals);
    });
    let solve = timed(reps, || {
        let _ = sys.fact.solve(&vals, &rhs);
    });
    Ok((sys.n_unknowns(), [assembly, factor, solve]))
}

/// The large-deflection cantilever (P L^2/B1 = 1): the fewest edges whose tip is
/// within 1e-4 L of the shooting solution, and the wall time of the whole
/// `rodnet run` process on that scene (median of `reps` runs of this executable).
fn cantilever_section(reps: usize) -> Result<String, String> {
    let (xe, ye) = crate::analytic::cantilever::tip(1.0);
    let base = std::fs::read_to_string(super::scene_dir().join("cantilever-tip-load.json"))
        .map_err(|e| format!("cantilever scene: {e}"))?;
    let mut md = String::from("## Large-deflection cantilever (clamped, dead tip load P L^2/B1 = 1, 4 load steps)\n\n| edges | tip error / L | seconds (solve) |\n|---|---|---|\n");
    let mut chosen = None;
    for n in [16usize, 24, 32, 40, 48, 64] {
        let text = base.replace("\"edges\": 64", &format!("\"edges\": {n}"));
        let (r, secs) = run(&text)?;
        let p = r.final_state.rods[0]
            .positions
            .last()
            .copied()
            .unwrap_or([f64::NAN; 3]);
        let err = (p[0] - xe).hypot(p[1] - ye);
        let _ = writeln!(md, "| {n} | {err:.2e} | {secs:.4} |");
        if err <= 1e-4 && chosen.is_none() {
            chosen = Some((n, text));
        }
    }
    let Some((n, text)) = chosen else {
        md.push_str("\nNo mesh up to 64 edges reaches 1e-4.\n\n");
        return Ok(md);
    };
    let dir = std::env::temp_dir().join(format!("rodnet-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let scene = dir.join("cantilever.json");
    std::fs::write(&scene, &text).map_err(|e| e.to_string())?;
    let out = dir.join("out");
    let args = [
        "run".as_ref(),
        scene.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--quiet".as_ref(),
    ];
    let times = (0..reps)
        .map(|_| process_time(&args))
        .collect::<Result<Vec<_>, _>>()?;
    let _ = std::fs::remove_dir_all(&dir);
    let _ = writeln!(
        md,
        "\n{n} edges reach a tip error below 1e-4 L; the whole `rodnet run` process (start, parse, solve, write results.json) takes {:.3} s (median of {reps}).\n",
        median(times)
    );
    Ok(md)
}

/// The two strain measures on the same scenes: the clamped arc's first limit
/// load by arc length against the shooting solution (`analytic::arc_fold`),
/// 32..256 edges, and the Case 3 assembly against Eq. 49, m = 4..32; relative
/// errors and median seconds of `reps` runs each.
fn strain_measures_section(reps: usize, quick: bool) -> Result<String, String> {
    let mut md = String::from("## Strain measures (`mesh.strain_measure`): rotation vector (default) and Bergou\n\n| problem | mesh | rotation error | rotation s | bergou error | bergou s |\n|---|---|---|---|---|---|\n");
    let p_max = crate::analytic::arc_fold::ArcFold::new(1.0, 1.0, 1.0, 0.3)
        .limit_loads()
        .first()
        .copied()
        .ok_or("the shooting solution has no limit load")?;
    let edges: &[usize] = if quick {
        &[32, 64]
    } else {
        &[32, 64, 128, 256]
    };
    let arc: Vec<MeasureCase> = edges
        .iter()
        .map(|&n| {
            let scenes = MEASURES.map(|m| clamped_arc_scene(n, "arclength", m));
            (format!("{n} edges"), scenes)
        })
        .collect();
    let arc_orders = measure_rows(
        &mut md,
        "clamped arc, first limit load (arc length)",
        &arc,
        reps,
        &|r| {
            r.critical_points
                .first()
                .and_then(|c| c.lambda)
                .map_or(f64::NAN, |l| (40.0 * l - p_max).abs() / p_max)
        },
    )?;
    let ms: &[usize] = if quick { &[4, 8] } else { &[4, 8, 16, 32] };
    let mut case3 = vec![];
    for &m in ms {
        let base = case_scene(3, m, 25);
        let scenes = MEASURES.map(|k| with_strain_measure(&base, k));
        let [Some(a), Some(b)] = scenes else {
            return Err("the Case 3 scene has no mesh".into());
        };
        case3.push((format!("m = {m}"), [a, b]));
    }
    let case3_orders = measure_rows(
        &mut md,
        "Case 3 assembly against Eq. 49, eps 0 -> -0.5",
        &case3,
        reps,
        &|r| r.max_force_error(|h| helix::stress_free_force(1.0, 0.769, 0.64, h), None),
    )?;
    let _ = writeln!(
        md,
        "\nObserved orders on the last two meshes (rotation, bergou): the arc {:.2}, {:.2}; Case 3 {:.2}, {:.2}.\n",
        arc_orders[0], arc_orders[1], case3_orders[0], case3_orders[1]
    );
    Ok(md)
}

/// The strain measures of [`strain_measures_section`], in the order of its columns.
const MEASURES: [&str; 2] = ["rotation", "bergou"];

/// One mesh of a strain-measure comparison: its label and its scene in each of
/// [`MEASURES`].
type MeasureCase = (String, [String; 2]);

/// Runs every case in both measures (median seconds of `reps` runs), writes a
/// table row per case with `error` of each, and returns the observed order of
/// each measure on the last two meshes.
fn measure_rows(
    md: &mut String,
    name: &str,
    cases: &[MeasureCase],
    reps: usize,
    error: &dyn Fn(&Results) -> f64,
) -> Result<[f64; 2], String> {
    let mut errors = [vec![], vec![]];
    for (mesh, scenes) in cases {
        let mut row = format!("| {name} | {mesh} |");
        for (k, text) in scenes.iter().enumerate() {
            let runs = (0..reps)
                .map(|_| run(text))
                .collect::<Result<Vec<_>, _>>()?;
            let secs = median(runs.iter().map(|x| x.1).collect());
            let err = runs.first().map_or(f64::NAN, |x| error(&x.0));
            errors[k].push(err);
            let _ = write!(row, " {err:.3e} | {secs:.3} |");
        }
        let _ = writeln!(md, "{row}");
    }
    Ok(errors.map(|e| match e.as_slice() {
        [.., a, b] => (a / b).log2(),
        _ => f64::NAN,
    }))
}

/// The wall time of one run of this `rodnet` executable with `args` (an error unless it
/// exits 0).
fn process_time(args: &[&std::ffi::OsStr]) -> Result<f64, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let t = Instant::now();
    let status = std::process::Command::new(&exe)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .map_err(|e| e.to_string())?;
    if !status.success() {
        return Err(format!("rodnet {args:?}: {status}"));
    }
    Ok(t.elapsed().as_secs_f64())
}

/// The cost outside the solve: `rodnet run` of a scene (one thread) against the
/// in-process `driver::solve` of the same scene on one thread, interleaved run by run,
/// as medians of `reps` pairs; and the local sweep executor on 40 small scenes with 2
/// jobs against 1.
fn point_cost_section(reps: usize) -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("rodnet-bench-point-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let cantilever = std::fs::read_to_string(super::scene_dir().join("cantilever-tip-load.json"))
        .map_err(|e| format!("cantilever scene: {e}"))?
        .replace("\"edges\": 64", "\"edges\": 40");
    let fig9 = std::fs::read_to_string(super::scene_dir().join("fig6-9-case1-compression.json"))
        .map_err(|e| format!("Fig. 9 scene: {e}"))?;
    let mut md = String::from("## The cost of a point: `rodnet run` against the in-process solve\n\nOne thread each; medians of interleaved pairs (the process: start, parse, solve, steps.jsonl and results.json; the solve: `driver::solve` without writing).\n\n| scene | in-process s | process s | ratio | process - 1.3 x in-process (ms) |\n|---|---|---|---|---|\n");
    for (name, text) in [
        ("Fig. 9 Case 1 (m = 8, 50 steps)", &fig9),
        ("cantilever, 40 edges", &cantilever),
    ] {
        let scene = dir.join("scene.json");
        std::fs::write(&scene, text).map_err(|e| e.to_string())?;
        let parsed = crate::scene::parse(text.as_bytes()).map_err(|e| e.to_string())?;
        let (mut inner, mut outer, mut ratios) = (vec![], vec![], vec![]);
        for _ in 0..reps {
            let a = on_threads(1, || {
                let t = Instant::now();
                driver::solve(&parsed, None, false, |_| {}).map(|_| t.elapsed().as_secs_f64())
            })?
            .map_err(|e| e.to_string())?;
            let out = dir.join("out");
            let b = process_time(&[
                "run".as_ref(),
                scene.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
                "--quiet".as_ref(),
                "--threads".as_ref(),
                "1".as_ref(),
            ])?;
            inner.push(a);
            outer.push(b);
            ratios.push(b / a);
        }
        let (a, b) = (median(inner), median(outer));
        let _ = writeln!(
            md,
            "| {name} | {a:.4} | {b:.4} | {:.2} | {:.1} |",
            median(ratios),
            (b - 1.3 * a) * 1e3
        );
    }
    // the executor: 40 small scenes, 2 jobs against 1 (interleaved)
    let small_assembly = fig9.replace("\"edges_between_joints\": 8", "\"edges_between_joints\": 4");
    let studies = [
        (
            "a small assembly (the Fig. 9 scene at m = 4, 25 steps; Cases 1-4 x 10 strains)",
            small_assembly,
            r#"{"base": "base.json", "vary": {"boundary.case": [1, 2, 3, 4], "continuation.to_strain": {"from": -0.05, "to": -0.5, "count": 10}}}"#,
        ),
        (
            "a tiny cantilever (40 edges, 8 steps; 20 loads x 2 K3)",
            cantilever.replace("\"steps\": 4", "\"steps\": 8"),
            r#"{"base": "base.json", "vary": {"loads.0.force.1": {"from": -0.25, "to": -2.0, "count": 20}, "model.B3": [0.77, 1.0]}}"#,
        ),
    ];
    md.push_str("\n## The local sweep executor: 40 points, 2 jobs against 1 on 2 cores\n\nWhole `rodnet sweep` processes from an empty DIR, medians of interleaved pairs; target 1.8x.\n\n| points | 1 job s | 2 jobs s | speed-up |\n|---|---|---|---|\n");
    for (name, base, def) in studies {
        std::fs::write(dir.join("base.json"), base).map_err(|e| e.to_string())?;
        let sweep = dir.join("sweep.json");
        std::fs::write(&sweep, def).map_err(|e| e.to_string())?;
        let (mut one, mut two, mut ratios) = (vec![], vec![], vec![]);
        for _ in 0..reps {
            let mut t = [0.0; 2];
            for (k, jobs) in ["1", "2"].into_iter().enumerate() {
                let out = dir.join(format!("sweep-{jobs}"));
                let _ = std::fs::remove_dir_all(&out);
                t[k] = process_time(&[
                    "sweep".as_ref(),
                    sweep.as_os_str(),
                    "--out".as_ref(),
                    out.as_os_str(),
                    "--jobs".as_ref(),
                    jobs.as_ref(),
                    "--quiet".as_ref(),
                ])?;
            }
            one.push(t[0]);
            two.push(t[1]);
            ratios.push(t[0] / t[1]);
        }
        let _ = writeln!(
            md,
            "| {name} | {:.3} | {:.3} | {:.2}x |",
            median(one),
            median(two),
            median(ratios)
        );
    }
    md.push('\n');
    let _ = std::fs::remove_dir_all(&dir);
    Ok(md)
}

/// `rodnet bench`: run the measurements of the module doc, write them to `out`
/// (BENCHMARKS.md, with its plot beside it) and print them; `quick` takes one
/// repetition and smaller sizes. Returns the exit code: 0, or 1 on any error.
pub fn bench(out: &Path, quick: bool) -> i32 {
    match write_bench(out, quick) {
        Ok(md) => {
            println!("{md}");
            EXIT_OK
        }
        Err(e) => {
            eprintln!("bench: {e}");
            EXIT_OTHER
        }
    }
}

fn write_bench(out: &Path, quick: bool) -> Result<String, String> {
    let t_all = Instant::now();
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let reps = if quick { 1 } else { 3 };
    let mut md = String::from("# rodnet benchmarks\n\nMeasured by `rodnet bench` on this machine (2 cores); times are medians, to be compared as ratios.\n\n");

    let mut split_md = String::new();
    // 3. one Newton iteration, split, per unknown, 1 and 2 threads; measured first,
    // in the process's initial state as in a `rodnet run` (measured after the heavy
    // runs below, the two-thread assembly at 4e5 unknowns was up to 1.6x slower)
    let rods: &[usize] = if quick {
        &[1_000, 10_000]
    } else {
        &[1_000, 10_000, 100_000]
    };
    split_md.push_str("## One Newton iteration (helical rod), split\n\n| edges | unknowns | threads | assembly s | factorization s | solve s | total per unknown (us) | (assembly + solve) / factorization |\n|---|---|---|---|---|---|---|---|\n");
    for &n in rods {
        let mut assembly_1 = 0.0;
        for threads in [1, 2] {
            let (unknowns, [a, f, s]) =
                on_threads(threads, || newton_split(&helix_rod_scene(n), reps.max(7)))??;
            if threads == 1 {
                assembly_1 = a;
            }
            let _ = writeln!(
                split_md,
                "| {n} | {unknowns} | {threads} | {a:.4} | {f:.4} | {s:.5} | {:.2} | {:.2} |{}",
                (a + f + s) / unknowns as f64 * 1e6,
                (a + s) / f,
                if threads == 2 {
                    format!(" assembly speed-up {:.2}x", assembly_1 / a)
                } else {
                    String::new()
                }
            );
        }
    }

    // 1. Case 3: speed against error
    let ms: &[usize] = if quick {
        &[2, 4, 8]
    } else {
        &[2, 4, 8, 16, 32, 64]
    };
    md.push_str("## Case 3 compression (eps = -0.5, 25 steps) against Eq. 49\n\n| m | unknowns | seconds | Newton iterations | max error |\n|---|---|---|---|---|\n");
    let mut curve = vec![];
    for &m in ms {
        let text = case_scene(3, m, 25);
        let runs = (0..reps)
            .map(|_| run(&text))
            .collect::<Result<Vec<_>, _>>()?;
        let secs = median(runs.iter().map(|x| x.1).collect());
        let r = &runs[0].0;
        let its: usize = r.steps.iter().map(|s| s.iterations).sum();
        let err = r.max_force_error(|h| helix::stress_free_force(1.0, 0.769, 0.64, h), None);
        curve.push((secs.log10(), err.log10()));
        let _ = writeln!(
            md,
            "| {m} | {} | {secs:.3} | {its} | {err:.3e} |",
            r.statistics.unknowns
        );
    }

    // 2. elastica
    let sizes: &[usize] = if quick {
        &[16, 32, 64]
    } else {
        &[16, 32, 64, 128, 256]
    };
    let exact = force_for_shortening(0.1);
    md.push_str("\n## Clamped-clamped elastica, Delta/L = 0.1, 10 steps\n\n| edges | seconds | Newton iterations | force error |\n|---|---|---|---|\n");
    let mut ecurve = vec![];
    for &n in sizes {
        let (r, secs) = run(&elastica_scene(n, 0.1, 10, "newton"))?;
        let f = r.steps.last().and_then(|s| s.force).unwrap_or(f64::NAN);
        let its: usize = r.steps.iter().map(|s| s.iterations).sum();
        let err = (f - exact).abs() / exact;
        ecurve.push((secs.log10(), err.log10()));
        let _ = writeln!(md, "| {n} | {secs:.4} | {its} | {err:.3e} |");
    }
    let fig = Figure {
        panels: vec![Panel::Chart(Chart {
            title: "Error against wall time".into(),
            x_label: "log10 seconds".into(),
            y_label: "log10 relative force error".into(),
            series: vec![
                Series::new("Case 3 assembly, m = 2..64", curve, BLUE_C, Style::Line),
                Series::new("elastica, 16..256 edges", ecurve, ORANGE, Style::Line),
            ],
            ..Default::default()
        })],
        cols: 1,
        size: (800, 600),
    };
    let stem = out.with_extension("");
    fig.save(&stem)?;
    let _ = writeln!(
        md,
        "\n![speed against error]({}.png)\n",
        stem.file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("BENCHMARKS")
    );

    md.push_str(&split_md);

    // 4. Newton against L-BFGS
    let (rn, tn) = run(&elastica_scene(64, 0.1, 10, "newton"))?;
    let (rl, tl) = run(&elastica_scene(64, 0.1, 10, "lbfgs"))?;
    let (fn_, fl) = (
        rn.steps.last().and_then(|s| s.force).unwrap_or(f64::NAN),
        rl.steps.last().and_then(|s| s.force).unwrap_or(f64::NAN),
    );
    let _ = writeln!(
        md,
        "\n## Newton against L-BFGS (elastica, 64 edges, Delta/L = 0.1, 10 steps)\n\nNewton {tn:.3} s, L-BFGS {tl:.3} s: L-BFGS / Newton = {:.0}; forces differ by {:.1e} relative (errors against the closed form {:.2e} and {:.2e}).\n",
        tl / tn,
        (fn_ - fl).abs() / fn_.abs(),
        (fn_ - exact).abs() / exact,
        (fl - exact).abs() / exact
    );

    // 5. the Fig. 9 workload on one thread
    let workload = on_threads(1, || -> Result<(f64, Vec<f64>), String> {
        let t = Instant::now();
        let mut each = vec![];
        for case in 1..=4 {
            each.push(run(&case_scene(case, 8, 50))?.1);
        }
        Ok((t.elapsed().as_secs_f64(), each))
    })??;
    let _ = writeln!(
        md,
        "## The Fig. 9 workload (Cases 1-4, eps 0 -> -0.5 in 50 steps, m = 8, one thread)\n\n{:.2} s in total (cases: {}); target 0.5 s.\n",
        workload.0,
        workload.1.iter().map(|s| format!("{s:.2} s")).collect::<Vec<_>>().join(", ")
    );

    // 6. Richardson on Case 3
    let m = if quick { 4 } else { 8 };
    let scene = crate::scene::parse(case_scene(3, m, 25).as_bytes()).map_err(|e| e.to_string())?;
    let mut coarse = driver::solve(&scene, None, false, |_| {}).map_err(|e| e.to_string())?;
    let fine_scene = driver::refined(&scene).map_err(|e| e.to_string())?;
    let fine = driver::solve(&fine_scene, None, false, |_| {}).map_err(|e| e.to_string())?;
    driver::add_richardson(&mut coarse, &fine);
    let scale = 1.0 / (coarse.rod_count as f64 * coarse.reference_stiffness);
    let (mut worst_ratio, mut raw, mut ext) = (0.0f64, 0.0f64, 0.0f64);
    for s in &coarse.steps {
        let (Some(h), Some(f), Some(fe), Some(est)) = (
            s.height,
            s.force_hat,
            s.force_extrapolated,
            s.force_error_estimate,
        ) else {
            continue;
        };
        let exact = helix::stress_free_force(1.0, 0.769, 0.64, h);
        let true_err = (f - exact).abs();
        if true_err > 0.0 {
            worst_ratio = worst_ratio.max((est * scale / true_err - 1.0).abs());
        }
        raw = raw.max(true_err);
        ext = ext.max((fe * scale - exact).abs());
    }
    let _ = writeln!(
        md,
        "## Richardson extrapolation (Case 3, m = {m} and {})\n\nThe estimated error is within {:.1}% of the true error at every step; the largest error of the raw force is {raw:.2e}, of the extrapolated force {ext:.2e} (F^ units).\n",
        2 * m,
        100.0 * worst_ratio
    );
    md.push_str(&cantilever_section(reps.max(3))?);
    md.push_str(&strain_measures_section(reps, quick)?);
    md.push_str(&point_cost_section(reps.max(5))?);

    // 7. the Fig. 3 stability diagram (`rodnet stability --study fig3 --mesh 8`)
    let settings = if quick {
        super::stability::Settings::quick()
    } else {
        super::stability::Settings {
            meshes: vec![8],
            steps: 38,
            branches: false,
        }
    };
    let tmp = std::env::temp_dir().join(format!("rodnet-bench-stability-{}", std::process::id()));
    let t = Instant::now();
    let section = super::stability::fig3(&tmp, &settings);
    let seconds = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&tmp);
    let section = section?;
    let _ = writeln!(
        md,
        "\n## The Fig. 3 stability diagram (`rodnet stability --study fig3 --mesh {}`)\n\n5 values of n, the single helix and the assembly, eps 0 -> -0.95 in {} steps with the smallest eigenvalue at every step and the critical points located: {seconds:.1} s in all ({} runs, {:.1} s solving); target 60 s.\n",
        settings.meshes[0],
        settings.steps,
        section.curves.len(),
        section.seconds
    );
    let _ = writeln!(
        md,
        "Total time of this benchmark run: {:.1} s.",
        t_all.elapsed().as_secs_f64()
    );
    // a section measured by hand (whole studies, too long for this run) is kept as it was
    if let Some(kept) = std::fs::read_to_string(out)
        .ok()
        .and_then(|old| old.find(HAND_MEASURED).map(|i| old[i..].to_string()))
    {
        md.push('\n');
        md.push_str(&kept);
    }
    std::fs::write(out, &md).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(md)
}

/// The heading of BENCHMARKS.md's last section, measured by hand and kept by `rodnet bench`.
const HAND_MEASURED: &str = "## Studies (measured by hand";
