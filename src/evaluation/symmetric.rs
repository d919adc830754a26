//! The evaluation of a whole structure at a symmetric state, from its symmetry
//! cell's (`structure::symmetry`), without evaluating the images.
//!
//! With g^j(r) the images of a representative r and R^j the turns:
//! - energy and load potential: k times the cell's (k the order);
//! - gradient, by equivariance: g[r] = sum_j (R^j)^T c[g^j(r)] for a point (the
//!   cell's gradient c holds its representative stencils' and loads' terms on
//!   whichever DOFs they touch), the plain sum for angles and body variables
//!   (measured in the bodies' own axes), and g[g^j(r)] = R^j g[r];
//! - stencil gradients and Hessians: the image g^j(s) of a representative
//!   stencil s has g' = T g and H' = T H T^T in its local variables, T = R^j
//!   on the vector triples of its map (`TermMap::vectors`: an edge side's e),
//!   I elsewhere (theta, a body side's (w, beta));
//! - the loads' local gradients -lambda F: evaluated directly;
//! - constraints: evaluated directly (they are cheap).

use super::evaluate::{constraint_evaluations, Evaluation, Pools};
use super::layout::Layout;
use super::pool::{Buffer, Pool};
use crate::structure::symmetry::SymmetryCell;
use crate::structure::{State, Structure};
use nalgebra::Vector3;

/// The evaluation of `s` at the symmetric state `st` from its cell's evaluation
/// `cell` there (with Hessians if the cell's has them).
pub fn expand(
    s: &Structure,
    layout: &Layout,
    sc: &SymmetryCell,
    cell: &Evaluation,
    st: &State,
    pools: &Pools,
) -> Evaluation {
    let k = sc.symmetry.order;
    let d = &s.dofs;
    let turns = sc.symmetry.turns();
    let mut grad = pools.vectors.take(d.n_full(), 0.0, true);
    // representatives: the orbit sums, turned back
    for (p, &(r, j)) in sc.point_orbit.iter().enumerate() {
        let c = Vector3::from_fn(|i, _| cell.grad[d.pos(p, i)]);
        let back = turns[j].transpose() * c;
        for i in 0..3 {
            grad[d.pos(r, i)] += back[i];
        }
    }
    for (e, &(r, _)) in sc.edge_orbit.iter().enumerate() {
        grad[d.theta(r)] += cell.grad[d.theta(e)];
    }
    for (b, &(r, _)) in sc.body_orbit.iter().enumerate() {
        for i in 0..4 {
            grad[d.body(r, i)] += cell.grad[d.body(b, i)];
        }
    }
    // images: turned copies
    for (p, &(r, j)) in sc.point_orbit.iter().enumerate() {
        if j > 0 {
            let v = turns[j] * Vector3::from_fn(|i, _| grad[d.pos(r, i)]);
            for i in 0..3 {
                grad[d.pos(p, i)] = v[i];
            }
        }
    }
    for (e, &(r, j)) in sc.edge_orbit.iter().enumerate() {
        if j > 0 {
            grad[d.theta(e)] = grad[d.theta(r)];
        }
    }
    for (b, &(r, j)) in sc.body_orbit.iter().enumerate() {
        if j > 0 {
            for i in 0..4 {
                grad[d.body(b, i)] = grad[d.body(r, i)];
            }
        }
    }
    // the images' local variables: T = R^j on each vector triple of the term's
    // map (`TermMap::vectors`), I elsewhere; a signed permutation for quarter
    // and half turns: T[a][perm[a]] = sign[a]
    let local_turn = |i: usize, j: usize| {
        let mut perm: [usize; 8] = std::array::from_fn(|a| a);
        let mut sign = [1.0; 8];
        for &off in &layout.stencils.maps[i].vectors {
            for a in 0..3 {
                let c = (0..3)
                    .find(|&c| turns[j][(a, c)] != 0.0)
                    .expect("a signed permutation");
                perm[off + a] = off + c;
                sign[off + a] = turns[j][(a, c)];
            }
        }
        (perm, sign)
    };
    let stencil_grads = by_orbit(sc, &cell.stencil_grads, &pools.gradients, |i, j, g| {
        let (perm, sign) = local_turn(i, j);
        std::array::from_fn(|a| sign[a] * g[perm[a]])
    });
    let hessians = by_orbit(sc, &cell.hessians, &pools.hessians, |i, j, h| {
        let (perm, sign) = local_turn(i, j);
        std::array::from_fn(|ab| {
            let (a, b) = (ab / 8, ab % 8);
            sign[a] * sign[b] * h[8 * perm[a] + perm[b]]
        })
    });
    let (constraints, constraint_hessians) = constraint_evaluations(s, st, cell.order, pools);
    Evaluation {
        order: cell.order,
        energy: k as f64 * cell.energy,
        load_potential: k as f64 * cell.load_potential,
        grad,
        hessians,
        stencil_grads,
        // the loads' local gradients -lambda F: evaluated directly, like the constraints
        load_grads: super::evaluate::loads(s, st).1,
        constraints,
        constraint_hessians,
        // a structure with energy terms has no symmetry cell (`Structure::add_term`)
        term_grads: vec![],
        term_hessians: vec![],
    }
}

/// A per-stencil buffer of the whole structure from the cell's (empty if that is
/// empty): each representative's value, turned into its image g^j(s) by
/// `turn(stencil, j, value)`.
fn by_orbit<const N: usize>(
    sc: &SymmetryCell,
    cell: &[[f64; N]],
    pool: &Pool<[f64; N]>,
    turn: impl Fn(usize, usize, &[f64; N]) -> [f64; N],
) -> Buffer<[f64; N]> {
    if cell.is_empty() {
        return Buffer::unpooled(vec![]);
    }
    let mut out = pool.take(sc.stencil_orbit.len(), [0.0; N], false);
    for (i, &(r, j)) in sc.stencil_orbit.iter().enumerate() {
        let v = &cell[sc.cell_stencil[r].expect("a representative")];
        out[i] = if j == 0 { *v } else { turn(i, j, v) };
    }
    out
}
