//! The saddle policy `leave`: a converged state with negative eigenvalues is
//! left along its lowest mode and re-converged by descent (see [`super`]).

use super::ContinuationOptions;
use crate::evaluation::Derivatives;
use crate::evaluation::System;
use crate::solver::Mode;
use crate::structure::State;

/// Leave a saddle along its lowest mode and descend to a state of lower energy.
pub(super) fn leave_saddle(
    sys: &mut System,
    st: &State,
    opts: &ContinuationOptions,
) -> Option<State> {
    let s = sys.s;
    let ev = sys.evaluate(st, Derivatives::Hessian);
    let lmin = sys.min_eigenvalue(&ev, &st.multipliers)?;
    let sigma = lmin - 1e-3 * lmin.abs().max(1e-6);
    let v = sys.lowest_mode(&ev, &st.multipliers, sigma)?;
    let dq = sys.to_full(&v);
    let maxpos = (0..s.n_points)
        .map(|p| (dq[3 * p].powi(2) + dq[3 * p + 1].powi(2) + dq[3 * p + 2].powi(2)).sqrt())
        .fold(0.0, f64::max);
    let scale = if maxpos > 0.0 {
        1e-2 * s.reference_length / maxpos
    } else {
        1e-2
    };
    let energy = |x: &State| {
        let e = sys.evaluate(x, Derivatives::Energy);
        e.energy + e.load_potential
    };
    let plus = st.apply(s, &dq.iter().map(|v| v * scale).collect::<Vec<_>>());
    let minus = st.apply(s, &dq.iter().map(|v| -v * scale).collect::<Vec<_>>());
    let start = if energy(&minus) < energy(&plus) {
        minus
    } else {
        plus
    };
    let (out, rep) = sys.solve(start, &opts.newton, Mode::Descent);
    rep.converged.then_some(out)
}
