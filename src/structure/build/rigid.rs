//! The last check of building a structure: no rigid motion is left free.

use super::BuildError;
use crate::structure::constraints::LinearConstraint;
use crate::structure::{Constraint, State, Structure};
use nalgebra::{DMatrix, Vector3};

/// Reject a structure that can move rigidly: each of the six infinitesimal rigid
/// motions of each connected group of rods must change some prescribed
/// coordinate or fixed body rotation.
pub fn check_rigid_modes(s: &Structure, st: &State) -> Result<(), BuildError> {
    let groups = connected_groups(s);
    for group in groups {
        let pts: Vec<usize> = group
            .iter()
            .flat_map(|&r| s.rods[r].points.iter().copied())
            .collect();
        let c0 = pts.iter().map(|&p| st.x[p]).sum::<Vector3<f64>>() / pts.len() as f64;
        let mut rows: Vec<[f64; 6]> = Vec::new();
        for p in &s.prescribed {
            let pt = p.dof / 3;
            if !pts.contains(&pt) {
                continue;
            }
            let k = p.dof % 3;
            let r = st.x[pt] - c0;
            let mut row = [0.0; 6];
            row[k] = 1.0;
            for a in 0..3 {
                let mut w = Vector3::zeros();
                w[a] = 1.0;
                row[3 + a] = w.cross(&r)[k];
            }
            rows.push(row);
        }
        for c in &s.constraints {
            if let Constraint::Linear(LinearConstraint { terms, .. }) = c {
                let mut row = [0.0; 6];
                for &(dof, a) in terms {
                    let pt = dof / 3;
                    if dof >= 3 * s.n_points || !pts.contains(&pt) {
                        continue;
                    }
                    let k = dof % 3;
                    let r = st.x[pt] - c0;
                    row[k] += a;
                    for ax in 0..3 {
                        let mut w = Vector3::zeros();
                        w[ax] = 1.0;
                        row[3 + ax] += a * w.cross(&r)[k];
                    }
                }
                rows.push(row);
            }
        }
        for (b, body) in s.bodies.iter().enumerate() {
            if !pts.contains(&body.point) {
                continue;
            }
            let f = st.body_frames[b];
            for k in 0..3 {
                if !body.rotation_free[k] {
                    let mut row = [0.0; 6];
                    for a in 0..3 {
                        row[3 + a] = f[(a, k)];
                    }
                    rows.push(row);
                }
            }
        }
        // a torsion-locked edge: a rigid rotation w turns its material angle by w.t
        for &r in &group {
            for &e in &s.rods[r].edges {
                if s.twist_locked.contains(&e) {
                    let ed = &s.edges[e];
                    let t = (st.x[ed.head] - st.x[ed.tail]).normalize();
                    rows.push([0.0, 0.0, 0.0, t[0], t[1], t[2]]);
                }
            }
        }
        let m = DMatrix::from_fn(rows.len().max(1), 6, |i, j| {
            rows.get(i).map_or(0.0, |r| r[j])
        });
        let names: Vec<&str> = group.iter().map(|&r| s.rods[r].name.as_str()).collect();
        let Some(sv) = (m.iter().all(|v| v.is_finite()))
            .then(|| m.clone().try_svd(false, true, 1e-15, 1000))
            .flatten()
        else {
            return Err(BuildError::IllPosed(format!(
                "rods {names:?}: the geometry is not finite"
            )));
        };
        let Some(vt) = sv.v_t.clone() else {
            return Err(BuildError::IllPosed(format!(
                "rods {names:?}: the rigid-motion check failed"
            )));
        };
        let smax = sv.singular_values.max().max(1e-300);
        for (i, &sig) in sv.singular_values.iter().enumerate() {
            if sig < 1e-9 * smax || rows.is_empty() {
                let v = vt.row(i);
                if blocked_at_second_order(s, st, &pts, c0, Vector3::new(v[3], v[4], v[5])) {
                    continue;
                }
                let what = if v.columns(0, 3).norm() > v.columns(3, 3).norm() {
                    "translation"
                } else {
                    "rotation"
                };
                return Err(BuildError::IllPosed(format!(
                    "rods {names:?} can move rigidly (a free {what}): the supports do not determine the equilibrium; fix more translation components or rotations"
                )));
            }
        }
        if rows.len() < 6 {
            return Err(BuildError::IllPosed(format!(
                "rods {names:?} can move rigidly: the supports do not determine the equilibrium"
            )));
        }
    }
    Ok(())
}

/// A rotation w (about an axis through c0) that leaves the prescribed
/// coordinates unchanged at first order may still move them at second order,
/// (w x (w x r))/2: then it is not a rigid motion of the constrained problem
/// (e.g. the tilt of a single helix with Case 3 ends, whose energy changes at
/// rate F h: E(beta) = E(h/cos beta), d2E/dbeta2 = F h), and the problem is well posed.
fn blocked_at_second_order(
    s: &Structure,
    st: &State,
    pts: &[usize],
    c0: Vector3<f64>,
    w: Vector3<f64>,
) -> bool {
    let wn = w.norm();
    if wn < 1e-6 {
        return false;
    }
    let second = |p: usize| w.cross(&w.cross(&(st.x[p] - c0))) * 0.5;
    let tol = 1e-9 * s.reference_length * wn * wn;
    let mut blocked = s
        .prescribed
        .iter()
        .filter(|p| pts.contains(&(p.dof / 3)))
        .any(|p| second(p.dof / 3)[p.dof % 3].abs() > tol);
    for c in &s.constraints {
        if let Constraint::Linear(LinearConstraint { terms, .. }) = c {
            let v: f64 = terms
                .iter()
                .filter(|t| t.0 < 3 * s.n_points)
                .map(|&(d, a)| a * second(d / 3)[d % 3])
                .sum();
            blocked |= v.abs() > tol;
        }
    }
    blocked
}

/// Groups of rods connected through shared points.
pub fn connected_groups(s: &Structure) -> Vec<Vec<usize>> {
    let n = s.rods.len();
    let mut owner = vec![usize::MAX; s.n_points];
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut r = i;
        while p[r] != r {
            r = p[r];
        }
        p[i] = r;
        r
    }
    for (r, rod) in s.rods.iter().enumerate() {
        for &p in &rod.points {
            if owner[p] == usize::MAX {
                owner[p] = r;
            } else {
                let (a, b) = (find(&mut parent, owner[p]), find(&mut parent, r));
                parent[a] = b;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut root_index = vec![usize::MAX; n];
    for r in 0..n {
        let root = find(&mut parent, r);
        if root_index[root] == usize::MAX {
            root_index[root] = groups.len();
            groups.push(vec![]);
        }
        groups[root_index[root]].push(r);
    }
    groups
}
