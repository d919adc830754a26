//! The discrete bending and twist of a rod between two consecutive frames
//! (Bergou et al. 2008/2010, in the paper's sign convention).
//!
//! A stencil joins frame A (before) and frame B (after), each (d1, d2, d3) with d3
//! along the rod. A frame is either the material frame of an edge (edge vector e,
//! reference frame transported from the last state, material angle theta) or the
//! frame of a rigid body (a support or a joint: rotation vector w about its own
//! axes, and an optional pin angle beta about its d2). With l the Voronoi length
//! (half of each adjacent edge; half an edge when one side is a body), the
//! strains are, by default, the rotation vector of the relative rotation from A
//! to B, per l:
//!
//!   Q_ij = dA_i . dB_j,   w = theta/(2 sin theta) (Q32 - Q23, Q13 - Q31, Q21 - Q12)
//!   (kappa1, kappa2, Omega) = w / l,    E = l W(kappa1, kappa2, Omega)
//!
//! With d_i' = u x d_i and u = kappa1 d1 + kappa2 d2 + Omega d3 this gives
//! kappa1 = d2'.d3, kappa2 = d3'.d1, Omega = d1'.d2 (the paper's signs). Unlike the
//! curvature binormal 2 tan(phi/2) and the parallel-transport twist of Bergou et
//! al. (the other measure, `mesh.strain_measure: "bergou"`, `energy::measure`),
//! it is exact for frames turning at a constant rate, so the half cells at
//! joints and ends (length h/2) and the full cells (h) agree on a helix, and the
//! discrete Case 3 state is screw-symmetric up to the chord-tangent tilt of the
//! edge frames. Both measures are O(h^2) accurate.

pub use crate::energy::invariants::{invariants, INVARIANTS};
use crate::energy::jet;
use crate::energy::measure::StrainMeasure;
use crate::energy::model::Material;
use crate::energy::scalar::{Dual1, Dual2, Scalar};
use crate::geometry::rotation::{rotate_about, rotate_truncated};
use crate::geometry::vec3::{transport, V3};
use nalgebra::{Matrix3, Vector3};

/// Which frame a stencil side uses.
#[derive(Clone, Debug)]
pub enum FrameSource {
    /// The material frame of an edge (index in `structure::Structure::edges`): d3 its tangent, d1 its
    /// reference d1 turned by theta about d3, d2 = d3 x d1.
    Edge(usize),
    /// A body; `attach` is the rod's frame relative to the body frame
    /// (rod frame = body frame * attach); `pinned`: the pin angle acts on it.
    Body {
        /// The body (index in `structure::Structure::bodies`); its frame F has the columns (d1, d2, d3) in
        /// world axes.
        body: usize,
        /// The rod's frame in the body's axes: identity for the first rod of a joint and for a
        /// support's body, the initial relative rotation F_a^T F_b for the second rod of a pin or
        /// weld.
        attach: Matrix3<f64>,
        /// Whether a pin angle beta turns this side about the body's d2, rod frame = F
        /// R(d2, beta) attach (a pin joint's members after the first); otherwise rod frame =
        /// F attach.
        pinned: bool,
        /// The body whose fourth variable is this side's pin angle: `body` itself, or for the
        /// third and later members of a pin, a body that holds only that angle.
        pin_of: usize,
    },
}

/// The four local variables of one side of a stencil and where its frame comes from.
#[derive(Clone, Debug)]
pub enum FrameData {
    /// Edge: variables (e_x, e_y, e_z, theta); reference frame (t_ref, u_ref).
    Edge {
        /// The edge vector x_head - x_tail (global components); d3 = e/|e|.
        e: Vector3<f64>,
        /// The material angle (radians): d1 = a1 cos theta + (t x a1) sin theta,
        /// a1 = u_ref transported from t_ref to t = e/|e|.
        theta: f64,
        /// The reference tangent (unit), transported from the last state.
        t_ref: Vector3<f64>,
        /// The reference director (unit, perpendicular to `t_ref`) that theta is
        /// measured from.
        u_ref: Vector3<f64>,
    },
    /// Rigid body: variables (w1, w2, w3, beta), w in the body basis `basis`
    /// (columns), evaluated at w = 0, beta = 0; `frame` is the rod's frame on the
    /// body at w = 0, beta = 0 (columns d1, d2, d3).
    Body {
        /// The body's axes b_1, b_2, b_3 (columns, global components), the axes of
        /// the rotation vector w.
        basis: Matrix3<f64>,
        /// The rod's frame on the body (columns d1, d2, d3) at w = 0, beta = 0.
        frame: Matrix3<f64>,
        /// Whether the rod turns about the body's b_2 by the pin angle beta (the
        /// fourth variable); if not, the fourth variable is absent (zero derivatives).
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

    /// The frame with its first (and, if `second`, second) derivatives in the four
    /// variables at their current values: in closed form (`FrameJet::edge`,
    /// `FrameJet::body`), or by forward differentiation of [`FrameData::frame`] for
    /// an edge whose reference has not been transported to it.
    pub fn jet(&self, second: bool) -> jet::FrameJet {
        let mut out = jet::FrameJet::zero();
        self.jet_into(&mut out, second);
        out
    }

    /// As [`FrameData::jet`], written into `out` (a reused buffer).
    pub fn jet_into(&self, out: &mut jet::FrameJet, second: bool) {
        let cols = |m: &Matrix3<f64>| -> [[f64; 3]; 3] {
            std::array::from_fn(|k| [m[(0, k)], m[(1, k)], m[(2, k)]])
        };
        let done = match self {
            FrameData::Edge {
                e,
                theta,
                t_ref,
                u_ref,
            } => jet::FrameJet::edge_into(
                out,
                &(*e).into(),
                *theta,
                &(*t_ref).into(),
                &(*u_ref).into(),
                second,
            ),
            FrameData::Body {
                basis,
                frame,
                pinned,
            } => {
                jet::FrameJet::body_into(out, &cols(basis), &cols(frame), *pinned, second);
                true
            }
        };
        if !done {
            let v = self.values();
            *out = if second {
                let x: [Dual2<4>; 4] = std::array::from_fn(|k| Dual2::var(v[k], k));
                jet::FrameJet::new(&self.frame(&x))
            } else {
                let x: [Dual1<4>; 4] = std::array::from_fn(|k| Dual1::var(v[k], k));
                jet::FrameJet::first_order(&self.frame(&x))
            };
        }
    }

    /// The frame (d1, d2, d3) at the current values (the columns of the material frame).
    pub fn current_frame(&self) -> [Vector3<f64>; 3] {
        let f = self.frame(&self.values());
        f.map(|d| Vector3::new(d.0[0], d.0[1], d.0[2]))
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

/// Strains (kappa1, kappa2, Omega) between two frames with Voronoi length l, in the
/// measure `measure` (`energy::measure`): by default the rotation vector w of the
/// relative rotation Q = A^T B (Q_ij = dA_i . dB_j, the rotation from frame A to
/// frame B in A's material axes, which are also its components in B's), divided by l:
///   w = theta/(2 sin theta) (Q32 - Q23, Q13 - Q31, Q21 - Q12),  cos theta = (tr Q - 1)/2.
/// For frames that turn with a constant Darboux vector u (d_i' = u x d_i) this is
/// exactly u = (kappa1, kappa2, Omega) whatever l, so cells of different lengths
/// (the half cells at joints and ends) agree on a helix. Valid for relative
/// rotations below pi per cell.
pub fn strains<T: Scalar>(
    fa: &[V3<T>; 3],
    fb: &[V3<T>; 3],
    l: f64,
    measure: StrainMeasure,
) -> [T; 3] {
    measure.strains(invariants(fa, fb), l)
}

/// One stencil: the two frame sources, Voronoi length, rest strains.
#[derive(Clone, Debug)]
pub struct StencilInput<'a> {
    /// Frame A, before the stencil along the rod (variables v_1..v_4).
    pub a: FrameData,
    /// Frame B, after it (variables v_5..v_8).
    pub b: FrameData,
    /// Voronoi length l of the cell: half of each adjacent edge, half an edge for
    /// a half cell at a body; the strains are w/l and the energy l W.
    pub l: f64,
    /// Rest strains (kappa1s, kappa2s, Omega_s) of the cell, per length (zero for
    /// Sadowsky ribbons).
    pub rest: [f64; 3],
    /// The density W of the cell's energy.
    pub material: &'a Material,
    /// Which discrete strains the cell uses (`energy::measure`).
    pub measure: StrainMeasure,
}

impl StencilInput<'_> {
    /// The eight local variables' values: side A then side B.
    pub fn values(&self) -> [f64; 8] {
        let (a, b) = (self.a.values(), self.b.values());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }

    /// The strains at the current values, from the frames' closed-form values (the
    /// same numbers the gradient and Hessian are evaluated at, so a state whose
    /// strains are taken as rest strains has exactly zero bending-twist gradient).
    pub fn current_strains(&self) -> [f64; 3] {
        let (ja, jb) = (self.a.jet(false), self.b.jet(false));
        self.measure.strains(jet::invariants(&ja, &jb).0, self.l)
    }

    /// E from the two frames' jets (their values).
    pub fn energy_from_jets(&self, ja: &jet::FrameJet, jb: &jet::FrameJet) -> f64 {
        self.energy_of_invariants(jet::invariants(ja, jb).0)
    }

    /// E = l W(strains): the stencil's energy as a function of its 8 variables.
    pub fn energy_of<T: Scalar>(&self, v: &[T; 8]) -> T {
        let fa = self.a.frame(&v[0..4]);
        let fb = self.b.frame(&v[4..8]);
        self.energy_from_frames(&fa, &fb)
    }

    fn energy_from_frames<T: Scalar>(&self, fa: &[V3<T>; 3], fb: &[V3<T>; 3]) -> T {
        self.energy_of_invariants(invariants(fa, fb))
    }

    /// E = l W as a function of the invariants u of Q = A^T B.
    fn energy_of_invariants<T: Scalar>(&self, u: [T; 4]) -> T {
        let [k1, k2, om] = self.measure.strains(u, self.l);
        self.material.density(k1, k2, om, &self.rest) * self.l
    }

    /// E with its gradient in the 8 variables, through the invariants (`energy::jet`).
    pub fn with_gradient(&self) -> Dual1<8> {
        self.gradient_from_jets(&self.a.jet(false), &self.b.jet(false))
    }

    /// As [`StencilInput::with_gradient`], from the two frames' jets (first order suffices).
    pub fn gradient_from_jets(&self, ja: &jet::FrameJet, jb: &jet::FrameJet) -> Dual1<8> {
        let (u, ju) = jet::invariants(ja, jb);
        let e = self.energy_of_invariants(std::array::from_fn(|k| Dual1::<4>::var(u[k], k)));
        jet::gradient(&e, &ju)
    }

    /// E with its gradient and Hessian in the 8 variables, through the invariants
    /// (`energy::jet`): the same derivatives as `energy_of` on `Dual2<8>`.
    pub fn with_hessian(&self) -> Dual2<8> {
        self.hessian_from_jets(&self.a.jet(true), &self.b.jet(true))
    }

    /// As [`StencilInput::with_hessian`], from the two frames' jets (which may be shared
    /// between the two stencils of an edge).
    pub fn hessian_from_jets(&self, ja: &jet::FrameJet, jb: &jet::FrameJet) -> Dual2<8> {
        let (u, ju) = jet::invariants(ja, jb);
        let e = self.energy_of_invariants(std::array::from_fn(|k| Dual2::<4>::var(u[k], k)));
        jet::hessian(&e, &ju, ja, jb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::curves::frame_from;
    use crate::geometry::rotation::exp_map;
    use crate::testing::{derivative, frame_columns, SplitMix64};

    /// An edge frame whose reference is transported to the edge (t_ref = e/|e|, as
    /// at every evaluation of a state: closed-form jets) or comes from a nearby
    /// tangent (forward differentiation of the general formula).
    fn edge_with(
        e: Vector3<f64>,
        theta: f64,
        rng: &mut SplitMix64,
        transported: bool,
    ) -> FrameData {
        let t_ref = if transported {
            e.normalize()
        } else {
            (e.normalize() + rng.vector(0.05)).normalize()
        };
        // transported references of neighbouring edges are close (a random one could
        // make the relative rotation nearly pi, where its rotation vector is ill-conditioned)
        let hint = if transported {
            Vector3::new(0.3, -0.5, 0.8)
        } else {
            rng.vector(1.0)
        };
        let u_ref = frame_from(&t_ref, &hint).column(0).into();
        FrameData::Edge {
            e,
            theta,
            t_ref,
            u_ref,
        }
    }

    fn edge(e: Vector3<f64>, theta: f64, rng: &mut SplitMix64) -> FrameData {
        edge_with(e, theta, rng, false)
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

    /// Relative error of the production gradient (`with_gradient`) against central
    /// differences of the value, and of the production Hessian (`with_hessian`, through
    /// the invariants) against central differences of the full 8-variable AD gradient.
    fn check(inp: &StencilInput) -> (f64, f64) {
        let v0 = inp.values();
        let grad = inp.with_gradient().g;
        let hess = inp.with_hessian().h;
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

    /// Both strain measures, for the derivative tests.
    const MEASURES: [StrainMeasure; 2] = [StrainMeasure::Rotation, StrainMeasure::Bergou];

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
            (1e-7, 2.0, false), // almost aligned, strongly twisted
            (1.2, -2.9, true),  // rest far from the current state
            (0.7, 0.4, true),
        ];
        for measure in MEASURES {
            for &(bend, twist, far) in cases {
                for k in 0..4 {
                    let l = rng.uniform(0.05, 0.3);
                    let ea = rng.vector(1.0).normalize() * l;
                    let axis = ea.cross(&rng.vector(1.0)).normalize();
                    let eb = exp_map(&(axis * bend)) * ea * rng.uniform(0.8, 1.2);
                    let transported = k % 2 == 0;
                    let a = edge_with(ea, rng.uniform(-1.0, 1.0), &mut rng, transported);
                    let b = edge_with(eb, rng.uniform(-1.0, 1.0) + twist, &mut rng, transported);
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
                        material: &m,
                        measure,
                    };
                    let (eg, eh) = check(&inp);
                    assert!(
                        eg < 1e-6 && eh < 1e-6,
                        "bend {bend} twist {twist}: gradient {eg:e}, Hessian {eh:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn body_edge_derivatives_match_finite_differences() {
        let mut rng = SplitMix64(11);
        let m = material();
        for measure in MEASURES {
            for (pinned, transported) in
                [(false, false), (true, false), (false, true), (true, true)]
            {
                for bend in [0.0, 0.4, 2.0] {
                    let l = 0.1;
                    let b = body(&mut rng, pinned, &Vector3::z());
                    let (t, d2) = match &b {
                        FrameData::Body { frame, .. } => (
                            Vector3::from(frame.column(2)),
                            Vector3::from(frame.column(1)),
                        ),
                        _ => unreachable!(),
                    };
                    let axis = t.cross(&rng.vector(1.0)).normalize();
                    let e = exp_map(&(axis * bend)) * t * l;
                    let ed = if transported {
                        // the reference transported along with the body's frame
                        FrameData::Edge {
                            e,
                            theta: rng.uniform(-1.0, 1.0),
                            t_ref: e.normalize(),
                            u_ref: frame_from(&e, &d2).column(0).into(),
                        }
                    } else {
                        edge(e, rng.uniform(-2.0, 2.0), &mut rng)
                    };
                    for (a, bb) in [(b.clone(), ed.clone()), (ed, b)] {
                        let inp = StencilInput {
                            a,
                            b: bb,
                            l: 0.5 * l,
                            rest: [1.0, -3.0, 2.0],
                            material: &m,
                            measure,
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
    }

    #[test]
    fn side_by_side_derivatives_equal_the_full_ones() {
        let mut rng = SplitMix64(11);
        let ribbon = Material::Sadowsky {
            b: 1.3,
            zeta: 0.2,
            b2: 50.0,
        };
        for measure in MEASURES {
            for (m, rest, pinned) in [
                (material(), [0.1, -0.2, 0.3], false),
                (material(), [0.1, -0.2, 0.3], true),
                (ribbon.clone(), [0.0; 3], false),
                (ribbon.clone(), [0.0; 3], true),
            ] {
                let ea = Vector3::new(0.3, 0.05, 0.02);
                let eb = Vector3::new(0.28, 0.09, -0.04);
                for (b_side, transported) in [
                    (edge(eb, 0.4, &mut rng), false),
                    (edge_with(eb, 0.4, &mut rng, true), true),
                    (body(&mut rng, pinned, &eb.normalize()), false),
                    (body(&mut rng, pinned, &eb.normalize()), true),
                ] {
                    let inp = StencilInput {
                        a: edge_with(ea, -0.2, &mut rng, transported),
                        b: b_side,
                        l: 0.3,
                        rest,
                        material: &m,
                        measure,
                    };
                    let v = inp.values();
                    let full1 = inp.energy_of(&std::array::from_fn::<Dual1<8>, 8, _>(|k| {
                        Dual1::var(v[k], k)
                    }));
                    let full2 = inp.energy_of(&std::array::from_fn::<Dual2<8>, 8, _>(|k| {
                        Dual2::var(v[k], k)
                    }));
                    let (g, h) = (inp.with_gradient(), inp.with_hessian());
                    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
                    assert!(close(g.v, full1.v) && close(h.v, full2.v));
                    for i in 0..8 {
                        assert!(close(g.g[i], full1.g[i]) && close(h.g[i], full2.g[i]));
                        for j in 0..8 {
                            assert!(close(h.h[i][j], full2.h[i][j]), "{i} {j}");
                        }
                    }
                }
            }
        }
    }

    /// The closed-form frame jets equal forward differentiation of the frame formula.
    #[test]
    fn closed_form_frame_jets_equal_forward_differentiation() {
        let mut rng = SplitMix64(5);
        let close = |a: &jet::FrameJet, b: &jet::FrameJet, what: &str| {
            for i in 0..3 {
                for c in 0..3 {
                    assert!((a.d[i][c] - b.d[i][c]).abs() < 1e-12, "{what} d");
                    for k in 0..4 {
                        let s = 1.0 + b.g[i][k][c].abs();
                        assert!((a.g[i][k][c] - b.g[i][k][c]).abs() < 1e-11 * s, "{what} g");
                        for l in 0..4 {
                            let s = 1.0 + b.h[i][k][l][c].abs();
                            assert!(
                                (a.h[i][k][l][c] - b.h[i][k][l][c]).abs() < 1e-10 * s,
                                "{what} h {i} {k} {l} {c}: {} vs {}",
                                a.h[i][k][l][c],
                                b.h[i][k][l][c]
                            );
                        }
                    }
                }
            }
        };
        let ad = |f: &FrameData| {
            let v = f.values();
            let x: [Dual2<4>; 4] = std::array::from_fn(|k| Dual2::var(v[k], k));
            jet::FrameJet::new(&f.frame(&x))
        };
        for _ in 0..20 {
            // an edge whose reference has been transported to it
            let e = rng.vector(1.0) * rng.uniform(0.05, 2.0);
            let t_ref = e.normalize();
            let u_ref: Vector3<f64> = frame_from(&t_ref, &rng.vector(1.0)).column(0).into();
            let f = FrameData::Edge {
                e,
                theta: rng.uniform(-3.0, 3.0),
                t_ref,
                u_ref,
            };
            close(&f.jet(true), &ad(&f), "edge");
            for pinned in [false, true] {
                let axis = rng.vector(1.0).normalize();
                let b = body(&mut rng, pinned, &axis);
                close(&b.jet(true), &ad(&b), "body");
            }
        }
        // a reference that is not at the edge: forward differentiation
        let f = edge(Vector3::new(0.3, 0.1, -0.2), 0.4, &mut rng);
        close(&f.jet(true), &ad(&f), "untransported edge");
    }

    #[test]
    fn strains_follow_the_paper_signs() {
        // a frame turning about d1 by a small angle a over length l: d2' = a/l d3, so kappa1 = a/l
        let l = 0.01;
        let a = 1e-3;
        let fa = Matrix3::identity();
        let rot = |w: Vector3<f64>| exp_map(&w) * fa;
        let k = strains(
            &frame_columns(&fa),
            &frame_columns(&rot(Vector3::new(a, 0.0, 0.0))),
            l,
            StrainMeasure::Rotation,
        );
        // rotating about d1 by +a sends d2 towards +d3: d2'.d3 = a/l
        assert!(
            (k[0] - a / l).abs() < 1e-12 * a / l && k[1].abs() < 1e-12 && k[2].abs() < 1e-9,
            "{k:?}"
        );
        // about d2 by +a sends d3 towards +d1: kappa2 = d3'.d1 = a/l
        let k = strains(
            &frame_columns(&fa),
            &frame_columns(&rot(Vector3::new(0.0, a, 0.0))),
            l,
            StrainMeasure::Rotation,
        );
        assert!(
            (k[1] - a / l).abs() < 1e-12 * a / l && k[0].abs() < 1e-12,
            "{k:?}"
        );
        // about d3 by +a sends d1 towards +d2: Omega = d1'.d2 = a/l
        let k = strains(
            &frame_columns(&fa),
            &frame_columns(&rot(Vector3::new(0.0, 0.0, a))),
            l,
            StrainMeasure::Rotation,
        );
        assert!((k[2] - a / l).abs() < 1e-12 && k[0].abs() < 1e-12, "{k:?}");
        // any rotation, also a large one and from a turned frame: the strains are
        // exactly its rotation vector in A's axes over l (both branches of theta/sin theta)
        let base = exp_map(&Vector3::new(0.4, -1.1, 0.7));
        for w in [
            Vector3::new(0.3, -0.2, 0.5),
            Vector3::new(1e-3, 2e-3, -1e-3),
            Vector3::new(-1.5, 0.9, 1.2),
        ] {
            let fb = base * exp_map(&w);
            let k = strains(
                &frame_columns(&base),
                &frame_columns(&fb),
                l,
                StrainMeasure::Rotation,
            );
            for i in 0..3 {
                assert!(
                    (k[i] - w[i] / l).abs() < 1e-12 * w.norm() / l,
                    "{k:?} vs {w:?}"
                );
            }
        }
    }
}
