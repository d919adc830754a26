//! The proximity warning: rods closer than their materials' thickness are
//! reported (no contact is modelled), and rods that meet by design at joints
//! are not.

mod common;
use common::*;

/// A ring (R = 1, thickness 0.1) clamped at the bottom, its top point pushed
/// down by 1.95 R: at the last step the top comes within 0.05 of the bottom,
/// half a turn away along the ring, and the warning names the ring twice, the
/// arc lengths 0 and pi R and the distance 0.05 (the two points are nodes, on
/// the axis); the steps before are farther apart than the thickness. The CLI's
/// summary line says so.
#[test]
fn a_ring_squashed_through_itself_is_reported() {
    let scene = r#"{"materials": {"wire": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "initial", "thickness": 0.1}},
 "rods": [{"name": "ring", "material": "wire", "closed": true, "shape": {"circle": {"center": [0,0,0], "radius": 1.0, "normal": [0,1,0], "start": [0,0,-1]}}}],
 "supports": [{"rod": "ring", "s": 0.0, "translation": "fixed", "rotation": "clamped"},
              {"rod": "ring", "s": 3.141592653589793, "translation": "fixed", "rotation": "free", "move": [0, 0, -1.95]}],
 "mesh": {"edges": 64}, "continuation": {"steps": 20}}"#;
    let r = solve(scene);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    let w = &r.warnings[0];
    assert_eq!(w.step, 20);
    assert_eq!(w.rods, ["ring".to_string(), "ring".to_string()]);
    assert!(
        w.s[0].abs() <= 1e-12 && (w.s[1] - std::f64::consts::PI).abs() <= 1e-12,
        "{w:?}"
    );
    assert!((w.distance - 0.05).abs() <= 1e-9, "{w:?}");
    // without a thickness there is no check
    let r = solve(&scene.replace(r#", "thickness": 0.1"#, ""));
    assert!(r.warnings.is_empty());
    // the run's summary line says so
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ring.json");
    std::fs::write(&path, scene).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: rods closer than their thickness at 1 step(s), first at step 20 (ring and ring"),
        "{err}"
    );
}

/// The paper's assemblies compressed to half their height (Fig. 3, three
/// turns, and Case 1 of Figs. 6-9, one turn), with a thickness of 0.01 L:
/// the helices cross at every joint, at angles down to about 37 degrees, and
/// stay close near it, but they meet there by design: no warning. (Fig. 4's
/// initial state, h0 = 0.01 L, is a genuinely crowded flat spiral: with this
/// thickness it is reported, rightly.)
#[test]
fn the_paper_assemblies_raise_no_warning_at_their_joints() {
    for name in ["fig3-assembly-case1", "fig6-9-case1-compression"] {
        let text = std::fs::read_to_string(format!("scenes/{name}.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["model"]["thickness"] = serde_json::json!(0.01);
        v["continuation"]["steps"] = serde_json::json!(8);
        let r = solve(&v.to_string());
        assert_eq!(r.status, "complete", "{name}: {:?}", r.failure);
        assert!(r.warnings.is_empty(), "{name}: {:?}", &r.warnings[..1]);
    }
}

/// A rod (L = 1, thickness 0.1 L) clamped at both ends, its end brought in by
/// 0.7 L and turned by 80 rad about the axis: far past Greenhill's critical
/// twist (M L/B1 = 2.86 pi for clamped ends without axial load, an end
/// rotation of 2.86 pi B1/B3 = 11.7 rad of a straight rod; under `leave` the
/// state it follows is left at step 2), it coils, and at the last step the coil closes on itself: its
/// points at s = 0.15 and 0.85 come within 0.067 L, below the thickness, and
/// the warning says so. Nothing is reported before (the same run, thinner:
/// 0.03 L, reports nothing: its closest approach is 0.061 L).
#[test]
fn a_rod_twisted_past_greenhill_coils_into_itself_and_is_reported() {
    let scene = |t: f64| {
        format!(
            r#"{{"materials": {{"wire": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight", "thickness": {t}}}}},
 "rods": [{{"name": "A", "material": "wire", "shape": {{"straight": {{"from": [0,0,0], "to": [1, 0, 0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}},
              {{"rod": "A", "end": "end", "translation": "fixed", "rotation": "clamped", "move": [-0.7, 0, 0], "rotate": [80, 0, 0]}}],
 "solver": {{"on_saddle": "leave"}},
 "mesh": {{"edges": 64}}, "continuation": {{"steps": 50}}}}"#
        )
    };
    let r = solve(&scene(0.1));
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    assert!(r.steps.iter().any(|s| s.left_saddle.is_some()));
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    let w = &r.warnings[0];
    assert_eq!(w.step, r.steps.len());
    assert_eq!(w.rods, ["A".to_string(), "A".to_string()]);
    assert!((w.s[1] - w.s[0]).abs() > 0.5 && w.distance < 0.1, "{w:?}");
    assert!(solve(&scene(0.03)).warnings.is_empty());
}
