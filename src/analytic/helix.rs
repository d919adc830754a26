//! Closed forms of the cylindrical deformation of an inextensible helix
//! (paper Sect. 2.3, 3.3, 3.4; Eq. 42/48/49 corrected, see [`force`] and
//! [`stress_free_force`]), in the paper's normalization:
//! h^ = h/L, kappa^ = L kappa, F^ = L^2 F/B per helix (B = B1 for rods, B for
//! ribbons), n turns, K3 = B3/B1. Signs as in the paper: kappa1 = -a/c^2 < 0,
//! Omega = +b/c^2 for a right-handed helix.

use std::f64::consts::PI;

/// Radius of the helix of height h^ (lengths in units of L): sqrt(1 - h^2)/(2 pi n).
pub fn radius(n: f64, h: f64) -> f64 {
    (1.0 - h * h).sqrt() / (2.0 * PI * n)
}

/// Eq. 47: (kappa1^, Omega^) of a right-handed helix of height h^.
pub fn strains(n: f64, h: f64) -> (f64, f64) {
    (-2.0 * PI * n * (1.0 - h * h).sqrt(), 2.0 * PI * n * h)
}

/// General rest curvature (corrected Eq. 42/48), right-handed:
/// F^ = 4 pi^2 n^2 (K3 - 1) h^ - 2 pi n K3 Omega_s^ - 2 pi n kappa_s^ h^/sqrt(1 - h^2).
pub fn force(n: f64, k3: f64, kappa_s: f64, omega_s: f64, h: f64) -> f64 {
    4.0 * PI * PI * n * n * (k3 - 1.0) * h
        - 2.0 * PI * n * k3 * omega_s
        - 2.0 * PI * n * kappa_s * h / (1.0 - h * h).sqrt()
}

/// Corrected Eq. 49: a helix stress-free at h0^,
/// F^ = 4 pi^2 n^2 [K3 (h^ - h0^) + h^ (sqrt((1 - h0^2)/(1 - h^2)) - 1)]:
/// [`force`] (the corrected Eq. 42/48) with the rest strains of the helix at h0^. The printed
/// Eq. 42, 48 and 49 have 4 (2/pi) n^2 where 4 pi^2 n^2 is meant, and the printed last term
/// of Eq. 42/48 has the wrong sign for the paper's own kappa_s^ <= 0 (as printed, the force
/// of a stress-free helix is not zero at h0).
pub fn stress_free_force(n: f64, k3: f64, h0: f64, h: f64) -> f64 {
    let (ks, os) = strains(n, h0);
    force(n, k3, ks, os, h)
}

/// Eq. 57: naturally straight rods, F^ = 4 (K3 - 1) pi^2 n^2 h^.
pub fn straight_force(n: f64, k3: f64, h: f64) -> f64 {
    force(n, k3, 0.0, 0.0, h)
}

/// Case 3 pair end moment (Eq. 35), the e_phi component of the sum of the two
/// end moments of a pair, in units of B1/L: 2 [(kappa1 - kappa_s) b/c + K3 (Omega - Omega_s) a/c].
pub fn pair_end_moment(n: f64, k3: f64, kappa_s: f64, omega_s: f64, h: f64) -> f64 {
    let (k1, om) = strains(n, h);
    let (a, b) = (radius(n, h), h / (2.0 * PI * n));
    let c = (a * a + b * b).sqrt();
    2.0 * ((k1 - kappa_s) * b / c + k3 * (om - omega_s) * a / c)
}

/// The Sadowsky ribbon in Case 3 (Eq. 59-61 on the cylindrical deformation, paper
/// Sect. 3.4; F^ per ribbon in units of B): F^ = 4 pi^2 n^2 h^/(1 - h^2)^2 for
/// h^ <= 1/sqrt(2) (|kappa1| >= |Omega|), 16 pi^2 n^2 h^ above; any zeta.
pub fn ribbon_force(n: f64, h: f64) -> f64 {
    if h <= std::f64::consts::FRAC_1_SQRT_2 {
        4.0 * PI * PI * n * n * h / (1.0 - h * h).powi(2)
    } else {
        16.0 * PI * PI * n * n * h
    }
}

/// Eq. 62: the constant internal moments (M1^, M3^) = L (M1, M3)/B of a ribbon
/// on the cylindrical state (right-handed signs), with zeta^ = zeta/B.
pub fn ribbon_moments(n: f64, zeta: f64, h: f64) -> (f64, f64) {
    let (k1, om) = strains(n, h);
    if k1.abs() < om.abs() {
        (2.0 * zeta * k1, 2.0 * om * (2.0 + zeta))
    } else {
        let mu = om / k1;
        (
            k1 * (1.0 - mu.powi(4) + 2.0 * zeta),
            2.0 * om * (1.0 + mu * mu + zeta),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_are_consistent() {
        // stress-free: zero force at h0, initial stiffness 4 pi^2 n^2 (K3 + h0^2/(1 - h0^2))
        let (n, k3, h0) = (1.0, 0.769, 0.64);
        assert!(stress_free_force(n, k3, h0, h0).abs() < 1e-12);
        let d = 1e-6;
        let slope = (stress_free_force(n, k3, h0, h0 + d) - stress_free_force(n, k3, h0, h0 - d))
            / (2.0 * d);
        let expect = 4.0 * PI * PI * (k3 + h0 * h0 / (1.0 - h0 * h0));
        assert!((slope - expect).abs() < 1e-6 * expect);
        // the general form reduces to the corrected Eq. 49 written out
        for (n, k3, h0, h) in [
            (1.0f64, 0.769f64, 0.64f64, 0.32f64),
            (2.0, 1.3, 0.3, 0.8),
            (1.5, 0.5, 0.01, 0.5),
        ] {
            let printed = 4.0
                * PI
                * PI
                * n
                * n
                * (k3 * (h - h0) + h * (((1.0 - h0 * h0) / (1.0 - h * h)).sqrt() - 1.0));
            assert!(
                (stress_free_force(n, k3, h0, h) - printed).abs() < 1e-12 * (1.0 + printed.abs())
            );
        }
        // the ribbon is continuous at the kink, value 8 sqrt(2) pi^2 n^2
        let hk = std::f64::consts::FRAC_1_SQRT_2;
        let v = 8.0 * 2f64.sqrt() * PI * PI;
        assert!((ribbon_force(1.0, hk) - v).abs() < 1e-9);
        assert!((ribbon_force(1.0, hk + 1e-12) - v).abs() < 1e-9);
        // the ribbon's M1 and M3 are continuous there too (W is C^1)
        let (a, b) = (
            ribbon_moments(1.0, 0.2, hk - 1e-9),
            ribbon_moments(1.0, 0.2, hk + 1e-9),
        );
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6);
        // naturally straight rods: F^ = dE^/dh^ of the energy per helix
        // E^ = (kappa1^2 + K3 Omega^2)/2 with Eq. 47's strains, by a central
        // difference (error O(d^2) ~ 1e-8 of F^); K3 = 1 is the plateau
        for (n, k3, h) in [
            (2.0f64, 1.3f64, 0.3f64),
            (1.0, 0.769, 0.64),
            (1.5, 1.0, 0.5),
        ] {
            let energy = |h: f64| {
                let (k1, om) = strains(n, h);
                0.5 * (k1 * k1 + k3 * om * om)
            };
            let d = 1e-5;
            let fd = (energy(h + d) - energy(h - d)) / (2.0 * d);
            let f = straight_force(n, k3, h);
            assert!((f - fd).abs() <= 1e-7 * (1.0 + fd.abs()), "{f} vs {fd}");
            if k3 == 1.0 {
                assert_eq!(f, 0.0);
            } else {
                assert!(f.abs() > 1.0);
            }
        }
    }
}
