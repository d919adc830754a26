//! A sweep as Slurm job arrays: `rodnet sweep SWEEP --out DIR --slurm`.
//!
//! The points to run (as for the local executor: unfinished, failed with
//! `--retry`, stale with `--rerun-stale`, within `--only`/`--where`) are cut into
//! array tasks of `--chunk K` points; arrays longer than the cluster's
//! MaxArraySize (`scontrol show config`; 1001 when it cannot be read) are split
//! into several submissions. Submission n is DIR/slurm/submit-<n>.sh (an sbatch
//! script whose task i runs `rodnet sweep --run-point DIR <its points>`) and
//! DIR/slurm/manifest-<n>.json (which points in which task, the job id, the rodnet
//! version, the time). Each point writes its results atomically, as `rodnet run`
//! does. DIR must be on a file system the nodes share, and the rodnet executable
//! (named by its absolute path in the script) must be reachable from them.
//!
//! A new `--slurm` run is refused while an array of an earlier submission to the
//! same DIR is still queued or running (`squeue`).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `--slurm` options.
#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time HH:MM:SS` (per array task).
    pub time: Option<String>,
    /// `--cpus-per-task`: also each point's threads.
    pub cpus_per_task: Option<u32>,
    /// `--mem`.
    pub mem: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// `--qos`.
    pub qos: Option<String>,
    /// Points per array task (at least 1).
    pub chunk: usize,
    /// Shell lines at the top of the job script (module loads, environment).
    pub setup: Option<String>,
    /// Submit held (`sbatch --hold`), for a user to release.
    pub hold: bool,
    /// Write the scripts and manifests, submit nothing.
    pub dry_run: bool,
}

/// DIR/slurm/manifest-<n>.json: one submission.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// n: the submission's number in DIR (0, 1, ...).
    pub submission: usize,
    /// The job script, DIR/slurm/submit-<n>.sh.
    pub script: String,
    /// The array's job id (null for a dry run).
    pub job_id: Option<String>,
    /// The rodnet version that wrote the script.
    pub rodnet_version: String,
    /// When it was written, in seconds since the Unix epoch.
    pub time: u64,
    /// Submitted held.
    pub held: bool,
    /// The points of each array task, by task index.
    pub tasks: Vec<Vec<String>>,
}

/// The folder of the scripts and manifests.
pub fn slurm_dir(dir: &Path) -> PathBuf {
    dir.join("slurm")
}

/// Every submission's manifest in DIR, in order.
pub fn manifests(dir: &Path) -> Result<Vec<Manifest>, String> {
    let mut out = vec![];
    for n in 0.. {
        let p = slurm_dir(dir).join(format!("manifest-{n}.json"));
        if !p.exists() {
            break;
        }
        let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        out.push(serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", p.display()))?);
    }
    Ok(out)
}

/// Run a Slurm client command; its stdout, or an error naming it.
fn client(program: &str, args: &[&str]) -> Result<String, String> {
    let out = Command::new(program)
        .args(args)
        .output()
        .map_err(|e| format!("{program}: {e} (is Slurm installed and SLURM_CONF set?)"))?;
    if !out.status.success() {
        return Err(format!(
            "{program} {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The cluster's MaxArraySize (from `scontrol show config`).
pub fn max_array_size() -> Result<usize, String> {
    let text = client("scontrol", &["show", "config"])?;
    parse_max_array_size(&text).ok_or_else(|| "scontrol show config: no MaxArraySize".into())
}

fn parse_max_array_size(config: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// The tasks of a job still known to the cluster: (array task id, state), from squeue.
pub fn queued_tasks(job: &str) -> Result<Vec<(String, String)>, String> {
    let text = client("squeue", &["-h", "-r", "-j", job, "-o", "%K %T"])?;
    Ok(text
        .lines()
        .filter_map(|l| {
            let (t, s) = l.trim().split_once(' ')?;
            Some((t.to_string(), s.to_string()))
        })
        .collect())
}

/// Cut `ids` into tasks of `chunk` points and the tasks into submissions of at most
/// `max_array` tasks.
pub fn plan(ids: &[String], chunk: usize, max_array: usize) -> Vec<Vec<Vec<String>>> {
    let tasks: Vec<Vec<String>> = ids.chunks(chunk.max(1)).map(|c| c.to_vec()).collect();
    tasks.chunks(max_array.max(1)).map(|s| s.to_vec()).collect()
}

/// Quote a word for bash (single quotes).
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The sbatch script of one submission.
pub fn script(
    dir: &Path,
    exe: &Path,
    submission: usize,
    tasks: &[Vec<String>],
    opts: &SlurmOptions,
) -> String {
    let logs = slurm_dir(dir).join("logs");
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!("#SBATCH --job-name=rodnet-sweep-{submission}\n"));
    s.push_str(&format!(
        "#SBATCH --array=0-{}\n",
        tasks.len().saturating_sub(1)
    ));
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        logs.join(format!("submit-{submission}_%a.out")).display()
    ));
    let flags = [
        ("partition", opts.partition.clone()),
        ("time", opts.time.clone()),
        ("cpus-per-task", opts.cpus_per_task.map(|c| c.to_string())),
        ("mem", opts.mem.clone()),
        ("account", opts.account.clone()),
        ("qos", opts.qos.clone()),
    ];
    for (k, v) in flags {
        if let Some(v) = v {
            s.push_str(&format!("#SBATCH --{k}={v}\n"));
        }
    }
    s.push_str(&format!(
        "# rodnet {} sweep of {}: {} points in {} tasks (written by `rodnet sweep --slurm`)\n",
        crate::results::VERSION,
        dir.display(),
        tasks.iter().map(Vec::len).sum::<usize>(),
        tasks.len()
    ));
    if let Some(setup) = &opts.setup {
        s.push_str("\n# set-up (--setup)\n");
        s.push_str(setup.trim_end());
        s.push('\n');
    }
    s.push_str("\nset -eu\ncase \"$SLURM_ARRAY_TASK_ID\" in\n");
    for (i, t) in tasks.iter().enumerate() {
        s.push_str(&format!("{i}) POINTS=\"{}\" ;;\n", t.join(" ")));
    }
    s.push_str("*) echo \"no task $SLURM_ARRAY_TASK_ID in this array\" >&2; exit 2 ;;\nesac\n");
    s.push_str(&format!(
        "# shellcheck disable=SC2086\nexec {} sweep --run-point {} $POINTS --jobs 1 --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --quiet\n",
        quoted(&exe.display().to_string()),
        quoted(&dir.display().to_string())
    ));
    s
}

/// Refuse while an earlier array of DIR is queued or running.
pub fn refuse_if_busy(dir: &Path) -> Result<(), String> {
    for m in manifests(dir)? {
        let Some(job) = &m.job_id else { continue };
        let tasks = queued_tasks(job)?;
        if !tasks.is_empty() {
            return Err(format!(
                "{}: submission {} (job {job}, {}) still has {} task(s) queued or running: wait for them, or cancel them with `scancel {job}`",
                dir.display(),
                m.submission,
                m.script,
                tasks.len()
            ));
        }
    }
    Ok(())
}

/// Write and (unless a dry run) submit the arrays that run `ids`; returns the manifests
/// written. `dir` must be absolute (the nodes run the script from elsewhere). The caller
/// refuses first, before it writes anything to DIR, while an earlier array is busy
/// ([`refuse_if_busy`]).
pub fn submit(dir: &Path, ids: &[String], opts: &SlurmOptions) -> Result<Vec<Manifest>, String> {
    let max_array = match max_array_size() {
        Ok(m) => m,
        Err(_) if opts.dry_run => 1001,
        Err(e) => return Err(e),
    };
    let exe = std::env::current_exe().map_err(|e| format!("the rodnet executable: {e}"))?;
    let sdir = slurm_dir(dir);
    std::fs::create_dir_all(sdir.join("logs")).map_err(|e| format!("{}: {e}", sdir.display()))?;
    let first = manifests(dir)?.len();
    let mut written = vec![];
    for (k, tasks) in plan(ids, opts.chunk, max_array).into_iter().enumerate() {
        let n = first + k;
        let path = sdir.join(format!("submit-{n}.sh"));
        let text = script(dir, &exe, n, &tasks, opts);
        let io = |e: std::io::Error| format!("{}: {e}", path.display());
        crate::results::write_text_atomic(
            &path,
            &[text.trim_end()],
            crate::results::Durability::Synced,
        )
        .map_err(io)?;
        let job_id = if opts.dry_run {
            None
        } else {
            let mut args = vec!["--parsable"];
            if opts.hold {
                args.push("--hold");
            }
            let p = path.display().to_string();
            args.push(&p);
            let out = client("sbatch", &args)?;
            Some(out.trim().split(';').next().unwrap_or("").to_string())
        };
        let m = Manifest {
            submission: n,
            script: path.display().to_string(),
            job_id,
            rodnet_version: crate::results::VERSION.to_string(),
            time: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            held: opts.hold,
            tasks,
        };
        let mpath = sdir.join(format!("manifest-{n}.json"));
        crate::results::write_atomic(&mpath, &m)
            .map_err(|e| format!("{}: {e}", mpath.display()))?;
        written.push(m);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_chunked_and_arrays_split_at_the_max_array_size() {
        let ids: Vec<String> = (0..11).map(|i| format!("p{i}")).collect();
        let p = plan(&ids, 2, 4);
        assert_eq!(p.len(), 2, "6 tasks in arrays of at most 4");
        assert_eq!(p[0].len(), 4);
        assert_eq!(p[1].len(), 2);
        assert_eq!(p[1][1], vec!["p10".to_string()]);
        assert_eq!(plan(&ids, 20, 1001).len(), 1);
        assert_eq!(
            parse_max_array_size("Foo = 1\nMaxArraySize            = 5\n"),
            Some(5)
        );
        let opts = SlurmOptions {
            time: Some("00:10:00".into()),
            setup: Some("module load x".into()),
            chunk: 2,
            ..Default::default()
        };
        let s = script(
            Path::new("/d ir"),
            Path::new("/bin/rodnet"),
            3,
            &p[0],
            &opts,
        );
        assert!(s.contains("#SBATCH --array=0-3\n"));
        assert!(s.contains("#SBATCH --time=00:10:00\n"));
        assert!(s.contains("1) POINTS=\"p2 p3\" ;;"));
        assert!(s.contains("exec '/bin/rodnet' sweep --run-point '/d ir' $POINTS"));
        assert!(s.find("module load x") < s.find("set -eu"));
    }
}
