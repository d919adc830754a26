//! Which full degrees of freedom each stencil depends on, and how its eight
//! local variables (two sides of (e, theta) or (w, beta)) map onto them:
//! e = x_head - x_tail for an edge side, the body's own variables otherwise.

use crate::structure::{FrameSource, Structure};

/// How one stencil's eight local variables depend on the full DOFs: side A gives 0..4, side B 4..8,
/// each (e, theta) for an edge (e = x_head - x_tail) or (w1, w2, w3, beta) for a body; local
/// variable = sum of coef * DOF, coef = +-1.
#[derive(Clone, Debug)]
pub struct StencilMap {
    /// Full DOFs of the stencil (no repeats).
    pub dofs: Vec<usize>,
    /// (local variable 0..8, position in `dofs`, coefficient).
    pub terms: Vec<(usize, usize, f64)>,
}

/// The DOF maps of all stencils of a structure: the chain rule from their local gradients and
/// Hessians to the full DOFs.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The map of each stencil of `Structure::stencils`, in order.
    pub stencils: Vec<StencilMap>,
    /// The same maps transposed: per full DOF, the (stencil, local variable,
    /// coefficient +-1) terms of the stencils' gradients on it, in stencil order.
    pub gather: ByDof<(u32, u8, i8)>,
}

/// Entries grouped by full DOF, each DOF's in the order they were given: sums
/// over a DOF's entries taken in parallel over DOFs add in the same order as a
/// serial pass over the items, so the result does not depend on the threads.
#[derive(Clone, Debug)]
pub struct ByDof<T> {
    /// Entries of DOF f: `entries[start[f]..start[f + 1]]`.
    start: Vec<usize>,
    entries: Vec<T>,
}

impl<T: Copy + Default + Send + Sync> ByDof<T> {
    /// Group `(dof, entry)` pairs (DOFs below `n_full`), keeping their order per DOF.
    pub fn new(n_full: usize, items: &[(usize, T)]) -> Self {
        let mut start = vec![0usize; n_full + 1];
        for &(f, _) in items {
            start[f + 1] += 1;
        }
        for f in 0..n_full {
            start[f + 1] += start[f];
        }
        let mut next = start.clone();
        let mut entries = vec![T::default(); items.len()];
        for &(f, e) in items {
            entries[next[f]] = e;
            next[f] += 1;
        }
        ByDof { start, entries }
    }

    /// out[f] += sum(f's entries) for every DOF, the sum given by `add(entries, out[f])`;
    /// in parallel over chunks of DOFs if `parallel`.
    pub fn add_into(&self, out: &mut [f64], parallel: bool, add: impl Fn(&[T], &mut f64) + Sync) {
        const CHUNK: usize = 4096;
        let fill = |first: usize, out: &mut [f64]| {
            for (k, o) in out.iter_mut().enumerate() {
                let f = first + k;
                add(&self.entries[self.start[f]..self.start[f + 1]], o);
            }
        };
        if parallel {
            use rayon::prelude::*;
            out.par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, o)| fill(c * CHUNK, o));
        } else {
            fill(0, out);
        }
    }
}

impl Layout {
    /// The layout of `s`: for an edge side, e_k = x_head,k - x_tail,k (coefficients +1, -1) and
    /// theta; for a body side, its four variables.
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
                        FrameSource::Edge(e) => {
                            let ed = &s.edges[*e];
                            for k in 0..3 {
                                add(off + k, d.pos(ed.head, k), 1.0, &mut map);
                                add(off + k, d.pos(ed.tail, k), -1.0, &mut map);
                            }
                            add(off + 3, d.theta(*e), 1.0, &mut map);
                        }
                        FrameSource::Body { body, .. } => {
                            for k in 0..4 {
                                add(off + k, d.body(*body, k), 1.0, &mut map);
                            }
                        }
                    }
                }
                map
            })
            .collect();
        let mut items = Vec::new();
        for (i, map) in stencils.iter().enumerate() {
            for &(k, p, c) in &map.terms {
                assert!(c == 1.0 || c == -1.0, "layout coefficient {c}");
                let i = u32::try_from(i).expect("below 2^32 stencils");
                items.push((map.dofs[p], (i, k as u8, c as i8)));
            }
        }
        let gather = ByDof::new(d.n_full(), &items);
        Layout { stencils, gather }
    }
}
