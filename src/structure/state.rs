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

/// The configuration of a [`Structure`] at one value of the continuation parameter: point
/// positions, edge frames (a reference carried by parallel transport plus the material angle), body
/// frames and pin angles, and the constraints' multipliers. Indexed like the structure's points,
/// edges, bodies and constraints.
#[derive(Clone, Debug)]
pub struct State {
    /// The continuation parameter, 0 to 1: prescribed coordinates are base + lambda delta, loads
    /// lambda F, body rotations lambda times their `rotate`.
    pub lambda: f64,
    /// Position of each point, in world axes.
    pub x: Vec<Vector3<f64>>,
    /// Material angle of each edge about its tangent: the material d1 is the reference `u_ref`
    /// turned by theta, d1 = u cos theta + (t x u) sin theta, d3 = t and d2 = d3 x d1.
    pub theta: Vec<f64>,
    /// Unit tangent of each edge at which its reference was last transported (d3 of the reference
    /// frame: the current tangent after `transport_references`).
    pub t_ref: Vec<Vector3<f64>>,
    /// Reference d1 of each edge, a unit vector normal to `t_ref`, carried from tangent to tangent
    /// by parallel transport in time.
    pub u_ref: Vec<Vector3<f64>>,
    /// Frame F of each body in world axes, columns (d1, d2, d3); the body's rotation unknowns are
    /// increments about these axes (`apply` turns F by exp(w) with w = F dw).
    pub body_frames: Vec<Matrix3<f64>>,
    /// Pin angle beta of each body (accumulated; 0 initially): a pinned side's frame is F R(d2,
    /// beta) attach.
    pub pin_angles: Vec<f64>,
    /// Lagrange multiplier mu_j of each constraint (order of `Structure::constraints`): grad Pi +
    /// A^T mu = 0 at equilibrium. For an inextensibility constraint (dc/dx_head = e/l) mu is the
    /// edge's axial force, positive in tension.
    pub multipliers: Vec<f64>,
    /// The memory of each energy term that keeps one (`EnergyTerm::advance`, order of
    /// `Structure::terms`; shorter, or an entry empty, until the term's first update).
    pub term_memory: Vec<Vec<f64>>,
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
                pin_of,
            } => {
                let f = self.body_frames[*body];
                let frame = if *pinned {
                    f * Rotation3::from_axis_angle(&Vector3::y_axis(), self.pin_angles[*pin_of])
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

    /// The input of stencil i's energy: the frame data of its two sides (`frame_data`; across a
    /// closed rod's seam side B turned about its d3 by the ramped twist), its Voronoi length, rest
    /// strains and the material.
    pub fn stencil_input<'a>(&self, s: &'a Structure, i: usize) -> StencilInput<'a> {
        let st = &s.stencils[i];
        let mut b = self.frame_data(s, &st.b);
        if let Some((angle, stage)) = st.seam_twist {
            // across a closed rod's seam: side B turned about its own d3
            let a = angle * s.ramp(stage, self.lambda);
            match &mut b {
                FrameData::Edge { theta, .. } => *theta += a,
                FrameData::Body { frame, .. } => {
                    *frame *= *Rotation3::from_axis_angle(&Vector3::z_axis(), a).matrix()
                }
            }
        }
        StencilInput {
            a: self.frame_data(s, &st.a),
            b,
            l: st.length,
            rest: st.rest,
            material: s.stencil_material(i),
            measure: s.strain_measure,
        }
    }

    /// The local variables of energy term i (`Structure::terms`): the values of its
    /// DOFs, then four per frame it depends on; and the data of those frames.
    pub fn term_variables(&self, s: &Structure, i: usize) -> (Vec<f64>, Vec<FrameData>) {
        let t = &s.terms[i];
        let frames: Vec<FrameData> = t.frames().iter().map(|f| self.frame_data(s, f)).collect();
        let mut q: Vec<f64> = t.dofs().iter().map(|&d| self.q(s, d)).collect();
        for f in &frames {
            q.extend(f.values());
        }
        (q, frames)
    }

    /// The memory of energy term i (empty before its first update).
    pub fn term_memory(&self, i: usize) -> &[f64] {
        self.term_memory.get(i).map_or(&[], |m| &m[..])
    }

    /// Update the memory of every term that keeps one, at this state.
    pub fn advance_terms(&mut self, s: &Structure) {
        if !s.terms.iter().any(|t| t.remembers()) {
            return;
        }
        self.term_memory.resize(s.terms.len(), vec![]);
        for (i, t) in s.terms.iter().enumerate() {
            if !t.remembers() {
                continue;
            }
            let (q, frames) = self.term_variables(s, i);
            let old = std::mem::take(&mut self.term_memory[i]);
            let mut next = old.clone();
            let input = crate::energy::term::TermInput {
                q: &q,
                frames: &frames,
                memory: &old,
                lambda: s.ramp(t.stage(), self.lambda),
            };
            t.advance(&input, &mut next);
            self.term_memory[i] = next;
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
        n.advance_terms(s);
        n
    }

    /// Transport every edge's reference frame to its current tangent.
    pub fn transport_references(&mut self, s: &Structure) {
        for (e, ed) in s.edges.iter().enumerate() {
            if s.frozen_reference[e] {
                continue;
            }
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
            self.x[p.dof / 3][p.dof % 3] = p.base + s.ramp(p.stage, lambda) * p.delta;
        }
        for (b, body) in s.bodies.iter().enumerate() {
            if body.rotate.norm() > 0.0 {
                let turn = s.ramp(body.stage, lambda) - s.ramp(body.stage, self.lambda);
                let r = exp_map(&(body.rotate * turn));
                self.body_frames[b] = orthonormalize(&(r * self.body_frames[b]));
            }
        }
        self.lambda = lambda;
        self.transport_references(s);
        self.advance_terms(s);
    }
}
