//! Pure twist (exact for every mesh with clamped end half-cells) and the
//! stress-free helix (zero residual before any move).

mod common;
use common::*;

fn twist(edges: usize, phi: f64) -> String {
    straight_rod(
        [0.0, 0.0, 1.0],
        &format!(
            r#"{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "A", "end": "end", "translation": ["x", "y"], "rotation": "clamped", "rotate": [0, 0, {phi}]}}"#
        ),
        "",
        edges,
        4,
    )
}

#[test]
fn pure_twist_energy_and_reactions_are_exact() {
    let (b3, l) = (0.77, 1.0);
    for edges in [4, 16, 64] {
        for phi in [1.0f64, 3.0] {
            let r = solve(&twist(edges, phi));
            assert_eq!(r.status, "complete");
            let s = r.steps.last().unwrap();
            let exact = b3 * phi * phi / (2.0 * l);
            assert!(
                (s.energy - exact).abs() <= 1e-10 * exact,
                "N={edges} phi={phi}: {} vs {exact}",
                s.energy
            );
            assert_eq!(s.negative_eigenvalues, 0);
            let m = b3 * phi / l;
            for re in &s.reactions {
                for f in re.force {
                    assert!(f.abs() < 1e-10, "reaction force {:?}", re.force);
                }
                let sign = if re.end == "end" { 1.0 } else { -1.0 };
                assert!(
                    (re.moment[2] - sign * m).abs() < 1e-10 * m
                        && re.moment[0].abs() < 1e-10
                        && re.moment[1].abs() < 1e-10,
                    "{re:?}"
                );
            }
        }
    }
}

fn helix(edges: usize) -> String {
    format!(
        r#"{{"rods": [{{"name": "H", "shape": {{"helix": {{"radius": 0.15, "pitch": 0.4, "turns": 1.5, "phase": 0.3, "handedness": "left"}}}}}}],
  "supports": [{{"rod": "H", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "H", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [0, 0, -0.05]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.3, "B3": 0.769, "rest": "initial"}},
  "mesh": {{"edges": {edges}}}, "continuation": {{"steps": 2}}}}"#
    )
}

#[test]
fn stress_free_helix_is_in_equilibrium_before_any_move() {
    for edges in [64, 1024] {
        let scene = rodnet::scene::parse(helix(edges).as_bytes()).unwrap();
        let pb = rodnet::driver::problem(&scene).unwrap();
        let sys = rodnet::evaluation::System::new(&pb.structure);
        let ev = sys.evaluate(&pb.state, rodnet::evaluation::Derivatives::Gradient);
        let r = sys.residual(&ev, &pb.state.multipliers);
        let rn = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(rn <= 1e-12, "residual {rn:e} at {edges} edges");
        assert!(ev.energy.abs() <= 1e-24, "energy {}", ev.energy);
        let g = sys.lagrangian_gradient(&ev, &pb.state.multipliers, 0.0);
        let re = rodnet::response::reactions(&pb.structure, &pb.state, &g);
        let f = rodnet::response::move_force(&pb.structure, &re).unwrap();
        assert!(f.abs() <= 1e-12, "force {f:e}");
    }
    // and the move then loads it: the force is positive (the helix resists)
    let r = solve(&helix(64));
    assert_eq!(r.status, "complete");
    assert!(r.steps[0].force.unwrap() > 0.0);
}

/// Explicit rods joined at their midpoints (pin, ball, weld): the joint forces on
/// the two rods are opposite (a tip load on A across and along the plane of the
/// rods); a ball transmits no moment; a pin transmits none
/// about its axis (the joint body's d2, which rod B turns about freely) but
/// does about the other axes; a weld transmits a moment about every axis,
/// the pin's axis included. The pin axis is read from the solved state's joint
/// body (its frame is rod A's material frame at the joint, turned with it).
#[test]
fn explicit_joints_transmit_what_their_kind_allows() {
    for kind in ["pin", "ball", "weld"] {
        let text = format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1,0,0]}}}}}},
                        {{"name": "B", "shape": {{"straight": {{"from": [0.5,-0.5,0], "to": [0.5,0.5,0]}}}}}}],
  "joints": [{{"rods": ["A", "B"], "s": [0.5, 0.5], "kind": "{kind}"}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "B", "end": "start", "translation": "fixed", "rotation": "clamped"}},
               {{"rod": "B", "end": "end", "translation": ["x", "z"], "rotation": "clamped"}}],
  "loads": [{{"rod": "A", "end": "end", "force": [0, 0.2, -0.5]}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "mesh": {{"edges": 16}}, "continuation": {{"steps": 2}}}}"#
        );
        let r = solve(&text);
        assert_eq!(r.status, "complete", "{kind}: {:?}", r.failure);
        let residual = r.steps.last().unwrap().residual;
        let j = &r.final_state.joints[0];
        let v = |key: &str, rod: &str| -> Vec<f64> {
            j[key][rod]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let (fa, fb) = (v("force_on", "A"), v("force_on", "B"));
        for k in 0..3 {
            assert!(
                (fa[k] + fb[k]).abs() <= 1e-8,
                "{kind}: joint forces {fa:?} {fb:?}"
            );
        }
        // the joint body's frame in the same (deterministic) solve
        let sc = rodnet::scene::parse(text.as_bytes()).unwrap();
        let pb = rodnet::driver::problem(&sc).unwrap();
        let mut sys = rodnet::evaluation::System::new(&pb.structure);
        let out = rodnet::continuation::run(
            &mut sys,
            pb.state,
            &rodnet::driver::options(&sc),
            |_, _, _| true,
        );
        assert!(out.failure.is_none());
        let body = pb.structure.joints[0].bodies[0];
        let frame = out.state.body_frames[body];
        let ma = v("moment_on", "A");
        let about = |k: usize| (0..3).map(|i| ma[i] * frame[(i, k)]).sum::<f64>().abs();
        let m = ma.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let axis = about(1);
        let across = about(0).max(about(2));
        eprintln!("{kind}: |M_A| {m:e}, about the pin axis {axis:e}, across it {across:e}, residual {residual:e}");
        match kind {
            "ball" => assert!(m <= 1e-8, "a ball joint carried a moment {ma:?}"),
            // the moment about the axis is zero to the residual of the solve
            // (scaled residual about 1e-12, moments about 0.1)
            "pin" => {
                assert!(axis <= 1e-10, "the pin carried {axis:e} about its axis");
                assert!(across > 1e-3, "the pin carried no moment across its axis");
            }
            _ => assert!(
                axis > 1e-3 && across > 1e-3,
                "the weld carried {axis:e} about d2, {across:e} across"
            ),
        }
    }
}
