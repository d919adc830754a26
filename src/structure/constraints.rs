//! Holonomic constraints c(q) = 0, enforced exactly with Lagrange multipliers.
//!
//! Inextensibility of edge (tail, head) with rest length l:
//!   c = (|e|^2 - l^2)/(2 l),  e = x_head - x_tail   (a length; c = |e| - l to first order)
//!   dc/dx_head = e/l = -dc/dx_tail,   d2c = (1/l) [[I, -I], [-I, I]].
//! Linear constraints c = sum_k a_k q_k - target (e.g. a centroid) have no Hessian.

use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub enum Constraint {
    Inextensible {
        edge: usize,
    },
    Linear {
        terms: Vec<(usize, f64)>,
        target: f64,
    },
}

/// A constraint's value, gradient on its full DOFs, and Hessian (row-major, same DOFs).
#[derive(Clone, Debug)]
pub struct ConstraintEval {
    pub value: f64,
    pub dofs: Vec<usize>,
    pub grad: Vec<f64>,
    pub hess: Option<Vec<f64>>,
}

/// The full DOFs a constraint touches, in the order of its gradient.
pub fn constraint_dofs(c: &Constraint, s: &super::Structure) -> Vec<usize> {
    match c {
        Constraint::Inextensible { edge } => {
            let e = &s.edges[*edge];
            (0..3)
                .map(|k| s.dofs.pos(e.tail, k))
                .chain((0..3).map(|k| s.dofs.pos(e.head, k)))
                .collect()
        }
        Constraint::Linear { terms, .. } => terms.iter().map(|t| t.0).collect(),
    }
}

pub fn evaluate(
    c: &Constraint,
    s: &super::Structure,
    x: &[Vector3<f64>],
    q: impl Fn(usize) -> f64,
) -> ConstraintEval {
    let dofs = constraint_dofs(c, s);
    match c {
        Constraint::Inextensible { edge } => {
            let ed = &s.edges[*edge];
            let l = ed.rest_length;
            let e = x[ed.head] - x[ed.tail];
            let value = (e.norm_squared() - l * l) / (2.0 * l);
            let grad = vec![
                -e[0] / l,
                -e[1] / l,
                -e[2] / l,
                e[0] / l,
                e[1] / l,
                e[2] / l,
            ];
            let mut h = vec![0.0; 36];
            for k in 0..3 {
                h[k * 6 + k] = 1.0 / l;
                h[(k + 3) * 6 + k + 3] = 1.0 / l;
                h[k * 6 + k + 3] = -1.0 / l;
                h[(k + 3) * 6 + k] = -1.0 / l;
            }
            ConstraintEval {
                value,
                dofs,
                grad,
                hess: Some(h),
            }
        }
        Constraint::Linear { terms, target } => {
            let value = terms.iter().map(|&(d, a)| a * q(d)).sum::<f64>() - target;
            ConstraintEval {
                value,
                dofs,
                grad: terms.iter().map(|t| t.1).collect(),
                hess: None,
            }
        }
    }
}
