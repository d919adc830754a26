//! Proximity of rods: pairs of non-adjacent edges closer than the mean
//! thickness of their rods. rodnet models no contact (rods pass through each
//! other); this only finds where a state would need it, for a warning.
//!
//! Two edges are adjacent, and never reported, when they share a point, when
//! they lie on one rod less than twice the mean thickness t apart along it
//! (around a closed rod's seam too), or when both lie near a joint of their
//! rods, where the rods meet by design: within the arc distance
//! t/sin(theta/2) of it, theta the acute angle between the two members'
//! tangents there (twice the distance where two straight members come apart
//! by t, for members that curve towards each other; at least 2 t): rods that
//! cross at a shallow angle stay close for long. The distance of two edges is that of their segments
//! (closest points on both). Candidates come from a uniform grid of cells as
//! large as the longest edge plus the thickness, each edge entered in the
//! cells its box overlaps; only the closest pair of every pair of rods is
//! reported.

use crate::structure::{State, Structure};
use nalgebra::Vector3;
use std::collections::{HashMap, HashSet};

/// The closest approach of two rods below their mean thickness.
#[derive(Clone, Debug, PartialEq)]
pub struct NearContact {
    /// The two rods (indices in `Structure::rods`; the same one twice for a rod
    /// that comes close to itself).
    pub rods: [usize; 2],
    /// The arc lengths of the closest points on each.
    pub s: [f64; 2],
    /// Their distance.
    pub distance: f64,
}

/// Closest points of segments [p0, p1] and [q0, q1]: (distance, u, v) with
/// the points p0 + u (p1 - p0) and q0 + v (q1 - q0), u, v in [0, 1].
pub fn segment_distance(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> (f64, f64, f64) {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (c, b) = (d1.dot(&r), d1.dot(&d2));
    let denom = a * e - b * b;
    let mut u = if denom > 1e-14 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut v = (b * u + f) / e;
    if v < 0.0 {
        v = 0.0;
        u = (-c / a).clamp(0.0, 1.0);
    } else if v > 1.0 {
        v = 1.0;
        u = ((b - c) / a).clamp(0.0, 1.0);
    }
    ((p0 + d1 * u - (q0 + d2 * v)).norm(), u, v)
}

/// The near contacts of the state, given each rod's thickness (None: 0; pairs
/// of rods both without one are not checked).
pub fn near_contacts(s: &Structure, st: &State, thickness: &[Option<f64>]) -> Vec<NearContact> {
    let t = |r: usize| thickness.get(r).copied().flatten().unwrap_or(0.0);
    let t_max = (0..s.rods.len()).map(t).fold(0.0, f64::max);
    if t_max <= 0.0 {
        return vec![];
    }
    // every edge: its rod, its arc-length interval
    let mut interval = vec![(0usize, 0.0, 0.0); s.edges.len()];
    for (r, rod) in s.rods.iter().enumerate() {
        for (k, &e) in rod.edges.iter().enumerate() {
            interval[e] = (r, rod.s_nodes[k], rod.s_nodes[k + 1]);
        }
    }
    // per rod, its joints (joint, member, s); per joint, each member's tangent there
    let mut joints_on: Vec<Vec<(usize, usize, f64)>> = vec![vec![]; s.rods.len()];
    let mut tangents: Vec<Vec<Vector3<f64>>> = Vec::with_capacity(s.joints.len());
    for (j, info) in s.joints.iter().enumerate() {
        let mut ts = Vec::with_capacity(info.rods.len());
        for (m, (&r, &sj)) in info.rods.iter().zip(&info.s).enumerate() {
            joints_on[r].push((j, m, sj));
            let rod = &s.rods[r];
            let k = rod
                .s_nodes
                .iter()
                .position(|&x| x >= sj - 1e-9 * rod.length)
                .unwrap_or(0)
                .min(rod.edges.len() - 1);
            let e = &s.edges[rod.edges[k]];
            ts.push((st.x[e.head] - st.x[e.tail]).normalize());
        }
        tangents.push(ts);
    }
    let gap = |a: (f64, f64), b: (f64, f64), closed: Option<f64>| {
        let g = (b.0 - a.1).max(a.0 - b.1).max(0.0);
        match closed {
            Some(l) => g.min((l - (a.1.max(b.1) - a.0.min(b.0))).max(0.0)),
            None => g,
        }
    };
    let adjacent = |e: usize, f: usize, tol: f64| {
        let (ea, fa) = (&s.edges[e], &s.edges[f]);
        if ea.tail == fa.tail || ea.tail == fa.head || ea.head == fa.tail || ea.head == fa.head {
            return true;
        }
        let ((re, e0, e1), (rf, f0, f1)) = (interval[e], interval[f]);
        let rod = &s.rods[re];
        if re == rf && gap((e0, e1), (f0, f1), rod.closed.then_some(rod.length)) < tol {
            return true;
        }
        // both near one joint of their rods, as two of its members
        let rodf = &s.rods[rf];
        joints_on[re].iter().any(|&(j, m, sj)| {
            let de = gap((e0, e1), (sj, sj), rod.closed.then_some(rod.length));
            joints_on[rf].iter().any(|&(k, n, sk)| {
                if k != j || n == m {
                    return false;
                }
                let c = tangents[j][m].dot(&tangents[j][n]).abs().min(1.0);
                // sin(theta/2) of the acute angle theta, cos theta = c
                let half = (0.5 * (1.0 - c)).sqrt();
                let reach = if half > 0.0 {
                    (0.5 * tol / half).max(tol)
                } else {
                    f64::INFINITY
                };
                let df = gap((f0, f1), (sk, sk), rodf.closed.then_some(rodf.length));
                de.max(df) < reach
            })
        })
    };
    let h_max = s
        .edges
        .iter()
        .map(|e| (st.x[e.head] - st.x[e.tail]).norm())
        .fold(0.0, f64::max);
    let cell = h_max + t_max;
    let key = |p: &Vector3<f64>| p.map(|c| (c / cell).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (e, ed) in s.edges.iter().enumerate() {
        let (a, b) = (st.x[ed.tail], st.x[ed.head]);
        let pad = Vector3::repeat(0.5 * t_max);
        let (lo, hi) = (key(&(a.inf(&b) - pad)), key(&(a.sup(&b) + pad)));
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    grid.entry([i, j, k]).or_default().push(e);
                }
            }
        }
    }
    let mut checked: HashSet<(usize, usize)> = HashSet::new();
    let mut best: HashMap<(usize, usize), NearContact> = HashMap::new();
    let mut cells: Vec<_> = grid.into_iter().collect();
    cells.sort_by_key(|c| c.0);
    for (_, list) in cells {
        for (x, &e) in list.iter().enumerate() {
            for &f in &list[x + 1..] {
                let (e, f) = (e.min(f), e.max(f));
                let (re, rf) = (interval[e].0, interval[f].0);
                let tol = 0.5 * (t(re) + t(rf));
                if tol <= 0.0 || !checked.insert((e, f)) || adjacent(e, f, 2.0 * tol) {
                    continue;
                }
                let (ea, fa) = (&s.edges[e], &s.edges[f]);
                let (d, u, v) = segment_distance(
                    &st.x[ea.tail],
                    &st.x[ea.head],
                    &st.x[fa.tail],
                    &st.x[fa.head],
                );
                if d >= tol {
                    continue;
                }
                let at = |i: (usize, f64, f64), w: f64| i.1 + w * (i.2 - i.1);
                let c = NearContact {
                    rods: [re, rf],
                    s: [at(interval[e], u), at(interval[f], v)],
                    distance: d,
                };
                let slot = best
                    .entry((re.min(rf), re.max(rf)))
                    .or_insert_with(|| c.clone());
                if c.distance < slot.distance {
                    *slot = c;
                }
            }
        }
    }
    let mut out: Vec<NearContact> = best.into_values().collect();
    out.sort_by_key(|c| c.rods);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closest points of segments: crossing, parallel, and end to end.
    #[test]
    fn segment_distances_are_exact() {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        let (d, u, w) = segment_distance(
            &v(-1., 0., 0.),
            &v(1., 0., 0.),
            &v(0.5, -1., 0.3),
            &v(0.5, 1., 0.3),
        );
        assert!((d - 0.3).abs() < 1e-15 && (u - 0.75).abs() < 1e-15 && (w - 0.5).abs() < 1e-15);
        let (d, _, _) = segment_distance(
            &v(0., 0., 0.),
            &v(1., 0., 0.),
            &v(0., 0.2, 0.),
            &v(1., 0.2, 0.),
        );
        assert!((d - 0.2).abs() < 1e-15);
        let (d, u, w) = segment_distance(
            &v(0., 0., 0.),
            &v(1., 0., 0.),
            &v(2., 1., 0.),
            &v(3., 1., 0.),
        );
        assert!((d - 2f64.sqrt()).abs() < 1e-15 && u == 1.0 && w == 0.0);
    }
}
