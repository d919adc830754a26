//! Numbering of degrees of freedom and of the solver's unknowns.

/// What a full degree of freedom is (sets its residual scale and its metric weight).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofKind {
    /// A coordinate of a point's position (residual scale L^2/B: a force).
    Position,
    /// An angle: an edge's theta, a body's rotation component or its pin angle (residual scale L/B:
    /// a moment).
    Angle,
}

/// The numbering of the full DOFs and of the solver's unknowns. Full DOFs: 3 per point (world
/// coordinates, `pos`), then 1 per edge (theta, `theta`), then 4 per body (`body`: the rotation
/// vector in the body's own axes d1, d2, d3 and the pin angle about its d2). Unknowns are the free
/// ones (in a symmetry cell, the free representatives).
#[derive(Clone, Debug)]
pub struct DofMap {
    /// Number of points (3 DOFs each, first).
    pub n_points: usize,
    /// Number of edges (1 DOF each, after the points').
    pub n_edges: usize,
    /// Number of bodies (4 DOFs each, last).
    pub n_bodies: usize,
    /// Unknown index of each full DOF, if free.
    pub unknown: Vec<Option<usize>>,
    /// Full DOF of each unknown.
    pub free: Vec<usize>,
    /// Metric weight of each full DOF (length per unit of the reference length):
    /// the reduced Hessian's eigenvalues are measured in this metric (see `solver::inertia`).
    pub weight: Vec<f64>,
    /// In a symmetry cell (`structure::symmetry`): the free DOFs that are images
    /// of unknowns, dof = sum coef * unknown, as (dof, unknown, coef) sorted by
    /// DOF; empty otherwise.
    pub images: Vec<(usize, usize, f64)>,
}

impl DofMap {
    /// Number of full DOFs: 3 n_points + n_edges + 4 n_bodies.
    pub fn n_full(&self) -> usize {
        3 * self.n_points + self.n_edges + 4 * self.n_bodies
    }
    /// Full DOF of coordinate k (world axis e_(k+1)) of point p: 3 p + k.
    #[inline]
    pub fn pos(&self, p: usize, k: usize) -> usize {
        3 * p + k
    }
    /// The nodal displacement field of a vector on the unknowns: each point's
    /// (x, y, z) components, 0 where prescribed.
    pub fn position_field(&self, v: &[f64]) -> Vec<[f64; 3]> {
        (0..self.n_points)
            .map(|p| std::array::from_fn(|k| self.unknown[self.pos(p, k)].map_or(0.0, |i| v[i])))
            .collect()
    }
    /// The six position DOFs of an edge from `tail` to `head`: the tail's
    /// x, y, z, then the head's (the order of an edge's gradients).
    #[inline]
    pub fn edge_positions(&self, tail: usize, head: usize) -> [usize; 6] {
        [
            self.pos(tail, 0),
            self.pos(tail, 1),
            self.pos(tail, 2),
            self.pos(head, 0),
            self.pos(head, 1),
            self.pos(head, 2),
        ]
    }
    /// Full DOF of the material angle of edge e: 3 n_points + e.
    #[inline]
    pub fn theta(&self, e: usize) -> usize {
        3 * self.n_points + e
    }
    /// Full DOF k of body b, 3 n_points + n_edges + 4 b + k: k = 0, 1, 2 the rotation increment
    /// about the body's own d1, d2, d3, k = 3 the pin angle about its d2.
    #[inline]
    pub fn body(&self, b: usize, k: usize) -> usize {
        3 * self.n_points + self.n_edges + 4 * b + k
    }
    /// Whether a full DOF is a position coordinate or an angle (the body's rotations included).
    pub fn kind(&self, dof: usize) -> DofKind {
        if dof < 3 * self.n_points {
            DofKind::Position
        } else {
            DofKind::Angle
        }
    }
    /// Number of unknowns (the free full DOFs; in a symmetry cell the representatives').
    pub fn n_unknowns(&self) -> usize {
        self.free.len()
    }

    /// Set the images (dof -> [(unknown, coef)], indexed by full DOF).
    pub fn set_images(&mut self, images: Vec<Vec<(usize, f64)>>) {
        self.images = images
            .into_iter()
            .enumerate()
            .flat_map(|(f, t)| t.into_iter().map(move |(u, c)| (f, u, c)))
            .collect();
    }

    /// A full DOF as a combination of unknowns: [(u, 1)] for an unknown, its image
    /// terms in a symmetry cell, none for a prescribed DOF.
    pub fn unknown_terms(&self, dof: usize) -> Vec<(usize, f64)> {
        match self.unknown[dof] {
            Some(u) => vec![(u, 1.0)],
            None => {
                // `images` is sorted by DOF
                let a = self.images.partition_point(|t| t.0 < dof);
                let b = self.images.partition_point(|t| t.0 <= dof);
                self.images[a..b].iter().map(|t| (t.1, t.2)).collect()
            }
        }
    }

    /// The derivative along the unknowns of a function with gradient `g` on the
    /// full DOFs: g_u = g[free[u]] + sum over the images of u of coef * g[image].
    pub fn gather(&self, g: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = self.free.iter().map(|&f| g[f]).collect();
        for &(f, u, c) in &self.images {
            out[u] += c * g[f];
        }
        out
    }

    /// The full-DOF increment of an increment `dy` of the unknowns (zero on prescribed DOFs).
    pub fn spread(&self, dy: &[f64]) -> Vec<f64> {
        let mut dq = vec![0.0; self.n_full()];
        for (u, &f) in self.free.iter().enumerate() {
            dq[f] = dy[u];
        }
        for &(f, u, c) in &self.images {
            dq[f] += c * dy[u];
        }
        dq
    }
}
