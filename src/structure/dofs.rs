//! Numbering of degrees of freedom and of the solver's unknowns.

/// What a full degree of freedom is (sets its residual scale and its metric weight).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofKind {
    Position,
    Angle,
}

#[derive(Clone, Debug)]
pub struct DofMap {
    pub n_points: usize,
    pub n_edges: usize,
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
    pub fn n_full(&self) -> usize {
        3 * self.n_points + self.n_edges + 4 * self.n_bodies
    }
    #[inline]
    pub fn pos(&self, p: usize, k: usize) -> usize {
        3 * p + k
    }
    #[inline]
    pub fn theta(&self, e: usize) -> usize {
        3 * self.n_points + e
    }
    #[inline]
    pub fn body(&self, b: usize, k: usize) -> usize {
        3 * self.n_points + self.n_edges + 4 * b + k
    }
    pub fn kind(&self, dof: usize) -> DofKind {
        if dof < 3 * self.n_points {
            DofKind::Position
        } else {
            DofKind::Angle
        }
    }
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
