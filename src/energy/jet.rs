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
    pub d: [Vec3; 3],
    pub g: [[Vec3; 4]; 3],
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
    /// None when the reference is not at the edge (then the caller differentiates
    /// the general formula).
    pub fn edge(e: &[f64; 3], theta: f64, t_ref: &Vec3, u_ref: &Vec3) -> Option<Self> {
        let l = dot(e, e).sqrt();
        let t = [e[0] / l, e[1] / l, e[2] / l];
        let dev = [t[0] - t_ref[0], t[1] - t_ref[1], t[2] - t_ref[2]];
        if dot(&dev, &dev) > 1e-24 {
            return None;
        }
        let u = *u_ref;
        let v = cross(&t, &u);
        let (sn, cs) = theta.sin_cos();
        let m1 = comb(cs, &u, sn, &v);
        let m2 = comb(-sn, &u, cs, &v);
        // dt/de_j and d2t/de_j de_k
        let t1: [Vec3; 3] = std::array::from_fn(|j| {
            std::array::from_fn(|i| (f64::from(u8::from(i == j)) - t[i] * t[j]) / l)
        });
        let delta = |i: usize, j: usize| f64::from(u8::from(i == j));
        let t2 = |j: usize, k: usize| -> Vec3 {
            std::array::from_fn(|i| {
                -(delta(i, j) * t[k] + delta(i, k) * t[j] + delta(j, k) * t[i]
                    - 3.0 * t[i] * t[j] * t[k])
                    / (l * l)
            })
        };
        let dr = |w: &Vec3, dt: &Vec3| comb(dot(&t, dt), w, -dot(w, dt), &t);
        let txt1: [Vec3; 3] = std::array::from_fn(|j| cross(&t, &t1[j]));
        let d2r = |w: &Vec3, j: usize, k: usize| {
            comb(
                0.5 * dot(&txt1[j], w),
                &txt1[k],
                0.5 * dot(&txt1[k], w),
                &txt1[j],
            )
        };
        let mut out = FrameJet {
            d: [m1, m2, t],
            g: [[[0.0; 3]; 4]; 3],
            h: [[[[0.0; 3]; 4]; 4]; 3],
        };
        // d1, d2: w and its theta derivatives w' (m1' = m2, m2' = -m1), w'' = -w
        let neg = |x: &Vec3| [-x[0], -x[1], -x[2]];
        for (i, (w, wp)) in [(m1, m2), (m2, neg(&m1))].into_iter().enumerate() {
            for j in 0..3 {
                out.g[i][j] = dr(&w, &t1[j]);
                for k in j..3 {
                    let a = d2r(&w, j, k);
                    let b = dr(&w, &t2(j, k));
                    out.h[i][j][k] = [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
                    out.h[i][k][j] = out.h[i][j][k];
                }
                out.h[i][j][3] = dr(&wp, &t1[j]);
                out.h[i][3][j] = out.h[i][j][3];
            }
            out.g[i][3] = wp;
            out.h[i][3][3] = neg(&w);
        }
        for j in 0..3 {
            out.g[2][j] = t1[j];
            for k in 0..3 {
                out.h[2][j][k] = t2(j, k);
            }
        }
        Some(out)
    }

    /// The jet of a rod's frame on a rigid body (variables w1, w2, w3 in the body
    /// basis b_a, and the pin angle beta about b_2 when pinned), at w = 0, beta = 0,
    /// where column c of the frame is exp([w]x) R_pin(beta) c:
    ///   d/dw_a = b_a x c,  d2/dw_a dw_b = (b_a x (b_b x c) + b_b x (b_a x c))/2,
    ///   d/dbeta = b_2 x c, d2/dbeta2 = b_2 x (b_2 x c), d2/dw_a dbeta = b_a x (b_2 x c).
    pub fn body(basis: &[Vec3; 3], frame: &[Vec3; 3], pinned: bool) -> Self {
        let mut out = FrameJet {
            d: *frame,
            g: [[[0.0; 3]; 4]; 3],
            h: [[[[0.0; 3]; 4]; 4]; 3],
        };
        for (i, c) in frame.iter().enumerate() {
            let bc: [Vec3; 3] = std::array::from_fn(|a| cross(&basis[a], c));
            for a in 0..3 {
                out.g[i][a] = bc[a];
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
                out.h[i][3][3] = cross(&basis[1], &pc);
                for a in 0..3 {
                    out.h[i][a][3] = cross(&basis[a], &pc);
                    out.h[i][3][a] = out.h[i][a][3];
                }
            }
        }
        out
    }

    /// The frame with its first derivatives, as duals of the stencil's eight
    /// variables (this side's four at `offset`).
    pub fn first(&self, offset: usize) -> [V3<Dual1<8>>; 3] {
        std::array::from_fn(|i| {
            V3(std::array::from_fn(|c| {
                let mut g = [0.0; 8];
                for k in 0..4 {
                    g[offset + k] = self.g[i][k][c];
                }
                Dual1 { v: self.d[i][c], g }
            }))
        })
    }

    /// The jet of any frame by forward differentiation of its formula.
    pub fn new(f: &[V3<Dual2<4>>; 3]) -> Self {
        let mut out = FrameJet {
            d: [[0.0; 3]; 3],
            g: [[[0.0; 3]; 4]; 3],
            h: [[[[0.0; 3]; 4]; 4]; 3],
        };
        for i in 0..3 {
            for c in 0..3 {
                let x = &f[i].0[c];
                out.d[i][c] = x.v;
                for k in 0..4 {
                    out.g[i][k][c] = x.g[k];
                    for l in 0..4 {
                        out.h[i][k][l][c] = x.h[k][l];
                    }
                }
            }
        }
        out
    }
}

/// E, dE/dv and d2E/dv2 from E(u) with its derivatives (`e`), the invariants
/// with their gradients in the eight variables (`u`) and the frames' jets (module doc).
pub fn hessian(e: &Dual2<4>, u: &[Dual1<8>; 4], a: &FrameJet, b: &FrameJet) -> Dual2<8> {
    let ju: [[f64; 8]; 4] = std::array::from_fn(|k| u[k].g);
    let mut g = [0.0; 8];
    for (k, row) in ju.iter().enumerate() {
        for p in 0..8 {
            g[p] += e.g[k] * row[p];
        }
    }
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
            h[p][q] = (0..4).map(|k| ju[k][p] * m[k][q]).sum();
        }
    }
    // G = dE/dQ
    let mut gm = [[0.0; 3]; 3];
    gm[2][1] = e.g[0];
    gm[1][2] = -e.g[0];
    gm[0][2] = e.g[1];
    gm[2][0] = -e.g[1];
    gm[1][0] = e.g[2];
    gm[0][1] = -e.g[2];
    for (i, row) in gm.iter_mut().enumerate() {
        row[i] = e.g[3];
    }
    let (fa, fb) = (a, b);
    for i in 0..3 {
        // P_i = sum_j G_ij dB_j, R_i = sum_j G_ji dA_j, S_i,l = sum_j G_ij ddB_j/dv_l
        let (mut p, mut r) = ([0.0; 3], [0.0; 3]);
        let mut s = [[0.0; 3]; 4];
        for j in 0..3 {
            axpy(&mut p, gm[i][j], &fb.d[j]);
            axpy(&mut r, gm[j][i], &fa.d[j]);
            for (l, sl) in s.iter_mut().enumerate() {
                axpy(sl, gm[i][j], &fb.g[j][l]);
            }
        }
        for k in 0..4 {
            for l in k..4 {
                h[k][l] += dot(&a.h[i][k][l], &p);
                h[4 + k][4 + l] += dot(&b.h[i][k][l], &r);
            }
            for l in 0..4 {
                h[k][4 + l] += dot(&fa.g[i][k], &s[l]);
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
