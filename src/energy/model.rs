//! Energy densities per unit length W(kappa1, kappa2, Omega) of the material models,
//! with kappa1 = d2'.d3, kappa2 = d3'.d1, Omega = d1'.d2.
//!
//! Kirchhoff (paper Eq. 19-20): W = 1/2 [B1 (k1 - k1s)^2 + B2 (k2 - k2s)^2 + B3 (O - Os)^2].
//!
//! Sadowsky ribbon (paper Eq. 59-61, naturally straight), mu = O/k1:
//!   W = 2 B O^2                                   if |k1| <  |O|   (degenerate: no k1)
//!   W = B/2 k1^2 (1 + mu^2)^2 = B/2 (k1^2 + O^2)^2 / k1^2   if |k1| >= |O|
//!   W_zeta = W + zeta (k1^2 + O^2) + B2/2 k2^2
//! The branch is chosen on the values before mu is formed, so |mu| <= 1. W is C^1
//! across |k1| = |O| (both branches give 2 B O^2 and the same gradient there); its
//! second derivative jumps, from [[4B, -4B], [-4B, 8B]] (in (k1, O), mu = 1) to
//! [[0, 0], [0, 4B]]. At k1 = O = 0 W is homogeneous of degree 2 but not quadratic
//! (its second derivative along a ray ranges from B, along k1, to 4B, along O):
//! there the gradient is 0 and we define the Hessian as diag(B, 4B), the
//! directional second derivatives along the two axes (the quadratic B/2 k1^2 + 2 B O^2).
//! B2 penalizes in-plane bending of the narrow ribbon (effectively rigid).

use crate::energy::scalar::Scalar;

/// The material of every rod of a structure: which density W(kappa1, kappa2,
/// Omega) per unit length a cell's energy l W is made of (module doc).
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Kirchhoff rod, W = 1/2 [B1 (k1 - k1s)^2 + B2 (k2 - k2s)^2 + B3 (O - Os)^2]
    /// (paper Eq. 19-20), with the rest strains of each cell.
    Kirchhoff {
        /// Bending stiffness B1 about d1, conjugate to kappa1 = d2'.d3
        /// (force x length^2).
        b1: f64,
        /// Bending stiffness B2 about d2, conjugate to kappa2 = d3'.d1.
        b2: f64,
        /// Twisting stiffness B3, conjugate to Omega = d1'.d2 (K3 = B3/B1).
        b3: f64,
    },
    /// Sadowsky ribbon (paper Sect. 3.4, Eq. 59-61), naturally straight:
    /// W = 2 B O^2 if |k1| < |O|, else B/2 (k1^2 + O^2)^2/k1^2, plus
    /// zeta (k1^2 + O^2) + B2/2 k2^2.
    Sadowsky {
        /// The ribbon's bending stiffness B (force x length^2), which also
        /// normalizes its force, F^ = L^2 F/B per ribbon.
        b: f64,
        /// Regularization zeta (k1^2 + O^2) of the ribbon density (same units as
        /// B); 0 leaves the degenerate branch with flat directions.
        zeta: f64,
        /// Stiffness B2 of the in-plane bending kappa2 of the narrow ribbon
        /// (large: effectively rigid).
        b2: f64,
    },
}

impl Material {
    /// Energy density at strains (k1, k2, om) with rest strains `rest`
    /// (Sadowsky ribbons are naturally straight: `rest` is zero for them).
    #[inline]
    pub fn density<T: Scalar>(&self, k1: T, k2: T, om: T, rest: &[f64; 3]) -> T {
        match *self {
            Material::Kirchhoff { b1, b2, b3 } => {
                let (a, b, c) = (k1 - rest[0], k2 - rest[1], om - rest[2]);
                (a * a * b1 + b * b * b2 + c * c * b3) * 0.5
            }
            Material::Sadowsky { b, zeta, b2 } => {
                let (kv, ov) = (k1.val().abs(), om.val().abs());
                let q = k1 * k1 + om * om;
                let ribbon = if kv == 0.0 && ov == 0.0 {
                    (k1 * k1 * 0.5 + om * om * 2.0) * b
                } else if kv >= ov {
                    q * q / (k1 * k1) * (0.5 * b)
                } else {
                    om * om * (2.0 * b)
                };
                ribbon + q * zeta + k2 * k2 * (0.5 * b2)
            }
        }
    }

    /// Internal moments (M1, M2, M3) = dW/d(kappa1, kappa2, Omega), in the material frame.
    pub fn moments(&self, strains: [f64; 3], rest: &[f64; 3]) -> [f64; 3] {
        use crate::energy::scalar::Dual1;
        let v = |i: usize| Dual1::<3>::var(strains[i], i);
        let w = self.density(v(0), v(1), v(2), rest);
        w.g
    }

    /// The largest second derivative of the density (sets the constraint penalty
    /// of the KKT system).
    pub fn max_stiffness(&self) -> f64 {
        match *self {
            Material::Kirchhoff { b1, b2, b3 } => b1.max(b2).max(b3),
            Material::Sadowsky { b, zeta, b2 } => (8.0 * b + 2.0 * zeta).max(b2),
        }
    }

    /// The stiffness used to scale forces and moments (B1 for Kirchhoff rods, B for ribbons).
    pub fn reference_stiffness(&self) -> f64 {
        match *self {
            Material::Kirchhoff { b1, .. } => b1,
            Material::Sadowsky { b, .. } => b,
        }
    }

    /// Whether the density has flat directions (the unregularized Sadowsky energy,
    /// zeta = 0, does not depend on kappa1 where |kappa1| < |Omega|): Newton then
    /// needs a regularization that vanishes at convergence.
    pub fn is_degenerate(&self) -> bool {
        matches!(*self, Material::Sadowsky { zeta, .. } if zeta == 0.0)
    }

    /// Whether the density has regimes with a kink between them (Sadowsky:
    /// |kappa1| < |Omega| and |kappa1| >= |Omega|, where W is C^1 but its second
    /// derivative jumps): continuation bisects the steps that cross it.
    pub fn has_regimes(&self) -> bool {
        matches!(self, Material::Sadowsky { .. })
    }

    /// The regime of the Sadowsky density at given strains: true where
    /// |kappa1| < |Omega| (the degenerate branch). Always false for Kirchhoff rods.
    pub fn in_degenerate_branch(&self, strains: [f64; 3]) -> bool {
        self.has_regimes() && strains[0].abs() < strains[2].abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::scalar::Dual2;

    fn sadowsky(zeta: f64) -> Material {
        Material::Sadowsky {
            b: 1.3,
            zeta,
            b2: 7.0,
        }
    }

    /// Gradient and Hessian of W by Dual2 against central differences.
    fn check_at(m: &Material, x: [f64; 3]) {
        let rest = [0.0; 3];
        let v = |i: usize| Dual2::<3>::var(x[i], i);
        let w = m.density(v(0), v(1), v(2), &rest);
        let f = |y: [f64; 3]| m.density(y[0], y[1], y[2], &rest);
        let h = 1e-6 * (1.0 + x.iter().fold(0.0f64, |a, b| a.max(b.abs())));
        let grad_fd = |y: [f64; 3]| {
            let mut g = [0.0; 3];
            for i in 0..3 {
                let (mut p, mut q) = (y, y);
                p[i] += h;
                q[i] -= h;
                g[i] = (f(p) - f(q)) / (2.0 * h);
            }
            g
        };
        let g = grad_fd(x);
        for i in 0..3 {
            assert!(
                (w.g[i] - g[i]).abs() <= 1e-6 * (1.0 + g[i].abs()),
                "grad {i} at {x:?}"
            );
        }
        let mm = m.moments(x, &rest);
        assert_eq!(mm, w.g);
        for j in 0..3 {
            let (mut p, mut q) = (x, x);
            p[j] += h;
            q[j] -= h;
            let (gp, gq) = (grad_fd(p), grad_fd(q));
            for i in 0..3 {
                let fd = (gp[i] - gq[i]) / (2.0 * h);
                let an = w.h[i][j];
                assert!(
                    (an - fd).abs() <= 1e-4 * (1.0 + fd.abs()),
                    "hess {i}{j} at {x:?}: {an} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn sadowsky_derivatives_match_finite_differences_on_both_sides_of_the_kink() {
        for zeta in [0.0, 0.26] {
            let m = sadowsky(zeta);
            // |k1| > |O|, |k1| < |O|, both signs, and close to the boundary on each side
            for x in [
                [2.0, 0.3, 0.7],
                [-2.0, -0.1, 0.7],
                [0.5, 0.2, 1.9],
                [0.5, 0.0, -1.9],
                [1.0 + 1e-3, 0.1, 1.0],
                [1.0 - 1e-3, 0.1, -1.0],
            ] {
                check_at(&m, x);
            }
        }
    }

    #[test]
    fn sadowsky_is_c1_across_the_regime_boundary_and_matches_eq_62() {
        let m = sadowsky(0.0);
        let r = [0.0; 3];
        let (k, e) = (0.8, 1e-9);
        let a = m.moments([k + e, 0.0, k], &r);
        let b = m.moments([k - e, 0.0, k], &r);
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-7, "{a:?} {b:?}");
        }
        // Eq. 62: M1 = k1 [B (1 - mu^4) + 2 zeta], M3 = 2 O [B (1 + mu^2) + zeta] (|k1| > |O|);
        // M1 = 2 zeta k1, M3 = 2 O (2B + zeta) (|k1| < |O|)
        let (b0, z) = (1.3, 0.26);
        let m = sadowsky(z);
        let (k1, om) = (2.0, 0.7);
        let mu: f64 = om / k1;
        let got = m.moments([k1, 0.0, om], &r);
        assert!((got[0] - k1 * (b0 * (1.0 - mu.powi(4)) + 2.0 * z)).abs() < 1e-12);
        assert!((got[2] - 2.0 * om * (b0 * (1.0 + mu * mu) + z)).abs() < 1e-12);
        let (k1, om) = (0.5, 1.9);
        let got = m.moments([k1, 0.0, om], &r);
        assert!((got[0] - 2.0 * z * k1).abs() < 1e-12);
        assert!((got[2] - 2.0 * om * (2.0 * b0 + z)).abs() < 1e-12);
    }

    #[test]
    fn sadowsky_at_the_origin_has_the_documented_hessian() {
        let m = sadowsky(0.0);
        let v = |i: usize| Dual2::<3>::var(0.0, i);
        let w = m.density(v(0), v(1), v(2), &[0.0; 3]);
        assert_eq!(w.v, 0.0);
        assert_eq!(w.g, [0.0; 3]);
        assert_eq!((w.h[0][0], w.h[1][1], w.h[2][2]), (1.3, 7.0, 4.0 * 1.3));
        assert_eq!(w.h[0][2], 0.0);
    }
}
