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
    /// The same maps transposed: per full DOF, the (stencil, local variable,
    /// coefficient) terms of the stencils' gradients on it, in stencil order.
    pub gather: GradientGather,
}

/// Per full DOF f, the terms of sum_s sum_k c T_s[k, f] g_s[k] in stencil order:
/// the gradient on f summed in the same order as a serial pass over the
/// stencils, so a DOF-parallel sum is bit-identical to it.
#[derive(Clone, Debug)]
pub struct GradientGather {
    /// Terms of DOF f: `terms[start[f]..start[f + 1]]`.
    pub start: Vec<usize>,
    /// (stencil, local variable, coefficient +-1).
    pub terms: Vec<(u32, u8, i8)>,
}

impl GradientGather {
    fn new(n_full: usize, stencils: &[StencilMap]) -> Self {
        let mut start = vec![0usize; n_full + 1];
        for map in stencils {
            for &(_, p, _) in &map.terms {
                start[map.dofs[p] + 1] += 1;
            }
        }
        for f in 0..n_full {
            start[f + 1] += start[f];
        }
        let mut next = start.clone();
        let mut terms = vec![(0u32, 0u8, 0i8); start[n_full]];
        for (i, map) in stencils.iter().enumerate() {
            for &(k, p, c) in &map.terms {
                let f = map.dofs[p];
                assert!(c == 1.0 || c == -1.0, "layout coefficient {c}");
                terms[next[f]] = (
                    u32::try_from(i).expect("below 2^32 stencils"),
                    k as u8,
                    c as i8,
                );
                next[f] += 1;
            }
        }
        GradientGather { start, terms }
    }

    /// Sum of the stencils' local gradients `g` onto the DOFs `first..first + out.len()`.
    pub fn sum_into(&self, g: &[[f64; 8]], first: usize, out: &mut [f64]) {
        for (n, o) in out.iter_mut().enumerate() {
            let f = first + n;
            for &(i, k, c) in &self.terms[self.start[f]..self.start[f + 1]] {
                *o += f64::from(c) * g[i as usize][k as usize];
            }
        }
    }
}

impl Layout {
    pub fn new(s: &Structure) -> Self {
        let d = &s.dofs;
        let stencils: Vec<StencilMap> = s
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
        let gather = GradientGather::new(d.n_full(), &stencils);
        Layout { stencils, gather }
    }
}
