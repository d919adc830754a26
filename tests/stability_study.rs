//! The stability studies in reduced form (m = 8, and the Sadowsky branches
//! at m = 16; the report runs m = 8 and
//! 16, README "Stability of the paper's structures"): each located number
//! against the m = 16 value, at a tolerance the measured m = 8 to 16
//! difference justifies.

use rodnet::continuation::CriticalKind;
use rodnet::report::stability::{
    at_height, branch_comparison, ends, load, strain_of, study_scene, unstable_intervals,
    BranchComparison,
};
use rodnet::results::Results;

fn solve(
    base: &str,
    name: &str,
    edit: impl FnOnce(&mut rodnet::Scene),
    steps: usize,
    branches: bool,
) -> Results {
    solve_at(base, name, edit, 8, steps, branches)
}

/// [`solve`] with m edges between joints.
fn solve_at(
    base: &str,
    name: &str,
    edit: impl FnOnce(&mut rodnet::Scene),
    m: usize,
    steps: usize,
    branches: bool,
) -> Results {
    let mut s = load(base).unwrap();
    edit(&mut s);
    let s = study_scene(s, name, m, steps, branches);
    rodnet::solve(&s, None, false, |_| {}).unwrap()
}

/// A compression to eps = -0.95 in steps of 0.025.
fn compressed(base: &str, turns: f64, branches: bool) -> Results {
    solve(
        base,
        base,
        |s| {
            s.continuation.to_strain = Some(-0.95);
            if let Some(a) = s.assembly.as_mut() {
                a.turns = turns;
            }
        },
        38,
        branches,
    )
}

/// The unstable intervals of the primary path, in strain.
fn intervals(r: &Results) -> Vec<(Option<f64>, Option<f64>)> {
    let h0 = r.scene.assembly.as_ref().unwrap().height;
    unstable_intervals(r, &ends(r, strain_of(h0)))
}

fn close(a: Option<f64>, b: f64, tol: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() <= tol)
}

/// Fig. 3, n = 1: the assembly loses stability at eps = -0.6944 and regains
/// it at -0.7933 (m = 16; m = 8 differs by 3.4e-5 and 2.7e-4: tolerance
/// 1e-3), both ends bifurcations whose mode keeps the rotation symmetry and
/// breaks the up-down one; the single helix is stable to -0.95.
#[test]
fn fig3_assembly_n1_interval_and_mode() {
    let r = compressed("fig3-assembly-case1", 1.0, false);
    let iv = intervals(&r);
    assert_eq!(iv.len(), 1, "{iv:?}");
    assert!(
        close(iv[0].0, -0.694443, 1e-3) && close(iv[0].1, -0.793287, 1e-3),
        "{iv:?}"
    );
    for c in &r.critical_points {
        assert_eq!(c.kind, Some(CriticalKind::Bifurcation));
        let m = c.mode.unwrap();
        assert!(
            m.bowing < 1e-6 && m.rotation_invariant.unwrap() > 0.99,
            "{m:?}"
        );
        assert!(m.up_down < -0.99 && m.axial > 0.9, "{m:?}");
    }
    let helix = compressed("fig3-helix-case1", 1.0, false);
    assert!(helix.critical_points.is_empty());
    let smallest = helix
        .steps
        .iter()
        .filter_map(|s| s.min_eigenvalue)
        .fold(f64::INFINITY, f64::min);
    // 14.420 at m = 8, 14.418 at m = 16
    assert!((smallest - 14.42).abs() < 0.01, "{smallest}");
}

/// Fig. 3, single helix: n = 3 loses stability at eps = -0.6459 (m = 16; m = 8
/// differs by 2.4e-4) by a mode that bows sideways, and is not stable again
/// by -0.95; n = 2 (H0/D = 5.23, Haringx's limit 5.24) stays stable, its
/// smallest eigenvalue 0.352 (0.351 at m = 16) near -0.9.
#[test]
fn fig3_single_helix_n3_buckles_n2_does_not() {
    let r = compressed("fig3-helix-case1", 3.0, false);
    let iv = intervals(&r);
    assert_eq!(iv.len(), 1, "{iv:?}");
    assert!(
        close(iv[0].0, -0.645859, 1e-3) && iv[0].1.is_none(),
        "{iv:?}"
    );
    let c = &r.critical_points[0];
    assert_eq!(c.kind, Some(CriticalKind::Bifurcation));
    let m = c.mode.unwrap();
    assert!(m.bowing > 0.5 && m.rotation_invariant.is_none(), "{m:?}");
    let r = compressed("fig3-helix-case1", 2.0, false);
    assert!(r.critical_points.is_empty());
    let smallest = r
        .steps
        .iter()
        .filter_map(|s| s.min_eigenvalue)
        .fold(f64::INFINITY, f64::min);
    assert!(
        smallest > 0.0 && (smallest - 0.351).abs() < 0.005,
        "{smallest}"
    );
}

/// Fig. 3, the other n: the assembly is unstable for eps in [-0.7670,
/// -0.8057) at n = 1.5 (m = 8 differs by 8.5e-4: tolerance 2e-3) and from
/// -0.9248 at n = 2 (4e-5: tolerance 1e-3); the single helix at n = 1.5 and
/// 2.5 is stable to -0.95, its smallest eigenvalue 9.175 and 0.937 (9.174 and
/// 0.935 at m = 16).
#[test]
fn fig3_other_turns() {
    let r = compressed("fig3-assembly-case1", 1.5, false);
    let iv = intervals(&r);
    assert_eq!(iv.len(), 1, "{iv:?}");
    assert!(
        close(iv[0].0, -0.7670, 2e-3) && close(iv[0].1, -0.8057, 2e-3),
        "{iv:?}"
    );
    let r = compressed("fig3-assembly-case1", 2.0, false);
    let iv = intervals(&r);
    assert_eq!(iv.len(), 1, "{iv:?}");
    assert!(close(iv[0].0, -0.9248, 1e-3) && iv[0].1.is_none(), "{iv:?}");
    for (n, smallest_16) in [(1.5, 9.174), (2.5, 0.935)] {
        let r = compressed("fig3-helix-case1", n, false);
        assert!(r.critical_points.is_empty(), "n = {n}");
        let smallest = r
            .steps
            .iter()
            .filter_map(|s| s.min_eigenvalue)
            .fold(f64::INFINITY, f64::min);
        assert!((smallest - smallest_16).abs() < 0.01, "n = {n}: {smallest}");
    }
}

/// Fig. 3: the assembly at n = 2.5 and 3 is stable to -0.95 (no change of
/// stability; the smallest eigenvalue on the path 31.8 and 27.7 at m = 8,
/// 41.9 and 35.2 at m = 16: positive on both meshes).
#[test]
fn fig3_assembly_stable_at_n_2_5_and_3() {
    for n in [2.5, 3.0] {
        let r = compressed("fig3-assembly-case1", n, false);
        assert!(
            r.critical_points.is_empty(),
            "n = {n}: {:?}",
            r.critical_points
        );
        let smallest = r
            .steps
            .iter()
            .filter_map(|s| s.min_eigenvalue)
            .fold(f64::INFINITY, f64::min);
        assert!(smallest > 20.0, "n = {n}: {smallest}");
    }
}

/// Cases 2 and 4 (n = 1): unstable for eps in [-0.6985, -0.8027) and
/// [-0.7202, -0.8162) (m = 16; m = 8 differs by at most 7e-4: tolerance 2e-3).
#[test]
fn cases_2_and_4_intervals() {
    for (case, lo, hi) in [(2, -0.6985, -0.8027), (4, -0.7202, -0.8162)] {
        let r = compressed(&format!("fig6-9-case{case}-compression"), 1.0, false);
        let iv = intervals(&r);
        assert_eq!(iv.len(), 1, "Case {case}: {iv:?}");
        assert!(
            close(iv[0].0, lo, 2e-3) && close(iv[0].1, hi, 2e-3),
            "Case {case}: {iv:?}"
        );
        assert!(r
            .critical_points
            .iter()
            .all(|c| c.kind == Some(CriticalKind::Bifurcation)));
    }
}

/// Case 1 (n = 1) with branches: the branch of the first bifurcation leaves
/// it subcritically, turns at folds (eps = -0.6859 and -0.7949 at m = 8,
/// -0.6846 and -0.7951 at m = 16: differences 1.3e-3 and 2e-4, tolerance
/// 2e-3 about the m = 16 values), is
/// stable between them (the up-down asymmetric state), and ends where it
/// meets the path again, at its second bifurcation (whose branches it and its
/// mirror image are, so they are not traced again).
#[test]
fn case1_branch_is_traced_round_its_folds() {
    let r = compressed("fig6-9-case1-compression", 1.0, true);
    assert!(!r.branches.is_empty());
    let b = &r.branches[0];
    assert_eq!((b.parent, b.from_critical_point), (0, 0));
    assert_eq!(b.status, "closed", "{:?}", b.failure);
    // it ends at the path's second bifurcation, so it is also that point's
    // branch traced the other way: the two signs of the first point are all
    // that is traced
    let end = b.failure.as_deref().unwrap_or("");
    assert!(end.contains("the parent's point 1"), "{end}");
    assert_eq!(b.covers.len(), 1);
    assert_eq!(b.covers[0].0, r.critical_points[1].id);
    assert_eq!(
        r.branches.len(),
        2,
        "the branches of the second point are covered"
    );
    let h0 = r.scene.assembly.as_ref().unwrap().height;
    let folds: Vec<f64> = r
        .critical_points
        .iter()
        .filter(|c| c.branch == b.id && c.kind == Some(CriticalKind::Fold))
        .map(|c| c.height.unwrap() / h0 - 1.0)
        .collect();
    assert!(folds.iter().any(|e| (e + 0.6846).abs() < 2e-3), "{folds:?}");
    assert!(folds.iter().any(|e| (e + 0.7951).abs() < 2e-3), "{folds:?}");
    // subcritical: the first steps are less compressed than the point, and unstable
    let lambda_c = r.critical_points[0].lambda.unwrap();
    assert!(b.steps[0].lambda < lambda_c && b.steps[0].negative_eigenvalues == 1);
    assert!(b.steps.iter().any(|s| s.negative_eigenvalues == 0));
}

/// Asserts that every branch of the Sadowsky study `r` closes at the
/// cylinder's nonsmooth point (its critical point on the primary path, at
/// height `at`), its last state within 0.005 in height of it; returns each
/// branch's comparison with the cylinder.
fn assert_branches_close_at_the_kink(r: &Results, at: f64) -> Vec<BranchComparison> {
    let nonsmooth = r
        .critical_points
        .iter()
        .position(|c| c.branch == 0 && c.kind == Some(CriticalKind::Nonsmooth))
        .unwrap();
    assert_eq!(r.branches.len(), 2);
    r.branches
        .iter()
        .map(|b| {
            let c = branch_comparison(r, b).unwrap();
            eprintln!(
                "branch {}: {} after {} steps, last height {:?}",
                b.id,
                b.status,
                b.steps.len(),
                c.end_height
            );
            assert_eq!(b.status, "closed", "{:?}", b.failure);
            let end = b.failure.as_deref().unwrap_or("");
            assert!(
                end.contains(&format!("the parent's point {nonsmooth}")),
                "{end}"
            );
            assert!(
                (c.end_height.unwrap() - at).abs() < 0.005,
                "{:?}",
                c.end_height
            );
            c
        })
        .collect()
}

/// The zeta = 0 Sadowsky assembly in Case 3: unstable for h in [0.7080,
/// 0.8812) at m = 8; the lower end is nonsmooth (at the kink, m = 16:
/// 0.7082), the upper a bifurcation (0.8921 at m = 16: the mesh moves it by
/// 0.011, the tolerance here 0.02). The frayed branch from the upper end,
/// both signs (mirror images), is stable below it, has a potential below the
/// cylinder's, and ends at the lower end, where it rejoins the cylinder: the
/// largest potential gap is 0.003257 at m = 8 and 0.002546 at m = 16 (a
/// difference of 7.1e-4: tolerance 1e-3 about the m = 16 value); the last
/// steps are 0.0033 (m = 8) and 0.0016 (m = 16) from the nonsmooth point.
#[test]
fn sadowsky_interval_ends_classified_and_the_frayed_branch_traced() {
    let r = solve("fig12-ribbon-zeta-0", "sadowsky", |_| {}, 98, true);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let e = ends(&r, |c| c.height.unwrap());
    assert_eq!(e.len(), 2, "{:?}", r.critical_points);
    assert_eq!(e[0].kind, Some(CriticalKind::Nonsmooth));
    assert!((e[0].at - 0.7082).abs() < 1e-3, "{}", e[0].at);
    assert_eq!(e[0].counts, (0, 1));
    assert_eq!(e[1].kind, Some(CriticalKind::Bifurcation));
    assert!((e[1].at - 0.8921).abs() < 0.02, "{}", e[1].at);
    assert_eq!(e[1].counts, (1, 0));
    // the branches' own count changes (a tiny fold of the branch just past
    // its start: 6e-6 in height at m = 8, 9e-7 at m = 16) are located (the
    // corrector cannot solve some trial points there: midpoints replace them)
    for c in r.critical_points.iter().filter(|c| c.branch > 0) {
        assert!(c.kind.is_some(), "{c:?}");
        assert!((c.height.unwrap() - e[1].at).abs() < 1e-5, "{c:?}");
    }
    let comparisons = assert_branches_close_at_the_kink(&r, e[0].at);
    for (b, c) in r.branches.iter().zip(&comparisons) {
        assert!(c.mirror.unwrap() < 1e-5, "{:?}", c.mirror);
        assert!((c.lowest().1 + 0.002546).abs() < 1e-3, "{:?}", c.lowest());
        // below the bifurcation (away from the point and from the kink) the
        // branch is stable and below the cylinder in energy
        for s in &b.steps {
            let h = s.height.unwrap();
            if h > e[0].at + 0.005 && h < e[1].at - 0.005 {
                assert_eq!(s.negative_eigenvalues, 0, "h = {h}");
                let (_, cylinder) = at_height(&r.steps, h).unwrap();
                assert!(
                    s.potential < cylinder,
                    "h = {h}: {} {cylinder}",
                    s.potential
                );
            }
        }
    }
}

/// At m = 16, with the cylinder followed in 90 steps, both frayed branches
/// cross a kink of their own (count 0 -> 1) just above the cylinder's
/// nonsmooth point, and past it their arc-length steps fall to about 1e-6: they
/// would creep on to max_steps without coming within one step of the point.
/// At a step where its count changes a branch ends within the longest of its
/// last few steps of its parent's point, so both close there (measured: 55
/// and 54 steps, last states 0.0013 and 0.0022 in height from it). (Which branches
/// creep depends on round-off in the located bifurcation: measured over 90,
/// 94, 96, 97, 99 and 102 steps, the rule closes 11 of the 12 branches, and 2
/// without it; the report's 98 steps close both either way.)
#[test]
fn sadowsky_branches_close_at_the_kink_on_the_finer_mesh() {
    let r = solve_at("fig12-ribbon-zeta-0", "sadowsky", |_| {}, 16, 90, true);
    assert_eq!(r.status, "complete", "{:?}", r.failure);
    let e = ends(&r, |c| c.height.unwrap());
    assert_eq!(e[0].kind, Some(CriticalKind::Nonsmooth));
    assert_branches_close_at_the_kink(&r, e[0].at);
}
