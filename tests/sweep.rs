//! `rodnet sweep`: a study of 100 small points killed half way resumes without
//! recomputing what finished and ends with the same table as an uninterrupted
//! run; bad sweep files name the point and the path and run nothing; status,
//! retry, stale results, subsets, collection and plots.

mod common;
use common::sweeps::*;
use serde_json::Value;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// A clamped-clamped elastica of 5 steps (about 5 ms a point).
/// 25 x 2 x 2 = 100 points.
const HUNDRED: &str = r#"{"base": "base.json",
 "vary": {"supports.1.move.0": {"from": -0.05, "to": -0.3, "count": 25},
          "mesh.edges": [16, 32], "model.B3": [0.77, 1.0]}}"#;

/// Processes whose command line mentions `needle` (the point runs of a directory).
fn processes_mentioning(needle: &str) -> Vec<String> {
    let mut out = vec![];
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(c) = std::fs::read(e.path().join("cmdline")) {
            let c = String::from_utf8_lossy(&c).replace('\0', " ");
            if c.contains(needle) && c.contains(" run ") {
                out.push(c);
            }
        }
    }
    out
}

/// Start `rodnet sweep FILE --out DIR --jobs JOBS --quiet` in the background.
fn start_sweep(file: &Path, dir: &Path, jobs: usize) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_rodnet"))
        .args(["sweep", s(file), "--out", s(dir), "--quiet", "--jobs"])
        .arg(jobs.to_string())
        .spawn()
        .unwrap()
}

/// SIGKILL the executor, then wait (at most `seconds`) until no point process of `dir`
/// is left.
fn kill_and_wait_for_the_points(mut child: std::process::Child, dir: &Path, seconds: u64) {
    child.kill().unwrap();
    child.wait().unwrap();
    let t = Instant::now();
    while !processes_mentioning(s(dir)).is_empty() {
        assert!(
            t.elapsed() < Duration::from_secs(seconds),
            "point processes outlived the executor: {:?}",
            processes_mentioning(s(dir))
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_sweep_killed_half_way_resumes_without_recomputing_and_matches_an_uninterrupted_run() {
    let (tmp, file) = study(HUNDRED);
    let whole = tmp.path().join("whole");
    sweep_ok(&file, &whole, &["--jobs", "2"]);
    assert_eq!(complete(&whole).len(), 100);
    for id in ids(&whole) {
        assert_eq!(
            results(&whole, &id).unwrap()["rodnet_version"],
            env!("CARGO_PKG_VERSION")
        );
    }

    let cut = tmp.path().join("cut");
    let mut child = start_sweep(&file, &cut, 2);
    let t = Instant::now();
    while complete(&cut).len() < 30 {
        assert!(t.elapsed() < Duration::from_secs(60), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // the running points die with the executor
    kill_and_wait_for_the_points(child, &cut, 5);
    // (an outliving point would finish and write its results; see also
    // point_processes_die_with_the_executor)
    let finished = complete(&cut);
    assert!(
        finished.len() >= 30 && finished.len() < 100,
        "killed with {} of 100 points finished",
        finished.len()
    );
    let status = rodnet(&["sweep", "--status", s(&cut)]);
    let line = String::from_utf8_lossy(&status.stdout).to_string();
    assert!(
        line.contains(&format!("{} done", finished.len()))
            && line.contains(&format!("{} unfinished", 100 - finished.len())),
        "{line}"
    );
    let before: Vec<Vec<u8>> = finished
        .iter()
        .map(|id| std::fs::read(cut.join("points").join(id).join("results.json")).unwrap())
        .collect();

    sweep_ok(&file, &cut, &["--jobs", "2"]);
    assert_eq!(complete(&cut).len(), 100);
    for (id, b) in finished.iter().zip(&before) {
        let now = std::fs::read(cut.join("points").join(id).join("results.json")).unwrap();
        assert!(&now == b, "point {id} was computed again");
    }
    assert_eq!(table_without_times(&cut), table_without_times(&whole));
    // a rerun of a finished sweep runs nothing and changes nothing
    sweep_ok(&file, &cut, &[]);
    assert_eq!(table_without_times(&cut), table_without_times(&whole));
}

#[test]
fn bad_sweep_files_name_the_point_and_the_path_and_run_nothing() {
    let cases: [(&str, &[&str]); 7] = [
        (
            r#"{"base": "base.json", "vary": {"model.Bx": [1.0]}}"#,
            &["point 1", "model.Bx", "not in the base scene"],
        ),
        (
            r#"{"base": "base.json", "vary": {"mesh.edges": [8, "many"]}}"#,
            &["point 2", "mesh.edges = \"many\"", "mesh.edges"],
        ),
        (
            r#"{"base": "base.json", "vary": {"model.B3": {"from": 0.5, "to": 1, "count": 0}}}"#,
            &["vary.model.B3", "empty range"],
        ),
        (
            r#"{"base": "base.json", "vary": {"supports.5.move.0": [1.0]}}"#,
            &["point 1", "supports.5.move.0", "out of range"],
        ),
        (
            r#"{"base": "base.json", "vary": {"mesh.edges": [8, 0]}}"#,
            &["point 2", "mesh.edges"],
        ),
        (
            r#"{"base": "base.json", "vary": {"model.B3": [0.5, 0.7], "mesh.edges": [8]}, "combine": "zip"}"#,
            &["zip", "model.B3", "mesh.edges"],
        ),
        (
            r#"{"base": "base.json", "vary": {"model.B3": [0.5, 0.5]}}"#,
            &["points 1 and 2", "same scene"],
        ),
    ];
    for (text, needles) in cases {
        let (tmp, file) = study(text);
        let out = tmp.path().join("out");
        let o = rodnet(&["sweep", s(&file), "--out", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        for n in needles {
            assert!(err.contains(n), "{text}: {err:?} lacks {n:?}");
        }
        assert!(err.contains("sweep.json"), "{err}");
        assert!(!out.exists(), "{text}: something was written");
    }
}

#[test]
fn status_retry_stale_subsets_richardson_and_plots() {
    // max_iterations 1 fails the first step with a reason; 4 points in all
    let (tmp, file) = study(
        r#"{"base": "base.json",
            "vary": {"solver.max_iterations": [1, 50], "mesh.edges": [16, 32]}}"#,
    );
    let dir = tmp.path().join("out");
    let o = rodnet(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    assert_eq!(o.status.code(), Some(3), "some points fail: {o:?}");
    let status = |dir: &Path| {
        String::from_utf8_lossy(&rodnet(&["sweep", "--status", s(dir)]).stdout).to_string()
    };
    assert!(status(&dir).contains("2 done, 2 failed, 0 unfinished, 0 stale"));
    let all = ids(&dir);
    let rows: Vec<Value> = std::fs::read_to_string(dir.join("sweep.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 4);
    // product order: the first path slowest
    assert_eq!(rows[0]["solver.max_iterations"], 1);
    assert_eq!(rows[1]["mesh.edges"], 32);
    assert_eq!(rows[0]["status"], "incomplete");
    assert!(rows[0]["failure"].as_str().unwrap().contains("iterations"));
    // Richardson on the m = 16 row of the converged pair, from the two final forces
    let (f16, f32_) = (
        rows[2]["final_force"].as_f64().unwrap(),
        rows[3]["final_force"].as_f64().unwrap(),
    );
    let ext = rows[2]["richardson_force"].as_f64().unwrap();
    assert!((ext - (f32_ + (f32_ - f16) / 3.0)).abs() <= 1e-12 * ext.abs());
    assert!(rows[3]["richardson_force"].is_null());
    assert!(
        rows[0]["richardson_force"].is_null(),
        "not from failed points"
    );

    // a failed point is not rerun unless --retry
    let failed = &all[0];
    let mark = |id: &str, key: &str, value: &str| {
        let p = dir.join("points").join(id).join("results.json");
        let mut v: Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
        v[key] = Value::String(value.into());
        std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
    };
    mark(failed, "failure", "marked");
    let o = rodnet(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(results(&dir, failed).unwrap()["failure"], "marked");
    rodnet(&["sweep", s(&file), "--out", s(&dir), "--quiet", "--retry"]);
    assert_ne!(results(&dir, failed).unwrap()["failure"], "marked");

    // results from another version are stale, rerun with --rerun-stale only
    let done = &all[2];
    mark(done, "rodnet_version", "0.0.0");
    assert!(status(&dir).contains("1 stale"));
    rodnet(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    assert_eq!(results(&dir, done).unwrap()["rodnet_version"], "0.0.0");
    rodnet(&[
        "sweep",
        s(&file),
        "--out",
        s(&dir),
        "--quiet",
        "--rerun-stale",
    ]);
    assert_eq!(
        results(&dir, done).unwrap()["rodnet_version"],
        env!("CARGO_PKG_VERSION")
    );
    assert!(status(&dir).contains("0 stale"));

    // subsets: --only by a prefix, --where by a value; a killed point's results removed
    for id in &all[2..] {
        std::fs::remove_file(dir.join("points").join(id).join("results.json")).unwrap();
    }
    let o = rodnet(&[
        "sweep",
        s(&file),
        "--out",
        s(&dir),
        "--quiet",
        "--only",
        &all[3][..10],
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(results(&dir, &all[3]).is_some() && results(&dir, &all[2]).is_none());
    let o = rodnet(&[
        "sweep",
        s(&file),
        "--out",
        s(&dir),
        "--quiet",
        "--where",
        "mesh.edges=16",
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(results(&dir, &all[2]).is_some());
    let o = rodnet(&[
        "sweep",
        s(&file),
        "--out",
        s(&dir),
        "--only",
        "ffffffffffff",
    ]);
    assert_eq!(o.status.code(), Some(2));

    // --collect rebuilds the table from disk alone
    std::fs::remove_file(dir.join("sweep.csv")).unwrap();
    assert_eq!(
        rodnet(&["sweep", "--collect", s(&dir)]).status.code(),
        Some(0)
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert!(csv.starts_with("solver.max_iterations,mesh.edges,id,status,failure,steps,"));
    assert_eq!(csv.lines().count(), 5);

    // --plot: PNG and SVG; a path that is not varied is refused
    let o = rodnet(&[
        "sweep",
        "--plot",
        s(&dir),
        "--x",
        "mesh.edges",
        "--y",
        "final_force",
        "--group",
        "solver.max_iterations",
    ]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    for ext in ["png", "svg"] {
        let p = dir.join(format!("plot-final_force-vs-mesh_edges.{ext}"));
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
    let o = rodnet(&[
        "sweep",
        "--plot",
        s(&dir),
        "--x",
        "model.B3",
        "--y",
        "final_force",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("model.B3"));
}

/// SIGINT stops launching points and lets the running one finish: exit 3, every
/// point with results complete, the rest unfinished; a rerun completes the sweep.
#[test]
fn sigint_lets_the_running_points_finish_and_leaves_a_resumable_directory() {
    let (tmp, file) = study(HUNDRED);
    let dir = tmp.path().join("out");
    let mut child = start_sweep(&file, &dir, 1);
    let t = Instant::now();
    while complete(&dir).len() < 5 {
        assert!(t.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(3));
    let all = ids(&dir);
    let with_results: Vec<&String> = all
        .iter()
        .filter(|id| results(&dir, id).is_some())
        .collect();
    assert!(with_results.len() < 100, "the sweep did not stop");
    for id in &with_results {
        assert_eq!(
            results(&dir, id).unwrap()["status"],
            "complete",
            "{id}: cut short"
        );
    }
    sweep_ok(&file, &dir, &[]);
    assert_eq!(complete(&dir).len(), 100);
    let log = std::fs::read_to_string(dir.join("points").join(&all[0]).join("log.txt")).unwrap();
    assert!(log.contains("step 5/5"), "the point's log: {log:?}");
}

/// Two slow points (about 1.5 s each) killed with the executor a moment after they
/// started: once their processes are gone, their results still say "in progress"
/// (a point that outlived the executor would have finished and written "complete").
#[test]
fn point_processes_die_with_the_executor() {
    let (tmp, file) = study(
        r#"{"base": {"assembly": {"pairs": 4, "turns": 1.0, "length": 1.0, "height": 0.64},
             "model": {"kind": "kirchhoff", "B1": 1.0, "B2": 1.0, "B3": 0.769, "rest": "initial"},
             "boundary": {"case": 1}, "mesh": {"edges_between_joints": 8},
             "continuation": {"to_strain": -0.5, "steps": 1000}},
            "vary": {"boundary.case": [1, 2]}}"#,
    );
    let dir = tmp.path().join("out");
    let child = start_sweep(&file, &dir, 2);
    let started = |dir: &Path| {
        dir.join("index.json").exists()
            && ids(dir).iter().all(|id| {
                results(dir, id)
                    .is_some_and(|r| r["steps"].as_array().is_some_and(|a| !a.is_empty()))
            })
    };
    let t = Instant::now();
    while !started(&dir) {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the points did not start"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    kill_and_wait_for_the_points(child, &dir, 30);
    for id in ids(&dir) {
        let r = results(&dir, &id).unwrap();
        assert_eq!(
            r["failure"], "in progress",
            "point {id} outlived the executor"
        );
    }
}
