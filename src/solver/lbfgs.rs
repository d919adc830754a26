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
use super::newton::{augmented_lagrangian, max_norm, stop, NewtonOptions, NewtonReport};
use super::problem::{Derivatives, EquilibriumProblem};
use argmin::core::{CostFunction, Executor, Gradient};
use argmin::solver::linesearch::HagerZhangLineSearch;
use argmin::solver::quasinewton::LBFGS;

/// The inner minimization of one outer iteration: L_A as a function of the
/// scaled unknowns z (y = scale * z) in the chart of `base`.
struct Inner<'a, P: EquilibriumProblem> {
    p: &'a P,
    base: &'a P::State,
    mult: &'a [f64],
    rho: f64,
    scale: &'a [f64],
}

impl<P: EquilibriumProblem> Inner<'_, P> {
    fn state(&self, z: &[f64]) -> P::State {
        let y: Vec<f64> = z.iter().zip(self.scale).map(|(a, s)| a * s).collect();
        // frozen chart: for rods, the stencils transport from the base tangents
        self.p.apply_in_chart(self.base, &y)
    }
}

/// An error that ends argmin's run at the next cost or gradient evaluation once a
/// stop was asked for ([`crate::control::interrupted`]).
fn stop_requested() -> Result<(), argmin::core::Error> {
    if crate::control::interrupted() {
        Err(argmin::core::Error::msg("interrupted"))
    } else {
        Ok(())
    }
}

impl<P: EquilibriumProblem> CostFunction for Inner<'_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        stop_requested()?;
        if z.iter().any(|v| !v.is_finite()) {
            return Err(argmin::core::Error::msg(
                "non-finite L-BFGS iterate (the search direction broke down)",
            ));
        }
        let ev = self.p.evaluate(&self.state(z), Derivatives::Energy);
        let v = augmented_lagrangian(self.p, &ev, self.mult, self.rho);
        // a non-finite trial (a step far outside the domain) is rejected by the line search
        Ok(if v.is_finite() { v } else { f64::INFINITY })
    }
}

impl<P: EquilibriumProblem> Gradient for Inner<'_, P> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        stop_requested()?;
        let ev = self.p.evaluate(&self.state(z), Derivatives::Gradient);
        let eff: Vec<f64> = self
            .p
            .constraint_values(&ev)
            .iter()
            .zip(self.mult)
            .map(|(c, &mu)| mu + self.rho * c)
            .collect();
        Ok(self
            .p
            .lagrangian_gradient(&ev, &eff)
            .iter()
            .zip(self.scale)
            .map(|(v, s)| v * s)
            .collect())
    }
}

/// Solve one equilibrium by L-BFGS on the augmented Lagrangian. `iterations`
/// counts L-BFGS iterations (summed over the multiplier updates).
pub fn solve<P: EquilibriumProblem>(
    p: &mut P,
    mut st: P::State,
    opts: &NewtonOptions,
) -> (P::State, NewtonReport<P::Evaluation>) {
    let mut rep = NewtonReport::default();
    let n = p.n_unknowns();
    let max_outer = 60;
    let max_inner = 200 * opts.max_iterations.max(1) as u64;
    let mut floor = 0.0;
    // first-order multipliers if they explain the forces better than the given ones
    {
        let ev = p.evaluate(&st, Derivatives::Gradient);
        adopt_better_multipliers(p, &mut st, &ev);
    }
    for outer in 0..max_outer {
        let rho = if outer == 0 {
            10.0 * p.penalty()
        } else {
            p.penalty()
        };
        let ev = p.evaluate(&st, Derivatives::Hessian);
        let r = p.residual(&ev, p.multipliers(&st));
        let rn = max_norm(&r);
        if stop(p, &st, &ev, rn, opts.tolerance, floor, &mut rep) {
            // the same for the final state (its inertia depends on the multipliers)
            adopt_better_multipliers(p, &mut st, &ev);
            return (st, rep);
        }
        // Jacobi scaling from the diagonal of the augmented Hessian
        let vals = p.kkt_values(&ev, p.multipliers(&st), 0.0, p.penalty());
        let pat = &p.factorization().pattern;
        let scale: Vec<f64> = (0..n)
            .map(|i| {
                let d = vals[pat.slot(i, i)].abs();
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
                for q in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                    let i = pat.row_idx[q];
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
        drop(vals);
        let mult = p.multipliers(&st).to_vec();
        // stop an inner run when the cost no longer changes beyond round-off
        let cost_scale = p.potential_magnitude(&ev).max(p.potential_unit());
        let res_scale = p.scale();
        floor = (2.0 * f64::EPSILON * cost_scale * gersh).sqrt()
            * (0..n).map(|i| res_scale[i] / scale[i]).fold(0.0, f64::max);
        // gradient tolerance in the scaled variables, from the residual tolerance
        let gtol = (0..n)
            .map(|i| opts.tolerance / res_scale[i] * scale[i])
            .fold(f64::INFINITY, f64::min)
            * 1e-2;
        let inner = Inner {
            p: &*p,
            base: &st,
            mult: &mult,
            rho,
            scale: &scale,
        };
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
                rep.failure = Some(if crate::control::interrupted() {
                    SolverFailure::Interrupted
                } else {
                    SolverFailure::LbfgsFailed(e.to_string())
                });
                return (st, rep);
            }
        };
        let y: Vec<f64> = z.iter().zip(&scale).map(|(a, s)| a * s).collect();
        let mut next = p.apply(&st, &y);
        let evn = p.evaluate(&next, Derivatives::Energy);
        let c = p.constraint_values(&evn);
        for (m, c) in p.multipliers_mut(&mut next).iter_mut().zip(&c) {
            *m += rho * c;
        }
        st = next;
    }
    rep.failure = Some(SolverFailure::MultiplierUpdates { updates: max_outer });
    (st, rep)
}

/// Least-squares multipliers at a state: mu minimizing |grad Pi + A^T mu| in
/// the inverse metric, from the KKT system [[D, A^T], [A, 0]] [v; mu] = [-g; 0]
/// on the problem's pattern (D the metric diagonal, with a small -eps I in the
/// multiplier block). At an equilibrium these are its multipliers (to
/// O(eps)); elsewhere a first-order estimate.
pub fn multiplier_estimate<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
) -> Option<Vec<f64>> {
    let n = p.n_unknowns();
    let m = p.n_constraints();
    let v = metric_kkt_values(p, ev)?;
    let zero = vec![0.0; m];
    let mut rhs: Vec<f64> = p
        .lagrangian_gradient(ev, &zero)
        .iter()
        .map(|v| -v)
        .collect();
    rhs.extend(std::iter::repeat_n(0.0, m));
    let z = p.factorization().solve(&v, &rhs);
    let mu = z[n..].to_vec();
    mu.iter().all(|x| x.is_finite()).then_some(mu)
}

/// Factor [[D, A^T], [A, -eps I]] and return its values.
fn metric_kkt_values<P: EquilibriumProblem>(p: &mut P, ev: &P::Evaluation) -> Option<Vec<f64>> {
    let n = p.n_unknowns();
    let m = p.n_constraints();
    let pat = &p.factorization().pattern;
    let diag: Vec<usize> = (0..pat.dim).map(|i| pat.slot(i, i)).collect();
    let mut v = vec![0.0; pat.row_idx.len()];
    p.add_jacobian(ev, &mut v);
    for (i, &d) in p.metric().iter().enumerate() {
        v[diag[i]] += d;
    }
    // Tikhonov term -eps I on the multipliers: a minimum-norm estimate where the
    // constraints are (nearly) redundant, e.g. a straight rod between fixed ends
    let dmin = p.metric().iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let eps = 1e-8 / dmin.max(1e-300);
    for j in 0..m {
        v[diag[n + j]] -= eps;
    }
    p.factorization().factor(&v).ok()?;
    Some(v)
}

/// Replace the multipliers of `st` by their least-squares estimate when that
/// explains the forces better (smaller scaled residual, max norm).
fn adopt_better_multipliers<P: EquilibriumProblem>(
    p: &mut P,
    st: &mut P::State,
    ev: &P::Evaluation,
) {
    if let Some(mu) = multiplier_estimate(p, ev) {
        let norm = |m: &[f64]| max_norm(&p.residual(ev, m));
        if norm(&mu) < norm(p.multipliers(st)) {
            p.multipliers_mut(st).copy_from_slice(&mu);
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
        let sys = crate::evaluation::System::new(&pb.structure);
        let mut rng = SplitMix64(5);
        let n = sys.n_unknowns();
        let mult: Vec<f64> = (0..pb.structure.constraints.len())
            .map(|_| rng.uniform(-3.0, 3.0))
            .collect();
        let scale: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 2.0)).collect();
        let inner = Inner {
            p: &sys,
            base: &pb.state,
            mult: &mult,
            rho: sys.penalty(),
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
