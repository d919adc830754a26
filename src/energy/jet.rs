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

impl FrameJet {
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
