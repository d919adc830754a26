//! Evaluation of the total potential Pi = sum_stencils l W - lambda sum_loads F.x,
//! its gradient on the full DOFs and, on request, each stencil's dense Hessian on
//! its own DOFs (scattered later into the sparse system in a fixed order, so the
//! result does not depend on the number of threads).

use super::layout::Layout;
use crate::structure::{constraints, State, Structure};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    Energy,
    Gradient,
    Hessian,
}

#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Elastic energy (without the loads' potential).
    pub energy: f64,
    /// Potential of the dead loads, -lambda F.x.
    pub load_potential: f64,
    /// Gradient of energy + load potential on the full DOFs.
    pub grad: Vec<f64>,
    /// Per stencil: row-major Hessian on `layout.stencils[i].dofs`.
    pub hessians: Vec<Vec<f64>>,
    /// Constraint values, gradients (and Hessians).
    pub constraints: Vec<constraints::ConstraintEval>,
}

/// Problems at or above this many stencils are assembled in parallel.
const PARALLEL_STENCILS: usize = 2048;

struct Local {
    e: f64,
    g: Vec<f64>,
    h: Vec<f64>,
}

fn local(s: &Structure, layout: &Layout, st: &State, i: usize, order: Order) -> Local {
    let inp = st.stencil_input(s, i);
    let v = inp.values();
    let map = &layout.stencils[i];
    let n = map.dofs.len();
    match order {
        Order::Energy => Local {
            e: inp.energy_of(&v),
            g: vec![],
            h: vec![],
        },
        Order::Gradient => {
            let r = inp.with_gradient();
            let mut g = vec![0.0; n];
            for &(k, p, c) in &map.terms {
                g[p] += c * r.g[k];
            }
            Local {
                e: r.v,
                g,
                h: vec![],
            }
        }
        Order::Hessian => {
            let r = inp.with_hessian();
            let mut g = vec![0.0; n];
            let mut h = vec![0.0; n * n];
            for &(k, p, c) in &map.terms {
                g[p] += c * r.g[k];
                for &(l, q, d) in &map.terms {
                    h[p * n + q] += c * d * r.h[k][l];
                }
            }
            Local { e: r.v, g, h }
        }
    }
}

pub fn evaluate(s: &Structure, layout: &Layout, st: &State, order: Order) -> Evaluation {
    let n_st = s.stencils.len();
    let locals: Vec<Local> = if n_st >= PARALLEL_STENCILS {
        (0..n_st)
            .into_par_iter()
            .map(|i| local(s, layout, st, i, order))
            .collect()
    } else {
        (0..n_st).map(|i| local(s, layout, st, i, order)).collect()
    };
    let mut grad = vec![0.0; s.dofs.n_full()];
    let mut energy = 0.0;
    let mut hessians = Vec::new();
    for (i, l) in locals.into_iter().enumerate() {
        energy += l.e;
        for (p, &dof) in layout.stencils[i].dofs.iter().enumerate() {
            if let Some(g) = l.g.get(p) {
                grad[dof] += g;
            }
        }
        if order == Order::Hessian {
            hessians.push(l.h);
        }
    }
    let mut load_potential = 0.0;
    for ld in &s.loads {
        for k in 0..3 {
            let f = st.lambda * ld.force[k];
            load_potential -= f * st.x[ld.point][k];
            grad[s.dofs.pos(ld.point, k)] -= f;
        }
    }
    let q = |d: usize| st.q(s, d);
    // in parallel like the stencils (collect keeps the order: no dependence on threads)
    let constraints = if s.constraints.len() >= PARALLEL_STENCILS {
        s.constraints
            .par_iter()
            .map(|c| constraints::evaluate(c, s, &st.x, q))
            .collect()
    } else {
        s.constraints
            .iter()
            .map(|c| constraints::evaluate(c, s, &st.x, q))
            .collect()
    };
    Evaluation {
        energy,
        load_potential,
        grad,
        hessians,
        constraints,
    }
}

impl Evaluation {
    /// Gradient of the Lagrangian, grad Pi + sum_j mu_j grad c_j, on the full DOFs.
    pub fn lagrangian_gradient(&self, multipliers: &[f64]) -> Vec<f64> {
        let mut g = self.grad.clone();
        for (c, &mu) in self.constraints.iter().zip(multipliers) {
            for (&d, &v) in c.dofs.iter().zip(&c.grad) {
                g[d] += mu * v;
            }
        }
        g
    }
}
