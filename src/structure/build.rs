//! Building a [`Structure`] and its initial [`State`] from rods, joints,
//! supports and loads.
//!
//! Meshing: a rod is cut at the arc lengths of its joints; each piece gets a
//! share of the rod's N edges proportional to its length (at least one), with
//! nodes at equal arc length on the curve (a polyline keeps its points). Edge
//! frames come from the curve's directors at the edge midpoints, made normal to
//! the chord.
//!
//! Rigid bodies: a rod end whose rotation is constrained (clamped or about_d2)
//! gets a body with the curve's exact end frame, and a half-cell stencil (Voronoi
//! length l/2) between that frame and the end edge: the end half-cells keep the
//! scheme second order (errata: dropping them is first order). A joint merges the
//! two rods' nodes into one point (no relative translation, exactly) and puts a
//! body there with the first rod's frame; each rod meets it through two
//! half-cells, one on each side, so the moment jump at the joint is never
//! straddled by a stencil. The second rod is attached with its own relative
//! frame: through the pin angle about the body's d2 (pin), rigidly (weld), or to
//! a second body of its own at the same point (ball).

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

/// A joint between two rods at arc lengths `s`.
#[derive(Clone, Debug)]
pub struct JointSpec {
    pub rods: [usize; 2],
    pub s: [f64; 2],
    pub kind: JointKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Pin,
    Ball,
    Weld,
}

/// Everything a structure is built from.
#[derive(Clone, Debug)]
pub struct Network {
    pub rods: Vec<RodSpec>,
    pub joints: Vec<JointSpec>,
    pub supports: Vec<SupportSpec>,
    pub loads: Vec<LoadSpec>,
    pub material: Material,
    pub rest: Rest,
    /// Remove the rigid translations along axes that no support fixes, by fixing
    /// the mean of the supported points' coordinate there (Case 3 of the paper).
    pub remove_free_translations: bool,
}

/// A rod, its supports and loads, without joints (the common case).
pub fn build(
    rods: &[RodSpec],
    supports: &[SupportSpec],
    loads: &[LoadSpec],
    material: Material,
    rest: Rest,
) -> Result<(Structure, State), BuildError> {
    build_network(&Network {
        rods: rods.to_vec(),
        joints: vec![],
        supports: supports.to_vec(),
        loads: loads.to_vec(),
        material,
        rest,
        remove_free_translations: false,
    })
}

/// Node arc lengths of a rod: cut at `cuts`, N edges shared out by length.
fn node_arc_lengths(len: f64, n_edges: usize, cuts: &[f64]) -> Vec<f64> {
    let mut br: Vec<f64> = vec![0.0, len];
    for &c in cuts {
        if c > 1e-12 * len && c < len * (1.0 - 1e-12) {
            br.push(c);
        }
    }
    br.sort_by(|a, b| a.total_cmp(b));
    br.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * len);
    let mut s = vec![0.0];
    for w in br.windows(2) {
        let k = ((n_edges as f64 * (w[1] - w[0]) / len).round() as usize).max(1);
        for j in 1..=k {
            s.push(w[0] + (w[1] - w[0]) * j as f64 / k as f64);
        }
    }
    s
}

/// Index of the node at arc length `s` (nodes include every cut).
fn node_at(s_nodes: &[f64], s: f64) -> usize {
    s_nodes
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - s).abs().total_cmp(&(b.1 - s).abs()))
        .map(|x| x.0)
        .unwrap_or(0)
}

pub fn build_network(net: &Network) -> Result<(Structure, State), BuildError> {
    let rods = &net.rods;
    // 1. nodes of every rod (own points first, merged at joints below)
    let mut x: Vec<Vector3<f64>> = Vec::new();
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
                let cuts: Vec<f64> = net
                    .joints
                    .iter()
                    .flat_map(|j| (0..2).filter(move |&k| j.rods[k] == r).map(move |k| j.s[k]))
                    .collect();
                let s = node_arc_lengths(len, spec.n_edges, &cuts);
                let p = c.sample(&s);
                (s, p)
            }
        };
        let first = x.len();
        x.extend(pts.iter().copied());
        out_rods.push(Rod {
            name: spec.name.clone(),
            points: (first..first + pts.len()).collect(),
            edges: vec![],
            s_nodes,
            length: len,
            start_body: None,
            end_body: None,
        });
    }
    // 2. merge the joints' nodes: rod B's node becomes rod A's point
    let mut alias: Vec<usize> = (0..x.len()).collect();
    fn root(a: &mut [usize], mut i: usize) -> usize {
        while a[i] != i {
            i = a[i];
        }
        i
    }
    let mut joint_nodes = Vec::new();
    for (ji, j) in net.joints.iter().enumerate() {
        let [ra, rb] = j.rods;
        let ka = node_at(&out_rods[ra].s_nodes, j.s[0]);
        let kb = node_at(&out_rods[rb].s_nodes, j.s[1]);
        let (pa, pb) = (out_rods[ra].points[ka], out_rods[rb].points[kb]);
        let gap = (x[pa] - x[pb]).norm();
        let scale = out_rods[ra].length.max(out_rods[rb].length);
        if gap > 1e-9 * scale {
            return Err(BuildError::IllPosed(format!(
                "joint {ji}: rods {:?} and {:?} are {gap:e} apart at s = {:?}; a joint ties points that coincide",
                out_rods[ra].name, out_rods[rb].name, j.s
            )));
        }
        let (a, b) = (root(&mut alias, pa), root(&mut alias, pb));
        if a != b {
            alias[b] = a;
        }
        joint_nodes.push((ka, kb));
    }
    let roots: Vec<usize> = (0..x.len()).map(|i| root(&mut alias, i)).collect();
    let mut renumber = vec![usize::MAX; x.len()];
    let mut xs = Vec::new();
    for i in 0..x.len() {
        if roots[i] == i {
            renumber[i] = xs.len();
            xs.push(x[i]);
        }
    }
    for rod in out_rods.iter_mut() {
        for p in rod.points.iter_mut() {
            *p = renumber[roots[*p]];
        }
    }
    let x = xs;
    let n_points = x.len();

    // 3. edges and their frames
    let mut edges = Vec::new();
    let mut frames: Vec<Matrix3<f64>> = Vec::new();
    for (r, spec) in rods.iter().enumerate() {
        let poly_frames = spec.curve.polyline_frames();
        let rod = &mut out_rods[r];
        for k in 0..rod.points.len() - 1 {
            let (tail, head) = (rod.points[k], rod.points[k + 1]);
            let e = x[head] - x[tail];
            let f = if poly_frames.is_empty() {
                let (_, d2) = spec
                    .curve
                    .directors(0.5 * (rod.s_nodes[k] + rod.s_nodes[k + 1]));
                frame_from(&e, &d2)
            } else {
                poly_frames[k]
            };
            rod.edges.push(edges.len());
            edges.push(Edge {
                tail,
                head,
                rest_length: e.norm(),
                rod: r,
            });
            frames.push(f);
        }
    }
    // the curve's frame of rod r at node k (exact for curves, edge frame for polylines)
    let node_frame = |r: usize, k: usize| -> Matrix3<f64> {
        let rod = &out_rods[r];
        match &rods[r].curve {
            Curve::Polyline { .. } => frames[rod.edges[k.min(rod.edges.len() - 1)]],
            c => {
                let (t, d2) = c.directors(rod.s_nodes[k]);
                frame_from(&t, &d2)
            }
        }
    };

    // 4. bodies: joints first, then supports
    let mut bodies: Vec<Body> = Vec::new();
    let mut body_frames: Vec<Matrix3<f64>> = Vec::new();
    // per rod, per node: the body side the rod meets there
    let mut joint_info: Vec<JointInfo> = Vec::new();
    let mut attach_at: Vec<Vec<Option<Side>>> = out_rods
        .iter()
        .map(|r| vec![None; r.points.len()])
        .collect();
    for (ji, (j, &(ka, kb))) in net.joints.iter().zip(&joint_nodes).enumerate() {
        let [ra, rb] = j.rods;
        let (fa, fb) = (node_frame(ra, ka), node_frame(rb, kb));
        let point = out_rods[ra].points[ka];
        let b = bodies.len();
        bodies.push(Body {
            point,
            rotation_free: [true; 3],
            pin_free: j.kind == JointKind::Pin,
            rotate: Vector3::zeros(),
        });
        body_frames.push(fa);
        attach_at[ra][ka] = Some(Side::Body {
            body: b,
            attach: Matrix3::identity(),
            pinned: false,
        });
        let second_body = if j.kind == JointKind::Ball { b + 1 } else { b };
        joint_info.push(JointInfo {
            rods: [ra, rb],
            s: j.s,
            point,
            bodies: [b, second_body],
        });
        match j.kind {
            JointKind::Pin | JointKind::Weld => {
                if j.kind == JointKind::Pin {
                    let (da, db): (Vector3<f64>, Vector3<f64>) =
                        (fa.column(1).into(), fb.column(1).into());
                    if da.dot(&db).abs() < 1.0 - 1e-6 {
                        return Err(BuildError::IllPosed(format!(
                            "joint {ji}: a pin needs the two rods' d2 directors to be parallel at the joint (angle {:.3} rad)",
                            da.dot(&db).clamp(-1.0, 1.0).acos()
                        )));
                    }
                }
                attach_at[rb][kb] = Some(Side::Body {
                    body: b,
                    attach: fa.transpose() * fb,
                    pinned: j.kind == JointKind::Pin,
                });
            }
            JointKind::Ball => {
                let b2 = bodies.len();
                bodies.push(Body {
                    point,
                    rotation_free: [true; 3],
                    pin_free: false,
                    rotate: Vector3::zeros(),
                });
                body_frames.push(fb);
                attach_at[rb][kb] = Some(Side::Body {
                    body: b2,
                    attach: Matrix3::identity(),
                    pinned: false,
                });
            }
        }
    }

    let mut prescribed_mask = vec![None::<f64>; 3 * n_points];
    let mut support_info: Vec<SupportInfo> = Vec::new();
    let mut end_bodies = Vec::new();
    for sp in &net.supports {
        let k_end = if sp.at_end {
            out_rods[sp.rod].points.len() - 1
        } else {
            0
        };
        let point = out_rods[sp.rod].points[k_end];
        for k in 0..3 {
            if sp.fixed[k] {
                prescribed_mask[3 * point + k] = Some(sp.moves[k]);
            }
        }
        let allowed = match sp.rotation {
            RotationBc::Clamped => [false; 3],
            RotationBc::AboutD2 => [false, true, false],
            RotationBc::Free => [true; 3],
        };
        let body = match &attach_at[sp.rod][k_end] {
            // an end that is also a joint: the condition acts on the joint's body
            Some(Side::Body { body, pinned, .. }) => {
                let b = *body;
                for k in 0..3 {
                    bodies[b].rotation_free[k] &= allowed[k];
                }
                if sp.rotation == RotationBc::Clamped && *pinned {
                    bodies[b].pin_free = false;
                }
                if sp.rotate.norm() > 0.0 {
                    bodies[b].rotate = sp.rotate;
                }
                Some(b)
            }
            _ if sp.rotation != RotationBc::Free => {
                let b = bodies.len();
                bodies.push(Body {
                    point,
                    rotation_free: allowed,
                    pin_free: false,
                    rotate: sp.rotate,
                });
                body_frames.push(node_frame(sp.rod, k_end));
                attach_at[sp.rod][k_end] = Some(Side::Body {
                    body: b,
                    attach: Matrix3::identity(),
                    pinned: false,
                });
                Some(b)
            }
            _ => None,
        };
        if let Some(b) = body {
            end_bodies.push((sp.rod, sp.at_end, b));
        }
        // one reaction per point: a linked end shared by two rods reports once
        if !support_info.iter().any(|i| i.point == point) {
            support_info.push(SupportInfo {
                rod: sp.rod,
                at_end: sp.at_end,
                point,
                body,
                moves: sp.moves,
            });
        }
    }

    for (r, at_end, b) in end_bodies {
        if at_end {
            out_rods[r].end_body = Some(b);
        } else {
            out_rods[r].start_body = Some(b);
        }
    }

    // 5. stencils: a body at a node splits the rod there into two half-cells
    let mut stencils = Vec::new();
    for (r, rod) in out_rods.iter().enumerate() {
        let l = |k: usize| edges[rod.edges[k]].rest_length;
        let ne = rod.edges.len();
        for k in 0..=ne {
            match &attach_at[r][k] {
                Some(side) => {
                    if k > 0 {
                        stencils.push(Stencil {
                            a: Side::Edge(rod.edges[k - 1]),
                            b: side.clone(),
                            length: 0.5 * l(k - 1),
                            rest: [0.0; 3],
                            rod: r,
                            s: rod.s_nodes[k],
                        });
                    }
                    if k < ne {
                        stencils.push(Stencil {
                            a: side.clone(),
                            b: Side::Edge(rod.edges[k]),
                            length: 0.5 * l(k),
                            rest: [0.0; 3],
                            rod: r,
                            s: rod.s_nodes[k],
                        });
                    }
                }
                None if k > 0 && k < ne => stencils.push(Stencil {
                    a: Side::Edge(rod.edges[k - 1]),
                    b: Side::Edge(rod.edges[k]),
                    length: 0.5 * (l(k - 1) + l(k)),
                    rest: [0.0; 3],
                    rod: r,
                    s: rod.s_nodes[k],
                }),
                None => {}
            }
        }
    }

    // 6. degrees of freedom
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
        images: vec![],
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

    let mut constraints: Vec<Constraint> = (0..n_edges)
        .filter(|&e| {
            (0..3).any(|k| is_free[3 * edges[e].tail + k] || is_free[3 * edges[e].head + k])
        })
        .map(|edge| Constraint::Inextensible { edge })
        .collect();
    if net.remove_free_translations {
        let pts: Vec<usize> = support_info.iter().map(|i| i.point).collect();
        for k in 0..3 {
            if pts.is_empty()
                || prescribed_mask
                    .iter()
                    .skip(k)
                    .step_by(3)
                    .any(|m| m.is_some())
            {
                continue;
            }
            let w = 1.0 / pts.len() as f64;
            let target = pts.iter().map(|&p| x[p][k]).sum::<f64>() * w;
            constraints.push(Constraint::Linear {
                terms: pts.iter().map(|&p| (3 * p + k, w)).collect(),
                target,
            });
        }
    }

    let loads = net
        .loads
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

    let reference_stiffness = net.material.reference_stiffness();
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
        joints: joint_info,
        material: net.material.clone(),
        dofs,
        reference_length,
        reference_stiffness,
        symmetry: None,
    };
    let n_st = structure.stencils.len();
    let n_c = structure.constraints.len();
    let state = State {
        lambda: 0.0,
        x,
        theta: vec![0.0; n_edges],
        t_ref: frames.iter().map(|f| f.column(2).into()).collect(),
        u_ref: frames.iter().map(|f| f.column(0).into()).collect(),
        body_frames,
        pin_angles: vec![0.0; n_bodies],
        multipliers: vec![0.0; n_c],
    };
    if net.rest == Rest::Initial {
        for i in 0..n_st {
            structure.stencils[i].rest = state.strains(&structure, i);
        }
    }
    check_rigid_modes(&structure, &state)?;
    super::symmetry::attach(&mut structure, &state);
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
            if let Constraint::Linear { terms, .. } = c {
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
/// rate F h, errata.md), and the problem is well posed.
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
        if let Constraint::Linear { terms, .. } = c {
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
