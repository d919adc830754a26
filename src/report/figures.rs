//! The paper's Figs. 2-12 from the solved scenes, with their measured errors.

use super::plot::*;
use crate::analytic::helix;
use crate::results::{FinalOut, Results};
use crate::scene::format::{Boundary, Model};
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

/// One solved scene.
pub struct Run {
    pub scene: Scene,
    pub results: Results,
    /// The initial configuration (rods and joints), for the 3D views.
    pub initial: FinalOut,
}

/// What REPORT.md says about one figure.
pub struct FigureOut {
    pub number: String,
    pub caption: String,
    pub file: String,
    pub scenes: Vec<String>,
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
    match &s.model {
        Model::Kirchhoff(k) => k.b3 / k.b1,
        Model::Sadowsky(_) => f64::NAN,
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
        r.scene.continuation.steps,
        r.results.steps.len(),
        r.results.statistics.seconds
    )
}

/// max over steps |F^ - exact| / max |exact| (or / `norm`).
fn max_error(r: &Results, exact: impl Fn(f64) -> f64, norm: Option<f64>) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for s in &r.steps {
        if let (Some(h), Some(f)) = (s.height, s.force_hat) {
            num = num.max((f - exact(h / r.length)).abs());
            den = den.max(exact(h / r.length).abs());
        }
    }
    num / norm.unwrap_or(den)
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

/// Every figure whose scenes solved; a figure whose scenes are missing is skipped.
pub fn all(runs: &Runs, out: &Path) -> Vec<Result<FigureOut, String>> {
    let builders: [(&str, Builder); 11] = [
        ("2", fig2),
        ("3", fig3),
        ("4", fig4),
        ("5", fig5),
        ("6", fig6),
        ("7", fig7),
        ("8", fig8),
        ("9", fig9),
        ("10", fig10),
        ("11", fig11),
        ("12", fig12),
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

fn fig2(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, "fig2-initial")?;
    let fig = Figure {
        panels: vec![view(
            "Initial assembly (right-handed blue, left-handed red, joints green)",
            &r.initial,
        )],
        cols: 1,
        size: (700, 700),
    };
    Ok(FigureOut {
        number: "2".into(),
        caption: format!(
            "Initial configuration of the 8-helix assembly ({}).",
            mesh_text(r)
        ),
        file: save(fig, out, "fig2")?,
        scenes: vec!["fig2-initial".into()],
        error: "- (geometry)".into(),
    })
}

fn two_views(
    runs: &Runs,
    out: &Path,
    number: &str,
    a: (&str, &str),
    b: (&str, &str),
    what: &str,
) -> Result<FigureOut, String> {
    let (ra, rb) = (get(runs, a.0)?, get(runs, b.0)?);
    let fig = Figure {
        panels: {
            let frame = [&ra.results.final_state, &rb.results.final_state];
            vec![
                view_framed(a.1, &ra.results.final_state, &frame),
                view_framed(b.1, &rb.results.final_state, &frame),
            ]
        },
        cols: 2,
        size: (1200, 650),
    };
    let last = |r: &Run| {
        r.results
            .steps
            .last()
            .map(|s| {
                format!(
                    "eps = {:.3}, {} negative eigenvalues",
                    s.strain.unwrap_or(0.0),
                    s.negative_eigenvalues
                )
            })
            .unwrap_or_default()
    };
    Ok(FigureOut {
        number: number.into(),
        caption: format!(
            "{what}. (a) {}: {}; {}. (b) {}: {}; {}.",
            a.0,
            last(ra),
            mesh_text(ra),
            b.0,
            last(rb),
            mesh_text(rb)
        ),
        file: save(fig, out, &format!("fig{number}"))?,
        scenes: vec![a.0.into(), b.0.into()],
        error: "- (shapes)".into(),
    })
}

fn fig3(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "3",
        (
            "fig3-helix-case1",
            "(a) single right-handed helix, Case 1, eps = -0.5",
        ),
        (
            "fig3-assembly-case1",
            "(b) 8-helix assembly, Case 1, eps = -0.5",
        ),
        "Compression, h0 = 0.64 L",
    )
}

fn fig4(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "4",
        (
            "fig4-helix-extension-case1",
            "(a) single right-handed helix, eps = 32.009",
        ),
        (
            "fig4-5-extension-case1",
            "(b) 8-helix assembly, eps = 32.009",
        ),
        "Extension from h0 = 0.01 L, Case 1",
    )
}

fn fig5(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    two_views(
        runs,
        out,
        "5",
        (
            "fig4-5-extension-case1",
            "(a) extension, h0 = 0.01 L, eps = 32.009",
        ),
        (
            "fig6-9-case1-compression",
            "(b) compression, h0 = 0.64 L, eps = -0.5",
        ),
        "The 8-helix assembly, Case 1",
    )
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

/// Radius r/h against z/h of rod R0's nodes.
fn radius_profile(f: &FinalOut, h: f64) -> Vec<(f64, f64)> {
    let Some(r) = f.rods.iter().find(|r| r.name == "R0") else {
        return vec![];
    };
    let mut v: Vec<(f64, f64)> = r
        .positions
        .iter()
        .map(|p| ((p[0] * p[0] + p[1] * p[1]).sqrt() / h, p[2] / h))
        .collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v
}

fn fig6(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let mut series = vec![];
    let mut exact_r = 0.0;
    for name in CASES {
        let r = get(runs, name)?;
        let case = case_of(&r.scene);
        let h = r
            .results
            .steps
            .last()
            .and_then(|s| s.height)
            .ok_or("no step")?;
        let (n, _) = n_h0(&r.scene);
        exact_r = helix::radius(n, h / r.results.length) * r.results.length / h;
        series.push(Series::new(
            &format!("Case {case}"),
            radius_profile(&r.results.final_state, h),
            case_colour(case),
            case_style(case),
        ));
    }
    series.push(Series::new(
        "cylindrical (closed form)",
        vec![(exact_r, 0.0), (exact_r, 1.0)],
        plotters::style::BLACK,
        Style::Dashed,
    ));
    let inset = |title: &str, z: (f64, f64)| {
        let pts: Vec<f64> = series
            .iter()
            .flat_map(|s| {
                s.points
                    .iter()
                    .filter(|p| p.1 >= z.0 && p.1 <= z.1)
                    .map(|p| p.0)
            })
            .collect();
        let (lo, hi) = pts
            .iter()
            .fold((exact_r, exact_r), |a, &v| (a.0.min(v), a.1.max(v)));
        let pad = 0.1 * (hi - lo).max(1e-6);
        Chart {
            title: title.into(),
            series: series.clone(),
            x_range: Some((lo - pad, hi + pad)),
            y_range: Some(z),
            ..Default::default()
        }
    };
    let chart = Chart {
        title: "Radius profiles at eps = -0.5 (rod R0)".into(),
        x_label: "r/h".into(),
        y_label: "z/h".into(),
        x_range: None,
        y_range: Some((-0.02, 1.02)),
        insets: vec![
            (
                inset("edge, z/h < 0.1", (0.0, 0.1)),
                [0.62, 0.12, 0.97, 0.45],
            ),
            (
                inset("bulk, 0.4 < z/h < 0.6", (0.4, 0.6)),
                [0.62, 0.55, 0.97, 0.88],
            ),
        ],
        series,
        ..Default::default()
    };
    let fig = Figure {
        panels: vec![Panel::Chart(chart)],
        cols: 1,
        size: (900, 800),
    };
    let r3 = get(runs, CASES[2])?;
    let h = r3
        .results
        .steps
        .last()
        .and_then(|s| s.height)
        .unwrap_or(1.0);
    let radii: Vec<f64> = radius_profile(&r3.results.final_state, h)
        .iter()
        .map(|p| p.0)
        .collect();
    let spread = radii
        .iter()
        .fold(0.0f64, |a, &v| a.max((v / exact_r - 1.0).abs()));
    Ok(FigureOut {
        number: "6".into(),
        caption: format!(
            "Radius profiles r/h against z/h at eps = -0.5, Cases 1-4 (orange, green, blue, red dashed); dashed black: the cylindrical closed form r/h = {exact_r:.5}. Insets: edge and bulk. {}.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig6")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: format!("Case 3 radius vs closed form: {spread:.2e}"),
    })
}

fn fig7(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let comps: [(&str, Component); 3] = [
        ("kappa1^ = L kappa1", |r| &r.kappa1),
        ("kappa2^ = L kappa2", |r| &r.kappa2),
        ("Omega^ = L Omega", |r| &r.omega),
    ];
    let r3 = get(runs, CASES[2])?;
    let (n, h0) = n_h0(&r3.scene);
    let (ks, os) = helix::strains(n, h0 / r3.results.length);
    let rest = [ks, 0.0, os];
    let mut panels = vec![];
    for (k, (label, f)) in comps.iter().enumerate() {
        let mut series = vec![];
        for name in CASES {
            let r = get(runs, name)?;
            let case = case_of(&r.scene);
            let l = r.results.length;
            let Some(rod) = r.results.final_state.rods.iter().find(|x| x.name == "R0") else {
                continue;
            };
            let pts = rod
                .s_curv
                .iter()
                .zip(f(rod))
                .map(|(s, v)| (s / l, v * l))
                .collect();
            series.push(Series::new(
                &format!("Case {case}"),
                pts,
                case_colour(case),
                case_style(case),
            ));
        }
        series.push(Series::new(
            "rest value",
            vec![(0.0, rest[k]), (1.0, rest[k])],
            plotters::style::BLACK,
            Style::Dashed,
        ));
        panels.push(Panel::Chart(Chart {
            title: format!("({}) {label}", ["a", "b", "c"][k]),
            x_label: "s^ = s/L".into(),
            y_label: label.split(' ').next().unwrap_or("").into(),
            series,
            ..Default::default()
        }));
    }
    let fig = Figure {
        panels,
        cols: 3,
        size: (1500, 520),
    };
    Ok(FigureOut {
        number: "7".into(),
        caption: format!(
            "Curvature and twist of rod R0 at eps = -0.5, Cases 1-4; dashed black: the rest values. {}.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig7")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: "- (profiles)".into(),
    })
}

type V3 = [f64; 3];

fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: V3) -> V3 {
    let n = dot(&a, &a).sqrt().max(1e-300);
    [a[0] / n, a[1] / n, a[2] / n]
}

fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn fig8(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, CASES[0])?;
    let f = &r.results.final_state;
    let rod = f.rods.iter().find(|x| x.name == "R0").ok_or("no rod R0")?;
    let l = r.results.length;
    let b1 = r.results.reference_stiffness;
    let mut own = [vec![], vec![]];
    let mut partners = [vec![], vec![]];
    for j in &f.joints {
        let names: Vec<&str> = j["rods"]
            .as_array()
            .map_or(vec![], |a| a.iter().filter_map(|x| x.as_str()).collect());
        let Some(k) = names.iter().position(|&x| x == "R0") else {
            continue;
        };
        let s = j["s"][k].as_f64().unwrap_or(0.0);
        // R0's frame at the joint: d3 the tangent from the neighbouring nodes,
        // d2 the inward radial direction made normal to d3 (Eq. 6), d1 = d2 x d3
        let i = rod
            .s
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - s).abs().total_cmp(&(b.1 - s).abs()))
            .map(|x| x.0)
            .unwrap_or(0);
        let (ia, ib) = (i.saturating_sub(1), (i + 1).min(rod.positions.len() - 1));
        let d3 = unit(sub(&rod.positions[ib], &rod.positions[ia]));
        let p = rod.positions[i];
        let inward = [-p[0], -p[1], 0.0];
        let d2 = unit(sub(&inward, &{
            let c = dot(&inward, &d3);
            [c * d3[0], c * d3[1], c * d3[2]]
        }));
        let d1 = cross(&d2, &d3);
        let m = |name: &str| -> Option<V3> {
            let v = j["moment_on"][name].as_array()?;
            Some([v[0].as_f64()?, v[1].as_f64()?, v[2].as_f64()?])
        };
        if let Some(mo) = m("R0") {
            own[0].push((s / l, dot(&mo, &d1) * l / b1));
            own[1].push((s / l, dot(&mo, &d3) * l / b1));
        }
        for other in names.iter().filter(|&&x| x != "R0") {
            if let Some(mo) = m(other) {
                // drawn just right of R0's stem (the two are often equal and opposite)
                let x = s / l + 0.008;
                partners[0].push((x, dot(&mo, &d1) * l / b1));
                partners[1].push((x, dot(&mo, &d3) * l / b1));
            }
        }
    }
    let panels = (0..2)
        .map(|c| {
            Panel::Chart(Chart {
                title: format!(
                    "({}) joint moment along R0's {}",
                    ["a", "b"][c],
                    ["d1", "d3"][c]
                ),
                x_label: "s^ = s/L".into(),
                y_label: "M^ = L M/B1".into(),
                x_range: Some((-0.03, 1.03)),
                series: vec![
                    Series::new("on R0", own[c].clone(), BLUE_C, Style::Stems),
                    Series::new(
                        "on its left-handed partners",
                        partners[c].clone(),
                        RED_C,
                        Style::Stems,
                    ),
                ],
                ..Default::default()
            })
        })
        .collect();
    let fig = Figure {
        panels,
        cols: 2,
        size: (1300, 560),
    };
    Ok(FigureOut {
        number: "8".into(),
        caption: format!(
            "Moments exerted by the pin joints on R0 (blue) and on its partners (red), Case 1, eps = -0.5, components along R0's d1 and d3 (d3 from the nodes next to the joint, d2 the inward radial direction normal to d3). {}.",
            mesh_text(r)
        ),
        file: save(fig, out, "fig8")?,
        scenes: vec![CASES[0].into()],
        error: "- (reactions)".into(),
    })
}

fn fig9(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let mut series = vec![];
    let mut errors = vec![];
    let mut time = 0.0;
    for name in CASES {
        let r = get(runs, name)?;
        time += r.results.statistics.seconds;
        let case = case_of(&r.scene);
        let (_, h0) = n_h0(&r.scene);
        let h0 = h0 / r.results.length;
        series.push(Series::new(
            &format!("Case {case}"),
            force_curve(&r.results, |h| (h / h0 - 1.0).abs()),
            case_colour(case),
            case_style(case),
        ));
        if case == 3 {
            let (n, k) = (n_h0(&r.scene).0, k3(&r.scene));
            let exact = |h: f64| helix::stress_free_force(n, k, h0, h);
            errors.push(format!(
                "Case 3: {:.2e} (closed form)",
                max_error(&r.results, exact, None)
            ));
            let pts = (0..=50)
                .map(|i| {
                    let e = 0.5 * i as f64 / 50.0;
                    (e, exact(h0 * (1.0 - e)))
                })
                .collect();
            series.push(Series::new(
                "Case 3 closed form (Eq. 49)",
                pts,
                plotters::style::BLACK,
                Style::Dashed,
            ));
        } else {
            errors.push(match richardson_error(&r.results) {
                Some(e) => format!("Case {case}: {e:.2e} (Richardson estimate)"),
                None => format!("Case {case}: -"),
            });
        }
    }
    let fig = Figure {
        panels: vec![Panel::Chart(Chart {
            title: "Force against compressive strain".into(),
            x_label: "|eps|".into(),
            y_label: "F^ = L^2 F/(R B1)".into(),
            series,
            ..Default::default()
        })],
        cols: 1,
        size: (900, 650),
    };
    let r3 = get(runs, CASES[2])?;
    Ok(FigureOut {
        number: "9".into(),
        caption: format!(
            "Per-helix force F^ against |eps|, Cases 1-4; dashed black: Eq. 49 (Case 3). {}; all four cases {time:.2} s.",
            mesh_text(r3)
        ),
        file: save(fig, out, "fig9")?,
        scenes: CASES.iter().map(|s| s.to_string()).collect(),
        error: errors.join("; "),
    })
}

fn fig10(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let a = get(runs, "fig10-naturally-straight-K3-0.769")?;
    let b = get(runs, "fig10-naturally-straight-K3-1.0")?;
    let (n, h0) = n_h0(&a.scene);
    let h0 = h0 / a.results.length;
    let strain = |h: f64| (h / h0 - 1.0).abs();
    let ka = k3(&a.scene);
    let exact_pts = a
        .results
        .steps
        .iter()
        .filter_map(|s| {
            let h = s.height? / a.results.length;
            Some((strain(h), helix::straight_force(n, ka, h)))
        })
        .collect();
    let initial = shifted(&a.initial, -0.45 * a.results.length);
    let deformed = shifted(&a.results.final_state, 0.45 * a.results.length);
    let fig = Figure {
        panels: vec![
            Panel::Chart(Chart {
                title: "Naturally straight rods, Case 3".into(),
                x_label: "|eps|".into(),
                y_label: "F^ = L^2 F/(R B1)".into(),
                series: vec![
                    Series::new(
                        &format!("K3 = {ka}"),
                        force_curve(&a.results, strain),
                        ORANGE,
                        Style::Line,
                    ),
                    Series::new("Eq. 57", exact_pts, BLUE_C, Style::Markers),
                    Series::new(
                        "K3 = 1 (zero stiffness)",
                        force_curve(&b.results, strain),
                        RED_C,
                        Style::Line,
                    ),
                ],
                ..Default::default()
            }),
            view(
                "initial (left) and eps = -0.8 (right), K3 = 0.769",
                &merged(&initial, &deformed),
            ),
        ],
        cols: 2,
        size: (1400, 620),
    };
    let ea = max_error(&a.results, |h| helix::straight_force(n, ka, h), None);
    let eb = max_error(&b.results, |_| 0.0, Some(4.0 * PI * PI * n * n));
    Ok(FigureOut {
        number: "10".into(),
        caption: format!(
            "Naturally straight rods in Case 3: K3 = {ka} (orange) against Eq. 57 (blue crosses), and K3 = 1 (red, the zero-stiffness plateau). {}.",
            mesh_text(a)
        ),
        file: save(fig, out, "fig10")?,
        scenes: vec![
            "fig10-naturally-straight-K3-0.769".into(),
            "fig10-naturally-straight-K3-1.0".into(),
        ],
        error: format!("K3 = {ka}: {ea:.2e}; K3 = 1: max |F^|/(4 pi^2 n^2) = {eb:.2e}"),
    })
}

fn fig11(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let rod = get(runs, "fig11-rod-K3-1.538")?;
    let rib = get(runs, "fig11-ribbon-zeta-0.2")?;
    let (n, _) = n_h0(&rod.scene);
    let kr = k3(&rod.scene);
    let grid: Vec<f64> = (0..=98).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let er = max_error(&rod.results, |h| helix::straight_force(n, kr, h), None);
    let eb = max_error(&rib.results, |h| helix::ribbon_force(n, h), None);
    // shapes at equal force: the rod's final force, and the ribbon step closest to it
    let f_rod = rod
        .results
        .steps
        .last()
        .and_then(|s| s.force_hat)
        .unwrap_or(0.0);
    let rib_h = helix_height_at_force(&rib.results, f_rod);
    let rib_shape = ribbon_solved_at(rib, rib_h)?;
    let fig = Figure {
        panels: vec![
            Panel::Chart(Chart {
                title: "Rod (K3 = 1.538) against Sadowsky ribbon, Case 3".into(),
                x_label: "h^ = h/L".into(),
                y_label: "F^ = L^2 F/(R B)".into(),
                series: vec![
                    Series::new(&format!("rod, K3 = {kr}"), force_curve(&rod.results, |h| h), ORANGE, Style::Line),
                    Series::new("ribbon, zeta = 0.2 B", force_curve(&rib.results, |h| h), BLUE_C, Style::Line),
                    Series::new(
                        "closed forms",
                        grid.iter().map(|&h| (h, helix::straight_force(n, kr, h))).collect(),
                        plotters::style::BLACK,
                        Style::Dashed,
                    ),
                    Series::new(
                        "",
                        grid.iter().map(|&h| (h, helix::ribbon_force(n, h))).collect(),
                        plotters::style::BLACK,
                        Style::Dashed,
                    ),
                ],
                ..Default::default()
            }),
            view(
                &format!("rod at h^ = {:.2} (left), ribbon at h^ = {:.2} (right), both F^ = {f_rod:.1}; initial (centre)", rod.results.steps.last().and_then(|s| s.height).unwrap_or(0.0), rib_shape.1),
                &merged(
                    &merged(&shifted(&rod.results.final_state, -0.5), &rod.initial),
                    &shifted(&rib_shape.0, 0.5),
                ),
            ),
        ],
        cols: 2,
        size: (1400, 620),
    };
    Ok(FigureOut {
        number: "11".into(),
        caption: format!(
            "Extension from h0 = 0.01 L in Case 3: naturally straight rod with K3 = {kr} (orange) and Sadowsky ribbon, zeta = 0.2 B (blue); dashed black: Eq. 57 and the ribbon's closed form (kink at h^ = 1/sqrt 2). Rod: {}. Ribbon: {}.",
            mesh_text(rod),
            mesh_text(rib)
        ),
        file: save(fig, out, "fig11")?,
        scenes: vec!["fig11-rod-K3-1.538".into(), "fig11-ribbon-zeta-0.2".into()],
        error: format!("rod: {er:.2e}; ribbon: {eb:.2e}"),
    })
}

/// The height at which a force curve reaches `f` (linear interpolation).
fn helix_height_at_force(r: &Results, f: f64) -> f64 {
    let c = force_curve(r, |h| h);
    for w in c.windows(2) {
        if (w[0].1 - f) * (w[1].1 - f) <= 0.0 && w[1].1 != w[0].1 {
            return w[0].0 + (f - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0);
        }
    }
    c.last().map_or(0.5, |p| p.0)
}

/// The ribbon solved from its h0 to height h (the equal-force view): its final
/// configuration and the height reached.
fn ribbon_solved_at(rib: &Run, h: f64) -> Result<(FinalOut, f64), String> {
    let mut scene = rib.scene.clone();
    let l = rib.results.length;
    scene.continuation.to_height = Some(h * l);
    scene.continuation.to_strain = None;
    scene.continuation.steps = (rib.scene.continuation.steps / 2).max(4);
    let r = crate::driver::solve(&scene, None, false, |_| {}).map_err(|e| e.to_string())?;
    let reached = r.steps.last().and_then(|s| s.height).unwrap_or(0.0) / l;
    Ok((r.final_state, reached))
}

fn fig12(runs: &Runs, out: &Path) -> Result<FigureOut, String> {
    let r = get(runs, "fig12-ribbon-zeta-0")?;
    let (n, _) = n_h0(&r.scene);
    let top = 2.0 * PI * n * 1.1;
    // W(kappa1, Omega) / B of Sadowsky's energy (zeta = 0), on |kappa1^|, |Omega^|
    let grid = 80;
    let w = |k: f64, o: f64| {
        if k.abs() < o.abs() {
            2.0 * o * o
        } else if k == 0.0 {
            0.0
        } else {
            0.5 * (k * k + o * o).powi(2) / (k * k)
        }
    };
    let values = (0..grid)
        .map(|i| {
            (0..grid)
                .map(|j| {
                    let (k, o) = (
                        (i as f64 + 0.5) / grid as f64 * top,
                        (j as f64 + 0.5) / grid as f64 * top,
                    );
                    w(k, o).min(2.0 * top * top).sqrt()
                })
                .collect()
        })
        .collect();
    // trajectories at the joints of R0
    let mut traj: Vec<Vec<(f64, f64)>> = vec![];
    for s in &r.results.steps {
        if let Some(jc) = &s.joint_curvatures {
            if traj.is_empty() {
                traj = vec![vec![]; jc.s.len()];
            }
            for (k, t) in traj.iter_mut().enumerate() {
                if let (Some(a), Some(b)) = (jc.kappa1_hat.get(k), jc.omega_hat.get(k)) {
                    t.push((a.abs(), b.abs()));
                }
            }
        }
    }
    let mut series: Vec<Series> = traj
        .iter()
        .enumerate()
        .map(|(k, t)| {
            Series::new(
                if k == 0 { "joints of R0" } else { "" },
                t.clone(),
                plotters::style::WHITE,
                Style::Line,
            )
        })
        .collect();
    series.push(Series::new(
        "|kappa1| = |Omega|",
        vec![(0.0, 0.0), (top, top)],
        RED_C,
        Style::Dashed,
    ));
    series.push(Series::new(
        "cylindrical (Eq. 63)",
        (0..=50)
            .map(|i| {
                let h = i as f64 / 50.0;
                let (k, o) = helix::strains(n, h);
                (k.abs(), o.abs())
            })
            .collect(),
        plotters::style::BLACK,
        Style::Dashed,
    ));
    // zoom on the fraying: the degenerate region of the joints' trajectories
    let frayed: Vec<(f64, f64)> = traj
        .iter()
        .flatten()
        .copied()
        .filter(|p| p.0 < p.1)
        .collect();
    let zoom = if frayed.is_empty() {
        ((0.0, top), (0.0, top))
    } else {
        let f = |g: fn(&(f64, f64)) -> f64| {
            frayed
                .iter()
                .map(g)
                .fold((f64::MAX, f64::MIN), |a, v| (a.0.min(v), a.1.max(v)))
        };
        let ((k0, k1), (o0, o1)) = (f(|p| p.0), f(|p| p.1));
        let pk = 0.1 * (k1 - k0).max(0.05);
        let po = 0.1 * (o1 - o0).max(0.05);
        ((k0 - pk, k1 + pk), (o0 - po, o1 + po))
    };
    let mut inset_series: Vec<Series> = traj
        .iter()
        .map(|t| Series::new("", t.clone(), BLUE_C, Style::Line))
        .collect();
    inset_series.push(Series::new(
        "",
        vec![(0.0, 0.0), (top, top)],
        RED_C,
        Style::Dashed,
    ));
    let chart = Chart {
        title: "Sadowsky energy sqrt(W/B) (zeta = 0) and the joints' trajectories".into(),
        x_label: "|kappa1^|".into(),
        y_label: "|Omega^|".into(),
        x_range: Some((0.0, top)),
        y_range: Some((0.0, top)),
        heat: Some(Heat { values }),
        insets: vec![(
            Chart {
                title: "fraying (|kappa1| < |Omega|)".into(),
                series: inset_series,
                x_range: Some(zoom.0),
                y_range: Some(zoom.1),
                ..Default::default()
            },
            [0.55, 0.08, 0.97, 0.48],
        )],
        series,
    };
    let fig = Figure {
        panels: vec![Panel::Chart(chart)],
        cols: 1,
        size: (900, 850),
    };
    let left = r
        .results
        .steps
        .iter()
        .filter(|s| s.left_saddle.is_some())
        .count();
    let e = max_error(&r.results, |h| helix::ribbon_force(n, h), None);
    Ok(FigureOut {
        number: "12".into(),
        caption: format!(
            "Sadowsky's energy landscape (zeta = 0) with (|kappa1^|, |Omega^|) at the joints of R0 along the extension from h0 = 0.01 L, `on_saddle: leave` ({left} saddles left). {}.",
            mesh_text(r)
        ),
        file: save(fig, out, "fig12")?,
        scenes: vec!["fig12-ribbon-zeta-0".into()],
        error: format!("force vs closed form: {e:.2e}"),
    })
}
