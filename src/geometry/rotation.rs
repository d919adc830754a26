//! Rotations of frames.
//!
//! A frame is a rotation matrix whose columns are (d1, d2, d3). Incremental
//! rotations of rigid frames (supports, joints) use the exponential map of a
//! rotation vector w: R(w) = exp([w]x). Derivatives are always taken at w = 0,
//! where exp([w]x) = I + [w]x + [w]x^2/2 + O(|w|^3), so the truncated series
//! gives the exact gradient and Hessian there ([`rotate_truncated`]).

use crate::energy::scalar::Scalar;
use crate::geometry::vec3::V3;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// exp([w]x) for a rotation vector w (radians).
pub fn exp_map(w: &Vector3<f64>) -> Matrix3<f64> {
    *Rotation3::new(*w).matrix()
}

/// The rotation vector of a rotation matrix (inverse of [`exp_map`], angle in [0, pi]).
pub fn log_map(r: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(*r).scaled_axis()
}

/// Re-orthonormalize a frame (Gram-Schmidt on d3, then d1; d2 = d3 x d1).
pub fn orthonormalize(f: &Matrix3<f64>) -> Matrix3<f64> {
    let d3 = f.column(2).normalize();
    let d1 = (f.column(0) - d3 * d3.dot(&f.column(0))).normalize();
    let d2 = d3.cross(&d1);
    Matrix3::from_columns(&[d1, d2, d3])
}

/// c + w x c + w x (w x c)/2: exp([w]x) c to second order in w (exact derivatives at w = 0).
#[inline]
pub fn rotate_truncated<T: Scalar>(w: &V3<T>, c: &V3<T>) -> V3<T> {
    let wc = w.cross(c);
    c.add(&wc).add(&w.cross(&wc).scale_f(0.5))
}

/// Rotation of c by the angle `a` about the unit axis k (Rodrigues, exact).
#[inline]
pub fn rotate_about<T: Scalar>(k: &V3<T>, a: T, c: &V3<T>) -> V3<T> {
    let (s, co) = (a.sin(), a.cos());
    c.scale(co)
        .add(&k.cross(c).scale(s))
        .add(&k.scale(k.dot(c) * (T::cst(1.0) - co)))
}

/// The unit quaternion (w, x, y, z) of a rotation matrix r (its entries as
/// `r[i][j]`), computed from the pivot component `pivot` (0: w, 1..3: x, y, z;
/// Shepperd's method, well conditioned while that component is not small)
/// and with the sign that makes the pivot component positive.
pub fn quaternion<T: Scalar>(r: &[[T; 3]; 3], pivot: usize) -> [T; 4] {
    let one = T::cst(1.0);
    let (d0, d1, d2) = (r[0][0], r[1][1], r[2][2]);
    // 4 q_pivot^2, and the three sums and differences of off-diagonal entries
    let (a21, a02, a10) = (r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]);
    let (s01, s02, s12) = (r[0][1] + r[1][0], r[0][2] + r[2][0], r[1][2] + r[2][1]);
    let (p, rest) = match pivot {
        0 => (one + d0 + d1 + d2, [a21, a02, a10]),
        1 => (one + d0 - d1 - d2, [a21, s01, s02]),
        2 => (one - d0 + d1 - d2, [a02, s01, s12]),
        _ => (one - d0 - d1 + d2, [a10, s02, s12]),
    };
    let q = p.sqrt() * 0.5;
    let f = one / (q * 4.0);
    let [u, v, w] = rest.map(|x| x * f);
    match pivot {
        0 => [q, u, v, w],
        1 => [u, q, v, w],
        2 => [u, v, q, w],
        _ => [u, v, w, q],
    }
}

/// The rotation vector psi = phi n of a rotation matrix r, continued from a
/// reference unit quaternion (the rotation's last value along a path): the
/// quaternion q of r is taken with the sign of `reference` (q . reference > 0
/// as long as the rotation has turned by less than pi since), and
/// psi = 2 atan2(|v|, w) v/|v| for q = (w, v). So phi runs on continuously
/// through pi up to 2 pi, where psi is singular (the identity again, its axis
/// undefined). Near phi = 0 (w > 0, |v| << w) by the series of atan, smooth
/// to all orders.
pub fn continued_rotation_vector<T: Scalar>(r: &[[T; 3]; 3], reference: &[f64; 4]) -> V3<T> {
    let pivot = (0..4)
        .max_by(|&a, &b| reference[a].abs().total_cmp(&reference[b].abs()))
        .unwrap_or(0);
    let mut q = quaternion(r, pivot);
    if reference[pivot] < 0.0 {
        q = q.map(|c| -c);
    }
    let (w, v) = (q[0], V3([q[1], q[2], q[3]]));
    let n2 = v.dot(&v);
    let (wv, n2v) = (w.val(), n2.val());
    if wv > 0.0 && n2v < 1e-6 * wv * wv {
        // atan(t)/t = 1 - t^2/3 + t^4/5 - t^6/7 + ..., t = |v|/w (t^8/9 < 1e-24)
        let x = n2 / (w * w);
        let f = ((x * (-1.0 / 7.0) + 0.2) * x - 1.0 / 3.0) * x + 1.0;
        v.scale(f * 2.0 / w)
    } else {
        let nv = n2.sqrt();
        v.scale(nv.atan2(w) * 2.0 / nv)
    }
}
