//! `rodnet sweep`: run a sweep into DIR (resumable), and the follow-ups
//! `--status`, `--collect`, `--plot` and `--run-point`.

use super::definition::{self, runnable, Sweep};
use super::executor::{self, Settings, Summary};
use super::index::Index;
use super::status::{self, Counts};
use super::{collect, path};
use crate::exit::{EXIT_INCOMPLETE, EXIT_INVALID, EXIT_OK, EXIT_OTHER};
use serde_json::Value;
use std::path::Path;

/// Which points of a sweep to run now.
#[derive(Clone, Debug, Default)]
pub struct Selection {
    /// Also rerun points that failed with a reason.
    pub retry: bool,
    /// Also rerun points whose results came from another rodnet version.
    pub rerun_stale: bool,
    /// Only these ids (or unique prefixes of them).
    pub only: Vec<String>,
    /// Only points whose scene has these values: `path=value`, the value as JSON
    /// (or a string when it does not parse).
    pub filters: Vec<String>,
}

/// Write every point's scene.json (when missing or different) and DIR/index.json.
fn lay_out(dir: &Path, sweep: &Sweep) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    for p in &sweep.points {
        let pdir = status::point_dir(dir, &p.id);
        std::fs::create_dir_all(&pdir).map_err(|e| io(&pdir, e))?;
        let file = pdir.join("scene.json");
        let text = runnable(&p.scene, &sweep.base_dir)?;
        if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
            crate::results::write_text_atomic(
                &file,
                &[&text],
                crate::results::Durability::Unsynced,
            )
            .map_err(|e| io(&file, e))?;
        }
    }
    Index::of(sweep).write(dir).map_err(|e| io(dir, e))
}

/// Resolve `--only` ids or prefixes against the index.
fn resolve_only(index: &Index, only: &[String]) -> Result<Vec<String>, String> {
    only.iter()
        .map(|want| {
            let hits: Vec<&str> = index
                .points
                .iter()
                .map(|p| p.id.as_str())
                .filter(|id| id.starts_with(want.as_str()))
                .collect();
            match hits.as_slice() {
                [one] => Ok(one.to_string()),
                [] => Err(format!("--only {want}: no point of this sweep has that id")),
                _ => Err(format!(
                    "--only {want}: {} points start with it",
                    hits.len()
                )),
            }
        })
        .collect()
}

/// Whether a point's value at a filter's path equals the filter's (numbers by value).
fn matches(scene: &Value, filter: &(String, Value)) -> bool {
    match (path::get(scene, &filter.0), &filter.1) {
        (Some(a), b) if a.is_number() && b.is_number() => a.as_f64() == b.as_f64(),
        (Some(a), b) => a == b,
        (None, _) => false,
    }
}

fn parse_filter(f: &str) -> Result<(String, Value), String> {
    let (p, v) = f
        .split_once('=')
        .ok_or_else(|| format!("--where {f}: expected PATH=VALUE"))?;
    path::segments(p).map_err(|m| format!("--where {f}: {m}"))?;
    let value = serde_json::from_str(v).unwrap_or_else(|_| Value::String(v.to_string()));
    Ok((p.to_string(), value))
}

fn report(dir: &Path, sum: &Summary, quiet: bool) -> i32 {
    let c = match collect::collect(dir) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("sweep: {e}");
            return EXIT_OTHER;
        }
    };
    if !quiet {
        eprintln!(
            "{}: this run: {} complete, {} failed, {} unfinished{}; the sweep: {}; wrote sweep.csv and sweep.jsonl ({} rows)",
            dir.display(),
            sum.done,
            sum.failed,
            sum.unfinished,
            if sum.interrupted { " (interrupted)" } else { "" },
            describe(&c.counts),
            c.rows.len()
        );
    }
    if c.counts.done == c.index.points.len() {
        EXIT_OK
    } else {
        EXIT_INCOMPLETE
    }
}

fn describe(c: &Counts) -> String {
    format!(
        "{} done, {} failed, {} unfinished, {} stale",
        c.done, c.failed, c.unfinished, c.stale
    )
}

/// `rodnet sweep SWEEP --out DIR`: expand and check every point (exit 2 naming the point
/// and the path, nothing run or written), lay out DIR, run the selected points that are
/// due (unfinished; failed with `retry`; stale with `rerun_stale`), collect. Exit 0 when
/// every point is complete, 3 when some are not.
pub fn sweep(file: &Path, dir: &Path, sel: &Selection, jobs: Option<usize>, quiet: bool) -> i32 {
    let sweep = match definition::load(file) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return if e.io { EXIT_OTHER } else { EXIT_INVALID };
        }
    };
    let index = Index::of(&sweep);
    let filters = match sel
        .filters
        .iter()
        .map(|f| parse_filter(f))
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{e}");
            return EXIT_INVALID;
        }
    };
    let only = match resolve_only(&index, &sel.only) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            return EXIT_INVALID;
        }
    };
    let settings = match Settings::new(jobs, quiet) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("sweep: {e}");
            return EXIT_OTHER;
        }
    };
    if let Err(e) = lay_out(dir, &sweep) {
        eprintln!("sweep: {e}");
        return EXIT_OTHER;
    }
    let ids: Vec<String> = sweep
        .points
        .iter()
        .filter(|p| only.is_empty() || only.contains(&p.id))
        .filter(|p| filters.iter().all(|f| matches(&p.scene, f)))
        .filter(|p| status::should_run(&status::read(dir, &p.id), sel.retry, sel.rerun_stale))
        .map(|p| p.id.clone())
        .collect();
    if !quiet {
        eprintln!(
            "{}: {} points, {} to run ({} jobs x {} threads)",
            file.display(),
            sweep.points.len(),
            ids.len(),
            settings.jobs,
            settings.threads
        );
    }
    let _ = ctrlc::set_handler(executor::signal);
    match executor::run(dir, &ids, &settings) {
        Ok(sum) => report(dir, &sum, quiet),
        Err(e) => {
            eprintln!("sweep: {}: {e}", dir.display());
            let _ = collect::collect(dir);
            EXIT_OTHER
        }
    }
}

/// `rodnet sweep --run-point DIR ID...`: run these points of DIR's index (what an array
/// task runs), then collect.
pub fn run_points(dir: &Path, ids: &[String], jobs: Option<usize>, quiet: bool) -> i32 {
    let index = match Index::read(dir) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("sweep: {e}");
            return EXIT_INVALID;
        }
    };
    let ids = match resolve_only(&index, ids) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("{}", e.replace("--only", "--run-point"));
            return EXIT_INVALID;
        }
    };
    let settings = match Settings::new(jobs, quiet) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("sweep: {e}");
            return EXIT_OTHER;
        }
    };
    let _ = ctrlc::set_handler(executor::signal);
    match executor::run(dir, &ids, &settings) {
        Ok(sum) if sum.done == ids.len() => EXIT_OK,
        Ok(_) => EXIT_INCOMPLETE,
        Err(e) => {
            eprintln!("sweep: {}: {e}", dir.display());
            EXIT_OTHER
        }
    }
}

/// `rodnet sweep --status DIR`: the counts of done, failed, unfinished and stale points.
pub fn status(dir: &Path) -> i32 {
    match Index::read(dir) {
        Ok(index) => {
            let c = Counts::of(&status::read_all(
                dir,
                index.points.iter().map(|p| p.id.as_str()),
            ));
            println!(
                "{}: {} points: {}",
                dir.display(),
                index.points.len(),
                describe(&c)
            );
            EXIT_OK
        }
        Err(e) => {
            eprintln!("sweep: {e}");
            EXIT_OTHER
        }
    }
}

/// `rodnet sweep --collect DIR`.
pub fn collect_command(dir: &Path) -> i32 {
    match collect::collect(dir) {
        Ok(c) => {
            eprintln!(
                "wrote {} and sweep.jsonl ({} rows)",
                dir.join("sweep.csv").display(),
                c.rows.len()
            );
            EXIT_OK
        }
        Err(e) => {
            eprintln!("sweep: {e}");
            EXIT_OTHER
        }
    }
}

/// `rodnet sweep --plot DIR --x PATH --y COLUMN [--group PATH]`.
pub fn plot_command(dir: &Path, x: &str, y: &str, group: Option<&str>) -> i32 {
    match super::plot::plot(dir, x, y, group) {
        Ok(stem) => {
            eprintln!("wrote {}.png and .svg", stem.display());
            EXIT_OK
        }
        Err(e) => {
            eprintln!("sweep --plot: {e}");
            EXIT_INVALID
        }
    }
}
