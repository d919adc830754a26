//! Haringx's buckling criterion for a closely coiled helical spring in
//! compression (Haringx 1949; the form of Wahl's "Mechanical Springs"): with
//! D the coil diameter, H0 the free height, nu_e the end factor (0.5 for
//! clamped, laterally fixed ends) and E/G = 2 B1/B3 for a circular wire
//! (B1 = E I, B3 = G 2I), the spring buckles at the relative deflection
//!
//!   delta_c/H0 = C1 (1 - sqrt(1 - C2/(nu_e H0/D)^2)),
//!   C1 = E/(2 (E - G)),   C2 = 2 pi^2 (E - G)/(2 G + E),
//!
//! and never below H0/D = sqrt(C2)/nu_e (5.24 for B3/B1 = 0.769). The theory
//! is linear in the deflection and assumes a small pitch angle.

use std::f64::consts::PI;

/// The end factor of clamped, laterally fixed ends.
pub const CLAMPED_ENDS: f64 = 0.5;

/// C1 and C2 for the stiffness ratio k3 = B3/B1.
fn constants(k3: f64) -> (f64, f64) {
    let e_over_g = 2.0 / k3;
    (
        e_over_g / (2.0 * (e_over_g - 1.0)),
        2.0 * PI * PI * (e_over_g - 1.0) / (2.0 + e_over_g),
    )
}

/// The smallest H0/D at which a spring with end factor `nu_e` can buckle.
pub fn slenderness_limit(k3: f64, nu_e: f64) -> f64 {
    constants(k3).1.sqrt() / nu_e
}

/// The critical relative deflection delta_c/H0, or None below the limit.
pub fn critical_deflection(k3: f64, nu_e: f64, height_over_diameter: f64) -> Option<f64> {
    let (c1, c2) = constants(k3);
    let x = c2 / (nu_e * height_over_diameter).powi(2);
    (x <= 1.0).then(|| c1 * (1.0 - (1.0 - x).sqrt()))
}

/// H0/D of the paper's helix of length L = 1 with n turns at height h0:
/// radius sqrt(1 - h0^2)/(2 pi n).
pub fn height_over_diameter(n: f64, h0: f64) -> f64 {
    h0 / (2.0 * (1.0 - h0 * h0).sqrt() / (2.0 * PI * n))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limit 5.24 for nu = 0.3 (B3/B1 = 1/1.3) and clamped ends; at the
    /// limit the deflection is C1 = 0.8125.
    #[test]
    fn limit_and_deflection() {
        let k3 = 1.0 / 1.3;
        let limit = slenderness_limit(k3, CLAMPED_ENDS);
        assert!((limit - 5.2404).abs() < 1e-3, "{limit}");
        let at = critical_deflection(k3, CLAMPED_ENDS, limit).unwrap();
        assert!((at - 0.8125).abs() < 1e-9);
        assert!(critical_deflection(k3, CLAMPED_ENDS, 0.99 * limit).is_none());
        let (c1, c2) = constants(k3);
        assert!((c1 - 0.8125).abs() < 1e-12 && (c2 - 2.0 * PI * PI * 1.6 / 4.6).abs() < 1e-12);
        assert!((height_over_diameter(1.0, 0.64) - 2.6167).abs() < 1e-3);
    }
}
