//! The discrete model of a rod network: points, edges, rigid bodies (supports
//! and joints), bending-twist stencils, constraints, and the map from the
//! model's degrees of freedom to the unknowns of the solver.
//!
//! Degrees of freedom ("full" indexing): 3 per point (position), 1 per edge
//! (material angle theta), 4 per body (rotation vector w in the body's own axes,
//! and a pin angle beta about its d2). Unknowns are the free ones; prescribed
//! positions follow the continuation parameter, rotations of bodies are applied
//! to their frames, and body variables are always evaluated at 0 (increments).

pub mod build;
pub mod constraints;
pub mod dofs;
pub mod state;
pub mod symmetry;
pub mod twist_lock;

use crate::energy::measure::StrainMeasure;
use crate::energy::model::Material;
use crate::energy::term::EnergyTerm;
use nalgebra::Vector3;
use std::sync::Arc;

pub use crate::energy::stencil::FrameSource;
pub use constraints::Constraint;
pub use dofs::{DofKind, DofMap};
pub use state::State;

/// One edge of a rod, from point `tail` to point `head`, of rest length `rest_length`.
#[derive(Clone, Debug)]
pub struct Edge {
    /// Point index of the edge's first end, the one of smaller arc length: the edge vector is e =
    /// x_head - x_tail and its tangent d3 = e/|e|.
    pub tail: usize,
    /// Point index of the edge's second end (the next node along the rod).
    pub head: usize,
    /// Rest length l: the chord |e| of the initial mesh, which the edge's inextensibility
    /// constraint (|e|^2 - l^2)/(2 l) = 0 keeps.
    pub rest_length: f64,
    /// Index in `Structure::rods` of the rod the edge belongs to.
    pub rod: usize,
}

/// A rigid frame attached to a point: a rod end's support frame or a joint.
#[derive(Clone, Debug)]
pub struct Body {
    /// The point the body sits at (a rod end's node or a joint's shared point). A body has no
    /// translation of its own: it moves with this point, and its 4 DOFs are a rotation vector in
    /// its own axes (d1, d2, d3) and the pin angle about its d2.
    pub point: usize,
    /// Which of the rotation components (about the body's own d1, d2, d3) are free.
    pub rotation_free: [bool; 3],
    /// Whether the pin angle (rotation of the second rod about the shared d2) is free.
    pub pin_free: bool,
    /// Prescribed rotation vector at the end of its stage's ramp (applied as the ramp times it).
    pub rotate: Vector3<f64>,
    /// The load stage that ramps `rotate`.
    pub stage: usize,
}

/// A bending-twist sample between two consecutive frames of one rod.
#[derive(Clone, Debug)]
pub struct Stencil {
    /// The frame on the side of smaller arc length (side A: local variables 0..4 in
    /// `evaluation::Layout`).
    pub a: FrameSource,
    /// The frame on the side of larger arc length (side B: local variables 4..8). The strains are
    /// the rotation vector of Q = A^T B over `length`: (kappa1, kappa2, Omega) with kappa1 =
    /// d2'.d3, kappa2 = d3'.d1, Omega = d1'.d2.
    pub b: FrameSource,
    /// Voronoi length of the sample.
    pub length: f64,
    /// Rest strains (kappa1, kappa2, Omega).
    pub rest: [f64; 3],
    /// Index in `Structure::rods` of the rod the sample lies on.
    pub rod: usize,
    /// Arc length of the sample on its rod.
    pub s: f64,
    /// The cell across a closed rod's seam: side B is turned about its d3 by the twist
    /// (radians at the end of its ramp; the stage that ramps it). None elsewhere.
    pub seam_twist: Option<(f64, usize)>,
}

/// One rod: its points (nodes in order), edges, arc lengths, end bodies.
#[derive(Clone, Debug)]
pub struct Rod {
    /// The rod's name in the scene (used in messages and results).
    pub name: String,
    /// Point index of each of its nodes, in order of arc length (a joint's point is shared with the
    /// other rod).
    pub points: Vec<usize>,
    /// Edge index of each of its edges, in order of arc length: edge k runs from `points[k]` to
    /// `points[k + 1]`.
    pub edges: Vec<usize>,
    /// Arc length of each node on the rod's curve, from 0 to `length`.
    pub s_nodes: Vec<f64>,
    /// Arc length of the rod's curve (for a curved rod slightly more than the sum of its edges'
    /// chords).
    pub length: f64,
    /// The body at its start (s = 0) whose rotation a support constrains (possibly a joint's body),
    /// if any.
    pub start_body: Option<usize>,
    /// The body at its end (s = `length`) whose rotation a support constrains (possibly a joint's
    /// body), if any.
    pub end_body: Option<usize>,
    /// A closed rod: its last node is its first (`points` repeats the first point last).
    pub closed: bool,
}

impl Rod {
    /// Node index k of the rod as a position on it: a closed rod's last node is its first.
    pub fn node(&self, k: usize) -> usize {
        if self.closed && k + 1 == self.points.len() {
            0
        } else {
            k
        }
    }
}

/// A prescribed coordinate: value(lambda) = base + lambda * delta.
#[derive(Clone, Debug)]
pub struct Prescribed {
    /// The full DOF: a position coordinate, 3 p + k (see `DofMap::pos`).
    pub dof: usize,
    /// Its value at lambda = 0 (the initial coordinate).
    pub base: f64,
    /// Its displacement at the end of its stage's ramp (the support's `moves` component).
    pub delta: f64,
    /// The load stage that ramps it (`Structure::ramp`).
    pub stage: usize,
}

/// A dead force at a point, applied as lambda times `force`.
#[derive(Clone, Debug)]
pub struct Load {
    /// The point the force acts at (a rod end's point).
    pub point: usize,
    /// The force at lambda = 1, in world axes and units of force: its potential is
    /// -lambda force.(x - origin), the negative of its work on the displacement.
    pub force: Vector3<f64>,
    /// The point's initial position (where the load's potential is zero).
    pub origin: Vector3<f64>,
    /// The load stage that ramps it (`Structure::ramp`).
    pub stage: usize,
}

/// A support whose reaction is reported (`reactions` of results.json).
#[derive(Clone, Debug)]
pub struct SupportInfo {
    /// The supported rod (the first support's, when several rods share the point).
    pub rod: usize,
    /// Which end of the rod: false its start (s = 0), true its end (s = L); see `s`.
    pub at_end: bool,
    /// The arc length of an interior support (None: at `at_end`).
    pub s: Option<f64>,
    /// The supported point, where the reaction force acts.
    pub point: usize,
    /// The body whose rotation the support constrains (where its reaction moment acts), or None for
    /// a support without a rotation condition.
    pub body: Option<usize>,
    /// The prescribed move at lambda = 1 (zero if none).
    pub moves: Vector3<f64>,
}

/// A joint: the rods it ties, their arc lengths there, the shared point and
/// the body each rod meets (the same body for pin and weld, one each for ball).
#[derive(Clone, Debug)]
pub struct JointInfo {
    /// The members' rods, in the scene's order (the first gives the joint's body its frame; a
    /// rod joined to itself appears twice).
    pub rods: Vec<usize>,
    /// Arc length of the joint on each member.
    pub s: Vec<f64>,
    /// The point the rods share there (no relative translation).
    pub point: usize,
    /// The body each member meets: the joint's body for pin and weld, the member's own body
    /// for a ball.
    pub bodies: Vec<usize>,
}

/// The arc lengths at which rod `r` is a member of a joint of `rods` at `s`
/// (one per membership: twice for a rod joined to itself).
pub fn member_arc_lengths<'a>(
    rods: &'a [usize],
    s: &'a [f64],
    r: usize,
) -> impl Iterator<Item = f64> + 'a {
    rods.iter().zip(s).filter(move |m| *m.0 == r).map(|m| *m.1)
}

/// A built rod network: points, edges, bodies, stencils, constraints, prescribed coordinates,
/// loads, its DOF map and its scales. With a [`State`] it defines the total potential Pi =
/// sum_stencils l W(kappa1, kappa2, Omega) - lambda sum_loads F.(x - x0) (plus `terms`) and the
/// constraints c(q) = 0 whose KKT conditions Newton solves.
#[derive(Clone, Debug)]
pub struct Structure {
    /// Number of points (nodes; a joint's shared node counted once): 3 position DOFs each.
    pub n_points: usize,
    /// The edges of all rods, rod by rod in order of arc length: 1 DOF each, the material angle
    /// theta.
    pub edges: Vec<Edge>,
    /// The rigid bodies of joints and of supports that constrain a rotation: 4 DOFs each (rotation
    /// vector in the body's own axes, pin angle about its d2).
    pub bodies: Vec<Body>,
    /// The rods, in the scene's order.
    pub rods: Vec<Rod>,
    /// The bend-twist stencils, rod by rod in order of arc length (full cells between edges, half
    /// cells at bodies): energy l W(kappa1, kappa2, Omega) each.
    pub stencils: Vec<Stencil>,
    /// The holonomic constraints c(q) = 0, one Lagrange multiplier each (`State::multipliers`, same
    /// order): the inextensibility of every edge with a free end point, then the linear ones.
    pub constraints: Vec<Constraint>,
    /// The prescribed position coordinates (not unknowns), value base + lambda delta.
    pub prescribed: Vec<Prescribed>,
    /// The dead point loads, applied as lambda times their force.
    pub loads: Vec<Load>,
    /// The supports whose reactions are reported, one per supported point.
    pub supports: Vec<SupportInfo>,
    /// Joints between rods, for their reactions.
    pub joints: Vec<JointInfo>,
    /// The material of each rod (index as `rods`): its energy density W and stiffnesses.
    pub materials: Vec<Material>,
    /// Numbering of the full DOFs (3 per point, 1 per edge, 4 per body) and of the unknowns.
    pub dofs: DofMap,
    /// L: the longest rod; forces are scaled by B/L^2, moments by B/L.
    pub reference_length: f64,
    /// B: the reference stiffness (B1 for a Kirchhoff rod, B for a Sadowsky ribbon) of the
    /// default material (`Network::material`).
    /// With L it makes the residual dimensionless: forces times L^2/B, moments times L/B.
    pub reference_stiffness: f64,
    /// A cyclic symmetry of the structure and its initial state, with the cell
    /// Newton solves on while the state stays symmetric (`symmetry`).
    pub symmetry: Option<Box<symmetry::SymmetryCell>>,
    /// Per edge: whether its reference frame stays at its initial frame (never transported:
    /// the two last edges of a `torsion_locked` end, whose twist at the end node is held at 0).
    pub frozen_reference: Vec<bool>,
    /// The end edges of the torsion-locked ends (a rigid rotation about their
    /// tangent changes their held twist).
    pub twist_locked: Vec<usize>,
    /// Energy terms added to the built structure ([`Structure::add_term`]),
    /// beyond its stencils and point loads.
    pub terms: Vec<Arc<dyn EnergyTerm>>,
    /// The number of load stages (at least 1): the continuation parameter lambda runs from
    /// 0 to `stages`, stage k ramping its moves, rotations, twists and loads while lambda
    /// goes from k to k + 1 ([`Structure::ramp`]).
    pub stages: usize,
    /// Which discrete strains every stencil uses (`energy::measure`).
    pub strain_measure: StrainMeasure,
}

impl Structure {
    /// The ramp of stage k at continuation parameter lambda: stage k runs while lambda goes
    /// from k to k + 1, lambda - k clamped to [0, 1] (not below for the first stage and not
    /// above for the last, so that derivatives in lambda at 0 and at the end are one
    /// stage's). One stage: lambda itself.
    #[inline]
    pub fn ramp(&self, stage: usize, lambda: f64) -> f64 {
        let mut r = lambda - stage as f64;
        if stage > 0 {
            r = r.max(0.0);
        }
        if stage + 1 < self.stages {
            r = r.min(1.0);
        }
        r
    }

    /// The material of stencil i (its rod's).
    #[inline]
    pub fn stencil_material(&self, i: usize) -> &Material {
        &self.materials[self.stencils[i].rod]
    }

    /// The largest second derivative of any rod's density.
    pub fn max_stiffness(&self) -> f64 {
        self.materials
            .iter()
            .map(Material::max_stiffness)
            .fold(0.0, f64::max)
    }

    /// Whether any rod's density has flat directions (`Material::is_degenerate`).
    pub fn is_degenerate(&self) -> bool {
        self.materials.iter().any(Material::is_degenerate)
    }

    /// Whether any rod's density has regimes with a kink (`Material::has_regimes`).
    pub fn has_regimes(&self) -> bool {
        self.materials.iter().any(Material::has_regimes)
    }

    /// Add an energy term (its DOFs are this structure's full DOFs). The
    /// structure is then solved whole: its symmetry cell, if any, is dropped,
    /// since the term's own symmetry is not known.
    pub fn add_term(&mut self, term: Arc<dyn EnergyTerm>) {
        self.symmetry = None;
        self.terms.push(term);
    }

    /// Add a plug-in constraint ([`constraints::ConstraintTerm`]) and its
    /// multiplier (0) to `state`, a state of this structure. As with terms, the
    /// structure is then solved whole (no symmetry cell).
    pub fn add_constraint(&mut self, c: Arc<dyn constraints::ConstraintTerm>, state: &mut State) {
        self.symmetry = None;
        self.constraints.push(Constraint::Custom(c));
        state.multipliers.push(0.0);
    }
}
