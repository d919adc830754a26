//! Deterministic helpers for tests and property checks (no random numbers at run time).

/// SplitMix64: a small deterministic generator for test configurations.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vector(&mut self, r: f64) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(
            self.uniform(-r, r),
            self.uniform(-r, r),
            self.uniform(-r, r),
        )
    }
}

/// Central difference with one Richardson step: O(h^4) accurate.
pub fn derivative(f: impl Fn(f64) -> f64, h: f64) -> f64 {
    let d = |h: f64| (f(h) - f(-h)) / (2.0 * h);
    (4.0 * d(0.5 * h) - d(h)) / 3.0
}

/// The columns (d1, d2, d3) of a frame matrix as the stencil's vectors.
pub fn frame_columns(m: &nalgebra::Matrix3<f64>) -> [crate::geometry::vec3::V3<f64>; 3] {
    [0, 1, 2].map(|k| crate::geometry::vec3::V3::cst(&m.column(k).into()))
}
