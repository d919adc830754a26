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
