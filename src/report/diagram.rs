//! `rodnet run --diagram`: the bifurcation diagram of a run, DIR/diagram.png
//! and .svg. The vertical axis is the scene's `measure` when it names one,
//! else the force where it is defined, else the elastic energy; the
//! horizontal one is the strain of an assembly, else lambda. The path is
//! drawn solid where its states are stable (no negative eigenvalue of the
//! reduced Hessian) and dashed where they are not, each change of stability
//! joined at the step where it is seen; located critical points are marked
//! by kind (fold, bifurcation, nonsmooth). Each bifurcated branch
//! (`branches[]`) is drawn the same way in a colour of its own.

use super::plot::{Chart, Figure, Panel, Series, Style, BLUE_C, GREEN_C, ORANGE, RED_C};
use crate::continuation::CriticalKind;
use crate::results::{CriticalOut, Results, StepOut};
use plotters::style::RGBColor;
use std::path::Path;

/// The quantity on the vertical axis, its label, and its value at a step.
fn ordinate(r: &Results) -> (&'static str, fn(&StepOut) -> Option<f64>) {
    if r.steps.iter().any(|s| s.measure.is_some()) {
        ("measure (displacement)", |s| s.measure)
    } else if r.steps.iter().any(|s| s.force.is_some()) {
        ("force", |s| s.force)
    } else {
        ("elastic energy", |s| Some(s.energy))
    }
}

/// The horizontal axis: the strain of an assembly, else lambda.
fn abscissa(s: &StepOut) -> f64 {
    s.strain.unwrap_or(s.lambda)
}

/// The diagram of `r` as a figure.
pub fn figure(r: &Results) -> Figure {
    let (y_label, y) = ordinate(r);
    let x_label = if r.steps.iter().any(|s| s.strain.is_some()) {
        "strain h/h0 - 1"
    } else {
        "lambda"
    };
    let mut series = path_series(&r.steps, y, BLUE_C, "");
    for (i, b) in r.branches.iter().enumerate() {
        let colour = BRANCH_COLOURS[i % BRANCH_COLOURS.len()];
        let mut runs = path_series(&b.steps, y, colour, &format!("branch {}: ", b.id));
        // the branch starts at its bifurcation point
        let start = r
            .critical_points
            .iter()
            .find(|c| c.id == b.from_critical_point)
            .and_then(|c| critical_xy(r, c, y_label));
        if let (Some(p), Some(first)) = (start, runs.first_mut()) {
            first.points.insert(0, p);
        }
        series.extend(runs);
    }
    for (kind, colour, label) in [
        (CriticalKind::Fold, RED_C, "fold"),
        (CriticalKind::Bifurcation, GREEN_C, "bifurcation"),
        (CriticalKind::Nonsmooth, ORANGE, "nonsmooth"),
    ] {
        let points: Vec<(f64, f64)> = r
            .critical_points
            .iter()
            .filter(|c| c.kind == Some(kind))
            .filter_map(|c| critical_xy(r, c, y_label))
            .collect();
        if !points.is_empty() {
            series.push(Series::new(label, points, colour, Style::Markers));
        }
    }
    Figure {
        panels: vec![Panel::Chart(Chart {
            title: format!(
                "{}: solid stable, dashed unstable",
                r.scene.name.as_deref().unwrap_or("path")
            ),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            ..Default::default()
        })],
        cols: 1,
        size: (900, 640),
    }
}

/// A located critical point in the diagram's axes (`y_label` names the ordinate).
fn critical_xy(r: &Results, c: &CriticalOut, y_label: &str) -> Option<(f64, f64)> {
    let lambda = c.lambda?;
    let x = match (
        c.height,
        r.steps.first().and_then(|s| s.height.zip(s.strain)),
    ) {
        (Some(h), Some((h1, e1))) => h / (h1 / (1.0 + e1)) - 1.0,
        _ => lambda,
    };
    let v = match y_label {
        "force" => c.force,
        "elastic energy" => c.energy,
        _ => c.measure,
    }?;
    Some((x, v))
}

/// The colours of the branches, in turn (the primary path is blue).
const BRANCH_COLOURS: [RGBColor; 4] = [
    RGBColor(120, 60, 170),
    RGBColor(20, 150, 150),
    RGBColor(150, 110, 40),
    RGBColor(200, 60, 140),
];

/// A path's runs of equal stability, each joined to the next at its first
/// step; each style labelled once ("stable", "unstable", after `prefix`).
fn path_series(
    steps: &[StepOut],
    y: fn(&StepOut) -> Option<f64>,
    colour: RGBColor,
    prefix: &str,
) -> Vec<Series> {
    let mut series: Vec<Series> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut stable: Option<bool> = None;
    let run = |points, stable: bool| {
        if stable {
            Series::new(&format!("{prefix}stable"), points, colour, Style::Line)
        } else {
            Series::new(&format!("{prefix}unstable"), points, colour, Style::Dashed)
        }
    };
    for s in steps {
        let Some(v) = y(s) else { continue };
        let p = (abscissa(s), v);
        let here = s.negative_eigenvalues == 0;
        if stable.is_some_and(|st| st != here) {
            current.push(p);
            series.push(run(std::mem::take(&mut current), stable.unwrap()));
        }
        stable = Some(here);
        current.push(p);
    }
    if let Some(st) = stable {
        series.push(run(current, st));
    }
    let mut seen = (false, false);
    for s in &mut series {
        let first = match s.style {
            Style::Line => !std::mem::replace(&mut seen.0, true),
            _ => !std::mem::replace(&mut seen.1, true),
        };
        if !first {
            s.label.clear();
        }
    }
    series
}

/// Write DIR/diagram.png and DIR/diagram.svg.
pub fn write(dir: &Path, r: &Results) -> Result<(), String> {
    figure(r).save(&dir.join("diagram"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cantilever column past its Euler load (B2 = 1.5 B1: a simple
    /// bifurcation), with the end's x displacement as the measure and
    /// `continuation` keys `extra`.
    fn column(extra: &str) -> Results {
        let text = format!(
            r#"{{"rods": [{{"name": "A", "shape": {{"straight": {{"from": [0,0,0], "to": [1,0,0]}}}}}}],
 "supports": [{{"rod": "A", "end": "start", "translation": "fixed", "rotation": "clamped"}}],
 "loads": [{{"rod": "A", "end": "end", "force": [-3.0, 0, 0]}}],
 "model": {{"kind": "kirchhoff", "B1": 1.0, "B2": 1.5, "B3": 0.77, "rest": "straight"}},
 "mesh": {{"edges": 8}}, "continuation": {{"steps": 6, {extra},
 "measure": {{"rod": "A", "s": 1.0, "component": "x"}}}}}}"#
        );
        let scene = crate::scene::load::parse(text.as_bytes()).unwrap();
        crate::driver::solve(&scene, None, false, |_| {}).unwrap()
    }

    /// Stable and unstable runs become solid and dashed series joined at the
    /// change; located critical points are marked.
    #[test]
    fn runs_of_stability_are_split_and_joined() {
        let r = column(r#""critical_points": "locate""#);
        let f = figure(&r);
        let Panel::Chart(c) = &f.panels[0] else {
            panic!("a chart")
        };
        let styles: Vec<Style> = c.series.iter().map(|s| s.style).collect();
        assert_eq!(styles, vec![Style::Line, Style::Dashed, Style::Markers]);
        // the dashed run starts where the solid one ends
        assert_eq!(c.series[0].points.last(), c.series[1].points.first());
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), &r).unwrap();
        assert!(dir.path().join("diagram.png").exists());
        assert!(dir.path().join("diagram.svg").exists());
    }

    /// Each branch is drawn from its bifurcation point, in its own colour.
    #[test]
    fn branches_start_at_their_bifurcation() {
        let r = column(r#""branches": {"mode": "switch", "max": 1}"#);
        assert_eq!(r.branches.len(), 1);
        let f = figure(&r);
        let Panel::Chart(c) = &f.panels[0] else {
            panic!("a chart")
        };
        let b = c
            .series
            .iter()
            .find(|s| s.label == "branch 1: stable")
            .expect("the branch drawn");
        let point = &r.critical_points[r.branches[0].from_critical_point];
        assert_eq!(b.points[0], (point.lambda.unwrap(), point.measure.unwrap()));
        assert_eq!(b.points.len(), r.branches[0].steps.len() + 1);
        assert_ne!(b.colour, BLUE_C);
    }
}
