//! The inertia count and `min_eigenvalue` against closed forms, on a straight
//! column of length L = 1 (B1 = 1 unless said otherwise) under a dead end load
//! -P e1. No solve is needed: the straight state is an equilibrium for any axial
//! load, with every inextensibility multiplier equal to -P (c = (|e|^2 - l^2)/(2 l),
//! dc/dx_head = e/l: at every node the compression P balances the load; checked
//! by the residual). The load acts on the reduced Hessian only through the
//! multipliers (a dead load has no Hessian), so one evaluation serves every P.
//! Eigenvalues are those of the reduced Hessian in the metric D of
//! `DofMap::weight`, in units of B1/L:
//!   |u|_D^2 = (B1/L) [sum_points (l_voronoi/L) |x|^2/L^2 + sum_edges (l/L) theta^2],
//! i.e. in the continuum (B1/L) [int |x|^2 ds/L^3 + int theta^2 ds/L].

mod common;
use common::order;
use rodnet::evaluation::System;
use rodnet::evaluation::{Derivatives, Evaluation};
use rodnet::structure::Constraint;
use std::f64::consts::PI;

/// Clamped at s = 0; at s = L clamped and free to slide along e1 only.
const CLAMPED_SLIDING: &str = r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
    {"rod": "A", "end": "end", "translation": ["y", "z"], "rotation": "clamped"}"#;
/// Clamped at s = 0, free at s = L.
const CLAMPED_FREE: &str =
    r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}"#;

/// Euler's load of the clamped-sliding column, 4 pi^2 B/L^2.
const EULER_CLAMPED_SLIDING: f64 = 4.0 * PI * PI;
/// Euler's load of the clamped-free column, pi^2 B/(4 L^2).
const EULER_CLAMPED_FREE: f64 = PI * PI / 4.0;

fn scene(supports: &str, b: [f64; 3], edges: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
  "supports": [{supports}],
  "loads": [{{"rod": "A", "end": "end", "force": [-1, 0, 0]}}],
  "model": {{"kind": "kirchhoff", "B1": {}, "B2": {}, "B3": {}, "rest": "straight"}},
  "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 1}}}}"#,
        b[0], b[1], b[2]
    )
}

/// The straight column's system and its evaluation (with Hessians) at unit load.
struct Column<'a> {
    sys: System<'a>,
    ev: Evaluation,
    constraints: usize,
}

impl Column<'_> {
    /// The exact multipliers at load P.
    fn mult(&self, p: f64) -> Vec<f64> {
        vec![-p; self.constraints]
    }
    fn inertia(&mut self, p: f64) -> (usize, usize) {
        let m = self.mult(p);
        self.sys.inertia(&self.ev, &m)
    }
    fn count_below(&mut self, p: f64, sigma: f64) -> usize {
        let m = self.mult(p);
        self.sys.count_below(&self.ev, &m, sigma).expect("singular")
    }
    fn min_eigenvalue(&mut self, p: f64) -> f64 {
        let m = self.mult(p);
        self.sys
            .min_eigenvalue(&self.ev, &m)
            .expect("no eigenvalue")
    }
    /// The load at which the number of negative eigenvalues reaches `k`, by
    /// bisection (to relative 1e-12) in [lo, hi], which must bracket it. The
    /// count is count_below(0): the reported `inertia` count, eigenvalues below
    /// the zero band -1e-6, puts the load higher by 1e-6/|d lambda/dP| (measured
    /// 2e-9 relative clamped-sliding, 7e-8 clamped-free, at 64 edges).
    fn load_where_count_reaches(&mut self, k: usize, mut lo: f64, mut hi: f64) -> f64 {
        assert!(self.count_below(lo, 0.0) < k, "count at {lo} already {k}");
        assert!(self.count_below(hi, 0.0) >= k, "count at {hi} below {k}");
        while hi - lo > 1e-12 * hi {
            let mid = 0.5 * (lo + hi);
            if self.count_below(mid, 0.0) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// Build the straight column (B = [B1, B2, B3]) at unit load and run `f` on it.
fn with_column<R>(
    supports: &str,
    b: [f64; 3],
    edges: usize,
    f: impl FnOnce(&mut Column) -> R,
) -> R {
    let sc = rodnet::scene::parse(scene(supports, b, edges).as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&sc).unwrap();
    let s = &pb.structure;
    assert!(s
        .constraints
        .iter()
        .all(|c| matches!(c, Constraint::Inextensible(_))));
    let mut st = pb.state.clone();
    st.set_lambda(s, 1.0);
    let sys = System::new(s);
    let ev = sys.evaluate(&st, Derivatives::Hessian);
    let mut col = Column {
        sys,
        ev,
        constraints: s.constraints.len(),
    };
    // the straight state with multipliers -P is an equilibrium (the residual
    // measured exactly 0 at 16 to 128 edges; 1e-12 leaves room for round-off)
    let r = col.sys.residual(&col.ev, &col.mult(1.0));
    let rmax = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(rmax <= 1e-12, "not an equilibrium: residual {rmax:e}");
    f(&mut col)
}

/// The discrete Euler load, found by bisection on the negative-eigenvalue count
/// at the straight state (B1 = B2: the count jumps from 0 to 2), converges to the
/// continuum load from below at order 2. Measured relative errors at 16/32/64
/// edges: clamped-sliding -1.2785e-2, -3.2086e-3, -8.029e-4 (orders 1.994,
/// 1.999); clamped-free -8.029e-4, -2.008e-4, -5.020e-5 (orders 2.000, 2.000).
/// Bounds: the order within 2 +- 0.02 (3x the largest measured deviation,
/// 0.006), the error at 64 edges within 3x the measured one.
#[test]
fn discrete_euler_load_converges_to_the_continuum_at_order_two() {
    for (name, supports, euler, finest) in [
        (
            "clamped-sliding",
            CLAMPED_SLIDING,
            EULER_CLAMPED_SLIDING,
            2.4e-3,
        ),
        ("clamped-free", CLAMPED_FREE, EULER_CLAMPED_FREE, 1.5e-4),
    ] {
        let errors: Vec<f64> = [16, 32, 64]
            .iter()
            .map(|&n| {
                let p = with_column(supports, [1.0, 1.0, 0.77], n, |c| {
                    assert_eq!(c.inertia(1.5 * euler), (2, 0), "{name}: B1 = B2");
                    c.load_where_count_reaches(1, 0.5 * euler, 1.5 * euler)
                });
                let e = (p - euler) / euler;
                eprintln!("{name}, {n} edges: discrete Euler load {p:.10}, relative error {e:.4e}");
                e
            })
            .collect();
        assert!(
            errors.iter().all(|&e| e < 0.0),
            "{name}: the discrete column is not softer {errors:?}"
        );
        for w in errors.windows(2) {
            let p = order(w[0].abs(), w[1].abs());
            eprintln!("{name}: order {p:.4}");
            assert!((1.98..=2.02).contains(&p), "{name}: order {p}");
        }
        assert!(errors[2].abs() <= finest, "{name}: error {:e}", errors[2]);
    }
}

/// B1 = B2, load 1.2 x Euler (64 edges): two negative eigenvalues, equal. The
/// count jumps from 0 to 2 across min_eigenvalue +- 2e-7 |lambda|; each bending
/// plane alone (the other stiffened to 1.5) has that same eigenvalue (with
/// B1 = 1.5 it is reported in units of B1/L, hence the factor 1.5), measured to
/// 2.7e-8, asserted to 2e-7. The margin is set by min_eigenvalue's bisection,
/// which stops at a relative width of 1e-7 (each estimate within 0.5e-7), not by
/// the measured value.
#[test]
fn isotropic_column_above_euler_load_has_two_equal_negative_eigenvalues() {
    let p = 1.2 * EULER_CLAMPED_SLIDING;
    let lambda = with_column(CLAMPED_SLIDING, [1.0, 1.0, 0.77], 64, |c| {
        assert_eq!(c.inertia(p), (2, 0));
        let l = c.min_eigenvalue(p);
        assert!(l < 0.0, "min eigenvalue {l}");
        let d = 2e-7 * l.abs();
        assert_eq!(c.count_below(p, l - d), 0, "below {l}");
        assert_eq!(c.count_below(p, l + d), 2, "above {l}");
        l
    });
    let plane1 = with_column(CLAMPED_SLIDING, [1.0, 1.5, 0.77], 64, |c| {
        c.min_eigenvalue(p)
    });
    let plane2 = 1.5
        * with_column(CLAMPED_SLIDING, [1.5, 1.0, 0.77], 64, |c| {
            c.min_eigenvalue(p)
        });
    eprintln!("isotropic {lambda:.10}, plane 1 alone {plane1:.10}, plane 2 alone {plane2:.10}");
    for l in [plane1, plane2] {
        assert!((l - lambda).abs() <= 2e-7 * lambda.abs(), "{l} vs {lambda}");
    }
}

/// B2 = 1.5 B1 (64 edges): between the two Euler loads (1.25 x 4 pi^2) one
/// negative eigenvalue. The count goes 0 -> 1 -> 2 at the discrete critical
/// loads of the two planes, whose ratio is B2/B1 = 1.5 exactly in the discrete
/// model (the straight rod's two bending planes have the same discrete operator,
/// the load term is the same; measured 1.5 + 4.5e-11 (round-off of the pivots
/// near the singular matrix at the crossing), asserted to 1.5e-10).
#[test]
fn anisotropic_column_between_its_euler_loads_has_one_negative_eigenvalue() {
    let e = EULER_CLAMPED_SLIDING;
    with_column(CLAMPED_SLIDING, [1.0, 1.5, 0.77], 64, |c| {
        assert_eq!(c.inertia(0.9 * e), (0, 0));
        assert_eq!(c.inertia(1.25 * e), (1, 0));
        assert_eq!(c.inertia(1.6 * e), (2, 0));
        let p1 = c.load_where_count_reaches(1, 0.9 * e, 1.25 * e);
        let p2 = c.load_where_count_reaches(2, 1.25 * e, 1.6 * e);
        eprintln!("critical loads {p1:.12} {p2:.12}, ratio {:.14}", p2 / p1);
        assert!((p2 / p1 - 1.5).abs() <= 1.5e-10, "ratio {}", p2 / p1);
    });
}

/// The twist mode's eigenvalue does not depend on the mesh: the tau/metric
/// calibration of the angles. Unloaded column clamped in rotation at both ends,
/// B3 = 0.77 (its
/// lowest mode: bending starts at 500 B/L). Derivation: the unknowns are the N
/// edge angles theta_i at s_i = (i - 1/2) h; the energy is
/// B3/2 [theta_1^2/(h/2) + sum (theta_(i+1) - theta_i)^2/h + theta_N^2/(h/2)]
/// (half cells to the clamped end bodies), the metric (B1/L) sum h theta_i^2.
/// theta_i = sin(pi s_i) is an eigenvector (its mirror value at s = -h/2 is
/// -theta_1, which is what the half cell imposes), with eigenvalue
/// lambda_h = (B3/B1) 4 sin^2(pi h/2)/h^2 = (B3/B1) pi^2 (1 - pi^2 h^2/12 + ...),
/// the continuum's B3 pi^2/B1 (int B3 theta'^2 = lambda int theta^2, theta = 0
/// at both ends) to O(h^2). Measured: min_eigenvalue matches lambda_h to 3.0e-8,
/// 2.0e-8, 1.5e-8 relative at 32/64/128 edges (asserted to 1e-7: twice the
/// bisection's guaranteed 0.5e-7), and the order towards the continuum is
/// 1.9995, 1.9996 (the closed form's own, 2 - O(h^2); asserted 2 +- 0.0015).
#[test]
fn twist_eigenvalue_is_mesh_independent_and_matches_its_closed_form() {
    let b3 = 0.77;
    let continuum = b3 * PI * PI;
    let errors: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&n| {
            let l = with_column(CLAMPED_SLIDING, [1.0, 1.0, b3], n, |c| c.min_eigenvalue(0.0));
            let h = 1.0 / n as f64;
            let discrete = b3 * 4.0 * (0.5 * PI * h).sin().powi(2) / (h * h);
            eprintln!("{n} edges: twist eigenvalue {l:.10}, discrete closed form {discrete:.10}, continuum {continuum:.10}");
            assert!(
                (l - discrete).abs() <= 1e-7 * discrete,
                "{l} vs {discrete}"
            );
            l - continuum
        })
        .collect();
    for w in errors.windows(2) {
        let p = order(w[0].abs(), w[1].abs());
        eprintln!("twist: order {p:.4}");
        assert!((p - 2.0).abs() <= 1.5e-3, "order {p}");
    }
}

/// Lowest clamped-clamped bending eigenvalue of the continuum, B1 beta^4/L^4 in
/// units of B1/L with the position metric int |x|^2 ds/L^3 (w'''' = lambda w,
/// w = w' = 0 at both ends: cos beta cosh beta = 1, first root beta = 4.7300).
fn clamped_clamped_bending() -> f64 {
    let g = |b: f64| b.cos() * b.cosh() - 1.0;
    let (mut lo, mut hi) = (4.5, 5.0);
    assert!(g(lo) < 0.0 && g(hi) > 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).powi(4)
}

/// Lowest eigenvalue of w'''' + P w'' = lambda w, w = w' = 0 at both ends, for
/// P above 4 pi^2 (lambda < 0). lambda >= -P^2/4 (int w''^2 - P int w'^2 >=
/// |w''|^2 - P |w| |w''| >= -P^2/4 |w|^2, from int w'^2 = -int w w''), and in
/// (-P^2/4, 0) the roots of r^4 + P r^2 - lambda are +-i a, +-i b with
/// a^2, b^2 = (P +- sqrt(P^2 + 4 lambda))/2; the clamped-clamped determinant of
/// {cos as - cos bs, sin as - (a/b) sin bs} is, times b,
/// f = 2 a b (1 - cos a cos b) - (a^2 + b^2) sin a sin b (zero identically at
/// a = b, the end of the interval). Its single sign change inside is the eigenvalue.
fn loaded_clamped_clamped_bending(p: f64) -> f64 {
    let f = |l: f64| {
        let d = (p * p + 4.0 * l).sqrt();
        let (a, b) = (((p + d) / 2.0).sqrt(), ((p - d) / 2.0).sqrt());
        2.0 * a * b * (1.0 - a.cos() * b.cos()) - (a * a + b * b) * a.sin() * b.sin()
    };
    let lmin = -p * p / 4.0;
    let grid: Vec<f64> = (1..4000)
        .map(|k| lmin * (1.0 - k as f64 / 4000.0))
        .collect();
    let changes: Vec<(f64, f64)> = grid
        .windows(2)
        .filter(|w| f(w[0]) * f(w[1]) < 0.0)
        .map(|w| (w[0], w[1]))
        .collect();
    assert_eq!(changes.len(), 1, "{changes:?}");
    let (mut lo, mut hi) = changes[0];
    let flo = f(lo);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) * flo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The lowest bending eigenvalue does not depend on the mesh and converges to
/// the continuum's (the metric calibration of the positions, with and without
/// the load's geometric stiffness). Unloaded with B3 = 100 (twist mode at
/// 987 B/L, above bending): 500.5639 (beta^4); measured 496.5605, 499.5578,
/// 500.3121 at 32/64/128 edges (relative errors -8.0e-3, -2.0e-3, -5.0e-4;
/// orders 1.9925, 1.9981). Loaded at 1.2 x 4 pi^2 (B3 = 0.77): -104.9323;
/// measured -106.3404, -105.2854, -105.0207 (errors 1.34e-2, 3.36e-3, 8.42e-4;
/// orders 1.9958, 1.9989). Bounds: order within 2 +- 0.025 (3x the largest
/// deviation, 0.0075), the error at 128 edges within 3x the measured one.
#[test]
fn bending_eigenvalue_is_mesh_independent_and_converges_to_the_continuum() {
    let p = 1.2 * EULER_CLAMPED_SLIDING;
    for (name, b3, load, exact, finest) in [
        ("unloaded", 100.0, 0.0, clamped_clamped_bending(), 1.5e-3),
        ("loaded", 0.77, p, loaded_clamped_clamped_bending(p), 2.5e-3),
    ] {
        let errors: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|&n| {
                let l = with_column(CLAMPED_SLIDING, [1.0, 1.0, b3], n, |c| c.min_eigenvalue(load));
                let e = (l - exact) / exact.abs();
                eprintln!("{name}, {n} edges: bending eigenvalue {l:.10} vs {exact:.10}, relative error {e:.3e}");
                e
            })
            .collect();
        for w in errors.windows(2) {
            let q = order(w[0].abs(), w[1].abs());
            eprintln!("{name}: order {q:.4}");
            assert!((1.975..=2.025).contains(&q), "{name}: order {q}");
        }
        assert!(errors[2].abs() <= finest, "{name}: error {:e}", errors[2]);
    }
}
