//! The paper's assembly against its closed forms (Eq. 35, Eq. 57 and the corrected
//! Eq. 49 of `rodnet::analytic::helix`; Case 3 is a cylindrical deformation):
//! force, order of convergence, stability, and the single helix.

mod common;
use common::*;
use std::f64::consts::PI;

struct Case<'a> {
    case: u32,
    turns: f64,
    h0: f64,
    strain: f64,
    steps: usize,
    model: &'a str,
    only: &'a str,
}

/// The paper's reference set-up: Case 3, n = 1, h0 = 0.64 L, compression to eps = -0.5 in 25 steps.
const C3: Case = Case {
    case: 3,
    turns: 1.0,
    h0: 0.64,
    strain: -0.5,
    steps: 25,
    model: STRESS_FREE,
    only: "",
};

const STRESS_FREE: &str =
    r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"}"#;

fn scene(c: &Case, m: usize) -> String {
    format!(
        r#"{{"assembly": {{"pairs": 4, "turns": {}, "length": 1.0, "height": {}{}}},
  "model": {}, "boundary": {{"case": {}}}, "mesh": {{"edges_between_joints": {m}}},
  "continuation": {{"to_strain": {}, "steps": {}}}}}"#,
        c.turns, c.h0, c.only, c.model, c.case, c.strain, c.steps
    )
}

use rodnet::analytic::helix::stress_free_force as eq49;

/// The scene solved on the whole structure, never on a symmetry cell.
fn whole(scene: &str) -> String {
    scene.replacen(
        "\"continuation\"",
        "\"solver\": {\"symmetry\": \"ignore\"}, \"continuation\"",
        1,
    )
}

/// err(m) = max |force_hat - exact| / max |exact| over the steps (L = 1), with
/// the constraint check at every step.
fn error(r: &rodnet::results::Results, exact: impl Fn(f64) -> f64, norm: Option<f64>) -> f64 {
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    for s in &r.steps {
        assert!(s.height.is_some() && s.force_hat.is_some());
        assert!(s.constraint_violation <= 1e-9);
    }
    r.max_force_error(exact, norm)
}

fn convergence(
    c: &Case,
    ms: &[usize],
    exact: impl Fn(f64) -> f64 + Copy,
    norm: Option<f64>,
) -> Vec<f64> {
    let errs: Vec<f64> = ms
        .iter()
        .map(|&m| error(&solve(&scene(c, m)), exact, norm))
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| order(w[0], w[1])).collect();
    eprintln!(
        "case {} n {} h0 {} strain {}: errors {errs:?} orders {orders:?}",
        c.case, c.turns, c.h0, c.strain
    );
    errs
}

fn assert_orders(errs: &[f64]) {
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        assert!((1.8..=2.2).contains(&p), "order {p} from errors {errs:?}");
    }
}

#[test]
fn case3_compression_follows_eq49_at_second_order() {
    let c = C3;
    let errs = convergence(&c, &[4, 8, 16, 32], |h| eq49(1.0, 0.769, 0.64, h), None);
    assert!(errs[1] <= 5e-3, "err at m = 8: {}", errs[1]);
    assert_orders(&errs);
}

/// Spreads max/min - 1 over each rod (largest over the rods) of the nodes'
/// distances to the axis, of |kappa1| and of |Omega| at eps = -0.5.
fn cylindrical_spreads(r: &rodnet::results::Results) -> [f64; 3] {
    let spread = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::MAX, 0.0f64), |a, x| (a.0.min(x), a.1.max(x)));
        hi / lo - 1.0
    };
    let mut out = [0.0f64; 3];
    for rod in &r.final_state.rods {
        let s = [
            spread(&mut rod.positions.iter().map(|p| p[0].hypot(p[1]))),
            spread(&mut rod.kappa1.iter().map(|k| k.abs())),
            spread(&mut rod.omega.iter().map(|k| k.abs())),
        ];
        for k in 0..3 {
            out[k] = out[k].max(s[k]);
        }
    }
    out
}

/// Case 3 is a cylindrical deformation: the discrete state is screw-symmetric
/// up to the cells next to joints and ends (half cells between a joint body and
/// an edge, whose frame is tilted from the smooth frame by the chord-tangent angle).
#[test]
fn case3_is_cylindrical_up_to_second_order() {
    let ms = [4, 8, 16];
    let spreads: Vec<[f64; 3]> = ms
        .iter()
        .map(|&m| cylindrical_spreads(&solve(&scene(&C3, m))))
        .collect();
    eprintln!("Case 3 spreads (radius, kappa1, Omega) at m = 4, 8, 16: {spreads:?}");
    // 3x the spreads measured at m = 8 (1.12e-6, 8.70e-5, 1.82e-4)
    let bounds = [3.4e-6, 2.6e-4, 5.5e-4];
    for k in 0..3 {
        let v: Vec<f64> = spreads.iter().map(|s| s[k]).collect();
        assert!(v[1] <= bounds[k], "spread {k} at m = 8: {v:?}");
        if v.iter().all(|&x| x <= 1e-10) {
            continue;
        }
        if k == 0 {
            // the radius spread falls faster, at third order (measured 3.0)
            for w in v.windows(2) {
                assert!(order(w[0], w[1]) >= 1.8, "radius spread {v:?}");
            }
        } else {
            assert_orders(&v);
        }
    }
}

#[test]
fn case3_extension_and_two_turns_follow_eq49() {
    let c = Case {
        h0: 0.01,
        strain: 32.009,
        ..C3
    };
    let errs = convergence(&c, &[4, 8, 16], |h| eq49(1.0, 0.769, 0.01, h), None);
    assert!(errs[1] <= 5e-3, "extension err at m = 8: {}", errs[1]);
    assert_orders(&errs);
    let c = Case { turns: 2.0, ..C3 };
    let errs = convergence(&c, &[4, 8, 16], |h| eq49(2.0, 0.769, 0.64, h), None);
    assert!(errs[1] <= 5e-3, "n = 2 err at m = 8: {}", errs[1]);
    assert_orders(&errs);
}

#[test]
fn single_helix_in_case3_follows_eq49_and_is_a_saddle_in_compression() {
    for (h0, strain) in [(0.64, -0.5), (0.3, 1.0)] {
        let c = Case {
            h0,
            strain,
            steps: 10,
            only: r#", "only": ["R0"]"#,
            ..C3
        };
        let errs = convergence(&c, &[4, 8, 16], |h| eq49(1.0, 0.769, h0, h), None);
        assert!(errs[1] <= 5e-3, "single helix err at m = 8: {}", errs[1]);
        assert_orders(&errs);
        let r = solve(&scene(&c, 8));
        for s in &r.steps {
            if s.force.unwrap() < 0.0 {
                assert!(
                    s.negative_eigenvalues >= 1,
                    "compressed single helix reported stable at h = {:?}",
                    s.height
                );
            } else {
                assert_eq!(
                    s.negative_eigenvalues, 0,
                    "extended single helix unstable at h = {:?}",
                    s.height
                );
            }
        }
    }
}

#[test]
fn naturally_straight_rods_follow_eq57() {
    let model = r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 1.3, "rest": "straight"}"#;
    let c = Case {
        steps: 10,
        model,
        ..C3
    };
    let errs = convergence(&c, &[4, 8, 16], |h| 4.0 * (1.3 - 1.0) * PI * PI * h, None);
    // measured 7.06e-4
    assert!(errs[1] <= 2.1e-3, "err at m = 8: {}", errs[1]);
    assert_orders(&errs);
    // K3 = 1: the zero-stiffness plateau
    let model = r#"{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 1.0, "rest": "straight"}"#;
    let c = Case {
        strain: -0.8,
        steps: 16,
        model,
        ..C3
    };
    // at round-off at every m: the strain is the rotation vector of consecutive
    // frames, and with B1 = B2 = B3 the energy of a cell is B theta^2/(2 l); on the
    // screw-symmetric Case 3 state theta is the screw's turn 2 pi n/(cells per
    // rod), whatever the height, so the discrete energy is constant
    let errs = convergence(&c, &[4, 8, 16], |_| 0.0, Some(4.0 * PI * PI));
    for e in &errs {
        assert!(*e <= 1e-10, "plateau force not at round-off: {errs:?}");
    }
}

#[test]
fn case3_centring_constraints_carry_no_reaction() {
    let c = Case { steps: 5, ..C3 };
    // the whole structure: the symmetry cell leaves the centring constraints out
    // and writes zero multipliers for them
    let scene = rodnet::scene::parse(whole(&scene(&c, 4)).as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&scene).unwrap();
    let mut sys = rodnet::evaluation::System::new(&pb.structure);
    let opts = rodnet::driver::options(&scene);
    let out = rodnet::continuation::run(&mut sys, pb.state, &opts, |_, _, _| true);
    assert!(out.failure.is_none());
    let linear: Vec<f64> = pb
        .structure
        .constraints
        .iter()
        .zip(&out.state.multipliers)
        .filter(|(c, _)| matches!(c, rodnet::structure::Constraint::Linear(_)))
        .map(|(_, &m)| m)
        .collect();
    assert_eq!(linear.len(), 2, "x and y centring");
    for m in linear {
        assert!(m.abs() <= 1e-8, "centring reaction {m:e}");
    }
}

/// Cases 1, 2, 4 have no closed form: the three-mesh order of force_hat at
/// eps = -0.5, p = log2((F_8 - F_16)/(F_16 - F_32)), and the symmetry of the
/// eight rods (same end force) on the symmetric branch, measured on the whole
/// structure (`symmetry: ignore`: the cell would impose it).
#[test]
fn cases_1_2_4_converge_and_stay_symmetric() {
    for case in [1, 2, 4] {
        let c = Case { case, ..C3 };
        let f: Vec<f64> = [4, 8, 16, 32]
            .iter()
            .map(|&m| {
                let r = solve(&whole(&scene(&c, m)));
                assert_eq!(r.status, "complete", "{:?}", r.failure);
                for s in &r.steps {
                    assert!(s.constraint_violation <= 1e-9);
                    let fz: Vec<f64> = s.end_force.iter().map(|e| e.force[2]).collect();
                    let big = fz.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                    for v in &fz {
                        assert!(
                            (v - fz[0]).abs() <= 1e-8 * big,
                            "case {case}: rods' end forces differ: {fz:?}"
                        );
                    }
                }
                r.steps.last().unwrap().force_hat.unwrap()
            })
            .collect();
        let p = ((f[1] - f[2]) / (f[2] - f[3])).log2();
        let p4 = ((f[0] - f[1]) / (f[1] - f[2])).log2();
        let extrapolated = f[3] + (f[3] - f[2]) / 3.0;
        eprintln!("case {case}: force_hat {f:?}, orders {p4:.3} (m = 4, 8, 16) {p:.3} (8, 16, 32), extrapolated {extrapolated:.6}");
        assert!(p >= 1.7, "case {case}: order {p}");
        // the README's values at m = 32 (three decimals)
        let readme = [(1, -28.386), (2, -27.656), (4, -25.795)];
        let quoted = readme.iter().find(|x| x.0 == case).unwrap().1;
        assert!(
            (f[3] - quoted).abs() <= 5e-4,
            "case {case}: force_hat {} at m = 32, README says {quoted}",
            f[3]
        );
    }
}

/// The eight rods have the same curvature and twist profiles up to the
/// assembly's rotations and reflections, and every rod is in equilibrium under
/// what its joints (and, through the end links, the supports) exert on it: the forces and the moments about the origin
/// sum to zero (Eqs. 16-17 over the rod); interior joints act equally and
/// oppositely on their two rods.
#[test]
fn rods_balance_the_forces_and_moments_of_their_joints() {
    for case in [1, 2, 3, 4] {
        let c = Case {
            case,
            steps: 10,
            ..C3
        };
        // the whole structure: on the symmetry cell the rods of an orbit share
        // their unknowns, so the profiles below would agree by construction
        let r = solve(&whole(&scene(&c, 4)));
        let rods = &r.final_state.rods;
        // ensemble symmetry: every R_i has R0's profiles (rotation), every L_i the
        // mirror image (reflection: kappa1 kept, kappa2 and Omega change sign)
        let r0 = &rods[0];
        let scale_k = r0.kappa1.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for rod in rods {
            let sign = if rod.name.starts_with('R') { 1.0 } else { -1.0 };
            for (a, b, par) in [
                (&rod.kappa1, &r0.kappa1, 1.0),
                (&rod.kappa2, &r0.kappa2, sign),
                (&rod.omega, &r0.omega, sign),
            ] {
                for (x, y) in a.iter().zip(b.iter()) {
                    assert!(
                        (x - par * y).abs() <= 1e-8 * scale_k,
                        "case {case} rod {}: profiles differ from R0's",
                        rod.name
                    );
                }
            }
        }
        let joints: Vec<serde_json::Value> = r.final_state.joints.clone();
        let mut scale: f64 = 0.0;
        for j in &joints {
            for v in j["force_on"]
                .as_object()
                .unwrap()
                .values()
                .chain(j["moment_on"].as_object().unwrap().values())
            {
                for x in v.as_array().unwrap() {
                    scale = scale.max(x.as_f64().unwrap().abs());
                }
            }
        }
        for rod in rods {
            let mut f = [0.0f64; 3];
            let mut m = [0.0f64; 3];
            for j in &joints {
                let names: Vec<&str> = j["rods"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_str().unwrap())
                    .collect();
                let Some(k) = names.iter().position(|&n| n == rod.name) else {
                    continue;
                };
                let s = j["s"][k].as_f64().unwrap();
                let i = rod.s.iter().position(|&x| (x - s).abs() < 1e-12).unwrap();
                let p = rod.positions[i];
                let fo: Vec<f64> = j["force_on"][&rod.name]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let mo: Vec<f64> = j["moment_on"][&rod.name]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let cross = [
                    p[1] * fo[2] - p[2] * fo[1],
                    p[2] * fo[0] - p[0] * fo[2],
                    p[0] * fo[1] - p[1] * fo[0],
                ];
                for a in 0..3 {
                    f[a] += fo[a];
                    m[a] += mo[a] + cross[a];
                }
                if s > 1e-12 && s < 1.0 - 1e-12 {
                    let other = names[1 - k];
                    let fb: Vec<f64> = j["force_on"][other]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_f64().unwrap())
                        .collect();
                    for a in 0..3 {
                        assert!(
                            (fo[a] + fb[a]).abs() <= 1e-8 * scale,
                            "case {case}: joint forces not opposite"
                        );
                    }
                }
            }
            for a in 0..3 {
                assert!(
                    f[a].abs() <= 1e-8 * scale && m[a].abs() <= 1e-8 * scale,
                    "case {case} rod {}: force {f:?} moment {m:?} (scale {scale})",
                    rod.name
                );
            }
        }
    }
}

/// Eq. 35: in Case 3 the two end moments of a pair sum to
/// Q = 2 [B1 (kappa1 - kappa_s) b/c + B3 (Omega - Omega_s) a/c] e_phi, with no
/// e_r or e3 component. At a linked end the support's reaction moment is that sum.
#[test]
fn case3_pair_end_moments_follow_eq35() {
    let (n, k3, h0) = (1.0, 0.769, 0.64);
    let c = Case { turns: n, h0, ..C3 };
    let r = solve(&scene(&c, 8));
    let cc = 1.0 / (2.0 * PI * n);
    let geom = |h: f64| ((1.0 - h * h).sqrt() * cc, h * cc);
    let (a0, b0) = geom(h0);
    let (ks, os) = (-a0 / (cc * cc), b0 / (cc * cc));
    let mut num: f64 = 0.0;
    let mut den: f64 = 0.0;
    let mut off: f64 = 0.0;
    for s in &r.steps {
        let h = s.height.unwrap();
        let (a, b) = geom(h);
        let (k1, om) = (-a / (cc * cc), b / (cc * cc));
        let q = 2.0 * ((k1 - ks) * b / cc + k3 * (om - os) * a / cc);
        for re in s.reactions.iter().filter(|x| x.end == "end") {
            let rod = r
                .final_state
                .rods
                .iter()
                .find(|x| x.name == re.rod)
                .unwrap();
            let p = rod.positions.last().unwrap();
            let rr = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let er = [p[0] / rr, p[1] / rr, 0.0];
            let ephi = [-er[1], er[0], 0.0];
            let m = re.moment;
            let dot = |u: [f64; 3]| m[0] * u[0] + m[1] * u[1] + m[2] * u[2];
            // the support's reaction moment at the top equals Q (e_phi = e3 x e_r)
            num = num.max((dot(ephi) - q).abs());
            den = den.max(q.abs());
            off = off.max(dot(er).abs()).max(m[2].abs());
        }
    }
    let err = num / den;
    eprintln!(
        "Eq. 35: relative error {err:e}, largest e_r or e3 component {:e}",
        off / den
    );
    assert!(err <= 5e-3, "pair end moment error {err}");
    assert!(off <= 1e-8 * den, "e_r/e3 components {off:e}");
}

/// Largest distance of the node centroid of the rods from the e3 axis.
fn centroid_offset(pts: &[[f64; 3]]) -> f64 {
    let (cx, cy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p[0], a.1 + p[1]));
    (cx / pts.len() as f64).hypot(cy / pts.len() as f64)
}

fn final_points(r: &rodnet::results::Results) -> Vec<[f64; 3]> {
    r.final_state
        .rods
        .iter()
        .flat_map(|x| x.positions.iter().copied())
        .collect()
}

/// Fig. 3 (n = 3, Case 1, eps 0 -> -0.5, `leave`): the single helix bends away
/// from the axis (it drifts smoothly; its smallest eigenvalue stays positive,
/// see the closing note of the scan n = 1..3), a run from a 1e-3 L imperfection
/// along its first mode reaches the same offset, and the assembly stays on the
/// axis and stable.
#[test]
fn fig3_single_helix_drifts_assembly_stays_on_axis() {
    let helix = Case {
        case: 1,
        turns: 3.0,
        only: r#", "only": ["R0"]"#,
        ..C3
    };
    let text = scene(&helix, 8).replace(
        "\"steps\": 25}",
        "\"steps\": 25}, \"solver\": {\"on_saddle\": \"leave\"}",
    );
    let r = solve(&text);
    assert_eq!(r.status, "complete");
    let off = centroid_offset(&final_points(&r));
    eprintln!("single helix, n = 3: centroid offset {off:.4} L");
    assert!(r.steps.iter().all(|s| s.negative_eigenvalues == 0));
    assert!(off > 0.02, "single helix stayed on the axis: {off}");

    // the same from a first-mode imperfection of 1e-3 L (largest lateral displacement)
    let sc = rodnet::scene::parse(text.as_bytes()).unwrap();
    let pb = rodnet::driver::problem(&sc).unwrap();
    let s = &pb.structure;
    let mut sys = rodnet::evaluation::System::new(s);
    let ev = sys.evaluate(&pb.state, rodnet::evaluation::Derivatives::Hessian);
    let mult = pb.state.multipliers.clone();
    let lmin = sys.min_eigenvalue(&ev, &mult).unwrap();
    let mode = sys
        .lowest_mode(&ev, &mult, lmin - 1e-3 * lmin.abs())
        .unwrap();
    let dq = sys.to_full(&mode);
    let lateral = (0..s.n_points)
        .map(|p| dq[3 * p].hypot(dq[3 * p + 1]))
        .fold(0.0, f64::max);
    assert!(lateral > 0.0, "the first mode has no lateral part");
    let scaled: Vec<f64> = dq.iter().map(|v| v * 1e-3 / lateral).collect();
    let start = pb.state.apply(s, &scaled);
    let out =
        rodnet::continuation::run(&mut sys, start, &rodnet::driver::options(&sc), |_, _, _| {
            true
        });
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let pts: Vec<[f64; 3]> = (0..s.n_points)
        .map(|p| [out.state.x[p][0], out.state.x[p][1], out.state.x[p][2]])
        .collect();
    let imperfect = centroid_offset(&pts);
    eprintln!(
        "single helix from a 1e-3 L first-mode imperfection: centroid offset {imperfect:.4} L"
    );
    assert!((imperfect - off).abs() <= 0.2 * off, "{imperfect} vs {off}");

    // measured on the whole structure (the symmetry cell would impose the axis)
    let assembly = Case { only: "", ..helix };
    let r = solve(&whole(&scene(&assembly, 8)));
    let off = centroid_offset(&final_points(&r));
    eprintln!("assembly, n = 3: centroid offset {off:e} L");
    assert!(r.steps.iter().all(|s| s.negative_eigenvalues == 0));
    assert!(off < 1e-12, "assembly left its axis: {off}");
}

/// `rodnet run --richardson`: the error estimate is close to the true error of
/// the force (Case 3, closed form) and the extrapolated force is far more accurate.
#[test]
fn richardson_estimates_the_error_and_extrapolates() {
    let c = C3;
    let (code, r, _dir) = run_cli(&scene(&c, 8), &["--richardson"]);
    assert_eq!(code, Some(0));
    let r = r.unwrap();
    let (mut raw, mut ext, mut den): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut n = 0;
    // largest |estimate - true error| / true error over the steps
    let mut worst: f64 = 0.0;
    for s in r["steps"].as_array().unwrap() {
        let Some(fe) = s["force_extrapolated"].as_f64() else {
            continue;
        };
        n += 1;
        let exact = 8.0 * eq49(1.0, 0.769, 0.64, s["height"].as_f64().unwrap());
        let f = s["force"].as_f64().unwrap();
        let true_err = (f - exact).abs();
        let est = s["force_error_estimate"].as_f64().unwrap();
        worst = worst.max((est - true_err).abs() / true_err);
        raw = raw.max(true_err);
        ext = ext.max((fe - exact).abs());
        den = den.max(exact.abs());
    }
    eprintln!(
        "richardson: raw error {:e}, extrapolated {:e} ({n} steps), estimate off the true error by {worst:e} at worst",
        raw / den,
        ext / den
    );
    // measured 1.2e-2
    assert!(
        worst <= 3.6e-2,
        "the estimate is {worst:e} off the true error"
    );
    assert!(n >= 25);
    assert!(ext <= raw / 10.0);
}
