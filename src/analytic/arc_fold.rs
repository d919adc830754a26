//! Limit (fold) loads of a clamped circular arc under a dead point load: the
//! planar inextensible, unshearable elastica, solved by shooting.
//!
//! Geometry: the stress-free rod is a circular arc of radius R and opening angle
//! alpha (length L = R alpha), its chord along x with the ends at
//! (R sin(alpha/2), 0) (s = 0) and (-R sin(alpha/2), 0) (s = L), the crown at
//! y > 0 and the centre at (0, -R cos(alpha/2)). The arc length s runs
//! counterclockwise about the centre, so the tangent angle theta (from e_x) is
//! pi - alpha/2 + s/R at rest and the natural curvature is kappa0 = +1/R. Both
//! ends are clamped at these positions and angles. A dead load F = (0, -P) acts
//! at s0 = `s0_fraction` L (by the mirror symmetry of the arc, s0 and L - s0 give
//! the same loads).
//!
//! Conventions: n(s) and m(s) are the force and the couple exerted by the part
//! (s, L] on the part [0, s] (Antman's contact force and couple). The balance of
//! a piece [s1, s2] not containing s0, n(s2) - n(s1) = 0 and
//! m(s2) - m(s1) + r(s2) x n(s2) - r(s1) x n(s1) = 0, gives n' = 0 and
//! m' = -r' x n = n_x sin theta - n_y cos theta; across s0,
//! n(s0+) - n(s0-) = -F = (0, P). The constitutive law is
//! m = B (theta' - kappa0), so
//!   x' = cos theta, y' = sin theta, theta' = kappa0 + m/B,
//!   m' = n_x sin theta - n_y cos theta,
//! and the bending energy is E = int m^2/(2B) ds. The support at s = 0 exerts
//! (-n(0), -m(0)) on the rod, the one at s = L exerts (n(L), m(L)).
//!
//! Shooting: the unknowns are n(0) = (n_x, n_y) and m(0), with x, y, theta
//! given at s = 0; the conditions are x, y, theta at s = L. The equations and
//! their variational equations (so the Jacobian is that of the discrete map,
//! exactly) are integrated by classical fourth-order Runge-Kutta with
//! `steps` steps, split exactly at s0. The clamp positions and the rest height
//! of the load point are those of the same integrator at zero load, so the
//! stress-free arc is exactly the discrete solution at P = 0.
//!
//! Continuation: the path is traced from the stress-free arc by
//! pseudo-arclength in (n_x, n_y, m(0), P, delta), delta the displacement of
//! the load point along the load (downwards), so folds of P (snap-through) and
//! of delta (snap-back) are both passed; the fourth equation prescribes
//! delta = y_rest(s0) - y(s0). The turning points of P and of delta are located
//! as zeros of the corresponding component of the path tangent (the null
//! vector of the Jacobian) by Illinois regula falsi along the path.

/// Components of the integrated state: x, y, theta, m, energy, then the four
/// variational columns d(x, y, theta, m)/d(n_x, n_y, m(0), P).
const STATE: usize = 21;

/// The arc problem: a clamped circular arc under a dead point load normal to
/// its chord, towards the centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcFold {
    /// Radius R of the stress-free arc.
    pub radius: f64,
    /// Opening angle alpha (rad) of the stress-free arc; L = R alpha.
    pub angle: f64,
    /// Bending stiffness B.
    pub stiffness: f64,
    /// Position of the load, s0 / L, strictly between 0 and 1.
    pub s0_fraction: f64,
    /// Number of Runge-Kutta steps over the whole length.
    pub steps: usize,
}

/// A point of the equilibrium path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// The load P (the applied force is (0, -P)).
    pub load: f64,
    /// The displacement of the load point along the load, y_rest(s0) - y(s0).
    pub deflection: f64,
    /// The shooting unknowns (n_x(0), n_y(0), m(0)).
    pub unknowns: [f64; 3],
}

/// The rod integrated from s = 0 for given shooting unknowns and load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory {
    /// (x, y, theta, m) at s = L.
    pub end: [f64; 4],
    /// (x, y) of the load point s0.
    pub load_point: [f64; 2],
    /// The bending energy int m^2/(2B) ds.
    pub energy: f64,
}

/// What turns at a turning point of the path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurningKind {
    /// A local maximum of the load (a fold under load control).
    LoadMaximum,
    /// A local minimum of the load (a fold under load control).
    LoadMinimum,
    /// A local extremum of the deflection (a fold under displacement control,
    /// a snap-back).
    DeflectionFold,
}

/// A turning point of the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurningPoint {
    /// Which quantity turns.
    pub kind: TurningKind,
    /// The equilibrium there.
    pub point: PathPoint,
}

/// The discrete map, its targets and the scaling of the continuation
/// variables w = (n_x/F, n_y/F, m(0)/M, P/F, delta/L), F = B/L^2, M = B/L.
struct Problem<'a> {
    arc: &'a ArcFold,
    target: [f64; 3],
    y_rest: f64,
    length: f64,
    force: f64,
    moment: f64,
}

/// A path node: the scaled variables w and the unit tangent.
type Node = ([f64; 5], [f64; 5]);

/// The result of one shot: the trajectory and the Jacobian of
/// (x(L), y(L), theta(L), y(s0)) with respect to (n_x, n_y, m(0), P).
struct Shot {
    trajectory: Trajectory,
    jacobian: [[f64; 4]; 4],
}

impl ArcFold {
    /// The arc of radius `radius`, opening angle `angle`, stiffness `stiffness`,
    /// loaded at s0 = `s0_fraction` L, with 2000 Runge-Kutta steps.
    pub fn new(radius: f64, angle: f64, stiffness: f64, s0_fraction: f64) -> Self {
        Self {
            radius,
            angle,
            stiffness,
            s0_fraction,
            steps: 2000,
        }
    }

    /// The length L = R alpha.
    pub fn length(&self) -> f64 {
        self.radius * self.angle
    }

    /// Integrates the rod from s = 0 with the shooting unknowns and the load of
    /// `point` (its deflection is not used).
    pub fn integrate(&self, point: &PathPoint) -> Trajectory {
        let [nx, ny, m0] = point.unknowns;
        self.shoot([nx, ny, m0, point.load]).trajectory
    }

    /// The equilibrium at the prescribed load-point deflection, by Newton from
    /// `guess` (its deflection is not used); `None` without convergence.
    pub fn solve_at_deflection(&self, deflection: f64, guess: &PathPoint) -> Option<PathPoint> {
        let problem = Problem::new(self);
        let mut w = problem.scale(guess);
        w[4] = deflection / problem.length;
        for _ in 0..30 {
            let (r, j) = problem.eval(&w);
            let a: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|k| j[i][k]));
            let dw = solve(a, r)?;
            for k in 0..4 {
                w[k] -= dw[k];
            }
            if small_step(&dw, &w, 1e-13) {
                return Some(problem.unscale(&w));
            }
        }
        None
    }

    /// The equilibrium path from the stress-free arc, by pseudo-arclength, up to
    /// the first point with deflection at least `max_deflection` or load at
    /// least `max_load`.
    pub fn trace(&self, max_deflection: f64, max_load: f64) -> Vec<PathPoint> {
        let problem = Problem::new(self);
        let nodes = problem.trace(&|nodes| past(&problem, nodes, max_deflection, max_load));
        nodes.iter().map(|(w, _)| problem.unscale(w)).collect()
    }

    /// The turning points of the load and of the deflection along the path of
    /// [`ArcFold::trace`], in path order.
    pub fn turning_points(&self, max_deflection: f64, max_load: f64) -> Vec<TurningPoint> {
        let problem = Problem::new(self);
        let nodes = problem.trace(&|nodes| past(&problem, nodes, max_deflection, max_load));
        problem.turning_points(&nodes)
    }

    /// The loads at the turning points of P along the path, in order (first
    /// the first maximum, the snap-through load under load control, then the
    /// minimum where the path turns back to states stable under load control).
    /// The path is traced until, past a load minimum, its load exceeds every
    /// earlier load (or the deflection reaches 2 y_rest(s0), the mirror image of
    /// the load point through the chord).
    pub fn limit_loads(&self) -> Vec<f64> {
        let problem = Problem::new(self);
        let nodes = problem.trace(&|nodes| problem.restabilized(nodes));
        problem
            .turning_points(&nodes)
            .iter()
            .filter(|p| p.kind != TurningKind::DeflectionFold)
            .map(|p| p.point.load)
            .collect()
    }

    /// Where the snap-through under load control lands: the equilibrium past
    /// the load minimum at the first limit load (the path traced as in
    /// [`ArcFold::limit_loads`]); `None` if the path has no load maximum and
    /// minimum or does not come back to that load.
    pub fn snap_landing(&self) -> Option<PathPoint> {
        let problem = Problem::new(self);
        let nodes = problem.trace(&|nodes| problem.restabilized(nodes));
        let turns = problem.turning_points(&nodes);
        let first = turns
            .iter()
            .find(|p| p.kind == TurningKind::LoadMaximum)?
            .point;
        let minimum = turns
            .iter()
            .find(|p| p.kind == TurningKind::LoadMinimum)?
            .point;
        let target = first.load / problem.force;
        // the last step crossing the first limit load upwards, past the minimum
        let pair = nodes.windows(2).rev().find(|p| {
            p[0].0[4] * problem.length >= minimum.deflection
                && p[0].0[3] <= target
                && p[1].0[3] > target
        })?;
        let (mut a, mut b) = (problem.unscale(&pair[0].0), problem.unscale(&pair[1].0));
        let (mut fa, mut fb) = (a.load - first.load, b.load - first.load);
        for _ in 0..100 {
            let d = b.deflection - fb * (b.deflection - a.deflection) / (fb - fa);
            let c = self.solve_at_deflection(d, if fa.abs() < fb.abs() { &a } else { &b })?;
            let fc = c.load - first.load;
            if fc == 0.0 {
                return Some(c);
            }
            if fc * fb < 0.0 {
                (a, fa) = (b, fb);
            } else {
                fa *= 0.5;
            }
            (b, fb) = (c, fc);
            if (b.deflection - a.deflection).abs() <= 1e-14 * b.deflection.abs() {
                break;
            }
        }
        Some(b)
    }

    /// The number of unstable modes of the equilibrium under load control:
    /// the Morse index of the second variation of the energy with the load
    /// dead, counted as the conjugate points in (0, L], the zeros of
    /// det d(x, y, theta)(s)/d(n_x(0), n_y(0), m(0)) (Jacobi's test for the
    /// clamped rod; an equilibrium is stable when it is 0). The determinant
    /// vanishes like a high power of s at s = 0, where the first steps do not
    /// resolve its sign, so s < L/50 is skipped: a conjugate point there would
    /// need forces of order (50 pi)^2 B/L^2.
    pub fn unstable_modes(&self, point: &PathPoint) -> usize {
        let [nx, ny, m0] = point.unknowns;
        let (mut count, mut sign) = (0, 0.0);
        let skip = self.length() / 50.0;
        self.shoot_with([nx, ny, m0, point.load], &mut |s, z| {
            if s < skip {
                return;
            }
            let c = |j: usize| [z[5 + 4 * j], z[6 + 4 * j], z[7 + 4 * j]];
            let (a, b, e) = (c(0), c(1), c(2));
            let d = a[0] * (b[1] * e[2] - b[2] * e[1]) - a[1] * (b[0] * e[2] - b[2] * e[0])
                + a[2] * (b[0] * e[1] - b[1] * e[0]);
            if d != 0.0 {
                if sign * d < 0.0 {
                    count += 1;
                }
                sign = d.signum();
            }
        });
        count
    }

    /// The number of steps before s0.
    fn split(&self) -> usize {
        let n1 = (self.steps as f64 * self.s0_fraction).round() as usize;
        n1.clamp(1, self.steps.max(2) - 1)
    }

    /// The derivative of the state and of its variational columns; `ny` is the
    /// current n_y, `loaded` says s > s0 (where n_y depends on P).
    fn rhs(&self, z: &[f64; STATE], nx: f64, ny: f64, loaded: bool) -> [f64; STATE] {
        let (s, c) = z[2].sin_cos();
        let b = self.stiffness;
        let g = nx * c + ny * s;
        let mut d = [0.0; STATE];
        d[0] = c;
        d[1] = s;
        d[2] = 1.0 / self.radius + z[3] / b;
        d[3] = nx * s - ny * c;
        d[4] = 0.5 * z[3] * z[3] / b;
        for j in 0..4 {
            let o = 5 + 4 * j;
            let forcing = match j {
                0 => s,
                1 => -c,
                3 if loaded => -c,
                _ => 0.0,
            };
            d[o] = -s * z[o + 2];
            d[o + 1] = c * z[o + 2];
            d[o + 2] = z[o + 3] / b;
            d[o + 3] = g * z[o + 2] + forcing;
        }
        d
    }

    /// One classical Runge-Kutta step.
    fn step(&self, z: &mut [f64; STATE], h: f64, nx: f64, ny: f64, loaded: bool) {
        let f = |y: &[f64; STATE]| self.rhs(y, nx, ny, loaded);
        let k1 = f(z);
        let k2 = f(&std::array::from_fn(|i| z[i] + 0.5 * h * k1[i]));
        let k3 = f(&std::array::from_fn(|i| z[i] + 0.5 * h * k2[i]));
        let k4 = f(&std::array::from_fn(|i| z[i] + h * k3[i]));
        *z = std::array::from_fn(|i| z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }

    /// Integrates from s = 0 with v = (n_x(0), n_y(0), m(0), P).
    fn shoot(&self, v: [f64; 4]) -> Shot {
        self.shoot_with(v, &mut |_, _| {})
    }

    /// [`ArcFold::shoot`], calling `visit` with s and the state after every
    /// step.
    fn shoot_with(&self, v: [f64; 4], visit: &mut dyn FnMut(f64, &[f64; STATE])) -> Shot {
        let [nx, ny, m0, p] = v;
        let l = self.length();
        let s0 = self.s0_fraction * l;
        let n1 = self.split();
        let n2 = self.steps.max(2) - n1;
        let half = 0.5 * self.angle;
        let mut z = [0.0; STATE];
        z[0] = self.radius * half.sin();
        z[2] = std::f64::consts::PI - half;
        z[3] = m0;
        z[5 + 4 * 2 + 3] = 1.0;
        let h1 = s0 / n1 as f64;
        for k in 1..=n1 {
            self.step(&mut z, h1, nx, ny, false);
            visit(k as f64 * h1, &z);
        }
        let load_point = [z[0], z[1]];
        let dy0: [f64; 4] = std::array::from_fn(|j| z[5 + 4 * j + 1]);
        let h2 = (l - s0) / n2 as f64;
        for k in 1..=n2 {
            self.step(&mut z, h2, nx, ny + p, true);
            visit(s0 + k as f64 * h2, &z);
        }
        let mut jacobian = [[0.0; 4]; 4];
        for (i, row) in jacobian.iter_mut().take(3).enumerate() {
            *row = std::array::from_fn(|j| z[5 + 4 * j + i]);
        }
        jacobian[3] = dy0;
        Shot {
            trajectory: Trajectory {
                end: [z[0], z[1], z[2], z[3]],
                load_point,
                energy: z[4],
            },
            jacobian,
        }
    }
}

impl<'a> Problem<'a> {
    fn new(arc: &'a ArcFold) -> Self {
        let rest = arc.shoot([0.0; 4]).trajectory;
        let length = arc.length();
        Self {
            arc,
            target: [rest.end[0], rest.end[1], rest.end[2]],
            y_rest: rest.load_point[1],
            length,
            force: arc.stiffness / (length * length),
            moment: arc.stiffness / length,
        }
    }

    /// The factors v = scales * w.
    fn scales(&self) -> [f64; 4] {
        [self.force, self.force, self.moment, self.force]
    }

    fn scale(&self, p: &PathPoint) -> [f64; 5] {
        let [nx, ny, m0] = p.unknowns;
        [
            nx / self.force,
            ny / self.force,
            m0 / self.moment,
            p.load / self.force,
            p.deflection / self.length,
        ]
    }

    fn unscale(&self, w: &[f64; 5]) -> PathPoint {
        PathPoint {
            load: w[3] * self.force,
            deflection: w[4] * self.length,
            unknowns: [w[0] * self.force, w[1] * self.force, w[2] * self.moment],
        }
    }

    /// The scaled residual (end conditions, prescribed deflection) and its
    /// Jacobian with respect to w.
    fn eval(&self, w: &[f64; 5]) -> ([f64; 4], [[f64; 5]; 4]) {
        let sc = self.scales();
        let shot = self.arc.shoot(std::array::from_fn(|k| w[k] * sc[k]));
        let t = &shot.trajectory;
        let l = self.length;
        let r = [
            (t.end[0] - self.target[0]) / l,
            (t.end[1] - self.target[1]) / l,
            t.end[2] - self.target[2],
            (self.y_rest - t.load_point[1]) / l - w[4],
        ];
        let row_scale = [1.0 / l, 1.0 / l, 1.0, -1.0 / l];
        let mut j = [[0.0; 5]; 4];
        for i in 0..4 {
            for k in 0..4 {
                j[i][k] = shot.jacobian[i][k] * sc[k] * row_scale[i];
            }
        }
        j[3][4] = -1.0;
        (r, j)
    }

    /// The path tangent at w: the null vector x of the Jacobian with
    /// normal . x = 1.
    fn tangent(j: &[[f64; 5]; 4], normal: &[f64; 5]) -> Option<[f64; 5]> {
        solve(augment(j, normal), [0.0, 0.0, 0.0, 0.0, 1.0])
    }

    /// Newton on the path and the hyperplane normal . (w - predictor) = 0,
    /// from the predictor; the solution, its Jacobian and the iteration count.
    fn correct(
        &self,
        predictor: &[f64; 5],
        normal: &[f64; 5],
        tol: f64,
    ) -> Option<([f64; 5], [[f64; 5]; 4], usize)> {
        let mut w = *predictor;
        for it in 1..=12 {
            let (r, j) = self.eval(&w);
            let d: f64 = (0..5).map(|k| normal[k] * (w[k] - predictor[k])).sum();
            let dw = solve(augment(&j, normal), [r[0], r[1], r[2], r[3], d])?;
            for k in 0..5 {
                w[k] -= dw[k];
            }
            if !w.iter().all(|x| x.is_finite()) {
                return None;
            }
            if small_step(&dw, &w, tol) {
                let (_, j) = self.eval(&w);
                return Some((w, j, it));
            }
        }
        None
    }

    /// The path nodes (w, unit tangent) from the stress-free arc until `stop`
    /// holds, the tangents consistently oriented (increasing deflection at the
    /// start); the trace also ends where the step would fall below 1e-7.
    fn trace(&self, stop: &dyn Fn(&[Node]) -> bool) -> Vec<Node> {
        let mut w = [0.0; 5];
        let (_, j) = self.eval(&w);
        let Some(t) = Self::tangent(&j, &[0.0, 0.0, 0.0, 0.0, 1.0]) else {
            return Vec::new();
        };
        let mut t = normalize(t);
        let mut nodes = vec![(w, t)];
        let (ds_min, ds_max) = (1e-7, 2.0);
        let mut ds = 0.05;
        while !stop(&nodes) && nodes.len() < 100_000 && ds > ds_min {
            let predictor: [f64; 5] = std::array::from_fn(|k| w[k] + ds * t[k]);
            let accepted = self
                .correct(&predictor, &t, 1e-11)
                .and_then(|(wn, jn, it)| {
                    let tn = normalize(Self::tangent(&jn, &t)?);
                    let cos: f64 = (0..5).map(|k| t[k] * tn[k]).sum();
                    (it <= 6 && cos > 0.97).then_some((wn, tn, it, cos))
                });
            match accepted {
                Some((wn, tn, it, cos)) => {
                    w = wn;
                    t = tn;
                    nodes.push((w, t));
                    if it <= 4 && cos > 0.995 {
                        ds = (1.5 * ds).min(ds_max);
                    }
                }
                None => ds *= 0.5,
            }
        }
        nodes
    }

    /// Whether the path, past a load maximum and then a load minimum, has come
    /// above every earlier load, or has reached the deflection 2 y_rest(s0).
    fn restabilized(&self, nodes: &[Node]) -> bool {
        let Some(&(w, _)) = nodes.last() else {
            return false;
        };
        if w[4] * self.length >= 2.0 * self.y_rest {
            return true;
        }
        let Some(down) = nodes.iter().position(|(_, t)| t[3] < 0.0) else {
            return false;
        };
        let Some(up) = nodes[down..].iter().position(|(_, t)| t[3] > 0.0) else {
            return false;
        };
        let peak = nodes[..down + up]
            .iter()
            .fold(f64::NEG_INFINITY, |m, (v, _)| m.max(v[3]));
        w[3] > peak
    }

    /// The turning points of the load and of the deflection between the nodes.
    fn turning_points(&self, nodes: &[Node]) -> Vec<TurningPoint> {
        let mut found = Vec::new();
        for pair in nodes.windows(2) {
            let ((w0, t0), (w1, t1)) = (pair[0], pair[1]);
            let mut here: Vec<(f64, TurningPoint)> = Vec::new();
            for comp in [3, 4] {
                if t0[comp] * t1[comp] < 0.0 || t1[comp] == 0.0 {
                    if let Some((sigma, w)) = self.refine(&w0, &t0, &w1, comp) {
                        let kind = match comp {
                            4 => TurningKind::DeflectionFold,
                            _ if t0[3] > 0.0 => TurningKind::LoadMaximum,
                            _ => TurningKind::LoadMinimum,
                        };
                        let point = self.unscale(&w);
                        here.push((sigma, TurningPoint { kind, point }));
                    }
                }
            }
            // both in one step: in path order
            here.sort_by(|a, b| a.0.total_cmp(&b.0));
            found.extend(here.into_iter().map(|(_, p)| p));
        }
        found
    }

    /// The point between the nodes (w0, t0) and w1 where component `comp` of
    /// the tangent vanishes, on the hyperplanes t0 . (w - w0) = sigma; returns
    /// (sigma, w).
    fn refine(
        &self,
        w0: &[f64; 5],
        t0: &[f64; 5],
        w1: &[f64; 5],
        comp: usize,
    ) -> Option<(f64, [f64; 5])> {
        let eval = |sigma: f64, guess: &[f64; 5]| -> Option<(f64, [f64; 5])> {
            // the predictor on the hyperplane through the guess's projection
            let off: f64 = sigma - (0..5).map(|k| t0[k] * (guess[k] - w0[k])).sum::<f64>();
            let predictor: [f64; 5] = std::array::from_fn(|k| guess[k] + off * t0[k]);
            let (w, j, _) = self.correct(&predictor, t0, 1e-13)?;
            Some((Self::tangent(&j, t0)?[comp], w))
        };
        let (mut a, mut fa, mut wa) = (0.0, t0[comp], *w0);
        let sigma1: f64 = (0..5).map(|k| t0[k] * (w1[k] - w0[k])).sum();
        let (mut b, mut fb, mut wb) = {
            let (f, w) = eval(sigma1, w1)?;
            (sigma1, f, w)
        };
        if fb == 0.0 {
            return Some((b, wb));
        }
        if fa * fb > 0.0 {
            return None;
        }
        for _ in 0..200 {
            let c = b - fb * (b - a) / (fb - fa);
            let guess = if (c - a).abs() < (c - b).abs() {
                wa
            } else {
                wb
            };
            let (fc, wc) = eval(c, &guess)?;
            if fc == 0.0 {
                return Some((c, wc));
            }
            if fc * fb < 0.0 {
                (a, fa, wa) = (b, fb, wb);
            } else {
                fa *= 0.5;
            }
            (b, fb, wb) = (c, fc, wc);
            if (b - a).abs() <= 1e-14 * sigma1.abs() {
                break;
            }
        }
        Some((b, wb))
    }
}

/// Whether the last node is at or past the deflection or the load.
fn past(problem: &Problem, nodes: &[Node], max_deflection: f64, max_load: f64) -> bool {
    nodes.last().is_some_and(|(w, _)| {
        w[4] * problem.length >= max_deflection || w[3] * problem.force >= max_load
    })
}

/// The 5x5 matrix of the 4x5 Jacobian with the row `last` appended.
fn augment(j: &[[f64; 5]; 4], last: &[f64; 5]) -> [[f64; 5]; 5] {
    std::array::from_fn(|i| if i < 4 { j[i] } else { *last })
}

fn normalize(t: [f64; 5]) -> [f64; 5] {
    let n = t.iter().map(|x| x * x).sum::<f64>().sqrt();
    t.map(|x| x / n)
}

/// Whether a Newton step is at rounding level.
fn small_step<const N: usize, const M: usize>(dw: &[f64; N], w: &[f64; M], tol: f64) -> bool {
    let size = w.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    dw.iter().all(|d| d.abs() <= tol * size)
}

/// Solves a x = b by Gaussian elimination with partial pivoting.
fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    for c in 0..N {
        let p = (c..N).max_by(|&i, &k| a[i][c].abs().total_cmp(&a[k][c].abs()))?;
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..N {
            let f = a[r][c] / a[c][c];
            let pivot = a[c];
            for (x, y) in a[r][c..].iter_mut().zip(&pivot[c..]) {
                *x -= f * y;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; N];
    for c in (0..N).rev() {
        let s: f64 = (c + 1..N).map(|k| a[c][k] * x[k]).sum();
        x[c] = (b[c] - s) / a[c][c];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(steps: usize) -> ArcFold {
        ArcFold {
            steps,
            ..ArcFold::new(1.0, 1.0, 1.0, 0.3)
        }
    }

    const ZERO: PathPoint = PathPoint {
        load: 0.0,
        deflection: 0.0,
        unknowns: [0.0; 3],
    };

    #[test]
    fn small_deflections_are_linear_from_the_stress_free_arc() {
        let a = arc(2000);
        let rest = a.solve_at_deflection(0.0, &ZERO).unwrap();
        assert!(rest.load.abs() < 1e-12, "{rest:?}");
        assert!(rest.unknowns.iter().all(|u| u.abs() < 1e-12), "{rest:?}");
        let path = a.trace(1e-3, f64::INFINITY);
        assert_eq!(path[0], ZERO);
        assert!(path[1].load > 0.0 && path[1].deflection > 0.0);
        // P, n and m proportional to the deflection to first order
        let p1 = a.solve_at_deflection(1e-6, &rest).unwrap();
        let p2 = a.solve_at_deflection(2e-6, &p1).unwrap();
        let (k1, k2) = (p1.load / 1e-6, p2.load / 2e-6);
        println!("initial stiffness {k1} B/L^3");
        assert!(k1 > 0.0 && (k2 - k1).abs() < 1e-4 * k1, "{k1} {k2}");
        for (u1, u2) in p1.unknowns.iter().zip(&p2.unknowns) {
            assert!((u2 - 2.0 * u1).abs() < 1e-4 * u2.abs(), "{u1} {u2}");
        }
        // and the traced path starts on the same line
        assert!((path[1].load / path[1].deflection - k1).abs() < 1e-2 * k1);
    }

    #[test]
    fn solved_points_meet_the_clamps_and_balance() {
        let a = arc(2000);
        let (r, half) = (a.radius, 0.5 * a.angle);
        let s0 = a.s0_fraction * a.length();
        // on the unstable branch, between the two turning points
        let d = 0.11;
        let guess = *a.trace(d, f64::INFINITY).last().unwrap();
        let p = a.solve_at_deflection(d, &guess).unwrap();
        assert_eq!(p.deflection, d);
        let t = a.integrate(&p);
        // the clamp at s = L and the deflection, against the closed forms
        let y_rest = r * ((half - s0 / r).cos() - half.cos());
        let errors = [
            t.end[0] + r * half.sin(),
            t.end[1],
            t.end[2] - (std::f64::consts::PI + half),
            y_rest - t.load_point[1] - d,
        ];
        assert!(errors.iter().all(|e| e.abs() < 1e-10), "{errors:?}");
        // the supports exert (-n(0), -m(0)) at s = 0 and (n(L), m(L)) at s = L
        let [nx, ny, m0] = p.unknowns;
        let (n0, nl, f) = ([nx, ny], [nx, ny + p.load], [0.0, -p.load]);
        let (r0, rl) = ([r * half.sin(), 0.0], [t.end[0], t.end[1]]);
        let forces = [nl[0] - n0[0] + f[0], nl[1] - n0[1] + f[1]];
        assert!(
            forces.iter().all(|e| e.abs() < 1e-12 * p.load),
            "{forces:?}"
        );
        for o in [[0.0, 0.0], t.load_point, [0.3, -0.7]] {
            let cross = |x: [f64; 2], v: [f64; 2]| (x[0] - o[0]) * v[1] - (x[1] - o[1]) * v[0];
            let moments = -m0 - cross(r0, n0) + t.end[3] + cross(rl, nl) + cross(t.load_point, f);
            assert!(moments.abs() < 1e-10 * p.load * a.length(), "{moments}");
        }
        // virtual work: dE/d(delta) = P (fourth-order central difference)
        let h = 1e-4;
        let energy = |d: f64| a.integrate(&a.solve_at_deflection(d, &p).unwrap()).energy;
        let de = (8.0 * (energy(d + h) - energy(d - h))
            - (energy(d + 2.0 * h) - energy(d - 2.0 * h)))
            / (12.0 * h);
        assert!((de - p.load).abs() < 1e-8 * p.load, "{de} {}", p.load);
    }

    #[test]
    fn limit_loads_converge_at_fourth_order() {
        let loads: Vec<Vec<f64>> = [500, 1000, 2000, 4000]
            .iter()
            .map(|&n| arc(n).limit_loads())
            .collect();
        for (i, name) in ["first limit load", "second turning load"]
            .iter()
            .enumerate()
        {
            let p: Vec<f64> = loads.iter().map(|l| l[i]).collect();
            println!("{name} at 500, 1000, 2000, 4000 steps: {p:?}");
            assert!((p[2] - p[3]).abs() < 1e-9 * p[3], "{p:?}");
            if i == 0 {
                // the error constant of the minimum is too small to see the rate
                let ratio = (p[0] - p[1]) / (p[1] - p[2]);
                assert!((12.0..20.0).contains(&ratio), "{ratio}");
            }
        }
    }

    #[test]
    fn snap_through_of_the_unit_arc() {
        let a = arc(2000);
        let problem = Problem::new(&a);
        let nodes = problem.trace(&|nodes| problem.restabilized(nodes));
        let turns = problem.turning_points(&nodes);
        for t in &turns {
            println!(
                "{:?} P = {:.12} at deflection {:.12}",
                t.kind, t.point.load, t.point.deflection
            );
        }
        let loads = a.limit_loads();
        assert_eq!(
            loads,
            turns.iter().map(|t| t.point.load).collect::<Vec<_>>()
        );
        let [p_max, p_min] = loads[..] else {
            panic!("{loads:?}")
        };
        assert_eq!(turns[0].kind, TurningKind::LoadMaximum);
        assert_eq!(turns[1].kind, TurningKind::LoadMinimum);
        // the discrete-rod reference: the in-plane fold near 32.6
        assert!((p_max / 32.6 - 1.0).abs() < 0.01, "{p_max}");
        assert!(0.0 < p_min && p_min < p_max);
        // no snap-back: the deflection increases all along the path
        assert!(nodes.iter().all(|(_, t)| t[4] > 0.0));
        // under dead load, stable up to the maximum, one unstable mode until
        // the minimum, stable again after it
        let (d_max, d_min) = (turns[0].point.deflection, turns[1].point.deflection);
        for (w, _) in &nodes {
            let p = problem.unscale(w);
            let expected = usize::from(p.deflection > d_max && p.deflection < d_min);
            let near = (p.deflection - d_max)
                .abs()
                .min((p.deflection - d_min).abs());
            if near > 1e-6 {
                assert_eq!(a.unstable_modes(&p), expected, "{p:?}");
            }
        }
        let landing = a.snap_landing().unwrap();
        println!(
            "snap-through under load control lands at deflection {:.12}",
            landing.deflection
        );
        assert!((landing.load - p_max).abs() < 1e-10 * p_max);
        assert!(landing.deflection > d_min);
        assert_eq!(a.unstable_modes(&landing), 0);
    }
}
