//! Interruptions: SIGINT/SIGTERM keep the converged steps (status incomplete,
//! failure "interrupted", exit 3) and act within one solver iteration; SIGKILL at
//! any moment leaves a results.json that parses and holds every step it claims
//! (atomic rewrite), and steps.jsonl with every step finished, which `rodnet
//! recover` puts back into results.json.

use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// A run of about 1.5 s: an assembly with many small steps.
const LONG: &str = r#"{"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64},
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
 "boundary": {"case": 1}, "mesh": {"edges_between_joints": 8},
 "continuation": {"to_strain": -0.5, "steps": 1000}}"#;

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

/// Wait until `n` steps are finished: in results.json (rewritten after the first step,
/// then at intervals) or in the step log (every step at once).
fn wait_for_steps(dir: &std::path::Path, n: usize) {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        let logged = std::fs::read_to_string(dir.join("out").join("steps.jsonl"))
            .map_or(0, |l| l.matches('\n').count());
        if let Some(v) = steps_written(dir) {
            if v["steps"].as_array().map_or(0, |a| a.len()) >= n.min(1) && logged >= n {
                return;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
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
        assert!(steps.len() >= 2 && steps.len() < 1000);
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
        // the kill must land mid-run (1000 steps take about 1.5 s): a file written only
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
        // every finished step is in the log, and recover puts them all back
        let log = std::fs::read_to_string(dir.path().join("out/steps.jsonl")).unwrap();
        let logged = log.matches('\n').count();
        assert!(logged >= steps.len(), "the log lost steps");
        let out = Command::new(env!("CARGO_BIN_EXE_rodnet"))
            .arg("recover")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let v = steps_written(dir.path()).unwrap();
        let recovered = v["steps"].as_array().unwrap();
        assert_eq!(recovered.len(), logged, "killed after {delay_ms} ms");
        assert_eq!(
            &recovered[..steps.len()],
            &steps[..],
            "recover changed a step"
        );
        assert_eq!(v["failure"], "killed (recovered from steps.jsonl)");
        let mut last = 0.0;
        for s in recovered {
            let l = s["lambda"].as_f64().unwrap();
            assert!(l > last, "recovered steps out of order");
            last = l;
        }
    }
}

/// One load step that takes Newton about 20 iterations (a 4000-edge cantilever under a
/// tip load of 300 B1/L^2 applied at once; each iteration some 30 ms).
const HARD_STEP: &str = r#"{"rods": [{"name": "A", "shape": {"straight": {"from": [0, 0, 0], "to": [1, 0, 0]}}}],
 "supports": [{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}],
 "loads": [{"rod": "A", "end": "end", "force": [0, -300.0, 0]}],
 "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.77, "rest": "straight"},
 "mesh": {"edges": 4000}, "continuation": {"steps": 1}}"#;

/// SIGINT sent as soon as the step's first Newton iteration is logged stops the solve
/// at the next iteration: exit 3 "interrupted", the partial step not recorded. The
/// bound is on the iterations logged after the signal, not on the clock.
#[test]
fn sigint_is_honoured_within_one_newton_iteration() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("hard.json");
    std::fs::write(&scene, HARD_STEP).unwrap();
    let run = |out: &str| {
        Command::new(env!("CARGO_BIN_EXE_rodnet"))
            .arg("run")
            .arg(&scene)
            .arg("--out")
            .arg(dir.path().join(out))
            .args(["--quiet", "--log-iterations", "--threads", "1"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    // the step uninterrupted: many iterations
    let full = run("full").wait_with_output().unwrap();
    assert_eq!(full.status.code(), Some(0));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("full/results.json")).unwrap())
            .unwrap();
    let needed = v["steps"][0]["iterations"].as_u64().unwrap();
    assert!(
        needed >= 10,
        "the step must take many iterations ({needed})"
    );

    let mut child = run("cut");
    let stderr = std::io::BufReader::new(child.stderr.take().unwrap());
    let (mut signalled, mut after) = (false, 0usize);
    for line in stderr.lines() {
        let line = line.unwrap();
        if !line.starts_with("iteration") {
            continue;
        }
        if signalled {
            after += 1;
        } else if line.starts_with("iteration 1:") {
            Command::new("kill")
                .arg("-INT")
                .arg(child.id().to_string())
                .status()
                .unwrap();
            signalled = true;
        }
    }
    assert!(signalled, "no iteration was logged");
    assert_eq!(child.wait().unwrap().code(), Some(3));
    // the iterate being computed when the signal landed may still be logged, then it stops
    assert!(
        after <= 2,
        "{after} more iterations after the signal (of {needed})"
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("cut/results.json")).unwrap())
            .unwrap();
    assert_eq!(v["status"], "incomplete");
    assert_eq!(v["failure"], "interrupted");
    assert_eq!(
        v["steps"].as_array().unwrap().len(),
        0,
        "the partial step was recorded"
    );
}
