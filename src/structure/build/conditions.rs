//! Phase 7 of building a structure: the constraints and the loads. Every edge
//! with a free end point is inextensible; where asked (Case 3 of the paper),
//! the rigid translation along an axis that no support fixes is removed by
//! fixing the mean of the supported points' coordinate there (its reaction is
//! zero by statics). A dead load acts at a rod end's point.

use super::bodies::Supports;
use super::nodes::Mesh;
use super::{BuildError, Network};
use crate::structure::constraints::{Inextensibility, LinearConstraint};
use crate::structure::{Constraint, Load};

/// Phase 7a: the constraints.
pub(super) fn constraints(
    net: &Network,
    mesh: &Mesh,
    is_free: &[bool],
    supports: &Supports,
) -> Vec<Constraint> {
    let (x, edges) = (&mesh.x, &mesh.edges);
    let n_edges = edges.len();
    let support_info = &supports.info;
    let prescribed_mask = &supports.prescribed_mask;
    let mut constraints: Vec<Constraint> = (0..n_edges)
        .filter(|&e| {
            (0..3).any(|k| is_free[3 * edges[e].tail + k] || is_free[3 * edges[e].head + k])
        })
        .map(|edge| {
            let (t, h) = (edges[edge].tail, edges[edge].head);
            // the position DOFs 3 p + k of tail and head (`DofMap::edge_positions`)
            let dofs = [3 * t, 3 * t + 1, 3 * t + 2, 3 * h, 3 * h + 1, 3 * h + 2];
            Constraint::Inextensible(Inextensibility::new(edge, dofs, edges[edge].rest_length))
        })
        .collect();
    if net.remove_free_translations {
        let pts: Vec<usize> = support_info.iter().map(|i| i.point).collect();
        for k in 0..3 {
            if pts.is_empty()
                || prescribed_mask
                    .iter()
                    .skip(k)
                    .step_by(3)
                    .any(|m| m.is_some())
            {
                continue;
            }
            let w = 1.0 / pts.len() as f64;
            let target = pts.iter().map(|&p| x[p][k]).sum::<f64>() * w;
            constraints.push(Constraint::Linear(LinearConstraint::new(
                pts.iter().map(|&p| (3 * p + k, w)).collect(),
                target,
            )));
        }
    }
    constraints
}

/// Phase 7b: the dead loads at their points (at an arc length: the node the
/// mesh placed there, or on a polyline one of its points).
pub(super) fn loads(net: &Network, mesh: &Mesh) -> Result<Vec<Load>, BuildError> {
    let out_rods = &mesh.rods;
    net.loads
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let rod = &out_rods[l.rod];
            let point = rod.points[super::nodes::node_of(rod, l.at, &format!("load {i}"))?];
            Ok(Load {
                point,
                force: l.force,
                origin: mesh.x[point],
                stage: l.stage,
            })
        })
        .collect()
}
