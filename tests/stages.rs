//! Load stages: stage k ramps its moves, rotations, twists and loads while
//! the earlier ones are held at their full values.

mod common;
use common::*;
use rodnet::analytic::elastica::force_for_shortening;

/// A cantilever (L = 1, B = 1) with two small tip loads, P1 along -e3 and P2
/// along e2 (P L^2/B = 1e-3), applied in two stages (P1 in stage 0 with 3
/// steps, P2 in stage 1 with 2) and both in one stage: a conservative system
/// on a unique branch ends in the same state (1e-9). Every step records its
/// stage; lambda is the stage's ramp, and the stage-0 load stays at full value
/// through stage 1 (after stage 0 the tip has the deflection of P1 alone).
#[test]
fn two_stages_end_where_one_does() {
    let scene = |stage: usize, steps: &str| {
        format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
  "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
  "loads": [{{"rod": "A", "end": "end", "force": [0, 0, -1e-3]}},
            {{"rod": "A", "end": "end", "force": [0, 1e-3, 0], "stage": {stage}}}],
  "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"}},
  "solver": {{"tolerance": 1e-12}},
  "mesh": {{"edges": 16}}, "continuation": {{"steps": {steps}}}}}"#
        )
    };
    let staged = solve(&scene(1, "[3, 2]"));
    let single = solve(&scene(0, "3"));
    assert_eq!(staged.status, "complete", "{:?}", staged.failure);
    assert_eq!(single.status, "complete", "{:?}", single.failure);
    let stages: Vec<(usize, f64)> = staged.steps.iter().map(|s| (s.stage, s.lambda)).collect();
    let expect = [(0, 1.0 / 3.0), (0, 2.0 / 3.0), (0, 1.0), (1, 0.5), (1, 1.0)];
    assert_eq!(stages.len(), expect.len(), "{stages:?}");
    for ((k, l), (ek, el)) in stages.iter().zip(expect) {
        assert_eq!(*k, ek, "{stages:?}");
        assert!((l - el).abs() <= 1e-12, "{stages:?}");
    }
    let (pa, pb) = (
        &staged.final_state.rods[0].positions,
        &single.final_state.rods[0].positions,
    );
    let mut worst = 0.0f64;
    for (p, q) in pa.iter().zip(pb) {
        for k in 0..3 {
            worst = worst.max((p[k] - q[k]).abs());
        }
    }
    eprintln!("two stages against one: positions differ by {worst:e}");
    assert!(worst <= 1e-9, "{worst:e}");
    let (ea, eb) = (staged.steps.last().unwrap(), single.steps.last().unwrap());
    assert!((ea.energy - eb.energy).abs() <= 1e-9 * eb.energy);
    assert!((ea.potential - eb.potential).abs() <= 1e-9 * eb.energy);
}

/// A strip (64 edges) clamped at both ends and shortened by 0.1 L in stage 0
/// (10 steps), then pushed up at midspan by a force F L^2/B = 1 in stage 1
/// (4 steps). At the end of stage 0 it is the clamped elastica (force within
/// 5e-3 of 16 K(k)^2 B/L^2, as in tests/elastica.rs); through stage 1 the ends
/// stay where stage 0 left them, and the push stores energy.
#[test]
fn a_strip_is_buckled_in_stage_zero_and_pushed_in_stage_one() {
    let text = straight_rod(
        [1.0, 0.0, 0.0],
        r#"{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"},
           {"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.1, 0, 0]}"#,
        r#""loads": [{"rod": "A", "s": 0.5, "force": [0, 0, 1.0], "stage": 1}],"#,
        64,
        1,
    )
    .replace(r#""steps": 1"#, r#""steps": [10, 4]"#);
    let r = solve(&text);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let end0 = r.steps.iter().rposition(|s| s.stage == 0).unwrap();
    assert_eq!(end0, 9);
    let s0 = &r.steps[end0];
    assert!((s0.lambda - 1.0).abs() <= 1e-12);
    let exact = force_for_shortening(0.1);
    let err = (s0.force.unwrap() - exact).abs() / exact;
    eprintln!(
        "end of stage 0: force {} against the elastica's {exact} ({err:e})",
        s0.force.unwrap()
    );
    assert!(err <= 5e-3, "{err}");
    let rod = &r.final_state.rods[0];
    let tip = rod.positions.last().unwrap();
    assert!(
        (tip[0] - 0.9).abs() <= 1e-12 && tip[2].abs() <= 1e-12,
        "{tip:?}"
    );
    assert_eq!(r.steps.len(), 14);
    assert!(r.steps[10..].iter().all(|s| s.stage == 1));
    assert!(
        r.steps[13].energy > r.steps[9].energy,
        "the push stores energy"
    );
}

/// Bad input for stages: a list of counts that is not one per stage, a zero
/// count.
#[test]
fn bad_stages_are_rejected_with_their_path() {
    let good = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0,0,0], "to": [1, 0, 0]}}}],
  "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}],
  "loads": [{"rod": "A", "end": "end", "force": [0, 0, -1e-3], "stage": 1}],
  "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
  "mesh": {"edges": 8}, "continuation": {"steps": [2, 3]}}"#;
    assert!(rodnet::parse(good.as_bytes()).is_ok());
    let cases = [
        (good.replace("[2, 3]", "[2]"), "continuation.steps"),
        (good.replace("[2, 3]", "[2, 3, 4]"), "continuation.steps"),
        (good.replace("[2, 3]", "[2, 0]"), "continuation.steps[1]"),
        (
            good.replace(r#""stage": 1"#, r#""stage": -1"#),
            "loads[0].stage",
        ),
    ];
    rejected_at(good, &cases);
}
