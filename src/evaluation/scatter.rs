//! Assembly of the KKT values (upper triangle, slots of `kkt::Pattern`) from an
//! evaluation:
//!
//!   K = sum_terms T_t^T H_t T_t + sum_j (mu_j Hess c_j + rho grad c_j grad c_j^T) - sigma D,
//!   A_j = grad c_j,
//!
//! with H_t a term's Hessian in its local variables and T_t its chain rule
//! (`layout::TermMap`, entries +-1), for every non-affine family of terms
//! (stencils, plug-in terms), then the constraints. Each term and constraint
//! knows the slots it adds to, sorted by slot. For large problems the slots are
//! split into fixed ranges and each range is filled by one task, visiting the
//! terms and constraints that touch it in their order: every slot receives its
//! contributions in the same order as in the serial loop, so the values are
//! bit-identical whatever the number of threads.

use super::layout::{Family, TermMap};
use super::{Buffer, Evaluation, Layout, Pool};
use crate::solver::kkt::Pattern;
use crate::structure::Structure;
use rayon::prelude::*;

/// One contribution of a term's local Hessian: vals[slot] += coef * h[kl].
/// coef is a sum of products of the +-1 chain-rule coefficients, a small integer;
/// packed into 8 bytes, since the assembly streams these once per Newton iteration.
#[derive(Clone, Copy, Debug)]
struct HessianTerm {
    slot: u32,
    kl: u16,
    coef: i8,
}

/// One contribution of a constraint: vals[slot] += coef * (its gradient entry p,
/// or its Hessian entry (p, q) and rho grad_p grad_q); coef is the chain-rule
/// coefficient of the unknowns (1, or an image's +-1 in a symmetry cell). Packed
/// in 12 bytes, like [`HessianTerm`]: the assembly streams these once per Newton iteration.
#[derive(Clone, Copy, Debug)]
struct ConstraintTerm {
    slot: u32,
    p: u16,
    q: u16,
    coef: i8,
}

/// A term's slot and chain-rule coefficient, packed: the coefficient is a small
/// integer (a sum of products of +-1).
fn packed(slot: usize, coef: f64) -> (u32, i8) {
    assert!(
        coef == coef.round() && coef.abs() <= 127.0,
        "chain-rule coefficient {coef}"
    );
    (
        u32::try_from(slot).expect("KKT pattern below 2^32 entries"),
        coef as i8,
    )
}

impl HessianTerm {
    fn new(slot: usize, kl: usize, coef: f64) -> Self {
        let (slot, coef) = packed(slot, coef);
        HessianTerm {
            slot,
            kl: u16::try_from(kl).expect("terms of at most 255 local variables"),
            coef,
        }
    }
}

impl ConstraintTerm {
    fn new(slot: usize, p: usize, q: usize, coef: f64) -> Self {
        let (slot, coef) = packed(slot, coef);
        ConstraintTerm {
            slot,
            // inextensibility: 6 DOFs; linear (Case 3's centring): one per support,
            // at most 2 per rod of an assembly of at most 1000 pairs
            p: u16::try_from(p).expect("constraints of at most 65535 DOFs"),
            q: u16::try_from(q).expect("constraints of at most 65535 DOFs"),
            coef,
        }
    }
}

/// The terms of one slot range: (item, first term, end) runs into the sorted term
/// lists of each family's terms, the constraints' Jacobian entries and their Hessian entries.
struct Part {
    start: usize,
    families: Vec<Vec<(u32, u32, u32)>>,
    jacobian: Vec<(u32, u32, u32)>,
    hessian: Vec<(u32, u32, u32)>,
}

/// Problems with at least this many stencils are scattered in parallel.
const PARALLEL_STENCILS: usize = 2048;
/// Slot ranges of a parallel scatter (fixed: the result does not depend on it).
const PARTS: usize = 16;

/// The slot maps from an evaluation to the KKT values: for each term of each
/// non-affine family and each constraint, the slot of each entry of its local
/// Hessian (and a constraint's Jacobian) with its chain-rule coefficient to the
/// unknowns (a symmetry cell's images included), and the fixed slot ranges of a
/// parallel scatter.
pub struct Scatter {
    nnz: usize,
    /// Per non-affine family, per term: its Hessian entries, by slot.
    families: Vec<(Family, Vec<Vec<HessianTerm>>)>,
    /// Per constraint: its Jacobian entries (p = local index), by slot.
    jacobian: Vec<Vec<ConstraintTerm>>,
    /// Per constraint: its Hessian entries (p, q local indices), by slot.
    hessian: Vec<Vec<ConstraintTerm>>,
    /// Slot of each diagonal entry.
    pub diag: Vec<usize>,
    parts: Vec<Part>,
}

/// For each slot-sorted list, the run [a, b) of its entries with slots in
/// [start, end), as (list, a, b) for the non-empty ones.
fn runs<T>(
    lists: &[Vec<T>],
    slot: impl Fn(&T) -> usize,
    start: usize,
    end: usize,
) -> Vec<(u32, u32, u32)> {
    let mut out = Vec::new();
    for (i, list) in lists.iter().enumerate() {
        let a = list.partition_point(|t| slot(t) < start);
        let b = list.partition_point(|t| slot(t) < end);
        if a < b {
            out.push((i as u32, a as u32, b as u32));
        }
    }
    out
}

/// The Hessian entries of one term through its chain rule `map` to the
/// unknowns (`unknowns[p]`: DOF `map.dofs[p]` as (unknown, coefficient)
/// terms): ((slot, kl), coefficient) with kl canonical (k <= l, h symmetric),
/// summed per (slot, kl), zeros dropped, sorted by slot.
fn hessian_terms(
    map: &TermMap,
    unknowns: &[Vec<(usize, f64)>],
    pattern: &Pattern,
) -> Vec<HessianTerm> {
    let w = map.width;
    let mut acc: Vec<((usize, usize), f64)> = Vec::new();
    for &(k, p, c) in &map.terms {
        for &(l, q, e) in &map.terms {
            for &(a, ca) in &unknowns[p] {
                for &(b, cb) in &unknowns[q] {
                    if a <= b {
                        let kl = w * k.min(l) + k.max(l);
                        acc.push(((pattern.slot(a, b), kl), c * e * ca * cb));
                    }
                }
            }
        }
    }
    acc.sort_by_key(|t| t.0);
    acc.chunk_by(|x, y| x.0 == y.0)
        .map(|run| (run[0].0, run.iter().map(|t| t.1).sum::<f64>()))
        .filter(|&(_, coef)| coef != 0.0)
        .map(|((slot, kl), coef)| HessianTerm::new(slot, kl, coef))
        .collect()
}

impl Scatter {
    /// `cons_dofs[j]`: the full DOFs of constraint j in the order of its gradient.
    pub fn new(
        s: &Structure,
        layout: &Layout,
        pattern: &Pattern,
        cons_dofs: &[Vec<usize>],
    ) -> Self {
        let n_parts = if layout.stencils.maps.len() >= PARALLEL_STENCILS {
            PARTS
        } else {
            1
        };
        Self::partitioned(s, layout, pattern, cons_dofs, n_parts)
    }

    /// With the slots split into `n_parts` ranges.
    fn partitioned(
        s: &Structure,
        layout: &Layout,
        pattern: &Pattern,
        cons_dofs: &[Vec<usize>],
        n_parts: usize,
    ) -> Self {
        let d = &s.dofs;
        let n = pattern.n_primal;
        let families: Vec<(Family, Vec<Vec<HessianTerm>>)> = Family::ALL
            .iter()
            .filter(|f| !f.is_affine())
            .map(|&f| {
                let lists = layout
                    .family(f)
                    .maps
                    .iter()
                    .map(|map| {
                        // each DOF as unknowns (with their coefficients in a symmetry cell)
                        let unknowns: Vec<Vec<(usize, f64)>> =
                            map.dofs.iter().map(|&f| d.unknown_terms(f)).collect();
                        hessian_terms(map, &unknowns, pattern)
                    })
                    .collect();
                (f, lists)
            })
            .collect();
        let mut jacobian = Vec::new();
        let mut hessian = Vec::new();
        for (j, cd) in cons_dofs.iter().enumerate() {
            let k = cd.len();
            let mut a = Vec::new();
            let mut h = Vec::new();
            let unknowns: Vec<Vec<(usize, f64)>> = cd.iter().map(|&f| d.unknown_terms(f)).collect();
            for p in 0..k {
                for &(u, cu) in &unknowns[p] {
                    a.push(ConstraintTerm::new(pattern.slot(u, n + j), p, 0, cu));
                    for q in 0..k {
                        for &(w, cw) in &unknowns[q] {
                            if u <= w {
                                h.push(ConstraintTerm::new(pattern.slot(u, w), p, q, cu * cw));
                            }
                        }
                    }
                }
            }
            a.sort_by_key(|x| x.slot);
            h.sort_by_key(|x| x.slot);
            jacobian.push(a);
            hessian.push(h);
        }
        let diag = (0..pattern.dim).map(|i| pattern.slot(i, i)).collect();
        let nnz = pattern.row_idx.len();
        let parts = (0..n_parts)
            .map(|k| {
                let (start, end) = (k * nnz / n_parts, (k + 1) * nnz / n_parts);
                Part {
                    start,
                    families: families
                        .iter()
                        .map(|(_, lists)| runs(lists, |t| t.slot as usize, start, end))
                        .collect(),
                    jacobian: runs(&jacobian, |t| t.slot as usize, start, end),
                    hessian: runs(&hessian, |t| t.slot as usize, start, end),
                }
            })
            .collect();
        Scatter {
            nnz,
            families,
            jacobian,
            hessian,
            diag,
            parts,
        }
    }

    /// The KKT values at an evaluation with Hessians, multipliers `mult`, penalty
    /// `rho`, and the reduced Hessian shifted by -sigma D (`metric` = D's diagonal).
    pub fn values(
        &self,
        ev: &Evaluation,
        mult: &[f64],
        sigma: f64,
        rho: f64,
        metric: &[f64],
        pool: &Pool<f64>,
    ) -> Buffer<f64> {
        let mut v = pool.take(self.nnz, 0.0, false);
        let fill = |part: &Part, out: &mut [f64]| {
            out.fill(0.0);
            let at = |slot: usize| slot - part.start;
            for ((family, lists), runs) in self.families.iter().zip(&part.families) {
                for &(i, a, b) in runs {
                    let h = ev
                        .local_hessian(*family, i as usize)
                        .expect("an evaluation with Hessians");
                    for t in &lists[i as usize][a as usize..b as usize] {
                        out[at(t.slot as usize)] += f64::from(t.coef) * h[t.kl as usize];
                    }
                }
            }
            for &(j, a, b) in &part.jacobian {
                let c = &ev.constraints[j as usize];
                for t in &self.jacobian[j as usize][a as usize..b as usize] {
                    out[at(t.slot as usize)] += f64::from(t.coef) * c.grad[t.p as usize];
                }
            }
            for &(j, a, b) in &part.hessian {
                let c = &ev.constraints[j as usize];
                for t in &self.hessian[j as usize][a as usize..b as usize] {
                    let (p, q) = (t.p as usize, t.q as usize);
                    let mut x = rho * c.grad[p] * c.grad[q];
                    if let Some(h) = ev.constraint_hessian(j as usize) {
                        x += mult[j as usize] * h[p * c.dofs.len() + q];
                    }
                    out[at(t.slot as usize)] += f64::from(t.coef) * x;
                }
            }
        };
        // the slot ranges as disjoint slices
        let mut chunks = Vec::with_capacity(self.parts.len());
        let mut rest = &mut v[..];
        for (k, part) in self.parts.iter().enumerate() {
            let end = self.parts.get(k + 1).map_or(self.nnz, |p| p.start);
            let (head, tail) = rest.split_at_mut(end - part.start);
            chunks.push(head);
            rest = tail;
        }
        if self.parts.len() > 1 {
            self.parts
                .par_iter()
                .zip(chunks.into_par_iter())
                .for_each(|(part, out)| fill(part, out));
        } else {
            for (part, out) in self.parts.iter().zip(chunks) {
                fill(part, out);
            }
        }
        for (i, &m) in metric.iter().enumerate() {
            v[self.diag[i]] -= sigma * m;
        }
        v
    }

    /// Add the constraint Jacobian A (the (unknown, multiplier) entries) to `v`.
    pub fn add_jacobian(&self, ev: &Evaluation, v: &mut [f64]) {
        for (c, entries) in ev.constraints.iter().zip(&self.jacobian) {
            for t in entries {
                v[t.slot as usize] += f64::from(t.coef) * c.grad[t.p as usize];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::Derivatives;
    use crate::structure::constraints::constraint_dofs;

    /// The split into slot ranges changes nothing, bit for bit.
    #[test]
    fn partitioned_scatter_equals_the_serial_one() {
        let text = crate::scene::workloads::case_scene(1, 4, 10);
        let pb = crate::driver::problem(&crate::scene::parse(text.as_bytes()).unwrap()).unwrap();
        let s = &pb.structure;
        let sys = crate::evaluation::System::new(s);
        let mut st = pb.state.clone();
        st.set_lambda(s, 0.3);
        st.multipliers
            .iter_mut()
            .enumerate()
            .for_each(|(j, m)| *m = 0.1 * j as f64);
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        let cons: Vec<Vec<usize>> = s.constraints.iter().map(constraint_dofs).collect();
        let pattern = &sys.fact.pattern;
        let serial = Scatter::partitioned(s, &sys.layout, pattern, &cons, 1);
        let split = Scatter::partitioned(s, &sys.layout, pattern, &cons, 7);
        let pool = Pool::new();
        let a = serial.values(&ev, &st.multipliers, 0.2, 3.0, &sys.metric, &pool);
        let b = split.values(&ev, &st.multipliers, 0.2, 3.0, &sys.metric, &pool);
        assert!(a
            .iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a.iter().any(|x| *x != 0.0));
    }
}
