//! The first step of a continuation from its initial equilibrium: the rule
//! for a state where the path leaves like sqrt(Delta lambda) (straight rods
//! whose held ends approach, in any network), and the user's imperfection.
//!
//! At the initial state the rate problem (`solver::buckling::rate`) tells
//! whether a first-order motion can follow the prescribed rate. When it
//! cannot (a self-stress y of the constraints is asked to change: the chains
//! of edges between held points must shorten), the first step is seeded
//! with the lowest mode v of the whole structure's pencil
//! (Z^T K Z, Z^T G Z), G = -sum_j y_j Hess c_j the geometric stiffness of
//! the self-stress the prescribed moves build up, at the amplitude whose
//! second-order change of y . c cancels the first-order one the step asks
//! for: y . c(z1) + (a^2/2) v^T G_y v = 0 (z1 the state moved by the regular
//! part of the rate), with the multipliers at the critical load, mu0 - P1 y.
//! Inside a multiple lowest eigenvalue (isotropic rods) the mode is the
//! projection of the uniform field e3 on every node's position, else e2,
//! else e1; its sign makes that projection positive: where it can, the
//! structure buckles towards +e3. Newton then converges from there.
//!
//! `imperfection: {mode: k, amplitude: a}` replaces the rule: the k-th mode
//! of the same pencil (on a regular path, G = dK/dlambda along the tangent:
//! linear buckling), scaled so that its largest nodal displacement is |a|
//! (scene length units), with the sign of a, added to the first step.

use super::Imperfection;
use crate::evaluation::{Derivatives, System};
use crate::solver::buckling::{self, BucklingMode};
use crate::solver::newton::trial;
use crate::solver::EquilibriumProblem;
use crate::structure::{State, Structure};
use nalgebra::{DMatrix, DVector};

/// The most modes the first-step rule combines.
const MAX_MODES: usize = 24;

/// The largest nodal displacement of a full-DOF increment.
pub(super) fn largest_displacement(s: &Structure, dq: &[f64]) -> f64 {
    (0..s.n_points)
        .map(|p| (dq[3 * p].powi(2) + dq[3 * p + 1].powi(2) + dq[3 * p + 2].powi(2)).sqrt())
        .fold(0.0, f64::max)
}

/// The reference fields of the mode choice: uniform e3, e2, e1 displacements
/// of every node, on the unknowns.
pub(super) fn reference_fields(s: &Structure) -> Vec<Vec<f64>> {
    [2, 1, 0]
        .iter()
        .map(|&k| {
            let mut f = vec![0.0; s.dofs.n_full()];
            for p in 0..s.n_points {
                f[s.dofs.pos(p, k)] = 1.0;
            }
            s.dofs.gather(&f)
        })
        .collect()
}

/// The first-step rule prepared at the initial equilibrium (the pencil is
/// computed once; each attempt at the first step, halved or not, seeds from it).
pub(super) struct Onset {
    /// The regular part of the path's rate (unknowns, then multipliers).
    dz: Vec<f64>,
    /// The modes of the pencil, the lowest critical load first.
    modes: Vec<BucklingMode>,
    /// An orthonormal basis y_b of the self-stresses the prescribed moves ask
    /// to change (empty on a regular path).
    basis: Vec<Vec<f64>>,
    /// V^T K V on the modes.
    kr: DMatrix<f64>,
    /// V^T G_b V on the modes, G_b = sum_j y_bj Hess c_j, per basis self-stress.
    ms: Vec<DMatrix<f64>>,
    /// The user's imperfection, replacing the rule.
    imperfection: Option<Imperfection>,
}

/// The constraint part of the right-hand side rate from the prescribed moves
/// at each moved point alone: -dc/dlambda (central difference over +-1e-4).
fn constraint_rates(sys: &System, st: &State) -> Vec<Vec<f64>> {
    let s = sys.s;
    let mut points: Vec<usize> = s
        .prescribed
        .iter()
        .filter(|p| p.delta != 0.0 && p.stage == 0)
        .map(|p| p.dof / 3)
        .collect();
    points.dedup();
    let h = 1e-4;
    let values = |point: usize, t: f64| {
        let mut moved = st.clone();
        for p in s
            .prescribed
            .iter()
            .filter(|p| p.dof / 3 == point && p.stage == 0)
        {
            moved.x[point][p.dof % 3] += t * p.delta;
        }
        let ev = sys.evaluate(&moved, Derivatives::Energy);
        ev.constraints.iter().map(|c| c.value).collect::<Vec<f64>>()
    };
    points
        .iter()
        .map(|&p| {
            let (plus, minus) = (values(p, h), values(p, -h));
            plus.iter()
                .zip(&minus)
                .map(|(a, b)| -(a - b) / (2.0 * h))
                .collect()
        })
        .collect()
}

/// u^T M v for KKT-slot values `vals` and unknown-space vectors.
fn form(sys: &mut System, vals: &[f64], u: &[f64], v: &[f64]) -> f64 {
    buckling::primal_product(sys, vals, v)
        .iter()
        .zip(u)
        .map(|(a, b)| a * b)
        .sum()
}

impl Onset {
    /// The rule at the equilibrium `st` for a first step towards `target`, or
    /// None when it does not apply (a regular rate problem and no
    /// imperfection) or the pencil has no positive critical load.
    pub(super) fn prepare(
        sys: &mut System,
        st: &State,
        target: f64,
        imperfection: Option<&Imperfection>,
    ) -> Option<Onset> {
        let s = sys.s;
        let dl = target - st.lambda;
        let ev = sys.evaluate(st, Derivatives::Hessian);
        let drhs = buckling::rhs_rate(&*sys, st, dl);
        let rate = buckling::rate(sys, &ev, &st.multipliers, &drhs)?;
        if rate.self_stress.is_none() && imperfection.is_none() {
            return None;
        }
        let (g, basis) = match &rate.self_stress {
            Some(y) => {
                let dmult: Vec<f64> = y.iter().map(|v| -v).collect();
                let g = buckling::multiplier_pencil(&*sys, &ev, &st.multipliers, &dmult);
                let rates = constraint_rates(sys, st);
                let mut basis = buckling::self_stress_basis(sys, &ev, &st.multipliers, &rates)?;
                if basis.is_empty() {
                    let ny = y.iter().map(|v| v * v).sum::<f64>().sqrt();
                    basis.push(y.iter().map(|v| v / ny).collect());
                }
                (g, basis)
            }
            None => (buckling::path_pencil(&*sys, st, &rate.dz), Vec::new()),
        };
        // enough modes to meet every self-stress's shortening, or the user's
        let count = match imperfection {
            Some(i) => i.mode,
            None => (basis.len() + 3).min(MAX_MODES),
        };
        let modes =
            buckling::buckling_modes(sys, &ev, &st.multipliers, &g, count, &reference_fields(s));
        if modes.is_empty() || imperfection.is_some_and(|i| modes.len() < i.mode) {
            return None;
        }
        let k = modes.len();
        let hess = sys.kkt_values(&ev, &st.multipliers, 0.0).to_vec();
        let kr = DMatrix::from_fn(k, k, |i, j| {
            let (u, v) = (&modes[i].mode, &modes[j].mode);
            0.5 * (form(sys, &hess, u, v) + form(sys, &hess, v, u))
        });
        let ms = basis
            .iter()
            .map(|y| {
                let gb = buckling::multiplier_pencil(&*sys, &ev, &st.multipliers, y);
                DMatrix::from_fn(k, k, |i, j| {
                    let (u, v) = (&modes[i].mode, &modes[j].mode);
                    0.5 * (form(sys, &gb, u, v) + form(sys, &gb, v, u))
                })
            })
            .collect();
        Some(Onset {
            dz: rate.dz,
            modes,
            basis,
            kr,
            ms,
            imperfection: imperfection.cloned(),
        })
    }

    /// The seeded first step from `st` (the state `prepare` saw) to `target`.
    pub(super) fn seed(&self, sys: &mut System, st: &State, target: f64) -> State {
        let s = sys.s;
        let dl = target - st.lambda;
        // the regular part of the rate, then the modes
        let mut out = st.clone();
        sys.set_lambda(&mut out, target);
        let mut out = trial(&*sys, &out, &self.dz, dl);
        let k = self.modes.len();
        let (amplitudes, forces) = match &self.imperfection {
            Some(i) => {
                let v = &self.modes[i.mode - 1].mode;
                let mut a = DVector::zeros(k);
                a[i.mode - 1] = i.amplitude / largest_displacement(s, &sys.to_full(v));
                (a, DVector::zeros(self.basis.len()))
            }
            None => {
                let ev1 = sys.evaluate(&out, Derivatives::Gradient);
                let yc: Vec<f64> = self
                    .basis
                    .iter()
                    .map(|y| {
                        ev1.constraints
                            .iter()
                            .zip(y)
                            .map(|(c, y)| c.value * y)
                            .sum()
                    })
                    .collect();
                // the lowest mode alone, in least squares: the start of the matching
                let m00: Vec<f64> = self.ms.iter().map(|m| m[(0, 0)]).collect();
                let mm: f64 = m00.iter().map(|m| m * m).sum();
                let a2 = -2.0 * yc.iter().zip(&m00).map(|(c, m)| c * m).sum::<f64>() / mm;
                let mut a0 = DVector::zeros(k);
                a0[0] = a2.max(0.0).sqrt();
                let nu0 = DVector::from_iterator(
                    m00.len(),
                    m00.iter().map(|m| -self.kr[(0, 0)] * m / mm),
                );
                buckling::match_amplitudes(&self.kr, &self.ms, &yc, a0.clone(), nu0.clone())
                    .unwrap_or((a0, nu0))
            }
        };
        let mut dy = vec![0.0; sys.n_unknowns()];
        for (m, a) in self.modes.iter().zip(amplitudes.iter()) {
            for (d, v) in dy.iter_mut().zip(&m.mode) {
                *d += a * v;
            }
        }
        out = sys.apply(&out, &dy);
        // the multipliers at the start of the buckled branch
        for (y, nu) in self.basis.iter().zip(forces.iter()) {
            for (m, yj) in out.multipliers.iter_mut().zip(y) {
                *m += nu * yj;
            }
        }
        out
    }
}
