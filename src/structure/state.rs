//! The configuration of a structure and its update by increments.
//!
//! Edge reference frames are kept by parallel transport in time: after every
//! update each edge's reference d1 is transported from its old tangent to its new
//! one (Bergou et al. 2010), so every evaluation happens at a transported reference
//! and the stencil's derivatives (which differentiate through this transport) are
//! those of the energy as a function of the unknowns. Body frames are rotated by
//! the exponential map of their rotation increments.

use super::{FrameSource, Structure};
use crate::energy::stencil::{FrameData, StencilInput};
use crate::geometry::curves::transport_f64;
use crate::geometry::rotation::{exp_map, orthonormalize};
use nalgebra::{Matrix3, Rotation3, Vector3};

#[derive(Clone, Debug)]
pub struct State {
    pub lambda: f64,
    pub x: Vec<Vector3<f64>>,
    pub theta: Vec<f64>,
    pub t_ref: Vec<Vector3<f64>>,
    pub u_ref: Vec<Vector3<f64>>,
    pub body_frames: Vec<Matrix3<f64>>,
    pub pin_angles: Vec<f64>,
    pub multipliers: Vec<f64>,
}

impl State {
    /// The frame source of one stencil side.
    pub fn frame_data(&self, s: &Structure, side: &FrameSource) -> FrameData {
        match side {
            FrameSource::Edge(e) => {
                let ed = &s.edges[*e];
                FrameData::Edge {
                    e: self.x[ed.head] - self.x[ed.tail],
                    theta: self.theta[*e],
                    t_ref: self.t_ref[*e],
                    u_ref: self.u_ref[*e],
                }
            }
            FrameSource::Body {
                body,
                attach,
                pinned,
            } => {
                let f = self.body_frames[*body];
                let frame = if *pinned {
                    f * Rotation3::from_axis_angle(&Vector3::y_axis(), self.pin_angles[*body])
                        .matrix()
                        * attach
                } else {
                    f * attach
                };
                FrameData::Body {
                    basis: f,
                    frame,
                    pinned: *pinned,
                }
            }
        }
    }

    pub fn stencil_input<'a>(&self, s: &'a Structure, i: usize) -> StencilInput<'a> {
        let st = &s.stencils[i];
        StencilInput {
            a: self.frame_data(s, &st.a),
            b: self.frame_data(s, &st.b),
            l: st.length,
            rest: st.rest,
            material: &s.material,
        }
    }

    /// Strains (kappa1, kappa2, Omega) of stencil i.
    pub fn strains(&self, s: &Structure, i: usize) -> [f64; 3] {
        self.stencil_input(s, i).current_strains()
    }

    /// Current value of a full DOF (body variables are increments: always 0).
    pub fn q(&self, s: &Structure, dof: usize) -> f64 {
        let np = s.dofs.n_points;
        if dof < 3 * np {
            self.x[dof / 3][dof % 3]
        } else if dof < 3 * np + s.dofs.n_edges {
            self.theta[dof - 3 * np]
        } else {
            0.0
        }
    }

    /// The state after adding the increment `dq` (full indexing).
    pub fn apply(&self, s: &Structure, dq: &[f64]) -> State {
        let d = &s.dofs;
        let mut n = self.clone();
        for p in 0..s.n_points {
            for k in 0..3 {
                n.x[p][k] += dq[d.pos(p, k)];
            }
        }
        for e in 0..s.edges.len() {
            n.theta[e] += dq[d.theta(e)];
        }
        for (b, f) in n.body_frames.iter_mut().enumerate() {
            let w = f.column(0) * dq[d.body(b, 0)]
                + f.column(1) * dq[d.body(b, 1)]
                + f.column(2) * dq[d.body(b, 2)];
            if w.norm() > 0.0 {
                *f = orthonormalize(&(exp_map(&w) * *f));
            }
            n.pin_angles[b] += dq[d.body(b, 3)];
        }
        n.transport_references(s);
        n
    }

    /// Transport every edge's reference frame to its current tangent.
    pub fn transport_references(&mut self, s: &Structure) {
        for (e, ed) in s.edges.iter().enumerate() {
            let t = (self.x[ed.head] - self.x[ed.tail]).normalize();
            let u = transport_f64(&self.t_ref[e], &t, &self.u_ref[e]);
            self.u_ref[e] = (u - t * t.dot(&u)).normalize();
            self.t_ref[e] = t;
        }
    }

    /// Move to continuation parameter `lambda`: prescribed coordinates take their
    /// values and body frames turn by (lambda - old lambda) times their `rotate`.
    pub fn set_lambda(&mut self, s: &Structure, lambda: f64) {
        for p in &s.prescribed {
            self.x[p.dof / 3][p.dof % 3] = p.base + lambda * p.delta;
        }
        for (b, body) in s.bodies.iter().enumerate() {
            if body.rotate.norm() > 0.0 {
                let r = exp_map(&(body.rotate * (lambda - self.lambda)));
                self.body_frames[b] = orthonormalize(&(r * self.body_frames[b]));
            }
        }
        self.lambda = lambda;
        self.transport_references(s);
    }
}
