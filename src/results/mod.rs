//! results.json: the record of a continuation (its fields: README, "Outputs").
//! [`file`]: how it is kept current during a run (atomic rewrites at growing
//! intervals); [`log`]: DIR/steps.jsonl, the append-only log of every accepted
//! step, and `rodnet recover`, which rebuilds results.json from it.

pub mod file;
pub mod log;

pub use file::{write_atomic, write_text_atomic, Durability, ResultsFile};
pub use log::{recover, StepLog};

use crate::continuation::{LeftSaddle, StepRecord};
use crate::energy::model::Material;
use crate::response::{self, Reaction};
use crate::scene::Scene;
use crate::structure::{State, Structure};
use serde::Serialize;

/// The version of rodnet, as results.json records it.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The content of results.json: the run's status, the scene, the scales of the forces,
/// every accepted step and the final state.
#[derive(Clone, Debug, Serialize)]
pub struct Results {
    /// `complete` when lambda reached 1, else `incomplete` (a failure, an interruption, or a
    /// run still in progress).
    pub status: &'static str,
    /// Why the continuation stopped before lambda = 1: null when complete, `in progress`
    /// while running, `interrupted` after SIGINT/SIGTERM, or why the last step failed.
    pub failure: Option<String>,
    /// The version of rodnet that wrote the file (`rodnet sweep --rerun-stale` reruns
    /// points whose results came from another version).
    pub rodnet_version: &'static str,
    /// The scene as read, with its defaults filled in.
    pub scene: Scene,
    /// R: the number of rods (after an assembly's `only`), the divisor of `force_hat`.
    pub rod_count: usize,
    /// L: the reference length, the longest rod's length (every rod's in an assembly).
    pub length: f64,
    /// B1 (Kirchhoff) or B (Sadowsky): the stiffness `force_hat` is scaled by.
    pub reference_stiffness: f64,
    /// One record per accepted step, in increasing lambda (the initial state at lambda = 0 is
    /// not a step).
    pub steps: Vec<StepOut>,
    /// `final`: every rod's configuration, strains and moments and the joint reactions at the
    /// last accepted step (the initial state, without reactions, before the first step).
    #[serde(rename = "final")]
    pub final_state: FinalOut,
    /// Solver statistics of the run (symbolic and numeric factorizations, wall time).
    pub statistics: Statistics,
    /// Warnings about the states reached: rods closer than their materials' `thickness`
    /// (no contact is modelled: they pass through each other).
    #[serde(default)]
    pub warnings: Vec<Warning>,
    /// With `--buckling K`: the K lowest load factors of the linearized
    /// problem at the initial equilibrium (`continuation::linear_buckling`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub buckling: Vec<BucklingOut>,
    /// Where the count of negative eigenvalues changed between steps
    /// (`continuation.critical_points`): the bracket, or the located point.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub critical_points: Vec<CriticalOut>,
    /// With `continuation.branches: {"mode": "switch"}`: the bifurcated branches traced,
    /// each with its own steps (`steps` stays the primary path, branch 0).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub branches: Vec<BranchOut>,
}

/// A bifurcated branch (results.json `branches[]`).
#[derive(Clone, Debug, Serialize)]
pub struct BranchOut {
    /// Its id (1, 2, ...; 0 is the primary path).
    pub id: usize,
    /// The branch it bifurcates from.
    pub parent: usize,
    /// The id (in `critical_points`) of the bifurcation it starts at.
    pub from_critical_point: usize,
    /// +1 along the null vector (its largest component positive), -1 against it.
    pub sign: i32,
    /// The bifurcation's multiplicity; above 1 the branch is one representative of the
    /// kernel (the others are its images under the symmetry).
    pub multiplicity: usize,
    /// True at a multiple point: one branch of several traced (`multiplicity`).
    pub representative: bool,
    /// Its level: 1 for a branch of the primary path.
    pub depth: usize,
    /// `complete` (it reached lambda = 1), `closed` (a loop back to its bifurcation point)
    /// or `incomplete`.
    pub status: &'static str,
    /// A closed loop that comes back from the other side of the null vector: the branch of
    /// both signs (the other sign is not traced again).
    pub both_signs: bool,
    /// The branches this one also is, traced the other way, as (critical point id, sign):
    /// not traced again.
    pub covers: Vec<(usize, i32)>,
    /// Why it ended elsewhere (max_steps, the lambda range, a failed step).
    pub failure: Option<String>,
    /// Its steps, as `steps[]` (the first is one step from the bifurcation).
    pub steps: Vec<StepOut>,
    /// Its last state.
    #[serde(rename = "final")]
    pub final_state: FinalOut,
}

/// A critical point (results.json `critical_points[]`): in `report` mode the
/// bracket (`lambda_before`, `lambda_after`) with `kind` null; in `locate` mode
/// also the point itself.
#[derive(Clone, Debug, Serialize)]
pub struct CriticalOut {
    /// Its index in the list.
    pub id: usize,
    /// The branch it lies on (0 the primary path, `steps`).
    pub branch: usize,
    /// The step after it (1-based index in `steps`).
    pub step: usize,
    /// lambda at the point (null when not located).
    pub lambda: Option<f64>,
    /// lambda of the step before.
    pub lambda_before: f64,
    /// lambda of the step after.
    pub lambda_after: f64,
    /// `fold`, `bifurcation` or `nonsmooth`; null when not located.
    pub kind: Option<crate::continuation::CriticalKind>,
    /// The zero eigenvalue's multiplicity (persistent zero modes excluded); null when not located.
    pub multiplicity: Option<usize>,
    /// Negative eigenvalues at the step before.
    pub negative_eigenvalues_before: usize,
    /// Negative eigenvalues at the step after.
    pub negative_eigenvalues_after: usize,
    /// The force (as `steps[].force`) at the point.
    pub force: Option<f64>,
    /// The measure (as `steps[].measure`) at the point.
    pub measure: Option<f64>,
    /// Assemblies: the height at the point.
    pub height: Option<f64>,
    /// The elastic energy at the point.
    pub energy: Option<f64>,
    /// The eigenvalue nearest zero at the point (units of `min_eigenvalue`): its distance from
    /// the exact crossing.
    pub eigenvalue: Option<f64>,
    /// (d rhs/dlambda . phi)/(|d rhs/dlambda| |phi|): nonzero at a fold, zero at a bifurcation.
    pub load_cosine: Option<f64>,
    /// Numeric factorizations spent locating the point.
    pub factorizations: Option<usize>,
    /// Assemblies: which way the mode (the null vector) goes (`mode_shape`): its shares of
    /// bowing, axisymmetric and axial displacement and its up-down parity.
    pub mode: Option<crate::mode_shape::ModeShape>,
    /// `--richardson`: lambda_2m + (lambda_2m - lambda_m)/3 from this located point and
    /// the same point (the same path, kind and counts, in order) on the doubled mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda_extrapolated: Option<f64>,
    /// `--richardson`: estimated error of `lambda`, |lambda_extrapolated - lambda|.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda_error_estimate: Option<f64>,
}

/// One load factor of the linear buckling analysis (results.json `buckling[]`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BucklingOut {
    /// The critical load over the scene's load at lambda = 1 (the linearized estimate).
    pub factor: f64,
    /// Its rank, 1 the lowest.
    pub mode: usize,
}

/// A warning about one accepted step: two rods (or one rod with itself) closer than the
/// mean thickness of their materials, at non-adjacent edges.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Warning {
    /// The step (1-based index in `steps`).
    pub step: usize,
    /// The two rods' names.
    pub rods: [String; 2],
    /// The arc lengths of the closest points on each.
    pub s: [f64; 2],
    /// Their distance, below the mean thickness.
    pub distance: f64,
}

/// Counts and times of the solve, for benchmarking; the factorization counts are set when
/// the run ends (0 in the files written during the run).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Statistics {
    /// Symbolic analyses of the KKT sparsity pattern (one per pattern: the whole structure's
    /// and its symmetry cell's, when the pattern never changes).
    pub symbolic_factorizations: usize,
    /// Numeric LDL^T factorizations of the KKT matrix, the symmetry cell's included.
    pub numeric_factorizations: usize,
    /// Unknowns of the whole structure: its degrees of freedom not prescribed by supports
    /// (positions, twist angles, joint and end body rotations); multipliers not counted.
    pub unknowns: usize,
    /// Constraints, one multiplier each: the inextensibility of every edge, and in Case 3 the
    /// fixed mean x and y of the end points.
    pub constraints: usize,
    /// Wall time of the solve so far, in seconds (building the structure excluded).
    pub seconds: f64,
}

/// One accepted continuation step, an entry of results.json's `steps`: the load
/// parameter, the force, the energy, the solver's convergence and the state's stability.
#[derive(Clone, Debug, Serialize)]
pub struct StepOut {
    /// The continuation parameter, in (0, 1]: every prescribed motion and load (of the
    /// step's stage) is lambda times its value.
    pub lambda: f64,
    /// The load stage of the step (0 without stages): the earlier stages' motions and loads
    /// are at their full values, the later ones' at zero.
    #[serde(default)]
    pub stage: usize,
    /// Assemblies: the prescribed height h = h0 + lambda (h1 - h0); null for explicit rods.
    pub height: Option<f64>,
    /// Assemblies: the axial strain h/h0 - 1; null for explicit rods.
    pub strain: Option<f64>,
    /// Assemblies: F = dE/dh, the e3 reaction summed over the top ends (negative in
    /// compression of a stress-free assembly). Explicit rods: the sum over supports with a
    /// `move` of (reaction force . move)/max|move|, the force conjugate to the distance moved,
    /// positive when the structure resists (moments and dead loads excluded); null when
    /// nothing moves.
    pub force: Option<f64>,
    /// F^ = L^2 force/(R B), R = `rod_count`, B = `reference_stiffness`: the force per rod in
    /// units of B/L^2 (the paper's F^); null with `force`.
    pub force_hat: Option<f64>,
    /// `--richardson`: F_2m + (F_2m - F_m)/3 from this mesh and the doubled one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_extrapolated: Option<f64>,
    /// `--richardson`: estimated error of `force`, |force_extrapolated - force|.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_error_estimate: Option<f64>,
    /// Stored elastic energy of the whole structure (the dead loads' potential excluded).
    pub energy: f64,
    /// Total potential: `energy` minus the work of the dead loads (point forces and couples,
    /// distributed loads, gravity) on the displacement from the initial state (lambda
    /// F . (x - x0), lambda M . psi), the quantity an equilibrium makes stationary.
    pub potential: f64,
    /// Iterations of the solve that converged (Newton, a descent under `on_saddle: leave`, or
    /// L-BFGS iterations), plus one when a saddle was left; failed attempts not counted.
    pub iterations: usize,
    /// Largest component of the scaled residual at the converged state: the Lagrangian's
    /// gradient on the unknowns, forces in units of B/L^2 and moments in B/L, and the
    /// constraint values divided by L (compare `solver.tolerance`).
    pub residual: f64,
    /// Estimated round-off floor of the scaled residual when Newton stopped on it (else null).
    pub residual_floor: Option<f64>,
    /// Largest relative error of an edge length, max |(|e| - l)/l| (inextensibility).
    pub constraint_violation: f64,
    /// Eigenvalues of the reduced Hessian of the Lagrangian, Z^T (Hess E + sum_i mu_i
    /// Hess c_i) Z, below -tau (Z spanning the null space of the constraint Jacobian; tau =
    /// 1e-6 in the scaled units of `solver::inertia`, widened by the residual): 0 means stable.
    pub negative_eigenvalues: usize,
    /// Eigenvalues of the reduced Hessian within +-tau: zero modes, e.g. the free turning of
    /// a buckled rod's bending plane when B1 = B2.
    pub zero_eigenvalues: usize,
    /// With `solver.min_eigenvalue`: the smallest eigenvalue of the reduced Hessian, in the
    /// units of tau (absent when not requested or not found).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_eigenvalue: Option<f64>,
    /// Per supported point (a point shared by linked ends reports once): the force and moment
    /// the support exerts on the rod, in world axes.
    pub reactions: Vec<Reaction>,
    /// Per rod: the internal force in its last cell.
    pub end_force: Vec<NamedVector>,
    /// Arc-length continuation: the scaled arc length from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arclength: Option<f64>,
    /// With `continuation.measure`: the displacement component it names.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measure: Option<f64>,
    /// Present only when `on_saddle: leave` left a saddle at this step: its count of negative
    /// eigenvalues and its energy; the step's other fields describe the state it ended in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub left_saddle: Option<LeftSaddle>,
    /// Sadowsky scenes: kappa1 and Omega (times L) at the joints of rod R0 (Fig. 12).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_curvatures: Option<JointCurvatures>,
    /// Wall time of the step's last attempt (the one that converged, its record and leaving a
    /// saddle) in seconds; earlier failed attempts are not included.
    pub seconds: f64,
}

/// `steps[].joint_curvatures` of Sadowsky scenes: the strains at the joints of one rod,
/// scaled by L (the data of Fig. 12).
#[derive(Clone, Debug, Serialize)]
pub struct JointCurvatures {
    /// Name of the rod: R0 if there is one, else the first rod.
    pub rod: String,
    /// Arc length of each of the rod's joints, in increasing order.
    pub s: Vec<f64>,
    /// L kappa1 at each joint: the mean of the two half-cell samples on either side.
    pub kappa1_hat: Vec<f64>,
    /// L Omega at each joint: the mean of the two half-cell samples on either side.
    pub omega_hat: Vec<f64>,
}

/// The joint curvatures of rod R0 (else the first rod), for Sadowsky ribbons.
fn joint_curvatures(s: &Structure, st: &State) -> Option<JointCurvatures> {
    if s.rods.is_empty() {
        return None;
    }
    let r = s.rods.iter().position(|r| r.name == "R0").unwrap_or(0);
    if !matches!(s.materials[r], Material::Sadowsky { .. }) {
        return None;
    }
    let l = s.reference_length;
    let js = response::joint_strains(s, st, r);
    Some(JointCurvatures {
        rod: s.rods[r].name.clone(),
        s: js.iter().map(|x| x.0).collect(),
        kappa1_hat: js.iter().map(|x| l * x.1).collect(),
        omega_hat: js.iter().map(|x| l * x.2).collect(),
    })
}

/// A vector of one rod, by its name: an entry of `steps[].end_force`.
#[derive(Clone, Debug, Serialize)]
pub struct NamedVector {
    /// Name of the rod.
    pub rod: String,
    /// The force the rest of the structure (support, joint, load) applies to the rod at its
    /// end point, world axes: d(E_r + mu.c_r)/dx there from the rod's own stencils and
    /// inextensibility constraints (the internal force of its last cell).
    pub force: [f64; 3],
}

/// results.json's `final`: the last accepted state.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FinalOut {
    /// The number of the accepted step this state is (0: the initial state). During a run
    /// results.json is rewritten at growing intervals, so a killed run's `final` may be an
    /// earlier step than its last; steps.jsonl has every step.
    pub step: usize,
    /// Every rod: its nodes, strains and internal moments.
    pub rods: Vec<RodOut>,
    /// Per joint: `{"rods": [a, b], "s": [s_a, s_b], "force_on": {a: [..], b: [..]},
    /// "moment_on": {a: [..], b: [..]}}`, the force and moment the joint exerts on each of
    /// its rods in world axes (opposite on the two); empty before the first step.
    pub joints: Vec<serde_json::Value>,
}

/// One rod of `final.rods`: the nodes' positions and the strains and moments at the
/// samples.
#[derive(Clone, Debug, Serialize)]
pub struct RodOut {
    /// Name of the rod.
    pub name: String,
    /// Arc length of each node, from 0 at the start to L at the end (the rods are
    /// inextensible, so the same in every state).
    pub s: Vec<f64>,
    /// Position of each node in world coordinates, in the order of `s`.
    pub positions: Vec<[f64; 3]>,
    /// Arc lengths of the strain samples, one per interior node (two at a joint: left, right).
    pub s_curv: Vec<f64>,
    /// kappa1 = d2'.d3 at each sample (curvature about d1, 1/length).
    pub kappa1: Vec<f64>,
    /// kappa2 = d3'.d1 at each sample (curvature about d2, 1/length).
    pub kappa2: Vec<f64>,
    /// Omega = d1'.d2 at each sample (twist about d3, 1/length).
    pub omega: Vec<f64>,
    /// Internal moments M_i = dW/dkappa_i at the samples, in the material frame
    /// (M1 about d1, M2 about d2, M3 the twisting moment).
    pub m1: Vec<f64>,
    /// M2 = dW/dkappa2 at each sample: the bending moment about d2.
    pub m2: Vec<f64>,
    /// M3 = dW/dOmega at each sample: the twisting moment about d3.
    pub m3: Vec<f64>,
    /// The rod's end force as in `steps[].end_force` (zeros before the first step).
    pub end_force: [f64; 3],
    /// Internal force n at each sample (world axes): the force that the part of the rod
    /// beyond the sample exerts on the part before it (the mean of the forces in the
    /// sample's two edges). `n`, `m`, `n_material` and `m_material` are written with the
    /// run's last results.json (finished or interrupted), not in the rewrites after each
    /// step (their size would make every rewrite dearer).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub n: Vec<[f64; 3]>,
    /// Internal moment m = M1 d1 + M2 d2 + M3 d3 at each sample (world axes), the moment the
    /// part beyond exerts on the part before.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub m: Vec<[f64; 3]>,
    /// n in the material frame at each sample: (n.d1, n.d2, n.d3), n.d3 the axial force
    /// (tension positive).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub n_material: Vec<[f64; 3]>,
    /// m in the material frame: (M1, M2, M3), the same as `m1`, `m2`, `m3`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub m_material: Vec<[f64; 3]>,
}

impl Results {
    /// The error measure of a force curve against a closed form F^(h^):
    /// max over the steps |force_hat - exact| / max |exact| (or / `norm` where
    /// the exact force vanishes), h^ = height/L. Steps without a height are skipped.
    pub fn max_force_error(&self, exact: impl Fn(f64) -> f64, norm: Option<f64>) -> f64 {
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for s in &self.steps {
            if let (Some(h), Some(f)) = (s.height, s.force_hat) {
                let e = exact(h / self.length);
                num = num.max((f - e).abs());
                den = den.max(e.abs());
            }
        }
        num / norm.unwrap_or(den)
    }
}

/// How the continuation parameter maps to a height (assemblies) or not (explicit rods).
#[derive(Clone, Copy, Debug)]
pub enum Drive {
    /// Explicit rods: lambda scales the supports' moves and rotations and the loads; no height.
    Rods,
    /// An assembly: the height goes linearly from `h0` at lambda = 0 to `h1` at lambda = 1.
    Height {
        /// h0: the initial height (`assembly.height`).
        h0: f64,
        /// h1: the final height (`to_height`, or h0 (1 + `to_strain`)).
        h1: f64,
    },
}

/// One step's output record.
pub fn step_out(s: &Structure, st: &State, drive: Drive, rec: &StepRecord) -> StepOut {
    let (height, strain) = match drive {
        Drive::Rods => (None, None),
        Drive::Height { h0, h1 } => {
            let h = crate::scene::assembly::height_at(h0, h1, rec.lambda);
            (Some(h), Some(h / h0 - 1.0))
        }
    };
    let l = s.reference_length;
    // assemblies: F = dE/dh, the e3 reaction summed over the top ends
    let force = match drive {
        Drive::Rods => rec.force,
        Drive::Height { .. } => Some(
            rec.reactions
                .iter()
                .filter(|r| r.end == "end")
                .map(|r| r.force[2])
                .sum(),
        ),
    };
    StepOut {
        lambda: rec.lambda,
        stage: rec.stage,
        height,
        strain,
        force,
        force_hat: force.map(|f| l * l * f / (s.rods.len() as f64 * s.reference_stiffness)),
        force_extrapolated: None,
        force_error_estimate: None,
        energy: rec.energy,
        potential: rec.potential,
        iterations: rec.iterations,
        residual: rec.residual,
        residual_floor: rec.residual_floor,
        constraint_violation: rec.constraint_violation,
        negative_eigenvalues: rec.negative_eigenvalues,
        zero_eigenvalues: rec.zero_eigenvalues,
        min_eigenvalue: rec.min_eigenvalue,
        reactions: rec.reactions.clone(),
        end_force: s
            .rods
            .iter()
            .zip(&rec.end_forces)
            .map(|(r, f)| NamedVector {
                rod: r.name.clone(),
                force: *f,
            })
            .collect(),
        arclength: rec.arclength,
        measure: None,
        left_saddle: rec.left_saddle.clone(),
        joint_curvatures: joint_curvatures(s, st),
        seconds: rec.seconds,
    }
}

/// At every sample of rod r (its stencils in order): the internal force n
/// (world; the mean of its edges' forces `edge_forces`, empty if not given),
/// n in the material frame, and the moment m = sum M_i d_i in world axes. The
/// frame is the sample's side A: the strains are the rotation vector of
/// A^T B, whose components are the same in A and B.
#[allow(clippy::type_complexity)]
fn sample_forces(
    s: &Structure,
    st: &State,
    r: usize,
    moments: &[[f64; 3]],
    edge_forces: Option<&Vec<[f64; 3]>>,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    use crate::structure::FrameSource;
    let rod = &s.rods[r];
    // each edge's index along the rod (None: another rod's)
    let mut along = vec![None; s.edges.len()];
    for (k, &e) in rod.edges.iter().enumerate() {
        along[e] = Some(k);
    }
    let local = |e: usize| along[e];
    let (mut n, mut nm, mut m) = (vec![], vec![], vec![]);
    let Some(forces) = edge_forces else {
        return (n, nm, m);
    };
    for (stc, mom) in s.stencils.iter().filter(|x| x.rod == r).zip(moments) {
        let d = st.frame_data(s, &stc.a).current_frame();
        m.push(std::array::from_fn(|k| {
            (0..3).map(|i| mom[i] * d[i][k]).sum::<f64>()
        }));
        let sides: Vec<[f64; 3]> = [&stc.a, &stc.b]
            .iter()
            .filter_map(|side| match side {
                FrameSource::Edge(e) => local(*e).map(|k| forces[k]),
                _ => None,
            })
            .collect();
        let mean: [f64; 3] = std::array::from_fn(|k| {
            sides.iter().map(|f| f[k]).sum::<f64>() / sides.len().max(1) as f64
        });
        nm.push(std::array::from_fn(|i| {
            (0..3).map(|k| mean[k] * d[i][k]).sum::<f64>()
        }));
        n.push(mean);
    }
    (n, nm, m)
}

/// The configuration and strains of every rod in a state.
pub fn final_out(
    s: &Structure,
    st: &State,
    end_forces: &[[f64; 3]],
    joint_reactions: &[Vec<[f64; 6]>],
    internal_forces: &[Vec<[f64; 3]>],
) -> FinalOut {
    let rods = s
        .rods
        .iter()
        .enumerate()
        .map(|(r, rod)| {
            let strains = response::rod_strains(s, st, r);
            let rest: Vec<[f64; 3]> = s
                .stencils
                .iter()
                .filter(|x| x.rod == r)
                .map(|x| x.rest)
                .collect();
            let moments: Vec<[f64; 3]> = strains
                .iter()
                .zip(&rest)
                .map(|(x, r0)| s.materials[r].moments(x.1, r0))
                .collect();
            let (n, n_material, m) = sample_forces(s, st, r, &moments, internal_forces.get(r));
            RodOut {
                name: rod.name.clone(),
                s: rod.s_nodes.clone(),
                positions: rod
                    .points
                    .iter()
                    .map(|&p| [st.x[p][0], st.x[p][1], st.x[p][2]])
                    .collect(),
                s_curv: strains.iter().map(|x| x.0).collect(),
                kappa1: strains.iter().map(|x| x.1[0]).collect(),
                kappa2: strains.iter().map(|x| x.1[1]).collect(),
                omega: strains.iter().map(|x| x.1[2]).collect(),
                m1: moments.iter().map(|m| m[0]).collect(),
                m2: moments.iter().map(|m| m[1]).collect(),
                m3: moments.iter().map(|m| m[2]).collect(),
                end_force: end_forces.get(r).copied().unwrap_or([0.0; 3]),
                n,
                m,
                n_material,
                m_material: if internal_forces.is_empty() {
                    vec![]
                } else {
                    moments.clone()
                },
            }
        })
        .collect();
    let joints = s
        .joints
        .iter()
        .zip(joint_reactions)
        .map(|(j, re)| {
            let names: Vec<String> = j.rods.iter().map(|&r| s.rods[r].name.clone()).collect();
            let vec3 = |v: &[f64]| serde_json::json!([v[0], v[1], v[2]]);
            let mut force_on = serde_json::Map::new();
            let mut moment_on = serde_json::Map::new();
            for (name, r) in names.iter().zip(re.iter()) {
                // a rod joined to itself: one entry, the sum of its members
                if !force_on.contains_key(name) {
                    force_on.insert(name.clone(), vec3(&r[0..3]));
                    moment_on.insert(name.clone(), vec3(&r[3..6]));
                }
            }
            serde_json::json!({"rods": names, "s": j.s, "force_on": force_on, "moment_on": moment_on})
        })
        .collect();
    FinalOut {
        step: 0,
        rods,
        joints,
    }
}
