//! Evaluation of the total potential Pi = sum_stencils l W - lambda sum_loads F.(x - x0),
//! its gradient on the full DOFs and, on request, each stencil's dense Hessian in
//! its eight local variables (scattered later into the sparse system in a fixed
//! order, so the result does not depend on the number of threads).

use super::layout::{Family, FamilyLayout, Layout};
use super::pool::{Buffer, Pool};
use crate::energy::jet::FrameJet;
use crate::energy::term::{TermInput, TermKind};
use crate::structure::{constraints, FrameSource, State, Structure};
use rayon::prelude::*;

pub use crate::solver::Derivatives;

/// The total potential Pi (elastic energy plus the loads' potential), its derivatives to the order
/// asked, and the constraints, at one state.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The order it was evaluated to.
    pub order: Derivatives,
    /// Elastic energy (without the loads' potential).
    pub energy: f64,
    /// Potential of the dead loads, -lambda F.(x - x0) (x0 the initial positions).
    pub load_potential: f64,
    /// Gradient of energy + load potential on the full DOFs.
    pub grad: Buffer<f64>,
    /// Per stencil (with `Derivatives::Hessian`): the Hessian of its energy in its eight
    /// local variables, row-major; `layout.stencils[i].terms` maps them to DOFs.
    pub hessians: Buffer<[f64; 64]>,
    /// Per stencil (with `Derivatives::Gradient` or `Derivatives::Hessian`): the gradient of
    /// its energy in its eight local variables (the rods' own gradients are sums of them).
    pub stencil_grads: Buffer<[f64; 8]>,
    /// Constraint values and gradients; with `Derivatives::Hessian` each
    /// non-affine constraint's Hessian is in `constraint_hessians`.
    pub constraints: Vec<constraints::ConstraintEval>,
    /// The constraints' local Hessians (with `Derivatives::Hessian`), n x n
    /// row-major each, at their `hessian_start`; see [`Evaluation::constraint_hessian`].
    pub constraint_hessians: Buffer<f64>,
    /// Per point load (`Structure::loads`): its local gradient -lambda F.
    pub load_grads: Vec<[f64; 3]>,
    /// Per energy term of the structure (`Structure::terms`): its gradient in
    /// its local variables (with `Derivatives::Gradient` or higher) and its Hessian,
    /// n x n row-major (with `Derivatives::Hessian`); empty otherwise.
    pub term_grads: Vec<Vec<f64>>,
    /// Per energy term: its Hessian in its local variables, n x n row-major (with
    /// `Derivatives::Hessian`); empty otherwise.
    pub term_hessians: Vec<Vec<f64>>,
}

impl Evaluation {
    /// Term i's gradient in its local variables (`Layout::family(f).maps[i]`),
    /// with `Derivatives::Gradient` or higher.
    #[inline]
    pub fn local_gradient(&self, f: Family, i: usize) -> &[f64] {
        match f {
            Family::Stencils => &self.stencil_grads[i],
            Family::Loads => &self.load_grads[i],
            Family::Terms => &self.term_grads[i],
        }
    }

    /// Term i's Hessian in its local variables, width x width row-major, with
    /// `Derivatives::Hessian` (None for an affine family).
    #[inline]
    pub fn local_hessian(&self, f: Family, i: usize) -> Option<&[f64]> {
        match f {
            Family::Stencils => Some(&self.hessians[i]),
            Family::Loads => None,
            Family::Terms => Some(&self.term_hessians[i]),
        }
    }

    /// Constraint j's Hessian on its DOFs (n x n, row-major), if it was
    /// evaluated and the constraint is not affine.
    #[inline]
    pub fn constraint_hessian(&self, j: usize) -> Option<&[f64]> {
        let c = &self.constraints[j];
        let n = c.dofs.len();
        c.hessian_start
            .map(|a| &self.constraint_hessians[a..a + n * n])
    }
}

/// Problems at or above this many stencils are assembled in parallel.
const PARALLEL_STENCILS: usize = 2048;

/// Stencils per block. A block is evaluated in order, and the jet of an edge shared
/// by consecutive stencils (the B side of one is the A side of the next along a
/// rod) is computed once; blocks run in parallel above [`PARALLEL_STENCILS`]. The
/// values do not depend on the blocking (a shared jet is the same computation).
const BLOCK: usize = 256;

/// The energies of the stencils in `range`; with `Derivatives::Gradient` or higher
/// their gradients in the local variables go to `gs`, with `Derivatives::Hessian` their
/// local Hessians to `hs` (one per stencil of the range).
fn block(
    s: &Structure,
    st: &State,
    range: std::ops::Range<usize>,
    order: Derivatives,
    (gs, hs): (&mut [[f64; 8]], &mut [[f64; 64]]),
) -> Vec<f64> {
    let mut out = Vec::with_capacity(range.len());
    let second = order == Derivatives::Hessian;
    // jet buffers; `ja` holds the jet of edge `held` when the last B side was an edge
    let (mut ja, mut jb) = (FrameJet::zero(), FrameJet::zero());
    let mut held: Option<usize> = None;
    for (n, i) in range.enumerate() {
        let inp = st.stencil_input(s, i);
        let sten = &s.stencils[i];
        if !matches!((&sten.a, held), (FrameSource::Edge(e), Some(h)) if *e == h) {
            inp.a.jet_into(&mut ja, second);
        }
        inp.b.jet_into(&mut jb, second);
        match order {
            Derivatives::Energy => out.push(inp.energy_from_jets(&ja, &jb)),
            Derivatives::Gradient => {
                let r = inp.gradient_from_jets(&ja, &jb);
                gs[n] = r.g;
                out.push(r.v);
            }
            Derivatives::Hessian => {
                let r = inp.hessian_from_jets(&ja, &jb);
                for k in 0..8 {
                    hs[n][8 * k..8 * k + 8].copy_from_slice(&r.h[k]);
                }
                gs[n] = r.g;
                out.push(r.v);
            }
        }
        held = match sten.b {
            FrameSource::Edge(e) => {
                std::mem::swap(&mut ja, &mut jb);
                Some(e)
            }
            _ => None,
        };
    }
    out
}

/// Reused storage of evaluations: the stencils' Hessians and the gradients.
#[derive(Debug, Default)]
pub struct Pools {
    /// Stencils' 8 x 8 local Hessians, one `[f64; 64]` per stencil.
    pub hessians: Pool<[f64; 64]>,
    /// Stencils' local gradients, one `[f64; 8]` per stencil.
    pub gradients: Pool<[f64; 8]>,
    /// Vectors on the full DOFs (the gradient).
    pub vectors: Pool<f64>,
    /// The constraints' local Hessians, flat.
    pub constraint_hessians: Pool<f64>,
}

/// Evaluate at `st`, with storage from `pools`.
pub fn evaluate(
    s: &Structure,
    layout: &Layout,
    st: &State,
    order: Derivatives,
    pools: &Pools,
) -> Evaluation {
    let n_st = s.stencils.len();
    let mut hessians = if order == Derivatives::Hessian {
        pools.hessians.take(n_st, [0.0; 64], false)
    } else {
        Buffer::unpooled(vec![])
    };
    let mut stencil_grads = if order == Derivatives::Energy {
        Buffer::unpooled(vec![])
    } else {
        pools.gradients.take(n_st, [0.0; 8], false)
    };
    let range = |b: usize| b * BLOCK..((b + 1) * BLOCK).min(n_st);
    let n_blocks = n_st.div_ceil(BLOCK);
    // each block's slices of the local gradients and Hessians (empty when none are wanted)
    let grad_chunks: Vec<&mut [[f64; 8]]> = if order == Derivatives::Energy {
        (0..n_blocks).map(|_| &mut [][..]).collect()
    } else {
        stencil_grads.chunks_mut(BLOCK).collect()
    };
    let hess_chunks: Vec<&mut [[f64; 64]]> = if order == Derivatives::Hessian {
        hessians.chunks_mut(BLOCK).collect()
    } else {
        (0..n_blocks).map(|_| &mut [][..]).collect()
    };
    let chunks: Vec<_> = grad_chunks.into_iter().zip(hess_chunks).collect();
    // energy per stencil; local gradients and Hessians written in place
    let blocks: Vec<Vec<f64>> = if n_st >= PARALLEL_STENCILS {
        chunks
            .into_par_iter()
            .enumerate()
            .map(|(b, hs)| block(s, st, range(b), order, hs))
            .collect()
    } else {
        chunks
            .into_iter()
            .enumerate()
            .map(|(b, hs)| block(s, st, range(b), order, hs))
            .collect()
    };
    let mut energy = blocks.iter().flatten().sum::<f64>();
    let mut grad = pools.vectors.take(s.dofs.n_full(), 0.0, true);
    // per DOF, the families' local gradients in family and term order: the
    // same sums in parallel as in series
    if order != Derivatives::Energy {
        gather(
            &layout.stencils,
            &mut grad,
            n_st >= PARALLEL_STENCILS,
            |i, k| stencil_grads[i][k],
        );
    }
    let (mut load_potential, load_grads) = loads(s, st);
    gather(&layout.loads, &mut grad, false, |i, k| load_grads[i][k]);
    let (term_grads, term_hessians) = add_terms(s, st, order, &mut energy, &mut load_potential);
    if order != Derivatives::Energy {
        gather(&layout.terms, &mut grad, false, |i, k| term_grads[i][k]);
    }
    let (constraints, constraint_hessians) = constraint_evaluations(s, st, order, pools);
    Evaluation {
        order,
        energy,
        load_potential,
        grad,
        hessians,
        stencil_grads,
        load_grads,
        constraints,
        constraint_hessians,
        term_grads,
        term_hessians,
    }
}

/// The point dead loads at `st`: their potential -lambda sum F.(x - x0) (zero
/// at the initial positions x0) and each
/// one's local gradient -lambda F on its point's coordinates.
pub fn loads(s: &Structure, st: &State) -> (f64, Vec<[f64; 3]>) {
    let mut load_potential = 0.0;
    let mut grads = Vec::with_capacity(s.loads.len());
    for ld in &s.loads {
        let mut g = [0.0; 3];
        for k in 0..3 {
            let f = s.ramp(ld.stage, st.lambda) * ld.force[k];
            load_potential -= f * (st.x[ld.point][k] - ld.origin[k]);
            g[k] = -f;
        }
        grads.push(g);
    }
    (load_potential, grads)
}

/// grad[f] += sum of a family's local gradient entries on DOF f (`local(term,
/// local variable)` times the chain-rule coefficient), per DOF in term order.
fn gather(
    family: &FamilyLayout,
    grad: &mut [f64],
    parallel: bool,
    local: impl Fn(usize, usize) -> f64 + Sync,
) {
    if family.maps.is_empty() {
        return;
    }
    family.gather.add_into(grad, parallel, |entries, o| {
        for &(i, k, c) in entries {
            *o += f64::from(c) * local(i as usize, k as usize);
        }
    });
}

/// The structure's energy terms at `st`, in the order they were added: their
/// values added to the energy or the loads' potential (by kind); their local
/// gradients and Hessians returned.
#[allow(clippy::type_complexity)]
fn add_terms(
    s: &Structure,
    st: &State,
    order: Derivatives,
    energy: &mut f64,
    load_potential: &mut f64,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut grads = Vec::with_capacity(s.terms.len());
    let mut hessians = Vec::with_capacity(s.terms.len());
    for (i, t) in s.terms.iter().enumerate() {
        let (q, frames) = st.term_variables(s, i);
        let n = q.len();
        let mut g = vec![0.0; if order == Derivatives::Energy { 0 } else { n }];
        let mut h = vec![
            0.0;
            if order == Derivatives::Hessian {
                n * n
            } else {
                0
            }
        ];
        let input = TermInput {
            q: &q,
            frames: &frames,
            memory: st.term_memory(i),
            lambda: s.ramp(t.stage(), st.lambda),
        };
        let v = t.evaluate(
            &input,
            (order != Derivatives::Energy).then_some(&mut g[..]),
            (order == Derivatives::Hessian).then_some(&mut h[..]),
        );
        match t.kind() {
            TermKind::Elastic => *energy += v,
            TermKind::Load => *load_potential += v,
        }
        grads.push(g);
        hessians.push(h);
    }
    (grads, hessians)
}

/// Every constraint's value and gradient at `st`, and with
/// `Derivatives::Hessian` the Hessians of the non-affine ones into one flat
/// buffer (each at its `hessian_start`), in parallel like the stencils above
/// [`PARALLEL_STENCILS`] constraints (collect keeps the order: no dependence on
/// threads).
pub fn constraint_evaluations(
    s: &Structure,
    st: &State,
    order: Derivatives,
    pools: &Pools,
) -> (Vec<constraints::ConstraintEval>, Buffer<f64>) {
    let q = |d: usize| st.q(s, d);
    if order != Derivatives::Hessian {
        let evs = if s.constraints.len() >= PARALLEL_STENCILS {
            s.constraints
                .par_iter()
                .map(|c| constraints::evaluate(c, q, None, None))
                .collect()
        } else {
            s.constraints
                .iter()
                .map(|c| constraints::evaluate(c, q, None, None))
                .collect()
        };
        return (evs, Buffer::unpooled(vec![]));
    }
    let lens: Vec<usize> = s.constraints.iter().map(constraints::hessian_len).collect();
    let mut hessians = pools.constraint_hessians.take(lens.iter().sum(), 0.0, true);
    // each constraint's slice of the flat buffer, and where it starts
    let mut slices: Vec<(Option<usize>, &mut [f64])> = Vec::with_capacity(lens.len());
    let mut rest = &mut hessians[..];
    let mut start = 0;
    for &len in &lens {
        let (head, tail) = rest.split_at_mut(len);
        slices.push(((len > 0).then_some(start), head));
        rest = tail;
        start += len;
    }
    let one = |(c, (at, h)): (&constraints::Constraint, (Option<usize>, &mut [f64]))| {
        constraints::evaluate(c, q, at.map(|_| h), at)
    };
    let evs = if s.constraints.len() >= PARALLEL_STENCILS {
        s.constraints
            .par_iter()
            .zip(slices.into_par_iter())
            .map(one)
            .collect()
    } else {
        s.constraints.iter().zip(slices).map(one).collect()
    };
    (evs, hessians)
}
