//! `rodnet sweep --slurm` against a real Slurm: the same sweep on the cluster and
//! locally gives the same results per point; a cancelled array task leaves exactly
//! its points unfinished and a rerun submits only those; a second submission while
//! the first is queued is refused; a dry run writes scripts that parse and are
//! split at the cluster's MaxArraySize.
//!
//! Opt-in: these tests run only with RODNET_SLURM_TESTS=1 (and SLURM_CONF naming
//! the cluster's config; `.ci/slurm-local.sh start` makes a one-node cluster and
//! `.ci/run` does both). Without the variable they skip and say so on stderr; with
//! it and no cluster answering they fail.

mod common;
use common::sweeps::*;
use serde_json::Value;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// 6 moves x 2 meshes x `k3` values of B3.
fn sweep_text(k3: &str) -> String {
    format!(
        r#"{{"base": "base.json", "vary": {{"supports.1.move.0": {{"from": -0.05, "to": -0.3, "count": 6}},
            "mesh.edges": [16, 32], "model.B3": {k3}}}}}"#
    )
}

/// Whether to run: RODNET_SLURM_TESTS=1 and a cluster that answers (else a failure).
fn cluster(test: &str) -> bool {
    if std::env::var("RODNET_SLURM_TESTS").as_deref() != Ok("1") {
        // straight to the process's stderr, past the test harness's capture
        let _ = writeln!(
            std::io::stderr(),
            "slurm::{test}: skipped (set RODNET_SLURM_TESTS=1 with a cluster, e.g. .ci/slurm-local.sh start)"
        );
        return false;
    }
    let out = Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .expect("RODNET_SLURM_TESTS=1 but sinfo cannot run: is Slurm installed?");
    assert!(
        out.status.success(),
        "RODNET_SLURM_TESTS=1 but the cluster does not answer: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    true
}

/// The cluster's MaxArraySize, as `rodnet sweep --slurm` reads it.
fn max_array_size() -> usize {
    rodnet::sweep::slurm::max_array_size().unwrap()
}

fn manifest(dir: &Path, n: usize) -> Value {
    let p = dir.join("slurm").join(format!("manifest-{n}.json"));
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

fn job(dir: &Path, n: usize) -> String {
    manifest(dir, n)["job_id"].as_str().unwrap().to_string()
}

/// Wait until none of `jobs` has a task queued or running.
fn wait_for(jobs: &[String]) {
    let t = Instant::now();
    loop {
        let out = Command::new("squeue")
            .args(["-h", "-r", "-o", "%i", "-j", &jobs.join(",")])
            .output()
            .unwrap();
        if String::from_utf8_lossy(&out.stdout).trim().is_empty() {
            return;
        }
        assert!(
            t.elapsed() < Duration::from_secs(300),
            "jobs {jobs:?} did not end"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// A point's results.json without its times (every `seconds` key).
fn timeless(v: &mut Value) {
    match v {
        Value::Object(o) => {
            o.remove("seconds");
            o.values_mut().for_each(timeless);
        }
        Value::Array(a) => a.iter_mut().for_each(timeless),
        _ => {}
    }
}

fn point_results(dir: &Path, id: &str) -> Option<Value> {
    let mut v = results(dir, id)?;
    timeless(&mut v);
    Some(v)
}

fn submit(file: &Path, dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        s(file),
        "--out",
        s(dir),
        "--slurm",
        "--time",
        "00:05:00",
    ];
    args.extend_from_slice(extra);
    rodnet(&args)
}

#[test]
fn the_same_sweep_locally_and_on_the_cluster_gives_the_same_results() {
    if !cluster("the_same_sweep_locally_and_on_the_cluster_gives_the_same_results") {
        return;
    }
    let (tmp, file) = study(&sweep_text("[0.77, 1.0]"));
    let (here, there) = (tmp.path().join("local"), tmp.path().join("slurm"));
    sweep_ok(&file, &here, &[]);
    // 24 points in 8 tasks of 3, in arrays of at most MaxArraySize tasks
    let o = submit(&file, &there, &["--chunk", "3"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let submissions = 8usize.div_ceil(max_array_size());
    let jobs: Vec<String> = (0..submissions).map(|n| job(&there, n)).collect();
    assert!(!there
        .join("slurm")
        .join(format!("manifest-{submissions}.json"))
        .exists());
    wait_for(&jobs);
    assert_eq!(
        rodnet(&["sweep", "--collect", s(&there)]).status.code(),
        Some(0)
    );
    let all = ids(&here);
    assert_eq!(all.len(), 24);
    for id in &all {
        let (a, b) = (point_results(&here, id), point_results(&there, id));
        assert!(b.is_some(), "point {id} did not run on the cluster");
        assert!(a == b, "point {id} differs between here and the cluster");
    }
    assert_eq!(table_without_times(&here), table_without_times(&there));
    let status =
        String::from_utf8_lossy(&rodnet(&["sweep", "--status", s(&there)]).stdout).to_string();
    assert!(status.contains("24 done"), "{status}");
    assert!(status.contains("submission 0"), "{status}");
}

#[test]
fn a_cancelled_task_leaves_exactly_its_points_and_a_rerun_submits_only_those() {
    if !cluster("a_cancelled_task_leaves_exactly_its_points_and_a_rerun_submits_only_those") {
        return;
    }
    let (tmp, file) = study(&sweep_text("[0.77]"));
    let (here, there) = (tmp.path().join("local"), tmp.path().join("slurm"));
    sweep_ok(&file, &here, &[]);
    // 12 points in 4 tasks of 3, held: cancel task 1, release the rest
    let o = submit(&file, &there, &["--chunk", "3", "--hold"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let j = job(&there, 0);
    let cancelled: Vec<String> = manifest(&there, 0)["tasks"][1]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(cancelled.len(), 3);
    assert!(Command::new("scancel")
        .arg(format!("{j}_1"))
        .status()
        .unwrap()
        .success());
    assert!(Command::new("scontrol")
        .args(["release", &j])
        .status()
        .unwrap()
        .success());
    wait_for(std::slice::from_ref(&j));
    for id in ids(&there) {
        let ran = point_results(&there, &id).is_some_and(|r| r["status"] == "complete");
        assert_eq!(ran, !cancelled.contains(&id), "point {id}");
    }
    let status =
        String::from_utf8_lossy(&rodnet(&["sweep", "--status", s(&there)]).stdout).to_string();
    assert!(
        status.contains("9 done, 0 failed, 3 unfinished"),
        "{status}"
    );
    // the same command again submits only the three
    let o = submit(&file, &there, &["--chunk", "3"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let again: Vec<String> = manifest(&there, 1)["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|t| {
            t.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_string())
        })
        .collect();
    let (mut a, mut b) = (again, cancelled.clone());
    a.sort();
    b.sort();
    assert_eq!(a, b);
    wait_for(&[job(&there, 1)]);
    assert_eq!(
        rodnet(&["sweep", "--collect", s(&there)]).status.code(),
        Some(0)
    );
    assert_eq!(table_without_times(&here), table_without_times(&there));
    // nothing left: a third run submits nothing
    let o = submit(&file, &there, &[]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!there.join("slurm/manifest-2.json").exists());
}

#[test]
fn a_second_submission_while_the_first_is_queued_is_refused() {
    if !cluster("a_second_submission_while_the_first_is_queued_is_refused") {
        return;
    }
    let (tmp, file) = study(&sweep_text("[0.5]"));
    let dir = tmp.path().join("slurm");
    let o = submit(&file, &dir, &["--chunk", "6", "--hold"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let j = job(&dir, 0);
    let o = submit(&file, &dir, &["--chunk", "6"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0));
    assert!(
        err.contains("queued or running") && err.contains(&j),
        "{err}"
    );
    assert!(
        !dir.join("slurm/manifest-1.json").exists(),
        "something was submitted"
    );
    assert!(Command::new("scancel").arg(&j).status().unwrap().success());
    wait_for(&[j]);
}

#[test]
fn a_dry_run_writes_scripts_that_parse_split_at_the_max_array_size() {
    if !cluster("a_dry_run_writes_scripts_that_parse_split_at_the_max_array_size") {
        return;
    }
    let (tmp, file) = study(&sweep_text("[0.77, 1.0]"));
    let dir = tmp.path().join("slurm");
    let o = submit(
        &file,
        &dir,
        &[
            "--chunk",
            "2",
            "--dry-run",
            "--setup",
            "export OMP_NUM_THREADS=1",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let max = max_array_size();
    // the value the cluster was configured with (.ci/slurm-local.sh), when known
    if let Ok(set) = std::env::var("RODNET_SLURM_MAX_ARRAY") {
        assert_eq!(max, set.parse::<usize>().unwrap(), "MaxArraySize as read");
    }
    let submissions = 12usize.div_ceil(max);
    let mut tasks = 0;
    for n in 0..submissions {
        let m = manifest(&dir, n);
        assert!(m["job_id"].is_null(), "a dry run submitted");
        let t = m["tasks"].as_array().unwrap().len();
        assert!(t <= max);
        tasks += t;
        let script = dir.join("slurm").join(format!("submit-{n}.sh"));
        let text = std::fs::read_to_string(&script).unwrap();
        assert!(text.contains(&format!("#SBATCH --array=0-{}", t - 1)));
        assert!(text.contains("export OMP_NUM_THREADS=1"));
        let check = Command::new("bash")
            .arg("-n")
            .arg(&script)
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "{}",
            String::from_utf8_lossy(&check.stderr)
        );
    }
    assert_eq!(tasks, 12);
    assert!(!dir
        .join("slurm")
        .join(format!("manifest-{submissions}.json"))
        .exists());
}
