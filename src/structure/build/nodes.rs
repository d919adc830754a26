//! Phases 1-3 of building a structure: the nodes of every rod (cut at its
//! joints, N edges shared out by length, a polyline keeping its points), the
//! joints' nodes merged into shared points (no relative translation, exactly),
//! and the edges with their initial material frames (the curve's directors at
//! the edge midpoints, made normal to the chord).

use super::{BuildError, Network, RodPoint, RodSpec};
use crate::geometry::curves::{frame_from, Curve};
use crate::structure::{Edge, Rod};
use nalgebra::{Matrix3, Vector3};

/// The meshed network: points, rods (their nodes, points and edges), edges and
/// their initial frames, and where each joint sits on its two rods.
pub(super) struct Mesh {
    pub x: Vec<Vector3<f64>>,
    pub rods: Vec<Rod>,
    pub edges: Vec<Edge>,
    pub frames: Vec<Matrix3<f64>>,
    /// Per joint: its node on the rod of each member.
    pub joint_nodes: Vec<Vec<usize>>,
}

/// Phases 1-3: nodes, merged joints, edges and frames.
pub(super) fn mesh(net: &Network) -> Result<Mesh, BuildError> {
    let (x, mut out_rods) = rod_nodes(net);
    let (x, joint_nodes) = merge_joint_nodes(net, x, &mut out_rods)?;
    let (edges, frames) = edges_and_frames(&net.rods, &x, &mut out_rods);
    Ok(Mesh {
        x,
        rods: out_rods,
        edges,
        frames,
        joint_nodes,
    })
}

impl Mesh {
    /// The curve's frame of rod r at node k (exact for curves, the edge frame for polylines).
    pub fn node_frame(&self, specs: &[RodSpec], r: usize, k: usize) -> Matrix3<f64> {
        let rod = &self.rods[r];
        match &specs[r].curve {
            Curve::Polyline { .. } => self.frames[rod.edges[k.min(rod.edges.len() - 1)]],
            c => {
                let (t, d2) = c.directors(rod.s_nodes[k]);
                frame_from(&t, &d2)
            }
        }
    }
}

/// Node arc lengths of a rod: cut at `cuts`, then N edges shared out by
/// length (at least one per piece), or with `max_edge` each piece cut into
/// ceil(piece / max_edge) equal edges.
fn node_arc_lengths(len: f64, n_edges: usize, max_edge: Option<f64>, cuts: &[f64]) -> Vec<f64> {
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
        let k = match max_edge {
            Some(h) => (((w[1] - w[0]) / h) * (1.0 - 1e-12)).ceil().max(1.0) as usize,
            None => ((n_edges as f64 * (w[1] - w[0]) / len).round() as usize).max(1),
        };
        for j in 1..=k {
            s.push(w[0] + (w[1] - w[0]) * j as f64 / k as f64);
        }
    }
    s
}

/// The node of `rod` at arc length `s` (the mesh put one there; on a polyline
/// it must be one of its points), or an error naming `what` ("load 3").
pub(super) fn node_on(rod: &Rod, s: f64, what: &str) -> Result<usize, BuildError> {
    let k = rod.node(node_at(&rod.s_nodes, s));
    if (rod.s_nodes[k] - s).abs() > 1e-9 * rod.length {
        return Err(BuildError::IllPosed(format!(
            "{what}: rod {:?} has no node at s = {s} (a polyline keeps its points: use one of them)",
            rod.name
        )));
    }
    Ok(k)
}

/// The node of `rod` at `at` (an end, or an arc length as [`node_on`]).
pub(super) fn node_of(rod: &Rod, at: RodPoint, what: &str) -> Result<usize, BuildError> {
    match at {
        RodPoint::Start => Ok(0),
        RodPoint::End => Ok(rod.points.len() - 1),
        RodPoint::At(s) => node_on(rod, s, what),
    }
}

/// Index of the node at arc length `s` (nodes include every cut).
pub(super) fn node_at(s_nodes: &[f64], s: f64) -> usize {
    s_nodes
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - s).abs().total_cmp(&(b.1 - s).abs()))
        .map(|x| x.0)
        .unwrap_or(0)
}

/// Phase 1: the nodes of every rod, each rod with its own points (merged at joints next).
fn rod_nodes(net: &Network) -> (Vec<Vector3<f64>>, Vec<Rod>) {
    let rods = &net.rods;
    let mut x: Vec<Vector3<f64>> = Vec::new();
    let mut out_rods = Vec::new();
    for (r, spec) in rods.iter().enumerate() {
        let len = spec.curve.length();
        let (s_nodes, pts): (Vec<f64>, Vec<Vector3<f64>>) =
            match &spec.curve {
                Curve::Polyline { points, .. } => {
                    let mut s = vec![0.0];
                    for w in points.windows(2) {
                        s.push(s.last().unwrap() + (w[1] - w[0]).norm());
                    }
                    (s, points.clone())
                }
                c => {
                    let cuts: Vec<f64> =
                        net.joints
                            .iter()
                            .flat_map(|j| crate::structure::member_arc_lengths(&j.rods, &j.s, r))
                            .chain(net.loads.iter().filter(|l| l.rod == r).filter_map(
                                |l| match l.at {
                                    RodPoint::At(s) => Some(s),
                                    _ => None,
                                },
                            ))
                            .chain(
                                net.supports
                                    .iter()
                                    .filter(|sp| sp.rod == r)
                                    .filter_map(|sp| sp.s),
                            )
                            .chain(spec.nodes_at.iter().copied())
                            .collect();
                    let s = node_arc_lengths(len, spec.n_edges, spec.max_edge_length, &cuts);
                    let p = c.sample(&s);
                    (s, p)
                }
            };
        let first = x.len();
        // a closed rod's last node is its first point again
        let own = if spec.closed {
            pts.len() - 1
        } else {
            pts.len()
        };
        x.extend(pts[..own].iter().copied());
        let mut points: Vec<usize> = (first..first + own).collect();
        if spec.closed {
            points.push(first);
        }
        out_rods.push(Rod {
            name: spec.name.clone(),
            points,
            edges: vec![],
            s_nodes,
            length: len,
            start_body: None,
            end_body: None,
            closed: spec.closed,
        });
    }
    (x, out_rods)
}

/// Phase 2: merge the joints' nodes (rod B's node becomes rod A's point) and
/// renumber the points; the joint's node on each of its rods.
#[allow(clippy::type_complexity)]
fn merge_joint_nodes(
    net: &Network,
    x: Vec<Vector3<f64>>,
    out_rods: &mut [Rod],
) -> Result<(Vec<Vector3<f64>>, Vec<Vec<usize>>), BuildError> {
    let mut alias: Vec<usize> = (0..x.len()).collect();
    fn root(a: &mut [usize], mut i: usize) -> usize {
        while a[i] != i {
            i = a[i];
        }
        i
    }
    let mut joint_nodes = Vec::new();
    for (ji, j) in net.joints.iter().enumerate() {
        let nodes: Vec<usize> = j
            .rods
            .iter()
            .zip(&j.s)
            .map(|(&r, &s)| out_rods[r].node(node_at(&out_rods[r].s_nodes, s)))
            .collect();
        let (ra, ka) = (j.rods[0], nodes[0]);
        let pa = out_rods[ra].points[ka];
        for (&rb, &kb) in j.rods.iter().zip(&nodes).skip(1) {
            let pb = out_rods[rb].points[kb];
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
        }
        joint_nodes.push(nodes);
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
    Ok((x, joint_nodes))
}

/// Phase 3: the edges of every rod and their initial frames.
fn edges_and_frames(
    rods: &[RodSpec],
    x: &[Vector3<f64>],
    out_rods: &mut [Rod],
) -> (Vec<Edge>, Vec<Matrix3<f64>>) {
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
    (edges, frames)
}
