//! Holonomic constraints c(q) = 0, enforced exactly with Lagrange multipliers.
//!
//! Inextensibility of edge (tail, head) with rest length l:
//!   c = (|e|^2 - l^2)/(2 l),  e = x_head - x_tail   (a length; c = |e| - l to first order)
//!   dc/dx_head = e/l = -dc/dx_tail,   d2c = (1/l) [[I, -I], [-I, I]].
//! Linear constraints c = sum_k a_k q_k - target (e.g. a centroid) have no Hessian.
//! Constraints defined outside rodnet are plug-ins ([`ConstraintTerm`], added
//! with `Structure::add_constraint`): their value, gradient and dense Hessian on
//! a few full DOFs, as for energy terms.
//!
//! Inequalities (contact) are not constraints of this kind: they would enter
//! either as an active set (a plug-in constraint switched on and off between
//! steps, the inertia counted on the active ones) or as a barrier energy term
//! (`energy::term::EnergyTerm`); see ARCHITECTURE.md.

use nalgebra::Vector3;
use smallvec::SmallVec;
use std::sync::Arc;

/// A holonomic constraint c(q) = 0 defined outside rodnet, on a few full DOFs
/// (`structure::DofMap`: positions, edge angles, body rotation increments).
pub trait ConstraintTerm: Send + Sync + std::fmt::Debug {
    /// The full DOFs c depends on, without repeats, in the order of its local variables.
    fn dofs(&self) -> &[usize];

    /// c at local values `q` (one per DOF); dc/dq written into `grad` (length n,
    /// zeroed) and, when given, d2c/dq2 into `hess` (n x n, row-major, zeroed).
    /// Scale c like a length (the residual divides constraint values by L), so
    /// that its multiplier mu is a force: the constraint acts on the structure
    /// with -mu dc/dq (an edge's multiplier is its tension).
    fn evaluate(&self, q: &[f64], grad: &mut [f64], hess: Option<&mut [f64]>) -> f64;
}

/// A holonomic constraint c(q) = 0 on the full DOFs, with one Lagrange multiplier in the KKT
/// system.
#[derive(Clone, Debug)]
pub enum Constraint {
    /// Inextensibility of an edge: c = (|e|^2 - l^2)/(2 l), e = x_head - x_tail, l its rest length
    /// (a length: |e| - l to first order; its multiplier is the edge's tension).
    Inextensible {
        /// The edge (index in `Structure::edges`).
        edge: usize,
    },
    /// A linear constraint c = sum_k a_k q_k - target, without Hessian: Case 3's fixed mean of the
    /// supported points' coordinate along an axis that no support fixes.
    Linear {
        /// (full DOF q_k, coefficient a_k) pairs: for the mean of n coordinates a_k = 1/n.
        terms: Vec<(usize, f64)>,
        /// The value sum_k a_k q_k is held at (the initial mean).
        target: f64,
    },
    /// A plug-in constraint ([`ConstraintTerm`]).
    Custom(Arc<dyn ConstraintTerm>),
}

/// A constraint's value, gradient on its full DOFs and Hessian on them. Inline
/// storage for the six DOFs of an edge: evaluating the constraints allocates nothing.
#[derive(Clone, Debug)]
pub struct ConstraintEval {
    /// The value c(q), a length (for inextensibility |e| - l to first order).
    pub value: f64,
    /// The full DOFs c depends on: (x_tail, x_head), 3 + 3 components, for inextensibility; the
    /// terms' DOFs for a linear constraint.
    pub dofs: SmallVec<[usize; 6]>,
    /// dc/dq on `dofs`: (-e/l, e/l) for inextensibility, the coefficients a_k for a linear
    /// constraint.
    pub grad: SmallVec<[f64; 6]>,
    /// 1/l of an inextensibility constraint, whose Hessian on (x_tail, x_head) is
    /// (1/l) [[I, -I], [-I, I]] ([`ConstraintEval::hessian`]); None: linear, no Hessian.
    pub inverse_length: Option<f64>,
    /// The dense Hessian (n x n on `dofs`, row-major) of a plug-in constraint; None otherwise.
    pub dense_hessian: Option<Vec<f64>>,
}

impl ConstraintEval {
    /// Hessian entry (p, q) on `dofs` (zero for a linear constraint).
    #[inline]
    pub fn hessian(&self, p: usize, q: usize) -> f64 {
        if let Some(h) = &self.dense_hessian {
            return h[p * self.dofs.len() + q];
        }
        match self.inverse_length {
            Some(w) if p % 3 == q % 3 => {
                if (p < 3) == (q < 3) {
                    w
                } else {
                    -w
                }
            }
            _ => 0.0,
        }
    }
}

impl ConstraintEval {
    /// Whether the constraint has a Hessian (inextensibility, plug-ins; not a linear one).
    #[inline]
    pub fn has_hessian(&self) -> bool {
        self.inverse_length.is_some() || self.dense_hessian.is_some()
    }
}

/// The inextensibility constraint of each edge of `s`, if any.
pub fn of_edges(s: &super::Structure) -> Vec<Option<usize>> {
    let mut out = vec![None; s.edges.len()];
    for (j, c) in s.constraints.iter().enumerate() {
        if let Constraint::Inextensible { edge } = c {
            out[*edge] = Some(j);
        }
    }
    out
}

/// The full DOFs a constraint touches, in the order of its gradient.
pub fn constraint_dofs(c: &Constraint, s: &super::Structure) -> Vec<usize> {
    match c {
        Constraint::Inextensible { edge } => {
            let e = &s.edges[*edge];
            s.dofs.edge_positions(e.tail, e.head).to_vec()
        }
        Constraint::Linear { terms, .. } => terms.iter().map(|t| t.0).collect(),
        Constraint::Custom(c) => c.dofs().to_vec(),
    }
}

/// Value, gradient and Hessian of constraint `c` of `s`: inextensibility from the positions `x`, a
/// linear constraint from the full DOF values `q(dof)` (e.g. `State::q`). Allocates nothing for an
/// edge.
pub fn evaluate(
    c: &Constraint,
    s: &super::Structure,
    x: &[Vector3<f64>],
    q: impl Fn(usize) -> f64,
) -> ConstraintEval {
    match c {
        Constraint::Inextensible { edge } => {
            let ed = &s.edges[*edge];
            let l = ed.rest_length;
            let e = x[ed.head] - x[ed.tail];
            let value = (e.norm_squared() - l * l) / (2.0 * l);
            let grad = SmallVec::from_buf([
                -e[0] / l,
                -e[1] / l,
                -e[2] / l,
                e[0] / l,
                e[1] / l,
                e[2] / l,
            ]);
            let dofs = SmallVec::from_buf(s.dofs.edge_positions(ed.tail, ed.head));
            ConstraintEval {
                value,
                dofs,
                grad,
                inverse_length: Some(1.0 / l),
                dense_hessian: None,
            }
        }
        Constraint::Linear { terms, target } => {
            let value = terms.iter().map(|&(d, a)| a * q(d)).sum::<f64>() - target;
            ConstraintEval {
                value,
                dofs: terms.iter().map(|t| t.0).collect(),
                grad: terms.iter().map(|t| t.1).collect(),
                inverse_length: None,
                dense_hessian: None,
            }
        }
        Constraint::Custom(c) => {
            let dofs: SmallVec<[usize; 6]> = c.dofs().iter().copied().collect();
            let n = dofs.len();
            let values: Vec<f64> = dofs.iter().map(|&d| q(d)).collect();
            let mut grad: SmallVec<[f64; 6]> = SmallVec::from_elem(0.0, n);
            let mut hess = vec![0.0; n * n];
            let value = c.evaluate(&values, &mut grad, Some(&mut hess));
            ConstraintEval {
                value,
                dofs,
                grad,
                inverse_length: None,
                dense_hessian: Some(hess),
            }
        }
    }
}
