//! No drift along zero modes of the reduced Hessian.
//!
//! A converged state may have zero eigenvalues of the reduced Hessian
//! Z^T (Hess Pi + sum mu Hess c) Z (within the zero band of `solver::inertia`):
//! directions t along which the equilibrium is not unique to first order,
//! whether or not they come from a symmetry the code knows (a ring clamped at
//! one point turning about its clamp tangent, the bending plane of an
//! isotropic buckled rod turning about its chord). Left alone, the predictor
//! extrapolates whatever component along t the last steps picked up and
//! Newton's steps, with a nearly singular KKT matrix, add round-off along t:
//! the state drifts along the family.
//!
//! The modes t_i are found at every converged state that has them (inverse
//! iteration, `solver::inertia::zero_modes`, D-orthonormal). Each is measured
//! by a phase row b_i: D t_i restricted to the nodes' positions (the
//! placement of the centre line along the family is what must not drift; the
//! material angles must stay free, since a prescribed end rotation moves them
//! along the path), or D t_i itself when the modes barely move the nodes
//! (the Gram matrix G_ij = b_i . t_j of the position rows has an eigenvalue
//! below 1e-2, e.g. a spin of the material frames alone). The next step then
//! (1) removes the modes from the predicted increment u = y_p - y_k by the
//! projection along them that the rows annihilate,
//! u -> u - sum_ij t_i (G^-1)_ij (b_j . u); and (2) solves its corrector with
//! the phase conditions b_i . dy = 0 on every Newton step (the bordered KKT
//! system, `NewtonOptions::phase`), so the converged state differs from the
//! last one by an increment the rows do not see (to first order in the
//! rotations). Their number is reported as before (`zero_eigenvalues`).

use super::predictor::secant;
use crate::evaluation::{Derivatives, System};
use crate::structure::{DofKind, State};
use nalgebra::{DMatrix, DVector};

/// The zero modes of the reduced Hessian at a converged state: unknown-space,
/// D-orthonormal (empty when it has none).
#[derive(Clone, Debug, Default)]
pub struct ZeroModes {
    modes: Vec<Vec<f64>>,
}

/// Below this smallest eigenvalue of the position rows' Gram matrix the
/// phase rows are the whole D t_i (the modes D-orthonormal: 1 is all position).
const POSITION_SHARE: f64 = 1e-2;

impl ZeroModes {
    /// The modes computed for a step's record (`StepRecord::zero_modes`).
    pub fn new(modes: Vec<Vec<f64>>) -> Self {
        ZeroModes { modes }
    }

    /// The zero modes at `st`: its inertia in the zero band widened by its
    /// residual (as in the step record), then as many modes as zero eigenvalues.
    pub fn at(sys: &mut System, st: &State) -> Self {
        let ev = sys.evaluate(st, Derivatives::Hessian);
        let r = sys.residual(&ev, &st.multipliers);
        let band = sys.zero_band(&r);
        let (_, zero) = sys.inertia_within(&ev, &st.multipliers, band);
        if zero == 0 {
            return Self::default();
        }
        Self::new(sys.zero_modes(&ev, &st.multipliers, band, zero))
    }

    /// The modes, unknown-space, D-orthonormal.
    pub fn modes(&self) -> &[Vec<f64>] {
        &self.modes
    }

    /// The phase rows b_i of the corrector (`NewtonOptions::phase`): D t_i on
    /// the positions, or D t_i when the modes barely move the nodes (module doc).
    pub fn phase_rows(&self, sys: &System) -> Vec<Vec<f64>> {
        if self.modes.is_empty() {
            return Vec::new();
        }
        let d = &sys.s.dofs;
        let position: Vec<bool> = d
            .free
            .iter()
            .map(|&f| d.kind(f) == DofKind::Position)
            .collect();
        let rows = |all: bool| -> Vec<Vec<f64>> {
            self.modes
                .iter()
                .map(|t| {
                    t.iter()
                        .zip(&sys.metric)
                        .zip(&position)
                        .map(|((a, w), &p)| if all || p { a * w } else { 0.0 })
                        .collect()
                })
                .collect()
        };
        let on_positions = rows(false);
        let gram = self.gram(&on_positions);
        if gram.symmetric_eigenvalues().min() >= POSITION_SHARE {
            on_positions
        } else {
            rows(true)
        }
    }

    /// G_ij = b_i . t_j.
    fn gram(&self, rows: &[Vec<f64>]) -> DMatrix<f64> {
        let k = self.modes.len();
        DMatrix::from_fn(k, k, |i, j| dot(&rows[i], &self.modes[j]))
    }

    /// The phase rows' measures b_i . u of the increment u = trial - base on
    /// the unknowns (the increment of `predictor::secant`, rotations as body
    /// rotation vectors); zero on the slice the corrector keeps.
    pub fn components(&self, sys: &System, base: &State, trial: &State) -> Vec<f64> {
        let (dq, _) = secant(sys.s, base, trial, 1.0);
        let u: Vec<f64> = sys.s.dofs.free.iter().map(|&f| dq[f]).collect();
        self.phase_rows(sys).iter().map(|b| dot(b, &u)).collect()
    }

    /// The predicted state `trial` for the step from `base` moved along the
    /// modes onto the slice of the phase rows: by -sum_ij t_i (G^-1)_ij c_j,
    /// c = [`Self::components`].
    pub fn remove_from(&self, sys: &System, base: &State, trial: State) -> State {
        if self.modes.is_empty() {
            return trial;
        }
        let c = DVector::from_vec(self.components(sys, base, &trial));
        let Some(a) = self.gram(&self.phase_rows(sys)).lu().solve(&c) else {
            return trial;
        };
        let mut back = vec![0.0; sys.n_unknowns()];
        for (t, ai) in self.modes.iter().zip(a.iter()) {
            for (x, y) in back.iter_mut().zip(t) {
                *x -= ai * y;
            }
        }
        // (apply keeps the multipliers)
        trial.apply(sys.s, &sys.to_full(&back))
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
