//! The local executor: a sweep's points as `rodnet run` child processes, `jobs`
//! at a time, each with `threads` assembly threads (jobs x threads <= cores).
//!
//! Each child runs `rodnet run DIR/points/<id>/scene.json --out DIR/points/<id>
//! --threads T`, its stderr (a plain line per step, warnings, why it stopped) in
//! DIR/points/<id>/log.txt. The children
//! are in a process group of their own (a Ctrl-C at the terminal reaches only
//! the executor) and are killed by the kernel if the executor dies, however it
//! dies (Linux's parent-death signal, SIGKILL): no point process outlives it.
//!
//! The first SIGINT/SIGTERM stops launching points and waits for the running
//! ones to finish; a second one passes SIGINT on to them (each stops within a
//! solver iteration and keeps its finished steps; those points count as
//! unfinished and run again next time). Either way DIR stays resumable.

use super::status::{self, State};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Signals received by the executor (set by its handler).
static SIGNALS: AtomicUsize = AtomicUsize::new(0);

/// Count a SIGINT/SIGTERM (the executor's signal handler).
pub fn signal() {
    SIGNALS.fetch_add(1, Ordering::SeqCst);
}

/// How to run the points.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Points at once.
    pub jobs: usize,
    /// Assembly threads of each point.
    pub threads: usize,
    /// No progress output.
    pub quiet: bool,
    /// The rodnet executable the points run with.
    pub exe: PathBuf,
}

impl Settings {
    /// `jobs` points at once (default: the cores), each with `threads` threads (default
    /// cores / jobs, at least 1).
    pub fn new(
        jobs: Option<usize>,
        threads: Option<usize>,
        quiet: bool,
    ) -> Result<Settings, String> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = jobs.unwrap_or(cores).max(1);
        Ok(Settings {
            jobs,
            threads: threads.unwrap_or(cores / jobs).max(1),
            quiet,
            exe: std::env::current_exe().map_err(|e| format!("the rodnet executable: {e}"))?,
        })
    }
}

/// What a run of the executor did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Points that finished complete.
    pub done: usize,
    /// Points that finished incomplete with a reason.
    pub failed: usize,
    /// Points not run or stopped (a signal, or a child that died).
    pub unfinished: usize,
    /// The executor was asked to stop.
    pub interrupted: bool,
}

/// Spawn one point's `rodnet run` in its own process group, killed with its parent.
fn spawn(dir: &Path, id: &str, s: &Settings) -> std::io::Result<std::process::Child> {
    use std::os::unix::process::CommandExt;
    let pdir = status::point_dir(dir, id);
    // a point that is run again starts from nothing: no stale results or log
    for f in ["results.json", "steps.jsonl"] {
        match std::fs::remove_file(pdir.join(f)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    let log = std::fs::File::create(pdir.join("log.txt"))?;
    let parent = std::process::id() as libc::pid_t;
    let mut cmd = std::process::Command::new(&s.exe);
    cmd.arg("run")
        .arg(pdir.join("scene.json"))
        .arg("--out")
        .arg(&pdir)
        .arg("--threads")
        .arg(s.threads.to_string())
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(log);
    // SAFETY: between fork and exec only async-signal-safe calls (setpgid, prctl,
    // getppid, _exit), no allocation.
    unsafe {
        cmd.pre_exec(move || {
            libc::setpgid(0, 0);
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // the executor may have died before the prctl took effect
            if libc::getppid() != parent {
                libc::_exit(137);
            }
            Ok(())
        });
    }
    cmd.spawn()
}

/// Progress on stderr: a bar on a terminal, a line per point otherwise, none when quiet.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    plain: bool,
    total: usize,
}

impl Progress {
    fn new(total: usize, quiet: bool) -> Progress {
        use std::io::IsTerminal;
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} points, {msg}, {eta} left",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Progress {
            bar,
            plain: !quiet && !terminal,
            total,
        }
    }

    fn point(&self, sum: &Summary, id: &str, state: State, seconds: f64) {
        let msg = format!("{} failed, {} unfinished", sum.failed, sum.unfinished);
        let finished = sum.done + sum.failed + sum.unfinished;
        if let Some(b) = &self.bar {
            b.set_position(finished as u64);
            b.set_message(msg);
        } else if self.plain {
            let what = match state {
                State::Done => "complete",
                State::Failed => "failed",
                State::Unfinished => "unfinished",
            };
            eprintln!(
                "point {finished}/{}: {} {what} ({seconds:.2} s; {msg})",
                self.total,
                &id[..12.min(id.len())]
            );
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Run the points `ids` of the sweep in `dir` (their scene.json already written).
pub fn run(dir: &Path, ids: &[String], s: &Settings) -> std::io::Result<Summary> {
    let progress = Progress::new(ids.len(), s.quiet);
    let mut sum = Summary::default();
    let mut queue = ids.iter();
    let (tx, rx) = mpsc::channel::<(String, f64)>();
    // pid of each running point
    let mut running: HashMap<String, u32> = HashMap::new();
    let mut forwarded = false;
    let mut ended: Vec<(String, f64)> = vec![];
    let mut first_error = None;
    loop {
        let signals = SIGNALS.load(Ordering::SeqCst);
        sum.interrupted |= signals > 0;
        while signals == 0 && running.len() < s.jobs && first_error.is_none() {
            let Some(id) = queue.next() else { break };
            match spawn(dir, id, s) {
                Ok(mut child) => {
                    running.insert(id.clone(), child.id());
                    let tx = tx.clone();
                    let id = id.clone();
                    let t0 = Instant::now();
                    // the waiting happens elsewhere; the spawning thread (this one)
                    // lives as long as the executor, as the parent-death signal needs
                    std::thread::spawn(move || {
                        let _ = child.wait();
                        let _ = tx.send((id, t0.elapsed().as_secs_f64()));
                    });
                }
                Err(e) => first_error = Some(e),
            }
        }
        if signals >= 2 && !forwarded {
            for pid in running.values() {
                // SAFETY: kill(2) with a pid of a child not yet reaped
                unsafe {
                    libc::kill(*pid as libc::pid_t, libc::SIGINT);
                }
            }
            forwarded = true;
        }
        // the points that ended are read after their successors were launched
        for (id, seconds) in ended.drain(..) {
            let state = status::read(dir, &id).state;
            match state {
                State::Done => sum.done += 1,
                State::Failed => sum.failed += 1,
                State::Unfinished => sum.unfinished += 1,
            }
            progress.point(&sum, &id, state, seconds);
        }
        if running.is_empty() {
            break;
        }
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(first) => {
                ended.push(first);
                ended.extend(rx.try_iter());
                for (id, _) in &ended {
                    running.remove(id);
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    progress.finish();
    sum.unfinished += queue.count();
    match first_error {
        Some(e) => Err(e),
        None => Ok(sum),
    }
}
