//! The sparse Newton-KKT system and its factorization.
//!
//!   [ K   A^T ] [dy]     [ -(g + rho A^T c) ]
//!   [ A   0   ] [dmu]  = [ -c               ],   K = H + sum_j mu_j Hess c_j + rho A^T A - sigma D
//!
//! (H: Hessian of the potential on the unknowns, A: constraint Jacobian.) The rho
//! terms do not change the solution (A dy = -c makes rho A^T A dy = -rho A^T c)
//! but make K positive definite whenever the reduced Hessian is (Debreu), so the
//! LDL^T without pivoting is stable. The elimination order is an AMD ordering of
//! the unknowns with each multiplier placed right after the last unknown it
//! touches, so every multiplier pivot is a negative Schur complement.
//! sigma D (D the metric of `DofMap::weight`) shifts the reduced Hessian: by
//! Sylvester's law and the KKT inertia theorem, the number of negative pivots
//! minus the number of constraints is the number of eigenvalues of the reduced
//! Hessian Z^T H Z below sigma (generalized eigenproblem with Z^T D Z).
//!
//! The symbolic analysis is done once per pattern (`symbolic_count` counts it);
//! each Newton iteration refactors numerically into preallocated storage.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal::SupernodalLdltRef, CholeskySymbolicParams,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Upper-triangular CSC pattern of the KKT matrix, with slot lookup.
pub struct Pattern {
    /// Order of the KKT matrix: `n_primal` unknowns, then one row per constraint (its multiplier).
    pub dim: usize,
    /// Number of unknowns: rows 0..n_primal are the K block, the rest the multipliers.
    pub n_primal: usize,
    /// Start of each column's entries in `row_idx` (dim + 1 values, CSC).
    pub col_ptr: Vec<usize>,
    /// Row of each stored entry, increasing within a column, row <= column (upper triangle, every
    /// diagonal entry present); a slot is an index into it.
    pub row_idx: Vec<usize>,
}

impl Pattern {
    /// From a list of (row, col) entries (any triangle; stored upper).
    pub fn new(dim: usize, n_primal: usize, entries: impl Iterator<Item = (usize, usize)>) -> Self {
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); dim];
        for (i, j) in entries {
            let (r, c) = if i <= j { (i, j) } else { (j, i) };
            cols[c].push(r);
        }
        for (j, c) in cols.iter_mut().enumerate() {
            c.push(j);
            c.sort_unstable();
            c.dedup();
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for c in &cols {
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        Pattern {
            dim,
            n_primal,
            col_ptr,
            row_idx,
        }
    }

    /// Storage slot of entry (i, j) (either triangle).
    #[inline]
    pub fn slot(&self, i: usize, j: usize) -> usize {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        let rows = &self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]];
        self.col_ptr[c] + rows.binary_search(&r).expect("entry not in pattern")
    }

    /// (M v, |M| |v|) for the symmetric matrix whose upper triangle is `vals`.
    pub fn sym_matvec_with_abs(&self, vals: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut y = vec![0.0; self.dim];
        let mut a = vec![0.0; self.dim];
        for j in 0..self.dim {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                y[i] += vals[p] * v[j];
                a[i] += (vals[p] * v[j]).abs();
                if i != j {
                    y[j] += vals[p] * v[i];
                    a[j] += (vals[p] * v[i]).abs();
                }
            }
        }
        (y, a)
    }
}

/// Supernodal (dense-block) LDL^T when the factorization does more than 10 flops
/// per factor nonzero (faer's default switches at 40): measured faster for the
/// assemblies' KKT systems (13 to 24 flops per nonzero at m = 4 to 16; at m = 8,
/// 0.51 ms against 0.68 ms), while a single rod (banded, 7) stays simplicial.
const SUPERNODAL_THRESHOLD: SupernodalThreshold = SupernodalThreshold(10.0 / 40.0);

/// Why a factorization failed.
#[derive(Debug)]
pub struct Singular;

/// The sparse LDL^T of KKT matrices of one pattern: the ordering and symbolic analysis once
/// (`new`), a numeric factorization into preallocated storage per `factor`, solves with iterative
/// refinement, and the inertia through `negative_pivots`.
pub struct Factorization {
    /// The pattern whose slots the values given to `factor` and `solve` follow.
    pub pattern: Pattern,
    symbolic: SymbolicCholesky<usize>,
    /// The matrix as the factorization reads it: rows and columns already in the
    /// elimination order, in the triangle the factorization works on (upper for
    /// simplicial, lower for supernodal), so no permutation is formed per
    /// factorization; `stored_slot[k]` is where slot k of `pattern` goes.
    stored_matrix: SymbolicSparseColMat<usize>,
    stored_side: Side,
    stored_slot: Vec<usize>,
    stored_values: Vec<f64>,
    /// Elimination order: position -> index of `pattern`.
    perm: Vec<usize>,
    l_values: Vec<f64>,
    fmem: MemBuffer,
    smem: MemBuffer,
    factored: bool,
    /// Number of symbolic analyses done (one per pattern).
    pub symbolic_count: usize,
    /// Number of numeric factorizations done.
    pub numeric_count: usize,
}

/// The pattern with rows and columns renumbered by `inv` (old -> new), stored in
/// the triangle `side`; with, for each slot of `p`, its position there.
fn permuted(p: &Pattern, inv: &[usize], side: Side) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
    let mut cols: Vec<Vec<(usize, usize)>> = vec![Vec::new(); p.dim];
    for j in 0..p.dim {
        for k in p.col_ptr[j]..p.col_ptr[j + 1] {
            let (a, b) = (inv[p.row_idx[k]], inv[j]);
            let (r, c) = match side {
                Side::Upper => (a.min(b), a.max(b)),
                Side::Lower => (a.max(b), a.min(b)),
            };
            cols[c].push((r, k));
        }
    }
    let mut col_ptr = vec![0];
    let mut row_idx = Vec::with_capacity(p.row_idx.len());
    let mut slot = vec![0; p.row_idx.len()];
    for c in cols.iter_mut() {
        c.sort_unstable();
        for &(r, k) in c.iter() {
            slot[k] = row_idx.len();
            row_idx.push(r);
        }
        col_ptr.push(row_idx.len());
    }
    (
        SymbolicSparseColMat::new_checked(p.dim, p.dim, col_ptr, None, row_idx),
        slot,
    )
}

impl Factorization {
    /// Analyse `pattern` once: the elimination order (AMD on the unknowns, each multiplier right
    /// after the last unknown it touches), the symbolic factorization (supernodal above 10 flops
    /// per factor nonzero), and the numeric storage.
    pub fn new(pattern: Pattern) -> Self {
        let perm = kkt_ordering(&pattern);
        let mut inv = vec![0usize; perm.len()];
        for (k, &p) in perm.iter().enumerate() {
            inv[p] = k;
        }
        let (upper, upper_slot) = permuted(&pattern, &inv, Side::Upper);
        let symbolic = factorize_symbolic_cholesky(
            upper.as_ref(),
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SUPERNODAL_THRESHOLD,
                ..Default::default()
            },
        )
        .expect("symbolic factorization");
        let (stored_matrix, stored_side, stored_slot) = match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(_) => (upper, Side::Upper, upper_slot),
            SymbolicCholeskyRaw::Supernodal(_) => {
                let (lower, slot) = permuted(&pattern, &inv, Side::Lower);
                (lower, Side::Lower, slot)
            }
        };
        let par = Par::Seq;
        let fmem =
            MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()));
        let smem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, par));
        let l_values = vec![0.0; symbolic.len_val()];
        let stored_values = vec![0.0; pattern.row_idx.len()];
        Factorization {
            pattern,
            symbolic,
            stored_matrix,
            stored_side,
            stored_slot,
            stored_values,
            perm,
            l_values,
            fmem,
            smem,
            factored: false,
            symbolic_count: 1,
            numeric_count: 0,
        }
    }

    /// Numeric LDL^T of the matrix with upper-triangle values `vals` (slots of `pattern`).
    pub fn factor(&mut self, vals: &[f64]) -> Result<(), Singular> {
        self.numeric_count += 1;
        self.factored = false;
        for (&k, &v) in self.stored_slot.iter().zip(vals) {
            self.stored_values[k] = v;
        }
        let a = SparseColMatRef::new(self.stored_matrix.as_ref(), &self.stored_values);
        let r = self.symbolic.factorize_numeric_ldlt(
            &mut self.l_values,
            a,
            self.stored_side,
            LdltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.fmem),
            Default::default(),
        );
        let ok = r.is_ok();
        if ok && self.l_values.iter().all(|v| v.is_finite()) {
            self.factored = true;
            Ok(())
        } else {
            Err(Singular)
        }
    }

    /// Solve with the last factorization, plus one step of iterative refinement
    /// unless the first solution is already backward stable: its residual
    /// r = b - A x is within 8 eps (|b| + |A| |x|) componentwise-max (then a
    /// refinement step in the same precision cannot improve it).
    pub fn solve(&mut self, vals: &[f64], rhs: &[f64]) -> Vec<f64> {
        let mut x = self.solve_raw(rhs);
        let (ax, abs_ax) = self.pattern.sym_matvec_with_abs(vals, &x);
        let r: Vec<f64> = rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
        let scale = rhs
            .iter()
            .zip(&abs_ax)
            .fold(0.0f64, |m, (b, a)| m.max(b.abs() + a));
        let rmax = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if rmax <= 8.0 * f64::EPSILON * scale {
            return x;
        }
        let dx = self.solve_raw(&r);
        for (xi, d) in x.iter_mut().zip(dx) {
            *xi += d;
        }
        x
    }

    fn solve_raw(&mut self, rhs: &[f64]) -> Vec<f64> {
        assert!(self.factored);
        let mut x: Vec<f64> = self.perm.iter().map(|&p| rhs[p]).collect();
        let ldlt = faer::sparse::linalg::cholesky::LdltRef::new(&self.symbolic, &self.l_values);
        let mat = MatMut::from_column_major_slice_mut(&mut x, self.pattern.dim, 1);
        ldlt.solve_in_place_with_conj(Conj::No, mat, Par::Seq, MemStack::new(&mut self.smem));
        let mut out = vec![0.0; x.len()];
        for (&p, v) in self.perm.iter().zip(x) {
            out[p] = v;
        }
        out
    }

    /// Number of negative pivots of the last factorization.
    pub fn negative_pivots(&self) -> usize {
        let l = &self.l_values;
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                (0..s.ncols()).filter(|&j| l[s.col_ptr()[j]] < 0.0).count()
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let f = SupernodalLdltRef::new(s, l);
                (0..s.n_supernodes())
                    .map(|k| {
                        let m = f.supernode(k).val();
                        (0..m.ncols()).filter(|&j| m[(j, j)] < 0.0).count()
                    })
                    .sum()
            }
        }
    }
}

/// AMD order of the primal unknowns, each multiplier right after its last unknown.
fn kkt_ordering(p: &Pattern) -> Vec<usize> {
    let n = p.n_primal;
    // primal-only upper pattern
    let mut cp = vec![0usize];
    let mut ri = Vec::new();
    let mut last_of_constraint = vec![None::<usize>; p.dim - n];
    for j in 0..p.dim {
        for q in p.col_ptr[j]..p.col_ptr[j + 1] {
            let i = p.row_idx[q];
            if j < n {
                ri.push(i);
            }
        }
        if j < n {
            cp.push(ri.len());
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    if n > 0 {
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &cp, None, &ri);
        let mut perm = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let req = faer::sparse::linalg::amd::order_scratch::<usize>(n, ri.len());
        let mut mem = MemBuffer::new(req);
        if faer::sparse::linalg::amd::order(
            &mut perm,
            &mut perm_inv,
            sym,
            Default::default(),
            MemStack::new(&mut mem),
        )
        .is_ok()
        {
            order = perm;
        }
    }
    let mut rank = vec![0usize; n];
    for (k, &v) in order.iter().enumerate() {
        rank[v] = k;
    }
    // for each multiplier column j >= n, the primal rows it touches
    for j in n..p.dim {
        for q in p.col_ptr[j]..p.col_ptr[j + 1] {
            let i = p.row_idx[q];
            if i < n {
                let r = rank[i];
                let e = &mut last_of_constraint[j - n];
                *e = Some(e.map_or(r, |x: usize| x.max(r)));
            }
        }
    }
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); n.max(1)];
    let mut orphans = Vec::new();
    for (c, l) in last_of_constraint.iter().enumerate() {
        match l {
            Some(r) => after[*r].push(n + c),
            None => orphans.push(n + c),
        }
    }
    let mut out = Vec::with_capacity(p.dim);
    for (k, &v) in order.iter().enumerate() {
        out.push(v);
        out.extend_from_slice(&after[k]);
    }
    out.extend(orphans);
    out
}

#[cfg(test)]
mod tests {
    //! Factorization, solve and negative pivots on small KKT matrices of known
    //! inertia, on each of the two paths faer chooses between by the flops per
    //! factor nonzero ([`SUPERNODAL_THRESHOLD`], 10): a banded matrix (about 2.5)
    //! is factored simplicially, a dense 40 x 40 block (about 14) supernodally;
    //! each test asserts the path it exercises.
    use super::*;
    use crate::testing::SplitMix64;
    use nalgebra::{DMatrix, DVector, SymmetricEigen};

    /// A symmetric KKT matrix [[K, A^T], [A, 0]] with n unknowns, given densely.
    struct Kkt {
        n: usize,
        dense: DMatrix<f64>,
    }

    impl Kkt {
        /// The pattern (the nonzeros of the upper triangle) and its values.
        fn pattern(&self) -> (Pattern, Vec<f64>) {
            let dim = self.dense.nrows();
            let entries: Vec<(usize, usize)> = (0..dim)
                .flat_map(|j| (0..=j).map(move |i| (i, j)))
                .filter(|&(i, j)| self.dense[(i, j)] != 0.0)
                .collect();
            let p = Pattern::new(dim, self.n, entries.into_iter());
            let mut vals = vec![0.0; p.row_idx.len()];
            for j in 0..dim {
                for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                    vals[k] = self.dense[(p.row_idx[k], j)];
                }
            }
            (p, vals)
        }

        fn factored(&self) -> (Factorization, Vec<f64>) {
            let (p, vals) = self.pattern();
            let mut f = Factorization::new(p);
            f.factor(&vals).expect("factorization");
            (f, vals)
        }

        fn negative_eigenvalues(&self) -> usize {
            let e = SymmetricEigen::new(self.dense.clone()).eigenvalues;
            e.iter().filter(|&&x| x < 0.0).count()
        }

        /// Pin unknown `u` with a new constraint row e_u.
        fn pinned(mut self, pins: &[usize]) -> Self {
            let (n, m) = (self.n, self.dense.nrows() - self.n);
            let dim = n + m + pins.len();
            let mut d = DMatrix::zeros(dim, dim);
            d.view_mut((0, 0), (n + m, n + m)).copy_from(&self.dense);
            for (c, &u) in pins.iter().enumerate() {
                d[(u, n + m + c)] = 1.0;
                d[(n + m + c, u)] = 1.0;
            }
            self.dense = d;
            self
        }
    }

    fn supernodal(f: &Factorization) -> bool {
        matches!(f.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// tridiag(-1, 2 - sigma, -1) on 12 unknowns, its two end unknowns pinned by
    /// constraint rows: the reduced Hessian is tridiag(-1, 2, -1) - sigma I on the
    /// 10 interior unknowns (Dirichlet ends), eigenvalues 2 - 2 cos(k pi/11) - sigma.
    const TRIDIAGONAL: usize = 12;
    fn bordered_tridiagonal(sigma: f64) -> Kkt {
        let n = TRIDIAGONAL;
        let dense = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 2.0 - sigma,
            1 => -1.0,
            _ => 0.0,
        });
        Kkt { n, dense }.pinned(&[0, n - 1])
    }

    /// A dense 40 x 40 K = diag(+-(25 + i)) + E, E symmetric with entries in
    /// [-0.5, 0.5] (deterministic), negative diagonal at `NEGATIVE`: by
    /// Gershgorin (radius at most 19.5 < 25) every principal submatrix has as many
    /// negative eigenvalues as negative diagonal entries. Three unknowns pinned
    /// (one of them negative): the reduced Hessian, K without those rows and
    /// columns, has 6 negative eigenvalues.
    const DENSE: usize = 40;
    const NEGATIVE: [usize; 7] = [1, 5, 12, 19, 26, 33, 38];
    const DENSE_PINS: [usize; 3] = [5, 8, 30];
    fn dense_kkt() -> Kkt {
        let n = DENSE;
        let mut g = SplitMix64(13);
        let mut dense = DMatrix::zeros(n, n);
        for j in 0..n {
            for i in 0..j {
                let e = g.uniform(-0.5, 0.5);
                dense[(i, j)] = e;
                dense[(j, i)] = e;
            }
            let d = 25.0 + j as f64;
            dense[(j, j)] = if NEGATIVE.contains(&j) { -d } else { d };
        }
        Kkt { n, dense }.pinned(&DENSE_PINS)
    }

    /// Simplicial path: for shifts sigma across the spectrum (counts 0 to 10),
    /// negative pivots = constraints + #{k: 2 - 2 cos(k pi/11) < sigma}, equal to
    /// the dense eigenvalue count of the whole KKT matrix; one symbolic analysis,
    /// one numeric factorization per shift. Each sigma is at least 0.024 from
    /// every eigenvalue of a tridiagonal block of 1 to 12 unknowns (where an
    /// LDL^T without pivoting meets a zero pivot, e.g. sigma = 1).
    #[test]
    fn simplicial_path_counts_the_negative_pivots_of_a_bordered_tridiagonal() {
        let sigmas = [
            -0.5, 0.293, 0.638, 1.085, 1.432, 1.879, 2.568, 2.915, 3.362, 3.707, 4.599,
        ];
        let (p, _) = bordered_tridiagonal(0.0).pattern();
        let mut f = Factorization::new(p);
        assert!(!supernodal(&f), "banded matrix factored supernodally");
        for (k, &sigma) in sigmas.iter().enumerate() {
            let kkt = bordered_tridiagonal(sigma);
            let (_, vals) = kkt.pattern();
            f.factor(&vals).expect("factorization");
            let interior = TRIDIAGONAL - 2;
            let below = (1..=interior)
                .filter(|&j| 2.0 - 2.0 * (j as f64 * PI_F / (interior + 1) as f64).cos() < sigma)
                .count();
            assert_eq!(below, k, "sigma {sigma}");
            assert_eq!(f.negative_pivots(), 2 + below, "sigma {sigma}");
            assert_eq!(kkt.negative_eigenvalues(), 2 + below, "sigma {sigma}");
            assert_eq!((f.symbolic_count, f.numeric_count), (1, k + 1));
        }
    }

    const PI_F: f64 = std::f64::consts::PI;

    /// Supernodal path: the dense block's negative pivots are the 3 constraints
    /// plus the reduced Hessian's 6 negative eigenvalues (and the dense count).
    #[test]
    fn supernodal_path_counts_the_negative_pivots_of_a_dense_kkt_matrix() {
        let kkt = dense_kkt();
        let (f, _) = kkt.factored();
        assert!(supernodal(&f), "dense matrix factored simplicially");
        let reduced = NEGATIVE.iter().filter(|i| !DENSE_PINS.contains(i)).count();
        assert_eq!(reduced, 6);
        assert_eq!(f.negative_pivots(), DENSE_PINS.len() + reduced);
        assert_eq!(kkt.negative_eigenvalues(), DENSE_PINS.len() + reduced);
    }

    /// solve against a dense LU solution on both paths (indefinite matrices, the
    /// tridiagonal at sigma = 1.085, between its third and fourth eigenvalues).
    /// Measured max difference relative to the largest component: 8.2e-16
    /// (simplicial), 4.9e-17 (supernodal); asserted to 3e-15 (3x the larger).
    #[test]
    fn solve_matches_the_dense_solution_on_both_paths() {
        let mut g = SplitMix64(7);
        for (name, kkt, path) in [
            ("simplicial", bordered_tridiagonal(1.085), false),
            ("supernodal", dense_kkt(), true),
        ] {
            let (mut f, vals) = kkt.factored();
            assert_eq!(supernodal(&f), path, "{name}");
            let dim = kkt.dense.nrows();
            let rhs: Vec<f64> = (0..dim).map(|_| g.uniform(-1.0, 1.0)).collect();
            let x = f.solve(&vals, &rhs);
            let exact = kkt
                .dense
                .clone()
                .lu()
                .solve(&DVector::from_vec(rhs.clone()))
                .expect("dense solve");
            let scale = exact.amax();
            let err = x
                .iter()
                .zip(exact.iter())
                .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()))
                / scale;
            eprintln!("{name}: solve relative difference {err:e}");
            assert!(err <= 3e-15, "{name}: {err:e}");
        }
    }

    /// kkt_ordering: a permutation of all indices; each multiplier right after
    /// the last (in the elimination order) of the unknowns it touches, or at the
    /// end if it touches none.
    #[test]
    fn kkt_ordering_places_each_multiplier_after_its_last_unknown() {
        let n = 10;
        // constraints: the unknowns each touches (the fourth touches none)
        let touches: [&[usize]; 5] = [&[2, 5, 7], &[0], &[3, 4], &[], &[7, 2, 9]];
        let dim = n + touches.len();
        let mut entries: Vec<(usize, usize)> = (0..n - 1).map(|i| (i, i + 1)).collect();
        entries.extend(
            touches
                .iter()
                .enumerate()
                .flat_map(|(c, us)| us.iter().map(move |&u| (u, n + c))),
        );
        let p = Pattern::new(dim, n, entries.into_iter());
        let perm = kkt_ordering(&p);
        let mut seen = perm.clone();
        seen.sort_unstable();
        assert_eq!(
            seen,
            (0..dim).collect::<Vec<_>>(),
            "not a permutation: {perm:?}"
        );
        let mut pos = vec![0; dim];
        for (k, &v) in perm.iter().enumerate() {
            pos[v] = k;
        }
        for (c, us) in touches.iter().enumerate() {
            let at = pos[n + c];
            match us.iter().map(|&u| pos[u]).max() {
                Some(last) => {
                    assert!(at > last, "multiplier {c} before an unknown: {perm:?}");
                    assert!(
                        perm[last + 1..at].iter().all(|&v| v >= n),
                        "an unknown between multiplier {c} and its last unknown: {perm:?}"
                    );
                }
                None => assert!(
                    perm[at..].iter().all(|&v| v >= n),
                    "orphan multiplier {c} not at the end: {perm:?}"
                ),
            }
        }
    }
}
