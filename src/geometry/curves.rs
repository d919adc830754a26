//! Rod centre lines with their material frames: circular helices (paper Eq. 1,
//! directors Eq. 6: d3 tangent, d2 = -e_r, d1 = d2 x d3), circular arcs and
//! circles (the same directors: d2 = -e_r, so in-plane bending is about d1,
//! with B1), straight segments and polylines. A curve is sampled at arc lengths to give node positions, and
//! gives the director d2 (and tangent) at any arc length for edge and end frames.

use nalgebra::{Matrix3, Vector3};

/// The centre line of a rod in its initial state, with the director d2 along it
/// (d3 the tangent, d1 = d2 x d3).
#[derive(Clone, Debug)]
pub enum Curve {
    /// Circular helix about e3: radius a, b = pitch/(2 pi), c = sqrt(a^2+b^2),
    /// gamma(s) = [a cos(s/c + phase), chi a sin(s/c + phase), b s/c] with chi = +1
    /// (right-handed) or -1 (left-handed), s in [0, length].
    Helix {
        /// Radius a of the helix (length).
        a: f64,
        /// b = pitch/(2 pi), the rise per radian of the polar angle (length).
        b: f64,
        /// Polar angle of the point s = 0, radians.
        phase: f64,
        /// Handedness: +1 right-handed (Omega = +b/c^2), -1 left-handed (-b/c^2).
        chi: f64,
        /// Arc length L of the rod; c = L/(2 pi n) for n turns.
        length: f64,
        /// Offset added to every point: the axis passes through `base`, s = 0 at
        /// height base.z.
        base: Vector3<f64>,
    },
    /// Straight segment from `from` to `to`; d2 is e3 made normal to the axis
    /// (e2 when the axis is along e3).
    Straight {
        /// The start point, s = 0.
        from: Vector3<f64>,
        /// The end point, s = |to - from|.
        to: Vector3<f64>,
    },
    /// Circular arc (a whole circle for a closed rod): centre c, radius R, unit normal n,
    /// unit start direction u (normal to n), opening angle: gamma(s) = c + R (cos phi u +
    /// sin phi (n x u)), phi = s/R, counterclockwise about n; d3 the tangent, d2 = -e_r
    /// (towards the centre), d1 = d2 x d3 = -n.
    Arc {
        /// The centre.
        center: Vector3<f64>,
        /// The radius R.
        radius: f64,
        /// The unit normal of the plane; the arc turns counterclockwise about it.
        normal: Vector3<f64>,
        /// The unit direction from the centre to the point s = 0 (normal to `normal`).
        start: Vector3<f64>,
        /// The opening angle (radians; 2 pi for a circle): length R angle.
        angle: f64,
    },
    /// Polyline through the points with, per edge, a d2 (projected normal to the edge)
    /// or, when absent, the twist-free (parallel transported) frame of the first edge.
    Polyline {
        /// The nodes, in order of arc length (they are the rod's nodes as given).
        points: Vec<Vector3<f64>>,
        /// Per edge (one fewer than the points), an approximate d2, made normal to
        /// the edge; None for the parallel-transported frame.
        d2: Option<Vec<Vector3<f64>>>,
    },
}

/// d2 for a straight piece with unit tangent t: e3 (or e2 if t is along e3) made normal to t.
pub fn default_d2(t: &Vector3<f64>) -> Vector3<f64> {
    let mut a = Vector3::z();
    if t.dot(&a).abs() > 0.9 {
        a = Vector3::y();
    }
    (a - t * t.dot(&a)).normalize()
}

/// The frame (d1, d2, d3) as matrix columns from a tangent and an approximate d2.
pub fn frame_from(t: &Vector3<f64>, d2: &Vector3<f64>) -> Matrix3<f64> {
    let d3 = t.normalize();
    let d2 = (d2 - d3 * d3.dot(d2)).normalize();
    Matrix3::from_columns(&[d2.cross(&d3), d2, d3])
}

impl Curve {
    /// Arc length of the curve (for a polyline, the sum of its edge lengths).
    pub fn length(&self) -> f64 {
        match self {
            Curve::Helix { length, .. } => *length,
            Curve::Straight { from, to } => (to - from).norm(),
            Curve::Arc { radius, angle, .. } => radius * angle,
            Curve::Polyline { points, .. } => points.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
        }
    }

    /// Node positions for the given arc lengths (for a polyline: its own points).
    pub fn sample(&self, s: &[f64]) -> Vec<Vector3<f64>> {
        match self {
            Curve::Helix {
                a,
                b,
                phase,
                chi,
                base,
                ..
            } => {
                let c = (a * a + b * b).sqrt();
                s.iter()
                    .map(|&s| {
                        let ph = s / c + phase;
                        base + Vector3::new(a * ph.cos(), chi * a * ph.sin(), b * s / c)
                    })
                    .collect()
            }
            Curve::Straight { from, to } => {
                let l = (to - from).norm();
                s.iter().map(|&s| from + (to - from) * (s / l)).collect()
            }
            Curve::Arc {
                center,
                radius,
                normal,
                start,
                ..
            } => {
                let v = normal.cross(start);
                s.iter()
                    .map(|&s| {
                        let ph = s / radius;
                        center + (start * ph.cos() + v * ph.sin()) * *radius
                    })
                    .collect()
            }
            Curve::Polyline { points, .. } => points.clone(),
        }
    }

    /// Unit tangent d3 and director d2 of the continuous curve at arc length s
    /// (for a polyline, of the edge containing s).
    pub fn directors(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Curve::Helix {
                a, b, phase, chi, ..
            } => {
                let c = (a * a + b * b).sqrt();
                let ph = s / c + phase;
                let t = Vector3::new(-a * ph.sin() / c, chi * a * ph.cos() / c, b / c);
                let er = Vector3::new(ph.cos(), chi * ph.sin(), 0.0);
                (t, -er)
            }
            Curve::Straight { from, to } => {
                let t = (to - from).normalize();
                (t, default_d2(&t))
            }
            Curve::Arc {
                radius,
                normal,
                start,
                ..
            } => {
                let v = normal.cross(start);
                let ph = s / radius;
                let er = start * ph.cos() + v * ph.sin();
                (v * ph.cos() - start * ph.sin(), -er)
            }
            Curve::Polyline { .. } => {
                let f = self.polyline_frames();
                let pts = match self {
                    Curve::Polyline { points, .. } => points,
                    _ => unreachable!(),
                };
                let mut acc = 0.0;
                for (i, w) in pts.windows(2).enumerate() {
                    acc += (w[1] - w[0]).norm();
                    if s <= acc || i == pts.len() - 2 {
                        return (f[i].column(2).into(), f[i].column(1).into());
                    }
                }
                unreachable!()
            }
        }
    }

    /// Per-edge material frames of a polyline.
    pub fn polyline_frames(&self) -> Vec<Matrix3<f64>> {
        let Curve::Polyline { points, d2 } = self else {
            return vec![];
        };
        let mut out: Vec<Matrix3<f64>> = Vec::new();
        for (i, w) in points.windows(2).enumerate() {
            let t = (w[1] - w[0]).normalize();
            let f = match d2 {
                Some(d) => frame_from(&t, &d[i]),
                None => match out.last() {
                    None => frame_from(&t, &default_d2(&t)),
                    Some(prev) => {
                        let tp: Vector3<f64> = prev.column(2).into();
                        let d2p: Vector3<f64> = prev.column(1).into();
                        frame_from(&t, &transport_f64(&tp, &t, &d2p))
                    }
                },
            };
            out.push(f);
        }
        out
    }
}

/// Parallel transport of w from unit u to unit v (see `vec3::transport`).
pub fn transport_f64(u: &Vector3<f64>, v: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let c = u.dot(v);
    let b = u.cross(v);
    w * c + b.cross(w) + b * (b.dot(w) / (1.0 + c))
}
