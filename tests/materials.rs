//! Materials and cross-sections (`materials`, `rods[].material`, E with a
//! section and a density) and gravity: stiffnesses from the sections' closed
//! forms, a steel cantilever under its own weight against beam theory (small
//! deflection) and against a shooting solution of the elastica (large
//! deflection), per-rod materials, and their bad input.

mod common;
use common::*;
use std::f64::consts::PI;

const E: f64 = 2.0e11;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;
const G: f64 = 9.81;

/// A 1 m steel cantilever of circular section (radius r) along e1, clamped at
/// s = 0, under gravity -g e3.
fn steel_cantilever(radius: f64, edges: usize, steps: usize) -> String {
    format!(
        r#"{{"materials": {{"steel": {{"kind": "kirchhoff", "E": {E}, "poisson": {NU},
             "section": {{"circle": {{"radius": {radius}}}}}, "density": {RHO}, "rest": "straight"}}}},
  "rods": [{{"name": "A", "material": "steel", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{{"gravity": [0, 0, -{G}]}}],
  "mesh": {{"edges": {edges}}}, "continuation": {{"steps": {steps}}}}}"#
    )
}

/// q = rho A g and E I of the steel rod of radius r.
fn load_and_stiffness(radius: f64) -> (f64, f64) {
    let q = RHO * PI * radius * radius * G;
    let ei = E * PI * radius.powi(4) / 4.0;
    (q, ei)
}

fn tip(text: &str) -> [f64; 3] {
    let r = solve(text);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert!(r.steps.iter().all(|s| s.negative_eigenvalues == 0));
    *r.final_state.rods[0].positions.last().unwrap()
}

/// The stiffness read back from results.json: B1 = E I for the circle
/// (reference_stiffness, the only material), to round-off.
#[test]
fn a_section_gives_its_stiffness() {
    let r = solve(&steel_cantilever(0.05, 4, 1));
    let (_, ei) = load_and_stiffness(0.05);
    assert!(
        (r.reference_stiffness - ei).abs() <= 1e-12 * ei,
        "{} vs {ei}",
        r.reference_stiffness
    );
}

/// Small deflection (q L^3/(E I) = 6.2e-4 at r = 5 cm): the tip sinks by
/// q L^4/(8 E I). The discrete error is the lumped load's, 1/N^2 relative
/// (2.4e-4 at 64 edges), plus O((q L^3/EI)^2) of geometric nonlinearity.
#[test]
fn steel_cantilever_under_its_weight_follows_beam_theory() {
    let radius = 0.05;
    let (q, ei) = load_and_stiffness(radius);
    assert!(q / ei <= 1e-3);
    let beam = q / (8.0 * ei);
    let got = -tip(&steel_cantilever(radius, 64, 2))[2];
    let err = (got - beam).abs() / beam;
    eprintln!("self-weight tip deflection {got:.6e} against {beam:.6e}: relative {err:.2e}");
    assert!(err <= 1e-3, "relative error {err}");
}

/// The large deflection of a cantilever under a uniform dead load q (per
/// length, along -e3), by shooting: theta the tangent's angle in the x-z plane,
/// B theta'' = q (L - s) cos(theta), theta(0) = 0, theta'(L) = 0 (the moment
/// m(s) = -q int_s^L (x(u) - x(s)) du vanishes at the tip); x' = cos theta,
/// z' = sin theta. RK4 with 20000 steps (error ~1e-14), the initial curvature
/// found by bisection on theta'(L). Returns the tip (x, z).
fn shooting_tip(q_over_b: f64) -> (f64, f64) {
    let n = 20000;
    let h = 1.0 / n as f64;
    let run = |k0: f64| -> (f64, f64, f64) {
        // y = (theta, theta', x, z)
        let f = |s: f64, y: [f64; 4]| {
            [
                y[1],
                q_over_b * (1.0 - s) * y[0].cos(),
                y[0].cos(),
                y[0].sin(),
            ]
        };
        let mut y = [0.0, k0, 0.0, 0.0];
        for i in 0..n {
            let s = i as f64 * h;
            let add = |y: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn(|j| y[j] + c * k[j]);
            let k1 = f(s, y);
            let k2 = f(s + h / 2.0, add(y, k1, h / 2.0));
            let k3 = f(s + h / 2.0, add(y, k2, h / 2.0));
            let k4 = f(s + h, add(y, k3, h));
            y = std::array::from_fn(|j| {
                y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            });
        }
        (y[1], y[2], y[3])
    };
    // theta'(L) grows with the clamp curvature k0 (negative: downwards)
    let (mut lo, mut hi) = (-q_over_b, 0.0);
    assert!(run(lo).0 < 0.0 && run(hi).0 > 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if run(mid).0 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, x, z) = run(0.5 * (lo + hi));
    (x, z)
}

/// Large deflection, q L^3/(E I) = 10 (a steel wire of radius 0.39 mm): the
/// tip position against the shooting solution, converging at order 2 over 16,
/// 32 and 64 edges.
#[test]
fn steel_cantilever_large_deflection_converges_to_the_shooting_solution() {
    let radius = (RHO * G * 4.0 / (E * 10.0)).sqrt();
    let (q, ei) = load_and_stiffness(radius);
    assert!((q / ei - 10.0).abs() < 1e-9);
    let (xs, zs) = shooting_tip(q / ei);
    let errs: Vec<f64> = [16, 32, 64]
        .iter()
        .map(|&n| {
            let t = tip(&steel_cantilever(radius, n, 20));
            ((t[0] - xs).powi(2) + (t[2] - zs).powi(2)).sqrt()
        })
        .collect();
    eprintln!("shooting tip ({xs:.9}, {zs:.9}); errors at 16, 32, 64 edges: {errs:?}");
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..=2.2).contains(&p), "order {p}: {errs:?}");
    }
    assert!(errs[2] <= 1e-3, "{errs:?}");
}

/// Two rods of different materials meeting at a weld: each rod's stencils
/// use its own material (a stiffer tip segment bends less), and the reference
/// stiffness is the default model's.
#[test]
fn each_rod_bends_with_its_own_material() {
    let scene = |b_tip: f64| {
        format!(
            r#"{{"materials": {{"stiff": {{"kind": "kirchhoff", "B1": {b_tip}, "B2": {b_tip}, "B3": {b3}}}}},
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [0.5, 0, 0]}}}}}},
           {{"name": "B", "material": "stiff", "shape": {{"straight": {{"from": [0.5,0,0], "to": [1, 0, 0]}}}}}}],
  "joints": [{{"rods": ["A", "B"], "s": [0.5, 0], "kind": "weld"}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{{"rod": "B", "end": "end", "force": [0, 0, -1e-3]}}],
  "mesh": {{"edges": 32}}, "continuation": {{"steps": 1}}}}"#,
            b3 = 0.77 * b_tip
        )
    };
    // small tip load P: a cantilever of two halves (B_A on [0, 1/2], B_B on
    // [1/2, 1]) deflects by P int (L - s)^2 / B(s) ds = P (7/24 / B_A + 1/24 / B_B);
    // measured 1.2e-4 and 8.4e-5 relative (the O(h^2) quadrature of the moment,
    // about 1/(8 N^2) at N = 32 edges per rod), against 10% if rod B took A's material
    for b_tip in [1.0, 4.0] {
        let r = solve(&scene(b_tip));
        assert_eq!(r.status, "complete", "{:?}", r.failure);
        assert_eq!(r.reference_stiffness, 1.0);
        let d = -r.final_state.rods[1].positions.last().unwrap()[2];
        let beam = 1e-3 * (7.0 / 24.0 + 1.0 / 24.0 / b_tip);
        let err = (d - beam).abs() / beam;
        eprintln!("B_tip = {b_tip}: tip {d:.6e} against {beam:.6e}, relative {err:.2e}");
        assert!(err <= 5e-4, "B_tip = {b_tip}: {d} vs {beam} ({err:.2e})");
    }
}

/// Every new key's bad input names its JSON path; nothing is solved.
#[test]
fn bad_materials_and_gravity_are_rejected_with_their_path() {
    let good = steel_cantilever(0.05, 4, 1);
    let cases: Vec<(String, &str)> = vec![
        (
            good.replace(r#""material": "steel""#, r#""material": "wood""#),
            "rods[0].material",
        ),
        (
            good.replace(r#""poisson": 0.3,"#, ""),
            "materials.steel.poisson",
        ),
        (
            good.replace(r#""poisson": 0.3"#, r#""poisson": 0.7"#),
            "materials.steel.poisson",
        ),
        (
            good.replace(r#""poisson": 0.3"#, r#""poisson": 0.3, "G": 8e10"#),
            "materials.steel.poisson",
        ),
        (
            good.replace(r#""radius": 0.05"#, r#""radius": -0.05"#),
            "materials.steel.section.circle.radius",
        ),
        (
            good.replace(
                r#"{"circle": {"radius": 0.05}}"#,
                r#"{"tube": {"outer": 0.05, "inner": 0.06}}"#,
            ),
            "materials.steel.section.tube.inner",
        ),
        (
            good.replace(r#""section": {"circle": {"radius": 0.05}}, "#, ""),
            "materials.steel.section",
        ),
        (
            good.replace(r#""E": 200000000000,"#, r#""E": 2e11, "B1": 1.0,"#),
            "materials.steel.E",
        ),
        (
            good.replace(
                r#""density": 7850,"#,
                r#""density": 7850, "mass_per_length": 1.0,"#,
            ),
            "materials.steel.mass_per_length",
        ),
        (good.replace(r#""density": 7850,"#, ""), "loads[0].gravity"),
        (
            good.replace(
                r#"{"gravity": [0, 0, -9.81]}"#,
                r#"{"gravity": [0, 0, -9.81], "rod": "A"}"#,
            ),
            "loads[0].gravity",
        ),
        (
            good.replace(
                r#"{"gravity": [0, 0, -9.81]}"#,
                r#"{"force": [0, 0, 1], "end": "end"}"#,
            ),
            "loads[0].rod",
        ),
        (
            good.replace(r#""material": "steel", "#, ""),
            "rods[0].material",
        ),
    ];
    rejected_at(&good, &cases);
    // a density without a section
    let direct = good.replace(
        r#""E": 200000000000, "poisson": 0.3,
             "section": {"circle": {"radius": 0.05}}, "#,
        r#""B1": 1.0, "B2": 1.0, "B3": 0.77, "#,
    );
    assert_ne!(direct, good);
    let e = rodnet::parse(direct.as_bytes()).unwrap_err();
    assert_eq!(e.at, "materials.steel.density", "{e}");
}

/// Four radial cantilevers under the quarter turn about e3 (clamped at r = 1,
/// free at r = 0.2), of a named material from E and a rectangle, each with a
/// point force at s = 0.35 (P L^2/B1 = 0.64; a node placed there,
/// `edge_length` mesh): with `symmetry: use` the cell is used (two symbolic
/// analyses: the structure's and the cell's) and the results equal
/// `symmetry: ignore`'s to 1e-10. Each new feature of the scene in turn: one
/// rod of another material breaks the symmetry (the cell is not used); an
/// interior clamp and an interior hinge (about each rod's own horizontal
/// normal, turned with it) keep it (the cell is used); gravity, an interval
/// load, tip couples (each turned with its rod) and a torsion_locked tip are
/// not in the cell's check, and with them the structure is solved whole. In
/// every case `use` and `ignore` agree.
#[test]
fn the_symmetry_cell_knows_materials_interior_supports_and_loads() {
    // (feature, extra loads per rod i, extra supports per rod i, odd material, cell used)
    type Extra = fn(usize, f64, f64) -> String;
    let none: Extra = |_, _, _| String::new();
    let variants: [(&str, Extra, Extra, bool, bool); 7] = [
        ("interior loads", none, none, false, true),
        ("another material", none, none, true, false),
        (
            "interior clamp",
            none,
            |i, _, _| {
                format!(
                    r#", {{"rod": "R{i}", "s": 0.1, "translation": ["z"], "rotation": "clamped"}}"#
                )
            },
            false,
            true,
        ),
        (
            "interior hinge",
            none,
            |i, c, s| {
                format!(
                    r#", {{"rod": "R{i}", "s": 0.1, "translation": ["z"], "rotation": {{"about": [{}, {}, 0]}}}}"#,
                    -s, c
                )
            },
            false,
            true,
        ),
        (
            "gravity and an interval load",
            |i, _, _| {
                format!(
                    r#", {{"gravity": [0, 0, -0.02]}}, {{"rod": "R{i}", "distributed": [0, 0, -0.01], "from": 0.2, "to": 0.5}}"#
                )
            },
            none,
            false,
            false,
        ),
        (
            "tip couples",
            |i, c, s| {
                format!(
                    r#", {{"rod": "R{i}", "end": "end", "moment": [{}, {}, 0.001]}}"#,
                    0.003 * s,
                    -0.003 * c
                )
            },
            none,
            false,
            false,
        ),
        (
            "torsion_locked tips",
            none,
            |i, _, _| {
                format!(
                    r#", {{"rod": "R{i}", "end": "end", "translation": "free", "rotation": "torsion_locked"}}"#
                )
            },
            false,
            false,
        ),
    ];
    let scene = |symmetry: &str, loads: Extra, supports: Extra, odd: bool| {
        let dir = |i: usize| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64;
            (a.cos(), a.sin())
        };
        let rods: Vec<String> = (0..4)
            .map(|i| {
                let (c, s) = dir(i);
                let m = if odd && i == 3 { "brass" } else { "steel" };
                format!(
                    r#"{{"name": "R{i}", "material": "{m}", "shape": {{"straight": {{"from": [{}, {}, 0], "to": [{}, {}, 0]}}}}}}"#,
                    c, s, 0.2 * c, 0.2 * s
                )
            })
            .collect();
        let sup: Vec<String> = (0..4)
            .map(|i| {
                let (c, s) = dir(i);
                format!(r#"{{"rod": "R{i}", "end": "start", "translation": "fixed", "rotation": "clamped"}}{}"#, supports(i, c, s))
            })
            .collect();
        let lds: Vec<String> = (0..4)
            .map(|i| {
                let (c, s) = dir(i);
                format!(
                    r#"{{"rod": "R{i}", "s": 0.35, "force": [0, 0, -0.005]}}{}"#,
                    loads(i, c, s)
                )
            })
            .collect();
        format!(
            r#"{{"materials": {{
      "steel": {{"kind": "kirchhoff", "E": 200, "poisson": 0.3, "section": {{"rectangle": {{"width": 0.3, "thickness": 0.1}}}}, "density": 1.0, "rest": "straight"}},
      "brass": {{"kind": "kirchhoff", "E": 100, "poisson": 0.34, "section": {{"rectangle": {{"width": 0.3, "thickness": 0.1}}}}, "density": 1.0, "rest": "straight"}}}},
  "rods": [{}], "supports": [{}], "loads": [{}],
  "mesh": {{"edge_length": 0.05}}, "continuation": {{"steps": 4}}, "solver": {{"symmetry": "{symmetry}"}}}}"#,
            rods.join(", "),
            sup.join(", "),
            lds.join(", ")
        )
    };
    for (feature, loads, supports, odd, cell) in variants {
        let used = solve(&scene("use", loads, supports, odd));
        let whole = solve(&scene("ignore", loads, supports, odd));
        assert_eq!(used.status, "complete", "{feature}: {:?}", used.failure);
        assert_eq!(whole.status, "complete", "{feature}: {:?}", whole.failure);
        let analyses = if cell { 2 } else { 1 };
        assert_eq!(
            used.statistics.symbolic_factorizations, analyses,
            "{feature}"
        );
        assert_eq!(whole.statistics.symbolic_factorizations, 1);
        for (a, b) in used.steps.iter().zip(&whole.steps) {
            assert!(
                (a.energy - b.energy).abs() <= 1e-10 * b.energy,
                "{feature}: {} vs {}",
                a.energy,
                b.energy
            );
            assert_eq!(a.negative_eigenvalues, b.negative_eigenvalues);
        }
        for (ra, rb) in used.final_state.rods.iter().zip(&whole.final_state.rods) {
            for (p, q) in ra.positions.iter().zip(&rb.positions) {
                for k in 0..3 {
                    assert!(
                        (p[k] - q[k]).abs() <= 1e-10,
                        "{feature}: {} {p:?} vs {q:?}",
                        ra.name
                    );
                }
            }
        }
        // the tips sink (the load bends the rods), brass more than steel
        let sink =
            |r: &rodnet::Results, i: usize| -r.final_state.rods[i].positions.last().unwrap()[2];
        assert!(sink(&used, 0) > 1e-4, "{feature}: {}", sink(&used, 0));
        if odd {
            assert!(sink(&used, 3) > 1.5 * sink(&used, 0));
        }
    }
}
