//! Edge layers of a tubular assembly: how far from its ends the structure departs
//! from the cylindrical (Case 3) state at the same strain.
//!
//! With r_c the radius of the cylindrical solution at the height h (closed form,
//! [`crate::analytic::helix::radius`]), every node of every rod gives a sample
//! (z, delta) with delta = (r - r_c)/r_c, r its distance from the axis. delta
//! oscillates along the rods (the joints) and changes sign, so the measure works
//! with the envelope of |delta|: the samples whose |delta| is the largest within
//! +-w in z, each at its distance d = min(z, h - z) from the nearer end. w must be
//! below the spacing of the crests of |delta| (where the envelope decays, a crest's
//! neighbour nearer the end is larger): the report takes a quarter of the height
//! between successive crossings of a rod, h/(2 p n)/4.
//!
//! - The edge-layer length l is the distance from the nearer end beyond which the
//!   envelope stays below [`BULK_THRESHOLD`] (1%): the crossing between the last
//!   envelope point above it and the next, interpolated in log |delta|. When the
//!   envelope is above the threshold up to mid-height there is no bulk: l = h/2
//!   and `bulk` is false.
//! - The decay length is -1/s for the least-squares slope s of ln(envelope)
//!   against d over the envelope points with 1e-4 < envelope < 1e-1, when there are
//!   at least three of them and s < 0.

/// The deviation below which the structure counts as its bulk (1%).
pub const BULK_THRESHOLD: f64 = 0.01;

/// The range of the envelope used for the exponential fit.
pub const FIT_RANGE: (f64, f64) = (1e-4, 1e-1);

/// The measure of one state.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeLayer {
    /// l: the edge-layer length (h/2 when there is no bulk).
    pub length: f64,
    /// Whether the envelope falls below the threshold before mid-height.
    pub bulk: bool,
    /// The decay length of the envelope, where it can be fitted.
    pub decay_length: Option<f64>,
    /// The envelope: (d, |delta|), in increasing d.
    pub envelope: Vec<(f64, f64)>,
}

/// The samples (z, delta) of every node of `rods` (positions, the axis e3 through the
/// origin), delta = (r - r_c)/r_c.
pub fn samples<'a>(rods: impl IntoIterator<Item = &'a [[f64; 3]]>, r_c: f64) -> Vec<(f64, f64)> {
    rods.into_iter()
        .flatten()
        .map(|p| (p[2], (p[0].hypot(p[1]) - r_c) / r_c))
        .collect()
}

/// The envelope of |delta| (module doc): samples whose |delta| is the largest within
/// +-`window` in z, as (d, |delta|) with d = min(z, height - z), in increasing d.
pub fn envelope(samples: &[(f64, f64)], height: f64, window: f64) -> Vec<(f64, f64)> {
    let mut s: Vec<(f64, f64)> = samples.iter().map(|&(z, d)| (z, d.abs())).collect();
    s.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![];
    let mut lo = 0;
    for i in 0..s.len() {
        while s[lo].0 < s[i].0 - window {
            lo += 1;
        }
        let mut is_max = true;
        let mut j = lo;
        while j < s.len() && s[j].0 <= s[i].0 + window {
            // the first of equal values stands for them all
            if s[j].1 > s[i].1 || (s[j].1 == s[i].1 && j < i) {
                is_max = false;
                break;
            }
            j += 1;
        }
        if is_max {
            out.push((s[i].0.min(height - s[i].0).max(0.0), s[i].1));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The edge-layer length and decay length of the samples of a state of height `height`
/// (module doc), with the envelope window `window`.
pub fn measure(samples: &[(f64, f64)], height: f64, window: f64) -> EdgeLayer {
    let env = envelope(samples, height, window);
    let last_above = env.iter().rposition(|&(_, v)| v >= BULK_THRESHOLD);
    let (length, bulk) = match last_above {
        None => (0.0, true),
        Some(i) if i + 1 == env.len() => (0.5 * height, false),
        Some(i) => {
            let ((d0, v0), (d1, v1)) = (env[i], env[i + 1]);
            let t = if v1 > 0.0 {
                (v0.ln() - BULK_THRESHOLD.ln()) / (v0.ln() - v1.ln())
            } else {
                0.0
            };
            (d0 + t.clamp(0.0, 1.0) * (d1 - d0), true)
        }
    };
    let fit: Vec<(f64, f64)> = env
        .iter()
        .filter(|&&(_, v)| v > FIT_RANGE.0 && v < FIT_RANGE.1)
        .map(|&(d, v)| (d, v.ln()))
        .collect();
    let decay_length = (fit.len() >= 3)
        .then(|| slope(&fit))
        .flatten()
        .filter(|&s| s < 0.0)
        .map(|s| -1.0 / s);
    EdgeLayer {
        length,
        bulk,
        decay_length,
        envelope: env,
    }
}

/// The least-squares slope of y against x over the points (x, y); None with fewer
/// than two distinct x.
pub fn slope(pts: &[(f64, f64)]) -> Option<f64> {
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// delta = A exp(-d/ell) cos(2 pi z / lambda), d the distance from the nearer end,
    /// sampled finely; |delta| has crests every lambda/2, and the envelope window is
    /// half that.
    fn decaying(a: f64, ell: f64, lambda: f64, h: f64) -> Vec<(f64, f64)> {
        (0..=4000)
            .map(|i| {
                let z = h * i as f64 / 4000.0;
                let d = z.min(h - z);
                (z, a * (-d / ell).exp() * (2.0 * PI * z / lambda).cos())
            })
            .collect()
    }

    #[test]
    fn an_exact_exponential_decay_gives_its_length() {
        let (a, ell, lambda, h) = (0.2, 0.05, 0.02, 1.0);
        let m = measure(&decaying(a, ell, lambda, h), h, lambda / 4.0);
        assert!(m.bulk);
        // the envelope is A exp(-d/ell) at the crests: the fit recovers ell
        let fit = m.decay_length.unwrap();
        assert!((fit - ell).abs() <= 1e-3 * ell, "decay length {fit}");
        // l: where A exp(-d/ell) = 1%, to within the crests' spacing lambda/2
        let l = ell * (a / BULK_THRESHOLD).ln();
        assert!(
            (m.length - l).abs() <= lambda / 2.0,
            "l {} against {l}",
            m.length
        );
    }

    #[test]
    fn a_profile_above_the_threshold_everywhere_has_no_bulk() {
        let h = 0.8;
        // 5% at the ends falling to 3% at mid-height: never below 1%
        let s: Vec<(f64, f64)> = (0..=400)
            .map(|i| {
                let z = h * i as f64 / 400.0;
                let d = z.min(h - z);
                (z, -(0.05 - 0.05 * d / h) * (2.0 * PI * z / 0.04).cos())
            })
            .collect();
        let m = measure(&s, h, 0.01);
        assert!(!m.bulk);
        assert_eq!(m.length, h / 2.0);
        // a fit to this slow, non-exponential fall is longer than the half height
        assert!(m.decay_length.unwrap() > h / 2.0);
    }

    #[test]
    fn a_state_within_the_threshold_has_no_edge_layer() {
        let s: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64 / 100.0, 1e-3)).collect();
        let m = measure(&s, 1.0, 0.05);
        assert!(m.bulk);
        assert_eq!(m.length, 0.0);
    }
}
