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
}
