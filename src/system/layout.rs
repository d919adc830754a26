//! Which full degrees of freedom each stencil depends on, and how its eight
//! local variables (two sides of (e, theta) or (w, beta)) map onto them:
//! e = x_head - x_tail for an edge side, the body's own variables otherwise.

use crate::structure::{Side, Structure};

#[derive(Clone, Debug)]
pub struct StencilMap {
    /// Full DOFs of the stencil (no repeats).
    pub dofs: Vec<usize>,
    /// (local variable 0..8, position in `dofs`, coefficient).
    pub terms: Vec<(usize, usize, f64)>,
}

#[derive(Clone, Debug)]
pub struct Layout {
    pub stencils: Vec<StencilMap>,
}

impl Layout {
    pub fn new(s: &Structure) -> Self {
        let d = &s.dofs;
        let stencils = s
            .stencils
            .iter()
            .map(|st| {
                let mut map = StencilMap {
                    dofs: vec![],
                    terms: vec![],
                };
                let add = |local: usize, dof: usize, coef: f64, m: &mut StencilMap| {
                    let pos = match m.dofs.iter().position(|&x| x == dof) {
                        Some(p) => p,
                        None => {
                            m.dofs.push(dof);
                            m.dofs.len() - 1
                        }
                    };
                    m.terms.push((local, pos, coef));
                };
                for (side, off) in [(&st.a, 0usize), (&st.b, 4usize)] {
                    match side {
                        Side::Edge(e) => {
                            let ed = &s.edges[*e];
                            for k in 0..3 {
                                add(off + k, d.pos(ed.head, k), 1.0, &mut map);
                                add(off + k, d.pos(ed.tail, k), -1.0, &mut map);
                            }
                            add(off + 3, d.theta(*e), 1.0, &mut map);
                        }
                        Side::Body { body, .. } => {
                            for k in 0..4 {
                                add(off + k, d.body(*body, k), 1.0, &mut map);
                            }
                        }
                    }
                }
                map
            })
            .collect();
        Layout { stencils }
    }
}
