//! Stability of a converged state: the inertia of the reduced Hessian of the
//! Lagrangian Z^T (Hess Pi + sum mu_j Hess c_j) Z, measured in the metric D of
//! `DofMap::weight` (lengths per reference length, so a smooth mode's eigenvalue
//! does not depend on the mesh), in units of B/L.
//!
//! count_below(sigma) = (negative pivots of the KKT matrix with K - sigma D) - m
//! is the number of eigenvalues below sigma. With tau = [`ZERO_TOLERANCE`]:
//! negative_eigenvalues = count_below(-tau), zero_eigenvalues = count_below(tau) - count_below(-tau).
//! For a converged step tau is widened by the residual (see [`zero_band`]).
//! The smallest eigenvalue is found by bisection on count_below, and its mode by
//! inverse iteration from a fixed start vector (no random numbers).

use super::bordered::Border;
use super::newton::{newton_step, phase_border};
use super::problem::EquilibriumProblem;

/// Eigenvalues within +-tau (in units of B/L per (unit length/L)^2 in the D metric) count as zero.
pub const ZERO_TOLERANCE: f64 = 1e-6;

/// Number of reduced-Hessian eigenvalues below sigma, or None if the shifted matrix is singular.
pub fn count_below<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    sigma: f64,
) -> Option<usize> {
    let rho = p.penalty();
    let vals = p.kkt_values(ev, mult, sigma, rho);
    p.factorization().factor(&vals).ok()?;
    Some(
        p.factorization()
            .negative_pivots()
            .saturating_sub(p.n_constraints()),
    )
}

/// (negative_eigenvalues, zero_eigenvalues) with the zero band +-tau.
pub fn inertia<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
) -> (usize, usize) {
    inertia_within(p, ev, mult, ZERO_TOLERANCE)
}

/// The zero band of a state with scaled residual r: tau + |r|_1. At a state
/// that is not an exact equilibrium, the Hessian along an exact symmetry of
/// the energy (e.g. turning a buckled rod with B1 = B2 about its end-to-end
/// axis) is not zero but -g.y'' (from d^2/dt^2 E(R(t) y) = 0), of the order of
/// the residual summed over the degrees of freedom: such an eigenvalue cannot
/// be told from zero. For Newton's states (|r|_1 ~ 1e-9) this is tau.
pub fn zero_band(residual: &[f64]) -> f64 {
    ZERO_TOLERANCE + residual.iter().map(|v| v.abs()).sum::<f64>()
}

/// (negative_eigenvalues, zero_eigenvalues) with the zero band +-tau.
/// One factorization when no eigenvalue lies below +tau (the usual stable state), two otherwise.
pub fn inertia_within<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    tau: f64,
) -> (usize, usize) {
    let below = count_below(p, ev, mult, tau);
    if below == Some(0) {
        return (0, 0);
    }
    let neg = count_below(p, ev, mult, -tau);
    match (neg, below) {
        (Some(n), Some(b)) => (n, b.saturating_sub(n)),
        (Some(n), None) => (n, 1),
        (None, Some(b)) => (b.saturating_sub(1), 1),
        (None, None) => (0, 1),
    }
}

/// The smallest eigenvalue of the reduced Hessian (bisection to relative 1e-7).
pub fn min_eigenvalue<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
) -> Option<f64> {
    let count = |s: &mut P, x: f64| -> usize {
        count_below(s, ev, mult, x)
            .or_else(|| count_below(s, ev, mult, x * (1.0 + 1e-9) + 1e-14))
            .unwrap_or(0)
    };
    let (mut lo, mut hi);
    if count(p, 0.0) > 0 {
        hi = 0.0;
        lo = -1.0;
        while count(p, lo) > 0 {
            lo *= 4.0;
            if lo < -1e30 {
                return None;
            }
        }
    } else {
        lo = 0.0;
        hi = 1.0;
        while count(p, hi) == 0 {
            lo = hi;
            hi *= 4.0;
            if hi > 1e30 {
                return None;
            }
        }
        // refine the lower end below zero: the minimum may be slightly negative at round-off
        lo = lo.min(-ZERO_TOLERANCE);
    }
    for _ in 0..200 {
        if hi - lo <= 1e-7 * hi.abs().max(lo.abs()).max(ZERO_TOLERANCE) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if count(p, mid) > 0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The mode of the smallest eigenvalue (unknown-space vector, unit D-norm) by
/// inverse iteration with the shift sigma below it.
pub fn lowest_mode<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    sigma: f64,
) -> Option<Vec<f64>> {
    lowest_modes(p, ev, mult, sigma, 1).into_iter().next()
}

/// The modes of the `count` smallest eigenvalues (unknown-space, unit D-norm,
/// mutually D-orthogonal) by inverse iteration with the shift sigma below
/// them, each kept D-orthogonal to the ones before (fixed start vectors);
/// fewer if the shifted matrix cannot be factored or an iterate vanishes.
pub fn lowest_modes<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    sigma: f64,
    count: usize,
) -> Vec<Vec<f64>> {
    inverse_iteration(p, ev, mult, sigma, count, 0.0, None)
        .into_iter()
        .map(|(v, _)| v)
        .collect()
}

/// The zero modes of the reduced Hessian: the eigenvectors (unknown-space,
/// D-orthonormal) of the at most `count` eigenvalues within +-`band` of zero,
/// by inverse iteration with the shift -band (the eigenvalues nearest zero
/// converge first, at the rate band/|next eigenvalue|), stopped when a mode
/// changes by less than 1e-12; a converged mode whose eigenvalue estimate
/// sigma + 1/(v . D (K - sigma D)^-1 D v) lies outside the band ends the list.
pub fn zero_modes<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    band: f64,
    count: usize,
) -> Vec<Vec<f64>> {
    inverse_iteration(p, ev, mult, -band, count, 1e-12, None)
        .into_iter()
        .take_while(|(_, lambda)| lambda.abs() <= band)
        .map(|(v, _)| v)
        .collect()
}

/// Inverse iteration on K - sigma D (reduced by the constraints through the
/// KKT matrix, and by the rows of `border` when given: `newton::newton_step`)
/// for `count` modes in turn, each deflated against the ones before; each
/// mode iterates 30 times, or until it changes (up to sign) by less than
/// `tol` in the D-norm when `tol` > 0. Returns the modes with their
/// eigenvalue estimates sigma + 1/(v . D z), z = (K - sigma D)^-1 D v.
fn inverse_iteration<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    sigma: f64,
    count: usize,
    tol: f64,
    border: Option<&Border>,
) -> Vec<(Vec<f64>, f64)> {
    let n = p.n_unknowns();
    let m = p.n_constraints();
    let rho = p.penalty();
    let vals = p.kkt_values(ev, mult, sigma, rho);
    if p.factorization().factor(&vals).is_err() {
        return Vec::new();
    }
    let metric = p.metric().to_vec();
    let dot = |a: &[f64], b: &[f64]| super::buckling::dot_in(&metric, a, b);
    let mut modes: Vec<(Vec<f64>, f64)> = Vec::new();
    for j in 0..count {
        // fixed, non-symmetric start vector
        let mut v: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * (0.7 * i as f64 + 0.3 + 1.3 * j as f64).sin())
            .collect();
        let mut ok = true;
        let mut estimate = f64::NAN;
        for _ in 0..30 {
            let mut rhs: Vec<f64> = v.iter().zip(&metric).map(|(a, d)| a * d).collect();
            rhs.extend(std::iter::repeat_n(0.0, m));
            let mut z = newton_step(p, &vals, &rhs, border);
            z.truncate(n);
            for (u, _) in &modes {
                let c = dot(u, &z);
                for (x, y) in z.iter_mut().zip(u) {
                    *x -= c * y;
                }
            }
            let nz = dot(&z, &z).sqrt();
            if !(nz.is_finite() && nz > 0.0) {
                ok = false;
                break;
            }
            estimate = sigma + 1.0 / dot(&v, &z);
            let next: Vec<f64> = z.iter().map(|a| a / nz).collect();
            let change = if tol > 0.0 {
                let d: Vec<f64> = next.iter().zip(&v).map(|(a, b)| a - b).collect();
                let s: Vec<f64> = next.iter().zip(&v).map(|(a, b)| a + b).collect();
                dot(&d, &d).min(dot(&s, &s)).sqrt()
            } else {
                f64::INFINITY
            };
            v = next;
            if change < tol {
                break;
            }
        }
        if !ok {
            break;
        }
        modes.push((v, estimate));
    }
    modes
}

/// The eigenvalue of the reduced Hessian nearest zero and its mode
/// (unknown-space, unit D-norm), by inverse iteration without shift (or
/// +-1e-12 where the matrix cannot be factored at zero) on the KKT matrix
/// bordered by the phase rows `phase` (`newton::phase_border`): the
/// directions those rows measure (persistent zero modes) are excluded, so
/// their zero eigenvalues neither attract the iteration nor spoil it. It
/// stops when the mode changes by less than 1e-10. Near a critical point the
/// crossing eigenvalue is far nearer zero than the next, so two or three
/// solves suffice. None if the matrix cannot be factored.
pub fn nearest_eigenpair<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    phase: &[Vec<f64>],
) -> Option<(f64, Vec<f64>)> {
    let border = phase_border(p, phase);
    [0.0, -1e-12, 1e-12].into_iter().find_map(|sigma| {
        let (v, estimate) = inverse_iteration(p, ev, mult, sigma, 1, 1e-10, border.as_ref())
            .into_iter()
            .next()?;
        (estimate.is_finite() && v.len() == p.n_unknowns()).then_some((estimate, v))
    })
}
