//! The rod structure as an equilibrium problem for the solvers: its layout,
//! the KKT pattern analysed once with the scatter's slot maps, the residual
//! scale and the metric, and the symmetry cell's own system.
//!
//! Unknowns are the structure's free DOFs (`DofMap`); a step is applied by
//! `State::apply` (positions added, edge frames transported and rotated by
//! the twist increment, bodies rotated). Residual scale: forces times L^2/B,
//! moments times L/B, constraint values over L. Metric D: B w/L^3 for a
//! position and B w/L for an angle (w = `DofMap::weight`, a length per L).
//!
//! The symmetry cell (`structure::symmetry`) is a structure of its own whose
//! DOF map sends the representatives' unknowns to their images, so its
//! `System` is a second implementation of the same interface: this system's
//! [`EquilibriumProblem::equilibrium`] and [`System::tangent_predictor`] run
//! on the cell while the state is symmetric, and expand the result.

use super::layout::Family;
use super::scatter::Scatter;
use super::{evaluate, Buffer, ByDof, Derivatives, Evaluation, Layout, Pool, Pools};
use crate::solver::kkt::{Factorization, Pattern};
use crate::solver::newton::{self, Mode, NewtonOptions, NewtonReport};
use crate::solver::{inertia, lbfgs, tangent, EquilibriumProblem};
use crate::structure::constraints::constraint_dofs;
use crate::structure::symmetry::SymmetryCell;
use crate::structure::{DofKind, State, Structure};

/// The equilibrium problem of one structure: layout, KKT pattern with slot maps, factorization.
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
        // every non-affine term couples the unknowns of its DOFs
        for st in Family::ALL
            .iter()
            .filter(|f| !f.is_affine())
            .flat_map(|&f| layout.family(f).maps.iter().map(|m| &m.dofs[..]))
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
        let cons_dofs: Vec<Vec<usize>> = s.constraints.iter().map(constraint_dofs).collect();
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
        let rho = s.max_stiffness() / lmin.powi(3);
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
        EquilibriumProblem::kkt_values(self, ev, mult, sigma, self.rho)
    }

    /// Magnitude of each KKT unknown at `st` for the residual's round-off
    /// floor: |q| but at least L for a position and 1 for an angle, then |mu|.
    fn magnitudes_at(&self, st: &State) -> Vec<f64> {
        let d = &self.s.dofs;
        let l = self.s.reference_length;
        d.free
            .iter()
            .map(|&f| match d.kind(f) {
                DofKind::Position => st.q(self.s, f).abs().max(l),
                DofKind::Angle => st.q(self.s, f).abs().max(1.0),
            })
            .chain(st.multipliers.iter().map(|m| m.abs()))
            .collect()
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

    /// The symmetry cell's system and the cell, when there is one and `st` is symmetric.
    fn cell_at(&mut self, st: &State) -> Option<(&mut System<'a>, &'a SymmetryCell)> {
        let sc = self.s.symmetry.as_deref()?;
        let cell = self.cell.as_deref_mut()?;
        sc.symmetry.holds_at(self.s, st).then_some((cell, sc))
    }

    /// Newton's method from `st` (lambda and prescribed values already set):
    /// `solver::newton::solve` on this problem. Equilibrium iterations from a
    /// symmetric state run on the symmetry cell (the same iterates, restricted
    /// to the symmetric subspace, at a fraction of the cost); the report's
    /// evaluation is then the whole structure's, expanded from the cell's by
    /// symmetry (`evaluation::symmetric`).
    pub fn solve(
        &mut self,
        st: State,
        opts: &NewtonOptions,
        mode: Mode,
    ) -> (State, NewtonReport<Evaluation>) {
        newton::solve(self, st, opts, mode)
    }

    /// L-BFGS on the augmented Lagrangian from `st` (`solver::lbfgs`), on the whole structure.
    pub fn solve_lbfgs(
        &mut self,
        st: State,
        opts: &NewtonOptions,
    ) -> (State, NewtonReport<Evaluation>) {
        lbfgs::solve(self, st, opts)
    }

    /// The tangent predictor from `st` to `target` (`solver::tangent`); at a
    /// symmetric state the symmetry cell's (the path's tangent at a symmetric
    /// state is symmetric wherever the cell's is unique).
    /// With `phase` rows (the D-weighted zero modes at `st`) the tangent is
    /// the one D-orthogonal to them, on the whole structure.
    pub fn tangent_predictor(
        &mut self,
        st: &State,
        target: f64,
        phase: &[Vec<f64>],
    ) -> Option<State> {
        if let Some((cell, sc)) = self.cell_at(st).filter(|_| phase.is_empty()) {
            return tangent::tangent_predictor(cell, &sc.to_cell(st.clone()), target, &[])
                .map(|t| sc.from_cell(t));
        }
        tangent::tangent_predictor(self, st, target, phase)
    }

    /// The zero modes of the reduced Hessian at `ev` (`solver::inertia::zero_modes`).
    pub fn zero_modes(
        &mut self,
        ev: &Evaluation,
        mult: &[f64],
        band: f64,
        count: usize,
    ) -> Vec<Vec<f64>> {
        inertia::zero_modes(self, ev, mult, band, count)
    }

    /// The merit of Newton's equilibrium mode at a state: the 2-norm of the scaled residual.
    pub fn residual_norm(&self, st: &State) -> f64 {
        newton::residual_norm(self, st)
    }

    /// Round-off floor of the scaled residual at `st` (`solver::newton::residual_floor`).
    pub fn residual_floor(&mut self, st: &State, ev: &Evaluation) -> f64 {
        newton::residual_floor(self, st, ev)
    }

    /// Least-squares multipliers at an evaluation (`solver::lbfgs::multiplier_estimate`).
    pub fn multiplier_estimate(&mut self, ev: &Evaluation) -> Option<Vec<f64>> {
        lbfgs::multiplier_estimate(self, ev)
    }

    /// Number of reduced-Hessian eigenvalues below sigma (`solver::inertia::count_below`).
    pub fn count_below(&mut self, ev: &Evaluation, mult: &[f64], sigma: f64) -> Option<usize> {
        inertia::count_below(self, ev, mult, sigma)
    }

    /// (negative_eigenvalues, zero_eigenvalues) with the zero band
    /// `solver::inertia::ZERO_TOLERANCE`.
    pub fn inertia(&mut self, ev: &Evaluation, mult: &[f64]) -> (usize, usize) {
        inertia::inertia(self, ev, mult)
    }

    /// (negative_eigenvalues, zero_eigenvalues) with the zero band +-tau.
    pub fn inertia_within(&mut self, ev: &Evaluation, mult: &[f64], tau: f64) -> (usize, usize) {
        inertia::inertia_within(self, ev, mult, tau)
    }

    /// The zero band of a state with scaled residual r (`solver::inertia::zero_band`).
    pub fn zero_band(&self, residual: &[f64]) -> f64 {
        inertia::zero_band(residual)
    }

    /// The smallest eigenvalue of the reduced Hessian in the metric D (`solver::inertia`).
    pub fn min_eigenvalue(&mut self, ev: &Evaluation, mult: &[f64]) -> Option<f64> {
        inertia::min_eigenvalue(self, ev, mult)
    }

    /// The mode of the smallest eigenvalue, unknown-space, unit D-norm (`solver::inertia`).
    pub fn lowest_mode(&mut self, ev: &Evaluation, mult: &[f64], sigma: f64) -> Option<Vec<f64>> {
        inertia::lowest_mode(self, ev, mult, sigma)
    }

    /// The modes of the `count` smallest eigenvalues, D-orthonormal (`solver::inertia`).
    pub fn lowest_modes(
        &mut self,
        ev: &Evaluation,
        mult: &[f64],
        sigma: f64,
        count: usize,
    ) -> Vec<Vec<f64>> {
        inertia::lowest_modes(self, ev, mult, sigma, count)
    }
}

impl EquilibriumProblem for System<'_> {
    type State = State;
    type Evaluation = Evaluation;
    type Values = Buffer<f64>;

    fn n_unknowns(&self) -> usize {
        self.s.dofs.n_unknowns()
    }
    fn n_constraints(&self) -> usize {
        self.s.constraints.len()
    }
    fn factorization(&mut self) -> &mut Factorization {
        &mut self.fact
    }
    fn evaluate(&self, st: &State, order: Derivatives) -> Evaluation {
        System::evaluate(self, st, order)
    }
    fn multipliers<'s>(&self, st: &'s State) -> &'s [f64] {
        &st.multipliers
    }
    fn multipliers_mut<'s>(&self, st: &'s mut State) -> &'s mut [f64] {
        &mut st.multipliers
    }
    fn lambda(&self, st: &State) -> f64 {
        st.lambda
    }
    fn set_lambda(&self, st: &mut State, lambda: f64) {
        st.set_lambda(self.s, lambda);
    }
    fn apply(&self, st: &State, dy: &[f64]) -> State {
        st.apply(self.s, &self.to_full(dy))
    }
    fn apply_in_chart(&self, st: &State, dy: &[f64]) -> State {
        let mut t = st.apply(self.s, &self.to_full(dy));
        // frozen references: the stencils transport from the base tangents
        t.t_ref.clone_from(&st.t_ref);
        t.u_ref.clone_from(&st.u_ref);
        t
    }
    fn potential(&self, ev: &Evaluation) -> f64 {
        ev.energy + ev.load_potential
    }
    fn potential_magnitude(&self, ev: &Evaluation) -> f64 {
        ev.energy.abs() + ev.load_potential.abs()
    }
    fn potential_unit(&self) -> f64 {
        self.s.reference_stiffness / self.s.reference_length
    }
    fn constraint_values(&self, ev: &Evaluation) -> Vec<f64> {
        ev.constraints.iter().map(|c| c.value).collect()
    }
    fn lagrangian_gradient(&self, ev: &Evaluation, mult: &[f64]) -> Vec<f64> {
        self.s
            .dofs
            .gather(&System::lagrangian_gradient(self, ev, mult, 0.0))
    }
    fn residual(&self, ev: &Evaluation, mult: &[f64]) -> Vec<f64> {
        System::residual(self, ev, mult)
    }
    fn rhs(&self, ev: &Evaluation, mult: &[f64]) -> Vec<f64> {
        System::rhs(self, ev, mult)
    }
    fn kkt_values(&self, ev: &Evaluation, mult: &[f64], sigma: f64, rho: f64) -> Buffer<f64> {
        self.scatter
            .values(ev, mult, sigma, rho, &self.metric, &self.kkt_pool)
    }
    fn add_jacobian(&self, ev: &Evaluation, v: &mut [f64]) {
        self.scatter.add_jacobian(ev, v);
    }
    fn scale(&self) -> &[f64] {
        &self.scale
    }
    fn metric(&self) -> &[f64] {
        &self.metric
    }
    fn penalty(&self) -> f64 {
        self.rho
    }
    fn degenerate(&self) -> bool {
        self.s.is_degenerate()
    }
    fn magnitudes(&self, st: &State) -> Vec<f64> {
        self.magnitudes_at(st)
    }

    /// On the symmetry cell while `st` is symmetric, the evaluation expanded to
    /// the whole structure; otherwise Newton on the whole structure.
    fn equilibrium(
        &mut self,
        st: State,
        opts: &NewtonOptions,
    ) -> (State, NewtonReport<Evaluation>) {
        // phase conditions are rows on the whole structure's unknowns
        if let Some((cell, sc)) = self.cell_at(&st).filter(|_| opts.phase.is_empty()) {
            let (out, mut rep) = newton::iterate(cell, sc.to_cell(st), opts, Mode::Equilibrium);
            let out = sc.from_cell(out);
            rep.evaluation = rep.evaluation.take().map(|ev| {
                super::symmetric::expand(self.s, &self.layout, sc, &ev, &out, &self.pools)
            });
            return (out, rep);
        }
        newton::iterate(self, st, opts, Mode::Equilibrium)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::model::Material;
    use crate::geometry::curves::Curve;
    use crate::structure::build::{
        build, LoadSpec, Rest, RodPoint, RodSpec, RotationBc, SupportSpec,
    };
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
        let rods = vec![RodSpec::new(
            "A",
            Curve::Polyline {
                points: pts,
                d2: Some(d2),
            },
            6,
        )];
        let sup = vec![
            SupportSpec {
                rod: 0,
                at_end: false,
                s: None,
                fixed: [true; 3],
                rotation: RotationBc::Clamped,
                moves: Vector3::zeros(),
                rotate: Vector3::zeros(),
                stage: 0,
            },
            SupportSpec {
                rod: 0,
                at_end: true,
                s: None,
                fixed: [false, true, true],
                rotation: RotationBc::AboutD2,
                moves: Vector3::zeros(),
                rotate: Vector3::zeros(),
                stage: 0,
            },
        ];
        let loads = vec![LoadSpec {
            rod: 0,
            at: RodPoint::End,
            force: Vector3::new(0.3, -0.2, 0.5),
            moment: Vector3::zeros(),
            stage: 0,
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
            input: &crate::energy::term::TermInput,
            grad: Option<&mut [f64]>,
            hess: Option<&mut [f64]>,
        ) -> f64 {
            let q = input.q;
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
        let q = dofs.map(|f| st.q(&s, f));
        let input = crate::energy::term::TermInput {
            q: &q,
            frames: &[],
            memory: &[],
            lambda: 0.7,
        };
        let (eg, eh) = crate::energy::term::finite_difference_error(&term, &input, 1e-5);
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
        let vals = EquilibriumProblem::kkt_values(&sys, &ev, &mu, 0.0, 0.0);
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
                    crate::structure::constraints::evaluate(
                        &s.constraints[j],
                        |x| t.q(&s, x),
                        None,
                        None,
                    )
                    .value
                };
                let fd = derivative(|d| val(d, None), 1e-4);
                assert!((fd - c.grad[p]).abs() < 1e-8, "constraint {j} gradient {p}");
                let zero = vec![0.0; k * k];
                let h = ev.constraint_hessian(j).unwrap_or(&zero);
                let hmax = h.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for q in 0..k {
                    let fd = derivative(|e| derivative(|d| val(d, Some((q, e))), 1e-3), 1e-3);
                    assert!(
                        (fd - h[p * k + q]).abs() < 1e-6 * hmax,
                        "constraint {j} Hessian ({p},{q})"
                    );
                }
            }
        }
    }
}
