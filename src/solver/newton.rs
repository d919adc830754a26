//! Newton's method on the equilibrium equations of the constrained potential,
//!   grad Pi(y) + A(y)^T mu = 0,   c(y) = 0,
//! with the exact Hessian of the Lagrangian and a backtracking line search.
//!
//! Two globalizations:
//! - [`Mode::Equilibrium`]: merit = norm of the scaled residual. Newton converges
//!   to the nearby equilibrium whatever its stability (`on_saddle: stay`); shifts
//!   sigma D are added only when the factorization breaks down.
//! - [`Mode::Descent`]: the reduced Hessian is shifted until positive definite and
//!   the merit is the augmented Lagrangian Pi + mu.c + rho/2 |c|^2, so iterates go
//!   downhill towards a minimum (used to leave a saddle); it ends with plain
//!   Newton iterations once the shift is no longer needed.
//!
//! The scaled residual: forces times L^2/B, moments times L/B, constraint values
//! divided by L (B the reference stiffness, L the reference length).
//!
//! Stopping rule: the scaled residual (max norm) is at most the tolerance, or
//! Newton has stagnated (less than a halving in one iteration) below the
//! round-off floor of the residual, eps sum_j |J_ij| |q_j| (scaled like the
//! residual): one unit in the last place of the positions changes a nodal force
//! by about B/l^3 ulp(x), so the floor grows like N^3 (about 1e-9 B/L^2 at 128
//! edges per unit length). Such a step is accepted and its `residual` says what
//! was reached.

use super::failure::SolverFailure;
use super::kkt::{Factorization, Pattern};
use super::scatter::Scatter;
use crate::evaluation::{evaluate, Buffer, ByDof, Derivatives, Evaluation, Layout, Pool, Pools};
use crate::structure::constraints::constraint_dofs;
use crate::structure::symmetry::SymmetryCell;
use crate::structure::{DofKind, State, Structure};

/// The globalization of Newton's iterations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Converge to the nearby equilibrium whatever its stability: merit the 2-norm of the scaled
    /// residual, shifts sigma D only when the factorization fails.
    Equilibrium,
    /// Go downhill towards a minimum (to leave a saddle): K shifted by sigma D until the reduced
    /// Hessian is positive definite (negative pivots = number of constraints), merit the augmented
    /// Lagrangian Pi + mu.c + rho/2 |c|^2.
    Descent,
}

/// When Newton stops, and whether it may take chord steps.
#[derive(Clone, Debug)]
pub struct NewtonOptions {
    /// Converged when the max norm of the scaled residual (forces times L^2/B, moments times L/B,
    /// constraint values over L: dimensionless) is at most this.
    pub tolerance: f64,
    /// The most iterations (ten times as many in descent mode) before failing with
    /// `SolverFailure::IterationLimit`.
    pub max_iterations: usize,
    /// Chord steps: while Newton contracts the residual fast (by
    /// [`CHORD_CONTRACTION`] or more in the last iteration), the next step reuses the
    /// last factorization instead of factoring the Hessian at the new iterate.
    pub reuse_factorization: bool,
}

/// The contraction of the last iteration, r_k <= CHORD_CONTRACTION r_(k-1), below
/// which a chord step is tried. A chord step with the Jacobian K(y_j) of an earlier
/// iterate contracts by about |K(y_k) - K(y_j)| |K^-1| = O(|y_k - y_j|), the same
/// order as Newton's last contraction r_k / r_(k-1) = O(|y_k - y_(k-1)|): fast
/// contraction predicts a good chord step (Shamanskii's modified Newton).
pub const CHORD_CONTRACTION: f64 = 1e-2;

/// What one Newton solve did: iterations, residual history, floor, outcome.
#[derive(Clone, Debug, Default)]
pub struct NewtonReport {
    /// Iterations taken (chord steps included; the residual history has one more entry, the start).
    pub iterations: usize,
    /// Scaled residual (max norm) of every iterate, the last one converged.
    pub residuals: Vec<f64>,
    /// Estimated round-off floor of the scaled residual at the last iterate (see [`System::residual_floor`]).
    pub floor: f64,
    /// Whether the last iterate met the tolerance, or stagnated below the round-off floor `floor`.
    pub converged: bool,
    /// Why the solver stopped, when it did not converge.
    pub failure: Option<SolverFailure>,
    /// The evaluation (with Hessians) at the returned state, when Newton converged
    /// there: post-processing reuses it instead of evaluating again.
    pub evaluation: Option<Evaluation>,
}

/// The system of one structure: layout, KKT pattern with slot maps, factorization.
pub struct System<'a> {
    /// The structure (the whole structure, or the symmetry cell's for `cell`).
    pub s: &'a Structure,
    /// Where each stencil's eight local variables go in the full DOFs.
    pub layout: Layout,
    /// The LDL^T of the KKT matrix on its pattern: the unknowns, then one row per constraint.
    pub fact: Factorization,
    /// Where the stencils' and constraints' terms go in the KKT values.
    scatter: Scatter,
    /// Reused storage of evaluations and of the KKT values.
    pools: Pools,
    kkt_pool: Pool<f64>,
    /// Residual scale and metric of each unknown.
    pub scale: Vec<f64>,
    /// The metric D on each unknown, B w/L^3 for a position and B w/L for an angle (w =
    /// `DofMap::weight`, a length per L): the shifts sigma D and the reduced Hessian's eigenvalues
    /// are in it.
    pub metric: Vec<f64>,
    /// The penalty of the rho A^T A term of K, the material's largest second derivative over the
    /// cube of the shortest rest length: K is positive definite where the reduced Hessian is, the
    /// step unchanged.
    pub rho: f64,
    /// The system of the structure's symmetry cell: Newton's equilibrium
    /// iterations run there while the state is symmetric (`structure::symmetry`).
    pub cell: Option<Box<System<'a>>>,
    /// Per full DOF, the (constraint, local index) entries of the constraints'
    /// gradients on it, in constraint order (a DOF-parallel A^T v in serial order).
    constraint_gather: ByDof<(u32, u32)>,
}

/// Problems with at least this many constraints sum A^T v in parallel.
const PARALLEL_CONSTRAINTS: usize = 2048;

impl<'a> System<'a> {
    /// The system of `s`: its layout, the KKT pattern (the unknowns of each stencil, term and
    /// constraint coupled, a constraint's column after the unknowns), analysed once, the scatter
    /// maps, the residual scale (L^2/B per position, L/B per angle), the metric, rho, and its
    /// symmetry cell's own system if it has one.
    pub fn new(s: &'a Structure) -> Self {
        let layout = Layout::new(s);
        let d = &s.dofs;
        let n = d.n_unknowns();
        let m = s.constraints.len();
        let mut entries: Vec<(usize, usize)> = Vec::new();
        let unknowns_of = |dofs: &[usize]| -> Vec<usize> {
            let mut us: Vec<usize> = dofs
                .iter()
                .flat_map(|&x| d.unknown_terms(x))
                .map(|t| t.0)
                .collect();
            us.sort_unstable();
            us.dedup();
            us
        };
        for st in layout
            .stencils
            .iter()
            .map(|st| &st.dofs[..])
            .chain(s.terms.iter().map(|t| t.dofs()))
        {
            let us = unknowns_of(st);
            for &a in &us {
                for &b in &us {
                    if a <= b {
                        entries.push((a, b));
                    }
                }
            }
        }
        let cons_dofs: Vec<Vec<usize>> = s
            .constraints
            .iter()
            .map(|c| constraint_dofs(c, s))
            .collect();
        for (j, cd) in cons_dofs.iter().enumerate() {
            let us = unknowns_of(cd);
            for &a in &us {
                entries.push((a, n + j));
                for &b in &us {
                    entries.push((a, b));
                }
            }
        }
        let constraint_items: Vec<(usize, (u32, u32))> = cons_dofs
            .iter()
            .enumerate()
            .flat_map(|(j, cd)| {
                cd.iter()
                    .enumerate()
                    .map(move |(p, &f)| (f, (j as u32, p as u32)))
            })
            .collect();
        let constraint_gather = ByDof::new(d.n_full(), &constraint_items);
        let pattern = Pattern::new(n + m, n, entries.into_iter());
        let scatter = Scatter::new(s, &layout, &pattern, &cons_dofs);
        let (b, l) = (s.reference_stiffness, s.reference_length);
        let scale = d
            .free
            .iter()
            .map(|&f| match d.kind(f) {
                DofKind::Position => l * l / b,
                DofKind::Angle => l / b,
            })
            .collect();
        let metric = d
            .free
            .iter()
            .map(|&f| match d.kind(f) {
                DofKind::Position => b / l * d.weight[f] / (l * l),
                DofKind::Angle => b / l * d.weight[f],
            })
            .collect();
        let lmin = s
            .edges
            .iter()
            .map(|e| e.rest_length)
            .fold(f64::INFINITY, f64::min);
        let rho = s.material.max_stiffness() / lmin.powi(3);
        System {
            s,
            layout,
            fact: Factorization::new(pattern),
            scatter,
            pools: Pools::default(),
            kkt_pool: Pool::new(),
            scale,
            metric,
            rho,
            cell: s
                .symmetry
                .as_deref()
                .map(|sc| Box::new(System::new(&sc.cell))),
            constraint_gather,
        }
    }

    /// Number of unknowns of this system (a cell system's: the representatives).
    pub fn n_unknowns(&self) -> usize {
        self.s.dofs.n_unknowns()
    }

    /// Numeric factorizations so far, the symmetry cell's included.
    pub fn numeric_factorizations(&self) -> usize {
        self.fact.numeric_count + self.cell.as_ref().map_or(0, |c| c.fact.numeric_count)
    }

    /// Symbolic analyses so far (one per pattern: the structure's and its cell's).
    pub fn symbolic_factorizations(&self) -> usize {
        self.fact.symbolic_count + self.cell.as_ref().map_or(0, |c| c.fact.symbolic_count)
    }

    /// The evaluation of this system's structure at `st` to the order `order`, in the system's
    /// pooled storage.
    pub fn evaluate(&self, st: &State, order: Derivatives) -> Evaluation {
        evaluate(self.s, &self.layout, st, order, &self.pools)
    }

    /// Scaled residual [grad L on unknowns * scale; c / L].
    pub fn residual(&self, ev: &Evaluation, mult: &[f64]) -> Vec<f64> {
        let g = self.lagrangian_gradient(ev, mult, 0.0);
        let mut r: Vec<f64> = self
            .s
            .dofs
            .gather(&g)
            .iter()
            .zip(&self.scale)
            .map(|(v, &sc)| v * sc)
            .collect();
        r.extend(
            ev.constraints
                .iter()
                .map(|c| c.value / self.s.reference_length),
        );
        r
    }

    /// Values of the KKT matrix (upper triangle) at an evaluation with Hessians,
    /// with the reduced Hessian shifted by -sigma D.
    pub fn kkt_values(&self, ev: &Evaluation, mult: &[f64], sigma: f64) -> Buffer<f64> {
        self.kkt_values_with(ev, mult, sigma, self.rho)
    }

    pub(crate) fn kkt_values_with(
        &self,
        ev: &Evaluation,
        mult: &[f64],
        sigma: f64,
        rho: f64,
    ) -> Buffer<f64> {
        self.scatter
            .values(ev, mult, sigma, rho, &self.metric, &self.kkt_pool)
    }

    /// Least-squares multipliers at a state: mu minimizing |grad Pi + A^T mu| in
    /// the inverse metric, from the KKT system [[D, A^T], [A, 0]] [v; mu] = [-g; 0]
    /// on the same pattern (D the metric diagonal, with a small -eps I in the
    /// multiplier block). At an equilibrium these are its multipliers (to
    /// O(eps)); elsewhere a first-order estimate.
    pub fn multiplier_estimate(&mut self, st: &State, ev: &Evaluation) -> Option<Vec<f64>> {
        let n = self.n_unknowns();
        let v = self.metric_kkt_values(ev)?;
        let zero = vec![0.0; st.multipliers.len()];
        let g = self.lagrangian_gradient(ev, &zero, 0.0);
        let mut rhs: Vec<f64> = self.s.dofs.gather(&g).iter().map(|v| -v).collect();
        rhs.extend(std::iter::repeat_n(0.0, st.multipliers.len()));
        let z = self.fact.solve(&v, &rhs);
        let mu = z[n..].to_vec();
        mu.iter().all(|x| x.is_finite()).then_some(mu)
    }

    /// Factor [[D, A^T], [A, -eps I]] and return its values.
    fn metric_kkt_values(&mut self, ev: &Evaluation) -> Option<Vec<f64>> {
        let n = self.n_unknowns();
        let mut v = vec![0.0; self.fact.pattern.row_idx.len()];
        self.scatter.add_jacobian(ev, &mut v);
        for (i, &m) in self.metric.iter().enumerate() {
            v[self.scatter.diag[i]] += m;
        }
        // Tikhonov term -eps I on the multipliers: a minimum-norm estimate where the
        // constraints are (nearly) redundant, e.g. a straight rod between fixed ends
        let dmin = self.metric.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let eps = 1e-8 / dmin.max(1e-300);
        for j in 0..ev.constraints.len() {
            v[self.scatter.diag[n + j]] -= eps;
        }
        self.fact.factor(&v).ok()?;
        Some(v)
    }

    /// Round-off floor of the scaled residual: max_i scale_i eps sum_j |J_ij| |q_j|,
    /// J the Jacobian of the equilibrium equations (Hessian of the Lagrangian and
    /// constraint Jacobian), |q_j| the magnitude of unknown j (at least L for
    /// positions and 1 for angles) or of multiplier j.
    pub fn residual_floor(&self, st: &State, ev: &Evaluation) -> f64 {
        let d = &self.s.dofs;
        let n = d.n_unknowns();
        let l = self.s.reference_length;
        let vals = self.kkt_values_with(ev, &st.multipliers, 0.0, 0.0);
        let mag: Vec<f64> = d
            .free
            .iter()
            .map(|&f| match d.kind(f) {
                DofKind::Position => st.q(self.s, f).abs().max(l),
                DofKind::Angle => st.q(self.s, f).abs().max(1.0),
            })
            .chain(st.multipliers.iter().map(|m| m.abs()))
            .collect();
        let p = &self.fact.pattern;
        let mut acc = vec![0.0; p.dim];
        for j in 0..p.dim {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                acc[i] += vals[k].abs() * mag[j];
                if i != j {
                    acc[j] += vals[k].abs() * mag[i];
                }
            }
        }
        let floor = (0..n).map(|i| acc[i] * self.scale[i]).fold(0.0, f64::max);
        floor * f64::EPSILON
    }

    /// Right-hand side -(g + rho A^T c ; c) in unscaled units.
    pub fn rhs(&self, ev: &Evaluation, mult: &[f64]) -> Vec<f64> {
        let d = &self.s.dofs;
        let n = d.n_unknowns();
        let g = self.lagrangian_gradient(ev, mult, self.rho);
        let mut r: Vec<f64> = d.gather(&g).iter().map(|v| -v).collect();
        r.extend(ev.constraints.iter().map(|c| -c.value));
        debug_assert_eq!(r.len(), n + ev.constraints.len());
        r
    }

    /// grad Pi + A^T mu + rho A^T c on the full DOFs (rho = 0: the gradient of the
    /// Lagrangian), summed per DOF in constraint order: in parallel above
    /// [`PARALLEL_CONSTRAINTS`], with the same values as a serial pass over the
    /// constraints.
    pub fn lagrangian_gradient(&self, ev: &Evaluation, mult: &[f64], rho: f64) -> Vec<f64> {
        let mut g = ev.grad.to_vec();
        let parallel = ev.constraints.len() >= PARALLEL_CONSTRAINTS;
        self.constraint_gather
            .add_into(&mut g, parallel, |entries, o| {
                for &(j, p) in entries {
                    *o += mult[j as usize] * ev.constraints[j as usize].grad[p as usize];
                }
                if rho != 0.0 {
                    for &(j, p) in entries {
                        let c = &ev.constraints[j as usize];
                        *o += rho * c.grad[p as usize] * c.value;
                    }
                }
            });
        g
    }

    /// Full-DOF increment from an unknown-space vector.
    pub fn to_full(&self, dy: &[f64]) -> Vec<f64> {
        self.s.dofs.spread(dy)
    }

    fn trial(&self, st: &State, dz: &[f64], alpha: f64) -> State {
        let n = self.n_unknowns();
        let dy: Vec<f64> = dz[..n].iter().map(|v| alpha * v).collect();
        let mut t = st.apply(self.s, &self.to_full(&dy));
        for (m, d) in t.multipliers.iter_mut().zip(&dz[n..]) {
            *m += alpha * d;
        }
        t
    }

    /// Tangent (Euler) predictor from `st` to `target`: the derivative of the
    /// solution path, dz/dlambda = K^-1 d(rhs)/dlambda at `st` (K the KKT matrix at
    /// `st`, the lambda-derivative of the right-hand side by a central difference
    /// over +-1e-4 of the step, since moving the prescribed ends alone is strongly
    /// nonlinear, e.g. in the edge lengths of an almost flat helix), times
    /// (target - lambda), applied with the prescribed values at `target`.
    /// Unlike moving only the prescribed values, it carries the whole structure
    /// along to first order (multipliers included). None if K cannot be factored
    /// or `st` is singular (zero eigenvalues of the reduced Hessian).
    /// At a symmetric state the tangent is the symmetry cell's (the path's tangent
    /// at a symmetric state is symmetric wherever the cell's is unique).
    pub fn tangent_predictor(&mut self, st: &State, target: f64) -> Option<State> {
        if let Some((cell, sc)) = self.cell_at(st) {
            return cell
                .tangent_here(&sc.to_cell(st.clone()), target)
                .map(|t| sc.from_cell(t));
        }
        self.tangent_here(st, target)
    }

    /// The symmetry cell's system and the cell, when there is one and `st` is symmetric.
    fn cell_at(&mut self, st: &State) -> Option<(&mut System<'a>, &'a SymmetryCell)> {
        let sc = self.s.symmetry.as_deref()?;
        let cell = self.cell.as_deref_mut()?;
        sc.symmetry.holds_at(self.s, st).then_some((cell, sc))
    }

    fn tangent_here(&mut self, st: &State, target: f64) -> Option<State> {
        let dl = target - st.lambda;
        let delta = 1e-4 * dl;
        let ev0 = self.evaluate(st, Derivatives::Hessian);
        // at a singular state the tangent is not unique (it may be a mechanism,
        // e.g. the rigid tilt of a single stress-free helix in Case 3); at a
        // regular saddle it is, and it continues the branch (`on_saddle: stay`)
        if self.inertia(&ev0, &st.multipliers).1 > 0 {
            return None;
        }
        let vals = self.factor_with_shift(&ev0, &st.multipliers, Mode::Equilibrium, 0.0)?;
        let rhs_at = |sys: &Self, l: f64| {
            let mut t = st.clone();
            t.set_lambda(sys.s, l);
            sys.rhs(&sys.evaluate(&t, Derivatives::Gradient), &t.multipliers)
        };
        let (r1, r0) = (
            rhs_at(self, st.lambda + delta),
            rhs_at(self, st.lambda - delta),
        );
        let drhs: Vec<f64> = r1
            .iter()
            .zip(&r0)
            .map(|(a, b)| (a - b) / (2.0 * delta))
            .collect();
        let dz = self.fact.solve(&vals, &drhs);
        if dz.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut out = st.clone();
        out.set_lambda(self.s, target);
        Some(self.trial(&out, &dz, dl))
    }

    /// The merit of Newton's equilibrium mode at a state: the 2-norm of the scaled residual.
    pub fn residual_norm(&self, st: &State) -> f64 {
        let ev = self.evaluate(st, Derivatives::Gradient);
        norm2(&self.residual(&ev, &st.multipliers))
    }

    /// Augmented Lagrangian merit Pi + mu.c + rho/2 |c|^2.
    fn augmented(&self, st: &State) -> f64 {
        let ev = self.evaluate(st, Derivatives::Energy);
        let mut v = ev.energy + ev.load_potential;
        for (c, &mu) in ev.constraints.iter().zip(&st.multipliers) {
            v += mu * c.value + 0.5 * self.rho * c.value * c.value;
        }
        v
    }

    /// Factor the KKT matrix, shifting by sigma D until it succeeds (and, in
    /// descent mode, until the reduced Hessian is positive definite).
    /// `proximal` >= 0 is a Levenberg-Marquardt shift +proximal D applied from the start.
    fn factor_with_shift(
        &mut self,
        ev: &Evaluation,
        mult: &[f64],
        mode: Mode,
        proximal: f64,
    ) -> Option<Buffer<f64>> {
        let m = self.s.constraints.len();
        let mut sigma = -proximal;
        let base = 1e-8f64.max(proximal);
        for _ in 0..60 {
            let vals = self.kkt_values(ev, mult, sigma);
            let ok = self.fact.factor(&vals).is_ok();
            if ok && (mode == Mode::Equilibrium || self.fact.negative_pivots() == m) {
                return Some(vals);
            }
            sigma = if sigma == 0.0 { -base } else { sigma * 4.0 };
        }
        None
    }

    /// The Levenberg-Marquardt (proximal) shift of an iterate with scaled residual
    /// `rn`: zero for strictly convex densities; for a degenerate density (flat
    /// directions, e.g. Sadowsky with zeta = 0) sigma = min(rn, 1) in the metric D,
    /// which keeps the Newton matrix regular and vanishes at convergence
    /// (Yamashita-Fukushima: quadratic convergence to the solution set when the
    /// shift is proportional to the residual).
    fn proximal_shift(&self, rn: f64) -> f64 {
        if self.s.material.is_degenerate() {
            rn.min(1.0)
        } else {
            0.0
        }
    }

    /// Record the scaled residual `rn` of an iterate and decide whether to stop:
    /// converged at the tolerance, or stagnated (less than a halving since the
    /// last iterate) below the round-off floor (at least `method_floor`), or a
    /// non-finite residual (not converged, with a message).
    pub(crate) fn stop(
        &self,
        st: &State,
        ev: &Evaluation,
        rn: f64,
        tolerance: f64,
        method_floor: f64,
        rep: &mut NewtonReport,
    ) -> bool {
        rep.residuals.push(rn);
        if !rn.is_finite() {
            rep.failure = Some(SolverFailure::NonFiniteResidual);
            return true;
        }
        if rn <= tolerance {
            rep.converged = true;
            return true;
        }
        let k = rep.residuals.len();
        if k >= 2 && rn > 0.5 * rep.residuals[k - 2] {
            rep.floor = self.residual_floor(st, ev).max(method_floor);
            if rn <= rep.floor {
                rep.converged = true;
                return true;
            }
        }
        false
    }

    /// The trial state st + alpha dz and its merit (the 2-norm of the scaled
    /// residual, or the augmented Lagrangian in descent mode). The full step of
    /// equilibrium mode is evaluated with Hessians and that evaluation returned:
    /// it is usually accepted, and the next iteration (or the step record) reuses it.
    fn trial_merit(
        &self,
        st: &State,
        dz: &[f64],
        alpha: f64,
        mode: Mode,
    ) -> (State, f64, Option<Evaluation>) {
        let t = self.trial(st, dz, alpha);
        match mode {
            Mode::Equilibrium => {
                let order = if alpha == 1.0 {
                    Derivatives::Hessian
                } else {
                    Derivatives::Gradient
                };
                let e = self.evaluate(&t, order);
                let merit = norm2(&self.residual(&e, &t.multipliers));
                let evt = (order == Derivatives::Hessian).then_some(e);
                (t, merit, evt)
            }
            Mode::Descent => {
                let merit = self.augmented(&t);
                (t, merit, None)
            }
        }
    }

    /// Newton iterations from `st` (lambda and prescribed values already set).
    /// Equilibrium iterations from a symmetric state run on the symmetry cell (the
    /// same iterates, restricted to the symmetric subspace, at a fraction of the
    /// cost); the report's evaluation is then the whole structure's, expanded
    /// from the cell's by symmetry (`evaluation::symmetric`).
    pub fn solve(&mut self, st: State, opts: &NewtonOptions, mode: Mode) -> (State, NewtonReport) {
        if mode == Mode::Equilibrium {
            if let Some((cell, sc)) = self.cell_at(&st) {
                let (out, mut rep) = cell.solve_here(sc.to_cell(st), opts, mode);
                let out = sc.from_cell(out);
                rep.evaluation = rep.evaluation.take().map(|ev| {
                    crate::evaluation::symmetric::expand(self.s, sc, &ev, &out, &self.pools)
                });
                return (out, rep);
            }
        }
        self.solve_here(st, opts, mode)
    }

    /// Newton iterations on this system's own unknowns.
    fn solve_here(
        &mut self,
        mut st: State,
        opts: &NewtonOptions,
        mode: Mode,
    ) -> (State, NewtonReport) {
        let mut rep = NewtonReport::default();
        let mut max_it = opts.max_iterations;
        let mut damped = 0usize;
        if mode == Mode::Descent {
            max_it *= 10;
        }
        // the evaluation at the accepted full step of the line search, at Hessian order
        let mut pending: Option<Evaluation> = None;
        // the KKT values of the last factorization, while a chord step may reuse it
        let mut chord: Option<Buffer<f64>> = None;
        loop {
            let ev = pending
                .take()
                .unwrap_or_else(|| self.evaluate(&st, Derivatives::Hessian));
            let r = self.residual(&ev, &st.multipliers);
            let rn = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if self.stop(&st, &ev, rn, opts.tolerance, 0.0, &mut rep) {
                if rep.converged {
                    rep.evaluation = Some(ev);
                }
                return (st, rep);
            }
            if rep.iterations >= max_it {
                rep.failure = Some(SolverFailure::IterationLimit {
                    iterations: rep.iterations,
                    residual: rn,
                });
                return (st, rep);
            }
            rep.iterations += 1;
            let prox = self.proximal_shift(rn);
            let merit0 = match mode {
                Mode::Equilibrium => norm2(&r),
                Mode::Descent => self.augmented(&st),
            };
            let rhs = self.rhs(&ev, &st.multipliers);
            // a chord step with the last factorization, taken if it decreases the merit
            let k = rep.residuals.len();
            let fast = k >= 2 && rn <= CHORD_CONTRACTION * rep.residuals[k - 2];
            if let Some(vals) = chord.take().filter(|_| fast && prox == 0.0) {
                let dz = self.fact.solve(&vals, &rhs);
                if dz.iter().all(|v| v.is_finite()) {
                    let (t, merit, evt) = self.trial_merit(&st, &dz, 1.0, mode);
                    if merit.is_finite() && merit <= (1.0 - 1e-4) * merit0 {
                        st = t;
                        pending = evt;
                        chord = Some(vals);
                        continue;
                    }
                }
            }
            let Some(vals) = self.factor_with_shift(&ev, &st.multipliers, mode, prox) else {
                rep.failure = Some(SolverFailure::Singular);
                return (st, rep);
            };
            let dz = self.fact.solve(&vals, &rhs);
            if dz.iter().any(|v| !v.is_finite()) {
                rep.failure = Some(SolverFailure::NonFiniteStep);
                return (st, rep);
            }
            let mut alpha = 1.0;
            let mut accepted = None;
            let mut best: Option<(f64, State)> = None;
            for _ in 0..30 {
                let (t, merit, evt) = self.trial_merit(&st, &dz, alpha, mode);
                let ok = match mode {
                    Mode::Equilibrium => merit <= (1.0 - 1e-4 * alpha) * merit0,
                    Mode::Descent => merit <= merit0,
                };
                if ok && merit.is_finite() {
                    accepted = Some(t);
                    pending = evt;
                    break;
                }
                if merit.is_finite() && best.as_ref().is_none_or(|b| merit < b.0) {
                    best = Some((merit, t));
                }
                alpha *= 0.5;
            }
            if opts.reuse_factorization && mode == Mode::Equilibrium && alpha == 1.0 {
                chord = Some(vals);
            }
            // fail fast when the line search keeps cutting the step: the caller halves
            if mode == Mode::Equilibrium {
                damped = if alpha < 1e-3 { damped + 1 } else { 0 };
                if damped >= 8 {
                    rep.failure = Some(SolverFailure::NotConverging { residual: rn });
                    return (st, rep);
                }
            }
            st = match accepted {
                Some(t) => t,
                None => match best {
                    Some((mer, t)) if mer < merit0 => t,
                    _ if mode == Mode::Descent => {
                        // Downhill progress has stalled (round-off in the merit): finish with Newton.
                        return self.solve(st, opts, Mode::Equilibrium);
                    }
                    _ => {
                        // no decrease: converged if the residual is already at its round-off floor
                        rep.floor = self.residual_floor(&st, &ev);
                        if rn <= rep.floor {
                            rep.converged = true;
                        } else {
                            rep.failure = Some(SolverFailure::NoDecrease { residual: rn });
                        }
                        return (st, rep);
                    }
                },
            };
        }
    }
}

/// The Euclidean norm |v|_2 (the merit of equilibrium mode, of the scaled residual).
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::model::Material;
    use crate::geometry::curves::Curve;
    use crate::structure::build::{build, LoadSpec, Rest, RodSpec, RotationBc, SupportSpec};
    use crate::testing::{derivative, SplitMix64};
    use nalgebra::Vector3;

    /// A strongly bent, twisted polyline rod, clamped at its start, its end free to
    /// slide in e1 and turn about its d2, loaded there, and moved far from its rest state.
    fn sample() -> (Structure, State) {
        let mut rng = SplitMix64(3);
        let mut pts = vec![Vector3::zeros()];
        let mut dir = Vector3::x();
        for k in 0..6 {
            let turn = if k == 2 { 1e-6 } else { 1.3 };
            dir = (crate::geometry::rotation::exp_map(&(rng.vector(1.0).normalize() * turn)) * dir)
                .normalize();
            pts.push(pts.last().unwrap() + dir * rng.uniform(0.1, 0.25));
        }
        let d2: Vec<Vector3<f64>> = (0..6).map(|_| rng.vector(1.0)).collect();
        let rods = vec![RodSpec {
            name: "A".into(),
            curve: Curve::Polyline {
                points: pts,
                d2: Some(d2),
            },
            n_edges: 6,
        }];
        let sup = vec![
            SupportSpec {
                rod: 0,
                at_end: false,
                fixed: [true; 3],
                rotation: RotationBc::Clamped,
                moves: Vector3::zeros(),
                rotate: Vector3::zeros(),
            },
            SupportSpec {
                rod: 0,
                at_end: true,
                fixed: [false, true, true],
                rotation: RotationBc::AboutD2,
                moves: Vector3::zeros(),
                rotate: Vector3::zeros(),
            },
        ];
        let loads = vec![LoadSpec {
            rod: 0,
            at_end: true,
            force: Vector3::new(0.3, -0.2, 0.5),
        }];
        let (s, st) = build(
            &rods,
            &sup,
            &loads,
            Material::Kirchhoff {
                b1: 1.0,
                b2: 1.7,
                b3: 0.6,
            },
            Rest::Initial,
        )
        .unwrap();
        let mut st = st;
        st.lambda = 0.7;
        let dq: Vec<f64> = (0..s.dofs.n_full())
            .map(|i| {
                if s.dofs.unknown[i].is_some() {
                    rng.uniform(-0.3, 0.3)
                } else {
                    0.0
                }
            })
            .collect();
        let st = st.apply(&s, &dq);
        (s, st)
    }

    #[test]
    fn assembled_derivatives_match_finite_differences() {
        let (s, st) = sample();
        check_assembled_derivatives(&s, &st);
    }

    /// A nonlinear test term: E = k/4 (|x_a - x_b|^2 - r^2)^2 + c theta^2 x_a,z,
    /// coupling two points' positions and an edge angle.
    #[derive(Debug)]
    struct Spring {
        dofs: [usize; 7],
        k: f64,
        r: f64,
        c: f64,
    }

    impl crate::energy::term::EnergyTerm for Spring {
        fn dofs(&self) -> &[usize] {
            &self.dofs
        }
        fn evaluate(
            &self,
            q: &[f64],
            _lambda: f64,
            grad: Option<&mut [f64]>,
            hess: Option<&mut [f64]>,
        ) -> f64 {
            let d = [q[0] - q[3], q[1] - q[4], q[2] - q[5]];
            let u = d.iter().map(|v| v * v).sum::<f64>() - self.r * self.r;
            let th = q[6];
            if let Some(g) = grad {
                for i in 0..3 {
                    g[i] = self.k * u * d[i];
                    g[3 + i] = -self.k * u * d[i];
                }
                g[2] += self.c * th * th;
                g[6] = 2.0 * self.c * th * q[2];
            }
            if let Some(h) = hess {
                for i in 0..3 {
                    for j in 0..3 {
                        let v = self.k * (2.0 * d[i] * d[j] + if i == j { u } else { 0.0 });
                        h[i * 7 + j] = v;
                        h[(3 + i) * 7 + 3 + j] = v;
                        h[i * 7 + 3 + j] = -v;
                        h[(3 + i) * 7 + j] = -v;
                    }
                }
                h[2 * 7 + 6] = 2.0 * self.c * th;
                h[6 * 7 + 2] = 2.0 * self.c * th;
                h[6 * 7 + 6] = 2.0 * self.c * q[2];
            }
            0.25 * self.k * u * u + self.c * th * th * q[2]
        }
    }

    /// The assembled derivatives with an energy term added (`Structure::add_term`):
    /// its gradient and Hessian reach the Lagrangian's through the chain rule,
    /// a clamped point's DOFs included.
    #[test]
    fn assembled_derivatives_with_an_energy_term_match_finite_differences() {
        let (mut s, st) = sample();
        let (a, b) = (0, 4);
        let d = &s.dofs;
        let dofs = [
            d.pos(a, 0),
            d.pos(a, 1),
            d.pos(a, 2),
            d.pos(b, 0),
            d.pos(b, 1),
            d.pos(b, 2),
            d.theta(2),
        ];
        let term = Spring {
            dofs,
            k: 2.3,
            r: 0.2,
            c: 0.7,
        };
        let (eg, eh) = crate::energy::term::finite_difference_error(
            &term,
            &dofs.map(|f| st.q(&s, f)),
            0.7,
            1e-5,
        );
        assert!(eg <= 1e-8 && eh <= 1e-8, "{eg:e} {eh:e}");
        s.add_term(std::sync::Arc::new(term));
        check_assembled_derivatives(&s, &st);
    }

    /// A plug-in constraint: point p on the sphere |x_p - a| = r, c = (|x_p - a|^2 - r^2)/(2 r).
    #[derive(Debug)]
    struct OnSphere {
        dofs: [usize; 3],
        a: [f64; 3],
        r: f64,
    }

    impl crate::structure::constraints::ConstraintTerm for OnSphere {
        fn dofs(&self) -> &[usize] {
            &self.dofs
        }
        fn evaluate(&self, q: &[f64], grad: &mut [f64], hess: Option<&mut [f64]>) -> f64 {
            let d: Vec<f64> = (0..3).map(|k| q[k] - self.a[k]).collect();
            for k in 0..3 {
                grad[k] = d[k] / self.r;
            }
            if let Some(h) = hess {
                for k in 0..3 {
                    h[4 * k] = 1.0 / self.r;
                }
            }
            (d.iter().map(|v| v * v).sum::<f64>() - self.r * self.r) / (2.0 * self.r)
        }
    }

    /// The assembled derivatives with a plug-in constraint added
    /// (`Structure::add_constraint`): its Jacobian row and its multiplier times
    /// its Hessian reach the KKT matrix.
    #[test]
    fn assembled_derivatives_with_a_plugin_constraint_match_finite_differences() {
        let (mut s, mut st) = sample();
        let p = 3;
        let dofs = [s.dofs.pos(p, 0), s.dofs.pos(p, 1), s.dofs.pos(p, 2)];
        let c = OnSphere {
            dofs,
            a: [0.1, -0.2, 0.3],
            r: 0.4,
        };
        s.add_constraint(std::sync::Arc::new(c), &mut st);
        assert_eq!(st.multipliers.len(), s.constraints.len());
        check_assembled_derivatives(&s, &st);
    }

    /// The same on the symmetry cell of the paper's assembly (4 pairs, quarter
    /// turns), at a symmetric state moved far from the initial one: the cell's
    /// gradient (representatives plus the images' chain rule) and its KKT block
    /// are the derivatives of the cell's potential along its unknowns.
    #[test]
    fn cell_derivatives_match_finite_differences() {
        let scene = crate::scene::parse(
            br#"{"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64},
                 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.3, "B3": 0.769, "rest": "initial"},
                 "boundary": {"case": 2}, "mesh": {"edges_between_joints": 1},
                 "continuation": {"to_strain": -0.3, "steps": 1}}"#,
        )
        .unwrap();
        let pb = crate::driver::problem(&scene).unwrap();
        let sc = pb
            .structure
            .symmetry
            .as_deref()
            .expect("a quarter-turn symmetry");
        assert_eq!(sc.symmetry.order, 4);
        let cell = &sc.cell;
        assert_eq!(4 * cell.dofs.n_unknowns(), pb.structure.dofs.n_unknowns());
        let mut rng = SplitMix64(11);
        let mut st = sc.to_cell(pb.state.clone());
        st.set_lambda(cell, 0.5);
        let dy: Vec<f64> = (0..cell.dofs.n_unknowns())
            .map(|_| rng.uniform(-0.02, 0.02))
            .collect();
        let st = st.apply(cell, &cell.dofs.spread(&dy));
        assert!(sc.symmetry.holds_at(&pb.structure, &st));
        check_assembled_derivatives(cell, &st);
    }

    /// The Lagrangian L(y) = Pi + sum_j mu_j c_j with multipliers drawn at random:
    /// its gradient on the unknowns (`gather` of the full one), the primal KKT block
    /// (Hess L) and the Jacobian block (dc_j/dy_u) against finite differences.
    fn check_assembled_derivatives(s: &Structure, st: &State) {
        let sys = System::new(s);
        let ev = sys.evaluate(st, Derivatives::Hessian);
        let n = sys.n_unknowns();
        let mut rng = SplitMix64(5);
        let mu: Vec<f64> = (0..s.constraints.len())
            .map(|_| rng.uniform(-1.0, 1.0))
            .collect();
        let moved = |dy: &[f64]| sys.evaluate(&st.apply(s, &sys.to_full(dy)), Derivatives::Energy);
        let lagrangian = |dy: &[f64]| {
            let e = moved(dy);
            e.energy
                + e.load_potential
                + e.constraints
                    .iter()
                    .zip(&mu)
                    .map(|(c, m)| m * c.value)
                    .sum::<f64>()
        };
        let along = |i: usize, d: f64| {
            let mut dy = vec![0.0; n];
            dy[i] = d;
            dy
        };
        let h = 1e-3;
        let grad = s.dofs.gather(&sys.lagrangian_gradient(&ev, &mu, 0.0));
        let gmax = grad.iter().map(|g| g.abs()).fold(0.0, f64::max);
        for i in 0..n {
            let fd = derivative(|d| lagrangian(&along(i, d)), h);
            let g = grad[i];
            assert!(
                (fd - g).abs() <= 1e-6 * gmax.max(g.abs()),
                "gradient {i}: {g} vs {fd}"
            );
        }
        let vals = sys.kkt_values_with(&ev, &mu, 0.0, 0.0);
        let hmax = vals.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let pat = &sys.fact.pattern;
        let entry = |r: usize, c: usize| {
            let (r, c) = (r.min(c), r.max(c));
            let rows = &pat.row_idx[pat.col_ptr[c]..pat.col_ptr[c + 1]];
            rows.binary_search(&r)
                .map(|k| vals[pat.col_ptr[c] + k])
                .unwrap_or(0.0)
        };
        for i in 0..n {
            for j in 0..=i {
                // d^2 L / dy_i dy_j by differences of the first derivative along y_i
                let fd = derivative(
                    |dj| {
                        derivative(
                            |di| {
                                let mut dy = along(i, di);
                                dy[j] += dj;
                                lagrangian(&dy)
                            },
                            h,
                        )
                    },
                    h,
                );
                let hv = entry(i, j);
                assert!(
                    (fd - hv).abs() <= 1e-6 * hmax.max(hv.abs()),
                    "Hessian ({i},{j}): {hv} vs {fd}"
                );
            }
            for j in 0..s.constraints.len() {
                let fd = derivative(|d| moved(&along(i, d)).constraints[j].value, h);
                let a = entry(i, n + j);
                assert!(
                    (fd - a).abs() <= 1e-6 * a.abs().max(1.0),
                    "dc_{j}/dy_{i}: {a} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn constraint_derivatives_match_finite_differences() {
        let (s, st) = sample();
        let sys = System::new(&s);
        let ev = sys.evaluate(&st, Derivatives::Hessian);
        for (j, c) in ev.constraints.iter().enumerate() {
            let k = c.dofs.len();
            for p in 0..k {
                let val = |d: f64, q: Option<(usize, f64)>| {
                    let mut dq = vec![0.0; s.dofs.n_full()];
                    dq[c.dofs[p]] += d;
                    if let Some((q, e)) = q {
                        dq[c.dofs[q]] += e;
                    }
                    let t = st.apply(&s, &dq);
                    crate::structure::constraints::evaluate(&s.constraints[j], &s, &t.x, |x| {
                        t.q(&s, x)
                    })
                    .value
                };
                let fd = derivative(|d| val(d, None), 1e-4);
                assert!((fd - c.grad[p]).abs() < 1e-8, "constraint {j} gradient {p}");
                let hmax = (0..k * k).fold(0.0f64, |a, i| a.max(c.hessian(i / k, i % k).abs()));
                for q in 0..k {
                    let fd = derivative(|e| derivative(|d| val(d, Some((q, e))), 1e-3), 1e-3);
                    assert!(
                        (fd - c.hessian(p, q)).abs() < 1e-6 * hmax,
                        "constraint {j} Hessian ({p},{q})"
                    );
                }
            }
        }
    }
}
