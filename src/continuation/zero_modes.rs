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

use super::predictor::increment;
use crate::evaluation::{Derivatives, System};
use crate::structure::{DofKind, State};
use nalgebra::{DMatrix, DVector};

/// The zero modes of the reduced Hessian at a converged state: unknown-space,
/// D-orthonormal (empty when it has none), with their phase rows.
#[derive(Clone, Debug, Default)]
pub struct ZeroModes {
    modes: Vec<Vec<f64>>,
    /// The phase rows b_i (module doc), one per mode.
    rows: Vec<Vec<f64>>,
    /// G_ij = b_i . t_j.
    gram: DMatrix<f64>,
}

/// Below this smallest eigenvalue of the position rows' Gram matrix the
/// phase rows are the whole D t_i (the modes D-orthonormal: 1 is all position).
const POSITION_SHARE: f64 = 1e-2;

impl ZeroModes {
    /// The modes computed for a step's record (`StepRecord::zero_modes`), with
    /// their phase rows: D t_i on the positions, or D t_i when the modes barely
    /// move the nodes (module doc).
    pub fn new(sys: &System, modes: Vec<Vec<f64>>) -> Self {
        if modes.is_empty() {
            return Self::default();
        }
        let d = &sys.s.dofs;
        let position: Vec<bool> = d
            .free
            .iter()
            .map(|&f| d.kind(f) == DofKind::Position)
            .collect();
        let rows = |all: bool| -> Vec<Vec<f64>> {
            modes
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
        let gram_of = |rows: &[Vec<f64>]| {
            let k = modes.len();
            DMatrix::from_fn(k, k, |i, j| dot(&rows[i], &modes[j]))
        };
        let on_positions = rows(false);
        let gram = gram_of(&on_positions);
        let (rows, gram) = if gram.symmetric_eigenvalues().min() >= POSITION_SHARE {
            (on_positions, gram)
        } else {
            let all = rows(true);
            let gram = gram_of(&all);
            (all, gram)
        };
        ZeroModes { modes, rows, gram }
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
        let modes = sys.zero_modes(&ev, &st.multipliers, band, zero);
        Self::new(sys, modes)
    }

    /// The modes, unknown-space, D-orthonormal.
    pub fn modes(&self) -> &[Vec<f64>] {
        &self.modes
    }

    /// The phase rows b_i of the corrector (`NewtonOptions::phase`).
    pub fn phase_rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// The phase rows' measures b_i . u of the increment u = trial - base on
    /// the unknowns (`predictor::increment`); zero on the slice the corrector keeps.
    pub fn components(&self, sys: &System, base: &State, trial: &State) -> Vec<f64> {
        let u = increment(sys.s, base, trial);
        self.rows.iter().map(|b| dot(b, &u)).collect()
    }

    /// The predicted state `trial` for the step from `base` moved along the
    /// modes onto the slice of the phase rows: by -sum_ij t_i (G^-1)_ij c_j,
    /// c = [`Self::components`].
    pub fn remove_from(&self, sys: &System, base: &State, trial: State) -> State {
        if self.modes.is_empty() {
            return trial;
        }
        let c = DVector::from_vec(self.components(sys, base, &trial));
        let Some(a) = self.gram.clone().lu().solve(&c) else {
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
