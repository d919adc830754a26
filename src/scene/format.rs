//! The scene file format (JSON), as the user writes it: see the README ("Scenes")
//! and `rodnet schema`. Every struct rejects unknown keys; defaults are filled
//! in when read, and the filled-in scene is echoed in results.json.

use crate::energy::measure::StrainMeasure;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A scene: the rods (the paper's `assembly` or explicit `rods`), their material (`model`),
/// how they are held and loaded, the mesh, and how the solve proceeds. Units are the user's
/// (the paper's normalization L = 1, B1 = 1 is the usual choice). Unknown keys are rejected;
/// results.json echoes the scene with its defaults filled in.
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
    /// Named materials (`{"steel": {"kind": "kirchhoff", "E": ..., "section": ...}, ...}`)
    /// that rods choose by `rods[].material`.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub materials: std::collections::BTreeMap<String, Model>,
    /// The default material, of every rod that names none: `{"kind": "kirchhoff", ...}` or
    /// `{"kind": "sadowsky", ...}`; required for an assembly and whenever a rod names no
    /// material. Its B1 (B for a ribbon) is `reference_stiffness`; without it, the largest
    /// among `materials`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// End conditions of an assembly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary: Option<Boundary>,
    /// Resolution: `edges` per explicit rod or `edges_between_joints` for an assembly (required).
    pub mesh: Mesh,
    /// How lambda goes from 0 to 1 (default: 10 steps) and an assembly's final height.
    #[serde(default)]
    pub continuation: Continuation,
    /// Settings of the equilibrium solver (every key has a default).
    #[serde(default)]
    pub solver: SolverDef,
    /// An imperfection added to the first step, replacing the first-step rule:
    /// `{"mode": k, "amplitude": a}`, the k-th mode (1 the lowest critical load)
    /// of the linear buckling pencil at the initial equilibrium, scaled so that
    /// its largest nodal displacement is |a| (length units), with the sign of a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imperfection: Option<ImperfectionDef>,
}

/// The scene's `imperfection` (see [`Scene::imperfection`]).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImperfectionDef {
    /// Which mode of the pencil, 1 the lowest critical load.
    pub mode: usize,
    /// The mode's largest nodal displacement (length units); its sign flips the mode.
    pub amplitude: f64,
}

/// The paper's tube (Sect. 2.1, Eq. 1): p right-handed rods R_i (theta1 = 2 pi i/p) and p
/// left-handed rods L_i (theta2 = -2 pi i/p), i = 0..p-1, each a helix about e3 of length L
/// and n turns from z = 0 to z = h0 (radius sqrt(L^2 - h0^2)/(2 pi n)), with directors d3
/// tangent and d2 = -e_r. A pin joint sits at every crossing s = k L/(2 p n) (R_i meets
/// L_(i+k mod p), at the same s on both rods). The ends are held by `boundary` and the top
/// ends moved along e3 by `continuation`; needs `mesh.edges_between_joints`, and rejects
/// `supports`, `loads` and `joints`.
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

/// How the two rods R_i and L_i of a pair are tied at their common ends (s = 0 and s = L);
/// linking them needs 2n to be an integer.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum EndLink {
    /// A pin joint, as at every crossing: relative rotation only about the shared d2 axis
    /// (the default).
    #[default]
    Pin,
    /// A ball joint: the ends share their point and may turn freely relative to each other.
    Ball,
    /// Not linked: every rod end is supported on its own.
    None,
}

/// An explicit rod: its name and its initial centre line with its material frame (d3
/// tangent, d2 as the shape defines it, d1 = d2 x d3).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RodDef {
    /// Name of the rod, non-empty and unique; `joints`, `supports` and `loads` refer to the rod
    /// by it, and results.json reports by it.
    pub name: String,
    /// Initial centre line: `{"helix": {...}}`, `{"straight": {...}}`,
    /// `{"polyline": [[x, y, z], ...]}`, `{"circle": {...}}` or `{"arc": {...}}`.
    pub shape: Shape,
    /// Polyline only: one d2 vector per edge (projected normal to the edge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d2: Option<Vec<[f64; 3]>>,
    /// The rod's material, a key of `materials`; default: `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// A closed rod (a `circle`, or a `polyline` whose last point joins its first): no
    /// ends, the cell across the seam (s = 0 = L) like any other.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub closed: bool,
    /// Closed rods only: the rotation of the material frame about the tangent across the
    /// seam, ramped by lambda (for a ring that starts planar, 2 pi times its excess link
    /// Tw + Wr): a number (radians) or `{"angle": a, "stage": k}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub twist: Option<TwistDef>,
}

/// The initial centre line of an explicit rod, with its d2 director.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// A circular helix about an axis parallel to e3, with d2 = -e_r (pointing to the axis);
    /// meshed with `mesh.edges` equal edges.
    Helix(HelixDef),
    /// A straight segment, with d2 = e3 made normal to it (e2 when it lies along e3); meshed
    /// with `mesh.edges` equal edges.
    Straight(StraightDef),
    /// Points of the centre line; the mesh keeps them as nodes. With `closed`, the first
    /// point is not repeated: the last edge runs from the last point back to the first.
    Polyline(Vec<[f64; 3]>),
    /// A whole circle (a closed rod: give `"closed": true`), with d2 = -e_r (towards the
    /// centre), so that in-plane bending is about d1, with B1; meshed with `mesh.edges`.
    Circle(CircleDef),
    /// An open circular arc, with the circle's frames.
    Arc(ArcDef),
}

/// A circle: s = 0 at center + radius start, s increasing counterclockwise about the
/// normal; its length is 2 pi radius.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CircleDef {
    /// The centre, world coordinates.
    pub center: [f64; 3],
    /// The radius (> 0).
    pub radius: f64,
    /// The normal of its plane (any length but zero).
    pub normal: [f64; 3],
    /// The direction from the centre to the point s = 0 (made normal to `normal`; default:
    /// e1, or e2 if the normal is along e1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<[f64; 3]>,
}

/// An open circular arc of the circle `center`, `radius`, `normal`, from `start` over the
/// opening `angle` (radians, in (0, 2 pi)) counterclockwise about the normal; its length
/// is radius times angle.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArcDef {
    /// The centre, world coordinates.
    pub center: [f64; 3],
    /// The radius (> 0).
    pub radius: f64,
    /// The normal of its plane (any length but zero).
    pub normal: [f64; 3],
    /// The direction from the centre to the point s = 0 (made normal to `normal`; default:
    /// e1, or e2 if the normal is along e1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<[f64; 3]>,
    /// The opening angle, radians (0 < angle < 2 pi).
    pub angle: f64,
}

/// The twist of a closed rod's material frame at its seam: an angle, or an angle with the
/// stage that ramps it.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum TwistDef {
    /// The angle (radians), ramped in stage 0.
    Angle(f64),
    /// The angle (radians) and its stage.
    Staged {
        /// The angle, radians.
        angle: f64,
        /// The stage that ramps it (default 0).
        #[serde(default)]
        stage: usize,
    },
}

impl TwistDef {
    /// (angle, stage).
    pub fn parts(&self) -> (f64, usize) {
        match *self {
            TwistDef::Angle(a) => (a, 0),
            TwistDef::Staged { angle, stage } => (angle, stage),
        }
    }
}

/// A helix of radius r, rise p per turn and n turns: at arc length s, the point
/// base + (r cos phi, +-r sin phi, p (phi - phase)/(2 pi)) with phi = phase + s/c and
/// c = sqrt(r^2 + (p/(2 pi))^2), + for right-handed and - for left-handed; the rod's length
/// is 2 pi n c.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HelixDef {
    /// r: distance of the centre line from the helix axis (> 0).
    pub radius: f64,
    /// Rise per turn (the paper's p0 = 2 pi b0).
    pub pitch: f64,
    /// n: number of turns (> 0, need not be an integer).
    pub turns: f64,
    /// phase, radians: the start point is at angle phase about e3 for a right-handed
    /// helix and at -phase for a left-handed one (the point formula above).
    #[serde(default)]
    pub phase: f64,
    /// `right` (default): counterclockwise about e3 as s grows; `left`: clockwise.
    #[serde(default)]
    pub handedness: Handedness,
    /// Position of the axis' foot (default the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 3]>,
}

/// The sense in which a helix turns about e3 as its arc length grows.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Handedness {
    /// Counterclockwise (right-handed when the pitch is positive); the default.
    #[default]
    Right,
    /// Clockwise (left-handed when the pitch is positive).
    Left,
}

/// A straight rod between two distinct points; its length is their distance.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StraightDef {
    /// Start point (s = 0), in world coordinates.
    pub from: [f64; 3],
    /// End point (s = L), in world coordinates.
    pub to: [f64; 3],
}

/// A joint between two to six explicit rods (or one rod at two arc lengths): they share
/// one node and a rigid body there (exact, no penalty), the mesh placing a node at `s` on
/// each. Each rod keeps its own material frame and meets the body at its initial relative
/// rotation (the body has the first rod's frame; a pin's body has its d2 along the axis).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointDef {
    /// Names of the rods joined, two to six; a rod may appear twice, at different `s`.
    pub rods: Vec<String>,
    /// Arc length of the joint on each rod, one per name.
    pub s: Vec<f64>,
    /// Relative rotation allowed: `pin` (default), `ball` or `weld`.
    #[serde(default)]
    pub kind: JointKind,
    /// A pin's axis (world axes, any length but zero); default: the normal of the first two
    /// rods' tangents, or the first rod's d2 where they are parallel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
}

/// The relative rotation a joint allows between its rods.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Only about the joint's axis (the paper's joints, about the shared d2): k rods have
    /// k - 1 free angles. The default.
    #[default]
    Pin,
    /// Any: each rod meets its own rigid body at the shared point.
    Ball,
    /// None: the rods keep their initial relative orientation.
    Weld,
}

/// One end of a rod.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq, Hash)]
#[serde(rename_all = "lowercase")]
pub enum End {
    /// The end at s = 0 (the rod's first node).
    Start,
    /// The end at s = L (the rod's last node).
    End,
}

/// A world coordinate axis.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The x component (along e1).
    X,
    /// The y component (along e2).
    Y,
    /// The z component (along e3).
    Z,
}

/// All translation components at once (and an assembly's `boundary.xy`: x and y).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum TranslationName {
    /// Held in every component.
    Fixed,
    /// Not held.
    Free,
}

/// `fixed`, `free`, or the list of fixed components, e.g. ["x", "y"].
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(
    untagged,
    expecting = "\"fixed\", \"free\" or a list of fixed components such as [\"x\", \"y\"]"
)]
pub enum Translation {
    /// `fixed` (x, y and z held) or `free` (none).
    Named(TranslationName),
    /// The held components, e.g. ["x", "y"]; the others are free.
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

/// Which rotations of a rod's frame a support (or an assembly's `boundary`) allows.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum RotationDef {
    /// No rotation.
    Clamped,
    /// Only rotation about the end's d2 director (the paper's radial rotations).
    AboutD2,
    /// Any rotation: the end frame is not held (a support's `rotate` then has no effect).
    Free,
    /// Bending free, twist about the tangent fixed (the 3D pinned end of a column), by a
    /// swing-twist split: the end frame is the parallel transport of its initial frame from
    /// the initial tangent to the current one, with no rotation about the tangent after it
    /// (exact for any swing below pi). At a rod end that is not a joint.
    #[serde(rename = "torsion_locked")]
    TorsionLocked,
    /// `{"about": [vx, vy, vz]}`: a hinge, rotation only about this fixed world axis (any
    /// length but zero). At a joint, the axis must lie along one of the joint's axes (the
    /// first rod's d1, d2 or d3 there).
    About([f64; 3]),
}

/// A support at one end of an explicit rod: the translations and rotations it holds and
/// their prescribed motion, applied as lambda times `move` and `rotate`. At most one
/// support per rod end; the force and moment it exerts on the rod are reported in
/// `steps[].reactions`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SupportDef {
    /// Name of the supported rod.
    pub rod: String,
    /// The supported end: `start` (s = 0) or `end` (s = L); or give `s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<End>,
    /// Instead of `end`: an interior support at this arc length (a node is placed there;
    /// on a polyline one of its points). A rotation condition there puts a rigid body at the
    /// node (the rod meets it through two half-cells); `torsion_locked` is for free ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// World components of the end point that are held, at the initial position plus lambda
    /// times `move` (`move` has no effect on the free ones): `fixed`, `free` or a list.
    pub translation: Translation,
    /// Rotations of the rod's frame there allowed: `clamped`, `about_d2`, `free`,
    /// `torsion_locked` or `{"about": [vx, vy, vz]}`.
    pub rotation: RotationDef,
    /// Prescribed displacement of the end at lambda = 1.
    #[serde(default, rename = "move", skip_serializing_if = "Option::is_none")]
    pub moves: Option<[f64; 3]>,
    /// Prescribed rotation vector (radians) of the end frame at lambda = 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<[f64; 3]>,
    /// The load stage that ramps `move` and `rotate` (default 0, the first).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stage: usize,
}

fn is_zero(k: &usize) -> bool {
    *k == 0
}

/// A dead load on an explicit rod (fixed in world axes), applied as lambda times its value:
/// a force and/or a couple at a rod end or an arc length (`end` or `s`, with `force`,
/// `moment`), a distributed load (`distributed`, on `from`..`to`), or `gravity` alone.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LoadDef {
    /// Name of the loaded rod (every load but `gravity`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rod: Option<String>,
    /// With `force`: the rod end the force acts at (or give `s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<End>,
    /// With `force`, instead of `end`: the arc length the force acts at (a node is placed
    /// there; on a polyline, one of its points).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// With `distributed`: the start of its interval of arc length (default 0; a node is
    /// placed there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// With `distributed`: the end of its interval of arc length (default the rod's length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// Dead force at lambda = 1 (at `end` or `s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<[f64; 3]>,
    /// Dead couple M at lambda = 1 (at `end` or `s`), world axes: potential -lambda M . psi,
    /// psi the rotation vector of the rod's frame there relative to its initial frame,
    /// continued along the path (exact work for rotations about a fixed axis; singular at
    /// |psi| = 2 pi). At a free end it turns the end edge's frame; at an interior node it
    /// acts on a rigid body placed there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<[f64; 3]>,
    /// Instead of `end` and `force`: a uniform dead load per unit length at lambda = 1, in
    /// world axes, on the rod's arc lengths `from`..`to` (default: the whole rod).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distributed: Option<[f64; 3]>,
    /// Alone (no `rod`): the acceleration of gravity g at lambda = 1, in world axes (e.g.
    /// [0, 0, -9.81]): every rod whose material has a mass (`mass_per_length`, or `density`
    /// with a `section`) carries the dead load (mass per length) g per unit length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// The load stage that ramps it (default 0, the first).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stage: usize,
}

/// The material of every rod, chosen by `kind`. The elastic energy is the integral along
/// the rods of a density W of the paper's strains kappa1 = d2'.d3, kappa2 = d3'.d1 and
/// Omega = d1'.d2 (k1, k2, O below; k1s, k2s, Os their rest values).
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

/// A Sadowsky ribbon, its width along d1 and its normal along d2: bending kappa1 and
/// twist Omega through Sadowsky's energy (B/2 k1^2 in pure bending, 2 B O^2 in pure
/// twist), the stiff in-plane bending kappa2 through B2. Always naturally straight.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SadowskyDef {
    /// B: the ribbon's bending stiffness (energy times length, as B1); results.json's
    /// `reference_stiffness`.
    #[serde(rename = "B")]
    pub b: f64,
    /// Regularization zeta >= 0 (paper: 0.2 B); 0 is Sadowsky's exact energy.
    #[serde(default)]
    pub zeta: f64,
    /// Mass per unit length, for `gravity` (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_per_length: Option<f64>,
    /// The ribbon's thickness, for the proximity warning (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness: Option<f64>,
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

/// A Kirchhoff rod: W = 1/2 [B1 (k1 - k1s)^2 + B2 (k2 - k2s)^2 + B3 (O - Os)^2] per unit
/// length, the rest strains given by `rest`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KirchhoffDef {
    /// B1: bending stiffness for kappa1 = d2'.d3 (rotation about d1), in energy times length
    /// (e.g. N m^2); results.json's `reference_stiffness`, by which `force_hat` is scaled.
    /// Give B1, B2 and B3, or `E` with `G` or `poisson` and a `section`.
    #[serde(rename = "B1", default, skip_serializing_if = "Option::is_none")]
    pub b1: Option<f64>,
    /// B2: bending stiffness for kappa2 = d3'.d1 (rotation about d2), in the units of B1.
    #[serde(rename = "B2", default, skip_serializing_if = "Option::is_none")]
    pub b2: Option<f64>,
    /// B3: twisting stiffness for Omega = d1'.d2 (rotation about d3), in the units of B1.
    #[serde(rename = "B3", default, skip_serializing_if = "Option::is_none")]
    pub b3: Option<f64>,
    /// Young's modulus E (with a `section`: B1 = E I1, B2 = E I2).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub e: Option<f64>,
    /// Shear modulus G (B3 = G J); or give `poisson`.
    #[serde(rename = "G", default, skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    /// Poisson's ratio nu, in (-1, 0.5]: G = E / (2 (1 + nu)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson: Option<f64>,
    /// The cross-section, with `E`: `{"circle": {"radius": r}}`, `{"tube": {"outer": R,
    /// "inner": r}}`, `{"ellipse": {"a1": a, "a2": b}}` (semi-axes along d1, d2) or
    /// `{"rectangle": {"width": w, "thickness": t}}` (w along d1, t along d2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<SectionDef>,
    /// Density (mass per volume), with a `section`: mass per length = density x area.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Mass per unit length, for `gravity` (instead of `density`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_per_length: Option<f64>,
    /// The rod's thickness, for the proximity warning: non-adjacent edges of rods closer
    /// than the mean thickness of their rods are reported in `warnings` (optional; no
    /// contact is modelled).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness: Option<f64>,
    /// Rest strains: `initial` (default) or `straight`.
    #[serde(default)]
    pub rest: RestDef,
}

/// A rod's cross-section: `energy::section::Section` (d1 and d2 are the material directors).
pub use crate::energy::section::Section as SectionDef;

/// The rest (stress-free) strains of a Kirchhoff rod.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RestDef {
    /// Stress-free in the initial geometry.
    #[default]
    Initial,
    /// Naturally straight and untwisted.
    Straight,
}

/// End conditions of an assembly, at both ends of every rod: one of the paper's cases
/// (Sect. 2.5) or `xy` and `rotation` given directly. The e3 coordinate of every end is
/// always prescribed: 0 at the bottom, the current height at the top.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(untagged, deny_unknown_fields)]
pub enum Boundary {
    /// `{"case": k}`: 1 xy fixed, clamped; 2 xy fixed, rotation only about e_r; 3 xy free,
    /// rotation only about e_r; 4 xy fixed, rotation free.
    Case {
        /// Paper Sect. 2.5: 1..4.
        case: u32,
    },
    /// `{"xy": ..., "rotation": ...}`: the two conditions given directly.
    Explicit {
        /// `fixed` or `free` x and y of every end (when free, the mean x and y of the ends are
        /// fixed instead, removing the rigid translation; its reactions are zero).
        xy: TranslationName,
        /// Rotations allowed at every end: `clamped`, `about_d2` (about e_r, as d2 = -e_r) or
        /// `free`.
        rotation: RotationDef,
    },
}

/// Resolution of the discretization: `edges` for explicit rods, `edges_between_joints` for
/// an assembly (the other key is rejected). At most 1,000,000 edges per rod; a mesh whose
/// initial cells turn by more than 2.5 rad is rejected as too coarse.
#[derive(Clone, Debug, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    /// Edges per rod (explicit rods), shared out among the pieces between nodes that must
    /// be there (joints, loads at an arc length) by length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<usize>,
    /// Instead of `edges` (explicit rods): the largest edge length h; every piece between
    /// nodes that must be there gets ceil(length/h) equal edges, so that rods cut at
    /// arbitrary arc lengths refine consistently in an order study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge_length: Option<f64>,
    /// Edges between consecutive joints (assemblies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges_between_joints: Option<usize>,
    /// The discrete strains of every cell: `rotation` (default: the rotation vector of
    /// the relative rotation of two frames, per length) or `bergou` (the curvature
    /// binormal 2 tan(phi/2) on the averaged directors and the parallel-transport twist of
    /// Bergou et al., as DisMech and ElasticRods use). Both converge at second order,
    /// with different constants (`energy::measure`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strain_measure: Option<StrainMeasure>,
}

/// The continuation: a parameter lambda goes from 0 to 1 in `steps` equal increments;
/// every `move`, `rotate` and load is lambda times its value, and an assembly's height goes
/// from h0 to its final height (`to_height` or `to_strain`: exactly one of them with an
/// assembly, neither with explicit rods). With load stages, stage k ramps its own moves,
/// rotations, twists and loads from 0 to 1 after stage k - 1 has finished (the others held).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Continuation {
    /// Equal increments of lambda from 0 to 1 (halved automatically on failure): a count
    /// (every stage), or a list of one count per stage.
    #[serde(default = "default_steps")]
    pub steps: Steps,
    /// Assemblies: final height h0 (1 + to_strain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_strain: Option<f64>,
    /// Assemblies: final height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_height: Option<f64>,
    /// `natural` (default: lambda on the grid of `steps`) or `arclength` (lambda an unknown,
    /// the path followed round folds; the first step is 1/steps of scaled arc length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<ContinuationMethodDef>,
    /// Arc length: the smallest step (default 1e-6), scaled arc length (positions over L,
    /// angles in radians, lambda with weight 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_step: Option<f64>,
    /// Arc length: the largest step (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
    /// Arc length: the most steps (default 2000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<usize>,
    /// Arc length: the Newton iterations per step the step adaptation aims at (default 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_iterations: Option<usize>,
    /// Arc length: the run stops when lambda falls below this (default -0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_min: Option<f64>,
    /// Arc length: ... or rises above this (default 1; the run ends at lambda = 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_max: Option<f64>,
    /// The quantity of diagrams: a displacement component of a point of a rod (default:
    /// `force` where it is defined, else lambda).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measure: Option<MeasureDef>,
    /// Where the count of negative eigenvalues changes between steps: `report` the bracket
    /// (the default of natural continuation), `locate` and classify the point (the default of
    /// arc length), or `off`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical_points: Option<CriticalPointsDef>,
    /// The relative tolerance in lambda of a located critical point (default 1e-8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical_tolerance: Option<f64>,
    /// Branch switching at located bifurcations: `{"mode": "switch", "depth": 1, "max": 8}`
    /// (default: none). The branches are traced by arc length (the arc-length keys set
    /// their steps) and recorded in results.json's `branches`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branches: Option<BranchesDef>,
    /// Continue an arc-length path from a checkpoint written by `--checkpoints`:
    /// `{"state": "DIR/states/step_0012.state.json"}`, or `{"results": "DIR/results.json",
    /// "step": 12, "branch": 0}` (the checkpoint of that step beside the results). A relative
    /// path is relative to the scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_from: Option<StartFromDef>,
}

/// Where a continued path starts (scene `continuation.start_from`).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StartFromDef {
    /// A checkpoint file (`*.state.json`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state: Option<String>,
    /// Or a results.json whose run wrote checkpoints (DIR/states/ beside it) ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub results: Option<String>,
    /// ... the step (1-based, as in `steps[]` or the branch's `steps[]`) ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<i64>,
    /// ... of the branch (0, the default: the primary path).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch: Option<i64>,
}

/// Branch switching (scene `continuation.branches`).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BranchesDef {
    /// `none` (the default) or `switch`.
    #[serde(default)]
    pub mode: BranchModeDef,
    /// Levels of branches (1: the primary path's bifurcated branches; default 1).
    #[serde(default = "default_branch_depth")]
    pub depth: i64,
    /// Branches traced in all (default 8).
    #[serde(default = "default_branch_max")]
    pub max: i64,
}

fn default_branch_depth() -> i64 {
    1
}

fn default_branch_max() -> i64 {
    8
}

/// Whether bifurcated branches are traced.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BranchModeDef {
    /// The primary path only.
    #[default]
    None,
    /// Switch at every located bifurcation, both signs of the null vector.
    Switch,
}

/// How lambda advances.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ContinuationMethodDef {
    /// lambda on the grid k/steps (halved on failure).
    #[default]
    Natural,
    /// Pseudo-arclength: lambda an unknown, through folds.
    Arclength,
}

/// What is done at a change of the count of negative eigenvalues.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CriticalPointsDef {
    /// Record the bracket: the two steps' lambdas and counts.
    Report,
    /// Locate the point to `critical_tolerance` and classify it.
    Locate,
    /// Nothing.
    Off,
}

/// A displacement component of a point of a rod (scene `continuation.measure`).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasureDef {
    /// The rod's name.
    pub rod: String,
    /// The arc length of the point (0..the rod's length; interpolated between nodes).
    pub s: f64,
    /// `x`, `y` or `z`: the component of its displacement from the initial state.
    pub component: ComponentDef,
}

/// A component along a world axis.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ComponentDef {
    /// Along e1.
    X,
    /// Along e2.
    Y,
    /// Along e3.
    Z,
}

fn default_steps() -> Steps {
    Steps::Count(10)
}

impl Scene {
    /// The number of load stages: one more than the largest `stage` of a support, a load or a
    /// closed rod's twist (1 without stages).
    pub fn stages(&self) -> usize {
        let rods = self.rods.iter().flatten();
        1 + self
            .supports
            .iter()
            .map(|s| s.stage)
            .chain(self.loads.iter().map(|l| l.stage))
            .chain(rods.filter_map(|r| r.twist.map(|t| t.parts().1)))
            .max()
            .unwrap_or(0)
    }
}

/// The steps of the continuation: one count for every stage, or one count per stage.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(untagged)]
pub enum Steps {
    /// The same count in every stage.
    Count(usize),
    /// One count per stage, in order.
    PerStage(Vec<usize>),
}

impl Steps {
    /// The count of stage 0 (of the only stage, for a scene without stages).
    pub fn count(&self) -> usize {
        match self {
            Steps::Count(n) => *n,
            Steps::PerStage(v) => v.first().copied().unwrap_or(0),
        }
    }

    /// The counts of `stages` stages.
    pub fn per_stage(&self, stages: usize) -> Vec<usize> {
        match self {
            Steps::Count(n) => vec![*n; stages],
            Steps::PerStage(v) => v.clone(),
        }
    }
}

impl Default for Continuation {
    fn default() -> Self {
        Continuation {
            steps: default_steps(),
            to_strain: None,
            to_height: None,
            method: None,
            min_step: None,
            max_step: None,
            max_steps: None,
            target_iterations: None,
            lambda_min: None,
            lambda_max: None,
            measure: None,
            critical_points: None,
            critical_tolerance: None,
            branches: None,
            start_from: None,
        }
    }
}

/// The solver of each step's equilibrium.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodDef {
    /// Sparse Newton on the KKT system (exact Hessian, line search); the default.
    #[default]
    Newton,
    /// L-BFGS on the augmented Lagrangian (method of multipliers); a step's `iterations` then
    /// counts L-BFGS iterations.
    Lbfgs,
}

/// What to do with a converged equilibrium that is unstable (a saddle: negative
/// eigenvalues of the reduced Hessian).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OnSaddleDef {
    /// Follow the equilibrium that continues the previous step whatever its stability, and
    /// report its eigenvalue counts; the default.
    #[default]
    Stay,
    /// Leave it along its lowest mode (a fixed rule, no random numbers) and re-converge at
    /// the same lambda; the saddle is recorded in the step's `left_saddle`.
    Leave,
}

/// The starting guess of each continuation step.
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

/// Whether Newton may solve on one cell of a rotational symmetry of the structure.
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

/// Settings of the equilibrium solver; every key is optional.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverDef {
    /// `newton` (default) or `lbfgs`.
    #[serde(default)]
    pub method: MethodDef,
    /// On the scaled residual (forces in B/L^2, moments in B/L, constraints in L).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Iterations allowed per attempt at a step (default 50, at least 1): Newton iterations,
    /// or for L-BFGS 200 times this many per multiplier update. A failed attempt is retried
    /// with half the increment.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// `stay` (default) or `leave`: what to do with an unstable converged state.
    #[serde(default)]
    pub on_saddle: OnSaddleDef,
    /// `secant` (default) or `none`: the starting guess of each step.
    #[serde(default)]
    pub predictor: PredictorDef,
    /// Also compute the smallest eigenvalue of the reduced Hessian at every step.
    #[serde(default)]
    pub min_eigenvalue: bool,
    /// `use` (default) or `ignore` a quarter- or half-turn symmetry about e3.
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
