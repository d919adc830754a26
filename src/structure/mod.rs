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

use crate::energy::model::Material;
use crate::energy::term::EnergyTerm;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

pub use constraints::Constraint;
pub use dofs::{DofKind, DofMap};
pub use state::State;

/// One edge of a rod, from point `tail` to point `head`, of rest length `rest_length`.
#[derive(Clone, Debug)]
pub struct Edge {
    pub tail: usize,
    pub head: usize,
    pub rest_length: f64,
    pub rod: usize,
}

/// A rigid frame attached to a point: a rod end's support frame or a joint.
#[derive(Clone, Debug)]
pub struct Body {
    pub point: usize,
    /// Which of the rotation components (about the body's own d1, d2, d3) are free.
    pub rotation_free: [bool; 3],
    /// Whether the pin angle (rotation of the second rod about the shared d2) is free.
    pub pin_free: bool,
    /// Prescribed rotation vector at lambda = 1 (applied as lambda times it).
    pub rotate: Vector3<f64>,
}

/// Which frame a stencil side uses.
#[derive(Clone, Debug)]
pub enum FrameSource {
    Edge(usize),
    /// A body; `attach` is the rod's frame relative to the body frame
    /// (rod frame = body frame * attach); `pinned`: the pin angle acts on it.
    Body {
        body: usize,
        attach: Matrix3<f64>,
        pinned: bool,
    },
}

/// A bending-twist sample between two consecutive frames of one rod.
#[derive(Clone, Debug)]
pub struct Stencil {
    pub a: FrameSource,
    pub b: FrameSource,
    /// Voronoi length of the sample.
    pub length: f64,
    /// Rest strains (kappa1, kappa2, Omega).
    pub rest: [f64; 3],
    pub rod: usize,
    /// Arc length of the sample on its rod.
    pub s: f64,
}

/// One rod: its points (nodes in order), edges, arc lengths, end bodies.
#[derive(Clone, Debug)]
pub struct Rod {
    pub name: String,
    pub points: Vec<usize>,
    pub edges: Vec<usize>,
    pub s_nodes: Vec<f64>,
    pub length: f64,
    pub start_body: Option<usize>,
    pub end_body: Option<usize>,
}

/// A prescribed coordinate: value(lambda) = base + lambda * delta.
#[derive(Clone, Debug)]
pub struct Prescribed {
    pub dof: usize,
    pub base: f64,
    pub delta: f64,
}

/// A dead force at a point, applied as lambda times `force`.
#[derive(Clone, Debug)]
pub struct Load {
    pub point: usize,
    pub force: Vector3<f64>,
}

/// A support whose reaction is reported (`reactions` of results.json).
#[derive(Clone, Debug)]
pub struct SupportInfo {
    pub rod: usize,
    pub at_end: bool,
    pub point: usize,
    pub body: Option<usize>,
    /// The prescribed move at lambda = 1 (zero if none).
    pub moves: Vector3<f64>,
}

/// A joint: the rods it ties, their arc lengths there, the shared point and
/// the body each rod meets (the same body for pin and weld, two for ball).
#[derive(Clone, Debug)]
pub struct JointInfo {
    pub rods: [usize; 2],
    pub s: [f64; 2],
    pub point: usize,
    pub bodies: [usize; 2],
}

#[derive(Clone, Debug)]
pub struct Structure {
    pub n_points: usize,
    pub edges: Vec<Edge>,
    pub bodies: Vec<Body>,
    pub rods: Vec<Rod>,
    pub stencils: Vec<Stencil>,
    pub constraints: Vec<Constraint>,
    pub prescribed: Vec<Prescribed>,
    pub loads: Vec<Load>,
    pub supports: Vec<SupportInfo>,
    /// Joints between rods, for their reactions.
    pub joints: Vec<JointInfo>,
    pub material: Material,
    pub dofs: DofMap,
    /// L: the longest rod; forces are scaled by B/L^2, moments by B/L.
    pub reference_length: f64,
    pub reference_stiffness: f64,
    /// A cyclic symmetry of the structure and its initial state, with the cell
    /// Newton solves on while the state stays symmetric (`symmetry`).
    pub symmetry: Option<Box<symmetry::SymmetryCell>>,
    /// Energy terms added to the built structure ([`Structure::add_term`]),
    /// beyond its stencils and point loads.
    pub terms: Vec<Arc<dyn EnergyTerm>>,
}

impl Structure {
    /// Add an energy term (its DOFs are this structure's full DOFs). The
    /// structure is then solved whole: its symmetry cell, if any, is dropped,
    /// since the term's own symmetry is not known.
    pub fn add_term(&mut self, term: Arc<dyn EnergyTerm>) {
        self.symmetry = None;
        self.terms.push(term);
    }
}
