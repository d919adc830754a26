//! Cyclic symmetry about the e3 axis, and the symmetry cell that Newton solves on.
//!
//! A quarter or half turn g = R(e3, 2 pi/k), k = 4 or 2 (exact in floating point:
//! it permutes and negates coordinates), is a symmetry of a structure and its
//! state when it maps rods onto rods point by point, and with them edges,
//! bodies, stencils, constraints, prescribed values and loads onto their own
//! kind with equal data (rest lengths, rest strains, attachments, free
//! variables), and the state onto itself: x_g(p) = R x_p, theta_g(e) = theta_e,
//! reference and body frames turned by R. The paper's assembly of p pairs has it
//! when 4 | p or 2 | p: R_i -> R_(i+p/k), L_i -> L_(i-p/k) (Sect. 2.1).
//!
//! The cell: the state space of the symmetric configurations, one representative
//! per orbit of points, edges and bodies (the unknowns y), the others their images
//! (x_g^j(p) = R^j x_p; angles and the bodies' variables, which are measured in
//! the bodies' own axes, equal). Each stencil and inextensibility constraint has
//! k images with the same value at a symmetric state, so the total potential is k
//! times that of the representative stencils and loads, E(P y) = k E_cell(y), and
//! by the principle of symmetric criticality (Palais 1979) the equilibria of the
//! cell, grad_y E_cell + A_cell^T mu = 0 with the representative constraints,
//! are the symmetric equilibria of the structure, with the same multipliers on
//! every orbit. The cell's gradient at a representative variable equals the full
//! gradient there (g_(g x) = R g_x), so its scaled residual has the same max norm.
//! Linear constraints whose gradient vanishes on symmetric states (the mean x and
//! y of Case 3's supports) hold there automatically, with zero multiplier, and
//! are left out. Stability is not a property of the cell: the inertia is always
//! that of the full Hessian, which sees modes that break the symmetry.

use super::constraints::LinearConstraint;
use super::dofs::DofMap;
use super::{Constraint, FrameSource, State, Structure};
use nalgebra::{Matrix3, Vector3};

/// Positions agree to this times the reference length; angles, frames and rest
/// rotations over a sample (rest strain times its length) to this.
const TOLERANCE: f64 = 1e-9;

/// A cyclic symmetry of order `order` (the images of every element under g).
#[derive(Clone, Debug)]
pub struct Symmetry {
    /// k = 4 (the quarter turn g = R(e3, pi/2)) or 2 (the half turn); g^k is the identity.
    pub order: usize,
    /// The image g(p) of every point p: x_g(p) = R x_p.
    pub point: Vec<usize>,
    /// The image of every edge: tail and head onto the image's, equal rest length and theta,
    /// reference frame turned by R.
    pub edge: Vec<usize>,
    /// The image of every body: frame turned by R, equal attachments, pin angle and free variables.
    pub body: Vec<usize>,
    /// The image of every stencil: sides onto the image's sides, equal length and rest strains.
    pub stencil: Vec<usize>,
}

/// The symmetry, its cell structure, and how the cell's constraints sit in the full list.
#[derive(Clone, Debug)]
pub struct SymmetryCell {
    /// The symmetry g of the whole structure.
    pub symmetry: Symmetry,
    /// The structure of the representative stencils, constraints and loads, whose
    /// DOF map has the representatives as unknowns and the others as images.
    pub cell: Structure,
    /// Per constraint of the structure: the cell constraint of its orbit (None:
    /// left out, its multiplier is zero on symmetric states).
    pub constraint_in_cell: Vec<Option<usize>>,
    /// Per cell constraint: its index in the structure.
    pub cell_constraints: Vec<usize>,
    /// (representative, power) of every point, edge, body and stencil of the structure.
    pub point_orbit: Vec<(usize, usize)>,
    /// (representative, power) of every edge: edge = g^power(representative).
    pub edge_orbit: Vec<(usize, usize)>,
    /// (representative, power) of every body: body = g^power(representative).
    pub body_orbit: Vec<(usize, usize)>,
    /// (representative, power) of every stencil: stencil = g^power(representative).
    pub stencil_orbit: Vec<(usize, usize)>,
    /// Per stencil of the structure that represents its orbit: its index in the cell.
    pub cell_stencil: Vec<Option<usize>>,
}

/// R^j for the turn by 2 pi/order about e3 (order 2 or 4).
pub fn rotation(order: usize, j: usize) -> Matrix3<f64> {
    let quarter = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let g = if order == 4 {
        quarter
    } else {
        quarter * quarter
    };
    (0..j % order).fold(Matrix3::identity(), |m, _| g * m)
}

/// (representative, power) of every element under the permutation `g` of order
/// `order`: element = g^power(representative), the representative the smallest
/// index of its orbit. None unless every orbit has exactly `order` elements.
fn orbits(g: &[usize], order: usize) -> Option<Vec<(usize, usize)>> {
    let mut out = vec![(usize::MAX, 0); g.len()];
    for i in 0..g.len() {
        if out[i].0 != usize::MAX {
            continue;
        }
        let mut q = i;
        for j in 0..order {
            if out[q].0 != usize::MAX {
                return None;
            }
            out[q] = (i, j);
            q = g[q];
        }
        if q != i {
            return None;
        }
    }
    Some(out)
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TOLERANCE * scale
}

fn close_v(a: &Vector3<f64>, b: &Vector3<f64>, scale: f64) -> bool {
    (a - b).amax() <= TOLERANCE * scale
}

fn close_m(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).amax() <= TOLERANCE
}

/// The free position components of point p, as a bit mask.
fn free_mask(d: &DofMap, p: usize) -> u8 {
    (0..3).fold(0, |m, k| {
        m | (u8::from(d.unknown[d.pos(p, k)].is_some()) << k)
    })
}

impl Symmetry {
    /// R^j for j = 0..order.
    pub fn turns(&self) -> Vec<Matrix3<f64>> {
        (0..self.order).map(|j| rotation(self.order, j)).collect()
    }

    /// The quarter or half turn about e3 that maps `s` and its state `st` onto
    /// themselves (the quarter turn preferred), or None.
    pub fn detect(s: &Structure, st: &State) -> Option<Symmetry> {
        [4, 2]
            .into_iter()
            .find_map(|order| Self::try_order(s, st, order))
    }

    fn try_order(s: &Structure, st: &State, order: usize) -> Option<Symmetry> {
        let r = rotation(order, 1);
        let l = s.reference_length;
        let d = &s.dofs;
        // rods onto rods, point by point
        let mut point = vec![usize::MAX; s.n_points];
        let mut edge = vec![usize::MAX; s.edges.len()];
        let mut rod_image = vec![usize::MAX; s.rods.len()];
        for (i, a) in s.rods.iter().enumerate() {
            let j = s.rods.iter().position(|b| {
                b.points.len() == a.points.len()
                    && b.edges.len() == a.edges.len()
                    && close(b.length, a.length, l)
                    && a.points
                        .iter()
                        .zip(&b.points)
                        .all(|(&p, &q)| close_v(&st.x[q], &(r * st.x[p]), l))
            })?;
            rod_image[i] = j;
            for (&p, &q) in a.points.iter().zip(&s.rods[j].points) {
                if point[p] != usize::MAX && point[p] != q {
                    return None;
                }
                point[p] = q;
            }
            for (&e, &f) in a.edges.iter().zip(&s.rods[j].edges) {
                edge[e] = f;
            }
        }
        if point.contains(&usize::MAX) || edge.contains(&usize::MAX) {
            return None;
        }
        // edges: endpoints, rest lengths, angles and reference frames
        for (e, &f) in edge.iter().enumerate() {
            let (a, b) = (&s.edges[e], &s.edges[f]);
            if point[a.tail] != b.tail
                || point[a.head] != b.head
                || !close(a.rest_length, b.rest_length, l)
                || (d.unknown[d.theta(e)].is_some() != d.unknown[d.theta(f)].is_some())
                || !close(st.theta[e], st.theta[f], 1.0)
                || !close_v(&st.t_ref[f], &(r * st.t_ref[e]), 1.0)
                || !close_v(&st.u_ref[f], &(r * st.u_ref[e]), 1.0)
            {
                return None;
            }
        }
        // stencils, rod by rod in order; bodies through the stencils' sides
        let mut stencil = vec![usize::MAX; s.stencils.len()];
        let mut body = vec![usize::MAX; s.bodies.len()];
        let mut by_rod: Vec<Vec<usize>> = vec![Vec::new(); s.rods.len()];
        for (i, x) in s.stencils.iter().enumerate() {
            by_rod[x.rod].push(i);
        }
        for (rod, list) in by_rod.iter().enumerate() {
            let images = &by_rod[rod_image[rod]];
            if images.len() != list.len() || s.materials[rod] != s.materials[rod_image[rod]] {
                return None;
            }
            for (&i, &j) in list.iter().zip(images) {
                let (a, b) = (&s.stencils[i], &s.stencils[j]);
                // rest strains derive from the initial positions, whose round-off
                // they amplify by 1/h^2: compare the rest rotations over the sample
                if !close(a.length, b.length, l)
                    || !(0..3).all(|k| close(a.rest[k] * a.length, b.rest[k] * b.length, 1.0))
                {
                    return None;
                }
                for (sa, sb) in [(&a.a, &b.a), (&a.b, &b.b)] {
                    match (sa, sb) {
                        (FrameSource::Edge(x), FrameSource::Edge(y)) if edge[*x] == *y => {}
                        (
                            FrameSource::Body {
                                body: x,
                                attach: ax,
                                pinned: px,
                                pin_of: qx,
                            },
                            FrameSource::Body {
                                body: y,
                                attach: ay,
                                pinned: py,
                                pin_of: qy,
                            },
                        ) if px == py && close_m(ax, ay) && qx == x && qy == y => {
                            if body[*x] != usize::MAX && body[*x] != *y {
                                return None;
                            }
                            body[*x] = *y;
                        }
                        _ => return None,
                    }
                }
                stencil[i] = j;
            }
        }
        if stencil.contains(&usize::MAX) || body.contains(&usize::MAX) {
            return None;
        }
        for (a, &b) in body.iter().enumerate() {
            let (x, y) = (&s.bodies[a], &s.bodies[b]);
            if point[x.point] != y.point
                || x.rotation_free != y.rotation_free
                || x.pin_free != y.pin_free
                // a prescribed rotation vector is in world axes: it turns with the body
                || !close_v(&y.rotate, &(r * x.rotate), 1.0)
                || !close_m(&st.body_frames[b], &(r * st.body_frames[a]))
                || !close(st.pin_angles[a], st.pin_angles[b], 1.0)
                || (0..4)
                    .any(|k| d.unknown[d.body(a, k)].is_some() != d.unknown[d.body(b, k)].is_some())
            {
                return None;
            }
        }
        // free positions: invariant component sets (none, e3, e1-e2, all), equal on orbits
        for p in 0..s.n_points {
            let m = free_mask(d, p);
            if ![0b000, 0b100, 0b011, 0b111].contains(&m) || free_mask(d, point[p]) != m {
                return None;
            }
        }
        // prescribed values: turned with the points
        let mut prescribed = vec![None; d.n_full()];
        for pr in &s.prescribed {
            prescribed[pr.dof] = Some((pr.base, pr.delta));
        }
        for p in 0..s.n_points {
            let q = point[p];
            let get = |pt: usize, k: usize| prescribed[d.pos(pt, k)];
            let given: Vec<bool> = (0..3).map(|k| get(p, k).is_some()).collect();
            if (0..3).any(|k| get(q, k).is_some() != given[k]) {
                return None;
            }
            if given.iter().any(|&g| g) {
                let v = |pt: usize, which: usize| {
                    Vector3::from_fn(|k, _| {
                        get(pt, k).map_or(0.0, |(b, dl)| if which == 0 { b } else { dl })
                    })
                };
                // only turn-invariant sets carry values: e1 and e2 come together
                if given[0] != given[1]
                    || !close_v(&v(q, 0), &(r * v(p, 0)), l)
                    || !close_v(&v(q, 1), &(r * v(p, 1)), l)
                {
                    return None;
                }
            }
        }
        // loads: turned with the points
        for ld in &s.loads {
            let f = r * ld.force;
            if !s
                .loads
                .iter()
                .any(|o| o.point == point[ld.point] && close_v(&o.force, &f, f.norm().max(1.0)))
            {
                return None;
            }
        }
        // constraints: an edge's onto its image's
        let inextensible = super::constraints::of_edges(s);
        for c in &s.constraints {
            if let Constraint::Inextensible(c) = c {
                inextensible[edge[c.edge]]?;
            }
        }
        Some(Symmetry {
            order,
            point,
            edge,
            body,
            stencil,
        })
    }

    /// Whether the state is symmetric (to [`TOLERANCE`]): positions, material
    /// frames of the edges (the reference and the angle separately depend on the
    /// path of the iterates, their combination does not), body frames, pin angles.
    pub fn holds_at(&self, s: &Structure, st: &State) -> bool {
        let r = rotation(self.order, 1);
        let l = s.reference_length;
        // the material d1 of an edge: its reference d1 turned by theta about the reference tangent
        let d1 = |e: usize| {
            let (t, u) = (st.t_ref[e], st.u_ref[e]);
            u * st.theta[e].cos() + t.cross(&u) * st.theta[e].sin()
        };
        (0..s.n_points).all(|p| close_v(&st.x[self.point[p]], &(r * st.x[p]), l))
            && self
                .edge
                .iter()
                .enumerate()
                .all(|(e, &f)| close_v(&d1(f), &(r * d1(e)), 1.0))
            && self.body.iter().enumerate().all(|(a, &b)| {
                close_m(&st.body_frames[b], &(r * st.body_frames[a]))
                    && close(st.pin_angles[b], st.pin_angles[a], 1.0)
            })
    }
}

/// Detect the symmetry of `s` at its initial state `st` and, if there is one,
/// attach its cell ([`SymmetryCell::new`]).
pub fn attach(s: &mut Structure, st: &State) {
    if let Some(sym) = Symmetry::detect(s, st) {
        s.symmetry = SymmetryCell::new(s, sym).map(Box::new);
    }
}

impl SymmetryCell {
    /// The cell of `s` under `sym`, or None if a linear constraint does not hold
    /// identically on symmetric states (it would have to be kept, and mapped).
    /// With a cell, the structure's data are first made exactly symmetric: every
    /// image stencil and edge takes its representative's rest strains, length and
    /// rest length (its inextensibility constraint's too: changes of round-off
    /// size), so that the cell and the whole
    /// structure pose the same problem.
    pub fn new(s: &mut Structure, sym: Symmetry) -> Option<SymmetryCell> {
        // not part of the check, so no cell: a torsion-locked end's frozen
        // reference, a closed rod's seam twist, load stages
        if s.frozen_reference.iter().any(|&f| f) || s.rods.iter().any(|r| r.closed) || s.stages > 1
        {
            return None;
        }
        let k = sym.order;
        let point_orbit = orbits(&sym.point, k)?;
        let edge_orbit = orbits(&sym.edge, k)?;
        let body_orbit = orbits(&sym.body, k)?;
        let stencil_orbit = orbits(&sym.stencil, k)?;
        for (e, &(r, _)) in edge_orbit.iter().enumerate() {
            s.edges[e].rest_length = s.edges[r].rest_length;
        }
        for c in &mut s.constraints {
            if let Constraint::Inextensible(c) = c {
                c.set_rest_length(s.edges[c.edge].rest_length);
            }
        }
        for (i, &(r, _)) in stencil_orbit.iter().enumerate() {
            s.stencils[i].rest = s.stencils[r].rest;
            s.stencils[i].length = s.stencils[r].length;
        }
        let s = &*s;
        let d = &s.dofs;
        let turns = sym.turns();
        // unknowns: the free DOFs of representatives, in the structure's order
        let n_full = d.n_full();
        let mut unknown = vec![None; n_full];
        let mut free = Vec::new();
        let is_rep = |f: usize| -> bool {
            if f < 3 * d.n_points {
                point_orbit[f / 3].1 == 0
            } else if f < 3 * d.n_points + d.n_edges {
                edge_orbit[f - 3 * d.n_points].1 == 0
            } else {
                body_orbit[(f - 3 * d.n_points - d.n_edges) / 4].1 == 0
            }
        };
        for &f in &d.free {
            if is_rep(f) {
                unknown[f] = Some(free.len());
                free.push(f);
            }
        }
        // images: the other free DOFs as combinations of the representatives'
        let mut images = vec![Vec::new(); n_full];
        for &f in &d.free {
            if is_rep(f) {
                continue;
            }
            images[f] = if f < 3 * d.n_points {
                let (rep, j) = point_orbit[f / 3];
                let rj = turns[j];
                (0..3)
                    .filter(|&c| rj[(f % 3, c)] != 0.0)
                    .map(|c| {
                        (
                            unknown[d.pos(rep, c)].expect("free sets agree"),
                            rj[(f % 3, c)],
                        )
                    })
                    .collect()
            } else if f < 3 * d.n_points + d.n_edges {
                let rep = edge_orbit[f - 3 * d.n_points].0;
                vec![(unknown[d.theta(rep)].expect("free sets agree"), 1.0)]
            } else {
                let b = (f - 3 * d.n_points - d.n_edges) / 4;
                let c = (f - 3 * d.n_points - d.n_edges) % 4;
                vec![(
                    unknown[d.body(body_orbit[b].0, c)].expect("free sets agree"),
                    1.0,
                )]
            };
        }
        let mut dofs = d.clone();
        dofs.unknown = unknown;
        dofs.free = free;
        dofs.set_images(images);
        // representative constraints; linear ones must vanish on symmetric states
        let mut cell_of_edge = vec![None; s.edges.len()];
        let mut cell_constraints = Vec::new();
        for (j, c) in s.constraints.iter().enumerate() {
            match c {
                Constraint::Inextensible(c) => {
                    if edge_orbit[c.edge].1 == 0 {
                        cell_of_edge[c.edge] = Some(cell_constraints.len());
                        cell_constraints.push(j);
                    }
                }
                Constraint::Linear(LinearConstraint { terms, .. }) => {
                    let mut reduced = vec![0.0; dofs.free.len()];
                    for &(f, w) in terms {
                        for (u, c) in dofs.unknown_terms(f) {
                            reduced[u] += w * c;
                        }
                    }
                    let scale = terms.iter().map(|t| t.1.abs()).sum::<f64>();
                    if reduced.iter().any(|v| v.abs() > TOLERANCE * scale) {
                        return None;
                    }
                }
                // a structure with plug-in constraints has no cell (`Structure::add_constraint`)
                Constraint::Custom(_) => return None,
            }
        }
        // every constraint of an orbit takes the representative's multiplier
        let constraint_in_cell = s
            .constraints
            .iter()
            .map(|c| match c {
                Constraint::Inextensible(c) => cell_of_edge[edge_orbit[c.edge].0],
                Constraint::Linear { .. } | Constraint::Custom(_) => None,
            })
            .collect();
        let rep_points: Vec<bool> = point_orbit.iter().map(|o| o.1 == 0).collect();
        let mut cell_stencil = vec![None; s.stencils.len()];
        let mut next = 0;
        for (i, o) in stencil_orbit.iter().enumerate() {
            if o.1 == 0 {
                cell_stencil[i] = Some(next);
                next += 1;
            }
        }
        let mut cell = s.clone();
        cell.symmetry = None;
        cell.dofs = dofs;
        cell.stencils = (0..s.stencils.len())
            .filter(|&i| stencil_orbit[i].1 == 0)
            .map(|i| s.stencils[i].clone())
            .collect();
        cell.constraints = cell_constraints
            .iter()
            .map(|&j| s.constraints[j].clone())
            .collect();
        cell.loads = s
            .loads
            .iter()
            .filter(|ld| rep_points[ld.point])
            .cloned()
            .collect();
        Some(SymmetryCell {
            symmetry: sym,
            cell,
            constraint_in_cell,
            cell_constraints,
            point_orbit,
            edge_orbit,
            body_orbit,
            cell_stencil,
            stencil_orbit,
        })
    }

    /// The state made exactly symmetric: every image set from its representative
    /// (x = R^j x_rep and the frames likewise, angles equal). Newton on the cell
    /// moves only the symmetric part of a state, so an asymmetric part left in it
    /// (round-off of a full solve, extrapolated by the predictor) would stay
    /// as a residual of the full equations.
    pub fn symmetrized(&self, mut st: State) -> State {
        let turns = self.symmetry.turns();
        for (p, &(r, j)) in self.point_orbit.iter().enumerate() {
            if j > 0 {
                st.x[p] = turns[j] * st.x[r];
            }
        }
        for (e, &(r, j)) in self.edge_orbit.iter().enumerate() {
            if j > 0 {
                st.theta[e] = st.theta[r];
                st.t_ref[e] = turns[j] * st.t_ref[r];
                st.u_ref[e] = turns[j] * st.u_ref[r];
            }
        }
        for (b, &(r, j)) in self.body_orbit.iter().enumerate() {
            if j > 0 {
                st.body_frames[b] = turns[j] * st.body_frames[r];
                st.pin_angles[b] = st.pin_angles[r];
            }
        }
        st
    }

    /// The symmetrized state with the cell's multipliers (those of the
    /// representative constraints).
    pub fn to_cell(&self, st: State) -> State {
        let mut st = self.symmetrized(st);
        st.multipliers = self
            .cell_constraints
            .iter()
            .map(|&j| st.multipliers[j])
            .collect();
        st
    }

    /// The state with the structure's multipliers, from the cell's.
    pub fn from_cell(&self, mut st: State) -> State {
        st.multipliers = self
            .constraint_in_cell
            .iter()
            .map(|c| c.map_or(0.0, |i| st.multipliers[i]))
            .collect();
        st
    }
}
