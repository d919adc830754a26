//! The `torsion_locked` end condition: the material frame at the end node
//! does not turn about the tangent, with second-order accuracy in the edge
//! length.
//!
//! The end edge keeps its initial reference frame (never transported:
//! `Structure::frozen_reference`), so its reference is the minimal rotation
//! ("swing") of its initial frame onto its current tangent, and its material
//! angle theta is the twist of its frame relative to that swing. The end
//! node carries a frame of its own: the same swing, with no twist (held), and
//! the same d3 (so the bending rotations stay free). Between the edge's
//! frame (at h/2 from the end) and the node's runs a half cell of length
//! l/2, l the end edge's rest length, like the half cells at clamped ends
//! and joints: its strains are (0, 0, Omega) with Omega = -theta/(l/2) at the
//! rod's last end (edge to node) and +theta/(l/2) at its first end (node to
//! edge), and its energy is (l/2) W(0, 0, Omega). (Holding theta of the end
//! edge at zero instead puts the condition at h/2 from the end: an O(h) error
//! in the twist wherever the twist rate there is not zero; a uniformly twisted
//! rod then stores B3 alpha^2/(2 (L - h/2)).)

use crate::energy::model::Material;
use crate::energy::scalar::{Dual2, Scalar};
use crate::energy::term::{EnergyTerm, TermInput};

/// The half cell of twist between a torsion-locked end edge and its end node
/// (module doc): an elastic energy term on the edge's material angle.
#[derive(Clone, Debug)]
pub struct TwistLockCell {
    dof: [usize; 1],
    material: Material,
    /// l/2: the half cell's length.
    half: f64,
    /// -1 at the rod's last end, +1 at its first (the sign of Omega).
    sign: f64,
}

impl TwistLockCell {
    /// The half cell of the end edge whose angle is the full DOF `theta_dof`,
    /// of `material`, with rest length `length`; `at_end`: the rod's last end.
    pub fn new(theta_dof: usize, material: Material, length: f64, at_end: bool) -> Self {
        TwistLockCell {
            dof: [theta_dof],
            material,
            half: 0.5 * length,
            sign: if at_end { -1.0 } else { 1.0 },
        }
    }

    /// (l/2) W(0, 0, sign theta/(l/2)), with its derivatives in theta.
    fn energy(&self, theta: f64) -> Dual2<1> {
        let t = Dual2::<1>::var(theta, 0);
        let om = t * (self.sign / self.half);
        let zero = Dual2::<1>::cst(0.0);
        self.material.density(zero, zero, om, &[0.0; 3]) * self.half
    }
}

impl EnergyTerm for TwistLockCell {
    fn dofs(&self) -> &[usize] {
        &self.dof
    }

    fn evaluate(
        &self,
        input: &TermInput,
        grad: Option<&mut [f64]>,
        hess: Option<&mut [f64]>,
    ) -> f64 {
        let e = self.energy(input.q[0]);
        if let Some(g) = grad {
            g[0] = e.g[0];
        }
        if let Some(h) = hess {
            h[0] = e.h[0][0];
        }
        e.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::term::evaluate_all;
    use crate::testing::derivative;

    /// For a Kirchhoff rod the half cell stores B3 theta^2/l; its gradient and
    /// Hessian match central differences.
    #[test]
    fn the_half_cell_stores_b3_theta_squared_over_l() {
        let m = Material::Kirchhoff {
            b1: 1.0,
            b2: 1.3,
            b3: 0.77,
        };
        for at_end in [true, false] {
            let cell = TwistLockCell::new(0, m.clone(), 0.1, at_end);
            let at = |th: f64| {
                let q = [th];
                evaluate_all(
                    &cell,
                    &TermInput {
                        q: &q,
                        frames: &[],
                        memory: &[],
                        lambda: 1.0,
                    },
                )
            };
            let (v, g, h) = at(0.3);
            assert!((v - 0.77 * 0.09 / 0.1).abs() < 1e-14, "{v}");
            let fd = derivative(|t| at(0.3 + t).0, 1e-6);
            assert!((fd - g[0]).abs() < 1e-8, "{fd} vs {}", g[0]);
            let fd = derivative(|t| at(0.3 + t).1[0], 1e-6);
            assert!((fd - h[0]).abs() < 1e-8, "{fd} vs {}", h[0]);
        }
    }
}
