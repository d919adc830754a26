//! Energy densities per unit length W(kappa1, kappa2, Omega) of the material models.
//!
//! Kirchhoff (paper Eq. 19-20): W = 1/2 [B1 (k1 - k1s)^2 + B2 (k2 - k2s)^2 + B3 (O - Os)^2],
//! with kappa1 = d2'.d3, kappa2 = d3'.d1, Omega = d1'.d2.

use crate::energy::scalar::Scalar;

#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Kirchhoff { b1: f64, b2: f64, b3: f64 },
}

impl Material {
    /// Energy density at strains (k1, k2, om) with rest strains `rest`.
    #[inline]
    pub fn density<T: Scalar>(&self, k1: T, k2: T, om: T, rest: &[f64; 3]) -> T {
        match *self {
            Material::Kirchhoff { b1, b2, b3 } => {
                let (a, b, c) = (k1 - rest[0], k2 - rest[1], om - rest[2]);
                (a * a * b1 + b * b * b2 + c * c * b3) * 0.5
            }
        }
    }

    /// The largest stiffness of the model (sets the constraint penalty of the KKT system).
    pub fn max_stiffness(&self) -> f64 {
        match *self {
            Material::Kirchhoff { b1, b2, b3 } => b1.max(b2).max(b3),
        }
    }

    /// The stiffness used to scale forces and moments (B1 for Kirchhoff rods).
    pub fn reference_stiffness(&self) -> f64 {
        match *self {
            Material::Kirchhoff { b1, .. } => b1,
        }
    }
}
