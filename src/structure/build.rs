//! Building a [`Structure`] and its initial [`State`] from rods, supports and loads.
//!
//! Each rod of N edges gets N+1 points at equal arc length (a polyline keeps its
//! points). Edge frames come from the curve's directors at the edge midpoints,
//! made normal to the chord. A rod end whose rotation is constrained (clamped or
//! about_d2) gets a rigid body with the curve's exact end frame, and a half-cell
//! stencil (Voronoi length l/2) between that frame and the end edge: the end
//! half-cells keep the scheme second order (errata: dropping them is first order).

use super::*;
use crate::energy::model::Material;
use crate::geometry::curves::{frame_from, Curve};
use nalgebra::{DMatrix, Matrix3, Vector3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotationBc {
    Clamped,
    AboutD2,
    Free,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rest {
    Initial,
    Straight,
}

#[derive(Clone, Debug)]
pub struct RodSpec {
    pub name: String,
    pub curve: Curve,
    pub n_edges: usize,
}

#[derive(Clone, Debug)]
pub struct SupportSpec {
    pub rod: usize,
    pub at_end: bool,
    /// Fixed translation components.
    pub fixed: [bool; 3],
    pub rotation: RotationBc,
    pub moves: Vector3<f64>,
    pub rotate: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct LoadSpec {
    pub rod: usize,
    pub at_end: bool,
    pub force: Vector3<f64>,
}

/// An error in the set-up that makes the problem ill-posed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("{0}")]
    IllPosed(String),
}

pub fn build(
    rods: &[RodSpec],
    supports: &[SupportSpec],
    loads: &[LoadSpec],
    material: Material,
    rest: Rest,
) -> Result<(Structure, State), BuildError> {
    let mut x: Vec<Vector3<f64>> = Vec::new();
    let mut edges = Vec::new();
    let mut frames: Vec<Matrix3<f64>> = Vec::new();
    let mut out_rods = Vec::new();
    for (r, spec) in rods.iter().enumerate() {
        let len = spec.curve.length();
        let (s_nodes, pts): (Vec<f64>, Vec<Vector3<f64>>) = match &spec.curve {
            Curve::Polyline { points, .. } => {
                let mut s = vec![0.0];
                for w in points.windows(2) {
                    s.push(s.last().unwrap() + (w[1] - w[0]).norm());
                }
                (s, points.clone())
            }
            c => {
                let s: Vec<f64> = (0..=spec.n_edges)
                    .map(|k| len * k as f64 / spec.n_edges as f64)
                    .collect();
                let p = c.sample(&s);
                (s, p)
            }
        };
        let first = x.len();
        x.extend(pts.iter().copied());
        let poly_frames = spec.curve.polyline_frames();
        let mut rod_edges = Vec::new();
        for k in 0..pts.len() - 1 {
            let (tail, head) = (first + k, first + k + 1);
            let e = x[head] - x[tail];
            let f = if poly_frames.is_empty() {
                let (_, d2) = spec.curve.directors(0.5 * (s_nodes[k] + s_nodes[k + 1]));
                frame_from(&e, &d2)
            } else {
                poly_frames[k]
            };
            rod_edges.push(edges.len());
            edges.push(Edge {
                tail,
                head,
                rest_length: e.norm(),
                rod: r,
            });
            frames.push(f);
        }
        out_rods.push(Rod {
            name: spec.name.clone(),
            points: (first..first + pts.len()).collect(),
            edges: rod_edges,
            s_nodes,
            length: len,
            start_body: None,
            end_body: None,
        });
    }

    // Supports: prescribed coordinates and end bodies.
    let n_points = x.len();
    let mut bodies = Vec::new();
    let mut body_frames = Vec::new();
    let mut prescribed_mask = vec![None::<f64>; 3 * n_points];
    let mut support_info = Vec::new();
    for sp in supports {
        let rod = &mut out_rods[sp.rod];
        let point = if sp.at_end {
            *rod.points.last().unwrap()
        } else {
            rod.points[0]
        };
        for k in 0..3 {
            if sp.fixed[k] {
                prescribed_mask[3 * point + k] = Some(sp.moves[k]);
            }
        }
        let mut body = None;
        if sp.rotation != RotationBc::Free {
            let edge_frame = if sp.at_end {
                frames[*rod.edges.last().unwrap()]
            } else {
                frames[rod.edges[0]]
            };
            let f = match &rods[sp.rod].curve {
                Curve::Polyline { .. } => edge_frame,
                c => {
                    let (t, d2) = c.directors(if sp.at_end { rod.length } else { 0.0 });
                    frame_from(&t, &d2)
                }
            };
            let b = bodies.len();
            bodies.push(Body {
                point,
                rotation_free: [false, sp.rotation == RotationBc::AboutD2, false],
                pin_free: false,
                rotate: sp.rotate,
            });
            body_frames.push(f);
            if sp.at_end {
                rod.end_body = Some(b);
            } else {
                rod.start_body = Some(b);
            }
            body = Some(b);
        }
        support_info.push(SupportInfo {
            rod: sp.rod,
            at_end: sp.at_end,
            point,
            body,
            moves: sp.moves,
        });
    }

    // Stencils: start half-cell, interior vertices, end half-cell.
    let mut stencils = Vec::new();
    for (r, rod) in out_rods.iter().enumerate() {
        let l = |k: usize| edges[rod.edges[k]].rest_length;
        let ne = rod.edges.len();
        let body_side = |b: usize| Side::Body {
            body: b,
            attach: Matrix3::identity(),
            pinned: false,
        };
        if let Some(b) = rod.start_body {
            stencils.push(Stencil {
                a: body_side(b),
                b: Side::Edge(rod.edges[0]),
                length: 0.5 * l(0),
                rest: [0.0; 3],
                rod: r,
                s: 0.0,
            });
        }
        for k in 1..ne {
            stencils.push(Stencil {
                a: Side::Edge(rod.edges[k - 1]),
                b: Side::Edge(rod.edges[k]),
                length: 0.5 * (l(k - 1) + l(k)),
                rest: [0.0; 3],
                rod: r,
                s: rod.s_nodes[k],
            });
        }
        if let Some(b) = rod.end_body {
            stencils.push(Stencil {
                a: Side::Edge(rod.edges[ne - 1]),
                b: body_side(b),
                length: 0.5 * l(ne - 1),
                rest: [0.0; 3],
                rod: r,
                s: rod.length,
            });
        }
    }

    // Degrees of freedom.
    let n_edges = edges.len();
    let n_bodies = bodies.len();
    let reference_length = out_rods.iter().map(|r| r.length).fold(0.0, f64::max);
    let mut dofs = DofMap {
        n_points,
        n_edges,
        n_bodies,
        unknown: vec![],
        free: vec![],
        weight: vec![],
    };
    let mut point_weight = vec![0.0; n_points];
    for e in &edges {
        point_weight[e.tail] += 0.5 * e.rest_length / reference_length;
        point_weight[e.head] += 0.5 * e.rest_length / reference_length;
    }
    let mut weight = vec![0.0; dofs.n_full()];
    let mut is_free = vec![true; dofs.n_full()];
    let mut prescribed = Vec::new();
    for p in 0..n_points {
        for k in 0..3 {
            weight[3 * p + k] = point_weight[p];
            if let Some(delta) = prescribed_mask[3 * p + k] {
                is_free[3 * p + k] = false;
                prescribed.push(Prescribed {
                    dof: 3 * p + k,
                    base: x[p][k],
                    delta,
                });
            }
        }
    }
    for (e, ed) in edges.iter().enumerate() {
        weight[dofs.theta(e)] = ed.rest_length / reference_length;
    }
    for (b, body) in bodies.iter().enumerate() {
        for k in 0..4 {
            let i = dofs.body(b, k);
            weight[i] = point_weight[body.point];
            is_free[i] = if k < 3 {
                body.rotation_free[k]
            } else {
                body.pin_free
            };
        }
    }
    let mut unknown = vec![None; dofs.n_full()];
    let mut free = Vec::new();
    for i in 0..dofs.n_full() {
        if is_free[i] {
            unknown[i] = Some(free.len());
            free.push(i);
        }
    }
    dofs.unknown = unknown;
    dofs.free = free;
    dofs.weight = weight;

    let constraints: Vec<Constraint> = (0..n_edges)
        .filter(|&e| {
            (0..3).any(|k| is_free[3 * edges[e].tail + k] || is_free[3 * edges[e].head + k])
        })
        .map(|edge| Constraint::Inextensible { edge })
        .collect();

    let loads = loads
        .iter()
        .map(|l| {
            let rod = &out_rods[l.rod];
            Load {
                point: if l.at_end {
                    *rod.points.last().unwrap()
                } else {
                    rod.points[0]
                },
                force: l.force,
            }
        })
        .collect();

    let reference_stiffness = material.reference_stiffness();
    let mut structure = Structure {
        n_points,
        edges,
        bodies,
        rods: out_rods,
        stencils,
        constraints,
        prescribed,
        loads,
        supports: support_info,
        material,
        dofs,
        reference_length,
        reference_stiffness,
    };
    let n_st = structure.stencils.len();
    let n_c = structure.constraints.len();
    let mut state = State {
        lambda: 0.0,
        x,
        theta: vec![0.0; n_edges],
        t_ref: frames.iter().map(|f| f.column(2).into()).collect(),
        u_ref: frames.iter().map(|f| f.column(0).into()).collect(),
        body_frames,
        pin_angles: vec![0.0; n_bodies],
        windings: vec![0; n_st],
        twist: vec![0.0; n_st],
        multipliers: vec![0.0; n_c],
    };
    for i in 0..n_st {
        state.twist[i] = state.strains(&structure, i)[2] * structure.stencils[i].length;
    }
    if rest == Rest::Initial {
        for i in 0..n_st {
            structure.stencils[i].rest = state.strains(&structure, i);
        }
    }
    check_rigid_modes(&structure, &state)?;
    Ok((structure, state))
}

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
        let c = pts.iter().map(|&p| st.x[p]).sum::<Vector3<f64>>() / pts.len() as f64;
        let mut rows: Vec<[f64; 6]> = Vec::new();
        for p in &s.prescribed {
            let pt = p.dof / 3;
            if !pts.contains(&pt) {
                continue;
            }
            let k = p.dof % 3;
            let r = st.x[pt] - c;
            let mut row = [0.0; 6];
            row[k] = 1.0;
            for a in 0..3 {
                let mut w = Vector3::zeros();
                w[a] = 1.0;
                row[3 + a] = w.cross(&r)[k];
            }
            rows.push(row);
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
        let m = DMatrix::from_fn(rows.len().max(1), 6, |i, j| {
            rows.get(i).map_or(0.0, |r| r[j])
        });
        let sv = m.svd(false, true);
        let vt = sv.v_t.unwrap();
        let smax = sv.singular_values.max().max(1e-300);
        let names: Vec<&str> = group.iter().map(|&r| s.rods[r].name.as_str()).collect();
        for (i, &sig) in sv.singular_values.iter().enumerate() {
            if sig < 1e-9 * smax || rows.is_empty() {
                let v = vt.row(i);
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
