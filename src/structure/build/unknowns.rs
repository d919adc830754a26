//! Phase 6 of building a structure: the degrees of freedom (3 per point, 1 per
//! edge, 4 per body), which are unknowns, the prescribed ones with their
//! displacement at lambda = 1, and the metric weight of each (lengths per
//! reference length: the Voronoi share of rod length of a point, the length
//! of an edge, the point's share for a body).

use super::nodes::Mesh;
use crate::structure::{Body, DofMap, Prescribed};

/// The DOF map and what goes with it.
pub(super) struct Unknowns {
    pub dofs: DofMap,
    /// Per full DOF: free (an unknown) or fixed.
    pub is_free: Vec<bool>,
    pub prescribed: Vec<Prescribed>,
    /// The longest rod's length.
    pub reference_length: f64,
}

/// Phase 6: the DOF map of the mesh and bodies, with the supports' prescribed coordinates.
pub(super) fn unknowns(
    mesh: &Mesh,
    bodies: &[Body],
    prescribed_mask: &[Option<(f64, usize)>],
) -> Unknowns {
    let (x, edges, out_rods) = (&mesh.x, &mesh.edges, &mesh.rods);
    let n_points = x.len();
    let n_edges = edges.len();
    let n_bodies = bodies.len();
    let reference_length = out_rods.iter().map(|r| r.length).fold(0.0, f64::max);
    let mut dofs = DofMap {
        n_points,
        n_edges,
        n_bodies,
        unknown: vec![],
        free: vec![],
        weight: vec![],
        images: vec![],
    };
    let mut point_weight = vec![0.0; n_points];
    for e in edges {
        point_weight[e.tail] += 0.5 * e.rest_length / reference_length;
        point_weight[e.head] += 0.5 * e.rest_length / reference_length;
    }
    let mut weight = vec![0.0; dofs.n_full()];
    let mut is_free = vec![true; dofs.n_full()];
    let mut prescribed = Vec::new();
    for p in 0..n_points {
        for k in 0..3 {
            weight[3 * p + k] = point_weight[p];
            if let Some((delta, stage)) = prescribed_mask[3 * p + k] {
                is_free[3 * p + k] = false;
                prescribed.push(Prescribed {
                    dof: 3 * p + k,
                    base: x[p][k],
                    delta,
                    stage,
                });
            }
        }
    }
    for (e, ed) in edges.iter().enumerate() {
        weight[dofs.theta(e)] = ed.rest_length / reference_length;
    }
    for (b, body) in bodies.iter().enumerate() {
        for k in 0..4 {
            let i = dofs.body(b, k);
            weight[i] = point_weight[body.point];
            is_free[i] = if k < 3 {
                body.rotation_free[k]
            } else {
                body.pin_free
            };
        }
    }
    let mut unknown = vec![None; dofs.n_full()];
    let mut free = Vec::new();
    for i in 0..dofs.n_full() {
        if is_free[i] {
            unknown[i] = Some(free.len());
            free.push(i);
        }
    }
    dofs.unknown = unknown;
    dofs.free = free;
    dofs.weight = weight;
    Unknowns {
        dofs,
        is_free,
        prescribed,
        reference_length,
    }
}
