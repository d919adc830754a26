//! A 3-vector over any [`Scalar`], for energy stencils that are differentiated.
//! (Plain `f64` geometry outside the stencils uses nalgebra's `Vector3`.)

use crate::energy::scalar::Scalar;
use nalgebra::Vector3;

/// A vector of three [`Scalar`]s: global components (x, y, z) whose entries carry
/// their derivatives when `T` is a dual number.
#[derive(Clone, Copy, Debug)]
pub struct V3<T>(pub [T; 3]);

impl<T: Scalar> V3<T> {
    /// A constant vector (zero derivatives) from an `f64` one.
    #[inline]
    pub fn cst(v: &Vector3<f64>) -> Self {
        V3([T::cst(v[0]), T::cst(v[1]), T::cst(v[2])])
    }
    /// The scalar product self . o.
    #[inline]
    pub fn dot(&self, o: &Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    /// The vector product self x o (right-handed).
    #[inline]
    pub fn cross(&self, o: &Self) -> Self {
        let (a, b) = (&self.0, &o.0);
        V3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
    /// The sum self + o.
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        V3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    /// The difference self - o.
    #[inline]
    pub fn sub(&self, o: &Self) -> Self {
        V3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    /// The product s self with a differentiated scalar s.
    #[inline]
    pub fn scale(&self, s: T) -> Self {
        V3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    /// The product s self with a constant s.
    #[inline]
    pub fn scale_f(&self, s: f64) -> Self {
        V3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    /// The Euclidean length |self| = sqrt(self . self) (not differentiable at 0).
    #[inline]
    pub fn norm(&self) -> T {
        self.dot(self).sqrt()
    }
    /// The values of the components, without derivatives.
    #[inline]
    pub fn value(&self) -> Vector3<f64> {
        Vector3::new(self.0[0].val(), self.0[1].val(), self.0[2].val())
    }
}

/// Parallel transport of `w` from the unit vector `u` to the unit vector `v`:
/// the rotation about u x v that takes u to v (Rodrigues, with cos = u.v and
/// sin * axis = u x v), P(w) = (u.v) w + (u x v) x w + ((u x v).w)/(1 + u.v) (u x v).
/// Defined for u.v > -1.
#[inline]
pub fn transport<T: Scalar>(u: &V3<T>, v: &V3<T>, w: &V3<T>) -> V3<T> {
    let c = u.dot(v);
    let b = u.cross(v);
    let k = b.dot(w) / (c + 1.0);
    w.scale(c).add(&b.cross(w)).add(&b.scale(k))
}
