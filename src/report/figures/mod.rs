//! The paper's Figs. 2-12 from the solved scenes, with their measured errors:
//! the 3D views (Figs. 2-5) in [`shapes`], the profiles and joint moments
//! (Figs. 6-8) in [`profiles`], the force curves (Figs. 9-11) in [`forces`],
//! and the Sadowsky landscape (Fig. 12) in [`landscape`].

mod forces;
mod landscape;
mod profiles;
mod shapes;

use super::plot::*;
use crate::analytic::helix;
use crate::results::{FinalOut, Results};
use crate::scene::format::Boundary;
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

/// One solved scene.
pub struct Run {
    /// The scene as solved (after `--quick` coarsening).
    pub scene: Scene,
    /// Its results (the contents of results.json, Richardson columns included
    /// when the figure needs them).
    pub results: Results,
    /// The initial configuration (rods and joints), for the 3D views.
    pub initial: FinalOut,
}

/// What REPORT.md says about one figure.
pub struct FigureOut {
    /// The paper's figure number, "2" to "12".
    pub number: String,
    /// The caption under the figure: what is drawn, against which closed form,
    /// the mesh and step count and the solve time.
    pub caption: String,
    /// The image's file name relative to the report directory (`figN.png`).
    pub file: String,
    /// The names (file stems in scenes/) of the scenes the figure is drawn from.
    pub scenes: Vec<String>,
    /// The measured error as text: max |F^ - F^exact| / max |F^exact| against a
    /// closed form, or the Richardson estimate; "- (...)" where nothing is
    /// compared.
    pub error: String,
}

type Runs = BTreeMap<String, Run>;
type Builder = fn(&Runs, &Path) -> Result<FigureOut, String>;
type Component = fn(&crate::results::RodOut) -> &Vec<f64>;

fn n_h0(s: &Scene) -> (f64, f64) {
    s.assembly
        .as_ref()
        .map_or((1.0, 0.5), |a| (a.turns, a.height))
}

fn k3(s: &Scene) -> f64 {
    match crate::scene::material::default_material(s).material {
        crate::energy::model::Material::Kirchhoff { b1, b3, .. } => b3 / b1,
        crate::energy::model::Material::Sadowsky { .. } => f64::NAN,
    }
}

fn case_of(s: &Scene) -> u32 {
    match s.boundary {
        Some(Boundary::Case { case }) => case,
        _ => 0,
    }
}

/// The mesh and step count of a run, for captions.
pub fn mesh_text(r: &Run) -> String {
    let m = &r.scene.mesh;
    let mesh = match (m.edges_between_joints, m.edges) {
        (Some(k), _) => format!("m = {k} edges between joints"),
        (None, Some(e)) => format!("{e} edges per rod"),
        _ => "default mesh".into(),
    };
    format!(
        "{mesh}, {} steps ({} accepted), {:.2} s",
        r.scene.continuation.steps.count(),
        r.results.steps.len(),
        r.results.statistics.seconds
    )
}

fn richardson_error(r: &Results) -> Option<f64> {
    let scale = r.length * r.length / (r.rod_count as f64 * r.reference_stiffness);
    let est = r
        .steps
        .iter()
        .filter_map(|s| s.force_error_estimate)
        .fold(None, |a: Option<f64>, v| Some(a.unwrap_or(0.0).max(v)))?;
    let fmax = r
        .steps
        .iter()
        .filter_map(|s| s.force_hat)
        .fold(0.0f64, |a, v| a.max(v.abs()));
    Some(est * scale / fmax.max(1e-300))
}

/// Rods of a configuration as polylines, right-handed blue, left-handed red.
fn rods(f: &FinalOut) -> Vec<(Vec<[f64; 3]>, plotters::style::RGBColor)> {
    f.rods
        .iter()
        .map(|r| {
            let c = if r.name.starts_with('L') {
                RED_C
            } else {
                BLUE_C
            };
            (r.positions.clone(), c)
        })
        .collect()
}

/// The point of rod `name` at arc length s (the nearest node).
fn point_at(f: &FinalOut, name: &str, s: f64) -> Option<[f64; 3]> {
    let r = f.rods.iter().find(|r| r.name == name)?;
    let i =
        r.s.iter()
            .enumerate()
            .min_by(|a, b| (a.1 - s).abs().total_cmp(&(b.1 - s).abs()))?
            .0;
    Some(r.positions[i])
}

fn joints(f: &FinalOut) -> Vec<[f64; 3]> {
    f.joints
        .iter()
        .filter_map(|j| {
            let name = j["rods"][0].as_str()?;
            point_at(f, name, j["s"][0].as_f64()?)
        })
        .collect()
}

fn view(title: &str, f: &FinalOut) -> Panel {
    view_framed(title, f, &[])
}

/// A view whose scale also fits the configurations `frame` (same scale in all panels).
fn view_framed(title: &str, f: &FinalOut, frame: &[&FinalOut]) -> Panel {
    Panel::View(View3d {
        title: title.into(),
        rods: rods(f),
        joints: joints(f),
        frame: frame
            .iter()
            .flat_map(|g| g.rods.iter().flat_map(|r| r.positions.iter().copied()))
            .collect(),
    })
}

/// Shift a configuration to the right on the screen by d (two side by side in one view).
fn shifted(f: &FinalOut, d: f64) -> FinalOut {
    let right = screen_right();
    let mut g = f.clone();
    for r in g.rods.iter_mut() {
        for p in r.positions.iter_mut() {
            for k in 0..3 {
                p[k] += d * right[k];
            }
        }
    }
    g
}

fn merged(a: &FinalOut, b: &FinalOut) -> FinalOut {
    let mut m = a.clone();
    let mut b = b.clone();
    for r in b.rods.iter_mut() {
        r.name = format!("{}'", r.name);
    }
    for j in b.joints.iter_mut() {
        if let Some(names) = j["rods"].as_array_mut() {
            for n in names.iter_mut() {
                *n = serde_json::json!(format!("{}'", n.as_str().unwrap_or("")));
            }
        }
    }
    m.rods.extend(b.rods);
    m.joints.extend(b.joints);
    m
}

fn force_curve(r: &Results, x: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    r.steps
        .iter()
        .filter_map(|s| Some((x(s.height? / r.length), s.force_hat?)))
        .collect()
}

fn save(fig: Figure, out: &Path, stem: &str) -> Result<String, String> {
    fig.save(&out.join(stem))?;
    Ok(format!("{stem}.png"))
}

/// Every figure, in order: Ok with the figure where its scenes solved, Err with the
/// reason where one of its scenes is missing or failed (`reproduce` lists it as
/// not drawn).
pub fn all(runs: &Runs, out: &Path) -> Vec<Result<FigureOut, String>> {
    let builders: [(&str, Builder); 11] = [
        ("2", shapes::fig2),
        ("3", shapes::fig3),
        ("4", shapes::fig4),
        ("5", shapes::fig5),
        ("6", profiles::fig6),
        ("7", profiles::fig7),
        ("8", profiles::fig8),
        ("9", forces::fig9),
        ("10", forces::fig10),
        ("11", forces::fig11),
        ("12", landscape::fig12),
    ];
    builders
        .iter()
        .map(|(n, f)| f(runs, out).map_err(|e| format!("Fig. {n}: {e}")))
        .collect()
}

fn get<'a>(runs: &'a Runs, name: &str) -> Result<&'a Run, String> {
    runs.get(name)
        .ok_or_else(|| format!("scene {name} did not run"))
}

const CASES: [&str; 4] = [
    "fig6-9-case1-compression",
    "fig6-9-case2-compression",
    "fig6-9-case3-compression",
    "fig6-9-case4-compression",
];

fn case_style(case: u32) -> Style {
    if case == 4 {
        Style::Dashed
    } else {
        Style::Line
    }
}
