//! Energy terms as plug-ins: a term of the total potential Pi that depends on
//! a few full degrees of freedom of a structure and on the load factor lambda,
//! with its value, gradient and dense Hessian in those DOFs.
//!
//! The full DOFs (`structure::DofMap`) are the point coordinates x_p,k
//! (`dofs.pos(p, k)`), the edges' material angles theta_e (`dofs.theta(e)`)
//! and the bodies' rotation increments (`dofs.body(b, k)`, always evaluated at
//! 0: a term that depends on a body's rotation sees its increment). A term
//! receives the current values of its DOFs in the order of [`EnergyTerm::dofs`]
//! and returns E, dE/dq and d2E/dq2 there; the solvers scatter them through
//! the chain rule to the unknowns, so prescribed DOFs and the images of a
//! symmetry are handled for it.
//!
//! Terms are added to a built structure (`Structure::add_term`); a structure
//! with terms is always solved whole (no symmetry cell: a term's symmetry is
//! not known). The assembly treats a plug-in like the built-in bend-twist
//! stencils and point dead loads, through its chain-rule map and local
//! derivatives (`evaluation::layout`); the built-ins are evaluated in batches
//! (the stencils' closed-form jets), a plug-in term by term in the order they
//! were added, serially, so results do not depend on threads.

/// What a term is, for the records: elastic energy (part of `energy`) or the
/// potential of a load (part of `potential`, and not of the stored energy).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermKind {
    /// Stored elastic energy (a foundation, a spring, a barrier).
    Elastic,
    /// The potential of an external load, -work (a dead load: -lambda F.x).
    Load,
}

/// One term of the total potential (see the module doc).
pub trait EnergyTerm: Send + Sync + std::fmt::Debug {
    /// The full DOFs the term depends on, without repeats; its local variables
    /// are these, in this order.
    fn dofs(&self) -> &[usize];

    /// Elastic energy or the potential of a load.
    fn kind(&self) -> TermKind {
        TermKind::Elastic
    }

    /// The value at local values `q` (one per DOF of [`EnergyTerm::dofs`]) and
    /// load factor `lambda`; when given, the gradient (length n) and the Hessian
    /// (n x n, row-major, symmetric) are written into `grad` and `hess`, which
    /// arrive zeroed.
    fn evaluate(
        &self,
        q: &[f64],
        lambda: f64,
        grad: Option<&mut [f64]>,
        hess: Option<&mut [f64]>,
    ) -> f64;
}

/// Value, gradient and Hessian of a term at `q` (a convenience for tests and
/// for checking a term against finite differences).
pub fn evaluate_all(term: &dyn EnergyTerm, q: &[f64], lambda: f64) -> (f64, Vec<f64>, Vec<f64>) {
    let n = term.dofs().len();
    let mut g = vec![0.0; n];
    let mut h = vec![0.0; n * n];
    let v = term.evaluate(q, lambda, Some(&mut g), Some(&mut h));
    (v, g, h)
}

/// Largest deviation of a term's gradient and Hessian from central differences
/// of its value and gradient at `q` with step `d`, relative to the largest
/// entry (at least 1): (gradient error, Hessian error).
pub fn finite_difference_error(
    term: &dyn EnergyTerm,
    q: &[f64],
    lambda: f64,
    d: f64,
) -> (f64, f64) {
    let n = q.len();
    let (_, g, h) = evaluate_all(term, q, lambda);
    let at = |i: usize, t: f64| {
        let mut x = q.to_vec();
        x[i] += t;
        evaluate_all(term, &x, lambda)
    };
    let gs = g.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let hs = h.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let (mut eg, mut eh) = (0.0f64, 0.0f64);
    for i in 0..n {
        let (p, m) = (at(i, d), at(i, -d));
        eg = eg.max(((p.0 - m.0) / (2.0 * d) - g[i]).abs() / gs);
        for j in 0..n {
            eh = eh.max(((p.1[j] - m.1[j]) / (2.0 * d) - h[j * n + i]).abs() / hs);
        }
    }
    (eg, eh)
}
