//! `rodnet sweep`: run a sweep into DIR (resumable), and the follow-ups
//! `--status`, `--collect`, `--plot` and `--run-point`.

use super::definition::{self, Sweep};
use super::executor::{self, Settings, Summary};
use super::index::Index;
use super::status::{self, Counts};
use super::{collect, path};
use crate::exit::{EXIT_INCOMPLETE, EXIT_INVALID, EXIT_OK, EXIT_OTHER};
use serde_json::Value;
use std::path::Path;

/// How to run a sweep's points: where, how many at once, how loud.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// Points at once (local executor; default: the cores).
    pub jobs: Option<usize>,
    /// Threads of each point (default: cores / jobs).
    pub threads: Option<usize>,
    /// No progress output.
    pub quiet: bool,
    /// Submit to Slurm instead of running here.
    pub slurm: Option<super::slurm::SlurmOptions>,
}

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
        let text = &p.text;
        if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
            crate::results::write_text_atomic(&file, &[text], crate::results::Durability::Unsynced)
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
pub fn sweep(file: &Path, dir: &Path, sel: &Selection, run: &Run) -> i32 {
    exit(sweep_into(file, dir, sel, run))
}

fn sweep_into(file: &Path, dir: &Path, sel: &Selection, run: &Run) -> Result<i32, Stop> {
    let quiet = run.quiet;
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
    let settings = Settings::new(run.jobs, run.threads, quiet).map_err(other)?;
    let dir = &std::path::absolute(dir).map_err(|e| other(format!("{}: {e}", dir.display())))?;
    if run.slurm.as_ref().is_some_and(|o| !o.dry_run) {
        // before anything is written
        super::slurm::refuse_if_busy(dir).map_err(other)?;
    }
    lay_out(dir, &sweep).map_err(other)?;
    let ids: Vec<String> = sweep
        .points
        .iter()
        .filter(|p| only.is_empty() || only.contains(&p.id))
        .filter(|p| filters.iter().all(|f| matches(&p.scene, f)))
        .filter(|p| status::should_run(&status::read(dir, &p.id), sel.retry, sel.rerun_stale))
        .map(|p| p.id.clone())
        .collect();
    if let Some(opts) = &run.slurm {
        return submit(dir, &ids, opts, quiet);
    }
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

/// Write and submit the arrays of the points `ids` (or only write them, `dry_run`).
fn submit(
    dir: &Path,
    ids: &[String],
    opts: &super::slurm::SlurmOptions,
    quiet: bool,
) -> Result<i32, Stop> {
    if ids.is_empty() {
        if !quiet {
            eprintln!(
                "{}: nothing to submit: every point is finished",
                dir.display()
            );
        }
        return report(dir, &Summary::default(), true);
    }
    let written = super::slurm::submit(dir, ids, opts).map_err(other)?;
    for m in &written {
        let points: usize = m.tasks.iter().map(Vec::len).sum();
        match &m.job_id {
            Some(job) => println!(
                "submitted job {job}: {points} points in {} array tasks{} ({})",
                m.tasks.len(),
                if m.held { ", held" } else { "" },
                m.script
            ),
            None => println!(
                "wrote {} (dry run, not submitted): {points} points in {} array tasks",
                m.script,
                m.tasks.len()
            ),
        }
    }
    Ok(EXIT_OK)
}

/// `rodnet sweep --run-point DIR ID...`: run these points of DIR's index (what an array
/// task runs), then collect.
pub fn run_points(dir: &Path, ids: &[String], run: &Run) -> i32 {
    exit((|| {
        let index = Index::read(dir).map_err(invalid)?;
        let ids =
            resolve_only(&index, ids).map_err(|e| invalid(e.replace("--only", "--run-point")))?;
        let settings = Settings::new(run.jobs, run.threads, run.quiet).map_err(other)?;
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
        let all = status::read_all(dir, index.points.iter().map(|p| p.id.as_str()));
        println!(
            "{}: {} points: {}",
            dir.display(),
            index.points.len(),
            describe(&Counts::of(&all))
        );
        for m in super::slurm::manifests(dir).map_err(other)? {
            let of_it = m.tasks.iter().flatten().filter_map(|id| {
                let k = index.points.iter().position(|p| &p.id == id)?;
                Some(&all[k])
            });
            println!(
                "submission {} ({} tasks): {}; its points: {}",
                m.submission,
                m.tasks.len(),
                queue_state(&m),
                describe(&Counts::of(of_it))
            );
        }
        Ok(EXIT_OK)
    })())
}

/// What the cluster says of a submission's array: its tasks' states, counted.
fn queue_state(m: &super::slurm::Manifest) -> String {
    let Some(job) = &m.job_id else {
        return "not submitted (dry run)".into();
    };
    match super::slurm::queued_tasks(job) {
        Ok(t) if t.is_empty() => format!("job {job}: no task queued or running"),
        Ok(t) => {
            let mut states: Vec<(String, usize)> = vec![];
            for (_, st) in &t {
                match states.iter_mut().find(|(s, _)| s == st) {
                    Some((_, n)) => *n += 1,
                    None => states.push((st.clone(), 1)),
                }
            }
            let list: Vec<String> = states
                .iter()
                .map(|(s, n)| format!("{n} {}", s.to_lowercase()))
                .collect();
            format!("job {job}: {}", list.join(", "))
        }
        Err(e) => format!("job {job}: the cluster does not answer ({e})"),
    }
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
