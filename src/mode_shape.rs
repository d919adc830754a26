//! The shape of a critical mode of an assembly, in terms of its axis (the
//! initial axis e3 through the origin): which way it buckles.
//!
//! With u_j the mode's displacement at point j (the null vector's position
//! part), r, theta, z the point's cylindrical coordinates at the critical
//! state and zeta = (z - z_mid)/(half the height) in [-1, 1]:
//! - `bowing`: the share of |u|^2 that a lateral translation varying with
//!   height explains, the least-squares fit of (u_x, u_y) by cubics in zeta
//!   (the axis bowing sideways, as a buckling spring);
//! - `rotation_invariant`: the share of the mode invariant under the
//!   assembly's rotation by 2 pi/p about its axis (p pairs: the rotation that
//!   maps the structure onto itself), the group average
//!   (1/p) sum_q R^-q u(sigma^q j), sigma the point map of the rotation at
//!   the critical state (the structure stays a surface of revolution, as far
//!   as a discrete structure can); null for a single rod or where the state
//!   is not mapped onto itself;
//! - `axial`: the share of u_z^2;
//! - `up_down`: the parity of the fit of (u_r, u_z) by polynomials of degree 8 in
//!   zeta (Legendre coefficients) under z -> -z about the
//!   mid-height, +1 when u_z is odd and u_r even in zeta (the mid-plane
//!   stays, symmetric), -1 when u_z is even and u_r odd (the middle moves
//!   along the axis, the halves differ), in between for a mixed mode.
//!
//! Shares are projections, each in [0, 1]. A mode with neither bowing nor
//! rotation invariance ovalizes (higher azimuthal waves).

use crate::structure::{State, Structure};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use std::f64::consts::PI;

/// The shape of a mode (module doc).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ModeShape {
    /// The share of the mode that is the axis bowing sideways.
    pub bowing: f64,
    /// The share invariant under the assembly's rotation symmetry (null for a single
    /// rod, or a state the rotation does not map onto itself).
    pub rotation_invariant: Option<f64>,
    /// The share that is axial displacement.
    pub axial: f64,
    /// The parity of the axisymmetric part under reflection in the mid-plane.
    pub up_down: f64,
}

/// The share of sum_j y_j^2 that polynomials of degree `degree` in zeta
/// explain (least squares in the Legendre basis), and the fit's coefficients.
fn polynomial_fit(zeta: &[f64], y: &[f64], degree: usize) -> (f64, Vec<f64>) {
    let n = degree + 1;
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DVector::<f64>::zeros(n);
    for (&z, &v) in zeta.iter().zip(y) {
        let p = legendre(z, n);
        a += &p * p.transpose();
        b += &p * v;
    }
    let Some(c) = a.clone().cholesky().map(|ch| ch.solve(&b)) else {
        return (0.0, vec![0.0; n]);
    };
    // the fit's squared norm: c^T A c (the projection)
    ((c.transpose() * &a * &c)[0], c.iter().copied().collect())
}

/// P_0(z) .. P_(n-1)(z).
fn legendre(z: f64, n: usize) -> DVector<f64> {
    let mut p = DVector::zeros(n);
    p[0] = 1.0;
    if n > 1 {
        p[1] = z;
    }
    for k in 2..n {
        let k1 = k as f64;
        p[k] = ((2.0 * k1 - 1.0) * z * p[k - 1] - (k1 - 1.0) * p[k - 2]) / k1;
    }
    p
}

/// The degree of the bowing fit (a smooth axis: the lowest Euler modes).
const BOWING_DEGREE: usize = 3;

/// The degree of the fit whose parity is `up_down`.
const PARITY_DEGREE: usize = 8;

/// The share of the field `u` on the points `x` invariant under the rotation
/// by 2 pi/order about e3 (module doc); None if a rotated point has no point
/// within 1e-6 of the structure's size.
fn invariant_share(x: &[Vector3<f64>], u: &[[f64; 3]], order: usize) -> Option<f64> {
    let size = x.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 2.0 * PI / order as f64);
    let map: Vec<usize> = x
        .iter()
        .map(|p| {
            let q = rot * p;
            let (k, d) = x
                .iter()
                .enumerate()
                .map(|(k, y)| (k, (y - q).norm()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            (d <= 1e-6 * size).then_some(k)
        })
        .collect::<Option<_>>()?;
    let field = |v: &[f64; 3]| Vector3::new(v[0], v[1], v[2]);
    let mut invariant = 0.0;
    let mut total = 0.0;
    for j in 0..x.len() {
        // (1/p) sum_q R^-q u(sigma^q j)
        let (mut k, mut back) = (j, Rotation3::identity());
        let mut sum = Vector3::zeros();
        for _ in 0..order {
            sum += back * field(&u[k]);
            k = map[k];
            back = rot.inverse() * back;
        }
        invariant += (sum / order as f64).norm_squared();
        total += field(&u[j]).norm_squared();
    }
    (total > 0.0).then(|| invariant / total)
}

/// The shape of the mode `mode` (on the unknowns) at the state `st` of an
/// assembly of `pairs` pairs of rods.
pub fn mode_shape(s: &Structure, st: &State, mode: &[f64], pairs: usize) -> ModeShape {
    let u = s.dofs.position_field(mode);
    let (lo, hi) =
        st.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[2]), h.max(p[2]))
            });
    let (mid, half) = (0.5 * (lo + hi), (0.5 * (hi - lo)).max(f64::MIN_POSITIVE));
    let zeta: Vec<f64> = st.x.iter().map(|p| (p[2] - mid) / half).collect();
    let total: f64 = u
        .iter()
        .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        .sum();
    if total <= 0.0 {
        return ModeShape {
            bowing: 0.0,
            rotation_invariant: None,
            axial: 0.0,
            up_down: 0.0,
        };
    }
    let comp = |k: usize| u.iter().map(|v| v[k]).collect::<Vec<f64>>();
    let (ux, uy, uz) = (comp(0), comp(1), comp(2));
    let bowing = (polynomial_fit(&zeta, &ux, BOWING_DEGREE).0
        + polynomial_fit(&zeta, &uy, BOWING_DEGREE).0)
        / total;
    let mut ur = Vec::new();
    for (p, v) in st.x.iter().zip(&u) {
        let r = p[0].hypot(p[1]);
        let (c, sn) = if r > 0.0 {
            (p[0] / r, p[1] / r)
        } else {
            (1.0, 0.0)
        };
        ur.push(v[0] * c + v[1] * sn);
    }
    let (_, cr) = polynomial_fit(&zeta, &ur, PARITY_DEGREE);
    let (_, cz) = polynomial_fit(&zeta, &uz, PARITY_DEGREE);
    // parity: the even Legendre coefficients against the odd ones
    let even = |c: &[f64]| c.iter().step_by(2).map(|v| v * v).sum::<f64>();
    let odd = |c: &[f64]| c.iter().skip(1).step_by(2).map(|v| v * v).sum::<f64>();
    let symmetric = odd(&cz) + even(&cr);
    let antisymmetric = even(&cz) + odd(&cr);
    let up_down = if symmetric + antisymmetric > 0.0 {
        (symmetric - antisymmetric) / (symmetric + antisymmetric)
    } else {
        0.0
    };
    ModeShape {
        bowing,
        rotation_invariant: (s.rods.len() > 1 && pairs > 1)
            .then(|| invariant_share(&st.x, &u, pairs))
            .flatten(),
        axial: uz.iter().map(|v| v * v).sum::<f64>() / total,
        up_down,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fields made to be a bowing, an axisymmetric breathing and an axial
    /// shift are measured as such.
    #[test]
    fn shares_of_made_fields() {
        let text = br#"{"assembly": {"pairs": 2, "turns": 1.0, "length": 1.0, "height": 0.64},
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
 "boundary": {"case": 2}, "mesh": {"edges_between_joints": 4}, "continuation": {"to_strain": -0.1}}"#;
        let scene = crate::scene::load::parse(text).unwrap();
        let pb = crate::driver::problem(&scene).unwrap();
        let (s, st) = (&pb.structure, &pb.state);
        let d = &s.dofs;
        let field = |f: &dyn Fn([f64; 3]) -> [f64; 3]| -> Vec<f64> {
            d.free
                .iter()
                .map(|&g| {
                    if g < 3 * s.n_points {
                        let p = st.x[g / 3];
                        f([p[0], p[1], p[2]])[g % 3]
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        let bow = mode_shape(s, st, &field(&|p| [p[2] * (0.64 - p[2]), 0.0, 0.0]), 2);
        assert!(
            bow.bowing > 0.999 && bow.rotation_invariant.unwrap() < 1e-12,
            "{bow:?}"
        );
        let breathe = mode_shape(
            s,
            st,
            &field(&|p| {
                let w = p[2] * (0.64 - p[2]);
                [p[0] * w, p[1] * w, 0.0]
            }),
            2,
        );
        assert!(
            breathe.rotation_invariant.unwrap() > 1.0 - 1e-12 && breathe.bowing < 1e-12,
            "{breathe:?}"
        );
        assert!(breathe.up_down > 0.99, "{breathe:?}");
        let shift = mode_shape(s, st, &field(&|p| [0.0, 0.0, p[2] * (0.64 - p[2])]), 2);
        assert!(
            shift.axial > 0.999 && shift.rotation_invariant.unwrap() > 1.0 - 1e-12,
            "{shift:?}"
        );
        assert!(shift.up_down < -0.99, "{shift:?}");
    }
}
