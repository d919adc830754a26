//! The scene file format (JSON), as the user writes it: see the README ("Scenes")
//! and `rodnet schema`. Every struct rejects unknown keys; defaults are filled
//! in when read, and the filled-in scene is echoed in results.json.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free-form name of the scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The paper's tubular assembly of helical rods (exactly one of `assembly`, `rods`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assembly: Option<Assembly>,
    /// Explicit rods (exactly one of `assembly`, `rods`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rods: Option<Vec<RodDef>>,
    /// Joints between explicit rods.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointDef>,
    /// Supports of explicit rods' ends.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub supports: Vec<SupportDef>,
    /// Dead loads at explicit rods' ends, applied as lambda times the force.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadDef>,
    pub model: Model,
    /// End conditions of an assembly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<Boundary>,
    pub mesh: Mesh,
    #[serde(default)]
    pub continuation: Continuation,
    #[serde(default)]
    pub solver: SolverDef,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Assembly {
    /// p: number of pairs of rods of opposite chirality.
    pub pairs: usize,
    /// n: number of turns of each helix.
    pub turns: f64,
    /// L: length of every rod.
    pub length: f64,
    /// h0: initial height, 0 < h0 < L.
    pub height: f64,
    /// How the two rods of a pair meet at their ends.
    #[serde(default)]
    pub end_link: EndLink,
    /// Keep only these rods (and the joints among them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub only: Option<Vec<String>>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum EndLink {
    #[default]
    Pin,
    Ball,
    None,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RodDef {
    pub name: String,
    pub shape: Shape,
    /// Polyline only: one d2 vector per edge (projected normal to the edge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d2: Option<Vec<[f64; 3]>>,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    Helix(HelixDef),
    Straight(StraightDef),
    /// Points of the centre line; the mesh keeps them as nodes.
    Polyline(Vec<[f64; 3]>),
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HelixDef {
    pub radius: f64,
    /// Rise per turn (the paper's p0 = 2 pi b0).
    pub pitch: f64,
    pub turns: f64,
    /// Angle of the start point about e3, radians.
    #[serde(default)]
    pub phase: f64,
    #[serde(default)]
    pub handedness: Handedness,
    /// Position of the axis' foot (default the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 3]>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Handedness {
    #[default]
    Right,
    Left,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StraightDef {
    pub from: [f64; 3],
    pub to: [f64; 3],
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointDef {
    pub rods: [String; 2],
    /// Arc length of the joint on each rod.
    pub s: [f64; 2],
    #[serde(default)]
    pub kind: JointKind,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    #[default]
    Pin,
    Ball,
    Weld,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq, Hash)]
#[serde(rename_all = "lowercase")]
pub enum End {
    Start,
    End,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum TranslationName {
    Fixed,
    Free,
}

/// `fixed`, `free`, or the list of fixed components, e.g. ["x", "y"].
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(
    untagged,
    expecting = "\"fixed\", \"free\" or a list of fixed components such as [\"x\", \"y\"]"
)]
pub enum Translation {
    Named(TranslationName),
    Components(Vec<Axis>),
}

impl Translation {
    /// Which of x, y, z are fixed.
    pub fn fixed(&self) -> [bool; 3] {
        match self {
            Translation::Named(TranslationName::Fixed) => [true; 3],
            Translation::Named(TranslationName::Free) => [false; 3],
            Translation::Components(c) => [Axis::X, Axis::Y, Axis::Z].map(|a| c.contains(&a)),
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RotationDef {
    /// No rotation.
    Clamped,
    /// Only rotation about the end's d2 director (the paper's radial rotations).
    AboutD2,
    Free,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SupportDef {
    pub rod: String,
    pub end: End,
    pub translation: Translation,
    pub rotation: RotationDef,
    /// Prescribed displacement of the end at lambda = 1.
    #[serde(default, rename = "move", skip_serializing_if = "Option::is_none")]
    pub moves: Option<[f64; 3]>,
    /// Prescribed rotation vector (radians) of the end frame at lambda = 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LoadDef {
    pub rod: String,
    /// With `force`: the rod end the force acts at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<End>,
    /// Dead force at lambda = 1 (at `end`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<[f64; 3]>,
    /// Instead of `end` and `force`: a uniform dead load per unit length on the
    /// whole rod at lambda = 1, in world axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distributed: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Model {
    /// Kirchhoff rod: W = 1/2 [B1 (k1 - k1s)^2 + B2 (k2 - k2s)^2 + B3 (O - Os)^2].
    Kirchhoff(KirchhoffDef),
    /// Sadowsky ribbon (naturally straight): W = 2 B O^2 if |k1| < |O|, else
    /// B/2 (k1^2 + O^2)^2 / k1^2; plus zeta (k1^2 + O^2) + B2/2 k2^2.
    Sadowsky(SadowskyDef),
}

fn default_ribbon_b2() -> f64 {
    1e2
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SadowskyDef {
    #[serde(rename = "B")]
    pub b: f64,
    /// Regularization zeta >= 0 (paper: 0.2 B); 0 is Sadowsky's exact energy.
    #[serde(default)]
    pub zeta: f64,
    /// In-plane bending stiffness of the narrow ribbon, B2/B ~ (w/t)^2: default 100
    /// (w/t = 10), in the units of B.
    #[serde(rename = "B2", default = "default_ribbon_b2")]
    pub b2: f64,
    /// Only "straight" is allowed (the model is naturally straight).
    #[serde(default = "straight")]
    pub rest: RestDef,
}

fn straight() -> RestDef {
    RestDef::Straight
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KirchhoffDef {
    #[serde(rename = "B1")]
    pub b1: f64,
    #[serde(rename = "B2")]
    pub b2: f64,
    #[serde(rename = "B3")]
    pub b3: f64,
    #[serde(default)]
    pub rest: RestDef,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RestDef {
    /// Stress-free in the initial geometry.
    #[default]
    Initial,
    /// Naturally straight and untwisted.
    Straight,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Boundary {
    Case {
        /// Paper Sect. 2.5: 1..4.
        case: u32,
    },
    Explicit {
        xy: TranslationName,
        rotation: RotationDef,
    },
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    /// Edges per rod (explicit rods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<usize>,
    /// Edges between consecutive joints (assemblies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges_between_joints: Option<usize>,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Continuation {
    /// Equal increments of lambda from 0 to 1 (halved automatically on failure).
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Assemblies: final height h0 (1 + to_strain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_strain: Option<f64>,
    /// Assemblies: final height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_height: Option<f64>,
}

fn default_steps() -> usize {
    10
}

impl Default for Continuation {
    fn default() -> Self {
        Continuation {
            steps: default_steps(),
            to_strain: None,
            to_height: None,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodDef {
    #[default]
    Newton,
    Lbfgs,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OnSaddleDef {
    #[default]
    Stay,
    Leave,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PredictorDef {
    /// Extrapolation from the converged steps: the quadratic through the last three
    /// (the secant through the last two, the path's tangent on the first step).
    #[default]
    Secant,
    /// Start each step from the last converged state.
    None,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SymmetryDef {
    /// When the structure and its state are symmetric under a quarter or half turn
    /// about e3, Newton solves for the equilibrium on one cell of the symmetry
    /// (same equilibria, a fraction of the cost); stability is always judged on
    /// the whole structure.
    #[default]
    Use,
    /// Always solve on the whole structure.
    Ignore,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverDef {
    #[serde(default)]
    pub method: MethodDef,
    /// On the scaled residual (forces in B/L^2, moments in B/L, constraints in L).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    #[serde(default)]
    pub on_saddle: OnSaddleDef,
    #[serde(default)]
    pub predictor: PredictorDef,
    /// Also compute the smallest eigenvalue of the reduced Hessian at every step.
    #[serde(default)]
    pub min_eigenvalue: bool,
    #[serde(default)]
    pub symmetry: SymmetryDef,
}

fn default_tolerance() -> f64 {
    1e-10
}
fn default_max_iterations() -> usize {
    50
}

impl Default for SolverDef {
    fn default() -> Self {
        SolverDef {
            method: MethodDef::Newton,
            tolerance: default_tolerance(),
            max_iterations: default_max_iterations(),
            on_saddle: OnSaddleDef::Stay,
            predictor: PredictorDef::Secant,
            min_eigenvalue: false,
            symmetry: SymmetryDef::Use,
        }
    }
}
