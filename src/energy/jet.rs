//! The stencil energy's gradient and Hessian through the structure of its formula.
//!
//! The energy of a stencil depends on its two frames A = (dA_1, dA_2, dA_3) and
//! B only through four invariants of the relative rotation Q_ij = dA_i . dB_j:
//!
//!   u = (Q32 - Q23, Q13 - Q31, Q21 - Q12, tr Q),   E = l W(w(u) / l)
//!
//! (1-based indices; w the rotation vector of `stencil::strains_from_invariants`).
//! Frame A depends only on the first four of the stencil's eight variables
//! (v_1..v_4), frame B on the last four, so each Q_ij is bilinear in the two
//! frames, and
//!
//!   dE/dv   = sum_k E_k du_k/dv,            E_k = dE/du_k
//!   d2E/dv2 = J^T E_uu J + sum_ij G_ij d2Q_ij/dv2,   G_ij = dE/dQ_ij
//!
//! with J = du/dv (4 x 8) and G = E_1 (e3 e2^T - e2 e3^T) + E_2 (e1 e3^T - e3 e1^T)
//! + E_3 (e2 e1^T - e1 e2^T) + E_4 I. The blocks of sum_ij G_ij d2Q_ij are
//!
//!   AA: sum_i d2dA_i . P_i,  P_i = sum_j G_ij dB_j
//!   BB: sum_j d2dB_j . R_j,  R_j = sum_i G_ij dA_i
//!   AB: sum_i ddA_i/dv_k . S_i,l,  S_i,l = sum_j G_ij ddB_j/dv_l
//!
//! Each frame is differentiated once in its own four variables (forward mode,
//! `Dual1<4>` or `Dual2<4>`), E as a function of u likewise in four variables, and
//! the products above are formed explicitly. This is the same derivative as
//! forward mode on all eight variables (a unit test compares the two to
//! round-off) at a fraction of the cost: no 8 x 8 Hessian is carried through the
//! arithmetic of the frames.

use crate::energy::invariants::INVARIANTS;
use crate::energy::scalar::{Dual1, Dual2};
use crate::geometry::vec3::V3;

type Vec3 = [f64; 3];

#[inline]
fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn axpy(y: &mut Vec3, a: f64, x: &Vec3) {
    y[0] += a * x[0];
    y[1] += a * x[1];
    y[2] += a * x[2];
}

/// A frame with first and second derivatives in its side's four variables:
/// d[i] = d_i, g[i][k] = d d_i / dv_k, h[i][k][l] = d2 d_i / dv_k dv_l.
pub struct FrameJet {
    /// The directors d1, d2, d3 of the frame (global components; d3 the tangent).
    pub d: [Vec3; 3],
    /// g[i][k] = d d_i / dv_k, the first derivatives in the side's four variables:
    /// (e_x, e_y, e_z, theta) for an edge ([`FrameJet::edge_into`]), (w1, w2, w3,
    /// pin angle beta) for a body ([`FrameJet::body_into`]).
    pub g: [[Vec3; 4]; 3],
    /// h[i][k][l] = d2 d_i / dv_k dv_l, symmetric in k, l.
    pub h: [[[Vec3; 4]; 4]; 3],
}

#[inline]
fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn comb(a: f64, x: &Vec3, b: f64, y: &Vec3) -> Vec3 {
    [
        a * x[0] + b * y[0],
        a * x[1] + b * y[1],
        a * x[2] + b * y[2],
    ]
}

impl FrameJet {
    /// The jet of an edge's material frame (variables e_x, e_y, e_z, theta) at a
    /// state whose reference frame has been transported to the edge, t_ref = e/|e|
    /// (as after every update, `State::transport_references`). With l = |e|,
    /// t = e/l, u = u_ref, v = t x u:
    ///
    ///   d1 = R(t) m1, d2 = R(t) m2, d3 = t,  m1 = u cos theta + v sin theta,
    ///   m2 = -u sin theta + v cos theta,
    ///
    /// R(t) the parallel transport from t_ref to t, R w = c w + b x w + (b.w)/(1 + c) b
    /// with c = t_ref.t, b = t_ref x t. At t = t_ref, for w perpendicular to t:
    ///   DR w [dt] = w (t.dt) - t (w.dt),
    ///   D2R w [dt1, dt2] = ((t x dt1).w (t x dt2) + (t x dt2).w (t x dt1))/2,
    /// and dt/de_j = (e_j - t t_j)/l,
    /// d2t/de_j de_k = -(e_j t_k + e_k t_j + delta_jk t - 3 t t_j t_k)/l^2.
    /// Written into `out` (every entry the order reads); returns false, with `out`
    /// untouched, when the reference is not at the edge (the caller then
    /// differentiates the general formula).
    pub fn edge_into(
        out: &mut FrameJet,
        e: &[f64; 3],
        theta: f64,
        t_ref: &Vec3,
        u_ref: &Vec3,
        second: bool,
    ) -> bool {
        let l = dot(e, e).sqrt();
        let t = [e[0] / l, e[1] / l, e[2] / l];
        let dev = [t[0] - t_ref[0], t[1] - t_ref[1], t[2] - t_ref[2]];
        if dot(&dev, &dev) > 1e-24 {
            return false;
        }
        let u = *u_ref;
        let v = cross(&t, &u);
        let (sn, cs) = theta.sin_cos();
        let m1 = comb(cs, &u, sn, &v);
        let m2 = comb(-sn, &u, cs, &v);
        out.d = [m1, m2, t];
        // d3 = t does not depend on theta
        out.g[2][3] = [0.0; 3];
        if second {
            out.h[2][3] = [[0.0; 3]; 4];
            for j in 0..3 {
                out.h[2][j][3] = [0.0; 3];
            }
        }
        // dt/de_j = (e_j - t t_j)/l
        let mut t1 = [[0.0; 3]; 3];
        for (j, row) in t1.iter_mut().enumerate() {
            for i in 0..3 {
                row[i] = -t[i] * t[j] / l;
            }
            row[j] += 1.0 / l;
        }
        // d1, d2 (w = m1, m2; w' = m2, -m1; w'' = -w): DR w [dt1_j] = -t (w.dt1_j)
        let neg = |x: &Vec3| [-x[0], -x[1], -x[2]];
        let sides = [(m1, m2), (m2, neg(&m1))];
        for (i, (w, wp)) in sides.iter().enumerate() {
            for j in 0..3 {
                out.g[i][j] = comb(-dot(w, &t1[j]), &t, 0.0, &t);
            }
            out.g[i][3] = *wp;
        }
        out.g[2][..3].copy_from_slice(&t1);
        if !second {
            return true;
        }
        let txt1 = [cross(&t, &t1[0]), cross(&t, &t1[1]), cross(&t, &t1[2])];
        let l2 = l * l;
        for j in 0..3 {
            for k in j..3 {
                // d2t/de_j de_k = -(e_j t_k + e_k t_j + delta_jk t - 3 t t_j t_k)/l^2
                let mut t2 = [0.0; 3];
                for (i, x) in t2.iter_mut().enumerate() {
                    *x = (3.0 * t[i] * t[j] * t[k]) / l2;
                }
                t2[j] -= t[k] / l2;
                t2[k] -= t[j] / l2;
                if j == k {
                    for (i, x) in t2.iter_mut().enumerate() {
                        *x -= t[i] / l2;
                    }
                }
                let tt2 = dot(&t, &t2);
                for (i, (w, _)) in sides.iter().enumerate() {
                    // D2R w [dt1_j, dt1_k] + DR w [d2t_jk]
                    let (a, b) = (0.5 * dot(&txt1[j], w), 0.5 * dot(&txt1[k], w));
                    let wt2 = dot(w, &t2);
                    let mut x = [0.0; 3];
                    for c in 0..3 {
                        x[c] = a * txt1[k][c] + b * txt1[j][c] + tt2 * w[c] - wt2 * t[c];
                    }
                    out.h[i][j][k] = x;
                    out.h[i][k][j] = x;
                }
                out.h[2][j][k] = t2;
                out.h[2][k][j] = t2;
            }
        }
        for (i, (w, wp)) in sides.iter().enumerate() {
            for j in 0..3 {
                let x = comb(-dot(wp, &t1[j]), &t, 0.0, &t);
                out.h[i][j][3] = x;
                out.h[i][3][j] = x;
            }
            out.h[i][3][3] = neg(w);
        }
        true
    }

    /// The jet of a rod's frame on a rigid body (variables w1, w2, w3 in the body
    /// basis b_a, and the pin angle beta about b_2 when pinned), at w = 0, beta = 0,
    /// where column c of the frame is exp([w]x) R_pin(beta) c:
    ///   d/dw_a = b_a x c,  d2/dw_a dw_b = (b_a x (b_b x c) + b_b x (b_a x c))/2,
    ///   d/dbeta = b_2 x c, d2/dbeta2 = b_2 x (b_2 x c), d2/dw_a dbeta = b_a x (b_2 x c).
    /// Written into `out` (every entry the order reads).
    pub fn body_into(
        out: &mut FrameJet,
        basis: &[Vec3; 3],
        frame: &[Vec3; 3],
        pinned: bool,
        second: bool,
    ) {
        out.d = *frame;
        for i in 0..3 {
            // no pin: nothing depends on beta
            out.g[i][3] = [0.0; 3];
            if second {
                out.h[i][3] = [[0.0; 3]; 4];
                for a in 0..3 {
                    out.h[i][a][3] = [0.0; 3];
                }
            }
        }
        for (i, c) in frame.iter().enumerate() {
            let bc: [Vec3; 3] = std::array::from_fn(|a| cross(&basis[a], c));
            for a in 0..3 {
                out.g[i][a] = bc[a];
                if !second {
                    continue;
                }
                for b in a..3 {
                    let x = cross(&basis[a], &bc[b]);
                    let y = cross(&basis[b], &bc[a]);
                    out.h[i][a][b] = comb(0.5, &x, 0.5, &y);
                    out.h[i][b][a] = out.h[i][a][b];
                }
            }
            if pinned {
                let pc = bc[1];
                out.g[i][3] = pc;
                if !second {
                    continue;
                }
                out.h[i][3][3] = cross(&basis[1], &pc);
                for a in 0..3 {
                    out.h[i][a][3] = cross(&basis[a], &pc);
                    out.h[i][3][a] = out.h[i][a][3];
                }
            }
        }
    }

    /// A jet of zeros (a buffer for the `_into` constructors).
    pub fn zero() -> Self {
        FrameJet {
            d: [[0.0; 3]; 3],
            g: [[[0.0; 3]; 4]; 3],
            h: [[[[0.0; 3]; 4]; 4]; 3],
        }
    }

    /// The first-order jet (h = 0) of any frame by forward differentiation of its formula.
    pub fn first_order(f: &[V3<Dual1<4>>; 3]) -> Self {
        let mut out = Self::zero();
        for i in 0..3 {
            for c in 0..3 {
                let x = &f[i].0[c];
                out.d[i][c] = x.v;
                for k in 0..4 {
                    out.g[i][k][c] = x.g[k];
                }
            }
        }
        out
    }

    /// The jet of any frame by forward differentiation of its formula.
    pub fn new(f: &[V3<Dual2<4>>; 3]) -> Self {
        let mut out = Self::first_order(&f.map(|d| V3(d.0.map(|x| x.first()))));
        for i in 0..3 {
            for c in 0..3 {
                for k in 0..4 {
                    for l in 0..4 {
                        out.h[i][k][l][c] = f[i].0[c].h[k][l];
                    }
                }
            }
        }
        out
    }
}

/// The invariants u of `invariants::INVARIANTS` of the two frames and their
/// gradients du_k/dv in the eight variables: dQ_ij/dv_k = ddA_i/dv_k . dB_j (k < 4),
/// dA_i . ddB_j/dv_(k-4) (k >= 4). The values are summed in the order of
/// `stencil::invariants`, so they equal its f64 evaluation bit for bit.
pub fn invariants(a: &FrameJet, b: &FrameJet) -> ([f64; 4], [[f64; 8]; 4]) {
    let mut u = [0.0; 4];
    let mut ju = [[0.0; 8]; 4];
    for (k, terms) in INVARIANTS.iter().enumerate() {
        for (n, &(i, j, c)) in terms.iter().enumerate() {
            let q = dot(&a.d[i], &b.d[j]);
            u[k] = if n == 0 {
                q
            } else if c > 0.0 {
                u[k] + q
            } else {
                u[k] - q
            };
            for l in 0..4 {
                ju[k][l] += c * dot(&a.g[i][l], &b.d[j]);
                ju[k][4 + l] += c * dot(&a.d[i], &b.g[j][l]);
            }
        }
    }
    (u, ju)
}

/// E and dE/dv from E(u) with its gradient (`e`) and the invariants' gradients `ju`.
pub fn gradient(e: &Dual1<4>, ju: &[[f64; 8]; 4]) -> Dual1<8> {
    let mut g = [0.0; 8];
    for (k, row) in ju.iter().enumerate() {
        for p in 0..8 {
            g[p] += e.g[k] * row[p];
        }
    }
    Dual1 { v: e.v, g }
}

/// E, dE/dv and d2E/dv2 from E(u) with its derivatives (`e`), the invariants'
/// gradients in the eight variables (`ju`) and the frames' jets (module doc).
pub fn hessian(e: &Dual2<4>, ju: &[[f64; 8]; 4], a: &FrameJet, b: &FrameJet) -> Dual2<8> {
    let g = gradient(&e.first(), ju).g;
    let mut h = [[0.0; 8]; 8];
    // J^T E_uu J
    let mut m = [[0.0; 8]; 4];
    for k in 0..4 {
        for l in 0..4 {
            for p in 0..8 {
                m[k][p] += e.h[k][l] * ju[l][p];
            }
        }
    }
    for p in 0..8 {
        for q in p..8 {
            h[p][q] =
                ju[0][p] * m[0][q] + ju[1][p] * m[1][q] + ju[2][p] * m[2][q] + ju[3][p] * m[3][q];
        }
    }
    // G = dE/dQ
    let mut gm = [[0.0; 3]; 3];
    for (k, terms) in INVARIANTS.iter().enumerate() {
        for &(i, j, c) in terms.iter() {
            gm[i][j] += c * e.g[k];
        }
    }
    for i in 0..3 {
        // P_i = sum_j G_ij dB_j, R_i = sum_j G_ji dA_j, S_i,l = sum_j G_ij ddB_j/dv_l
        let (mut p, mut r) = ([0.0; 3], [0.0; 3]);
        let mut s = [[0.0; 3]; 4];
        for j in 0..3 {
            axpy(&mut p, gm[i][j], &b.d[j]);
            axpy(&mut r, gm[j][i], &a.d[j]);
            for (l, sl) in s.iter_mut().enumerate() {
                axpy(sl, gm[i][j], &b.g[j][l]);
            }
        }
        for k in 0..4 {
            for l in k..4 {
                h[k][l] += dot(&a.h[i][k][l], &p);
                h[4 + k][4 + l] += dot(&b.h[i][k][l], &r);
            }
            for l in 0..4 {
                h[k][4 + l] += dot(&a.g[i][k], &s[l]);
            }
        }
    }
    for p in 0..8 {
        for q in 0..p {
            h[p][q] = h[q][p];
        }
    }
    Dual2 { v: e.v, g, h }
}
