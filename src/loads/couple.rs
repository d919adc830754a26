//! The dead couple: a moment M (world axes) acting on a material or body
//! frame, ramped by lambda, with the potential
//!
//!   V = -lambda M . psi,   psi = the rotation vector of R = F F0^T,
//!
//! F the frame now (columns d1, d2, d3), F0 the same frame at lambda = 0, and
//! psi continued along the path (`geometry::rotation::continued_rotation_vector`:
//! its quaternion's sign is carried from the last state, the term's memory), so
//! that |psi| runs on past pi. The work conjugate of psi is the moment: for
//! rotations about a fixed axis n (pure bending, a shaft in torsion) psi = phi n
//! and dV = -lambda M . n dphi, exactly the work of a dead couple, whatever the
//! direction of M. For general 3D rotations the rotation vector is not
//! additive: a small spatial rotation omega of the frame changes psi by
//! J^-1(psi) omega (J the left Jacobian of SO(3), J^-1 n = n for n along psi),
//! so V is the potential of the moment J^-T(psi) M = M + (psi x M)/2 +
//! O(|psi|^2 |M|): the dead moment to first order in the rotation and in
//! every rotation about a fixed axis, and otherwise a conservative couple
//! that turns with the frame by half its rotation (a dead moment has no
//! potential in 3D). V is singular at |psi| = 2 pi (the frame back at its
//! initial orientation, the axis of psi undefined).
//!
//! At a rod's free end the couple acts on the end edge's material frame (for
//! pure bending every cell then carries exactly M); at a body (a support, a
//! joint, or the body the build places at an interior couple's node) on the
//! rod's frame there.

use crate::energy::scalar::{Dual1, Dual2, Scalar};
use crate::energy::stencil::{FrameData, FrameSource};
use crate::energy::term::{EnergyTerm, TermInput, TermKind};
use crate::geometry::rotation::{continued_rotation_vector, quaternion};
use crate::geometry::vec3::V3;
use nalgebra::{Matrix3, Vector3};

/// A dead couple on one frame (a term of four local variables: the frame's).
#[derive(Clone, Debug)]
pub struct Couple {
    frame: [FrameSource; 1],
    /// F0, the frame at lambda = 0 (columns d1, d2, d3).
    initial: Matrix3<f64>,
    /// M at the end of its ramp, world axes.
    moment: Vector3<f64>,
    /// The load stage that ramps it.
    stage: usize,
}

/// The quaternion of the identity, the memory before the first update.
const IDENTITY: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

impl Couple {
    /// The couple `moment` (world axes, at the end of the ramp of `stage`) on
    /// the frame `frame`, whose orientation at lambda = 0 is `initial`.
    pub fn new(
        frame: FrameSource,
        initial: Matrix3<f64>,
        moment: Vector3<f64>,
        stage: usize,
    ) -> Self {
        Couple {
            frame: [frame],
            initial,
            moment,
            stage,
        }
    }

    /// R = F F0^T at the local variables v (entries r[i][j]).
    fn rotation<T: Scalar>(&self, frame: &FrameData, v: &[T]) -> [[T; 3]; 3] {
        let f = frame.frame(v);
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                (0..3).fold(T::cst(0.0), |acc, k| acc + f[k].0[i] * self.initial[(j, k)])
            })
        })
    }

    /// The rotation vector psi at v, continued from the memory's quaternion.
    pub fn rotation_vector<T: Scalar>(&self, frame: &FrameData, v: &[T], memory: &[f64]) -> V3<T> {
        let reference: [f64; 4] = memory.try_into().unwrap_or(IDENTITY);
        continued_rotation_vector(&self.rotation(frame, v), &reference)
    }

    fn potential<T: Scalar>(&self, input: &TermInput, v: &[T]) -> T {
        let psi = self.rotation_vector(&input.frames[0], v, input.memory);
        let m = V3::<T>::cst(&(self.moment * input.lambda));
        -m.dot(&psi)
    }
}

impl EnergyTerm for Couple {
    fn dofs(&self) -> &[usize] {
        &[]
    }

    fn frames(&self) -> &[FrameSource] {
        &self.frame
    }

    fn kind(&self) -> TermKind {
        TermKind::Load
    }

    fn stage(&self) -> usize {
        self.stage
    }

    fn remembers(&self) -> bool {
        true
    }

    /// The quaternion of R now, with the sign of the last one.
    fn advance(&self, input: &TermInput, memory: &mut Vec<f64>) {
        let reference: [f64; 4] = input.memory.try_into().unwrap_or(IDENTITY);
        let r = self.rotation::<f64>(&input.frames[0], &input.q[..4]);
        let pivot = (0..4)
            .max_by(|&a, &b| {
                let diag = |k: usize| match k {
                    0 => r[0][0] + r[1][1] + r[2][2],
                    k => 2.0 * r[k - 1][k - 1] - (r[0][0] + r[1][1] + r[2][2]),
                };
                diag(a).total_cmp(&diag(b))
            })
            .unwrap_or(0);
        let mut q = quaternion(&r, pivot);
        if q.iter().zip(&reference).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            q = q.map(|c| -c);
        }
        *memory = q.to_vec();
    }

    fn evaluate(
        &self,
        input: &TermInput,
        grad: Option<&mut [f64]>,
        hess: Option<&mut [f64]>,
    ) -> f64 {
        let q = &input.q[..4];
        match (grad, hess) {
            (Some(g), Some(h)) => {
                let v: [Dual2<4>; 4] = std::array::from_fn(|k| Dual2::var(q[k], k));
                let r = self.potential(input, &v);
                g.copy_from_slice(&r.g);
                for i in 0..4 {
                    h[4 * i..4 * i + 4].copy_from_slice(&r.h[i]);
                }
                r.v
            }
            (Some(g), None) => {
                let v: [Dual1<4>; 4] = std::array::from_fn(|k| Dual1::var(q[k], k));
                let r = self.potential(input, &v);
                g.copy_from_slice(&r.g);
                r.v
            }
            _ => self.potential(input, q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::term::{evaluate_all, finite_difference_error};
    use crate::geometry::curves::frame_from;
    use crate::geometry::rotation::exp_map;
    use crate::testing::SplitMix64;

    /// The memory after advancing along rotations exp(t w) F0, t = 0..1 in `n` steps.
    fn advanced(c: &Couple, f0: &Matrix3<f64>, w: &Vector3<f64>, n: usize) -> Vec<f64> {
        let mut memory = vec![];
        for k in 0..=n {
            let f = exp_map(&(w * (k as f64 / n as f64))) * f0;
            let data = FrameData::Body {
                basis: f,
                frame: f,
                pinned: false,
            };
            let input = TermInput {
                q: &[0.0; 4],
                frames: std::slice::from_ref(&data),
                memory: &memory.clone(),
                lambda: 1.0,
            };
            c.advance(&input, &mut memory);
        }
        memory
    }

    /// psi continued along a rotation about a fixed axis is phi n up to 0.95 of
    /// 2 pi (past pi, where the principal rotation vector flips to -(2 pi - phi) n),
    /// so V = -M . n phi.
    #[test]
    fn continued_rotation_vector_runs_past_pi() {
        let f0 = frame_from(&Vector3::new(0.3, -0.2, 1.0), &Vector3::new(0.0, 1.0, 0.2));
        let n = Vector3::new(1.0, 2.0, -0.5).normalize();
        let m = Vector3::new(0.7, -0.1, 0.4);
        let c = Couple::new(FrameSource::Edge(0), f0, m, 0);
        for phi in [0.1, 2.0, 3.1, 3.2, 4.5, 0.95 * std::f64::consts::TAU] {
            let w = n * phi;
            let memory = advanced(&c, &f0, &w, 40);
            let f = exp_map(&w) * f0;
            let data = FrameData::Body {
                basis: f,
                frame: f,
                pinned: false,
            };
            let psi = c.rotation_vector(&data, &[0.0; 4], &memory).value();
            assert!((psi - w).norm() <= 1e-12 * phi, "phi {phi}: psi {psi:?}");
            let input = TermInput {
                q: &[0.0; 4],
                frames: std::slice::from_ref(&data),
                memory: &memory,
                lambda: 0.5,
            };
            let (v, _, _) = evaluate_all(&c, &input);
            assert!((v + 0.5 * m.dot(&w)).abs() <= 1e-12, "{v}");
        }
    }

    /// Gradient and Hessian of V in the four variables of an edge frame and of a
    /// body frame against central differences, at rotations below and past pi
    /// and near the identity (the series branch).
    #[test]
    fn couple_derivatives_match_finite_differences() {
        let mut rng = SplitMix64(17);
        for case in 0..12 {
            let f0 = frame_from(&rng.vector(1.0), &rng.vector(1.0));
            let axis = rng.vector(1.0).normalize();
            let phi = [1e-5, 0.4, 2.5, 3.3, 5.0, 5.9][case % 6];
            let w = axis * phi;
            let m = rng.vector(1.0);
            let c = Couple::new(FrameSource::Edge(0), f0, m, 0);
            let memory = advanced(&c, &f0, &w, 30);
            let f = exp_map(&w) * f0;
            let data = if case < 6 {
                // an edge whose reference is the current frame turned back by 0.3 rad
                let e = f.column(2) * 1.7;
                FrameData::Edge {
                    e,
                    theta: 0.3,
                    t_ref: f.column(2).into(),
                    u_ref: f.column(0) * 0.3f64.cos() - f.column(1) * 0.3f64.sin(),
                }
            } else {
                FrameData::Body {
                    basis: frame_from(&rng.vector(1.0), &rng.vector(1.0)),
                    frame: f,
                    pinned: true,
                }
            };
            let q = data.values();
            let input = TermInput {
                q: &q,
                frames: std::slice::from_ref(&data),
                memory: &memory,
                lambda: 0.8,
            };
            // the frame is the rotated one at these variables
            let fr = data.current_frame();
            assert!(
                (Matrix3::from_columns(&fr) - f).norm() <= 1e-12,
                "case {case}"
            );
            let (eg, eh) = finite_difference_error(&c, &input, 1e-5);
            assert!(
                eg <= 1e-8 && eh <= 1e-6,
                "case {case} phi {phi}: {eg:e} {eh:e}"
            );
        }
    }
}
