//! `rodnet stability` (and the "Stability" part of `rodnet reproduce`): the
//! paper's stability questions answered by path following.
//!
//! - **Fig. 3 as a stability diagram**: the single helix (R0 alone) and the
//!   8-helix assembly, Case 1, h0 = 0.64 L, K3 = 0.769, n = 1, 1.5, 2, 2.5, 3,
//!   compressed from eps = 0 to -0.95 with `on_saddle: stay` (the symmetric
//!   path is followed whether stable or not), every step's smallest
//!   eigenvalue of the reduced Hessian (`min_eigenvalue`), every change of
//!   stability located and classified, with its mode shape; against Haringx's
//!   criterion for the single spring (`analytic::haringx`).
//! - **Cases 1, 2, 4 under strong compression** (the assembly, n = 1): the
//!   same, and the bifurcated branches traced from the located points.
//! - **The zeta = 0 Sadowsky assembly in Case 3**: the cylinder followed from
//!   h = 0.01 to 0.99, the ends of its unstable interval located and
//!   classified, the branch from the smooth end traced.
//!
//! Each study runs on the meshes of its [`Settings`] (m = 8 and 16 edges
//! between joints; `--quick`: m = 4 and half the steps, no branches) and
//! writes its figure, its tables and every run's results.json
//! (DIR/runs/NAME/). A wire of thickness 0.01 L is given to every scene so
//! that the proximity check reports where coils pass through each other (no
//! contact is modelled).

use super::plot::*;
use crate::analytic::haringx;
use crate::continuation::CriticalKind;
use crate::driver;
use crate::results::{BranchOut, CriticalOut, Results, StepOut};
use crate::scene::format::{
    BranchModeDef, BranchesDef, ContinuationMethodDef, CriticalPointsDef, Model, OnSaddleDef, Steps,
};
use crate::scene::Scene;
use plotters::style::RGBColor;
use std::fmt::Write as _;
use std::path::Path;

/// The meshes and steps of the studies.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Edges between joints, coarse first (the mesh study).
    pub meshes: Vec<usize>,
    /// Steps from eps = 0 to -0.95 (38: steps of 0.025).
    pub steps: usize,
    /// Trace the bifurcated branches (on the first mesh).
    pub branches: bool,
}

impl Settings {
    /// The full studies: m = 8 and 16, steps of 0.025 in eps, branches.
    pub fn full() -> Self {
        Settings {
            meshes: vec![8, 16],
            steps: 38,
            branches: true,
        }
    }

    /// `--quick`: m = 4, steps of 0.05, no branches.
    pub fn quick() -> Self {
        Settings {
            meshes: vec![4],
            steps: 19,
            branches: false,
        }
    }
}

/// The studies `rodnet stability --study` can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Study {
    /// Fig. 3: single helix and assembly, n = 1 to 3.
    Fig3,
    /// Cases 1, 2, 4 of the assembly under strong compression, with branches.
    Cases,
    /// The zeta = 0 Sadowsky assembly in Case 3.
    Sadowsky,
}

/// The wire thickness given to every scene for the proximity warnings (L units).
const WIRE: f64 = 0.01;

/// The axis labels of the compressions.
const STRAIN: &str = "strain h/h0 - 1";
const EIGENVALUE: &str = "smallest eigenvalue (B1/L)";

/// The strain at the end of the compressions.
const FINAL_STRAIN: f64 = -0.95;

/// One solved curve of a study.
pub struct Curve {
    /// "single helix" or "assembly".
    pub structure: &'static str,
    /// Turns of the helices.
    pub n: f64,
    /// The boundary case.
    pub case: u32,
    /// Edges between joints.
    pub mesh: usize,
    /// The run's results.
    pub results: Results,
}

/// A change of stability on the primary path: its abscissa (strain, or
/// height for the Sadowsky study), kind, counts and mode shape.
#[derive(Clone, Debug)]
pub struct End {
    /// The strain (or height) at the located point (the bracket's middle if not located).
    pub at: f64,
    /// Its kind (None if it was not located).
    pub kind: Option<CriticalKind>,
    /// Negative eigenvalues before and after.
    pub counts: (usize, usize),
    /// The critical point it is.
    pub point: CriticalOut,
}

/// The primary path's changes of stability, with the abscissa `x` of a point.
pub fn ends(r: &Results, x: impl Fn(&CriticalOut) -> f64) -> Vec<End> {
    r.critical_points
        .iter()
        .filter(|c| c.branch == 0)
        .map(|c| End {
            at: x(c),
            kind: c.kind,
            counts: (c.negative_eigenvalues_before, c.negative_eigenvalues_after),
            point: c.clone(),
        })
        .collect()
}

/// The intervals where the primary path is unstable: (loss, regain) with
/// None where the path starts or ends unstable.
pub fn unstable_intervals(r: &Results, ends: &[End]) -> Vec<(Option<f64>, Option<f64>)> {
    let mut out = Vec::new();
    let mut open: Option<Option<f64>> = r
        .steps
        .first()
        .filter(|s| s.negative_eigenvalues > 0)
        .map(|_| None);
    for e in ends {
        match (e.counts.0 == 0, e.counts.1 == 0) {
            (true, false) => open = Some(Some(e.at)),
            (false, true) => out.push((open.take().flatten(), Some(e.at))),
            _ => {}
        }
    }
    if let Some(lo) = open {
        out.push((lo, None));
    }
    out
}

/// The strain of a critical point of an assembly compressed from h0.
pub fn strain_of(h0: f64) -> impl Fn(&CriticalOut) -> f64 {
    move |c| {
        let h = c
            .height
            .unwrap_or(h0 * (1.0 + 0.5 * (c.lambda_before + c.lambda_after) * FINAL_STRAIN));
        h / h0 - 1.0
    }
}

/// The height of a critical point (lambda interpolated where not located).
fn height_of(h0: f64, h1: f64) -> impl Fn(&CriticalOut) -> f64 {
    move |c| {
        c.height.unwrap_or(crate::scene::assembly::height_at(
            h0,
            h1,
            0.5 * (c.lambda_before + c.lambda_after),
        ))
    }
}

/// A shipped scene (scenes/NAME.json).
pub fn load(name: &str) -> Result<Scene, String> {
    crate::scene::load(&super::scene_dir().join(format!("{name}.json"))).map_err(|e| e.to_string())
}

/// A study's copy of a shipped scene: `on_saddle: stay`, the smallest
/// eigenvalue at every step, critical points located, the wire's thickness,
/// the mesh; with `branches`, the bifurcated branches traced by arc length.
pub fn study_scene(mut s: Scene, name: &str, mesh: usize, steps: usize, branches: bool) -> Scene {
    s.name = Some(name.into());
    s.mesh.edges_between_joints = Some(mesh);
    s.solver.on_saddle = OnSaddleDef::Stay;
    s.solver.min_eigenvalue = true;
    match s.model.as_mut() {
        Some(Model::Kirchhoff(k)) => k.thickness = Some(WIRE),
        Some(Model::Sadowsky(r)) => r.thickness = Some(WIRE),
        None => {}
    }
    let c = &mut s.continuation;
    c.steps = Steps::Count(steps);
    c.critical_points = Some(CriticalPointsDef::Locate);
    c.method = Some(ContinuationMethodDef::Natural);
    if branches {
        c.branches = Some(BranchesDef {
            mode: BranchModeDef::Switch,
            depth: 1,
            max: 4,
        });
        c.max_step = Some(0.05);
        c.max_steps = Some(150);
    }
    s
}

/// Solve a study scene into DIR/runs/NAME.
fn solve(scene: &Scene, dir: &Path) -> Result<Results, String> {
    let name = scene.name.clone().unwrap_or_default();
    let r = driver::solve(scene, Some(&dir.join("runs").join(&name)), false, |_| {})
        .map_err(|e| format!("{name}: {e}"))?;
    eprintln!(
        "stability: {name}: {} in {:.1} s ({} critical points, {} branches)",
        r.status,
        r.statistics.seconds,
        r.critical_points.len(),
        r.branches.len()
    );
    Ok(r)
}

/// What a study writes into the report.
pub struct Section {
    /// Its Markdown (a level-2 heading, the figure, the tables).
    pub markdown: String,
    /// Its curves.
    pub curves: Vec<Curve>,
    /// Wall time of its solves, seconds.
    pub seconds: f64,
}

/// The Fig. 3 compressions: single helix and assembly for each n and mesh.
pub fn fig3_curves(dir: &Path, settings: &Settings) -> Result<Vec<Curve>, String> {
    let mut curves = Vec::new();
    for (structure, base, tag) in [
        ("single helix", "fig3-helix-case1", "helix"),
        ("assembly", "fig3-assembly-case1", "assembly"),
    ] {
        for n in [1.0, 1.5, 2.0, 2.5, 3.0] {
            for &m in &settings.meshes {
                let mut s = load(base)?;
                if let Some(a) = s.assembly.as_mut() {
                    a.turns = n;
                }
                s.continuation.to_strain = Some(FINAL_STRAIN);
                let name = format!("fig3-{tag}-n{n}-m{m}");
                let s = study_scene(s, &name, m, settings.steps, false);
                curves.push(Curve {
                    structure,
                    n,
                    case: 1,
                    mesh: m,
                    results: solve(&s, dir)?,
                });
            }
        }
    }
    Ok(curves)
}

fn h0_of(r: &Results) -> f64 {
    r.scene.assembly.as_ref().map_or(1.0, |a| a.height)
}

/// The points (strain, smallest eigenvalue) of a compression.
fn eigenvalue_curve(r: &Results) -> Vec<(f64, f64)> {
    r.steps
        .iter()
        .filter_map(|s: &StepOut| Some((s.strain?, s.min_eigenvalue?)))
        .collect()
}

fn fmt_end(e: Option<f64>) -> String {
    e.map_or("-".into(), |v| format!("{v:.4}"))
}

fn kind_text(k: Option<CriticalKind>) -> &'static str {
    match k {
        Some(CriticalKind::Fold) => "fold",
        Some(CriticalKind::Bifurcation) => "bifurcation",
        Some(CriticalKind::Nonsmooth) => "nonsmooth",
        None => "not located",
    }
}

/// The mode shape as words and numbers.
fn mode_text(c: &CriticalOut) -> String {
    let Some(m) = &c.mode else {
        return "-".into();
    };
    let inv = m
        .rotation_invariant
        .map_or(String::new(), |v| format!(", rotation-invariant {v:.2}"));
    let way = if m.bowing > 0.3 {
        "bows sideways"
    } else if m.rotation_invariant.is_some_and(|v| v > 0.9) && m.up_down < -0.9 {
        "stays rotation-symmetric, the middle slides along the axis (up-down symmetry lost)"
    } else if m.rotation_invariant.is_some_and(|v| v > 0.9) {
        "stays rotation-symmetric"
    } else {
        "non-symmetric"
    };
    format!(
        "{way} (bowing {:.2}{inv}, axial {:.2}, up-down parity {:+.2})",
        m.bowing, m.axial, m.up_down
    )
}

/// The first strain where the proximity check reports rods closer than the wire.
fn first_contact(r: &Results) -> Option<f64> {
    let w = r.warnings.first()?;
    r.steps.get(w.step.checked_sub(1)?)?.strain
}

/// A chart of the studies.
fn chart(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel::Chart(Chart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        ..Default::default()
    })
}

/// Save the two panels as DIR/FILE.png and .svg and make the section.
fn section(
    dir: &Path,
    file: &str,
    panels: Vec<Panel>,
    markdown: String,
    curves: Vec<Curve>,
    seconds: f64,
) -> Result<Section, String> {
    Figure {
        panels,
        cols: 2,
        size: (1400, 600),
    }
    .save(&dir.join(file))
    .map_err(|e| e.to_string())?;
    Ok(Section {
        markdown,
        curves,
        seconds,
    })
}

/// The unstable intervals as text.
fn intervals_text(iv: &[(Option<f64>, Option<f64>)]) -> String {
    if iv.is_empty() {
        return format!("stable to {FINAL_STRAIN}");
    }
    iv.iter()
        .map(|(a, b)| format!("[{}, {})", fmt_end(*a), fmt_end(*b)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The ends as "abscissa (kind)".
fn ends_text(e: &[End]) -> String {
    if e.is_empty() {
        return "-".into();
    }
    e.iter()
        .map(|x| format!("{:.4} ({})", x.at, kind_text(x.kind)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The mode of the first loss of stability.
fn loss_text(e: &[End]) -> String {
    e.iter()
        .find(|x| x.counts.0 == 0 && x.counts.1 > 0)
        .map_or("-".into(), |x| mode_text(&x.point))
}

/// The Fig. 3 stability section.
pub fn fig3(dir: &Path, settings: &Settings) -> Result<Section, String> {
    let t0 = std::time::Instant::now();
    let curves = fig3_curves(dir, settings)?;
    let seconds = t0.elapsed().as_secs_f64();
    let k3 = 0.769;
    let mut md = String::from("## Fig. 3 as a stability diagram\n\n");
    let _ = writeln!(
        md,
        "![stability](stability-fig3.png)\n\nThe single helix (R0 alone) and the 8-helix assembly, Case 1, h0 = 0.64 L, K3 = 0.769, compressed to eps = {FINAL_STRAIN} in {} steps with `on_saddle: stay`: the smallest eigenvalue of the reduced Hessian (units B1/L, metric D) at every step, the changes of stability located (regula falsi on the eigenvalue nearest zero, to 1e-8) and classified. Haringx: clamped, laterally fixed ends (nu_e = 0.5), E/G = 2/K3; no buckling below H0/D = {:.2}. Solved in {seconds:.1} s.\n",
        settings.steps,
        haringx::slenderness_limit(k3, haringx::CLAMPED_ENDS)
    );
    md.push_str("| structure | n | H0/D | Haringx eps_c | m | unstable for eps in | ends (kind) | mode at the loss | smallest eigenvalue on the path | rods within 0.01 L from eps | seconds |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in &curves {
        let r = &c.results;
        let h0 = h0_of(r);
        let e = ends(r, strain_of(h0));
        let iv = unstable_intervals(r, &e);
        let hd = haringx::height_over_diameter(c.n, h0);
        let haringx_eps = if c.structure == "single helix" {
            haringx::critical_deflection(k3, haringx::CLAMPED_ENDS, hd)
                .map_or("none (below the limit)".into(), |d| format!("{:.3}", -d))
        } else {
            "-".into()
        };
        let (intervals, kinds, loss) = (intervals_text(&iv), ends_text(&e), loss_text(&e));
        let min_ev = eigenvalue_curve(r)
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            md,
            "| {} | {} | {hd:.2} | {haringx_eps} | {} | {intervals} | {} | {loss} | {min_ev:.3} | {} | {:.2} |",
            c.structure,
            c.n,
            c.mesh,
            kinds,
            first_contact(r).map_or("-".into(), |x| format!("{x:.3}")),
            r.statistics.seconds
        );
    }
    md.push_str("\nHaringx's linear theory assumes closely coiled springs; these helices have a pitch angle of asin(0.64) = 40 degrees and are compressed far beyond its range, so it is quoted, not expected to hold.\n\n");
    // the figure: one panel per structure, one curve per n, meshes solid and dashed
    let colours = [BLUE_C, GREEN_C, ORANGE, RED_C, RGBColor(120, 60, 170)];
    let mut panels = Vec::new();
    for structure in ["single helix", "assembly"] {
        let mut series = Vec::new();
        for (i, n) in [1.0, 1.5, 2.0, 2.5, 3.0].iter().enumerate() {
            for c in curves
                .iter()
                .filter(|c| c.structure == structure && c.n == *n)
            {
                let first = c.mesh == settings.meshes[0];
                series.push(Series::new(
                    &format!("n = {n}, m = {}", c.mesh),
                    eigenvalue_curve(&c.results),
                    colours[i],
                    if first { Style::Line } else { Style::Dashed },
                ));
            }
        }
        series.push(Series::new(
            "",
            vec![(FINAL_STRAIN, 0.0), (0.0, 0.0)],
            RGBColor(0, 0, 0),
            Style::Line,
        ));
        panels.push(chart(
            &format!("{structure}, Case 1: smallest eigenvalue"),
            STRAIN,
            EIGENVALUE,
            series,
        ));
    }
    section(dir, "stability-fig3", panels, md, curves, seconds)
}

/// A branch's summary line.
fn branch_rows(r: &Results, x: impl Fn(&StepOut) -> Option<f64>, md: &mut String) {
    for b in &r.branches {
        let xs: Vec<f64> = b.steps.iter().filter_map(&x).collect();
        let (lo, hi) = min_max(xs.iter().copied());
        let stable = b
            .steps
            .iter()
            .filter(|s| s.negative_eigenvalues == 0)
            .count();
        let points: Vec<String> = r
            .critical_points
            .iter()
            .filter(|c| c.branch == b.id)
            .map(|c| match x_of_point(r, c) {
                Some(at) => format!("{} at {at:.4}", kind_text(c.kind)),
                // `step` is 1-based: the bracket is steps[step - 2], steps[step - 1]
                None => {
                    let side = |k: usize| b.steps.get(k).and_then(&x).unwrap_or(f64::NAN);
                    format!(
                        "count {} -> {}, not located, between {:.6} and {:.6}",
                        c.negative_eigenvalues_before,
                        c.negative_eigenvalues_after,
                        side(c.step.saturating_sub(2)),
                        side(c.step - 1)
                    )
                }
            })
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {:+} | {} | {} | [{lo:.4}, {hi:.4}] | {stable} of {} | {} | {} |",
            b.id,
            b.from_critical_point,
            b.sign,
            b.status,
            b.steps.len(),
            b.steps.len(),
            if points.is_empty() {
                "-".into()
            } else {
                points.join(", ")
            },
            b.failure.as_deref().unwrap_or("-")
        );
    }
}

/// The abscissa of a critical point: the strain of an assembly in
/// compression, else the height.
fn x_of_point(r: &Results, c: &CriticalOut) -> Option<f64> {
    let h0 = h0_of(r);
    match r.scene.continuation.to_strain {
        Some(_) => Some(c.height? / h0 - 1.0),
        None => c.height,
    }
}

/// Cases 1, 2, 4 of the assembly (n = 1) compressed to -0.95, with branches.
pub fn cases(dir: &Path, settings: &Settings) -> Result<Section, String> {
    let t0 = std::time::Instant::now();
    let mut curves = Vec::new();
    for case in [1u32, 2, 4] {
        for &m in settings.meshes.iter() {
            let mut s = load(&format!("fig6-9-case{case}-compression"))?;
            s.continuation.to_strain = Some(FINAL_STRAIN);
            let name = format!("case{case}-strong-compression-m{m}");
            // branches at every mesh: they close at the path's second point
            let s = study_scene(s, &name, m, settings.steps, settings.branches);
            curves.push(Curve {
                structure: "assembly",
                n: 1.0,
                case,
                mesh: m,
                results: solve(&s, dir)?,
            });
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let mut md = String::from(
        "## Cases 1, 2, 4 under strong compression\n\n![cases](stability-cases.png)\n\n",
    );
    let _ = writeln!(
        md,
        "The assembly (n = 1, h0 = 0.64 L) compressed to eps = {FINAL_STRAIN} in {} steps, `on_saddle: stay`; the bifurcated branches traced by arc length from the located points (m = {}; at most 4 branches, max_step 0.05). Solved in {seconds:.1} s.\n",
        settings.steps,
        settings
            .meshes
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join(" and ")
    );
    md.push_str("| case | m | unstable for eps in | ends (kind) | mode at the loss | seconds |\n|---|---|---|---|---|---|\n");
    for c in &curves {
        let r = &c.results;
        let e = ends(r, strain_of(h0_of(r)));
        let iv = unstable_intervals(r, &e);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.2} |",
            c.case,
            c.mesh,
            intervals_text(&iv),
            ends_text(&e),
            loss_text(&e),
            r.statistics.seconds
        );
    }
    let traced: Vec<&Curve> = curves
        .iter()
        .filter(|c| !c.results.branches.is_empty())
        .collect();
    if !traced.is_empty() {
        md.push_str("\nBranches (strain range, stable steps, their own critical points):\n\n| case | m | branch | from point | sign | status | steps | strain range | stable steps | critical points on it | end |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
        for c in &traced {
            let mut rows = String::new();
            branch_rows(&c.results, |s| s.strain, &mut rows);
            for line in rows.lines() {
                let _ = writeln!(md, "| {} | {} {line}", c.case, c.mesh);
            }
        }
    }
    let mut panels = Vec::new();
    let mut eig = Vec::new();
    let mut force = Vec::new();
    for c in curves.iter().filter(|c| c.mesh == settings.meshes[0]) {
        let colour = case_colour(c.case);
        eig.push(Series::new(
            &format!("Case {}", c.case),
            eigenvalue_curve(&c.results),
            colour,
            Style::Line,
        ));
        let f = |steps: &[StepOut]| -> Vec<(f64, f64)> {
            steps
                .iter()
                .filter_map(|s| Some((s.strain?, s.force_hat?)))
                .collect()
        };
        force.push(Series::new(
            &format!("Case {}", c.case),
            f(&c.results.steps),
            colour,
            Style::Line,
        ));
        for b in &c.results.branches {
            force.push(Series::new(
                &format!("Case {} branch {}", c.case, b.id),
                f(&b.steps),
                colour,
                Style::Dashed,
            ));
        }
    }
    panels.push(chart(
        "assembly, n = 1: smallest eigenvalue",
        STRAIN,
        EIGENVALUE,
        eig,
    ));
    panels.push(chart(
        "force: primary path solid, branches dashed",
        STRAIN,
        "F^",
        force,
    ));
    section(dir, "stability-cases", panels, md, curves, seconds)
}

/// The zeta = 0 Sadowsky assembly in Case 3, h from 0.01 to 0.99.
pub fn sadowsky(dir: &Path, settings: &Settings) -> Result<Section, String> {
    let t0 = std::time::Instant::now();
    let mut curves = Vec::new();
    for &m in settings.meshes.iter() {
        let s = load("fig12-ribbon-zeta-0")?;
        let name = format!("sadowsky-zeta0-case3-m{m}");
        // steps of 0.01 in h (0.02 with --quick)
        let steps = (98 * settings.steps).div_ceil(38);
        // branches at every mesh: they close at the cylinder's nonsmooth point
        let s = study_scene(s, &name, m, steps, settings.branches);
        curves.push(Curve {
            structure: "assembly",
            n: 1.0,
            case: 3,
            mesh: m,
            results: solve(&s, dir)?,
        });
    }
    let seconds = t0.elapsed().as_secs_f64();
    let mut md = String::from(
        "## The zeta = 0 Sadowsky assembly in Case 3\n\n![sadowsky](stability-sadowsky.png)\n\n",
    );
    let _ = writeln!(
        md,
        "The 8-ribbon assembly (n = 1) extended from h = 0.01 to 0.99 with `on_saddle: stay`: the cylinder is followed through its unstable interval, whose ends are located and classified. Solved in {seconds:.1} s.\n"
    );
    md.push_str("| m | unstable for h in | ends (kind, eigenvalue there) | mode at the loss | seconds |\n|---|---|---|---|---|\n");
    for c in &curves {
        let r = &c.results;
        let (h0, h1) = (h0_of(r), r.scene.continuation.to_height.unwrap_or(0.99));
        let e = ends(r, height_of(h0, h1));
        let iv = unstable_intervals(r, &e);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} |",
            c.mesh,
            intervals_text(&iv),
            e.iter()
                .map(|x| format!(
                    "{:.4} ({}, {:.3e})",
                    x.at,
                    kind_text(x.kind),
                    x.point.eigenvalue.unwrap_or(f64::NAN)
                ))
                .collect::<Vec<_>>()
                .join(", "),
            loss_text(&e),
            r.statistics.seconds
        );
    }
    md.push_str("\nA nonsmooth end is where the eigenvalue jumps through zero without crossing it, at the kink |kappa1| = |Omega| of the Sadowsky density (the eigenvalue there is the size of the jump, not a residual).\n");
    for c in curves.iter().filter(|c| !c.results.branches.is_empty()) {
        let _ = writeln!(md, "\nBranches at m = {} from the located points (heights, stable steps; force and potential against the cylinder's at the same height):\n\n| branch | from point | sign | status | steps | height range | stable steps | critical points on it | end |\n|---|---|---|---|---|---|---|---|---|", c.mesh);
        branch_rows(&c.results, |s| s.height, &mut md);
        for b in &c.results.branches {
            branch_against_cylinder(&c.results, b, &mut md);
        }
    }
    let mut eig = Vec::new();
    let mut force = Vec::new();
    let mut energy = Vec::new();
    let colours = [BLUE_C, RED_C];
    for (i, c) in curves.iter().enumerate() {
        let pts = |steps: &[StepOut], y: fn(&StepOut) -> Option<f64>| -> Vec<(f64, f64)> {
            steps
                .iter()
                .filter_map(|s| Some((s.height?, y(s)?)))
                .collect()
        };
        eig.push(Series::new(
            &format!("m = {}", c.mesh),
            pts(&c.results.steps, |s| s.min_eigenvalue),
            colours[i % 2],
            Style::Line,
        ));
        force.push(Series::new(
            &format!("cylinder, m = {}", c.mesh),
            pts(&c.results.steps, |s| s.force),
            colours[i % 2],
            Style::Line,
        ));
        for b in &c.results.branches {
            force.push(Series::new(
                &format!("branch {}", b.id),
                pts(&b.steps, |s| s.force),
                GREEN_C,
                Style::Markers,
            ));
            let gap: Vec<(f64, f64)> = branch_comparison(&c.results, b)
                .map(|g| g.gaps.iter().map(|g| (g.0, g.1)).collect())
                .unwrap_or_default();
            energy.push(Series::new(
                &format!("m = {}, branch {}", c.mesh, b.id),
                gap,
                colours[i % 2],
                if b.sign > 0 {
                    Style::Line
                } else {
                    Style::Markers
                },
            ));
        }
    }
    let panels = vec![
        chart(
            "Sadowsky, zeta = 0, Case 3: smallest eigenvalue",
            "height h/L",
            "smallest eigenvalue (B/L)",
            eig,
        ),
        chart("force F = dE/dh", "height h/L", "F", force),
        chart(
            "frayed branches: potential minus the cylinder's",
            "height h/L",
            "E - E_cylinder (B/L)",
            energy,
        ),
    ];
    section(dir, "stability-sadowsky", panels, md, curves, seconds)
}

/// How a branch compares with the cylinder it left: at every branch step
/// with the cylinder on both sides, the potential difference (Hermite, see
/// [`at_height`]) and the force difference; the largest of each, where, and
/// whether the branch is below the cylinder throughout; its stable steps;
/// where it ends; and, for a branch of the other sign from the same point,
/// how far it is from this one's mirror image (equal force and potential at
/// equal heights).
pub fn branch_comparison(r: &Results, b: &BranchOut) -> Option<BranchComparison> {
    let gaps: Vec<(f64, f64, f64)> = b
        .steps
        .iter()
        .filter_map(|s| {
            let h = s.height?;
            let (f, e) = at_height(&r.steps, h)?;
            Some((h, s.potential - e, s.force? - f))
        })
        .collect();
    if gaps.is_empty() {
        return None;
    }
    let end_height = b.steps.last().and_then(|s| s.height);
    let mirror = r
        .branches
        .iter()
        .find(|o| {
            o.id != b.id && o.from_critical_point == b.from_critical_point && o.sign == -b.sign
        })
        .map(|o| {
            b.steps
                .iter()
                .filter_map(|s| {
                    let (f, e) = at_height(&o.steps, s.height?)?;
                    Some(((s.force? - f).abs() / f.abs()).max((s.potential - e).abs() / e.abs()))
                })
                .fold(0.0f64, f64::max)
        });
    Some(BranchComparison {
        gaps,
        stable: b
            .steps
            .iter()
            .filter(|s| s.negative_eigenvalues == 0)
            .count(),
        end_height,
        nearest_point: end_height.and_then(|h| {
            r.critical_points
                .iter()
                .filter(|c| c.branch == b.parent)
                .filter_map(|c| Some((c.height?, c.kind)))
                .min_by(|a, b| (a.0 - h).abs().total_cmp(&(b.0 - h).abs()))
        }),
        mirror,
    })
}

/// [`branch_comparison`]'s numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchComparison {
    /// At each branch step with the cylinder on both sides of its height (at
    /// least one): (h, E_branch - E_cylinder, F_branch - F_cylinder).
    pub gaps: Vec<(f64, f64, f64)>,
    /// Steps without a negative eigenvalue.
    pub stable: usize,
    /// The height of the branch's last step.
    pub end_height: Option<f64>,
    /// The located critical point of the parent path nearest to it: its height and kind.
    pub nearest_point: Option<(f64, Option<CriticalKind>)>,
    /// The largest relative difference of force or potential from the branch
    /// of the other sign at equal heights (None without one).
    pub mirror: Option<f64>,
}

impl BranchComparison {
    /// Of the compared steps, those where the branch's potential is below the cylinder's.
    pub fn below(&self) -> usize {
        self.gaps.iter().filter(|g| g.1 < 0.0).count()
    }

    /// The height and value of the lowest E_branch - E_cylinder.
    pub fn lowest(&self) -> (f64, f64) {
        let g = self.gaps.iter().min_by(|a, b| a.1.total_cmp(&b.1));
        g.map_or((f64::NAN, f64::NAN), |g| (g.0, g.1))
    }

    /// The largest |F_branch - F_cylinder|.
    pub fn largest_force_difference(&self) -> f64 {
        self.gaps.iter().map(|g| g.2.abs()).fold(0.0, f64::max)
    }
}

/// The sentence of [`branch_comparison`] for the report.
fn branch_against_cylinder(r: &Results, b: &BranchOut, md: &mut String) {
    let Some(c) = branch_comparison(r, b) else {
        return;
    };
    let _ = write!(
        md,
        "\nBranch {}: stable at {} of its {} steps; its potential is below the cylinder's at {} of the {} heights where both are known, by at most {:.6} (at h = {:.4}; forces within {:.4}); its last state is at h = {:.4}",
        b.id,
        c.stable,
        b.steps.len(),
        c.below(),
        c.gaps.len(),
        -c.lowest().1,
        c.lowest().0,
        c.largest_force_difference(),
        c.end_height.unwrap_or(f64::NAN)
    );
    if let Some((h, kind)) = c.nearest_point {
        let _ = write!(
            md,
            " ({:.4} from the cylinder's {} point at h = {h:.4})",
            (c.end_height.unwrap_or(f64::NAN) - h).abs(),
            kind_text(kind)
        );
    }
    match c.mirror {
        Some(m) => {
            let _ = writeln!(md, "; the branch of the other sign is its mirror image (force and potential equal at equal heights within {m:.1e} relative).");
        }
        None => md.push_str(".\n"),
    }
}

/// The force and potential of a path at height `h`, between the two steps
/// that bracket it: the force linearly, the potential by the cubic Hermite
/// interpolant of (E, dE/dh = F) at both steps (F = dE/dh of the whole
/// structure), exact to O(dh^4) where E is smooth (a linear one is off by
/// E'' dh^2/8: 0.006 for the Sadowsky cylinder's steps of 0.01, the size of
/// the energy differences compared). None if no two consecutive steps bracket h.
pub fn at_height(steps: &[StepOut], h: f64) -> Option<(f64, f64)> {
    steps.windows(2).find_map(|w| {
        let (a, b) = (w[0].height?, w[1].height?);
        if (a - h) * (b - h) > 0.0 || a == b {
            return None;
        }
        let (fa, fb) = (w[0].force?, w[1].force?);
        let (d, t) = (b - a, (h - a) / (b - a));
        let (t2, t3) = (t * t, t * t * t);
        let potential = (2.0 * t3 - 3.0 * t2 + 1.0) * w[0].potential
            + (t3 - 2.0 * t2 + t) * d * fa
            + (3.0 * t2 - 2.0 * t3) * w[1].potential
            + (t3 - t2) * d * fb;
        Some((fa + t * (fb - fa), potential))
    })
}

/// Run the studies into `dir`: the figures, every run's results.json, and
/// the Markdown of all sections (returned, and written as DIR/STABILITY.md).
pub fn run(dir: &Path, studies: &[Study], settings: &Settings) -> Result<String, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let t0 = std::time::Instant::now();
    let mut md = String::new();
    for s in studies {
        let section = match s {
            Study::Fig3 => fig3(dir, settings)?,
            Study::Cases => cases(dir, settings)?,
            Study::Sadowsky => sadowsky(dir, settings)?,
        };
        md.push_str(&section.markdown);
        md.push('\n');
    }
    let _ = writeln!(
        md,
        "Stability studies: {:.1} s in all (meshes {:?}).",
        t0.elapsed().as_secs_f64(),
        settings.meshes
    );
    let text = format!("# rodnet: stability studies\n\n{md}");
    std::fs::write(dir.join("STABILITY.md"), &text).map_err(|e| e.to_string())?;
    Ok(md)
}
