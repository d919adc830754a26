//! Dense bordering of a problem's sparse KKT matrix J by k rows and columns:
//!
//! ```text
//!   [ J    B ] [x]   [f]
//!   [ R^T  C ] [y] = [g],     B, R: dim x k dense, C: k x k,
//! ```
//!
//! R = B and C symmetric for a symmetric border (phase conditions), R != B for
//! arc length (the column is the load rate, the row the tangent). Solved by
//! block elimination with J's factorization: X = J^-1 B (k solves),
//! w = J^-1 f, the Schur complement S = C - R^T X, y = S^-1 (g - R^T w),
//! x = w - X y. Near a fold J is nearly singular while the bordered matrix is
//! not: X and w are then large along J's null vector and the elimination
//! loses digits, which [`solve_refined`] recovers by iterative refinement on
//! the whole bordered residual (Govaerts' BEC+k, SIAM J. Matrix Anal. Appl.
//! 12, 1991). This is how arc-length continuation (lambda as an unknown,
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
    /// The rows R^T, each with one entry per column of J; None for R = B.
    pub rows: Option<Vec<Vec<f64>>>,
    /// C, row-major k x k (symmetric when `rows` is None).
    pub corner: Vec<f64>,
}

impl Border {
    /// The rows R^T of the border (B^T when it is symmetric).
    pub fn rows(&self) -> &[Vec<f64>] {
        self.rows.as_deref().unwrap_or(&self.columns)
    }
}

/// The solution of a bordered system and the inertia of its Schur complement.
#[derive(Clone, Debug)]
pub struct BorderedSolution {
    /// The J-block unknowns x.
    pub x: Vec<f64>,
    /// The border unknowns y (k values).
    pub y: Vec<f64>,
    /// Negative eigenvalues of the Schur complement S = C - B^T J^-1 B
    /// (of its symmetric part for an unsymmetric border).
    pub schur_negative: usize,
    /// The sign of det S (+1 or -1): sign det M = sign det J * sign det S.
    pub schur_determinant_sign: f64,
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
    let rows = border.rows();
    let s = DMatrix::from_fn(k, k, |i, j| match border.rows {
        None => {
            border.corner[i * k + j]
                - 0.5 * (dot(&border.columns[i], &xs[j]) + dot(&border.columns[j], &xs[i]))
        }
        Some(_) => border.corner[i * k + j] - dot(&rows[i], &xs[j]),
    });
    let rhs = DVector::from_fn(k, |i, _| g[i] - dot(&rows[i], &w));
    let lu = s.clone().lu();
    let schur_determinant_sign = lu.determinant().signum();
    let y = lu.solve(&rhs)?;
    let mut x = w;
    for (j, xj) in xs.iter().enumerate() {
        for (a, b) in x.iter_mut().zip(xj) {
            *a -= b * y[j];
        }
    }
    let schur_negative = (s.clone() + s.transpose())
        .symmetric_eigenvalues()
        .iter()
        .filter(|&&e| e < 0.0)
        .count();
    let y: Vec<f64> = y.iter().copied().collect();
    (x.iter().chain(&y).all(|v| v.is_finite())).then_some(BorderedSolution {
        x,
        y,
        schur_negative,
        schur_determinant_sign,
    })
}

/// [`solve`] followed by `rounds` steps of iterative refinement on the
/// residual of the whole bordered system (J x + B y - f, R^T x + C y - g,
/// with J's values `vals`), each one more block elimination with the same
/// factorization: stable where J is nearly singular and M is not.
pub fn solve_refined(
    fact: &mut Factorization,
    vals: &[f64],
    border: &Border,
    f: &[f64],
    g: &[f64],
    rounds: usize,
) -> Option<BorderedSolution> {
    let mut sol = solve(fact, vals, border, f, g)?;
    let k = border.columns.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    for _ in 0..rounds {
        let (jx, _) = fact.pattern.sym_matvec_with_abs(vals, &sol.x);
        let mut rf: Vec<f64> = f.iter().zip(&jx).map(|(a, b)| a - b).collect();
        for (col, yj) in border.columns.iter().zip(&sol.y) {
            for (r, c) in rf.iter_mut().zip(col) {
                *r -= c * yj;
            }
        }
        let rg: Vec<f64> = (0..k)
            .map(|i| {
                g[i] - dot(&border.rows()[i], &sol.x)
                    - (0..k)
                        .map(|j| border.corner[i * k + j] * sol.y[j])
                        .sum::<f64>()
            })
            .collect();
        let d = solve(fact, vals, border, &rf, &rg)?;
        for (a, b) in sol.x.iter_mut().zip(&d.x) {
            *a += b;
        }
        for (a, b) in sol.y.iter_mut().zip(&d.y) {
            *a += b;
        }
    }
    Some(sol)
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
            rows: None,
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

    /// An unsymmetric border (arc length's row differs from its column) on a
    /// J with an eigenvalue 1e-13 (a fold): plain block elimination loses
    /// digits, the refined solve matches the dense solution to 1e-12.
    #[test]
    fn refinement_recovers_the_unsymmetric_border_at_a_singular_j() {
        let n = 10;
        let entries = (0..n).flat_map(|i| [(i, i), (i, (i + 1).min(n - 1))]);
        let pattern = Pattern::new(n, n, entries);
        // J = Q diag Q^T is not tridiagonal; use a tridiagonal J shifted to a
        // near-singular one by its smallest eigenvalue
        let (d, o) = (2.0, -1.0);
        let dense_j = |shift: f64| {
            DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    d - shift
                } else if i.abs_diff(j) == 1 {
                    o
                } else {
                    0.0
                }
            })
        };
        let lowest = dense_j(0.0).symmetric_eigenvalues().min();
        let shift = lowest - 1e-13;
        let mut vals = vec![0.0; pattern.row_idx.len()];
        for i in 0..n {
            vals[pattern.slot(i, i)] = d - shift;
            if i + 1 < n {
                vals[pattern.slot(i, i + 1)] = o;
            }
        }
        let mut fact = Factorization::new(pattern);
        fact.factor(&vals).unwrap();
        let column: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).sin() + 0.5).collect();
        let row: Vec<f64> = (0..n).map(|i| (0.2 * i as f64).cos()).collect();
        let border = Border {
            columns: vec![column.clone()],
            rows: Some(vec![row.clone()]),
            corner: vec![0.25],
        };
        let f: Vec<f64> = (0..n).map(|i| 1.0 - 0.05 * i as f64).collect();
        let g = vec![0.7];
        let full = DMatrix::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
            (true, true) => dense_j(shift)[(i, j)],
            (true, false) => column[i],
            (false, true) => row[j],
            (false, false) => 0.25,
        });
        let rhs = DVector::from_iterator(n + 1, f.iter().chain(&g).copied());
        let exact = full.lu().solve(&rhs).unwrap();
        let error = |sol: &BorderedSolution| {
            sol.x
                .iter()
                .chain(&sol.y)
                .zip(exact.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / exact.amax()
        };
        let plain = solve(&mut fact, &vals, &border, &f, &g).unwrap();
        let refined = solve_refined(&mut fact, &vals, &border, &f, &g, 2).unwrap();
        assert!(error(&refined) <= 1e-12, "refined {:e}", error(&refined));
        assert!(
            error(&plain) > 10.0 * error(&refined),
            "plain {:e} refined {:e}",
            error(&plain),
            error(&refined)
        );
    }
}
