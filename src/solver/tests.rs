//! The solvers on small problems that are not rods: a dense implementation of
//! [`EquilibriumProblem`] (unknowns in R^n, equality constraints, the identity
//! chart) and the closed forms they must reproduce.

use super::inertia::{count_below, inertia, lowest_mode, min_eigenvalue};
use super::kkt::{Factorization, Pattern};
use super::newton::{iterate, solve, Mode, NewtonOptions, NewtonReport};
use super::problem::{Derivatives, EquilibriumProblem};
use super::tangent::tangent_predictor;

/// A value with its gradient and row-major Hessian.
type Jet = (f64, Vec<f64>, Vec<f64>);

/// A potential f(y, lambda) as a jet.
type PotentialFn = Box<dyn Fn(&[f64], f64) -> Jet>;
/// Constraints c_j(y) as jets.
type ConstraintsFn = Box<dyn Fn(&[f64]) -> Vec<Jet>>;

/// A potential f(y, lambda) on R^n with constraints c_j(y) = 0, all given as jets.
struct Dense {
    n: usize,
    m: usize,
    potential: PotentialFn,
    constraints: ConstraintsFn,
    metric: Vec<f64>,
    scale: Vec<f64>,
    rho: f64,
    fact: Factorization,
}

#[derive(Clone, Debug)]
struct Point {
    y: Vec<f64>,
    mu: Vec<f64>,
    lambda: f64,
}

impl Point {
    /// The point y with m zero multipliers at lambda.
    fn with(y: &[f64], m: usize, lambda: f64) -> Self {
        Point {
            y: y.to_vec(),
            mu: vec![0.0; m],
            lambda,
        }
    }
}

#[derive(Debug)]
struct Eval {
    f: Jet,
    c: Vec<Jet>,
}

impl Dense {
    fn new(
        n: usize,
        m: usize,
        potential: impl Fn(&[f64], f64) -> Jet + 'static,
        constraints: impl Fn(&[f64]) -> Vec<Jet> + 'static,
    ) -> Self {
        let entries = (0..n + m).flat_map(move |i| (0..n).map(move |j| (i, j)));
        Dense {
            n,
            m,
            potential: Box::new(potential),
            constraints: Box::new(constraints),
            metric: vec![1.0; n],
            scale: vec![1.0; n],
            rho: 1.0,
            fact: Factorization::new(Pattern::new(n + m, n, entries)),
        }
    }

    fn at(&self, y: &[f64], lambda: f64) -> Point {
        Point::with(y, self.m, lambda)
    }

    fn gradient_with(&self, ev: &Eval, mult: &[f64], rho: f64) -> Vec<f64> {
        let mut g = ev.f.1.clone();
        for ((c, gc, _), &mu) in ev.c.iter().zip(mult) {
            for (a, b) in g.iter_mut().zip(gc) {
                *a += (mu + rho * c) * b;
            }
        }
        g
    }
}

impl EquilibriumProblem for Dense {
    type State = Point;
    type Evaluation = Eval;
    type Values = Vec<f64>;

    fn n_unknowns(&self) -> usize {
        self.n
    }
    fn n_constraints(&self) -> usize {
        self.m
    }
    fn factorization(&mut self) -> &mut Factorization {
        &mut self.fact
    }
    fn evaluate(&self, st: &Point, _order: Derivatives) -> Eval {
        Eval {
            f: (self.potential)(&st.y, st.lambda),
            c: (self.constraints)(&st.y),
        }
    }
    fn multipliers<'s>(&self, st: &'s Point) -> &'s [f64] {
        &st.mu
    }
    fn multipliers_mut<'s>(&self, st: &'s mut Point) -> &'s mut [f64] {
        &mut st.mu
    }
    fn lambda(&self, st: &Point) -> f64 {
        st.lambda
    }
    fn set_lambda(&self, st: &mut Point, lambda: f64) {
        st.lambda = lambda;
    }
    fn apply(&self, st: &Point, dy: &[f64]) -> Point {
        let mut t = st.clone();
        for (a, b) in t.y.iter_mut().zip(dy) {
            *a += b;
        }
        t
    }
    fn apply_in_chart(&self, st: &Point, dy: &[f64]) -> Point {
        self.apply(st, dy)
    }
    fn potential(&self, ev: &Eval) -> f64 {
        ev.f.0
    }
    fn potential_magnitude(&self, ev: &Eval) -> f64 {
        ev.f.0.abs()
    }
    fn potential_unit(&self) -> f64 {
        1.0
    }
    fn constraint_values(&self, ev: &Eval) -> Vec<f64> {
        ev.c.iter().map(|c| c.0).collect()
    }
    fn lagrangian_gradient(&self, ev: &Eval, mult: &[f64]) -> Vec<f64> {
        self.gradient_with(ev, mult, 0.0)
    }
    fn residual(&self, ev: &Eval, mult: &[f64]) -> Vec<f64> {
        let mut r = self.gradient_with(ev, mult, 0.0);
        r.extend(ev.c.iter().map(|c| c.0));
        r
    }
    fn rhs(&self, ev: &Eval, mult: &[f64]) -> Vec<f64> {
        let mut r: Vec<f64> = self
            .gradient_with(ev, mult, self.rho)
            .iter()
            .map(|v| -v)
            .collect();
        r.extend(ev.c.iter().map(|c| -c.0));
        r
    }
    fn kkt_values(&self, ev: &Eval, mult: &[f64], sigma: f64, rho: f64) -> Vec<f64> {
        let p = &self.fact.pattern;
        let n = self.n;
        let mut v = vec![0.0; p.row_idx.len()];
        for i in 0..n {
            for j in i..n {
                let mut x = ev.f.2[i * n + j];
                for ((_, g, h), &mu) in ev.c.iter().zip(mult) {
                    x += mu * h[i * n + j] + rho * g[i] * g[j];
                }
                if i == j {
                    x -= sigma * self.metric[i];
                }
                v[p.slot(i, j)] = x;
            }
        }
        self.add_jacobian(ev, &mut v);
        v
    }
    fn add_jacobian(&self, ev: &Eval, v: &mut [f64]) {
        for (j, (_, g, _)) in ev.c.iter().enumerate() {
            for i in 0..self.n {
                v[self.fact.pattern.slot(i, self.n + j)] += g[i];
            }
        }
    }
    fn scale(&self) -> &[f64] {
        &self.scale
    }
    fn metric(&self) -> &[f64] {
        &self.metric
    }
    fn penalty(&self) -> f64 {
        self.rho
    }
    fn degenerate(&self) -> bool {
        false
    }
    fn magnitudes(&self, st: &Point) -> Vec<f64> {
        st.y.iter()
            .map(|v| v.abs().max(1.0))
            .chain(st.mu.iter().map(|m| m.abs()))
            .collect()
    }
    fn equilibrium(&mut self, st: Point, opts: &NewtonOptions) -> (Point, NewtonReport<Eval>) {
        iterate(self, st, opts, Mode::Equilibrium)
    }
}

fn options(tolerance: f64) -> NewtonOptions {
    NewtonOptions {
        tolerance,
        max_iterations: 50,
        reuse_factorization: false,
        phase: Vec::new(),
    }
}

/// 1/2 y^T H y - lambda b.y with H = diag(h), as a jet.
fn diagonal_quadratic(h: Vec<f64>, b: Vec<f64>) -> impl Fn(&[f64], f64) -> Jet {
    move |y, lambda| {
        let n = y.len();
        let f = (0..n)
            .map(|i| 0.5 * h[i] * y[i] * y[i] - lambda * b[i] * y[i])
            .sum();
        let g = (0..n).map(|i| h[i] * y[i] - lambda * b[i]).collect();
        let mut hh = vec![0.0; n * n];
        for i in 0..n {
            hh[i * n + i] = h[i];
        }
        (f, g, hh)
    }
}

/// The linear constraint y0 - y1 = 0 on R^4.
fn y0_equals_y1(y: &[f64]) -> Vec<Jet> {
    vec![(y[0] - y[1], vec![1.0, -1.0, 0.0, 0.0], vec![0.0; 16])]
}

/// H = diag(1, -3, 2, -0.5) under y0 = y1, in the metric D = diag(1, 1, 4, 1/4):
/// the reduced Hessian's generalized eigenvalues are (1 - 3)/2 = -1 on
/// (1, 1, 0, 0), 2/4 = 0.5 on e2 and -0.5/(1/4) = -2 on e3; the lowest mode,
/// of unit D-norm, is 2 e3.
#[test]
fn constrained_quadratic_has_its_known_inertia_and_lowest_mode() {
    let mut p = Dense::new(
        4,
        1,
        diagonal_quadratic(vec![1.0, -3.0, 2.0, -0.5], vec![1.0, 2.0, 0.0, 1.0]),
        y0_equals_y1,
    );
    p.metric = vec![1.0, 1.0, 4.0, 0.25];
    let st = p.at(&[0.3, -0.2, 0.1, 0.5], 1.0);
    let ev = p.evaluate(&st, Derivatives::Hessian);
    let mu = [0.0];
    assert_eq!(inertia(&mut p, &ev, &mu), (2, 0));
    for (sigma, below) in [
        (-3.0, 0),
        (-1.5, 1),
        (-0.9, 2),
        (0.4, 2),
        (0.6, 3),
        (5.0, 3),
    ] {
        assert_eq!(
            count_below(&mut p, &ev, &mu, sigma),
            Some(below),
            "sigma {sigma}"
        );
    }
    let lmin = min_eigenvalue(&mut p, &ev, &mu).unwrap();
    assert!((lmin + 2.0).abs() <= 1e-6, "lowest eigenvalue {lmin}");
    let v = lowest_mode(&mut p, &ev, &mu, lmin - 0.1).unwrap();
    let expect = [0.0, 0.0, 0.0, 2.0];
    let sign = v[3].signum();
    for (a, b) in v.iter().zip(expect) {
        assert!((sign * a - b).abs() <= 1e-9, "mode {v:?}");
    }
    // a quadratic with linear constraints: one Newton step reaches the KKT point
    // y = (t, t, 0, -2) with t = -3/2 (from (1 - 3) t = 1 + 2 in the reduced direction)
    let (out, rep) = solve(&mut p, st, &options(1e-12), Mode::Equilibrium);
    assert!(rep.converged && rep.iterations == 1, "{rep:?}");
    for (a, b) in out.y.iter().zip([-1.5, -1.5, 0.0, -2.0]) {
        assert!((a - b).abs() <= 1e-12, "{:?}", out.y);
    }
    // mu balances the unconstrained direction: h0 y0 - b0 + mu = 0
    assert!((out.mu[0] - 2.5).abs() <= 1e-12, "mu {:?}", out.mu);
}

/// f(x, y) = x^3 - 3x + y^2: a saddle at (-1, 0) (Hessian diag(-6, 2)) and a
/// minimum at (1, 0) (Hessian diag(6, 2)). Equilibrium iterations converge to
/// the nearby saddle; descent iterations from next to it reach the minimum.
#[test]
fn newton_finds_the_known_saddle_and_descent_the_known_minimum() {
    let f = |v: &[f64], _l: f64| -> Jet {
        let (x, y) = (v[0], v[1]);
        (
            x * x * x - 3.0 * x + y * y,
            vec![3.0 * x * x - 3.0, 2.0 * y],
            vec![6.0 * x, 0.0, 0.0, 2.0],
        )
    };
    let mut p = Dense::new(2, 0, f, |_| vec![]);
    let (saddle, rep) = solve(
        &mut p,
        Point::with(&[-0.7, 0.4], 0, 0.0),
        &options(1e-13),
        Mode::Equilibrium,
    );
    assert!(rep.converged, "{rep:?}");
    assert!((saddle.y[0] + 1.0).abs() <= 1e-12 && saddle.y[1].abs() <= 1e-12);
    let ev = p.evaluate(&saddle, Derivatives::Hessian);
    assert_eq!(inertia(&mut p, &ev, &[]), (1, 0));
    let lmin = min_eigenvalue(&mut p, &ev, &[]).unwrap();
    assert!((lmin + 6.0).abs() <= 1e-6, "{lmin}");
    let (min, rep) = solve(
        &mut p,
        Point::with(&[-0.95, 0.1], 0, 0.0),
        &options(1e-13),
        Mode::Descent,
    );
    assert!(rep.converged, "{rep:?}");
    assert!(
        (min.y[0] - 1.0).abs() <= 1e-12 && min.y[1].abs() <= 1e-12,
        "{:?}",
        min.y
    );
    let ev = p.evaluate(&min, Derivatives::Hessian);
    assert_eq!(inertia(&mut p, &ev, &[]), (0, 0));
    let lmin = min_eigenvalue(&mut p, &ev, &[]).unwrap();
    assert!((lmin - 2.0).abs() <= 1e-6, "{lmin}");
}

/// sum exp(y_i) on the sphere |y|^2 = 3: the minimum y = (-1, -1, -1) with
/// mu = e^-1 / 2 (e^-1 + 2 mu y_i = 0). Newton on the KKT system must converge
/// quadratically: once the residual is below 1e-2, r_(k+1) <= C r_k^2 with a
/// modest C, and the measured order log(r_(k+1)/r_k) / log(r_k/r_(k-1)) of
/// the last steps above round-off is at least 1.8.
#[test]
fn newton_converges_quadratically_on_a_curved_constraint() {
    let f = |y: &[f64], _l: f64| -> Jet {
        let e: Vec<f64> = y.iter().map(|v| v.exp()).collect();
        let mut h = vec![0.0; 9];
        for i in 0..3 {
            h[4 * i] = e[i];
        }
        (e.iter().sum(), e.clone(), h)
    };
    let sphere = |y: &[f64]| -> Vec<Jet> {
        let mut h = vec![0.0; 9];
        for i in 0..3 {
            h[4 * i] = 2.0;
        }
        vec![(
            y.iter().map(|v| v * v).sum::<f64>() - 3.0,
            y.iter().map(|v| 2.0 * v).collect(),
            h,
        )]
    };
    let mut p = Dense::new(3, 1, f, sphere);
    let (out, rep) = solve(
        &mut p,
        Point::with(&[-0.4, -1.6, -1.1], 1, 0.0),
        &options(1e-15),
        Mode::Equilibrium,
    );
    assert!(rep.converged, "{rep:?}");
    for v in &out.y {
        assert!((v + 1.0).abs() <= 1e-13, "{:?}", out.y);
    }
    assert!(
        (out.mu[0] - 0.5 * (-1.0f64).exp()).abs() <= 1e-13,
        "{:?}",
        out.mu
    );
    let r = &rep.residuals;
    let above: Vec<f64> = r.iter().copied().take_while(|&v| v > 1e-13).collect();
    assert!(above.len() >= 4, "too few iterations to measure: {r:?}");
    for w in above.windows(2) {
        if w[0] < 1e-2 {
            assert!(w[1] <= 10.0 * w[0] * w[0], "not quadratic: {r:?}");
        }
    }
    let k = above.len() - 1;
    let order = (above[k] / above[k - 1]).ln() / (above[k - 1] / above[k - 2]).ln();
    assert!(order >= 1.8, "order {order}: {r:?}");
}

/// On a problem linear in lambda (a quadratic with a linear constraint), the
/// tangent predictor from the solution at lambda = 0.2 lands exactly on the
/// solution at lambda = 0.9.
#[test]
fn tangent_predictor_is_exact_on_a_linear_path() {
    let mut p = Dense::new(
        4,
        1,
        diagonal_quadratic(vec![2.0, 1.0, 3.0, 0.5], vec![1.0, -2.0, 0.5, 1.0]),
        y0_equals_y1,
    );
    let opts = options(1e-13);
    let (a, _) = solve(
        &mut p,
        Point::with(&[0.0; 4], 1, 0.2),
        &opts,
        Mode::Equilibrium,
    );
    let pred = tangent_predictor(&mut p, &a, 0.9, &[]).unwrap();
    let (b, _) = solve(
        &mut p,
        Point::with(&[0.0; 4], 1, 0.9),
        &opts,
        Mode::Equilibrium,
    );
    assert_eq!(pred.lambda, 0.9);
    for (x, y) in pred.y.iter().chain(&pred.mu).zip(b.y.iter().chain(&b.mu)) {
        assert!((x - y).abs() <= 1e-10, "{pred:?} vs {b:?}");
    }
}

/// L-BFGS with multiplier updates reaches the KKT point of a convex quadratic
/// under a linear constraint, to the residual it reached (its stopping floor
/// sqrt(2 eps |f| lambda_max) is about 5e-8 here): the KKT matrix's inverse
/// has norm below 10, so the error is at most 10 times the final residual.
#[test]
fn lbfgs_reaches_the_kkt_point_of_a_convex_quadratic() {
    let mut p = Dense::new(
        4,
        1,
        diagonal_quadratic(vec![2.0, 1.0, 3.0, 0.5], vec![1.0, -2.0, 0.5, 1.0]),
        y0_equals_y1,
    );
    // the exact solution: y0 = y1 = (b0 + b1)/(h0 + h1), y2 = b2/h2, y3 = b3/h3,
    // and mu from h0 y0 - b0 + mu = 0
    let exact = [-1.0 / 3.0, -1.0 / 3.0, 0.5 / 3.0, 2.0, 1.0 + 2.0 / 3.0];
    let (out, rep) = super::lbfgs::solve(&mut p, Point::with(&[0.5; 4], 1, 1.0), &options(1e-9));
    assert!(rep.converged, "{rep:?}");
    let reached = *rep.residuals.last().unwrap();
    assert!(reached <= 1e-7, "{rep:?}");
    for (a, b) in out.y.iter().chain(&out.mu).zip(exact) {
        assert!((a - b).abs() <= 10.0 * reached, "{out:?} {rep:?}");
    }
}

/// The load rate d(rhs)/dlambda is fourth-order accurate: for
/// f = y^2/2 - y exp(10 lambda) (rhs = exp(10 lambda) - y) it matches
/// 10 exp(10 lambda) to 1e-10 relative, where the plain central difference
/// over 1e-4 is off by 10^2 (1e-4)^2/6 = 1.7e-7.
#[test]
fn the_load_rate_is_fourth_order_accurate() {
    let f = |y: &[f64], lambda: f64| -> Jet {
        let e = (10.0 * lambda).exp();
        (0.5 * y[0] * y[0] - y[0] * e, vec![y[0] - e], vec![1.0])
    };
    let p = Dense::new(1, 0, f, |_| vec![]);
    for lambda in [-0.2, 0.3, 0.9] {
        let st = Point::with(&[0.4], 0, lambda);
        let rate = super::buckling::rhs_rate(&p, &st, 1.0);
        let exact = 10.0 * (10.0 * lambda).exp();
        let err = (rate[0] - exact).abs() / exact;
        assert!(
            err <= 1e-10,
            "lambda {lambda}: rate {} against {exact} ({err:e})",
            rate[0]
        );
    }
}
