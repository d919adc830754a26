//! Solving a scene end to end: build the structure, run the continuation,
//! log every accepted step (DIR/steps.jsonl) and keep results.json current.

use crate::checkpoint::{Checkpoint, Site};
use crate::continuation::{
    self, ContinuationOptions, CriticalMode, Imperfection, Method, OnSaddle, Predictor,
};
use crate::evaluation::System;
use crate::measure::Measure;
use crate::results::{self, CriticalOut, Drive, Results, Statistics, StepOut};
use crate::scene::format::{
    BranchModeDef, ContinuationMethodDef, CriticalPointsDef, MethodDef, OnSaddleDef, PredictorDef,
    SolverDef, Steps, SymmetryDef,
};
use crate::scene::{Scene, SceneError};
use crate::solver::{Mode, NewtonOptions};
use crate::structure::{State, Structure};
use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

/// A scene made discrete: structure, initial state, and what lambda drives.
pub struct Problem {
    /// The discrete network (points, edges, bodies, stencils, constraints, DOF map).
    pub structure: Structure,
    /// The initial state at lambda = 0, as built from the scene's geometry (rods built curved
    /// but naturally straight are not in equilibrium there: the continuation first
    /// equilibrates it).
    pub state: State,
    /// How lambda maps to a height (an assembly) or not (explicit rods).
    pub drive: Drive,
    /// The scene's `continuation.measure`, resolved on the structure.
    pub measure: Option<Measure>,
    /// The checkpoint the scene's `continuation.start_from` names, checked against it.
    pub start: Option<Checkpoint>,
    /// An assembly's number of pairs of rods (the order of its rotation symmetry).
    pub pairs: Option<usize>,
}

/// What a solve writes to its directory besides results.json.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outputs {
    /// Every accepted step's configuration as VTK (DIR/states/step_NNNN.vtp) and each
    /// critical point's null vector (critical_NN.vtp).
    pub states: bool,
    /// A checkpoint every K accepted steps of each arc-length path and at every located
    /// critical point (`checkpoint`: DIR/states/*.state.json).
    pub checkpoints: Option<usize>,
}

/// Why a solve returned no results.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene's structure could not be built (`rodnet run` exits with 2): the message
    /// names the JSON path.
    #[error("{0}")]
    Invalid(SceneError),
    /// results.json or a state file could not be written (exit 1); the steps written before
    /// stay in the file.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// The discrete problem of a scene.
pub fn problem(scene: &Scene) -> Result<Problem, SceneError> {
    let (structure, state) = crate::scene::build::structure(scene)?;
    let drive = match &scene.assembly {
        Some(a) => Drive::Height {
            h0: a.height,
            h1: crate::scene::assembly::target_height(a, &scene.continuation),
        },
        None => Drive::Rods,
    };
    let measure = scene
        .continuation
        .measure
        .as_ref()
        .map(|m| Measure::new(m, &structure, &state))
        .transpose()?;
    let start = Checkpoint::read_for(scene, &structure, &state)?;
    Ok(Problem {
        structure,
        state,
        drive,
        measure,
        start,
        pairs: scene.assembly.as_ref().map(|a| a.pairs),
    })
}

/// Continuation options from the scene's `continuation` and `solver` blocks.
pub fn options(scene: &Scene) -> ContinuationOptions {
    let counts = match &scene.continuation.steps {
        Steps::Count(n) => vec![*n],
        Steps::PerStage(v) => v.clone(),
    };
    let c = &scene.continuation;
    let arclength =
        (c.method == Some(ContinuationMethodDef::Arclength)).then(|| arclength_options(scene));
    let locate_by_default = arclength.is_some() || branching(scene).is_some();
    let critical = match c.critical_points {
        Some(CriticalPointsDef::Off) => CriticalMode::Off,
        Some(CriticalPointsDef::Report) => CriticalMode::Report,
        Some(CriticalPointsDef::Locate) => CriticalMode::Locate,
        None if locate_by_default => CriticalMode::Locate,
        None => CriticalMode::Report,
    };
    ContinuationOptions {
        later_stages: counts[1..].to_vec(),
        imperfection: scene.imperfection.as_ref().map(|i| Imperfection {
            mode: i.mode,
            amplitude: i.amplitude,
        }),
        arclength,
        critical,
        critical_tolerance: c.critical_tolerance.unwrap_or(1e-8),
        ..solver_options(&scene.solver, counts[0])
    }
}

/// The arc-length options of the scene's `continuation` (the path's with
/// `"method": "arclength"`, the branches' with `branches`).
fn arclength_options(scene: &Scene) -> continuation::ArclengthOptions {
    let c = &scene.continuation;
    let first = match &c.steps {
        Steps::Count(n) => *n,
        Steps::PerStage(v) => v[0],
    };
    continuation::ArclengthOptions {
        first_step: 1.0 / first as f64,
        min_step: c.min_step.unwrap_or(1e-6),
        max_step: c.max_step.unwrap_or(0.1),
        max_steps: c.max_steps.unwrap_or(2000),
        target_iterations: c.target_iterations.unwrap_or(4),
        lambda_min: c.lambda_min.unwrap_or(-0.5),
        lambda_max: c.lambda_max.unwrap_or(1.0),
        height: scene
            .assembly
            .as_ref()
            .map(|a| continuation::arclength::HeightLimits {
                h0: a.height,
                h1: crate::scene::assembly::target_height(a, c),
                length: a.length,
            }),
    }
}

/// Continuation options of `steps` equal steps with the settings of a scene's
/// `solver` block: for structures built in code, `SolverDef::default()` (the
/// scene format's defaults) with the fields to change, e.g.
/// `SolverDef { on_saddle: OnSaddleDef::Leave, ..Default::default() }`.
pub fn solver_options(sv: &SolverDef, steps: usize) -> ContinuationOptions {
    ContinuationOptions {
        steps,
        later_stages: vec![],
        newton: NewtonOptions {
            tolerance: sv.tolerance,
            max_iterations: sv.max_iterations,
            reuse_factorization: true,
            phase: Vec::new(),
        },
        on_saddle: match sv.on_saddle {
            OnSaddleDef::Stay => OnSaddle::Stay,
            OnSaddleDef::Leave => OnSaddle::Leave,
        },
        predictor: match sv.predictor {
            PredictorDef::Secant => Predictor::Secant,
            PredictorDef::None => Predictor::None,
        },
        min_eigenvalue: sv.min_eigenvalue,
        max_halvings: 10,
        method: match sv.method {
            MethodDef::Newton => Method::Newton,
            MethodDef::Lbfgs => Method::Lbfgs,
        },
        imperfection: None,
        arclength: None,
        critical: continuation::CriticalMode::Report,
        critical_tolerance: 1e-8,
    }
}

/// Solve a scene; `out` (a directory) receives results.json after every step;
/// `observer` sees each accepted step (for progress display).
/// `states`: also write every accepted step's configuration as VTK (DIR/states/).
pub fn solve(
    scene: &Scene,
    out: Option<&Path>,
    states: bool,
    mut observer: impl FnMut(&StepOut),
) -> Result<Results, RunError> {
    let pb = problem(scene).map_err(RunError::Invalid)?;
    let outputs = Outputs {
        states,
        checkpoints: None,
    };
    solve_problem(scene, pb, out, outputs, |so| {
        observer(so);
        ControlFlow::Continue(())
    })
}

/// Solve the problem built from `scene` (by [`problem`]); as [`solve`], but the
/// observer may stop the continuation after any accepted step by returning
/// `ControlFlow::Break(())`: the steps so far are kept, the status is
/// `incomplete` and the failure "interrupted".
pub fn solve_problem(
    scene: &Scene,
    pb: Problem,
    out: Option<&Path>,
    outputs: Outputs,
    mut observer: impl FnMut(&StepOut) -> ControlFlow<()>,
) -> Result<Results, RunError> {
    let t0 = Instant::now();
    let s = &pb.structure;
    let opts = options(scene);
    let mut sys = System::new(s);
    if scene.solver.symmetry == SymmetryDef::Ignore {
        sys.cell = None;
    }
    let mut results = Results {
        status: "incomplete",
        failure: Some("in progress".into()),
        rodnet_version: results::VERSION,
        scene: scene.clone(),
        rod_count: s.rods.len(),
        length: s.reference_length,
        reference_stiffness: s.reference_stiffness,
        steps: vec![],
        final_state: results::final_out(s, &pb.state, &[], &[], &[]),
        statistics: Statistics {
            unknowns: sys.n_unknowns(),
            constraints: s.constraints.len(),
            ..Default::default()
        },
        warnings: vec![],
        buckling: vec![],
        critical_points: vec![],
        branches: vec![],
    };
    let thickness = rod_thickness(scene, s.rods.len());
    let (mut file, log) = match out {
        Some(dir) => {
            std::fs::create_dir_all(dir)?;
            let log = results::StepLog::create(dir)?;
            let mut f = results::ResultsFile::new(dir.join("results.json"));
            // a valid file from the start: no step yet, in progress
            f.write(&mut results)?;
            (Some(f), Some(log))
        }
        None => (None, None),
    };
    let mut io_error: Option<std::io::Error> = None;
    // the last accepted step's reactions, for the final state
    let mut last_reactions = None;
    let states = outputs.states;
    let sizes = crate::checkpoint::sizes(&sys);
    let checkpoint_dir = out.zip(outputs.checkpoints);
    let on_step = |st: &State, rec: &continuation::StepRecord, _: &[continuation::StepRecord]| {
        let mut so = results::step_out(s, st, pb.drive, rec);
        so.measure = pb.measure.as_ref().map(|m| m.value(st));
        let go_on = observer(&so).is_continue();
        results.steps.push(so);
        for c in crate::proximity::near_contacts(s, st, &thickness) {
            results.warnings.push(results::Warning {
                step: results.steps.len(),
                rods: c.rods.map(|r| s.rods[r].name.clone()),
                s: c.s,
                distance: c.distance,
            });
        }
        results.statistics.seconds = t0.elapsed().as_secs_f64();
        last_reactions = Some((
            rec.end_forces.clone(),
            rec.joint_reactions.clone(),
            rec.internal_forces.clone(),
        ));
        if let (Some(dir), Some(f), Some(log)) = (out, file.as_mut(), log.as_ref()) {
            let step = results.steps.len();
            // every step to the log at once; results.json when due, with that step's
            // final state (without the internal forces and moments: the last write has them)
            let written = log
                .append(0, &results.steps[step - 1])
                .and_then(|_| {
                    if !f.due(step) {
                        return Ok(());
                    }
                    results.final_state =
                        results::final_out(s, st, &rec.end_forces, &rec.joint_reactions, &[]);
                    results.final_state.step = step;
                    f.write(&mut results)
                })
                .and_then(|_| {
                    if states {
                        crate::vtk::write_step(dir, step, s, st)
                    } else {
                        Ok(())
                    }
                })
                .and_then(|_| {
                    let site = Site::Step { branch: 0, step };
                    write_checkpoint(checkpoint_dir, sizes, scene, site, st, rec)
                });
            if let Err(e) = written {
                io_error = Some(e);
                return false;
            }
        }
        go_on && !crate::control::interrupted()
    };
    let outcome = match (&pb.start, &opts.arclength) {
        (Some(c), Some(arc)) => {
            let Some(start) = c.start(&sys) else {
                return Err(RunError::Invalid(SceneError::new(
                    "continuation.start_from",
                    "the checkpoint's unknowns do not match this structure's",
                )));
            };
            continuation::arclength::trace(&mut sys, start, &opts, arc, on_step)
        }
        _ => continuation::run(&mut sys, pb.state.clone(), &opts, on_step),
    };
    if let Some(e) = io_error {
        return Err(RunError::Io(e));
    }
    if let Some((end_forces, joint_reactions, internal)) = &last_reactions {
        results.final_state =
            results::final_out(s, &outcome.state, end_forces, joint_reactions, internal);
        results.final_state.step = results.steps.len();
    }
    results.critical_points = critical_out(&pb, 0, 0, &outcome.critical_points);
    if let (Some(dir), true) = (out, states) {
        write_critical_states(dir, s, 0, &outcome.critical_points)?;
    }
    write_critical_checkpoints(checkpoint_dir, sizes, scene, 0, 0, &outcome)?;
    if let Some((branching, arc)) = branching(scene) {
        if !crate::control::interrupted() {
            trace_branches(
                &mut sys,
                &pb,
                &outcome,
                &opts,
                &arc,
                branching,
                &mut results,
                file.as_mut(),
                &BranchOutputs {
                    log: log.as_ref(),
                    states: out.filter(|_| states),
                    checkpoints: checkpoint_dir,
                    scene,
                    sizes,
                },
            )?;
        }
    }
    results.statistics.symbolic_factorizations = outcome.symbolic_factorizations;
    results.statistics.numeric_factorizations = sys.numeric_factorizations();
    results.statistics.seconds = t0.elapsed().as_secs_f64();
    match outcome.failure {
        None => {
            results.status = "complete";
            results.failure = None;
        }
        Some(f) => {
            results.status = "incomplete";
            results.failure = Some(f.to_string());
        }
    }
    if let Some(f) = file.as_mut() {
        f.finish(&mut results)?;
    }
    Ok(results)
}

/// Each located critical point's state and null vector as DIR/states/critical_NN.vtp,
/// NN its id (`first` the id of the first of `points`).
fn write_critical_states(
    dir: &Path,
    s: &Structure,
    first: usize,
    points: &[continuation::CriticalPoint],
) -> std::io::Result<()> {
    for (i, c) in points.iter().enumerate() {
        if let Some(l) = &c.located {
            crate::vtk::write_critical(dir, first + i, s, &l.state, &l.null_vector)?;
        }
    }
    Ok(())
}

/// The scene's branch switching, with the arc-length options of its branches.
pub fn branching(
    scene: &Scene,
) -> Option<(continuation::BranchOptions, continuation::ArclengthOptions)> {
    let c = &scene.continuation;
    let b = c.branches.as_ref()?;
    (b.mode == BranchModeDef::Switch).then(|| {
        (
            continuation::BranchOptions {
                depth: b.depth.max(0) as usize,
                max: b.max.max(1) as usize,
            },
            arclength_options(scene),
        )
    })
}

/// Trace the bifurcated branches of the primary `outcome` into `results.branches`
/// (and their critical points into `results.critical_points`), rewriting results.json
/// after each branch; `states`: the directory of the critical points' .vtp files.
#[allow(clippy::too_many_arguments)]
fn trace_branches(
    sys: &mut System,
    pb: &Problem,
    outcome: &continuation::Outcome,
    opts: &ContinuationOptions,
    arc: &continuation::ArclengthOptions,
    branching: continuation::BranchOptions,
    results: &mut Results,
    mut file: Option<&mut results::ResultsFile>,
    outputs: &BranchOutputs,
) -> Result<(), RunError> {
    let states = outputs.states;
    let s = &pb.structure;
    // the id of the first critical point of each branch (0: the primary path)
    let mut first_point: Vec<usize> = vec![0];
    let steps: std::cell::RefCell<Vec<StepOut>> = Default::default();
    let checkpoint_error: std::cell::RefCell<Option<std::io::Error>> = Default::default();
    let mut io_error: Option<std::io::Error> = None;
    continuation::branches::trace_branches(
        sys,
        outcome,
        opts,
        arc,
        branching,
        |id, st, rec| {
            let mut so = results::step_out(s, st, pb.drive, rec);
            so.measure = pb.measure.as_ref().map(|m| m.value(st));
            let step = {
                let mut v = steps.borrow_mut();
                v.push(so);
                v.len()
            };
            let site = Site::Step { branch: id, step };
            let o = outputs;
            let logged = match o.log {
                Some(log) => log.append(id, &steps.borrow()[step - 1]),
                None => Ok(()),
            };
            if let Err(e) = logged
                .and_then(|_| write_checkpoint(o.checkpoints, o.sizes, o.scene, site, st, rec))
            {
                checkpoint_error.borrow_mut().get_or_insert(e);
                return false;
            }
            !crate::control::interrupted()
        },
        |b| {
            let first = results.critical_points.len();
            first_point.push(first);
            results.critical_points.extend(critical_out(
                pb,
                b.id,
                first,
                &b.outcome.critical_points,
            ));
            let last = b.outcome.steps.last();
            let branch_steps = steps.take();
            let mut final_state = match last {
                Some(rec) => results::final_out(
                    s,
                    &b.outcome.state,
                    &rec.end_forces,
                    &rec.joint_reactions,
                    &rec.internal_forces,
                ),
                None => results::final_out(s, &b.outcome.state, &[], &[], &[]),
            };
            final_state.step = branch_steps.len();
            results.branches.push(results::BranchOut {
                id: b.id,
                parent: b.parent,
                from_critical_point: first_point[b.parent] + b.from_critical_point,
                sign: b.sign,
                multiplicity: b.multiplicity,
                representative: b.multiplicity > 1,
                depth: b.depth,
                status: match &b.outcome.failure {
                    None => "complete",
                    Some(continuation::Failure::Closed { .. }) => "closed",
                    Some(_) => "incomplete",
                },
                both_signs: b.both_signs,
                covers: b
                    .covers
                    .iter()
                    .map(|&(k, s)| (first_point[b.parent] + k, s))
                    .collect(),
                failure: b.outcome.failure.as_ref().map(|f| f.to_string()),
                steps: branch_steps,
                final_state,
            });
            let o = outputs;
            let written = states
                .map(|dir| write_critical_states(dir, s, first, &b.outcome.critical_points))
                .transpose()
                .and_then(|_| {
                    write_critical_checkpoints(
                        o.checkpoints,
                        o.sizes,
                        o.scene,
                        b.id,
                        first,
                        &b.outcome,
                    )
                })
                .and_then(|_| file.as_mut().map(|f| f.write(results)).transpose());
            if let Err(e) = written {
                io_error.get_or_insert(e);
            }
        },
    );
    match io_error.or(checkpoint_error.take()) {
        Some(e) => Err(RunError::Io(e)),
        None => Ok(()),
    }
}

/// What the branches write besides results.json.
struct BranchOutputs<'a> {
    /// DIR/steps.jsonl, which every branch step is appended to.
    log: Option<&'a results::StepLog>,
    /// The directory of the critical points' .vtp files (`--states`).
    states: Option<&'a Path>,
    /// The directory and interval of the checkpoints (`--checkpoints K`).
    checkpoints: Option<(&'a Path, usize)>,
    /// The scene (the checkpoints' fingerprint).
    scene: &'a Scene,
    /// The structure's sizes (`checkpoint::sizes`).
    sizes: [usize; 5],
}

/// Write the checkpoint of an accepted arc-length step (`site`) when the run
/// writes checkpoints every K steps and the step is a multiple of K.
fn write_checkpoint(
    checkpoints: Option<(&Path, usize)>,
    sizes: [usize; 5],
    scene: &Scene,
    site: Site,
    st: &State,
    rec: &continuation::StepRecord,
) -> std::io::Result<()> {
    let (Some((dir, every)), Some(path), Site::Step { step, .. }) = (checkpoints, &rec.path, site)
    else {
        return Ok(());
    };
    if step % every != 0 {
        return Ok(());
    }
    let c = Checkpoint::new(
        sizes,
        scene,
        site,
        st,
        path,
        rec.arclength.unwrap_or(0.0),
        Some(rec.negative_eigenvalues),
    );
    c.write(dir, site)
}

/// Write a checkpoint at each located critical point of the path `branch`
/// (its direction the path's secant there; `first` the id of its first point).
fn write_critical_checkpoints(
    checkpoints: Option<(&Path, usize)>,
    sizes: [usize; 5],
    scene: &Scene,
    branch: usize,
    first: usize,
    outcome: &continuation::Outcome,
) -> std::io::Result<()> {
    let Some((dir, _)) = checkpoints else {
        return Ok(());
    };
    for (i, c) in outcome.critical_points.iter().enumerate() {
        let Some(l) = &c.located else { continue };
        let before = c.step.checked_sub(1).map(|k| &outcome.steps[k]);
        let next = continuation::PathPoint {
            tangent: l.path_direction.clone(),
            next_step: l.step_length,
            zero: l.persistent_modes.clone(),
        };
        let arclength = before.and_then(|r| r.arclength).unwrap_or(0.0);
        let site = Site::Critical {
            branch,
            id: first + i,
        };
        Checkpoint::new(sizes, scene, site, &l.state, &next, arclength, None).write(dir, site)?;
    }
    Ok(())
}

/// results.json's `critical_points` of branch `branch` from the continuation's;
/// `first` is the id of the first.
fn critical_out(
    pb: &Problem,
    branch: usize,
    first: usize,
    points: &[continuation::CriticalPoint],
) -> Vec<CriticalOut> {
    points
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let at = c.located.as_ref().map(|l| {
                let so = results::step_out(&pb.structure, &l.state, pb.drive, &l.record);
                (l, so)
            });
            CriticalOut {
                id: first + i,
                branch,
                step: c.step + 1,
                lambda: at.as_ref().map(|(l, _)| l.lambda),
                lambda_before: c.lambda_before,
                lambda_after: c.lambda_after,
                kind: at.as_ref().map(|(l, _)| l.kind),
                multiplicity: at.as_ref().map(|(l, _)| l.multiplicity),
                negative_eigenvalues_before: c.negative_before,
                negative_eigenvalues_after: c.negative_after,
                force: at.as_ref().and_then(|(_, so)| so.force),
                measure: at
                    .as_ref()
                    .and_then(|(l, _)| pb.measure.as_ref().map(|m| m.value(&l.state))),
                height: at.as_ref().and_then(|(_, so)| so.height),
                energy: at.as_ref().map(|(_, so)| so.energy),
                eigenvalue: at.as_ref().map(|(l, _)| l.eigenvalue),
                load_cosine: at.as_ref().map(|(l, _)| l.load_cosine),
                factorizations: at.as_ref().map(|(l, _)| l.factorizations),
                mode: at.as_ref().and_then(|(l, _)| {
                    let pairs = pb.pairs?;
                    Some(crate::mode_shape::mode_shape(
                        &pb.structure,
                        &l.state,
                        &l.null_vector,
                        pairs,
                    ))
                }),
                lambda_extrapolated: None,
                lambda_error_estimate: None,
            }
        })
        .collect()
}

/// Each of the `n` rods' thickness for the proximity warning (its material's
/// `thickness`; an assembly's rods all have the model's).
fn rod_thickness(scene: &Scene, n: usize) -> Vec<Option<f64>> {
    match &scene.rods {
        Some(rods) => rods
            .iter()
            .map(|r| crate::scene::material::rod_material(scene, r).thickness)
            .collect(),
        None => {
            let t = scene
                .model
                .as_ref()
                .and_then(|m| crate::scene::material::material(m).thickness);
            vec![t; n]
        }
    }
}

/// The linear buckling analysis of a scene (`rodnet run --buckling K`): its
/// initial state brought to equilibrium at lambda = 0 (Newton), then the
/// `count` lowest load factors of `continuation::linear_buckling`.
pub fn linear_buckling(
    scene: &Scene,
    count: usize,
) -> Result<Vec<crate::results::BucklingOut>, String> {
    let pb = problem(scene).map_err(|e| e.to_string())?;
    let mut sys = System::new(&pb.structure);
    let opts = options(scene);
    let (st, rep) = sys.solve(pb.state.clone(), &opts.newton, Mode::Equilibrium);
    if !rep.converged {
        return Err("the initial state does not reach equilibrium at lambda = 0".into());
    }
    let factors = continuation::linear_buckling::linear_buckling(&mut sys, &st, count)
        .map_err(|e| e.to_string())?;
    Ok(factors
        .iter()
        .enumerate()
        .map(|(i, f)| crate::results::BucklingOut {
            factor: f.factor,
            mode: i + 1,
        })
        .collect())
}

/// The scene with every mesh size doubled (Richardson extrapolation), or why not.
pub fn refined(scene: &Scene) -> Result<Scene, SceneError> {
    let mut s = scene.clone();
    if let Some(rods) = &s.rods {
        if rods
            .iter()
            .any(|r| matches!(r.shape, crate::scene::format::Shape::Polyline(_)))
        {
            return Err(SceneError::new(
                "rods",
                "--richardson: a polyline rod keeps its points, so its mesh cannot be refined",
            ));
        }
    }
    if let Some(e) = s.mesh.edges.as_mut() {
        *e *= 2;
    }
    if let Some(m) = s.mesh.edges_between_joints.as_mut() {
        *m *= 2;
    }
    crate::scene::validate::validate(&s)?;
    Ok(s)
}

/// Add `force_extrapolated` and `force_error_estimate` to every step of `coarse`
/// from a solve of the refined scene at the same lambda (second-order
/// extrapolation: the scheme's force error is O(h^2)), and
/// `lambda_extrapolated` and `lambda_error_estimate` to every located critical
/// point of the primary path that the refined solve has too: the k-th located
/// point of its kind and counts on each (a critical load converges at O(h^2)
/// like the force).
pub fn add_richardson(coarse: &mut Results, fine: &Results) {
    let signature = |c: &CriticalOut| {
        (c.branch == 0 && c.lambda.is_some()).then_some((
            c.kind,
            c.negative_eigenvalues_before,
            c.negative_eigenvalues_after,
        ))
    };
    let mut seen: Vec<_> = Vec::new();
    for c in coarse.critical_points.iter_mut() {
        let Some(sig) = signature(c) else { continue };
        let k = seen.iter().filter(|s| **s == sig).count();
        seen.push(sig);
        let twin = fine
            .critical_points
            .iter()
            .filter(|f| signature(f) == Some(sig))
            .nth(k);
        if let (Some(lc), Some(lf)) = (c.lambda, twin.and_then(|f| f.lambda)) {
            let (ext, err) = richardson(lc, lf);
            c.lambda_extrapolated = Some(ext);
            c.lambda_error_estimate = Some(err);
        }
    }
    for st in coarse.steps.iter_mut() {
        let matching = fine
            .steps
            .iter()
            .find(|f| (f.lambda - st.lambda).abs() <= 1e-12);
        if let (Some(f), Some(fc)) = (matching.and_then(|m| m.force), st.force) {
            let (ext, err) = richardson(fc, f);
            st.force_extrapolated = Some(ext);
            st.force_error_estimate = Some(err);
        }
    }
}

/// Richardson extrapolation of a second-order quantity from its values on meshes m
/// (`coarse`) and 2m (`fine`): (F_2m + (F_2m - F_m)/3, the estimated error of F_m,
/// |extrapolated - F_m|).
pub fn richardson(coarse: f64, fine: f64) -> (f64, f64) {
    let ext = fine + (fine - coarse) / 3.0;
    (ext, (ext - coarse).abs())
}
