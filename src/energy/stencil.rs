//! The discrete bending and twist of a rod between two consecutive frames
//! (Bergou et al. 2008/2010, in the paper's sign convention).
//!
//! A stencil joins frame A (before) and frame B (after), each (d1, d2, d3) with d3
//! along the rod. A frame is either the material frame of an edge (edge vector e,
//! reference frame transported from the last state, material angle theta) or the
//! frame of a rigid body (a support or a joint: rotation vector w about its own
//! axes, and an optional pin angle beta about its d2). With l the Voronoi length
//! (half of each adjacent edge; half an edge when one side is a body):
//!
//!   kb     = 2 dA3 x dB3 / (1 + dA3.dB3)              (curvature binormal)
//!   kappa1 = kb.(dA1 + dB1)/(2 l),   kappa2 = kb.(dA2 + dB2)/(2 l)
//!   m      = signed angle from P(dA1) to dB1 about dB3 (P: parallel transport dA3 -> dB3)
//!   Omega  = m / l,                  E = l W(kappa1, kappa2, Omega)
//!
//! kb approximates l (kappa1 d1 + kappa2 d2) = l d3 x d3', so kappa1 = d2'.d3 and
//! kappa2 = d3'.d1; m > 0 when d1 turns towards d2, so Omega = d1'.d2.

use crate::energy::model::Material;
use crate::energy::scalar::Scalar;
use crate::geometry::rotation::{rotate_about, rotate_truncated};
use crate::geometry::vec3::{transport, V3};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// The four local variables of one side of a stencil and where its frame comes from.
#[derive(Clone, Debug)]
pub enum FrameData {
    /// Edge: variables (e_x, e_y, e_z, theta); reference frame (t_ref, u_ref).
    Edge { e: Vector3<f64>, theta: f64, t_ref: Vector3<f64>, u_ref: Vector3<f64> },
    /// Rigid body: variables (w1, w2, w3, beta), w in the body basis `basis`
    /// (columns), evaluated at w = 0, beta = 0; `frame` is the rod's frame on the
    /// body at w = 0, beta = 0 (columns d1, d2, d3).
    Body { basis: Matrix3<f64>, frame: Matrix3<f64> },
}

impl FrameData {
    /// Values of the four local variables.
    pub fn values(&self) -> [f64; 4] {
        match self {
            FrameData::Edge { e, theta, .. } => [e[0], e[1], e[2], *theta],
            FrameData::Body { .. } => [0.0; 4],
        }
    }

    /// The frame (d1, d2, d3) as a function of the local variables v.
    pub fn frame<T: Scalar>(&self, v: &[T]) -> [V3<T>; 3] {
        match self {
            FrameData::Edge { t_ref, u_ref, .. } => {
                let e = V3([v[0], v[1], v[2]]);
                let t = e.scale(T::cst(1.0) / e.norm());
                let a1 = transport(&V3::cst(t_ref), &t, &V3::cst(u_ref));
                let a2 = t.cross(&a1);
                let (c, s) = (v[3].cos(), v[3].sin());
                let d1 = a1.scale(c).add(&a2.scale(s));
                let d2 = t.cross(&d1);
                [d1, d2, t]
            }
            FrameData::Body { basis, frame } => {
                let b = |k: usize| V3::<T>::cst(&basis.column(k).into());
                let w = b(0).scale(v[0]).add(&b(1).scale(v[1])).add(&b(2).scale(v[2]));
                let pin = b(1);
                let col = |k: usize| {
                    let c = V3::<T>::cst(&frame.column(k).into());
                    rotate_truncated(&w, &rotate_about(&pin, v[3], &c))
                };
                [col(0), col(1), col(2)]
            }
        }
    }
}

/// Strains (kappa1, kappa2, Omega) between two frames with Voronoi length l;
/// `winding` adds 2 pi winding to the twist angle.
pub fn strains<T: Scalar>(fa: &[V3<T>; 3], fb: &[V3<T>; 3], l: f64, winding: i32) -> [T; 3] {
    let kb = fa[2].cross(&fb[2]).scale(T::cst(2.0) / (fa[2].dot(&fb[2]) + 1.0));
    let k1 = kb.dot(&fa[0].add(&fb[0])) / (2.0 * l);
    let k2 = kb.dot(&fa[1].add(&fb[1])) / (2.0 * l);
    let p = transport(&fa[2], &fb[2], &fa[0]);
    let m = p.cross(&fb[0]).dot(&fb[2]).atan2(p.dot(&fb[0])) + 2.0 * PI * winding as f64;
    [k1, k2, m / l]
}

/// One stencil: the two frame sources, Voronoi length, rest strains, winding.
#[derive(Clone, Debug)]
pub struct StencilInput<'a> {
    pub a: FrameData,
    pub b: FrameData,
    pub l: f64,
    pub rest: [f64; 3],
    pub winding: i32,
    pub material: &'a Material,
}

impl StencilInput<'_> {
    /// The eight local variables' values: side A then side B.
    pub fn values(&self) -> [f64; 8] {
        let (a, b) = (self.a.values(), self.b.values());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }

    pub fn strains_of<T: Scalar>(&self, v: &[T; 8]) -> [T; 3] {
        let fa = self.a.frame(&v[0..4]);
        let fb = self.b.frame(&v[4..8]);
        strains(&fa, &fb, self.l, self.winding)
    }

    /// E = l W(strains): the stencil's energy as a function of its 8 variables.
    pub fn energy_of<T: Scalar>(&self, v: &[T; 8]) -> T {
        let [k1, k2, om] = self.strains_of(v);
        self.material.density(k1, k2, om, &self.rest) * self.l
    }
}
