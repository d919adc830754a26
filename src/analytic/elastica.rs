//! The clamped-clamped Euler elastica (first mode): with k the elliptic modulus,
//!   P L^2 / B = 16 K(k)^2,   Delta / L = 2 (1 - E(k)/K(k)),
//! K, E the complete elliptic integrals of the first and second kind, computed
//! by the arithmetic-geometric mean.

/// (K(k), E(k)) for modulus k in [0, 1).
pub fn elliptic_ke(k: f64) -> (f64, f64) {
    let mut a = 1.0;
    let mut g = (1.0 - k * k).sqrt();
    let mut c = k;
    let mut sum = 0.5 * c * c;
    let mut pow = 0.5;
    for _ in 0..60 {
        let an = 0.5 * (a + g);
        let gn = (a * g).sqrt();
        c = 0.5 * (a - g);
        pow *= 2.0;
        sum += pow * c * c;
        a = an;
        g = gn;
        if c.abs() < 1e-17 {
            break;
        }
    }
    let kk = std::f64::consts::PI / (2.0 * a);
    (kk, kk * (1.0 - sum))
}

/// Delta/L of the clamped-clamped elastica at modulus k.
pub fn shortening(k: f64) -> f64 {
    let (kk, ee) = elliptic_ke(k);
    2.0 * (1.0 - ee / kk)
}

/// The modulus k with shortening(k) = delta (bisection).
pub fn modulus_for_shortening(delta: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-15);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shortening(mid) < delta {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// P L^2 / B at end shortening Delta/L = delta.
pub fn force_for_shortening(delta: f64) -> f64 {
    let (kk, _) = elliptic_ke(modulus_for_shortening(delta));
    16.0 * kk * kk
}

/// E L / B of the clamped-clamped elastica at end shortening Delta/L = delta:
/// with the first integral (B/2) theta'^2 = P (cos theta - cos theta0) and
/// cos theta0 = 1 - 2 k^2, E = P integral (cos theta - cos theta0) ds =
/// P L (2 k^2 - delta).
pub fn energy_for_shortening(delta: f64) -> f64 {
    let k = modulus_for_shortening(delta);
    force_for_shortening(delta) * (2.0 * k * k - delta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The energy is the work of the end force: E(delta) = integral of P from 0
    /// (Simpson's rule on 200 intervals).
    #[test]
    fn energy_is_the_work_of_the_force() {
        let delta = 0.2;
        let n = 200;
        let h = delta / n as f64;
        let work: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * force_for_shortening(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        assert!(
            (energy_for_shortening(delta) / work - 1.0).abs() < 1e-8,
            "{work}"
        );
    }
    #[test]
    fn elliptic_integrals_known_values() {
        let (k, e) = elliptic_ke(0.0);
        assert!(
            (k - std::f64::consts::FRAC_PI_2).abs() < 1e-15
                && (e - std::f64::consts::FRAC_PI_2).abs() < 1e-15
        );
        // K(1/sqrt 2) = Gamma(1/4)^2 / (4 sqrt(pi)) = 1.854074677301372
        let (k, e) = elliptic_ke(std::f64::consts::FRAC_1_SQRT_2);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13);
        assert!((e - 1.350_643_881_047_675_5).abs() < 1e-13);
        // small shortening: P -> 4 pi^2 (Euler load of the clamped rod)
        assert!(
            (force_for_shortening(1e-8) / (4.0 * std::f64::consts::PI.powi(2)) - 1.0).abs() < 1e-6
        );
    }
}
