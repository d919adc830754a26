//! What a converged state exerts and carries: support reactions (the force and
//! moment the support exerts on the rod: R = dL/dx_p on a prescribed coordinate,
//! M = sum_k dL/dw_k f_k on a body), the generalized force conjugate to the
//! prescribed moves, the per-rod end force, and the strains along each rod.

use crate::evaluation::Evaluation;
use crate::structure::{State, Structure};
use nalgebra::Vector3;

/// The force and moment one support exerts on its rod at a converged state
/// (results.json `steps[].reactions[]`), in global components.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Reaction {
    /// The name of the supported rod.
    pub rod: String,
    /// Which end of the rod is supported: "start" (s = 0) or "end" (s = L), or
    /// "interior" for a support at arc length `s`.
    pub end: &'static str,
    /// The arc length of an interior support.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// R_k = dL/dx_k on each prescribed coordinate of the support point (L the
    /// Lagrangian Pi + mu.c), 0 on a free one; units of force (B per length^2).
    pub force: [f64; 3],
    /// M = sum_k dL/dw_k f_k over the prescribed rotation components of the
    /// support's body (f_k its axes); zero without a body; units of B per length.
    pub moment: [f64; 3],
}

/// Reactions at every support, from the Lagrangian gradient on the full DOFs.
pub fn reactions(s: &Structure, st: &State, g: &[f64]) -> Vec<Reaction> {
    s.supports
        .iter()
        .map(|sp| {
            let mut f = [0.0; 3];
            for (k, fk) in f.iter_mut().enumerate() {
                let dof = s.dofs.pos(sp.point, k);
                if s.dofs.unknown[dof].is_none() {
                    *fk = g[dof];
                }
            }
            let mut m = Vector3::zeros();
            if let Some(b) = sp.body {
                let fr = st.body_frames[b];
                for k in 0..3 {
                    let dof = s.dofs.body(b, k);
                    if s.dofs.unknown[dof].is_none() {
                        m += fr.column(k) * g[dof];
                    }
                }
            }
            Reaction {
                rod: s.rods[sp.rod].name.clone(),
                end: match (sp.s, sp.at_end) {
                    (Some(_), _) => "interior",
                    (None, true) => "end",
                    (None, false) => "start",
                },
                s: sp.s,
                force: f,
                moment: [m[0], m[1], m[2]],
            }
        })
        .collect()
}

/// sum over supports with a move of (reaction . move)/max|move|; None if nothing moves.
pub fn move_force(s: &Structure, reactions: &[Reaction]) -> Option<f64> {
    let maxmove = s
        .supports
        .iter()
        .map(|sp| sp.moves.norm())
        .fold(0.0, f64::max);
    if maxmove == 0.0 {
        return None;
    }
    Some(
        s.supports
            .iter()
            .zip(reactions)
            .map(|(sp, r)| Vector3::from(r.force).dot(&sp.moves) / maxmove)
            .sum(),
    )
}

/// The force rod `r`'s own terms (its stencils and its edges' inextensibility
/// constraints) put on point `p`: d(E_r + mu.c_r)/dx_p, with `g` the gradient of
/// the rod's stencils ([`rod_gradients`]). This is the force an outside agent
/// (support, joint, load) applies to that rod there.
fn rod_force_at(
    s: &Structure,
    st: &State,
    ev: &Evaluation,
    edge_constraint: &[Option<usize>],
    g: &[f64],
    r: usize,
    p: usize,
) -> Vector3<f64> {
    let mut f = Vector3::new(
        g[s.dofs.pos(p, 0)],
        g[s.dofs.pos(p, 1)],
        g[s.dofs.pos(p, 2)],
    );
    // the inextensibility constraints of the rod's edges at p
    let at_p = s.rods[r]
        .edges
        .iter()
        .filter(|&&e| s.edges[e].tail == p || s.edges[e].head == p);
    for j in at_p.filter_map(|&e| edge_constraint[e]) {
        add_constraint_force(s, st, ev, j, p, &mut f);
    }
    f
}

/// f += mu_j dc_j/dx_p: constraint j's force term on point p's coordinates.
fn add_constraint_force(
    s: &Structure,
    st: &State,
    ev: &Evaluation,
    j: usize,
    p: usize,
    f: &mut Vector3<f64>,
) {
    let (cev, mu) = (&ev.constraints[j], st.multipliers[j]);
    for (&d, &a) in cev.dofs.iter().zip(&cev.grad) {
        if d < 3 * s.n_points && d / 3 == p {
            f[d % 3] += mu * a;
        }
    }
}

/// Internal force of each rod in its last cell: the force its own terms put on
/// its end point ([`rod_force_at`]).
pub fn end_forces(s: &Structure, st: &State, ev: &Evaluation, grads: &[Vec<f64>]) -> Vec<[f64; 3]> {
    let ec = crate::structure::constraints::of_edges(s);
    s.rods
        .iter()
        .enumerate()
        .map(|(r, rod)| {
            let f = rod_force_at(s, st, ev, &ec, &grads[r], r, *rod.points.last().unwrap());
            [f[0], f[1], f[2]]
        })
        .collect()
}

/// What each joint exerts on each of its members, in global coordinates: the
/// force F_on_r = d(E_r + mu.c_r)/dx_p at the shared point ([`rod_force_at`]),
/// and the moment M_on_r = sum_k dE_r/dw_k f_k from the rotation variables of
/// the body the member meets (f_k the body axes). By equilibrium of the joint
/// the members' forces (and moments) sum to zero (with a support there, to its
/// reaction). A rod joined to itself reports the sum of its two members at
/// the first of them, and zero at the second.
pub fn joint_reactions(
    s: &Structure,
    st: &State,
    ev: &Evaluation,
    grads: &[Vec<f64>],
) -> Vec<Vec<[f64; 6]>> {
    let ec = crate::structure::constraints::of_edges(s);
    s.joints
        .iter()
        .map(|j| {
            let mut out = vec![[0.0; 6]; j.rods.len()];
            let mut seen: Vec<(usize, usize)> = Vec::new();
            for (m, (&r, &b)) in j.rods.iter().zip(&j.bodies).enumerate() {
                if seen.contains(&(r, b)) {
                    continue;
                }
                seen.push((r, b));
                let f = rod_force_at(s, st, ev, &ec, &grads[r], r, j.point);
                let fr = st.body_frames[b];
                let mut mo = Vector3::zeros();
                for k in 0..3 {
                    mo += fr.column(k) * grads[r][s.dofs.body(b, k)];
                }
                out[m] = [f[0], f[1], f[2], mo[0], mo[1], mo[2]];
            }
            out
        })
        .collect()
}

/// The gradient of each rod's own stencils on the full DOFs, from the stencils'
/// local gradients of an evaluation (with `Derivatives::Gradient` or higher).
pub fn rod_gradients(
    s: &Structure,
    ev: &crate::evaluation::Evaluation,
    layout: &crate::evaluation::Layout,
) -> Vec<Vec<f64>> {
    let mut g = vec![vec![0.0; s.dofs.n_full()]; s.rods.len()];
    for (i, stc) in s.stencils.iter().enumerate() {
        let map = &layout.stencils.maps[i];
        let local = ev.local_gradient(crate::evaluation::layout::Family::Stencils, i);
        for &(k, p, c) in &map.terms {
            g[stc.rod][map.dofs[p]] += c * local[k];
        }
    }
    g
}

/// Strain samples of one rod: (s, kappa1, kappa2, Omega) at each stencil.
pub fn rod_strains(s: &Structure, st: &State, r: usize) -> Vec<(f64, [f64; 3])> {
    s.stencils
        .iter()
        .enumerate()
        .filter(|(_, x)| x.rod == r)
        .map(|(i, x)| (x.s, st.strains(s, i)))
        .collect()
}

/// Strains (kappa1, Omega) at the joints of rod `r`, in order of s: the mean of
/// the two half-cell samples on either side of each joint (the sampling is
/// split there). Returns (s, kappa1, Omega).
pub fn joint_strains(s: &Structure, st: &State, r: usize) -> Vec<(f64, f64, f64)> {
    let strains = rod_strains(s, st, r);
    let tol = 1e-12 * s.reference_length;
    let mut at: Vec<f64> = s
        .joints
        .iter()
        .flat_map(|j| crate::structure::member_arc_lengths(&j.rods, &j.s, r))
        .collect();
    at.sort_by(f64::total_cmp);
    at.dedup_by(|a, b| (*a - *b).abs() <= tol);
    at.into_iter()
        .filter_map(|sj| {
            let near: Vec<_> = strains.iter().filter(|x| (x.0 - sj).abs() <= tol).collect();
            (!near.is_empty()).then(|| {
                let n = near.len() as f64;
                let k1 = near.iter().map(|x| x.1[0]).sum::<f64>() / n;
                let om = near.iter().map(|x| x.1[2]).sum::<f64>() / n;
                (sj, k1, om)
            })
        })
        .collect()
}

/// Largest relative edge-length error max |(|e| - l)/l|.
pub fn inextensibility_violation(s: &Structure, st: &State) -> f64 {
    s.edges
        .iter()
        .map(|e| ((st.x[e.head] - st.x[e.tail]).norm() - e.rest_length).abs() / e.rest_length)
        .fold(0.0, f64::max)
}

/// The internal force of every rod along every edge, in world axes: n_k, the
/// force that the part beyond edge k (larger arc length) exerts on the part
/// before it, so that n' + f = 0 for an external load f per length and a tip
/// force P gives n = P. The rod's own terms put the force -(g_j + sum mu
/// dc/dx_j) on node j; the terms entirely beyond the cut put no net force on
/// it (they are invariant under translation), so n_k is what the terms that
/// straddle edge k put on its head: the gradient in e_k of the cells on either
/// side of it (e_k = x_head - x_tail) and its inextensibility's mu dc/dx_head.
/// Local, so a closed rod's is found like an open one's (a suffix sum from an
/// end would need the force across its seam).
pub fn internal_forces(s: &Structure, st: &State, ev: &Evaluation) -> Vec<Vec<[f64; 3]>> {
    let edge_constraint = crate::structure::constraints::of_edges(s);
    let mut n: Vec<Vector3<f64>> = vec![Vector3::zeros(); s.edges.len()];
    for (i, stc) in s.stencils.iter().enumerate() {
        let local = ev.local_gradient(crate::evaluation::layout::Family::Stencils, i);
        for (side, off) in [(&stc.a, 0), (&stc.b, 4)] {
            if let crate::structure::FrameSource::Edge(e) = side {
                n[*e] += Vector3::new(local[off], local[off + 1], local[off + 2]);
            }
        }
    }
    for (e, ed) in s.edges.iter().enumerate() {
        if let Some(j) = edge_constraint[e] {
            add_constraint_force(s, st, ev, j, ed.head, &mut n[e]);
        }
    }
    s.rods
        .iter()
        .map(|rod| {
            rod.edges
                .iter()
                .map(|&e| [n[e][0], n[e][1], n[e][2]])
                .collect()
        })
        .collect()
}
