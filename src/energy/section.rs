//! Cross-sections of a rod and the stiffnesses they give with a linear elastic
//! material: B1 = E I1, B2 = E I2, B3 = G J, the mass per length rho A.
//!
//! Axes: I1 is the second moment about d1 (bending with kappa1 = d2'.d3, the
//! fibres at distance x2 along d2 stretched), I1 = int x2^2 dA; I2 about d2,
//! int x1^2 dA. J is Saint-Venant's torsion constant (B3 = G J).
//! - circle, radius r: A = pi r^2, I1 = I2 = pi r^4/4, J = pi r^4/2;
//! - tube, radii R > r: A = pi (R^2 - r^2), I1 = I2 = pi (R^4 - r^4)/4, J = 2 I1;
//! - ellipse, semi-axes a1 along d1, a2 along d2: A = pi a1 a2,
//!   I1 = pi a1 a2^3/4, I2 = pi a1^3 a2/4, J = pi a1^3 a2^3/(a1^2 + a2^2);
//! - rectangle, width w along d1, thickness t along d2: A = w t,
//!   I1 = w t^3/12, I2 = t w^3/12, J = beta(a/b) a b^3 with a = max(w, t),
//!   b = min(w, t) and Saint-Venant's series
//!   beta = 1/3 [1 - (192/pi^5) (b/a) sum_(n odd) tanh(n pi a/(2 b))/n^5]
//!   (beta = 0.1406 for a square, -> 1/3 as a/b -> infinity).

use std::f64::consts::PI;

/// A cross-section's shape and dimensions (lengths in the scene's unit); in a
/// scene, `{"circle": {"radius": r}}`, `{"tube": {"outer": R, "inner": r}}`,
/// `{"ellipse": {"a1": a, "a2": b}}` or `{"rectangle": {"width": w, "thickness": t}}`.
#[derive(
    Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Section {
    /// A solid circle of the given radius.
    Circle {
        /// Radius r.
        radius: f64,
    },
    /// A circular tube.
    Tube {
        /// Outer radius R.
        outer: f64,
        /// Inner radius r (0 <= r < R).
        inner: f64,
    },
    /// A solid ellipse.
    Ellipse {
        /// Semi-axis along d1.
        a1: f64,
        /// Semi-axis along d2.
        a2: f64,
    },
    /// A solid rectangle.
    Rectangle {
        /// Width w along d1.
        width: f64,
        /// Thickness t along d2.
        thickness: f64,
    },
}

/// Area, second moments about d1 and d2, and torsion constant of a section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionProperties {
    /// Area A.
    pub area: f64,
    /// I1 = int x2^2 dA, about d1 (B1 = E I1).
    pub i1: f64,
    /// I2 = int x1^2 dA, about d2 (B2 = E I2).
    pub i2: f64,
    /// Saint-Venant's torsion constant J (B3 = G J).
    pub j: f64,
}

/// Terms of Saint-Venant's series: the tail after n = N is below 1/(4 N^4),
/// 4e-15 at N = 4001.
const SERIES_TERMS: usize = 2001;

/// Saint-Venant's torsion coefficient beta of a rectangle with side ratio
/// a/b >= 1 (J = beta a b^3).
pub fn rectangle_torsion_coefficient(aspect: f64) -> f64 {
    assert!(aspect >= 1.0, "aspect ratio a/b >= 1, got {aspect}");
    let sum: f64 = (0..SERIES_TERMS)
        .map(|k| {
            let n = (2 * k + 1) as f64;
            (n * PI * aspect / 2.0).tanh() / n.powi(5)
        })
        .sum();
    (1.0 - 192.0 / PI.powi(5) / aspect * sum) / 3.0
}

impl Section {
    /// The section's area, second moments and torsion constant (module doc).
    pub fn properties(&self) -> SectionProperties {
        match *self {
            Section::Circle { radius } => Section::Tube {
                outer: radius,
                inner: 0.0,
            }
            .properties(),
            Section::Tube { outer, inner } => {
                let i = PI * (outer.powi(4) - inner.powi(4)) / 4.0;
                SectionProperties {
                    area: PI * (outer * outer - inner * inner),
                    i1: i,
                    i2: i,
                    j: 2.0 * i,
                }
            }
            Section::Ellipse { a1, a2 } => SectionProperties {
                area: PI * a1 * a2,
                i1: PI * a1 * a2.powi(3) / 4.0,
                i2: PI * a1.powi(3) * a2 / 4.0,
                j: PI * a1.powi(3) * a2.powi(3) / (a1 * a1 + a2 * a2),
            },
            Section::Rectangle { width, thickness } => {
                let (a, b) = (width.max(thickness), width.min(thickness));
                SectionProperties {
                    area: width * thickness,
                    i1: width * thickness.powi(3) / 12.0,
                    i2: thickness * width.powi(3) / 12.0,
                    j: rectangle_torsion_coefficient(a / b) * a * b.powi(3),
                }
            }
        }
    }
}

/// The shear modulus G = E / (2 (1 + nu)) of an isotropic material.
pub fn shear_modulus(e: f64, poisson: f64) -> f64 {
    e / (2.0 * (1.0 + poisson))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Saint-Venant's coefficients at w/t = 1, 2, 10 (Timoshenko and Goodier,
    /// Theory of Elasticity, Sect. 109, to ten digits), and the limit 1/3.
    #[test]
    fn rectangle_torsion_coefficients_match_saint_venant() {
        for (aspect, beta) in [
            (1.0, 0.1405770150),
            (2.0, 0.2286816771),
            (10.0, 0.3123250375),
        ] {
            let got = rectangle_torsion_coefficient(aspect);
            assert!(
                (got - beta).abs() <= 1e-8,
                "w/t = {aspect}: {got} vs {beta}"
            );
            let p = Section::Rectangle {
                width: aspect * 0.01,
                thickness: 0.01,
            }
            .properties();
            assert!((p.j / (aspect * 0.01 * 1e-6) - beta).abs() <= 1e-8);
        }
        // beta = 1/3 - 0.21 b/a + O((b/a)^5): at a/b = 1e4 within 1e-4 of 1/3
        let far = rectangle_torsion_coefficient(1e4);
        assert!((far - 1.0 / 3.0).abs() < 3e-5, "{far}");
        assert!(far < 1.0 / 3.0);
    }

    /// Limits between the sections: a round ellipse is the circle, a tube with
    /// a vanishing hole the solid circle, and swapping a rectangle's sides swaps
    /// I1 and I2 and keeps J.
    #[test]
    fn sections_agree_in_their_limits() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        let c = Section::Circle { radius: 0.02 }.properties();
        let e = Section::Ellipse { a1: 0.02, a2: 0.02 }.properties();
        let t = Section::Tube {
            outer: 0.02,
            inner: 1e-9,
        }
        .properties();
        for (x, y) in [(e.area, c.area), (e.i1, c.i1), (e.i2, c.i2), (e.j, c.j)] {
            assert!(close(x, y), "ellipse {x} vs circle {y}");
        }
        for (x, y) in [(t.area, c.area), (t.i1, c.i1), (t.j, c.j)] {
            assert!(close(x, y), "tube {x} vs circle {y}");
        }
        assert!(close(c.i1, PI * 0.02f64.powi(4) / 4.0) && close(c.j, 2.0 * c.i1));
        let r = Section::Rectangle {
            width: 0.03,
            thickness: 0.01,
        }
        .properties();
        let s = Section::Rectangle {
            width: 0.01,
            thickness: 0.03,
        }
        .properties();
        assert!(close(r.i1, s.i2) && close(r.i2, s.i1) && close(r.j, s.j) && close(r.area, s.area));
        assert!(close(r.i1, 0.03 * 1e-6 / 12.0));
        // a flat ellipse stiffens in bending about d2 (I2/I1 = (a1/a2)^2)
        let f = Section::Ellipse { a1: 0.03, a2: 0.01 }.properties();
        assert!(close(f.i2 / f.i1, 9.0));
        assert!(close(shear_modulus(2.0e11, 0.3), 2.0e11 / 2.6));
    }
}
