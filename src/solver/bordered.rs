//! Dense bordering of a problem's sparse KKT matrix J by k rows and columns:
//!
//! ```text
//!   [ J    B ] [x]   [f]
//!   [ B^T  C ] [y] = [g],     B: dim x k dense, C: k x k symmetric,
//! ```
//!
//! solved by block elimination with J's factorization: X = J^-1 B (k solves),
//! w = J^-1 f, the Schur complement S = C - B^T X, y = S^-1 (g - B^T w),
//! x = w - X y. This is how arc-length continuation (lambda as an unknown,
//! k = 1) or an extended system for critical points (a null vector, k = 1 or
//! 2) uses a problem without changing its pattern. By Haynsworth's inertia
//! additivity, the negative eigenvalues of the bordered matrix are J's
//! negative pivots plus S's negative eigenvalues.

use super::kkt::Factorization;
use nalgebra::{DMatrix, DVector};

/// The k dense bordering columns B (each of the KKT dimension) and the k x k corner C.
#[derive(Clone, Debug)]
pub struct Border {
    /// The columns of B, each with one entry per row of J.
    pub columns: Vec<Vec<f64>>,
    /// C, row-major k x k (symmetric).
    pub corner: Vec<f64>,
}

/// The solution of a bordered system and the inertia of its Schur complement.
#[derive(Clone, Debug)]
pub struct BorderedSolution {
    /// The J-block unknowns x.
    pub x: Vec<f64>,
    /// The border unknowns y (k values).
    pub y: Vec<f64>,
    /// Negative eigenvalues of the Schur complement S = C - B^T J^-1 B.
    pub schur_negative: usize,
}

/// Solve the bordered system with `fact` already factored at `vals` (J's
/// values); None if the Schur complement is singular or a value is not finite.
pub fn solve(
    fact: &mut Factorization,
    vals: &[f64],
    border: &Border,
    f: &[f64],
    g: &[f64],
) -> Option<BorderedSolution> {
    let k = border.columns.len();
    assert_eq!(border.corner.len(), k * k, "corner is k x k");
    assert_eq!(g.len(), k, "one right-hand side per border column");
    let xs: Vec<Vec<f64>> = border.columns.iter().map(|b| fact.solve(vals, b)).collect();
    let w = fact.solve(vals, f);
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let s = DMatrix::from_fn(k, k, |i, j| {
        border.corner[i * k + j]
            - 0.5 * (dot(&border.columns[i], &xs[j]) + dot(&border.columns[j], &xs[i]))
    });
    let rhs = DVector::from_fn(k, |i, _| g[i] - dot(&border.columns[i], &w));
    let y = s.clone().lu().solve(&rhs)?;
    let mut x = w;
    for (j, xj) in xs.iter().enumerate() {
        for (a, b) in x.iter_mut().zip(xj) {
            *a -= b * y[j];
        }
    }
    let schur_negative = s
        .symmetric_eigenvalues()
        .iter()
        .filter(|&&e| e < 0.0)
        .count();
    let y: Vec<f64> = y.iter().copied().collect();
    (x.iter().chain(&y).all(|v| v.is_finite())).then_some(BorderedSolution {
        x,
        y,
        schur_negative,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::kkt::Pattern;

    /// A bordered tridiagonal system (indefinite J, two dense border columns)
    /// against the dense solution and the dense inertia of the whole matrix.
    #[test]
    fn block_elimination_matches_the_dense_solve_and_inertia() {
        let n = 12;
        let diag = |i: usize| {
            if i % 4 == 1 {
                -1.5
            } else {
                3.0 + 0.1 * i as f64
            }
        };
        let entries = (0..n).flat_map(|i| [(i, i), (i, (i + 1).min(n - 1))]);
        let pattern = Pattern::new(n, n, entries);
        let mut vals = vec![0.0; pattern.row_idx.len()];
        for i in 0..n {
            vals[pattern.slot(i, i)] = diag(i);
            if i + 1 < n {
                vals[pattern.slot(i, i + 1)] = 0.7;
            }
        }
        let mut fact = Factorization::new(pattern);
        fact.factor(&vals).unwrap();
        let columns: Vec<Vec<f64>> = (0..2)
            .map(|c| {
                (0..n)
                    .map(|i| ((i * (c + 2)) as f64 * 0.37).sin())
                    .collect()
            })
            .collect();
        let border = Border {
            columns: columns.clone(),
            corner: vec![0.5, 0.2, 0.2, -0.8],
        };
        let f: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let g = vec![0.3, -0.4];
        let sol = solve(&mut fact, &vals, &border, &f, &g).unwrap();
        // the dense (n + 2) x (n + 2) matrix
        let full = DMatrix::from_fn(n + 2, n + 2, |i, j| match (i < n, j < n) {
            (true, true) if i == j => diag(i),
            (true, true) if i.abs_diff(j) == 1 => 0.7,
            (true, true) => 0.0,
            (true, false) => columns[j - n][i],
            (false, true) => columns[i - n][j],
            (false, false) => border.corner[(i - n) * 2 + (j - n)],
        });
        let rhs = DVector::from_iterator(n + 2, f.iter().chain(&g).copied());
        let exact = full.clone().lu().solve(&rhs).unwrap();
        let got: Vec<f64> = sol.x.iter().chain(&sol.y).copied().collect();
        for (a, b) in got.iter().zip(exact.iter()) {
            assert!((a - b).abs() <= 1e-12 * exact.amax(), "{a} vs {b}");
        }
        let dense_negative = full
            .symmetric_eigenvalues()
            .iter()
            .filter(|&&e| e < 0.0)
            .count();
        assert_eq!(fact.negative_pivots() + sol.schur_negative, dense_negative);
        assert!(
            sol.schur_negative > 0,
            "the test exercises the Schur inertia"
        );
    }
}
