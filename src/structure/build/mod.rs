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
use crate::energy::model::Material;
use crate::geometry::curves::Curve;
use nalgebra::Vector3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotationBc {
    Clamped,
    AboutD2,
    Free,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rest {
    Initial,
    Straight,
}

#[derive(Clone, Debug)]
pub struct RodSpec {
    pub name: String,
    pub curve: Curve,
    pub n_edges: usize,
}

#[derive(Clone, Debug)]
pub struct SupportSpec {
    pub rod: usize,
    pub at_end: bool,
    /// Fixed translation components.
    pub fixed: [bool; 3],
    pub rotation: RotationBc,
    pub moves: Vector3<f64>,
    pub rotate: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct LoadSpec {
    pub rod: usize,
    pub at_end: bool,
    pub force: Vector3<f64>,
}

/// An error in the set-up that makes the problem ill-posed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("{0}")]
    IllPosed(String),
}

/// A joint between two rods at arc lengths `s`.
#[derive(Clone, Debug)]
pub struct JointSpec {
    pub rods: [usize; 2],
    pub s: [f64; 2],
    pub kind: JointKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Pin,
    Ball,
    Weld,
}

/// Everything a structure is built from.
#[derive(Clone, Debug)]
pub struct Network {
    pub rods: Vec<RodSpec>,
    pub joints: Vec<JointSpec>,
    pub supports: Vec<SupportSpec>,
    pub loads: Vec<LoadSpec>,
    pub material: Material,
    pub rest: Rest,
    /// Remove the rigid translations along axes that no support fixes, by fixing
    /// the mean of the supported points' coordinate there (Case 3 of the paper).
    pub remove_free_translations: bool,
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
    })
}

/// Build a structure and its initial state (lambda = 0, rest strains from the
/// initial frames for `Rest::Initial`), then check it for free rigid motions
/// and attach its symmetry cell, if it has one.
pub fn build_network(net: &Network) -> Result<(Structure, State), BuildError> {
    let mut mesh = nodes::mesh(net)?;
    let mut b = bodies::joint_bodies(net, &mesh)?;
    let supports = bodies::support_bodies(net, &mut mesh, &mut b);
    let stencils = stencils::stencils(&mesh, &b.attach_at);
    let u = unknowns::unknowns(&mesh, &b.bodies, &supports.prescribed_mask);
    let constraints = conditions::constraints(net, &mesh, &u.is_free, &supports);
    let loads = conditions::loads(net, &mesh);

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
        material: net.material.clone(),
        dofs,
        reference_length,
        reference_stiffness,
        symmetry: None,
        terms: vec![],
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
    };
    if net.rest == Rest::Initial {
        for i in 0..n_st {
            structure.stencils[i].rest = state.strains(&structure, i);
        }
    }
    check_rigid_modes(&structure, &state)?;
    super::symmetry::attach(&mut structure, &state);
    Ok((structure, state))
}
