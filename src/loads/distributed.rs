//! The uniform distributed dead load on a rod: a force q per unit length
//! (world axes), ramped by lambda, lumped on each edge as q l/2 at both ends
//! (l the edge's rest length: the consistent load of linear interpolation,
//! and the rod is inextensible). On edge e = (tail, head) the potential is
//!
//!   V_e = -lambda (l/2) q . (x_tail + x_head - x0_tail - x0_head),
//!
//! the negative of the load's work on the displacement from the initial
//! positions x0; linear in the positions: gradient -lambda (l/2) (q, q),
//! Hessian zero.

use crate::energy::term::{EnergyTerm, TermInput, TermKind};
use crate::structure::{State, Structure};
use nalgebra::Vector3;

/// The distributed load on one edge (a term of six position DOFs).
#[derive(Clone, Debug)]
pub struct EdgeLoad {
    dofs: [usize; 6],
    /// (l/2) q: the force on each end at lambda = 1.
    half: Vector3<f64>,
    /// x0_tail + x0_head: where the potential is zero.
    origin: Vector3<f64>,
    /// The load stage that ramps it.
    stage: usize,
}

impl EdgeLoad {
    /// The load q (per unit length, at the end of its stage's ramp) on edge
    /// `e` of `s`, its potential zero at the positions of `initial`.
    pub fn new(s: &Structure, initial: &State, e: usize, q: Vector3<f64>, stage: usize) -> Self {
        let ed = &s.edges[e];
        EdgeLoad {
            dofs: s.dofs.edge_positions(ed.tail, ed.head),
            half: q * (0.5 * ed.rest_length),
            origin: initial.x[ed.tail] + initial.x[ed.head],
            stage,
        }
    }

    /// One term per edge of rod `r`: the load q per unit length on the whole
    /// rod, or on the edges within the arc lengths `interval` = (from, to) (the
    /// mesh has nodes there: an edge is loaded when its midpoint lies inside).
    pub fn on_rod(
        s: &Structure,
        initial: &State,
        r: usize,
        q: Vector3<f64>,
        interval: Option<(f64, f64)>,
        stage: usize,
    ) -> Vec<EdgeLoad> {
        let rod = &s.rods[r];
        rod.edges
            .iter()
            .enumerate()
            .filter(|&(k, _)| {
                interval.is_none_or(|(a, b)| {
                    let mid = 0.5 * (rod.s_nodes[k] + rod.s_nodes[k + 1]);
                    mid > a && mid < b
                })
            })
            .map(|(_, &e)| Self::new(s, initial, e, q, stage))
            .collect()
    }
}

impl EnergyTerm for EdgeLoad {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn kind(&self) -> TermKind {
        TermKind::Load
    }

    fn stage(&self) -> usize {
        self.stage
    }

    fn evaluate(
        &self,
        input: &TermInput,
        grad: Option<&mut [f64]>,
        _hess: Option<&mut [f64]>,
    ) -> f64 {
        let (q, f) = (input.q, self.half * input.lambda);
        if let Some(g) = grad {
            for k in 0..3 {
                g[k] = -f[k];
                g[3 + k] = -f[k];
            }
        }
        -(0..3)
            .map(|k| f[k] * (q[k] + q[3 + k] - self.origin[k]))
            .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::term::finite_difference_error;

    #[test]
    fn edge_load_derivatives_match_finite_differences() {
        let t = EdgeLoad {
            dofs: [0, 1, 2, 3, 4, 5],
            half: Vector3::new(0.3, -1.2, 0.7),
            origin: Vector3::new(0.5, 0.1, -0.2),
            stage: 0,
        };
        let q = [0.1, -0.4, 0.9, 1.3, 0.2, -0.6];
        let input = TermInput {
            q: &q,
            frames: &[],
            memory: &[],
            lambda: 0.7,
        };
        let (eg, eh) = finite_difference_error(&t, &input, 1e-4);
        // linear in q: central differences are exact up to round-off
        assert!(eg <= 1e-10 && eh <= 1e-10, "{eg:e} {eh:e}");
        // the value: -lambda (l/2) q . (x_t + x_h - x0_t - x0_h)
        let (v, _, _) = crate::energy::term::evaluate_all(&t, &input);
        let expect = -0.7 * (0.3 * (1.4 - 0.5) - 1.2 * (-0.2 - 0.1) + 0.7 * (0.3 + 0.2));
        assert!((v - expect).abs() <= 1e-14, "{v} vs {expect}");
    }
}
