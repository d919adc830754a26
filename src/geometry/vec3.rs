//! A 3-vector over any [`Scalar`], for energy stencils that are differentiated.
//! (Plain `f64` geometry outside the stencils uses nalgebra's `Vector3`.)

use crate::energy::scalar::Scalar;
use nalgebra::Vector3;

#[derive(Clone, Copy, Debug)]
pub struct V3<T>(pub [T; 3]);

impl<T: Scalar> V3<T> {
    #[inline]
    pub fn cst(v: &Vector3<f64>) -> Self {
        V3([T::cst(v[0]), T::cst(v[1]), T::cst(v[2])])
    }
    #[inline]
    pub fn dot(&self, o: &Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    #[inline]
    pub fn cross(&self, o: &Self) -> Self {
        let (a, b) = (&self.0, &o.0);
        V3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        V3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    #[inline]
    pub fn sub(&self, o: &Self) -> Self {
        V3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    #[inline]
    pub fn scale(&self, s: T) -> Self {
        V3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    #[inline]
    pub fn scale_f(&self, s: f64) -> Self {
        V3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    #[inline]
    pub fn norm(&self) -> T {
        self.dot(self).sqrt()
    }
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
