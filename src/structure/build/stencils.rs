//! Phase 5 of building a structure: the bend-twist stencils. Between two
//! consecutive edges of a rod a full cell (Voronoi length (l_(k-1) + l_k)/2);
//! a body at a node splits the rod there into two half-cells (length l/2),
//! one on each side, so that the moment jump at a joint or an end is never
//! straddled by a stencil (dropping the end half-cells is first order).

use super::nodes::Mesh;
use crate::structure::{FrameSource, Stencil};

/// The stencils of every rod, with zero rest strains (set later for `rest: initial`).
pub(super) fn stencils(mesh: &Mesh, attach_at: &[Vec<Option<FrameSource>>]) -> Vec<Stencil> {
    let (out_rods, edges) = (&mesh.rods, &mesh.edges);
    let mut stencils = Vec::new();
    for (r, rod) in out_rods.iter().enumerate() {
        let l = |k: usize| edges[rod.edges[k]].rest_length;
        let ne = rod.edges.len();
        for k in 0..=ne {
            match &attach_at[r][k] {
                Some(side) => {
                    if k > 0 {
                        stencils.push(Stencil {
                            a: FrameSource::Edge(rod.edges[k - 1]),
                            b: side.clone(),
                            length: 0.5 * l(k - 1),
                            rest: [0.0; 3],
                            rod: r,
                            s: rod.s_nodes[k],
                        });
                    }
                    if k < ne {
                        stencils.push(Stencil {
                            a: side.clone(),
                            b: FrameSource::Edge(rod.edges[k]),
                            length: 0.5 * l(k),
                            rest: [0.0; 3],
                            rod: r,
                            s: rod.s_nodes[k],
                        });
                    }
                }
                None if k > 0 && k < ne => stencils.push(Stencil {
                    a: FrameSource::Edge(rod.edges[k - 1]),
                    b: FrameSource::Edge(rod.edges[k]),
                    length: 0.5 * (l(k - 1) + l(k)),
                    rest: [0.0; 3],
                    rod: r,
                    s: rod.s_nodes[k],
                }),
                None => {}
            }
        }
    }
    stencils
}
