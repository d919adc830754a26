//! Phase 5 of building a structure: the bend-twist stencils. Between two
//! consecutive edges of a rod a full cell (Voronoi length (l_(k-1) + l_k)/2);
//! a body at a node splits the rod there into two half-cells (length l/2),
//! one on each side, so that the moment jump at a joint or an end is never
//! straddled by a stencil (dropping the end half-cells is first order). A
//! closed rod has no ends: its cells across the seam (s = 0 = L) join its last
//! edge to its first, side B turned about its d3 by the seam's twist.

use super::nodes::Mesh;
use crate::structure::{FrameSource, Stencil};

/// The stencils of every rod, with zero rest strains (set later for `rest: initial`).
pub(super) fn stencils(
    mesh: &Mesh,
    specs: &[super::RodSpec],
    attach_at: &[Vec<Option<FrameSource>>],
) -> Vec<Stencil> {
    let (out_rods, edges) = (&mesh.rods, &mesh.edges);
    let mut stencils = Vec::new();
    for (r, rod) in out_rods.iter().enumerate() {
        let l = |k: usize| edges[rod.edges[k]].rest_length;
        let ne = rod.edges.len();
        let cell = |a: FrameSource, b: FrameSource, length: f64, k: usize| Stencil {
            a,
            b,
            length,
            rest: [0.0; 3],
            rod: r,
            s: rod.s_nodes[k],
            seam_twist: None,
        };
        // a closed rod: node ne is node 0, whose cells come last (across the seam)
        let nodes = if rod.closed { 1..ne + 1 } else { 0..ne + 1 };
        for k in nodes {
            let seam = rod.closed && k == ne;
            let (before, after) = (k - usize::from(k > 0), if seam { 0 } else { k });
            let twist = seam.then_some(specs[r].twist);
            match &attach_at[r][rod.node(k)] {
                Some(side) => {
                    if k > 0 {
                        stencils.push(Stencil {
                            seam_twist: twist,
                            ..cell(
                                FrameSource::Edge(rod.edges[before]),
                                side.clone(),
                                0.5 * l(before),
                                k,
                            )
                        });
                    }
                    if after < ne {
                        stencils.push(cell(
                            side.clone(),
                            FrameSource::Edge(rod.edges[after]),
                            0.5 * l(after),
                            k,
                        ));
                    }
                }
                None if k > 0 && after < ne => stencils.push(Stencil {
                    seam_twist: twist,
                    ..cell(
                        FrameSource::Edge(rod.edges[before]),
                        FrameSource::Edge(rod.edges[after]),
                        0.5 * (l(before) + l(after)),
                        k,
                    )
                }),
                None => {}
            }
        }
    }
    stencils
}
