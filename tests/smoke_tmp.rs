use nalgebra::Vector3;
use rodnet::continuation::*;
use rodnet::energy::model::Material;
use rodnet::geometry::curves::Curve;
use rodnet::solver::{NewtonOptions, System};
use rodnet::structure::build::*;

#[test]
fn elastica_smoke() {
    for n in [32usize, 64, 128, 256] {
        let rods = vec![RodSpec { name: "A".into(), curve: Curve::Straight { from: Vector3::zeros(), to: Vector3::x() }, n_edges: n }];
        let sup = vec![
            SupportSpec { rod: 0, at_end: false, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::zeros(), rotate: Vector3::zeros() },
            SupportSpec { rod: 0, at_end: true, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::new(-0.3, 0.0, 0.0), rotate: Vector3::zeros() },
        ];
        let (s, st) = build(&rods, &sup, &[], Material::Kirchhoff { b1: 1.0, b2: 1.0, b3: 0.77 }, Rest::Straight).unwrap();
        let mut sys = System::new(&s);
        let opts = ContinuationOptions { steps: 30, newton: NewtonOptions { tolerance: 1e-10, max_iterations: 50 }, on_saddle: OnSaddle::Stay, predictor: Predictor::Secant, min_eigenvalue: false, max_halvings: 10 };
        let t = std::time::Instant::now();
        let out = run(&mut sys, st, &opts, |_, _, _| true);
        println!("n={n} failure={:?} t={:?}", out.failure, t.elapsed());
        for r in out.steps.iter().step_by(3) { println!("{:?}", r.residual_history);
            let d = 0.3 * r.lambda;
            let k = rodnet::analytic::elastica::modulus_for_shortening(d);
            let fe = rodnet::analytic::elastica::force_for_shortening(d);
            println!("  lam {:.3} F {:?} exact {fe:.6} its {} res {:.1e} neg {} zero {} viol {:.1e} k={k:.4}", r.lambda, r.force, r.iterations, r.residual, r.negative_eigenvalues, r.zero_eigenvalues, r.constraint_violation);
        }
    }
}

#[test]
fn floor_diag() {
    let n = 128;
    let rods = vec![RodSpec { name: "A".into(), curve: Curve::Straight { from: Vector3::zeros(), to: Vector3::x() }, n_edges: n }];
    let sup = vec![
        SupportSpec { rod: 0, at_end: false, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::zeros(), rotate: Vector3::zeros() },
        SupportSpec { rod: 0, at_end: true, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::new(-0.3, 0.0, 0.0), rotate: Vector3::zeros() },
    ];
    let (s, st) = build(&rods, &sup, &[], Material::Kirchhoff { b1: 1.0, b2: 1.0, b3: 0.77 }, Rest::Straight).unwrap();
    let mut sys = System::new(&s);
    let opts = ContinuationOptions { steps: 30, newton: NewtonOptions { tolerance: 1e-9, max_iterations: 50 }, on_saddle: OnSaddle::Stay, predictor: Predictor::Secant, min_eigenvalue: false, max_halvings: 10 };
    let out = run(&mut sys, st, &opts, |_, _, _| true);
    let st = out.state;
    let mut st2 = st.clone();
    for _ in 0..4 {
    let ev = sys.evaluate(&st2, rodnet::system::Order::Gradient);
    let r = sys.residual(&ev, &st2.multipliers);
    let mut idx: Vec<usize> = (0..r.len()).collect();
    idx.sort_by(|a, b| r[*b].abs().partial_cmp(&r[*a].abs()).unwrap());
    let nu = sys.n_unknowns();
    for &i in idx.iter().take(5) {
        let what = if i < nu { format!("full dof {}", s.dofs.free[i]) } else { format!("constraint {}", i - nu) };
        println!("r[{i}] = {:.3e} {what}", r[i]);
    }
    println!("n_points {} grad at pos max {:.3e}", s.n_points, ev.grad.iter().take(3*s.n_points).fold(0.0f64, |a, v| a.max(v.abs())));
    // one more newton
    let (st3, rep) = sys.solve(st2.clone(), &NewtonOptions { tolerance: 1e-14, max_iterations: 3 }, rodnet::solver::Mode::Equilibrium);
    println!("{:?} {}", rep.residuals, rep.message);
    st2 = st3;
    }
}

#[test]
fn linsolve_diag() {
    let n = 128;
    let rods = vec![RodSpec { name: "A".into(), curve: Curve::Straight { from: Vector3::zeros(), to: Vector3::x() }, n_edges: n }];
    let sup = vec![
        SupportSpec { rod: 0, at_end: false, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::zeros(), rotate: Vector3::zeros() },
        SupportSpec { rod: 0, at_end: true, fixed: [true; 3], rotation: RotationBc::Clamped, moves: Vector3::new(-0.3, 0.0, 0.0), rotate: Vector3::zeros() },
    ];
    let (s, st) = build(&rods, &sup, &[], Material::Kirchhoff { b1: 1.0, b2: 1.0, b3: 0.77 }, Rest::Straight).unwrap();
    let mut sys = System::new(&s);
    let opts = ContinuationOptions { steps: 30, newton: NewtonOptions { tolerance: 1e-9, max_iterations: 50 }, on_saddle: OnSaddle::Stay, predictor: Predictor::Secant, min_eigenvalue: false, max_halvings: 10 };
    let out = run(&mut sys, st, &opts, |_, _, _| true);
    let st = out.state;
    let ev = sys.evaluate(&st, rodnet::system::Order::Hessian);
    let vals = sys.kkt_values(&ev, &st.multipliers, 0.0);
    sys.fact.factor(&vals).unwrap();
    let rhs = sys.rhs(&ev, &st.multipliers);
    let dz = sys.fact.solve(&vals, &rhs);
    let kz = sys.fact.pattern.sym_matvec(&vals, &dz);
    let res: f64 = kz.iter().zip(&rhs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let rn: f64 = rhs.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
    let dn: f64 = dz.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
    println!("linear residual {res:.3e} rhs {rn:.3e} dz {dn:.3e} neg pivots {}", sys.fact.negative_pivots());
    // FD of the residual along dz
    for h in [1.0, 0.5, 0.25, 0.1, 1e-2, 1e-3] {
        let nu = sys.n_unknowns();
        let dy: Vec<f64> = dz[..nu].iter().map(|v| h * v).collect();
        let mut t = st.apply(&s, &sys.to_full(&dy));
        for (m, d) in t.multipliers.iter_mut().zip(&dz[nu..]) { *m += h * d; }
        let evt = sys.evaluate(&t, rodnet::system::Order::Gradient);
        let r0 = sys.residual(&ev, &st.multipliers);
        let r1 = sys.residual(&evt, &t.multipliers);
        let m: f64 = r1.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
        let pred: f64 = r0.iter().zip(&r1).map(|(a, b)| (b - (1.0 - h) * a).abs()).fold(0.0, f64::max);
        println!("h {h:e}: |r1| {m:.3e}  |r1 - (1-h) r0| {pred:.3e}");
    }
}
