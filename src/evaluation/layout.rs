//! The chain rule of every energy term: which full degrees of freedom it
//! depends on and how its local variables map onto them (local variable =
//! sum of coef * DOF, coef = +-1). The assembly (gradient gather, KKT pattern
//! and scatter, symmetric expansion, reactions) works from these maps and the
//! terms' local gradients and Hessians only, whatever the kind of term:
//! - [`Family::Stencils`]: the bend-twist stencils, eight local variables,
//!   two sides of (e, theta) or (w, beta): e = x_head - x_tail for an edge
//!   side, the body's own variables otherwise (evaluated by their closed-form
//!   jets, `evaluate`);
//! - [`Family::Loads`]: the point dead loads, the three coordinates of their
//!   point (affine: no Hessian);
//! - [`Family::Terms`]: the plug-in terms (`energy::term::EnergyTerm`), their
//!   own DOFs in order, then four per frame they depend on, as a stencil side.

use crate::structure::{FrameSource, Structure};

/// How one term's local variables depend on the full DOFs: local variable =
/// sum of coef * DOF over its `terms`.
#[derive(Clone, Debug)]
pub struct TermMap {
    /// Full DOFs of the term (no repeats).
    pub dofs: Vec<usize>,
    /// (local variable, position in `dofs`, coefficient).
    pub terms: Vec<(usize, usize, f64)>,
    /// The number of local variables.
    pub width: usize,
    /// The first local variable of each triple that holds the world components
    /// of a vector (turned with the structure by a rotation R: an edge vector e,
    /// a point's coordinates); the other local variables are scalars or
    /// measured in bodies' own axes, and do not turn.
    pub vectors: Vec<usize>,
}

impl TermMap {
    /// Local variable `local` gets `coef` times full DOF `dof` (the DOF listed once).
    fn add(&mut self, local: usize, dof: usize, coef: f64) {
        let pos = match self.dofs.iter().position(|&x| x == dof) {
            Some(p) => p,
            None => {
                self.dofs.push(dof);
                self.dofs.len() - 1
            }
        };
        self.terms.push((local, pos, coef));
    }

    /// The four local variables from `off` on are a frame's: an edge side's
    /// e_k = x_head,k - x_tail,k (coefficients +1, -1) and theta, a body
    /// side's rotation w and its pin angle beta (the fourth variable of the
    /// body `pin_of`).
    pub fn add_frame(&mut self, s: &Structure, side: &FrameSource, off: usize) {
        let d = &s.dofs;
        match side {
            FrameSource::Edge(e) => {
                self.vectors.push(off);
                let ed = &s.edges[*e];
                for k in 0..3 {
                    self.add(off + k, d.pos(ed.head, k), 1.0);
                    self.add(off + k, d.pos(ed.tail, k), -1.0);
                }
                self.add(off + 3, d.theta(*e), 1.0);
            }
            FrameSource::Body { body, pin_of, .. } => {
                for k in 0..3 {
                    self.add(off + k, d.body(*body, k), 1.0);
                }
                self.add(off + 3, d.body(*pin_of, 3), 1.0);
            }
        }
    }

    /// The identity map of a term whose local variables are `dofs`, in order.
    pub fn identity(dofs: &[usize]) -> Self {
        TermMap {
            dofs: dofs.to_vec(),
            terms: (0..dofs.len()).map(|k| (k, k, 1.0)).collect(),
            width: dofs.len(),
            vectors: vec![],
        }
    }
}

/// The kinds of energy terms, in the order their contributions are summed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// The bend-twist stencils (`Structure::stencils`).
    Stencils,
    /// The point dead loads (`Structure::loads`).
    Loads,
    /// The plug-in terms (`Structure::terms`).
    Terms,
}

impl Family {
    /// Every family, in summation order.
    pub const ALL: [Family; 3] = [Family::Stencils, Family::Loads, Family::Terms];

    /// Whether the family's terms are affine in their local variables (no Hessian).
    pub fn is_affine(self) -> bool {
        self == Family::Loads
    }
}

/// The maps of one family of terms, and the same maps transposed for the
/// gradient gather.
#[derive(Clone, Debug)]
pub struct FamilyLayout {
    /// The map of each term of the family, in order.
    pub maps: Vec<TermMap>,
    /// Per full DOF, the (term, local variable, coefficient +-1) entries of the
    /// family's local gradients on it, in term order.
    pub gather: ByDof<(u32, u16, i8)>,
}

/// The DOF maps of all terms of a structure: the chain rule from their local
/// gradients and Hessians to the full DOFs, per [`Family`].
#[derive(Clone, Debug)]
pub struct Layout {
    /// The stencils' maps (eight local variables each), in order.
    pub stencils: FamilyLayout,
    /// The point loads' maps (the point's three coordinates).
    pub loads: FamilyLayout,
    /// The plug-in terms' maps (identity on their DOFs).
    pub terms: FamilyLayout,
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

impl FamilyLayout {
    /// The layout of a family with these maps.
    fn new(n_full: usize, maps: Vec<TermMap>) -> Self {
        let mut items = Vec::new();
        for (i, map) in maps.iter().enumerate() {
            for &(k, p, c) in &map.terms {
                assert!(c == 1.0 || c == -1.0, "layout coefficient {c}");
                let i = u32::try_from(i).expect("below 2^32 terms");
                let k = u16::try_from(k).expect("below 2^16 local variables");
                items.push((map.dofs[p], (i, k, c as i8)));
            }
        }
        let gather = ByDof::new(n_full, &items);
        FamilyLayout { maps, gather }
    }
}

impl Layout {
    /// The layout of `s`. A stencil's edge side: e_k = x_head,k - x_tail,k
    /// (coefficients +1, -1) and theta; a body side: its four variables. A
    /// load: its point's coordinates. A plug-in term: its DOFs.
    pub fn new(s: &Structure) -> Self {
        let d = &s.dofs;
        let stencils: Vec<TermMap> = s
            .stencils
            .iter()
            .map(|st| {
                let mut map = TermMap {
                    dofs: vec![],
                    terms: vec![],
                    width: 8,
                    vectors: vec![],
                };
                map.add_frame(s, &st.a, 0);
                map.add_frame(s, &st.b, 4);
                map
            })
            .collect();
        let loads = s
            .loads
            .iter()
            .map(|ld| TermMap {
                vectors: vec![0],
                ..TermMap::identity(&[d.pos(ld.point, 0), d.pos(ld.point, 1), d.pos(ld.point, 2)])
            })
            .collect();
        let terms = s
            .terms
            .iter()
            .map(|t| {
                let mut map = TermMap::identity(t.dofs());
                for f in t.frames() {
                    map.width += 4;
                    map.add_frame(s, f, map.width - 4);
                }
                map
            })
            .collect();
        Layout {
            stencils: FamilyLayout::new(d.n_full(), stencils),
            loads: FamilyLayout::new(d.n_full(), loads),
            terms: FamilyLayout::new(d.n_full(), terms),
        }
    }

    /// The layout of one family.
    pub fn family(&self, f: Family) -> &FamilyLayout {
        match f {
            Family::Stencils => &self.stencils,
            Family::Loads => &self.loads,
            Family::Terms => &self.terms,
        }
    }
}
