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
//! A term may also depend on material or body frames ([`EnergyTerm::frames`]):
//! each adds the four local variables of a stencil side, with the frame's data
//! (reference frame, body frame) passed in [`TermInput::frames`], so that the
//! term builds the frame as a function of them (`FrameData::frame`) and the
//! chain rule through e = x_head - x_tail is the stencils'. A term may keep a
//! memory along the path (the branch of a rotation vector), stored in the
//! state and updated after every change of it ([`EnergyTerm::advance`]).
//!
//! Terms are added to a built structure (`Structure::add_term`); a structure
//! with terms is always solved whole (no symmetry cell: a term's symmetry is
//! not known). The assembly treats a plug-in like the built-in bend-twist
//! stencils and point dead loads, through its chain-rule map and local
//! derivatives (`evaluation::layout`); the built-ins are evaluated in batches
//! (the stencils' closed-form jets), a plug-in term by term in the order they
//! were added, serially, so results do not depend on threads.

use crate::energy::stencil::{FrameData, FrameSource};

/// What a term is, for the records: elastic energy (part of `energy`) or the
/// potential of a load (part of `potential`, and not of the stored energy).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermKind {
    /// Stored elastic energy (a foundation, a spring, a barrier).
    Elastic,
    /// The potential of an external load, -work (a dead load: -lambda F.(x - x0), zero at the initial positions).
    Load,
}

/// What a term is evaluated at: the values of its local variables, the data
/// of the frames it depends on, its memory and the load factor.
#[derive(Clone, Copy, Debug)]
pub struct TermInput<'a> {
    /// Its local variables: the values of its DOFs ([`EnergyTerm::dofs`], in
    /// order), then four per frame ([`EnergyTerm::frames`]): an edge's (e,
    /// theta), e = x_head - x_tail, or a body's increments (w, beta), at 0.
    pub q: &'a [f64],
    /// The data of each frame (reference frame, body frame), so that the frame
    /// at the local variables is `frames[i].frame(&q[n + 4 i..n + 4 i + 4])`.
    pub frames: &'a [FrameData],
    /// The term's memory, carried along the path ([`EnergyTerm::advance`]);
    /// empty for a term without one, or before the first update.
    pub memory: &'a [f64],
    /// The load factor: the ramp of the term's stage (lambda itself with one stage).
    pub lambda: f64,
}

/// One term of the total potential (see the module doc).
pub trait EnergyTerm: Send + Sync + std::fmt::Debug {
    /// The full DOFs the term depends on, without repeats; its first local
    /// variables are these, in this order.
    fn dofs(&self) -> &[usize];

    /// The material or body frames the term depends on, each adding four local
    /// variables after the DOFs, mapped like a stencil side (an edge's (e,
    /// theta), e = x_head - x_tail; a body's (w1, w2, w3, beta)).
    fn frames(&self) -> &[FrameSource] {
        &[]
    }

    /// Elastic energy or the potential of a load.
    fn kind(&self) -> TermKind {
        TermKind::Elastic
    }

    /// The load stage that ramps the term: its `TermInput::lambda` is that stage's ramp
    /// (`structure::Structure::ramp`: lambda itself with one stage).
    fn stage(&self) -> usize {
        0
    }

    /// Whether the term keeps a memory along the path ([`EnergyTerm::advance`]).
    fn remembers(&self) -> bool {
        false
    }

    /// Update the memory after the state has changed (every update of the
    /// state, `structure::State::apply`): e.g. the branch of a rotation vector,
    /// continued from its last value. Called only if [`EnergyTerm::remembers`].
    fn advance(&self, _input: &TermInput, _memory: &mut Vec<f64>) {}

    /// The value at `input`; when given, the gradient (length n, the number of
    /// local variables) and the Hessian (n x n, row-major, symmetric) in the
    /// local variables are written into `grad` and `hess`, which arrive zeroed.
    fn evaluate(
        &self,
        input: &TermInput,
        grad: Option<&mut [f64]>,
        hess: Option<&mut [f64]>,
    ) -> f64;
}

/// Value, gradient and Hessian of a term at `q` (a convenience for tests and
/// for checking a term against finite differences).
pub fn evaluate_all(term: &dyn EnergyTerm, input: &TermInput) -> (f64, Vec<f64>, Vec<f64>) {
    let n = input.q.len();
    let mut g = vec![0.0; n];
    let mut h = vec![0.0; n * n];
    let v = term.evaluate(input, Some(&mut g), Some(&mut h));
    (v, g, h)
}

/// Largest deviation of a term's gradient and Hessian from central differences
/// of its value and gradient at `input` (its local variables moved, its frames'
/// data and memory kept) with step `d`, relative to the largest entry (at
/// least 1): (gradient error, Hessian error).
pub fn finite_difference_error(term: &dyn EnergyTerm, input: &TermInput, d: f64) -> (f64, f64) {
    let n = input.q.len();
    let (_, g, h) = evaluate_all(term, input);
    let at = |i: usize, t: f64| {
        let mut x = input.q.to_vec();
        x[i] += t;
        evaluate_all(term, &TermInput { q: &x, ..*input })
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
