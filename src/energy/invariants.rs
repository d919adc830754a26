//! The invariants of the relative rotation Q = A^T B of two frames that the
//! discrete strains depend on (shared by the stencil's values and by the jets
//! of its derivatives).

use crate::energy::scalar::Scalar;
use crate::geometry::vec3::V3;

/// The invariants of Q = A^T B the strains depend on, u_k = sum c Q_ij over the
/// entries (i, j, c) of row k (0-based indices):
/// u = (Q32 - Q23, Q13 - Q31, Q21 - Q12, tr Q) in 1-based ones.
pub const INVARIANTS: [&[(usize, usize, f64)]; 4] = [
    &[(2, 1, 1.0), (1, 2, -1.0)],
    &[(0, 2, 1.0), (2, 0, -1.0)],
    &[(1, 0, 1.0), (0, 1, -1.0)],
    &[(0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0)],
];

/// The invariants u of [`INVARIANTS`] of two frames.
pub fn invariants<T: Scalar>(fa: &[V3<T>; 3], fb: &[V3<T>; 3]) -> [T; 4] {
    INVARIANTS.map(|terms| {
        let q = |&(i, j, _): &(usize, usize, f64)| fa[i].dot(&fb[j]);
        terms[1..].iter().fold(q(&terms[0]), |acc, t| {
            if t.2 > 0.0 {
                acc + q(t)
            } else {
                acc - q(t)
            }
        })
    })
}
