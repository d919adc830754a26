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
    Edge {
        e: Vector3<f64>,
        theta: f64,
        t_ref: Vector3<f64>,
        u_ref: Vector3<f64>,
    },
    /// Rigid body: variables (w1, w2, w3, beta), w in the body basis `basis`
    /// (columns), evaluated at w = 0, beta = 0; `frame` is the rod's frame on the
    /// body at w = 0, beta = 0 (columns d1, d2, d3).
    Body {
        basis: Matrix3<f64>,
        frame: Matrix3<f64>,
        pinned: bool,
    },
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
            FrameData::Body {
                basis,
                frame,
                pinned,
            } => {
                let b = |k: usize| V3::<T>::cst(&basis.column(k).into());
                let w = b(0)
                    .scale(v[0])
                    .add(&b(1).scale(v[1]))
                    .add(&b(2).scale(v[2]));
                let pin = b(1);
                let col = |k: usize| {
                    let c = V3::<T>::cst(&frame.column(k).into());
                    if *pinned {
                        rotate_truncated(&w, &rotate_about(&pin, v[3], &c))
                    } else {
                        rotate_truncated(&w, &c)
                    }
                };
                [col(0), col(1), col(2)]
            }
        }
    }
}

/// Strains (kappa1, kappa2, Omega) between two frames with Voronoi length l;
/// `winding` adds 2 pi winding to the twist angle.
pub fn strains<T: Scalar>(fa: &[V3<T>; 3], fb: &[V3<T>; 3], l: f64, winding: i32) -> [T; 3] {
    let kb = fa[2]
        .cross(&fb[2])
        .scale(T::cst(2.0) / (fa[2].dot(&fb[2]) + 1.0));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::scalar::{Dual1, Dual2};
    use crate::geometry::curves::frame_from;
    use crate::geometry::rotation::exp_map;
    use crate::testing::{derivative, SplitMix64};

    fn edge(e: Vector3<f64>, theta: f64, rng: &mut SplitMix64) -> FrameData {
        // a reference frame transported from a nearby tangent, as after an update
        let t_ref = (e.normalize() + rng.vector(0.05)).normalize();
        let u_ref = frame_from(&t_ref, &rng.vector(1.0)).column(0).into();
        FrameData::Edge {
            e,
            theta,
            t_ref,
            u_ref,
        }
    }

    fn body(rng: &mut SplitMix64, pinned: bool, t: &Vector3<f64>) -> FrameData {
        let basis = exp_map(&rng.vector(2.0));
        let frame = frame_from(t, &rng.vector(1.0));
        FrameData::Body {
            basis,
            frame,
            pinned,
        }
    }

    /// Relative error of the AD gradient against central differences of the value,
    /// and of the AD Hessian against central differences of the AD gradient.
    fn check(inp: &StencilInput) -> (f64, f64) {
        let v0 = inp.values();
        let g: [Dual1<8>; 8] = std::array::from_fn(|k| Dual1::var(v0[k], k));
        let grad = inp.energy_of(&g).g;
        let h2: [Dual2<8>; 8] = std::array::from_fn(|k| Dual2::var(v0[k], k));
        let hess = inp.energy_of(&h2).h;
        let scale: Vec<f64> = (0..8)
            .map(|k| {
                if k % 4 == 3 {
                    1.0
                } else {
                    v0[4 * (k / 4)..4 * (k / 4) + 3]
                        .iter()
                        .map(|x| x * x)
                        .sum::<f64>()
                        .sqrt()
                }
            })
            .map(|n| if n > 0.0 { n } else { 1.0 })
            .collect();
        let gmax = grad
            .iter()
            .fold(0.0f64, |a, b| a.max(b.abs() * 1.0))
            .max(1e-300);
        let mut eg: f64 = 0.0;
        let mut eh: f64 = 0.0;
        let hmax = hess
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()))
            .max(1e-300);
        for i in 0..8 {
            let h = 1e-3 * scale[i];
            let fd = derivative(
                |d| {
                    let mut v = v0;
                    v[i] += d;
                    inp.energy_of(&v)
                },
                h,
            );
            eg = eg.max((fd - grad[i]).abs() / gmax.max(grad[i].abs()));
            for j in 0..8 {
                let fdh = derivative(
                    |d| {
                        let mut v = v0;
                        v[i] += d;
                        let x: [Dual1<8>; 8] = std::array::from_fn(|k| Dual1::var(v[k], k));
                        inp.energy_of(&x).g[j]
                    },
                    h,
                );
                // compare in the variables' own scales (positions per edge length)
                let s = scale[i] * scale[j];
                eh = eh.max(
                    (fdh - hess[i][j]).abs() * s
                        / (hmax * scale.iter().fold(0.0f64, |a, b| a.max(*b)).powi(2))
                            .max(hess[i][j].abs() * s),
                );
            }
        }
        (eg, eh)
    }

    fn material() -> Material {
        Material::Kirchhoff {
            b1: 1.0,
            b2: 2.3,
            b3: 0.77,
        }
    }

    #[test]
    fn edge_edge_derivatives_match_finite_differences() {
        let mut rng = SplitMix64(7);
        let m = material();
        // (bend angle, twist angle, rest far away?) cases
        let cases: &[(f64, f64, bool)] = &[
            (0.3, 0.2, false),
            (2.6, 1.1, false),  // strongly bent
            (1e-5, 0.0, false), // almost aligned
            (1e-7, 3.0, false), // almost aligned, strongly twisted
            (1.2, -2.9, true),  // rest far from the current state
            (0.7, 0.4, true),
        ];
        for &(bend, twist, far) in cases {
            for _ in 0..4 {
                let l = rng.uniform(0.05, 0.3);
                let ea = rng.vector(1.0).normalize() * l;
                let axis = ea.cross(&rng.vector(1.0)).normalize();
                let eb = exp_map(&(axis * bend)) * ea * rng.uniform(0.8, 1.2);
                let a = edge(ea, rng.uniform(-1.0, 1.0), &mut rng);
                let b = edge(eb, rng.uniform(-1.0, 1.0) + twist, &mut rng);
                let rest = if far {
                    [
                        rng.uniform(-20.0, 20.0),
                        rng.uniform(-20.0, 20.0),
                        rng.uniform(-20.0, 20.0),
                    ]
                } else {
                    [0.1, -0.2, 0.05]
                };
                let inp = StencilInput {
                    a,
                    b,
                    l,
                    rest,
                    winding: 0,
                    material: &m,
                };
                let (eg, eh) = check(&inp);
                assert!(
                    eg < 1e-6 && eh < 1e-6,
                    "bend {bend} twist {twist}: gradient {eg:e}, Hessian {eh:e}"
                );
            }
        }
    }

    #[test]
    fn body_edge_derivatives_match_finite_differences() {
        let mut rng = SplitMix64(11);
        let m = material();
        for pinned in [false, true] {
            for bend in [0.0, 0.4, 2.0] {
                let l = 0.1;
                let b = body(&mut rng, pinned, &Vector3::z());
                let t = match &b {
                    FrameData::Body { frame, .. } => Vector3::from(frame.column(2)),
                    _ => unreachable!(),
                };
                let axis = t.cross(&rng.vector(1.0)).normalize();
                let e = exp_map(&(axis * bend)) * t * l;
                let ed = edge(e, rng.uniform(-2.0, 2.0), &mut rng);
                for (a, bb) in [(b.clone(), ed.clone()), (ed, b)] {
                    let inp = StencilInput {
                        a,
                        b: bb,
                        l: 0.5 * l,
                        rest: [1.0, -3.0, 2.0],
                        winding: 0,
                        material: &m,
                    };
                    let (eg, eh) = check(&inp);
                    assert!(
                        eg < 1e-6 && eh < 1e-6,
                        "pinned {pinned} bend {bend}: gradient {eg:e}, Hessian {eh:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn strains_follow_the_paper_signs() {
        // a frame turning about d1 by a small angle a over length l: d2' = a/l d3, so kappa1 = a/l
        let l = 0.01;
        let a = 1e-3;
        let fa = Matrix3::identity();
        let rot = |w: Vector3<f64>| exp_map(&w) * fa;
        let as_v3 =
            |m: Matrix3<f64>| -> [V3<f64>; 3] { [0, 1, 2].map(|k| V3::cst(&m.column(k).into())) };
        let k = strains(&as_v3(fa), &as_v3(rot(Vector3::new(a, 0.0, 0.0))), l, 0);
        // rotating about d1 by +a sends d2 towards +d3: d2'.d3 = a/l
        // (the discrete curvature is 2 tan(a/2)/l: relative error a^2/12 ~ 1e-7)
        assert!(
            (k[0] - a / l).abs() < 1e-6 * a / l && k[1].abs() < 1e-12 && k[2].abs() < 1e-9,
            "{k:?}"
        );
        // about d2 by +a sends d3 towards +d1: kappa2 = d3'.d1 = a/l
        let k = strains(&as_v3(fa), &as_v3(rot(Vector3::new(0.0, a, 0.0))), l, 0);
        assert!(
            (k[1] - a / l).abs() < 1e-6 * a / l && k[0].abs() < 1e-12,
            "{k:?}"
        );
        // about d3 by +a sends d1 towards +d2: Omega = d1'.d2 = a/l
        let k = strains(&as_v3(fa), &as_v3(rot(Vector3::new(0.0, 0.0, a))), l, 0);
        assert!((k[2] - a / l).abs() < 1e-12 && k[0].abs() < 1e-12, "{k:?}");
    }
}
