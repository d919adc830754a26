//! The `rodnet` command line (README, "Command line"): run, reproduce, bench, validate, schema.
//! Exit codes: 0 complete, 2 invalid input, 3 solved only part of the way, 1 anything else.

use crate::driver::{self, RunError};
use crate::results::StepOut;
use crate::scene::format::Steps;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "rodnet",
    version,
    about = "Static equilibria of elastic rod networks (Discrete Elastic Rods)"
)]
/// The parsed command line of `rodnet`.
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `rodnet` (each variant's doc is its `--help` text).
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Solve a scene and write DIR/results.json.
    Run {
        /// The scene file (JSON).
        scene: PathBuf,
        /// Output directory DIR (created; results.json, states/ with --states).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads for assembly (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// What is written and drawn besides results.json.
        #[command(flatten)]
        flags: RunFlags,
    },

    /// Reproduce the paper's figures from the shipped scenes.
    Reproduce {
        /// Output directory of REPORT.md, the figures and each scene's results.
        #[arg(long, default_value = "report")]
        out: PathBuf,
        /// Coarse meshes and few steps.
        #[arg(long)]
        quick: bool,
    },
    /// The stability studies: Fig. 3 as a stability diagram, Cases 1, 2, 4 under strong
    /// compression with their branches, the zeta = 0 Sadowsky assembly in Case 3
    /// (DIR/STABILITY.md, its figures, every run's results.json in DIR/runs/).
    Stability {
        /// Output directory.
        #[arg(long, default_value = "stability")]
        out: PathBuf,
        /// Which studies (comma-separated): fig3, cases, sadowsky, or all.
        #[arg(long, default_value = "all", value_delimiter = ',')]
        study: Vec<StudyArg>,
        /// Only these meshes (edges between joints; default 8 and 16).
        #[arg(long, value_delimiter = ',')]
        mesh: Vec<usize>,
        /// Do not trace the bifurcated branches.
        #[arg(long)]
        no_branches: bool,
        /// m = 4, steps of 0.05, no branches.
        #[arg(long)]
        quick: bool,
    },
    /// Speed against error.
    Bench {
        /// The Markdown file to write (its plot is written beside it).
        #[arg(long, default_value = "BENCHMARKS.md")]
        out: PathBuf,
        /// One repetition and smaller sizes.
        #[arg(long)]
        quick: bool,
    },
    /// Parse and check a scene without solving it.
    Validate {
        /// The scene file (JSON).
        scene: PathBuf,
    },
    /// Print the JSON Schema of the scene format.
    Schema,
    /// Parameter studies: run a sweep into DIR (resumable: a rerun runs only what is not
    /// finished), or look at one: --status, --collect, --plot; --run-point runs given points.
    Sweep(Box<SweepArgs>),
    /// The edge-layer study's section (EDGE_LAYERS.md and its figures) from a sweep's
    /// directory, e.g. of scenes/studies/edge-layers.json run locally or on Slurm.
    EdgeLayers {
        /// The sweep's output directory.
        dir: PathBuf,
        /// Where to write EDGE_LAYERS.md and the figures (default: DIR).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Rebuild DIR/results.json of a killed run from DIR/steps.jsonl (every step it
    /// finished); a finished run is left as it is.
    Recover {
        /// The run's output directory.
        dir: PathBuf,
    },
}

pub use crate::exit::{EXIT_INCOMPLETE, EXIT_INVALID, EXIT_OK, EXIT_OTHER};

/// Progress on stderr: a bar on a terminal, plain lines otherwise, nothing when quiet.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    plain: bool,
    /// The grid steps of each load stage.
    stages: Vec<usize>,
    steps: usize,
}

impl Progress {
    /// Progress over the grid steps of lambda of every stage, `stages` (none when `quiet`).
    pub fn new(stages: Vec<usize>, quiet: bool) -> Self {
        let steps = stages.iter().sum();
        if quiet {
            return Progress {
                bar: None,
                plain: false,
                stages,
                steps,
            };
        }
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(steps as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            Progress {
                bar: Some(bar),
                plain: false,
                stages,
                steps,
            }
        } else {
            Progress {
                bar: None,
                plain: true,
                stages,
                steps,
            }
        }
    }

    /// Report an accepted step: its grid index k (lambda = k/steps, rounded down
    /// for halved steps), lambda, height when defined and scaled residual.
    pub fn step(&self, so: &StepOut) {
        let before: usize = self.stages.iter().take(so.stage).sum();
        let count = self.stages.get(so.stage).copied().unwrap_or(0);
        let k = before as u64 + (so.lambda * count as f64 + 1e-9).floor() as u64;
        let h = so
            .height
            .map(|h| format!(" height {h:.6}"))
            .unwrap_or_default();
        let msg = format!("lambda {:.6}{h} residual {:.2e}", so.lambda, so.residual);
        if let Some(b) = &self.bar {
            b.set_position(k);
            b.set_message(msg);
        } else if self.plain {
            eprintln!("step {k}/{}: {msg}", self.steps);
        }
    }

    /// Clear the bar at the end of the run (plain lines stay).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The arguments of `rodnet sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep file (JSON: base, vary, combine).
    #[arg(required_unless_present_any = ["status", "collect", "plot", "run_point"])]
    pub sweep: Option<PathBuf>,
    /// Output directory DIR (points/<id>/, index.json, sweep.csv, sweep.jsonl).
    #[arg(long, required_unless_present_any = ["status", "collect", "plot", "run_point"])]
    pub out: Option<PathBuf>,
    /// Points run at once (default: the cores); each gets cores / jobs threads.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Threads of each point (default: cores / jobs).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
    /// Also rerun points that failed with a reason.
    #[arg(long)]
    pub retry: bool,
    /// Also rerun points whose results came from another rodnet version.
    #[arg(long)]
    pub rerun_stale: bool,
    /// Run only these points (ids or unique prefixes, comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Run only points whose scene has this value (PATH=VALUE, repeatable).
    #[arg(long = "where", value_name = "PATH=VALUE")]
    pub filters: Vec<String>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Print the counts of done, failed, unfinished and stale points of DIR.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["sweep", "collect", "plot", "run_point"])]
    pub status: Option<PathBuf>,
    /// Rebuild DIR/sweep.csv and sweep.jsonl from the points on disk.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["sweep", "plot", "run_point"])]
    pub collect: Option<PathBuf>,
    /// Draw a column against a varied value (DIR/plot-Y-vs-X.png and .svg).
    #[arg(long, value_name = "DIR", requires_all = ["x", "y"], conflicts_with_all = ["sweep", "run_point"])]
    pub plot: Option<PathBuf>,
    /// The varied path on the x axis of --plot.
    #[arg(long, value_name = "PATH")]
    pub x: Option<String>,
    /// The column (or varied path) on the y axis of --plot.
    #[arg(long, value_name = "COLUMN")]
    pub y: Option<String>,
    /// One line per value of these varied paths in --plot (comma-separated).
    #[arg(long, value_name = "PATH", value_delimiter = ',')]
    pub group: Vec<String>,
    /// Submit the points as Slurm job arrays instead of running them here (DIR must be
    /// on a file system the nodes share).
    #[arg(long)]
    pub slurm: bool,
    /// Slurm partition.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// Slurm time limit of each array task (HH:MM:SS).
    #[arg(long, requires = "slurm", value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// CPUs of each array task (also each point's threads).
    #[arg(long, requires = "slurm", value_parser = clap::value_parser!(u32).range(1..))]
    pub cpus_per_task: Option<u32>,
    /// Memory of each array task (as sbatch --mem takes it).
    #[arg(long, requires = "slurm")]
    pub mem: Option<String>,
    /// Slurm account.
    #[arg(long, requires = "slurm")]
    pub account: Option<String>,
    /// Slurm quality of service.
    #[arg(long, requires = "slurm")]
    pub qos: Option<String>,
    /// Points per array task.
    #[arg(long, requires = "slurm", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub chunk: u32,
    /// Shell lines at the top of the job script (e.g. module loads).
    #[arg(long, requires = "slurm", value_name = "LINES")]
    pub setup: Option<String>,
    /// Submit the arrays held (release them with `scontrol release JOBID`).
    #[arg(long, requires = "slurm")]
    pub hold: bool,
    /// Write the job scripts and manifests, submit nothing.
    #[arg(long, requires = "slurm")]
    pub dry_run: bool,
    /// Run these points of DIR (DIR ID...): what an array task runs.
    #[arg(long, value_name = "DIR ID", num_args = 2.., conflicts_with = "sweep")]
    pub run_point: Vec<String>,
}

/// Run `rodnet sweep`.
fn sweep_command(a: SweepArgs) -> i32 {
    use crate::sweep::command;
    let run = command::Run {
        jobs: a.jobs.map(|j| j as usize),
        threads: a.threads.map(|t| t as usize),
        quiet: a.quiet,
        slurm: a.slurm.then(|| crate::sweep::slurm::SlurmOptions {
            partition: a.partition.clone(),
            time: a.time.clone(),
            cpus_per_task: a.cpus_per_task,
            mem: a.mem.clone(),
            account: a.account.clone(),
            qos: a.qos.clone(),
            chunk: a.chunk as usize,
            setup: a.setup.clone(),
            hold: a.hold,
            dry_run: a.dry_run,
        }),
    };
    if let Some(dir) = &a.status {
        return command::status(dir);
    }
    if let Some(dir) = &a.collect {
        return command::collect_command(dir);
    }
    if let (Some(dir), Some(x), Some(y)) = (&a.plot, &a.x, &a.y) {
        return command::plot_command(dir, x, y, &a.group);
    }
    if let Some((dir, ids)) = a.run_point.split_first() {
        return command::run_points(Path::new(dir), ids, &run);
    }
    let (Some(file), Some(out)) = (&a.sweep, &a.out) else {
        eprintln!("sweep: give SWEEP.json --out DIR, or --status/--collect/--plot DIR");
        return EXIT_INVALID;
    };
    let sel = command::Selection {
        retry: a.retry,
        rerun_stale: a.rerun_stale,
        only: a.only,
        filters: a.filters,
    };
    command::sweep(file, out, &sel, &run)
}

/// A study of `rodnet stability --study`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyArg {
    /// Every study.
    All,
    /// Fig. 3 as a stability diagram.
    Fig3,
    /// Cases 1, 2, 4 under strong compression.
    Cases,
    /// The zeta = 0 Sadowsky assembly in Case 3.
    Sadowsky,
}

/// The options of `rodnet run` besides the scene, the directory and the threads.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct RunFlags {
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Also write every step's configuration as VTK PolyData.
    #[arg(long)]
    pub states: bool,
    /// Also solve with twice the mesh and extrapolate the force (every step)
    /// and the critical loads (every located critical point of the path).
    #[arg(long)]
    pub richardson: bool,
    /// Also write the K lowest load factors of the linear buckling analysis
    /// at the initial equilibrium (results.json `buckling`; the
    /// continuation, not this linear estimate, decides).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub buckling: Option<u32>,
    /// Also draw the bifurcation diagram, DIR/diagram.png and .svg (the measure or
    /// the force against lambda or the strain; stable solid, unstable dashed,
    /// critical points marked by kind).
    #[arg(long)]
    pub diagram: bool,
    /// Write a restartable checkpoint of every K-th step of each arc-length path and of
    /// every located critical point (DIR/states/*.state.json; continue one with the
    /// scene's `continuation.start_from`).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub checkpoints: Option<u32>,
    /// Print every solver iteration (its scaled residual) on stderr.
    #[arg(long)]
    pub log_iterations: bool,
}

/// Run one scene file into `out`; returns the exit code.
pub fn run_scene(scene_path: &Path, out: &Path, flags: &RunFlags) -> i32 {
    let RunFlags {
        quiet,
        states,
        richardson,
        buckling,
        diagram,
        checkpoints,
        log_iterations: _,
    } = *flags;
    let scene = match crate::scene::load(scene_path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return if e.io { EXIT_OTHER } else { EXIT_INVALID };
        }
    };
    // build first, so that an ill-posed scene writes nothing
    let pb = match driver::problem(&scene) {
        Ok(pb) => pb,
        Err(e) => {
            eprintln!("{}: {e}", scene_path.display());
            return EXIT_INVALID;
        }
    };
    let fine_scene = match richardson.then(|| driver::refined(&scene)).transpose() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{}: {e}", scene_path.display());
            return EXIT_INVALID;
        }
    };
    let progress = Progress::new(
        match &scene.continuation.steps {
            Steps::Count(n) => vec![*n; scene.stages()],
            Steps::PerStage(v) => v.clone(),
        },
        quiet,
    );
    let outputs = driver::Outputs {
        states,
        checkpoints: checkpoints.map(|k| k as usize),
    };
    let mut r = driver::solve_problem(&scene, pb, Some(out), outputs, |so| {
        progress.step(so);
        std::ops::ControlFlow::Continue(())
    });
    progress.finish();
    if let (Some(fine), Ok(res)) = (&fine_scene, r.as_mut()) {
        if !quiet {
            eprintln!("richardson: solving with the mesh doubled");
        }
        match driver::solve(fine, None, false, |_| {}) {
            Ok(f) => {
                driver::add_richardson(res, &f);
                if let Err(e) = crate::results::write_atomic(&out.join("results.json"), res) {
                    eprintln!("{}: {e}", out.display());
                    return EXIT_OTHER;
                }
            }
            Err(e) => eprintln!("richardson: {e}"),
        }
    }
    if let (Some(k), Ok(res)) = (buckling, r.as_mut()) {
        match driver::linear_buckling(&scene, k as usize) {
            Ok(factors) => {
                if !quiet {
                    let list: Vec<String> =
                        factors.iter().map(|f| format!("{:.6}", f.factor)).collect();
                    eprintln!(
                        "linear buckling: load factors {} (the linearized estimate; the path decides)",
                        list.join(", ")
                    );
                }
                res.buckling = factors;
                if let Err(e) = crate::results::write_atomic(&out.join("results.json"), res) {
                    eprintln!("{}: {e}", out.display());
                    return EXIT_OTHER;
                }
            }
            Err(e) => eprintln!("linear buckling: {e}"),
        }
    }
    if let (true, Ok(res)) = (diagram, &r) {
        if let Err(e) = crate::report::diagram::write(out, res) {
            eprintln!("{}: diagram: {e}", out.display());
            return EXIT_OTHER;
        }
    }
    if let (Ok(res), false) = (&r, quiet) {
        if let Some(w) = res.warnings.first() {
            let steps: std::collections::BTreeSet<usize> =
                res.warnings.iter().map(|w| w.step).collect();
            eprintln!(
                "{}: warning: rods closer than their thickness at {} step(s), first at step {} ({} and {}, distance {:.3e}); no contact is modelled: see `warnings` in results.json",
                scene_path.display(),
                steps.len(),
                w.step,
                w.rods[0],
                w.rods[1],
                w.distance
            );
        }
    }
    match r {
        Ok(res) if res.status == "complete" => EXIT_OK,
        Ok(res) => {
            if !quiet {
                eprintln!(
                    "{}: incomplete: {}",
                    scene_path.display(),
                    res.failure.as_deref().unwrap_or("")
                );
            }
            EXIT_INCOMPLETE
        }
        Err(RunError::Invalid(e)) => {
            eprintln!("{}: {e}", scene_path.display());
            EXIT_INVALID
        }
        Err(RunError::Io(e)) => {
            eprintln!("{}: {e}", out.display());
            EXIT_OTHER
        }
    }
}

/// Run a parsed command line; returns the exit code ([`crate::exit`]).
pub fn main_with(cli: Cli) -> i32 {
    match cli.command {
        Command::Run {
            scene,
            out,
            threads,
            flags,
        } => {
            if let Some(n) = threads {
                if n == 0 {
                    eprintln!("--threads: expected at least 1");
                    return EXIT_INVALID;
                }
                let _ = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build_global();
            }
            // SIGINT/SIGTERM: stop within the current solver iteration, keep the
            // steps solved before it (exit 3)
            let _ = ctrlc::set_handler(crate::control::interrupt);
            crate::control::set_log_iterations(flags.log_iterations);
            run_scene(&scene, &out, &flags)
        }
        Command::Validate { scene } => match crate::scene::load(&scene).and_then(|s| {
            driver::problem(&s)
                .map(|_| ())
                .map_err(|error| crate::scene::InputError {
                    file: scene.display().to_string(),
                    error,
                    io: false,
                })
        }) {
            Ok(()) => {
                println!("{}: valid", scene.display());
                EXIT_OK
            }
            Err(e) => {
                eprintln!("{e}");
                if e.io {
                    EXIT_OTHER
                } else {
                    EXIT_INVALID
                }
            }
        },
        Command::Schema => {
            let schema = schemars::schema_for!(crate::scene::Scene);
            match serde_json::to_string_pretty(&schema) {
                Ok(s) => {
                    println!("{s}");
                    EXIT_OK
                }
                Err(e) => {
                    eprintln!("{e}");
                    EXIT_OTHER
                }
            }
        }
        Command::Reproduce { out, quick } => crate::report::reproduce(&out, quick),
        Command::Stability {
            out,
            study,
            mesh,
            no_branches,
            quick,
        } => {
            use crate::report::stability::{self, Settings, Study};
            let mut settings = if quick {
                Settings::quick()
            } else {
                Settings::full()
            };
            if mesh.contains(&0) {
                eprintln!("--mesh: expected at least 1 edge between joints");
                return EXIT_INVALID;
            }
            if !mesh.is_empty() {
                settings.meshes = mesh;
            }
            settings.branches &= !no_branches;
            let mut studies = Vec::new();
            for s in study {
                let add: &[Study] = match s {
                    StudyArg::All => &[Study::Fig3, Study::Cases, Study::Sadowsky],
                    StudyArg::Fig3 => &[Study::Fig3],
                    StudyArg::Cases => &[Study::Cases],
                    StudyArg::Sadowsky => &[Study::Sadowsky],
                };
                for a in add {
                    if !studies.contains(a) {
                        studies.push(*a);
                    }
                }
            }
            match stability::run(&out, &studies, &settings) {
                Ok(_) => {
                    eprintln!("wrote {}", out.join("STABILITY.md").display());
                    EXIT_OK
                }
                Err(e) => {
                    eprintln!("stability: {e}");
                    EXIT_OTHER
                }
            }
        }
        Command::Bench { out, quick } => crate::report::bench(&out, quick),
        Command::Sweep(a) => sweep_command(*a),
        Command::EdgeLayers { dir, out } => {
            let out = out.unwrap_or_else(|| dir.clone());
            let written = std::fs::create_dir_all(&out)
                .map_err(|e| format!("{}: {e}", out.display()))
                .and_then(|_| crate::report::edge_layers::section(&dir, &out))
                .and_then(|md| {
                    let p = out.join("EDGE_LAYERS.md");
                    std::fs::write(&p, md).map_err(|e| format!("{}: {e}", p.display()))?;
                    Ok(p)
                });
            match written {
                Ok(p) => {
                    eprintln!("wrote {}", p.display());
                    EXIT_OK
                }
                Err(e) => {
                    eprintln!("edge-layers: {e}");
                    EXIT_OTHER
                }
            }
        }
        Command::Recover { dir } => match crate::results::recover(&dir) {
            Ok(r) if r.finished => {
                eprintln!(
                    "{}: the run finished; results.json is complete as it is",
                    dir.display()
                );
                EXIT_OK
            }
            Ok(r) => {
                eprintln!(
                    "{}: results.json rebuilt from steps.jsonl: {} steps (it had {}){}",
                    dir.display(),
                    r.primary.1,
                    r.primary.0,
                    if r.partial_branches > 0 {
                        format!(", {} unfinished branch(es) added", r.partial_branches)
                    } else {
                        String::new()
                    }
                );
                EXIT_OK
            }
            Err(e) => {
                eprintln!("recover: {e}");
                EXIT_OTHER
            }
        },
    }
}
