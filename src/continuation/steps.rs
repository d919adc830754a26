//! Step control of natural continuation: lambda advances on the grid k/steps;
//! a failed step is retried with half the increment (down to 2^-max_halvings
//! of the grid step), the increment doubles back after a success, and a step
//! that changes the regime of the density (the Sadowsky ribbon's
//! |kappa1| = |Omega| line, where the density has a kink:
//! `Material::has_regimes`) is bisected up to [`KINK_HALVINGS`] times, so that
//! steps bracket the kink.

use crate::structure::{State, Structure};

/// The step length of natural continuation and the count of failures in a row.
pub(super) struct StepControl {
    /// The grid step 1/steps.
    grid: f64,
    /// The current increment (grid / 2^k).
    step: f64,
    /// Failed attempts in a row before the current one.
    halvings: u32,
    max_halvings: u32,
}

impl StepControl {
    pub fn new(steps: usize, max_halvings: u32) -> Self {
        let grid = 1.0 / steps as f64;
        StepControl {
            grid,
            step: grid,
            halvings: 0,
            max_halvings,
        }
    }

    /// The next target from `lambda`: one increment on, not past the next grid point nor 1.
    pub fn target(&self, lambda: f64) -> f64 {
        let next_grid = ((lambda / self.grid + 1e-9).floor() + 1.0) * self.grid;
        (lambda + self.step).min(next_grid).min(1.0)
    }

    /// The current increment.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The increment is the smallest allowed, grid / 2^max_halvings: a failure here ends the run.
    pub fn at_minimum(&self) -> bool {
        self.step <= self.grid / f64::powi(2.0, self.max_halvings as i32) * (1.0 + 1e-9)
    }

    /// Failed attempts in a row, the current one included.
    pub fn failures(&self) -> usize {
        self.halvings as usize + 1
    }

    /// After a failed attempt above the minimum: halve the increment.
    pub fn failed(&mut self) {
        self.halvings += 1;
        self.step *= 0.5;
    }

    /// The increment may still be bisected to bracket a kink (grid / 2^KINK_HALVINGS).
    pub fn can_bisect_kink(&self) -> bool {
        self.step > self.grid / f64::powi(2.0, KINK_HALVINGS) * (1.0 + 1e-9)
    }

    /// Bisect a converged step that crossed a kink (not counted as a failure).
    pub fn bisect(&mut self) {
        self.step *= 0.5;
    }

    /// A step converged: the failures in a row are over.
    pub fn converged(&mut self) {
        self.halvings = 0;
    }

    /// A step was accepted: the increment doubles back, up to the grid step.
    pub fn accepted(&mut self) {
        self.step = (self.step * 2.0).min(self.grid);
    }
}

/// Halvings of a step that changes the regime of the density (see [`degenerate_cells`]).
const KINK_HALVINGS: i32 = 3;

/// The number of samples in the degenerate branch of the density
/// (Sadowsky: |kappa1| < |Omega|; always 0 for Kirchhoff rods). A step that
/// changes it crosses the kink of the force curve and is bisected, so that the
/// kink is bracketed by steps at most 1/8 of the grid step apart.
pub(super) fn degenerate_cells(s: &Structure, st: &State) -> usize {
    if !s.has_regimes() {
        return 0;
    }
    (0..s.stencils.len())
        .filter(|&i| s.stencil_material(i).in_degenerate_branch(st.strains(s, i)))
        .count()
}
