//! The discrete strain measure: which function of the relative rotation of two
//! frames gives the strains (kappa1, kappa2, Omega) of the cell between them.
//!
//! Both measures are functions of the four invariants u of Q = A^T B
//! (`energy::invariants`: u = (Q32 - Q23, Q13 - Q31, Q21 - Q12, tr Q)), so the
//! stencil's exact gradient and Hessian (`energy::jet`) serve both. With
//! Q = cos theta I + sin theta [n]x + (1 - cos theta) n n^T (a rotation by theta
//! about the unit axis n, in A's material axes), u = (2 sin theta n, 1 + 2 cos theta).
//!
//! [`StrainMeasure::Rotation`] (the default) is the rotation vector theta n per
//! length: exact for frames turning at a constant Darboux vector whatever the
//! cell length, so full cells and the half cells at joints and ends agree on a
//! helix, and bending and twist add up to the rotation angle (the K3 = 1
//! helix has zero force on every mesh).
//!
//! [`StrainMeasure::Bergou`] is the curvature binormal of Bergou et al.,
//! kb = 2 dA3 x dB3 / (1 + dA3 . dB3) (length 2 tan(phi/2), phi the turning angle
//! of the tangent), projected on the averaged directors, with the twist of the
//! parallel-transport frame (Bergou et al. 2010; the discretization of DisMech):
//!
//! ```text
//! kappa1 = kb . (dA1 + dB1)/2 / l,   kappa2 = kb . (dA2 + dB2)/2 / l,
//! Omega  = psi / l,   psi the angle from the transported dA1 to dB1 about dB3.
//! ```
//!
//! In the invariants, with d = (1 + tr Q)/2 = 1 + cos theta (so that
//! Q33 = cos theta + u3^2/(4 d) and Q11 + Q22 = d - u3^2/(4 d)):
//!
//! ```text
//! (kappa1, kappa2) = 4 d (u1, u2) / ((4 d^2 + u3^2) l),   Omega = 2 atan2(u3, 2 d) / l.
//! ```
//!
//! For bending without twist it gives |kappa| = 2 tan(phi/2)/l where the rotation
//! vector gives phi/l; for a pure twist both give psi/l. With a twist psi per
//! cell the averaged directors have length cos(psi/2), so Bergou's curvature is
//! low by about psi^2/8: an O(h^2) error that grows with the twist rate.
//!
//! Both converge at second order, with different constants (tests/strain_measures.rs,
//! BENCHMARKS.md "Strain measures").

use crate::energy::scalar::Scalar;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which discrete strains a cell uses (module doc). Scene key `mesh.strain_measure`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StrainMeasure {
    /// The rotation vector of the relative rotation, per length (default).
    #[default]
    Rotation,
    /// Bergou's curvature binormal on the averaged directors and parallel-transport twist.
    Bergou,
}

impl StrainMeasure {
    /// The strains (kappa1, kappa2, Omega) of a cell of length `l` from the
    /// invariants u of its relative rotation (module doc). Valid for relative
    /// rotations below pi per cell.
    pub fn strains<T: Scalar>(self, u: [T; 4], l: f64) -> [T; 3] {
        match self {
            StrainMeasure::Rotation => {
                let c = (u[3] - 1.0) * 0.5;
                let f = half_angle_ratio(c) / l;
                [u[0] * f, u[1] * f, u[2] * f]
            }
            StrainMeasure::Bergou => {
                // d = 1 + cos theta = (1 + tr Q)/2
                let d = (u[3] + 1.0) * 0.5;
                let f = d * 4.0 / ((d * d * 4.0 + u[2] * u[2]) * l);
                [u[0] * f, u[1] * f, u[2].atan2(d * 2.0) * (2.0 / l)]
            }
        }
    }
}

/// theta/(2 sin theta) as a smooth function of c = cos theta, theta in [0, pi):
/// near c = 1 by its series in x = 1 - c, theta/sin theta = sum_k a_k x^k with
/// a_k = 2^k (k!)^2/(2k+1)! (truncation error below 1e-19 for x < 1e-2, also in
/// the first two derivatives), else atan2(sin, cos)/sin.
fn half_angle_ratio<T: Scalar>(c: T) -> T {
    let x = T::cst(1.0) - c;
    if x.val() < 1e-2 {
        const A: [f64; 8] = [
            1.0,
            1.0 / 3.0,
            2.0 / 15.0,
            2.0 / 35.0,
            8.0 / 315.0,
            8.0 / 693.0,
            16.0 / 3003.0,
            16.0 / 6435.0,
        ];
        let mut p = T::cst(A[7]);
        for a in A[..7].iter().rev() {
            p = p * x + *a;
        }
        p * 0.5
    } else {
        let sin = (T::cst(1.0) - c * c).sqrt();
        sin.atan2(c) / sin * 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::invariants::invariants;
    use crate::geometry::rotation::exp_map;
    use crate::geometry::vec3::{transport, V3};
    use crate::testing::frame_columns;
    use nalgebra::{Matrix3, Vector3};

    /// The invariants of B = A R, R the rotation by the rotation vector `w` in A's axes.
    fn u_of(a: &Matrix3<f64>, w: Vector3<f64>) -> [f64; 4] {
        let b = a * exp_map(&w);
        invariants(&frame_columns(a), &frame_columns(&b))
    }

    fn some_frame() -> Matrix3<f64> {
        exp_map(&Vector3::new(0.3, -1.1, 0.7))
    }

    /// Bergou's measure for a pure bend by phi about d1: 2 tan(phi/2)/l (the
    /// rotation vector's phi/l is `stencil`'s test); for a pure twist psi
    /// about d3: psi/l.
    #[test]
    fn bergou_bends_and_twists_in_closed_form() {
        let (l, a) = (0.1, some_frame());
        for phi in [1e-4, 0.3, 1.2, 2.5] {
            let b = StrainMeasure::Bergou.strains(u_of(&a, Vector3::new(phi, 0.0, 0.0)), l);
            let tan = 2.0 * (0.5 * phi).tan() / l;
            assert!((b[0] - tan).abs() < 1e-12 * tan, "{b:?} {tan}");
            assert!(b[1].abs() + b[2].abs() < 1e-12, "{b:?}");
            let s = StrainMeasure::Bergou.strains(u_of(&a, Vector3::new(0.0, 0.0, phi)), l);
            assert!((s[2] - phi / l).abs() < 1e-12 * phi / l, "{s:?}");
            assert!(s[0].abs() + s[1].abs() < 1e-12, "{s:?}");
        }
    }

    /// Bergou's measure against its definition from the frames: the curvature
    /// binormal on the averaged directors, and the twist of the parallel
    /// transport of dA1 onto dB3, for general relative rotations.
    #[test]
    fn bergou_measure_is_the_curvature_binormal_and_transport_twist() {
        let l = 0.7;
        let a = some_frame();
        for w in [
            Vector3::new(0.2, -0.5, 0.9),
            Vector3::new(-1.3, 0.4, -0.2),
            Vector3::new(0.01, 0.02, -2.0),
            Vector3::new(1.9, 0.8, 1.1),
        ] {
            let b = a * exp_map(&w);
            let col = |m: &Matrix3<f64>, i: usize| m.column(i).into_owned();
            let (a1, a2, a3) = (col(&a, 0), col(&a, 1), col(&a, 2));
            let (b1, b2, b3) = (col(&b, 0), col(&b, 1), col(&b, 2));
            let kb = a3.cross(&b3) * (2.0 / (1.0 + a3.dot(&b3)));
            let k1 = kb.dot(&(a1 + b1)) * 0.5 / l;
            let k2 = kb.dot(&(a2 + b2)) * 0.5 / l;
            // dA1 transported from dA3 to dB3
            let v = |x: &Vector3<f64>| V3::cst(x);
            let p1: Vector3<f64> = transport(&v(&a3), &v(&b3), &v(&a1)).0.into();
            let psi = p1.cross(&b1).dot(&b3).atan2(p1.dot(&b1));
            let s = StrainMeasure::Bergou
                .strains(invariants(&frame_columns(&a), &frame_columns(&b)), l);
            for (got, want) in s.iter().zip([k1, k2, psi / l]) {
                assert!(
                    (got - want).abs() < 1e-12 * (1.0 + want.abs()),
                    "{s:?} {k1} {k2} {}",
                    psi / l
                );
            }
        }
    }
}
