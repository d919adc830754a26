//! Holonomic constraints c(q) = 0, enforced exactly with Lagrange multipliers.
//!
//! Every constraint is an implementation of one interface, [`ConstraintTerm`]:
//! the full DOFs it touches, its value, gradient and dense local Hessian there
//! (and whether it is affine, so that its Hessian is known to vanish). The
//! evaluation, the KKT pattern and scatter, the residual and the inertia count
//! work from that interface only. Built in:
//! - [`Inextensibility`] of edge (tail, head) with rest length l:
//!   c = (|e|^2 - l^2)/(2 l),  e = x_head - x_tail   (a length; c = |e| - l to first order)
//!   dc/dx_head = e/l = -dc/dx_tail,   d2c = (1/l) [[I, -I], [-I, I]].
//! - [`LinearConstraint`] c = sum_k a_k q_k - target (e.g. a centroid), affine.
//!
//! Constraints defined outside rodnet are plug-ins of the same interface,
//! added with `Structure::add_constraint`.
//!
//! Inequalities (contact) are not constraints of this kind: they would enter
//! either as an active set (a plug-in constraint switched on and off between
//! steps, the inertia counted on the active ones) or as a barrier energy term
//! (`energy::term::EnergyTerm`); see ARCHITECTURE.md.

use smallvec::SmallVec;
use std::sync::Arc;

/// A holonomic constraint c(q) = 0 on a few full DOFs (`structure::DofMap`:
/// positions, edge angles, body rotation increments): the interface of the
/// built-in constraints and of plug-ins defined outside rodnet.
pub trait ConstraintTerm: Send + Sync + std::fmt::Debug {
    /// The full DOFs c depends on, without repeats, in the order of its local variables.
    fn dofs(&self) -> &[usize];

    /// c at local values `q` (one per DOF); dc/dq written into `grad` (length n,
    /// zeroed) and, when given, d2c/dq2 into `hess` (n x n, row-major, zeroed).
    /// Scale c like a length (the residual divides constraint values by L), so
    /// that its multiplier mu is a force: the constraint acts on the structure
    /// with -mu dc/dq (an edge's multiplier is its tension).
    fn evaluate(&self, q: &[f64], grad: &mut [f64], hess: Option<&mut [f64]>) -> f64;

    /// Whether c is affine in q (its Hessian vanishes): the KKT assembly then
    /// skips its mu Hess c term and no Hessian is stored for it.
    fn is_affine(&self) -> bool {
        false
    }
}

/// Inextensibility of an edge: c = (|e|^2 - l^2)/(2 l), e = x_head - x_tail, l
/// its rest length (a length: |e| - l to first order; its multiplier is the
/// edge's tension). Local variables: (x_tail, x_head), 3 + 3 components.
#[derive(Clone, Debug)]
pub struct Inextensibility {
    /// The edge (index in `Structure::edges`).
    pub edge: usize,
    /// The position DOFs of its tail and head.
    dofs: [usize; 6],
    /// Its rest length l.
    rest_length: f64,
}

impl Inextensibility {
    /// The constraint of `edge` between the position DOFs `dofs` = (x_tail, x_head) with rest length l.
    pub fn new(edge: usize, dofs: [usize; 6], rest_length: f64) -> Self {
        Inextensibility {
            edge,
            dofs,
            rest_length,
        }
    }
}

impl Inextensibility {
    /// Set the rest length l (the symmetry cell equalizes an orbit's rest lengths).
    pub fn set_rest_length(&mut self, l: f64) {
        self.rest_length = l;
    }
}

impl ConstraintTerm for Inextensibility {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn evaluate(&self, q: &[f64], grad: &mut [f64], hess: Option<&mut [f64]>) -> f64 {
        let l = self.rest_length;
        let e = nalgebra::Vector3::new(q[3] - q[0], q[4] - q[1], q[5] - q[2]);
        for k in 0..3 {
            grad[k] = -e[k] / l;
            grad[3 + k] = e[k] / l;
        }
        if let Some(h) = hess {
            let w = 1.0 / l;
            for k in 0..3 {
                h[6 * k + k] = w;
                h[6 * (3 + k) + 3 + k] = w;
                h[6 * k + 3 + k] = -w;
                h[6 * (3 + k) + k] = -w;
            }
        }
        (e.norm_squared() - l * l) / (2.0 * l)
    }
}

/// A linear constraint c = sum_k a_k q_k - target, affine: Case 3's fixed mean
/// of the supported points' coordinate along an axis that no support fixes.
#[derive(Clone, Debug)]
pub struct LinearConstraint {
    /// (full DOF q_k, coefficient a_k) pairs: for the mean of n coordinates a_k = 1/n.
    pub terms: Vec<(usize, f64)>,
    /// The value sum_k a_k q_k is held at (the initial mean).
    pub target: f64,
    dofs: Vec<usize>,
}

impl LinearConstraint {
    /// sum_k a_k q_k = target over `terms` = (q_k, a_k), each DOF once.
    pub fn new(terms: Vec<(usize, f64)>, target: f64) -> Self {
        let dofs = terms.iter().map(|t| t.0).collect();
        LinearConstraint {
            terms,
            target,
            dofs,
        }
    }
}

impl ConstraintTerm for LinearConstraint {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn evaluate(&self, q: &[f64], grad: &mut [f64], _hess: Option<&mut [f64]>) -> f64 {
        for (g, t) in grad.iter_mut().zip(&self.terms) {
            *g = t.1;
        }
        self.terms.iter().zip(q).map(|(t, &v)| t.1 * v).sum::<f64>() - self.target
    }

    fn is_affine(&self) -> bool {
        true
    }
}

/// A holonomic constraint c(q) = 0 on the full DOFs, with one Lagrange
/// multiplier in the KKT system: one of the built-in kinds (which the
/// symmetry analysis and the rigid-motion checks recognize) or a plug-in.
#[derive(Clone, Debug)]
pub enum Constraint {
    /// Inextensibility of an edge.
    Inextensible(Inextensibility),
    /// A linear constraint.
    Linear(LinearConstraint),
    /// A plug-in constraint ([`ConstraintTerm`]).
    Custom(Arc<dyn ConstraintTerm>),
}

impl Constraint {
    /// The constraint as the interface the evaluation and the assembly use.
    pub fn term(&self) -> &dyn ConstraintTerm {
        match self {
            Constraint::Inextensible(c) => c,
            Constraint::Linear(c) => c,
            Constraint::Custom(c) => c.as_ref(),
        }
    }
}

/// A constraint's value and gradient on its full DOFs (inline storage for up
/// to six DOFs: evaluating an edge's constraint allocates nothing); its
/// Hessian, when evaluated, is in the evaluation's flat buffer at `hessian_start`.
#[derive(Clone, Debug)]
pub struct ConstraintEval {
    /// The value c(q), a length (for inextensibility |e| - l to first order).
    pub value: f64,
    /// The full DOFs c depends on ([`ConstraintTerm::dofs`]).
    pub dofs: SmallVec<[usize; 6]>,
    /// dc/dq on `dofs`.
    pub grad: SmallVec<[f64; 6]>,
    /// Where its n x n Hessian (row-major on `dofs`) starts in the evaluation's
    /// constraint Hessians; None if it was not evaluated or the constraint is affine.
    pub hessian_start: Option<usize>,
}

/// The inextensibility constraint of each edge of `s`, if any.
pub fn of_edges(s: &super::Structure) -> Vec<Option<usize>> {
    let mut out = vec![None; s.edges.len()];
    for (j, c) in s.constraints.iter().enumerate() {
        if let Constraint::Inextensible(c) = c {
            out[c.edge] = Some(j);
        }
    }
    out
}

/// The full DOFs a constraint touches, in the order of its gradient.
pub fn constraint_dofs(c: &Constraint) -> Vec<usize> {
    c.term().dofs().to_vec()
}

/// The number of Hessian entries a constraint stores (n^2, or 0 if affine).
pub fn hessian_len(c: &Constraint) -> usize {
    let t = c.term();
    if t.is_affine() {
        0
    } else {
        t.dofs().len().pow(2)
    }
}

/// Value and gradient of constraint `c` from the full DOF values `q(dof)`
/// (e.g. `State::q`), and its Hessian into `hess` (n x n, zeroed) when given;
/// `hessian_start` is recorded as given.
pub fn evaluate(
    c: &Constraint,
    q: impl Fn(usize) -> f64,
    hess: Option<&mut [f64]>,
    hessian_start: Option<usize>,
) -> ConstraintEval {
    let t = c.term();
    let dofs: SmallVec<[usize; 6]> = t.dofs().iter().copied().collect();
    let values: SmallVec<[f64; 6]> = dofs.iter().map(|&d| q(d)).collect();
    let mut grad: SmallVec<[f64; 6]> = SmallVec::from_elem(0.0, dofs.len());
    let value = t.evaluate(&values, &mut grad, hess);
    ConstraintEval {
        value,
        dofs,
        grad,
        hessian_start,
    }
}
