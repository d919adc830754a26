//! L-BFGS (argmin, Hager-Zhang line search) on the augmented Lagrangian, with
//! multiplier updates (the method of multipliers), so that the constraints hold
//! exactly at convergence:
//!
//!   minimize  L_A(y) = Pi(y) + mu.c(y) + rho/2 |c(y)|^2   over the unknowns y,
//!   then      mu <- mu + rho c(y),   repeat until the scaled residual of the
//!   equilibrium equations (the same as Newton's) is below the tolerance.
//!
//! Each outer iteration starts from the current state (reference frames
//! transported there) and keeps those references frozen during the inner
//! minimization, so L_A is a smooth function of y with the gradient the
//! stencils compute. The unknowns are scaled by the inverse square root of the
//! diagonal of the Hessian of L_A (Jacobi preconditioning), recomputed at every
//! outer iteration. rho = 10 B/l_min^3 in the first outer iteration (the inner
//! problem must be convex along the constraint normals while the multipliers
//! are still rough), then B/l_min^3 as in the Newton system (a smaller rho
//! lowers the floor below).
//!
//! Stopping: the scaled residual is below the tolerance, or it has stagnated
//! below the floor of minimization by function values, sqrt(2 eps |f| lambda_max)
//! in the scaled variables (converted to residual units), which is reported as
//! the step's `residual_floor`. This floor (on the elastica at 64 edges, 5.2e-5
//! at Delta/L = 0.01 rising to 1.2e-4 at 0.1; tests/elastica.rs) is far above
//! Newton's: L-BFGS is the slower and less precise method here, offered for
//! comparison and for problems too large to factor. The first
//! multipliers are the least-squares estimate at the starting state when that
//! explains the forces better than the ones given (e.g. zero on the first step):
//! with zero multipliers a compressed straight rod would rather shorten its
//! edges against the penalty than buckle.

use super::failure::SolverFailure;
use super::newton::{NewtonOptions, NewtonReport, System};
use crate::evaluation::{Derivatives, Evaluation};
use crate::structure::State;
use argmin::core::{CostFunction, Executor, Gradient};
use argmin::solver::linesearch::HagerZhangLineSearch;
use argmin::solver::quasinewton::LBFGS;

struct Inner<'a, 'b> {
    sys: &'a System<'b>,
    base: &'a State,
    mult: &'a [f64],
    rho: f64,
    scale: &'a [f64],
}

impl Inner<'_, '_> {
    fn state(&self, z: &[f64]) -> State {
        let y: Vec<f64> = z.iter().zip(self.scale).map(|(a, s)| a * s).collect();
        let mut t = self.base.apply(self.sys.s, &self.sys.to_full(&y));
        // frozen references: the stencils transport from the base tangents
        t.t_ref.clone_from(&self.base.t_ref);
        t.u_ref.clone_from(&self.base.u_ref);
        t
    }
}

impl CostFunction for Inner<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        if z.iter().any(|v| !v.is_finite()) {
            return Err(argmin::core::Error::msg(
                "non-finite L-BFGS iterate (the search direction broke down)",
            ));
        }
        let ev = self.sys.evaluate(&self.state(z), Derivatives::Energy);
        let mut v = ev.energy + ev.load_potential;
        for (c, &mu) in ev.constraints.iter().zip(self.mult) {
            v += mu * c.value + 0.5 * self.rho * c.value * c.value;
        }
        // a non-finite trial (a step far outside the domain) is rejected by the line search
        Ok(if v.is_finite() { v } else { f64::INFINITY })
    }
}

impl Gradient for Inner<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        let ev = self.sys.evaluate(&self.state(z), Derivatives::Gradient);
        let eff: Vec<f64> = ev
            .constraints
            .iter()
            .zip(self.mult)
            .map(|(c, &mu)| mu + self.rho * c.value)
            .collect();
        let g = self.sys.lagrangian_gradient(&ev, &eff, 0.0);
        Ok(self
            .sys
            .s
            .dofs
            .gather(&g)
            .iter()
            .zip(self.scale)
            .map(|(v, s)| v * s)
            .collect())
    }
}

/// Solve one equilibrium by L-BFGS on the augmented Lagrangian. `iterations`
/// counts L-BFGS iterations (summed over the multiplier updates).
pub fn solve(sys: &mut System, mut st: State, opts: &NewtonOptions) -> (State, NewtonReport) {
    let mut rep = NewtonReport::default();
    let n = sys.n_unknowns();
    let max_outer = 60;
    let max_inner = 200 * opts.max_iterations.max(1) as u64;
    let mut floor = 0.0;
    // first-order multipliers if they explain the forces better than the given ones
    {
        let ev = sys.evaluate(&st, Derivatives::Gradient);
        adopt_better_multipliers(sys, &mut st, &ev);
    }
    for outer in 0..max_outer {
        let rho = if outer == 0 { 10.0 * sys.rho } else { sys.rho };
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        let r = sys.residual(&ev, &st.multipliers);
        let rn = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if sys.stop(&st, &ev, rn, opts.tolerance, floor, &mut rep) {
            // the same for the final state (its inertia depends on the multipliers)
            adopt_better_multipliers(sys, &mut st, &ev);
            return (st, rep);
        }
        // Jacobi scaling from the diagonal of the augmented Hessian
        let vals = sys.kkt_values(&ev, &st.multipliers, 0.0);
        let p = &sys.fact.pattern;
        let scale: Vec<f64> = (0..n)
            .map(|i| {
                let d = vals[p.slot(i, i)].abs();
                if d > 0.0 {
                    1.0 / d.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        // Minimizing by function values resolves the gradient only to about
        // sqrt(2 eps |f| lambda_max) (lambda_max of the Jacobi-scaled Hessian,
        // bounded by Gershgorin): the floor of this method in residual units.
        let mut gersh: f64 = 0.0;
        {
            let mut rows = vec![0.0; n];
            for j in 0..n {
                for q in p.col_ptr[j]..p.col_ptr[j + 1] {
                    let i = p.row_idx[q];
                    if i < n {
                        let a = vals[q].abs() * scale[i] * scale[j];
                        rows[i] += a;
                        if i != j {
                            rows[j] += a;
                        }
                    }
                }
            }
            for r in rows {
                gersh = gersh.max(r);
            }
        }
        let mult = st.multipliers.clone();
        // stop an inner run when the cost no longer changes beyond round-off
        let cost_scale = (ev.energy.abs() + ev.load_potential.abs())
            .max(sys.s.reference_stiffness / sys.s.reference_length);
        floor = (2.0 * f64::EPSILON * cost_scale * gersh).sqrt()
            * (0..n).map(|i| sys.scale[i] / scale[i]).fold(0.0, f64::max);
        let inner = Inner {
            sys,
            base: &st,
            mult: &mult,
            rho,
            scale: &scale,
        };
        // gradient tolerance in the scaled variables, from the residual tolerance
        let gtol = (0..n)
            .map(|i| opts.tolerance / sys.scale[i] * scale[i])
            .fold(f64::INFINITY, f64::min)
            * 1e-2;
        let ls = HagerZhangLineSearch::new();
        let solver = match LBFGS::new(ls, 10)
            .with_tolerance_grad(gtol)
            .and_then(|s| s.with_tolerance_cost(0.0))
        {
            Ok(s) => s,
            Err(e) => {
                rep.failure = Some(SolverFailure::LbfgsSetup(e.to_string()));
                return (st, rep);
            }
        };
        let res = Executor::new(inner, solver)
            .configure(|s| s.param(vec![0.0; n]).max_iters(max_inner))
            .run();
        let z = match res {
            Ok(r) => {
                rep.iterations += r.state.iter as usize;
                match r.state.best_param.or(r.state.param) {
                    Some(z) => z,
                    None => break,
                }
            }
            Err(e) => {
                rep.failure = Some(SolverFailure::LbfgsFailed(e.to_string()));
                return (st, rep);
            }
        };
        let y: Vec<f64> = z.iter().zip(&scale).map(|(a, s)| a * s).collect();
        let mut next = st.apply(sys.s, &sys.to_full(&y));
        let evn = sys.evaluate(&next, Derivatives::Energy);
        for (m, c) in next.multipliers.iter_mut().zip(&evn.constraints) {
            *m += rho * c.value;
        }
        st = next;
    }
    rep.failure = Some(SolverFailure::MultiplierUpdates { updates: max_outer });
    (st, rep)
}

/// Replace the multipliers of `st` by their least-squares estimate when that
/// explains the forces better (smaller scaled residual, max norm).
fn adopt_better_multipliers(sys: &mut System, st: &mut State, ev: &Evaluation) {
    if let Some(mu) = sys.multiplier_estimate(st, ev) {
        let norm = |m: &[f64]| {
            sys.residual(ev, m)
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
        };
        if norm(&mu) < norm(&st.multipliers) {
            st.multipliers = mu;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{derivative, SplitMix64};

    #[test]
    fn augmented_lagrangian_gradient_matches_its_cost() {
        let text = crate::scene::workloads::elastica_scene(8, 0.1, 2, "lbfgs");
        let scene = crate::scene::parse(text.as_bytes()).unwrap();
        let pb = crate::driver::problem(&scene).unwrap();
        let sys = System::new(&pb.structure);
        let mut rng = SplitMix64(5);
        let n = sys.n_unknowns();
        let mult: Vec<f64> = (0..pb.structure.constraints.len())
            .map(|_| rng.uniform(-3.0, 3.0))
            .collect();
        let scale: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 2.0)).collect();
        let inner = Inner {
            sys: &sys,
            base: &pb.state,
            mult: &mult,
            rho: sys.rho,
            scale: &scale,
        };
        let z: Vec<f64> = (0..n).map(|_| rng.uniform(-0.05, 0.05)).collect();
        let g = inner.gradient(&z).unwrap();
        let gmax = g.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for i in 0..n {
            let fd = derivative(
                |d| {
                    let mut zz = z.clone();
                    zz[i] += d;
                    inner.cost(&zz).unwrap()
                },
                1e-4,
            );
            assert!(
                (fd - g[i]).abs() <= 1e-6 * gmax,
                "component {i}: {} vs {fd}",
                g[i]
            );
        }
    }
}
