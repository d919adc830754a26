//! Interruptions: SIGINT/SIGTERM keep the converged steps (status incomplete,
//! failure "interrupted", exit 3); SIGKILL at any moment leaves a results.json
//! that parses and holds every step it claims (atomic rewrite).

use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// A run of a few seconds: an assembly with many small steps.
const LONG: &str = r#"{"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64},
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
 "boundary": {"case": 1}, "mesh": {"edges_between_joints": 4},
 "continuation": {"to_strain": -0.5, "steps": 400}}"#;

fn start(dir: &std::path::Path) -> Child {
    let scene = dir.join("long.json");
    std::fs::write(&scene, LONG).unwrap();
    Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--quiet")
        .spawn()
        .unwrap()
}

fn steps_written(dir: &std::path::Path) -> Option<serde_json::Value> {
    let text = std::fs::read(dir.join("out").join("results.json")).ok()?;
    Some(serde_json::from_slice(&text).expect("results.json must always parse"))
}

fn wait_for_steps(dir: &std::path::Path, n: usize) {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if let Some(v) = steps_written(dir) {
            if v["steps"].as_array().map_or(0, |a| a.len()) >= n {
                return;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("no progress");
}

#[test]
fn sigint_and_sigterm_keep_the_converged_steps() {
    for signal in ["-INT", "-TERM"] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = start(dir.path());
        wait_for_steps(dir.path(), 2);
        Command::new("kill")
            .arg(signal)
            .arg(child.id().to_string())
            .status()
            .unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(3), "{signal}");
        let v = steps_written(dir.path()).unwrap();
        assert_eq!(v["status"], "incomplete");
        assert_eq!(v["failure"], "interrupted");
        let steps = v["steps"].as_array().unwrap();
        assert!(steps.len() >= 2 && steps.len() < 400);
    }
}

/// SIGKILL at moments spread over a run, each after the first step is on disk:
/// results.json exists, parses, and holds at least the steps that were there
/// before the kill, in order and converged.
#[test]
fn sigkill_never_leaves_a_broken_results_file() {
    for delay_ms in [0u64, 7, 40, 150, 400] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = start(dir.path());
        wait_for_steps(dir.path(), 1);
        std::thread::sleep(Duration::from_millis(delay_ms));
        // the kill must land mid-run (400 steps take seconds): a file written only
        // at the end would otherwise pass
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the kill"
        );
        child.kill().unwrap();
        child.wait().unwrap();
        let v = steps_written(dir.path()).expect("results.json missing after a kill");
        let steps = v["steps"].as_array().unwrap();
        assert!(
            !steps.is_empty(),
            "killed after {delay_ms} ms: no step kept"
        );
        let mut last = 0.0;
        for s in steps {
            let l = s["lambda"].as_f64().unwrap();
            assert!(l > last, "steps out of order");
            last = l;
            assert!(s["residual"].as_f64().unwrap() <= 1e-8);
            assert!(s["force"].as_f64().is_some());
        }
    }
}
