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

/// Why a command stops early: the message for stderr and the exit code.
struct Stop {
    code: i32,
    message: String,
}

fn invalid(message: impl std::fmt::Display) -> Stop {
    Stop {
        code: EXIT_INVALID,
        message: message.to_string(),
    }
}

fn other(message: impl std::fmt::Display) -> Stop {
    Stop {
        code: EXIT_OTHER,
        message: format!("sweep: {message}"),
    }
}

/// The exit code of a command's result, printing the message of a stop.
fn exit(r: Result<i32, Stop>) -> i32 {
    r.unwrap_or_else(|s| {
        eprintln!("{}", s.message);
        s.code
    })
}

/// Collect the table and print the run's and the sweep's counts: exit 0 when every point
/// is complete, 3 otherwise.
fn report(dir: &Path, sum: &Summary, quiet: bool) -> Result<i32, Stop> {
    let c = collect::collect(dir).map_err(other)?;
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
    Ok(if c.counts.done == c.index.points.len() {
        EXIT_OK
    } else {
        EXIT_INCOMPLETE
    })
}

fn describe(c: &Counts) -> String {
    format!(
        "{} done, {} failed, {} unfinished, {} stale",
        c.done, c.failed, c.unfinished, c.stale
    )
}

/// Run points with the local executor (SIGINT/SIGTERM as its module doc says).
fn execute(
    dir: &Path,
    ids: &[String],
    settings: &Settings,
    announce: impl FnOnce(&Settings),
) -> Result<Summary, Stop> {
    announce(settings);
    let _ = ctrlc::set_handler(executor::signal);
    executor::run(dir, ids, settings).map_err(|e| other(format!("{}: {e}", dir.display())))
}

/// `rodnet sweep SWEEP --out DIR`: expand and check every point (exit 2 naming the point
/// and the path, nothing run or written), lay out DIR, run the selected points that are
/// due (unfinished; failed with `retry`; stale with `rerun_stale`), collect. Exit 0 when
/// every point is complete, 3 when some are not.
pub fn sweep(file: &Path, dir: &Path, sel: &Selection, jobs: Option<usize>, quiet: bool) -> i32 {
    exit(sweep_into(file, dir, sel, jobs, quiet))
}

fn sweep_into(
    file: &Path,
    dir: &Path,
    sel: &Selection,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<i32, Stop> {
    let sweep = definition::load(file).map_err(|e| Stop {
        code: if e.io { EXIT_OTHER } else { EXIT_INVALID },
        message: e.to_string(),
    })?;
    let index = Index::of(&sweep);
    let filters = sel
        .filters
        .iter()
        .map(|f| parse_filter(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(invalid)?;
    let only = resolve_only(&index, &sel.only).map_err(invalid)?;
    let settings = Settings::new(jobs, quiet).map_err(other)?;
    lay_out(dir, &sweep).map_err(other)?;
    let ids: Vec<String> = sweep
        .points
        .iter()
        .filter(|p| only.is_empty() || only.contains(&p.id))
        .filter(|p| filters.iter().all(|f| matches(&p.scene, f)))
        .filter(|p| status::should_run(&status::read(dir, &p.id), sel.retry, sel.rerun_stale))
        .map(|p| p.id.clone())
        .collect();
    let announce = |s: &Settings| {
        if !quiet {
            eprintln!(
                "{}: {} points, {} to run ({} jobs x {} threads)",
                file.display(),
                sweep.points.len(),
                ids.len(),
                s.jobs,
                s.threads
            );
        }
    };
    match execute(dir, &ids, &settings, announce) {
        Ok(sum) => report(dir, &sum, quiet),
        Err(stop) => {
            let _ = collect::collect(dir);
            Err(stop)
        }
    }
}

/// `rodnet sweep --run-point DIR ID...`: run these points of DIR's index (what an array
/// task runs), then collect.
pub fn run_points(dir: &Path, ids: &[String], jobs: Option<usize>, quiet: bool) -> i32 {
    exit((|| {
        let index = Index::read(dir).map_err(invalid)?;
        let ids =
            resolve_only(&index, ids).map_err(|e| invalid(e.replace("--only", "--run-point")))?;
        let settings = Settings::new(jobs, quiet).map_err(other)?;
        let sum = execute(dir, &ids, &settings, |_| {})?;
        Ok(if sum.done == ids.len() {
            EXIT_OK
        } else {
            EXIT_INCOMPLETE
        })
    })())
}

/// `rodnet sweep --status DIR`: the counts of done, failed, unfinished and stale points.
pub fn status(dir: &Path) -> i32 {
    exit((|| {
        let index = Index::read(dir).map_err(other)?;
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
        Ok(EXIT_OK)
    })())
}

/// `rodnet sweep --collect DIR`.
pub fn collect_command(dir: &Path) -> i32 {
    exit(collect::collect(dir).map_err(other).map(|c| {
        eprintln!(
            "wrote {} and sweep.jsonl ({} rows)",
            dir.join("sweep.csv").display(),
            c.rows.len()
        );
        EXIT_OK
    }))
}

/// `rodnet sweep --plot DIR --x PATH --y COLUMN [--group PATH,...]`.
pub fn plot_command(dir: &Path, x: &str, y: &str, group: &[String]) -> i32 {
    exit(
        super::plot::plot(dir, x, y, group)
            .map_err(|e| invalid(format!("sweep --plot: {e}")))
            .map(|stem| {
                eprintln!("wrote {}.png and .svg", stem.display());
                EXIT_OK
            }),
    )
}
