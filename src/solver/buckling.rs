//! Linear buckling at an equilibrium: the rate problem of the path and the
//! pencil of the reduced stiffness with its geometric part.
//!
//! **The rate problem.** Along a path z(lambda) of the KKT equations
//! F(z, lambda) = 0 the rate solves J dz/dlambda = d(rhs)/dlambda (J the KKT
//! matrix). Where the constraint Jacobian A loses rank (a straight
//! inextensible chain whose ends are held: its edge lengths have a
//! self-stress y, A^T y = 0) and the prescribed rate asks for a change of
//! y . c (the ends approach), J is singular and no first-order motion
//! satisfies the constraints: the state moves like sqrt(Delta lambda). The
//! rate problem is regularized by a small compliance -eps on the multiplier
//! block, [[K, A^T], [A, -eps I]]: its solution has a multiplier part
//! -y/eps + O(1), with y the projection of the constraint rate onto the
//! self-stresses (the part no motion can produce), and a regular part (the
//! motion that produces the rest). eps = 1e-8/rho (rho the penalty, the
//! largest stiffness per length cubed), so y is exact to about 1e-8.
//!
//! **The pencil.** With a direction g of the multipliers (the self-stress
//! -y the prescribed rate builds up; or dmu/dlambda on a regular path), the
//! geometric stiffness is G = sum_j g_j Hess c_j (on a regular path
//! G = dK/dlambda along the tangent, loads included). The critical loads P
//! and modes v of Z^T (K + P G) Z v = 0 (Z a basis of ker A) are found by
//! subspace iteration on K^-1 (-G) (solves with the KKT matrix, constraint
//! part zero, so every iterate lies in ker A) with Rayleigh-Ritz in the
//! pencil (V^T (-G) V, V^T K V): the largest 1/P first. Inside a multiple
//! eigenvalue (equal within 1e-6: isotropic rods, symmetric structures) the
//! modes are chosen deterministically: the projection (in the metric D) of
//! the caller's reference fields onto the eigenspace, in order; the sign of
//! each mode makes its projection on the first reference field that it has
//! a part of positive (else its largest component positive).

use super::newton::trial;
use super::problem::{Derivatives, EquilibriumProblem};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The compliance of the regularized rate problem, times the penalty rho.
const COMPLIANCE: f64 = 1e-8;

/// A constraint rate counts as inconsistent when its self-stress part exceeds
/// this fraction of it (the regularization leaves about `COMPLIANCE` of it).
const INCONSISTENT: f64 = 1e-5;

/// Two buckling loads are one multiple eigenvalue within this relative distance.
const CLUSTER: f64 = 1e-6;

/// The rate of the path at an equilibrium.
#[derive(Clone, Debug)]
pub struct Rate {
    /// The regular part of dz/dlambda: unknowns, then multipliers (n + m values).
    pub dz: Vec<f64>,
    /// The self-stress y the constraint rate asks for and no motion produces
    /// (m values; the multipliers build up along -y), when the rate problem
    /// is inconsistent; None when it is not.
    pub self_stress: Option<Vec<f64>>,
}

/// A critical load and its mode.
#[derive(Clone, Debug)]
pub struct BucklingMode {
    /// The load factor P on the pencil's direction: K + P G is singular on ker A.
    pub load: f64,
    /// The mode on the unknowns, unit norm in the metric D, in ker A.
    pub mode: Vec<f64>,
}

/// d(rhs)/dlambda at `st`: central differences D(d) = (rhs(l + d) - rhs(l - d))/(2 d)
/// over d = 1e-4 `dl` and d/2, extrapolated to (4 D(d/2) - D(d))/3, whose
/// error is O(d^4) (moving what lambda prescribes can be strongly nonlinear,
/// e.g. the edge lengths of an almost flat helix, so d is not made smaller:
/// round-off grows like eps/d). The fourth order matters where the rate is
/// large against the residual: in the arc-length corrector J dz - rate dl
/// = -f cancels terms of |rate dl| >> |f|, so the rate's own error is what
/// the corrector can reach (the second-order difference stalled the
/// zeta = 0 Sadowsky assembly's branches at a scaled residual of 2e-7).
pub fn rhs_rate<P: EquilibriumProblem>(p: &P, st: &P::State, dl: f64) -> Vec<f64> {
    let lambda = p.lambda(st);
    let delta = 1e-4 * dl;
    let rhs_at = |l: f64| {
        let mut t = st.clone();
        p.set_lambda(&mut t, l);
        p.rhs(&p.evaluate(&t, Derivatives::Gradient), p.multipliers(&t))
    };
    let central = |d: f64| -> Vec<f64> {
        let (r1, r0) = (rhs_at(lambda + d), rhs_at(lambda - d));
        r1.iter()
            .zip(&r0)
            .map(|(a, b)| (a - b) / (2.0 * d))
            .collect()
    };
    let (wide, narrow) = (central(delta), central(0.5 * delta));
    narrow
        .iter()
        .zip(&wide)
        .map(|(n, w)| (4.0 * n - w) / 3.0)
        .collect()
}

/// Factor the KKT matrix at `ev` with the compliance -eps on the multiplier
/// block (module doc); the values, or None if it cannot be factored.
fn factor_regularized<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
) -> Option<(Vec<f64>, f64)> {
    let (n, m) = (p.n_unknowns(), p.n_constraints());
    let rho = p.penalty();
    let eps = COMPLIANCE / rho.max(f64::MIN_POSITIVE);
    let mut vals = p.kkt_values(ev, mult, 0.0, rho).to_vec();
    for j in n..n + m {
        let k = p.factorization().pattern.slot(j, j);
        vals[k] -= eps;
    }
    p.factorization().factor(&vals).ok()?;
    Some((vals, eps))
}

/// The rate of the path at the equilibrium `st` (evaluated with Hessians in
/// `ev`) for the right-hand side rate `drhs` (module doc). None if the KKT
/// matrix cannot be factored or the solution is not finite.
pub fn rate<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    drhs: &[f64],
) -> Option<Rate> {
    let n = p.n_unknowns();
    let (vals, eps) = factor_regularized(p, ev, mult)?;
    let mut dz = p.factorization().solve(&vals, drhs);
    if dz.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // the multiplier part is -y/eps + regular: y the self-stress part
    let y: Vec<f64> = dz[n..].iter().map(|v| -eps * v).collect();
    let size = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // a zero constraint rate (nothing prescribed moves: dead loads only) is
    // consistent; y is then round-off, which no fraction of zero may measure
    let constraint_rate = size(&drhs[n..]);
    let inconsistent = constraint_rate > 0.0 && size(&y) > INCONSISTENT * constraint_rate;
    if !inconsistent {
        return Some(Rate {
            dz,
            self_stress: None,
        });
    }
    for (d, yj) in dz[n..].iter_mut().zip(&y) {
        *d += yj / eps;
    }
    Some(Rate {
        dz,
        self_stress: Some(y),
    })
}

/// The self-stress parts y_g of several constraint rates r_g (m values each:
/// the constraint part of a right-hand side rate, the primal part zero),
/// orthonormalized (Euclidean; dependent ones dropped): a basis of the
/// self-stresses the rates ask to change. None if the KKT matrix cannot be factored.
pub fn self_stress_basis<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    rates: &[Vec<f64>],
) -> Option<Vec<Vec<f64>>> {
    let n = p.n_unknowns();
    let (vals, eps) = factor_regularized(p, ev, mult)?;
    let ones = vec![1.0; p.n_constraints()];
    let ys: Vec<Vec<f64>> = rates
        .iter()
        .filter_map(|r| {
            let mut rhs = vec![0.0; n];
            rhs.extend_from_slice(r);
            let z = p.factorization().solve(&vals, &rhs);
            let y: Vec<f64> = z[n..].iter().map(|v| -eps * v).collect();
            let size = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            (y.iter().all(|v| v.is_finite()) && size(&y) > INCONSISTENT * size(r)).then_some(y)
        })
        .collect();
    Some(orthonormalize(&ones, ys))
}

/// The amplitudes a of k modes and the forces nu of the self-stresses y_b
/// at the start of a branch that leaves like sqrt(Delta lambda): the
/// stationary points of (1/2) a^T Kr a subject to h_b(a) = yc_b + (1/2)
/// a^T M_b a = 0 (Kr = V^T K V, M_b = V^T G_b V with G_b = sum_j y_bj Hess
/// c_j, yc_b = y_b . c at the moved state), i.e. (Kr + sum_b nu_b M_b) a = 0
/// and h(a) = 0, by Newton with a backtracking line search on |F| from
/// (a0, nu0) (least-squares steps where the Jacobian is singular). None if
/// it does not converge to 1e-10 of |F(a0, nu0)|.
pub fn match_amplitudes(
    kr: &DMatrix<f64>,
    ms: &[DMatrix<f64>],
    yc: &[f64],
    a0: DVector<f64>,
    nu0: DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let (k, nb) = (kr.nrows(), ms.len());
    let residual = |a: &DVector<f64>, nu: &DVector<f64>| {
        let mut stiff = kr.clone();
        for (m, v) in ms.iter().zip(nu.iter()) {
            stiff += m * *v;
        }
        let mut f = DVector::zeros(k + nb);
        f.rows_mut(0, k).copy_from(&(&stiff * a));
        for b in 0..nb {
            f[k + b] = yc[b] + 0.5 * a.dot(&(&ms[b] * a));
        }
        (f, stiff)
    };
    let (mut a, mut nu) = (a0, nu0);
    let (mut f, mut stiff) = residual(&a, &nu);
    let f0 = f.norm();
    for _ in 0..100 {
        if f.norm() <= 1e-10 * f0 {
            return Some((a, nu));
        }
        let mut jac = DMatrix::zeros(k + nb, k + nb);
        jac.view_mut((0, 0), (k, k)).copy_from(&stiff);
        for b in 0..nb {
            let col = &ms[b] * &a;
            jac.view_mut((0, k + b), (k, 1)).copy_from(&col);
            jac.view_mut((k + b, 0), (1, k)).copy_from(&col.transpose());
        }
        let step = jac.svd(true, true).solve(&(-&f), 1e-12).ok()?;
        let mut alpha = 1.0;
        loop {
            let at = &a + step.rows(0, k) * alpha;
            let nut = &nu + step.rows(k, nb) * alpha;
            let (ft, st) = residual(&at, &nut);
            if ft.norm() < f.norm() || alpha < 1e-6 {
                (a, nu, f, stiff) = (at, nut, ft, st);
                break;
            }
            alpha *= 0.5;
        }
    }
    (f.norm() <= 1e-10 * f0).then_some((a, nu))
}

/// The KKT values of G = K(mult + dmult) - K(mult) at one evaluation: the
/// geometric stiffness sum_j dmult_j Hess c_j (primal block; exact, K is
/// linear in the multipliers).
pub fn multiplier_pencil<P: EquilibriumProblem>(
    p: &P,
    ev: &P::Evaluation,
    mult: &[f64],
    dmult: &[f64],
) -> Vec<f64> {
    let shifted: Vec<f64> = mult.iter().zip(dmult).map(|(a, b)| a + b).collect();
    let k1 = p.kkt_values(ev, &shifted, 0.0, 0.0);
    let k0 = p.kkt_values(ev, mult, 0.0, 0.0);
    k1.iter().zip(k0.iter()).map(|(a, b)| a - b).collect()
}

/// The KKT values of G = dK/dlambda along the path's tangent `dz` at `st`
/// (loads, positions and multipliers all moving), by a forward difference over
/// 1e-6 in lambda.
pub fn path_pencil<P: EquilibriumProblem>(p: &P, st: &P::State, dz: &[f64]) -> Vec<f64> {
    let t = 1e-6;
    let ev0 = p.evaluate(st, Derivatives::Hessian);
    let k0 = p.kkt_values(&ev0, p.multipliers(st), 0.0, 0.0);
    let mut moved = trial(p, st, dz, t);
    let lambda = p.lambda(st);
    p.set_lambda(&mut moved, lambda + t);
    let ev1 = p.evaluate(&moved, Derivatives::Hessian);
    let k1 = p.kkt_values(&ev1, p.multipliers(&moved), 0.0, 0.0);
    k1.iter().zip(k0.iter()).map(|(a, b)| (a - b) / t).collect()
}

/// The primal block of the symmetric KKT-slot matrix `vals` times `v` (n values).
pub fn primal_product<P: EquilibriumProblem>(p: &mut P, vals: &[f64], v: &[f64]) -> Vec<f64> {
    let n = p.n_unknowns();
    let mut z = v.to_vec();
    z.resize(n + p.n_constraints(), 0.0);
    let (mut out, _) = p.factorization().pattern.sym_matvec_with_abs(vals, &z);
    out.truncate(n);
    out
}

/// a . D b, D the diagonal metric `metric`.
pub fn dot_in(metric: &[f64], a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(metric)
        .map(|((x, y), d)| x * y * d)
        .sum()
}

/// Orthonormalize in the metric D (modified Gram-Schmidt, twice); columns
/// that are dependent (norm below 1e-10 of their start) are dropped.
fn orthonormalize(metric: &[f64], vs: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(vs.len());
    for mut v in vs {
        let n0 = dot_in(metric, &v, &v).sqrt();
        for _ in 0..2 {
            for u in &out {
                let c = dot_in(metric, u, &v);
                for (x, y) in v.iter_mut().zip(u) {
                    *x -= c * y;
                }
            }
        }
        let nv = dot_in(metric, &v, &v).sqrt();
        if nv.is_finite() && nv > 1e-10 * n0 {
            out.push(v.iter().map(|x| x / nv).collect());
        }
    }
    out
}

/// The `count` lowest positive critical loads of the pencil (K + P G) on ker A
/// at `ev` (K with the multipliers `mult`; G's KKT values `g`), with their
/// modes chosen inside multiple eigenvalues by the `reference` fields (unknown
/// space, module doc). Fewer when fewer are positive; empty if K cannot be
/// factored.
pub fn buckling_modes<P: EquilibriumProblem>(
    p: &mut P,
    ev: &P::Evaluation,
    mult: &[f64],
    g: &[f64],
    count: usize,
    reference: &[Vec<f64>],
) -> Vec<BucklingMode> {
    let Some((kvals, _)) = factor_regularized(p, ev, mult) else {
        return Vec::new();
    };
    buckling_modes_factored(p, &kvals, g, count, reference)
}

/// [`buckling_modes`] with K already factored at `kvals` (the KKT values the
/// factorization holds): with the compliance of the rate problem, or plain
/// where K is regular on ker A (`continuation::linear_buckling`: the
/// compliance's stiffness 1/eps grows like N^3 and its round-off spoils the
/// solves on fine meshes).
pub fn buckling_modes_factored<P: EquilibriumProblem>(
    p: &mut P,
    kvals: &[f64],
    g: &[f64],
    count: usize,
    reference: &[Vec<f64>],
) -> Vec<BucklingMode> {
    let n = p.n_unknowns();
    let m = p.n_constraints();
    let metric = p.metric().to_vec();
    let block = (count + 4).min(n);
    // fixed, independent start vectors (no random numbers)
    let mut vs: Vec<Vec<f64>> = (0..block)
        .map(|j| {
            (0..n)
                .map(|i| (0.61 * ((i + 1) * (j + 1)) as f64 + 0.3 * j as f64).sin() + 0.1)
                .collect()
        })
        .collect();
    let mut theta_old: Vec<f64> = Vec::new();
    let mut ritz: Vec<(f64, Vec<f64>)> = Vec::new();
    for _ in 0..300 {
        // W = K^-1 (-G V) on ker A
        let ws: Vec<Vec<f64>> = vs
            .iter()
            .map(|v| {
                let mut rhs: Vec<f64> = primal_product(p, g, v).iter().map(|x| -x).collect();
                rhs.resize(n + m, 0.0);
                let mut w = p.factorization().solve(kvals, &rhs);
                w.truncate(n);
                w
            })
            .collect();
        if ws.iter().flatten().any(|x| !x.is_finite()) {
            return Vec::new();
        }
        let ws = orthonormalize(&metric, ws);
        let b = ws.len();
        if b == 0 {
            return Vec::new();
        }
        let kw: Vec<Vec<f64>> = ws.iter().map(|w| primal_product(p, kvals, w)).collect();
        let gw: Vec<Vec<f64>> = ws.iter().map(|w| primal_product(p, g, w)).collect();
        let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(x, y)| x * y).sum::<f64>();
        let kr = DMatrix::from_fn(b, b, |i, j| {
            0.5 * (dot(&ws[i], &kw[j]) + dot(&ws[j], &kw[i]))
        });
        let gr = DMatrix::from_fn(b, b, |i, j| {
            -0.5 * (dot(&ws[i], &gw[j]) + dot(&ws[j], &gw[i]))
        });
        let Some(chol) = kr.cholesky() else {
            return Vec::new();
        };
        let l = chol.l();
        let Some(linv) = l.clone().try_inverse() else {
            return Vec::new();
        };
        let c = &linv * &gr * linv.transpose();
        let eig = SymmetricEigen::new(0.5 * (&c + c.transpose()));
        let mut order: Vec<usize> = (0..b).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        // Ritz vectors V = W L^-T u
        let coef = linv.transpose() * &eig.eigenvectors;
        ritz = order
            .iter()
            .map(|&k| {
                let mut v = vec![0.0; n];
                for (i, w) in ws.iter().enumerate() {
                    let a = coef[(i, k)];
                    for (x, y) in v.iter_mut().zip(w) {
                        *x += a * y;
                    }
                }
                (eig.eigenvalues[k], v)
            })
            .collect();
        let theta: Vec<f64> = ritz.iter().take(count).map(|r| r.0).collect();
        let top = theta
            .first()
            .map_or(0.0, |t| t.abs())
            .max(f64::MIN_POSITIVE);
        let settled = theta_old.len() == theta.len()
            && theta
                .iter()
                .zip(&theta_old)
                .all(|(a, b)| (a - b).abs() <= 1e-10 * top);
        theta_old = theta;
        vs = ritz.iter().map(|r| r.1.clone()).collect();
        if settled {
            break;
        }
    }
    choose_in_clusters(&metric, ritz, count, reference)
}

/// The modes of the positive Ritz values, the largest 1/P first, with the
/// choice inside multiple eigenvalues and the sign rule of the module doc.
fn choose_in_clusters(
    metric: &[f64],
    ritz: Vec<(f64, Vec<f64>)>,
    count: usize,
    reference: &[Vec<f64>],
) -> Vec<BucklingMode> {
    let positive: Vec<(f64, Vec<f64>)> = ritz.into_iter().filter(|r| r.0 > 0.0).collect();
    let mut out: Vec<BucklingMode> = Vec::new();
    let mut i = 0;
    while i < positive.len() && out.len() < count {
        let theta = positive[i].0;
        let mut j = i + 1;
        while j < positive.len() && (positive[j].0 - theta).abs() <= CLUSTER * theta {
            j += 1;
        }
        let span = orthonormalize(metric, positive[i..j].iter().map(|r| r.1.clone()).collect());
        // the eigenspace's modes: the reference fields' projections, then the rest of the span
        let mut chosen: Vec<Vec<f64>> = Vec::new();
        let candidates = reference
            .iter()
            .filter_map(|f| {
                let mut v = vec![0.0; f.len()];
                for u in &span {
                    let c = dot_in(metric, u, f);
                    for (x, y) in v.iter_mut().zip(u) {
                        *x += c * y;
                    }
                }
                // a field (almost) orthogonal to the eigenspace chooses nothing
                let significant = dot_in(metric, &v, &v) > 1e-12 * dot_in(metric, f, f);
                significant.then_some(v)
            })
            .chain(span.iter().cloned());
        for v in candidates {
            if chosen.len() == span.len() {
                break;
            }
            let mut all = chosen.clone();
            all.push(v);
            let ortho = orthonormalize(metric, all);
            if ortho.len() > chosen.len() {
                chosen.push(ortho.last().unwrap().clone());
            }
        }
        for v in chosen {
            out.push(BucklingMode {
                load: 1.0 / theta,
                mode: signed(metric, v, reference),
            });
        }
        i = j;
    }
    out.truncate(count);
    out
}

/// The sign rule: positive projection on the first reference field the mode
/// has a part of (more than 1e-6 of its norm), else its largest component positive.
fn signed(metric: &[f64], mut v: Vec<f64>, reference: &[Vec<f64>]) -> Vec<f64> {
    if reference_sign(metric, &v, reference) < 0.0 {
        for x in &mut v {
            *x = -*x;
        }
    }
    v
}

/// The sign (+1 or -1) that the rule of [`signed`] gives `v`: that of its
/// D-projection on the first reference field it has a part of (more than
/// 1e-6 of its norm), else that of its largest component. The first step's
/// mode choice and the escape's tie rule (`continuation::saddle`) share it.
pub fn reference_sign(metric: &[f64], v: &[f64], reference: &[Vec<f64>]) -> f64 {
    let nv = dot_in(metric, v, v).sqrt();
    let by_field = reference.iter().find_map(|f| {
        let nf = dot_in(metric, f, f).sqrt();
        let c = dot_in(metric, v, f);
        (c.abs() > 1e-6 * nv * nf).then_some(c)
    });
    let s = by_field.unwrap_or_else(|| {
        v.iter()
            .copied()
            .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a })
    });
    if s < 0.0 {
        -1.0
    } else {
        1.0
    }
}
