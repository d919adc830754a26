//! The interface between the solvers and a model: what Newton, the inertia
//! count, the tangent predictor and L-BFGS see of a problem.
//!
//! A problem is the constrained stationarity system of a potential Pi(y; lambda)
//! on n unknowns y with m equality constraints c(y) = 0 and multipliers mu:
//!
//!   grad_y Pi + A^T mu = 0,   c(y) = 0,   A = dc/dy,
//!
//! linearized into the KKT matrix [[K, A^T], [A, 0]] of `kkt`, with
//! K = Hess Pi + sum_j mu_j Hess c_j + rho A^T A - sigma D. The problem owns
//! the sparsity pattern of that matrix (fixed per problem, analysed once) and
//! writes the values into its slots; the solvers factor, solve and count
//! pivots. States live where the problem says: a step on the unknowns is
//! *applied* by the problem (a rod's frames are rotated, not added to), and
//! only the problem knows how to evaluate there.
//!
//! Scaling: the residual the solvers test is the problem's scaled residual
//! (dimensionless), and the metric D (a positive diagonal on the unknowns) is
//! the one in which shifts sigma D are applied and the reduced Hessian's
//! eigenvalues are measured.
//!
//! Dense bordering rows and columns (lambda as an unknown in arc-length
//! continuation, a null vector in an extended system for critical points)
//! enter without changing this interface: the bordered matrix
//! [[J, B], [B^T, C]] with the problem's sparse KKT matrix J and k dense
//! columns B is solved by block elimination with J's factorization
//! (`bordered::solve`: k + 1 sparse solves and a k x k dense system), so the
//! pattern stays the problem's and the inertia of the bordered matrix is
//! J's plus that of the k x k Schur complement C - B^T J^-1 B (Haynsworth).

use super::failure::SolverFailure;
use super::kkt::Factorization;

/// What an evaluation computes; each level includes the ones before it, and the
/// constraints are always evaluated with their gradients.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivatives {
    /// The potential only.
    Energy,
    /// Also the gradient.
    Gradient,
    /// Also the Hessian (what the KKT values are assembled from).
    Hessian,
}

/// A constrained equilibrium problem as the solvers see it.
///
/// Vectors on the unknowns have `n_unknowns()` entries; KKT vectors have the
/// unknowns first, then one entry per constraint (its multiplier), in the
/// order of the pattern of `factorization()`.
pub trait EquilibriumProblem {
    /// A point of the problem: the unknowns (on whatever manifold), the
    /// multipliers and the load parameter lambda.
    type State: Clone;
    /// What is known at a state after an evaluation (potential, gradient,
    /// constraint values and Jacobian, and with `Derivatives::Hessian` what the
    /// KKT values are made of).
    type Evaluation;
    /// KKT values, one per slot of the pattern (upper triangle).
    type Values: std::ops::Deref<Target = [f64]>;

    /// Number of unknowns n.
    fn n_unknowns(&self) -> usize;
    /// Number of equality constraints m (= multipliers).
    fn n_constraints(&self) -> usize;
    /// The LDL^T of the KKT matrix on the problem's fixed pattern (unknowns,
    /// then multipliers), analysed once.
    fn factorization(&mut self) -> &mut Factorization;

    /// Evaluate at `st` to the order asked.
    fn evaluate(&self, st: &Self::State, order: Derivatives) -> Self::Evaluation;
    /// The multipliers of a state (m values).
    fn multipliers<'s>(&self, st: &'s Self::State) -> &'s [f64];
    /// The multipliers of a state, to update.
    fn multipliers_mut<'s>(&self, st: &'s mut Self::State) -> &'s mut [f64];
    /// The load parameter of a state.
    fn lambda(&self, st: &Self::State) -> f64;
    /// Set the load parameter of a state (and whatever is prescribed by it).
    fn set_lambda(&self, st: &mut Self::State, lambda: f64);
    /// The state reached from `st` by the step `dy` on the unknowns (the
    /// multipliers unchanged).
    fn apply(&self, st: &Self::State, dy: &[f64]) -> Self::State;
    /// The same step in the chart of `st`: a problem on a manifold keeps the
    /// local parametrization of `st` (e.g. a rod's reference frames), so that
    /// the potential is a smooth function of `dy` for a quasi-Newton method.
    fn apply_in_chart(&self, st: &Self::State, dy: &[f64]) -> Self::State;

    /// The potential Pi at an evaluation.
    fn potential(&self, ev: &Self::Evaluation) -> f64;
    /// A magnitude of the potential's parts (the sum of their absolute values):
    /// the size of its round-off.
    fn potential_magnitude(&self, ev: &Self::Evaluation) -> f64;
    /// The unit of the potential (a floor for `potential_magnitude`).
    fn potential_unit(&self) -> f64;
    /// The constraint values c (m values).
    fn constraint_values(&self, ev: &Self::Evaluation) -> Vec<f64>;
    /// grad_y Pi + A^T mult on the unknowns (the Lagrangian's gradient).
    fn lagrangian_gradient(&self, ev: &Self::Evaluation, mult: &[f64]) -> Vec<f64>;
    /// The scaled residual [grad_y L * scale; c * constraint scale]
    /// (dimensionless): n + m values.
    fn residual(&self, ev: &Self::Evaluation, mult: &[f64]) -> Vec<f64>;
    /// The Newton right-hand side -(grad_y L + rho A^T c; c) with rho =
    /// `penalty()`: n + m values, unscaled.
    fn rhs(&self, ev: &Self::Evaluation, mult: &[f64]) -> Vec<f64>;
    /// The KKT values at an evaluation with Hessians: K with multipliers
    /// `mult`, penalty `rho` and shift -sigma D, and A.
    fn kkt_values(&self, ev: &Self::Evaluation, mult: &[f64], sigma: f64, rho: f64)
        -> Self::Values;
    /// Add the constraint Jacobian A (the (unknown, multiplier) entries) to KKT values `v`.
    fn add_jacobian(&self, ev: &Self::Evaluation, v: &mut [f64]);

    /// Residual scale of each unknown (the factor from its equation to the scaled residual).
    fn scale(&self) -> &[f64];
    /// The metric D on the unknowns (positive).
    fn metric(&self) -> &[f64];
    /// The penalty rho of the rho A^T A term of K (K positive definite where
    /// the reduced Hessian is, the step unchanged).
    fn penalty(&self) -> f64;
    /// Whether the potential has flat directions that need a proximal
    /// (Levenberg-Marquardt) shift proportional to the residual.
    fn degenerate(&self) -> bool;
    /// Per KKT unknown, the magnitude of its value at `st` for the round-off
    /// floor of the residual (n + m values: unknowns, at least their unit, then
    /// the multipliers' absolute values).
    fn magnitudes(&self, st: &Self::State) -> Vec<f64>;

    /// Newton's equilibrium iterations from `st`: for most problems
    /// `solver::newton::iterate(self, st, opts, Mode::Equilibrium)`; a problem
    /// with a reduced form (e.g. a symmetry cell, valid while the state is
    /// symmetric) may iterate there instead and expand the result.
    fn equilibrium(
        &mut self,
        st: Self::State,
        opts: &NewtonOptions,
    ) -> (Self::State, NewtonReport<Self::Evaluation>);
}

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
    /// Converged when the max norm of the scaled residual (for rods: forces times L^2/B, moments
    /// times L/B, constraint values over L: dimensionless) is at most this.
    pub tolerance: f64,
    /// The most iterations (ten times as many in descent mode) before failing with
    /// `SolverFailure::IterationLimit`.
    pub max_iterations: usize,
    /// Chord steps: while Newton contracts the residual fast (by
    /// [`CHORD_CONTRACTION`] or more in the last iteration), the next step reuses the
    /// last factorization instead of factoring the Hessian at the new iterate.
    pub reuse_factorization: bool,
    /// Phase conditions: rows b_i on the unknowns (empty for none). Every Newton
    /// step dy then satisfies b_i . dy = 0 (the KKT matrix bordered by
    /// [b_i; 0], `bordered::solve`), so the iterates cannot move along the
    /// directions the rows measure: with b_i = D t_i, t_i the zero modes of the
    /// reduced Hessian at the last converged state, the correction is
    /// D-orthogonal to them (continuation does not drift along a symmetry).
    pub phase: Vec<Vec<f64>>,
}

/// The contraction of the last iteration, r_k <= CHORD_CONTRACTION r_(k-1), below
/// which a chord step is tried. A chord step with the Jacobian K(y_j) of an earlier
/// iterate contracts by about |K(y_k) - K(y_j)| |K^-1| = O(|y_k - y_j|), the same
/// order as Newton's last contraction r_k / r_(k-1) = O(|y_k - y_(k-1)|): fast
/// contraction predicts a good chord step (Shamanskii's modified Newton).
pub const CHORD_CONTRACTION: f64 = 1e-2;

/// What one Newton solve did: iterations, residual history, floor, outcome;
/// `E` is the problem's evaluation.
#[derive(Clone, Debug)]
pub struct NewtonReport<E> {
    /// Iterations taken (chord steps included; the residual history has one more entry, the start).
    pub iterations: usize,
    /// Scaled residual (max norm) of every iterate, the last one converged.
    pub residuals: Vec<f64>,
    /// Estimated round-off floor of the scaled residual at the last iterate (see [`super::newton::residual_floor`]).
    pub floor: f64,
    /// Whether the last iterate met the tolerance, or stagnated below the round-off floor `floor`.
    pub converged: bool,
    /// Why the solver stopped, when it did not converge.
    pub failure: Option<SolverFailure>,
    /// The evaluation (with Hessians) at the returned state, when Newton converged
    /// there: post-processing reuses it instead of evaluating again.
    pub evaluation: Option<E>,
}

impl<E> Default for NewtonReport<E> {
    fn default() -> Self {
        NewtonReport {
            iterations: 0,
            residuals: Vec::new(),
            floor: 0.0,
            converged: false,
            failure: None,
            evaluation: None,
        }
    }
}
