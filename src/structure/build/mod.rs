//! Building a [`Structure`] and its initial [`State`] from rods, joints,
//! supports and loads, in phases (one file each): [`nodes`] (meshing, joints
//! merged, edges and frames), [`bodies`] (joints' and supports' rigid bodies),
//! [`stencils`], [`unknowns`] (the DOF map), [`conditions`] (constraints and
//! loads), then the rest strains and the [`rigid`] motion check.
//!
//! Meshing: a rod is cut at the arc lengths of its joints; each piece gets a
//! share of the rod's N edges proportional to its length (at least one), with
//! nodes at equal arc length on the curve (a polyline keeps its points). Edge
//! frames come from the curve's directors at the edge midpoints, made normal to
//! the chord.
//!
//! Rigid bodies: a rod end whose rotation is constrained (clamped or about_d2)
//! gets a body with the curve's exact end frame, and a half-cell stencil (Voronoi
//! length l/2) between that frame and the end edge: the end half-cells keep the
//! scheme second order (without them the energy misses half a Voronoi cell at
//! each end, and the force converges at first order only). A joint merges the
//! two rods' nodes into one point (no relative translation, exactly) and puts a
//! body there with the first rod's frame; each rod meets it through two
//! half-cells, one on each side, so the moment jump at the joint is never
//! straddled by a stencil. The second rod is attached with its own relative
//! frame: through the pin angle about the body's d2 (pin), rigidly (weld), or to
//! a second body of its own at the same point (ball).

mod bodies;
mod conditions;
mod nodes;
mod rigid;
mod stencils;
mod unknowns;

pub use rigid::{check_rigid_modes, connected_groups};

use super::{State, Structure};
use crate::energy::measure::StrainMeasure;
use crate::energy::model::Material;
use crate::geometry::curves::Curve;
use nalgebra::{Matrix3, Vector3};

/// The rotation condition of a support (at a rod end or an interior node).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RotationBc {
    /// The end frame is fixed (turned only by the support's prescribed `rotate`): a body with no
    /// free rotation.
    Clamped,
    /// The end frame may turn about its own d2 only: a body whose second rotation component is its
    /// one free rotation.
    AboutD2,
    /// No rotation condition: no body (unless a joint puts one there), the end edge's frame is
    /// free.
    Free,
    /// Bending free, twist fixed (the 3D pinned end of a column), by a swing-twist split of the
    /// end edge's frame D = P(t0 -> t) D0 R3(phi): the swing P is the parallel transport (the
    /// rotation of least angle) from the initial tangent t0 to the current one, the twist phi the
    /// rotation about the tangent after it, and phi = 0. Implemented as the end edge's material
    /// angle held at 0 with its reference frame frozen at the initial frame (never transported
    /// along the path, so no path-dependent holonomy); exact for any swing below pi (singular
    /// when the end tangent reverses). At a free rod end only (not at a joint, not inside a
    /// rod).
    TorsionLocked,
    /// A hinge: rotation only about this fixed world axis (unit) v. A body whose frame has
    /// its d2 along v and one free rotation about it (the rod attached at its initial
    /// relative rotation); at a joint's body, v must lie along one of the body's axes.
    About(Vector3<f64>),
}

/// Where the stencils' rest strains (kappa1, kappa2, Omega) come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rest {
    /// From the initial mesh: the initial state (lambda = 0) is stress-free.
    Initial,
    /// Zero: naturally straight, untwisted rods (stressed when built as helices: the continuation
    /// first brings them to equilibrium at lambda = 0).
    Straight,
}

/// A rod to build: its centre line with directors, and its number of edges.
#[derive(Clone, Debug)]
pub struct RodSpec {
    /// The rod's name (messages, results).
    pub name: String,
    /// The centre line and its directors at lambda = 0 (d3 the tangent, d2, d1 = d2 x d3): a helix,
    /// a straight segment or a polyline.
    pub curve: Curve,
    /// N: the number of edges, shared out among the pieces between joints in proportion to their
    /// length (at least one each), nodes at equal arc length in each piece; ignored for a polyline,
    /// which keeps its points.
    pub n_edges: usize,
    /// The rod's material; None: the network's default (`Network::material`).
    pub material: Option<Material>,
    /// Where the rod's rest strains come from; None: the network's default (`Network::rest`).
    pub rest: Option<Rest>,
    /// Arc lengths where the mesh must have a node (e.g. the ends of a load's interval),
    /// besides the joints and the point loads, which place their own; not for a polyline.
    pub nodes_at: Vec<f64>,
    /// The largest edge length h: each piece between nodes that must be there gets
    /// ceil(length / h) equal edges, and `n_edges` is ignored; None: `n_edges`.
    pub max_edge_length: Option<f64>,
    /// A closed rod: its last node is its first (the same point), the cell across the seam
    /// s = 0 = L joins its last edge to its first; it has no ends. A closed polyline repeats
    /// its first point as its last.
    pub closed: bool,
    /// Closed rods: the rotation of the material frame about the tangent across the seam
    /// at the end of its ramp (radians), and the stage that ramps it.
    pub twist: (f64, usize),
}

impl RodSpec {
    /// A rod of the network's default material and rest state, meshed by `n_edges`.
    pub fn new(name: impl Into<String>, curve: Curve, n_edges: usize) -> Self {
        RodSpec {
            name: name.into(),
            curve,
            n_edges,
            material: None,
            rest: None,
            nodes_at: vec![],
            max_edge_length: None,
            closed: false,
            twist: (0.0, 0),
        }
    }
}

/// Where on its rod a point load acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RodPoint {
    /// At s = 0.
    Start,
    /// At s = L.
    End,
    /// At arc length s (a node is placed there; on a polyline s must be one of its points).
    At(f64),
}

/// A support at one end of a rod: fixed translation components, a rotation condition, and
/// prescribed moves and rotation at lambda = 1.
#[derive(Clone, Debug)]
pub struct SupportSpec {
    /// The supported rod (index in `Network::rods`).
    pub rod: usize,
    /// Which end: false the start (s = 0), true the end (s = L); ignored with `s`.
    pub at_end: bool,
    /// An interior support at arc length s instead of an end (a node is placed there;
    /// translation only: its rotation must be `Free`).
    pub s: Option<f64>,
    /// Fixed translation components.
    pub fixed: [bool; 3],
    /// The rotation condition of the end (a body for `Clamped` and `AboutD2`, or a condition on the
    /// joint's body already there).
    pub rotation: RotationBc,
    /// Displacement at lambda = 1 of the fixed components, in world axes (a component not `fixed`
    /// is ignored): coordinate = initial + lambda moves.
    pub moves: Vector3<f64>,
    /// Rotation vector of the end frame at lambda = 1, in world axes: the body frame becomes
    /// exp(lambda rotate) F0. Acts only where there is a body.
    pub rotate: Vector3<f64>,
    /// The load stage that ramps `moves` and `rotate` (0: the first).
    pub stage: usize,
}

/// A dead point force and couple on a rod.
#[derive(Clone, Debug)]
pub struct LoadSpec {
    /// The loaded rod (index in `Network::rods`).
    pub rod: usize,
    /// Where on the rod: an end or an arc length.
    pub at: RodPoint,
    /// The force at lambda = 1, in world axes and units of force, applied as lambda times it
    /// (potential -lambda F.(x - x0), x0 the initial position).
    pub force: Vector3<f64>,
    /// The dead couple M at lambda = 1, world axes (potential -lambda M . psi,
    /// `loads::couple`): on the end edge's frame at a free end, on the rod's side of
    /// the body at a support or joint, on a body of its own (free rotations) at an
    /// interior node. Zero: none.
    pub moment: Vector3<f64>,
    /// The load stage that ramps it (0: the first).
    pub stage: usize,
}

/// An error in the set-up that makes the problem ill-posed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The set-up is ill-posed; the message says why and where (a free rigid motion, a joint
    /// between points that do not coincide, a pin whose d2 directors are not parallel, ...).
    #[error("{0}")]
    IllPosed(String),
}

/// A joint between two to six rods (or one rod at two arc lengths), at arc lengths `s`.
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// The rods (indices in `Network::rods`), one per member; the first gives the joint's body
    /// its frame. A rod may appear twice, at two different arc lengths.
    pub rods: Vec<usize>,
    /// The joint's arc length on each member (their nodes there must coincide).
    pub s: Vec<f64>,
    /// How the joint ties the rods.
    pub kind: JointKind,
    /// A pin's axis (world axes, unit); None: the normal of the first two members' tangents,
    /// or the first member's d2 where they are parallel.
    pub axis: Option<Vector3<f64>>,
}

/// How a joint ties its rods. Every kind merges their nodes into one point (no relative
/// translation); each rod keeps its own material frame and meets the joint's rigid body at
/// its initial relative rotation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A hinge about the joint's axis: every member after the first turns relative to the
    /// body by its own pin angle about the axis (k - 1 free angles for k members).
    Pin,
    /// No relative rotation is constrained: each rod meets a body of its own at the shared point.
    Ball,
    /// Rigid: every rod meets the same body, at its initial relative rotation.
    Weld,
}

/// Everything a structure is built from.
#[derive(Clone, Debug)]
pub struct Network {
    /// The rods, meshed one by one, then merged at the joints.
    pub rods: Vec<RodSpec>,
    /// The joints between rods.
    pub joints: Vec<JointSpec>,
    /// The supports at rod ends.
    pub supports: Vec<SupportSpec>,
    /// The dead point loads at rod ends.
    pub loads: Vec<LoadSpec>,
    /// The default material of the rods (those whose `RodSpec::material` is None), and the source
    /// of the reference stiffness B (`Structure::reference_stiffness`).
    pub material: Material,
    /// Where the rest strains come from, for rods whose `RodSpec::rest` is None.
    pub rest: Rest,
    /// Remove the rigid translations along axes that no support fixes, by fixing
    /// the mean of the supported points' coordinate there (Case 3 of the paper).
    pub remove_free_translations: bool,
    /// Which discrete strains the stencils use (`energy::measure`).
    pub strain_measure: StrainMeasure,
}

/// A rod, its supports and loads, without joints (the common case).
pub fn build(
    rods: &[RodSpec],
    supports: &[SupportSpec],
    loads: &[LoadSpec],
    material: Material,
    rest: Rest,
) -> Result<(Structure, State), BuildError> {
    build_network(&Network {
        rods: rods.to_vec(),
        joints: vec![],
        supports: supports.to_vec(),
        loads: loads.to_vec(),
        material,
        rest,
        remove_free_translations: false,
        strain_measure: StrainMeasure::default(),
    })
}

/// Build a structure and its initial state (lambda = 0, rest strains from the
/// initial frames for `Rest::Initial`), then check it for free rigid motions
/// and attach its symmetry cell, if it has one.
pub fn build_network(net: &Network) -> Result<(Structure, State), BuildError> {
    let mut mesh = nodes::mesh(net)?;
    let mut b = bodies::joint_bodies(net, &mesh)?;
    let supports = bodies::support_bodies(net, &mut mesh, &mut b)?;
    let couples = bodies::couple_frames(net, &mesh, &mut b)?;
    let stencils = stencils::stencils(&mesh, &net.rods, &b.attach_at);
    let u = unknowns::unknowns(&mesh, &b.bodies, &supports.prescribed_mask);
    let constraints = conditions::constraints(net, &mesh, &u.is_free, &supports);
    let loads = conditions::loads(net, &mesh)?;

    let nodes::Mesh {
        x,
        rods: out_rods,
        edges,
        frames,
        ..
    } = mesh;
    let bodies::Bodies {
        bodies,
        frames: body_frames,
        joints: joint_info,
        ..
    } = b;
    let unknowns::Unknowns {
        dofs,
        prescribed,
        reference_length,
        ..
    } = u;
    let support_info = supports.info;
    let twist_locked = supports.twist_locked;
    let (n_points, n_edges, n_bodies) = (x.len(), edges.len(), bodies.len());
    let reference_stiffness = net.material.reference_stiffness();
    let mut structure = Structure {
        n_points,
        edges,
        bodies,
        rods: out_rods,
        stencils,
        constraints,
        prescribed,
        loads,
        supports: support_info,
        joints: joint_info,
        materials: net
            .rods
            .iter()
            .map(|r| r.material.clone().unwrap_or_else(|| net.material.clone()))
            .collect(),
        dofs,
        reference_length,
        reference_stiffness,
        symmetry: None,
        frozen_reference: (0..n_edges)
            .map(|e| twist_locked.iter().any(|t| t.end_edge == e))
            .collect(),
        twist_locked: twist_locked.iter().map(|t| t.end_edge).collect(),
        terms: vec![],
        stages: 1 + net
            .supports
            .iter()
            .map(|sp| sp.stage)
            .chain(net.loads.iter().map(|l| l.stage))
            .chain(net.rods.iter().map(|r| r.twist.1))
            .max()
            .unwrap_or(0),
        strain_measure: net.strain_measure,
    };
    let n_st = structure.stencils.len();
    let n_c = structure.constraints.len();
    let state = State {
        lambda: 0.0,
        x,
        theta: vec![0.0; n_edges],
        t_ref: frames.iter().map(|f| f.column(2).into()).collect(),
        u_ref: frames.iter().map(|f| f.column(0).into()).collect(),
        body_frames,
        pin_angles: vec![0.0; n_bodies],
        multipliers: vec![0.0; n_c],
        term_memory: vec![],
    };
    for i in 0..n_st {
        let rod = structure.stencils[i].rod;
        if net.rods[rod].rest.unwrap_or(net.rest) == Rest::Initial {
            structure.stencils[i].rest = state.strains(&structure, i);
        }
    }
    // torsion-locked ends: the half cell of twist to the held end-node frame
    for t in &twist_locked {
        let e = t.end_edge;
        structure.add_term(std::sync::Arc::new(
            crate::structure::twist_lock::TwistLockCell::new(
                structure.dofs.theta(e),
                structure.materials[t.rod].clone(),
                structure.edges[e].rest_length,
                t.at_end,
            ),
        ));
    }
    check_rigid_modes(&structure, &state)?;
    super::symmetry::attach(&mut structure, &state);
    // the couples: terms on frames (their structure is solved whole)
    for (frame, moment) in couples {
        let f0 = Matrix3::from_columns(&state.frame_data(&structure, &frame).current_frame());
        structure.add_term(std::sync::Arc::new(crate::loads::couple::Couple::new(
            frame, f0, moment.0, moment.1,
        )));
    }
    Ok((structure, state))
}
