//! Semantic checks of a parsed scene, each error naming the JSON path of the
//! offending field. Geometric checks that need the discretization (a move that
//! would stretch a rod between fixed ends, redundant supports, rigid motions)
//! are made when the structure is built (`scene::build`).

use super::error::SceneError;
use super::format::*;
use std::collections::HashSet;

/// Largest number of rods at one joint.
pub const MAX_JOINT_RODS: usize = 6;

/// Largest number of edges of one rod (and of m, edges between joints).
pub const MAX_EDGES_PER_ROD: usize = 1_000_000;
/// Largest number of continuation steps.
pub const MAX_STEPS: usize = 1_000_000;

type R = Result<(), SceneError>;

fn err(at: impl Into<String>, msg: impl Into<String>) -> R {
    Err(SceneError::new(at, msg))
}

fn finite(at: &str, v: f64) -> R {
    if v.is_finite() {
        Ok(())
    } else {
        err(at, format!("expected a finite number, got {v}"))
    }
}

fn positive(at: &str, v: f64) -> R {
    finite(at, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        err(at, format!("expected a positive number, got {v}"))
    }
}

fn finite3(at: &str, v: &[f64; 3]) -> R {
    for (k, x) in v.iter().enumerate() {
        finite(&format!("{at}[{k}]"), *x)?;
    }
    Ok(())
}

/// The semantic checks of a parsed scene: finite and positive numbers, ranges, names that
/// exist, keys that do not go together with an assembly or with explicit rods. Returns the
/// first error found, at its JSON path. [`parse`](super::load::parse) runs it after the
/// types are read; checks that need the mesh are made when the structure is built.
pub fn validate(s: &Scene) -> R {
    if let Some(m) = &s.model {
        validate_material("model", m)?;
    }
    for (name, m) in &s.materials {
        validate_material(&format!("materials.{name}"), m)?;
    }
    let c = &s.continuation;
    let stages = s.stages();
    let counts = c.steps.per_stage(stages);
    for (k, &n) in counts.iter().enumerate() {
        if n == 0 || n > MAX_STEPS {
            let at = match c.steps {
                Steps::Count(_) => "continuation.steps".to_string(),
                Steps::PerStage(_) => format!("continuation.steps[{k}]"),
            };
            return err(at, format!("expected 1..{MAX_STEPS}, got {n}"));
        }
    }
    if counts.len() != stages {
        return err(
            "continuation.steps",
            format!(
                "expected one count per stage ({stages}: the largest `stage` of a support, load or twist is {}), got {}",
                stages - 1,
                counts.len()
            ),
        );
    }
    if stages > 1 && s.assembly.is_some() {
        return err("continuation.steps", "an assembly has one stage");
    }
    if let Some(i) = &s.imperfection {
        if i.mode == 0 {
            return err(
                "imperfection.mode",
                "expected at least 1 (1 is the lowest mode)",
            );
        }
        if !(i.amplitude.is_finite() && i.amplitude != 0.0) {
            return err(
                "imperfection.amplitude",
                "expected a finite, nonzero length",
            );
        }
    }
    validate_path_following(s, stages)?;
    let sv = &s.solver;
    positive("solver.tolerance", sv.tolerance)?;
    if sv.max_iterations == 0 {
        return err("solver.max_iterations", "expected at least 1");
    }
    match (&s.assembly, &s.rods) {
        (Some(_), Some(_)) => err("", "give exactly one of `assembly` and `rods`, not both"),
        (None, None) => err("", "give exactly one of `assembly` and `rods`"),
        (Some(a), None) => validate_assembly(s, a),
        (None, Some(r)) => validate_rods(s, r),
    }
}

/// The keys of path following (`continuation.method` and the arc-length
/// options, `measure`, `critical_points`): ranges, and what goes with arc length.
fn validate_path_following(s: &Scene, stages: usize) -> R {
    let c = &s.continuation;
    let arclength = c.method == Some(ContinuationMethodDef::Arclength);
    let switching = c
        .branches
        .as_ref()
        .is_some_and(|b| b.mode == BranchModeDef::Switch);
    let arc_keys = [
        ("min_step", c.min_step.is_some()),
        ("max_step", c.max_step.is_some()),
        ("max_steps", c.max_steps.is_some()),
        ("target_iterations", c.target_iterations.is_some()),
        ("lambda_min", c.lambda_min.is_some()),
        ("lambda_max", c.lambda_max.is_some()),
    ];
    if !arclength && !switching {
        if let Some((k, _)) = arc_keys.iter().find(|(_, given)| *given) {
            return err(
                format!("continuation.{k}"),
                "is an option of `\"method\": \"arclength\"` (or of the branches of `\"branches\": {\"mode\": \"switch\"}`)",
            );
        }
    }
    let (min_step, max_step) = (c.min_step.unwrap_or(1e-6), c.max_step.unwrap_or(0.1));
    positive("continuation.min_step", min_step)?;
    positive("continuation.max_step", max_step)?;
    if min_step > max_step {
        return err(
            "continuation.min_step",
            format!("expected min_step <= max_step, got {min_step} > {max_step}"),
        );
    }
    if c.max_steps == Some(0) || c.max_steps.is_some_and(|n| n > MAX_STEPS) {
        return err(
            "continuation.max_steps",
            format!("expected 1..{MAX_STEPS}, got {}", c.max_steps.unwrap_or(0)),
        );
    }
    if c.target_iterations == Some(0) {
        return err("continuation.target_iterations", "expected at least 1");
    }
    let (lo, hi) = (c.lambda_min.unwrap_or(-0.5), c.lambda_max.unwrap_or(1.0));
    finite("continuation.lambda_min", lo)?;
    finite("continuation.lambda_max", hi)?;
    if lo >= hi {
        return err(
            "continuation.lambda_min",
            format!("expected lambda_min < lambda_max, got {lo} >= {hi}"),
        );
    }
    if lo > 0.0 {
        return err(
            "continuation.lambda_min",
            format!("the path starts at lambda = 0: expected lambda_min <= 0, got {lo}"),
        );
    }
    if let Some(t) = c.critical_tolerance {
        finite("continuation.critical_tolerance", t)?;
        if !(t > 0.0 && t < 1.0) {
            return err(
                "continuation.critical_tolerance",
                format!("expected a relative tolerance in (0, 1), got {t}"),
            );
        }
    }
    if let Some(m) = &c.measure {
        finite("continuation.measure.s", m.s)?;
        if m.s < 0.0 {
            return err(
                "continuation.measure.s",
                format!("expected an arc length >= 0, got {}", m.s),
            );
        }
    }
    if let Some(b) = &c.branches {
        if b.depth < 0 {
            return err(
                "continuation.branches.depth",
                format!("expected a number of levels >= 0, got {}", b.depth),
            );
        }
        if b.max < 1 {
            return err(
                "continuation.branches.max",
                format!("expected at least 1 branch, got {}", b.max),
            );
        }
        if switching
            && matches!(
                c.critical_points,
                Some(CriticalPointsDef::Report | CriticalPointsDef::Off)
            )
        {
            return err(
                "continuation.critical_points",
                "branch switching starts at located bifurcations: use `locate` (the default with `branches`)",
            );
        }
    }
    if let Some(f) = &c.start_from {
        match (&f.state, &f.results) {
            (Some(_), Some(_)) => {
                return err(
                    "continuation.start_from.results",
                    "give either `state` (a checkpoint file) or `results` with `step`, not both",
                )
            }
            (None, None) => {
                return err(
                    "continuation.start_from",
                    "expected `state` (a checkpoint file) or `results` with `step`",
                )
            }
            (Some(_), None) if f.step.is_some() || f.branch.is_some() => {
                return err(
                    "continuation.start_from.step",
                    "`step` and `branch` go with `results`, not with `state`",
                )
            }
            (None, Some(_)) => {
                match f.step {
                    None => {
                        return err(
                            "continuation.start_from.step",
                            "expected the step to start from",
                        )
                    }
                    Some(k) if k < 1 => {
                        return err(
                            "continuation.start_from.step",
                            format!("expected a step number >= 1, got {k}"),
                        )
                    }
                    _ => {}
                }
                if f.branch.is_some_and(|b| b < 0) {
                    return err(
                        "continuation.start_from.branch",
                        format!("expected a branch id >= 0, got {}", f.branch.unwrap_or(0)),
                    );
                }
            }
            _ => {}
        }
        if !arclength {
            return err(
                "continuation.start_from",
                "a checkpoint continues an arc-length path: set `\"method\": \"arclength\"`",
            );
        }
    }
    if arclength || switching {
        if s.solver.on_saddle == OnSaddleDef::Leave {
            return err(
                "solver.on_saddle",
                "`\"method\": \"arclength\"` follows the path through unstable states: use `stay`",
            );
        }
        if s.solver.method == MethodDef::Lbfgs {
            return err(
                "solver.method",
                "`\"method\": \"arclength\"` needs Newton's bordered system: use `newton`",
            );
        }
        if stages > 1 {
            return err(
                "continuation.method",
                "arc length follows one load stage: a scene with stages takes `natural`",
            );
        }
        if s.imperfection.is_some() {
            return err(
                "imperfection",
                "an imperfection seeds natural continuation's first step: use `natural`",
            );
        }
    }
    Ok(())
}

/// A material definition at JSON path `at`: B1, B2, B3 given directly, or E
/// with G or a Poisson ratio and a section (not both); a density only with a
/// section, and not with `mass_per_length`; every number finite and positive
/// where it must be.
fn validate_material(at: &str, m: &Model) -> R {
    let key = |k: &str| format!("{at}.{k}");
    match m {
        Model::Kirchhoff(k) => {
            let direct = k.b1.is_some() || k.b2.is_some() || k.b3.is_some();
            let elastic =
                k.e.is_some() || k.g.is_some() || k.poisson.is_some() || k.section.is_some();
            match (direct, elastic) {
                (true, true) => {
                    return err(
                        key("E"),
                        "give the stiffnesses B1, B2, B3 or E with a section, not both",
                    )
                }
                (true, false) => {
                    for (name, v) in [("B1", k.b1), ("B2", k.b2), ("B3", k.b3)] {
                        match v {
                            Some(v) => positive(&key(name), v)?,
                            None => {
                                return err(key(name), "missing field (B1, B2 and B3 go together)")
                            }
                        }
                    }
                }
                (false, true) => {
                    match k.e {
                        Some(e) => positive(&key("E"), e)?,
                        None => {
                            return err(
                                key("E"),
                                "missing field: Young's modulus, with the section",
                            )
                        }
                    }
                    match (k.g, k.poisson) {
                        (Some(_), Some(_)) => {
                            return err(key("poisson"), "give G or poisson, not both")
                        }
                        (None, None) => {
                            return err(
                                key("poisson"),
                                "missing field: give the shear modulus G or Poisson's ratio",
                            )
                        }
                        (Some(g), None) => positive(&key("G"), g)?,
                        (None, Some(nu)) => {
                            finite(&key("poisson"), nu)?;
                            if !(nu > -1.0 && nu <= 0.5) {
                                return err(
                                    key("poisson"),
                                    format!("expected a Poisson ratio in (-1, 0.5], got {nu}"),
                                );
                            }
                        }
                    }
                    match &k.section {
                        Some(sec) => validate_section(&key("section"), sec)?,
                        None => {
                            return err(key("section"), "missing field: the cross-section, with E")
                        }
                    }
                }
                (false, false) => {
                    return err(
                        key("B1"),
                        "missing field: give B1, B2 and B3, or E with G or poisson and a section",
                    )
                }
            }
            if let Some(d) = k.density {
                positive(&key("density"), d)?;
                if k.section.is_none() {
                    return err(
                        key("density"),
                        "a density needs a section (mass per length = density x area); or give mass_per_length",
                    );
                }
                if k.mass_per_length.is_some() {
                    return err(
                        key("mass_per_length"),
                        "give density (with the section) or mass_per_length, not both",
                    );
                }
            }
            if let Some(q) = k.mass_per_length {
                positive(&key("mass_per_length"), q)?;
            }
            if let Some(t) = k.thickness {
                positive(&key("thickness"), t)?;
            }
        }
        Model::Sadowsky(r) => {
            positive(&key("B"), r.b)?;
            positive(&key("B2"), r.b2)?;
            finite(&key("zeta"), r.zeta)?;
            if r.zeta < 0.0 {
                return err(key("zeta"), format!("expected zeta >= 0, got {}", r.zeta));
            }
            if r.rest != RestDef::Straight {
                return err(
                    key("rest"),
                    "a Sadowsky ribbon is naturally straight: rest must be \"straight\"",
                );
            }
            if let Some(q) = r.mass_per_length {
                positive(&key("mass_per_length"), q)?;
            }
            if let Some(t) = r.thickness {
                positive(&key("thickness"), t)?;
            }
        }
    }
    Ok(())
}

/// A cross-section at JSON path `at`: positive dimensions, a tube's inner
/// radius in [0, outer).
fn validate_section(at: &str, s: &SectionDef) -> R {
    let key = |k: &str| format!("{at}.{k}");
    match *s {
        SectionDef::Circle { radius } => positive(&key("circle.radius"), radius),
        SectionDef::Tube { outer, inner } => {
            positive(&key("tube.outer"), outer)?;
            finite(&key("tube.inner"), inner)?;
            if !(0.0..outer).contains(&inner) {
                return err(
                    key("tube.inner"),
                    format!("expected 0 <= inner < outer = {outer}, got {inner}"),
                );
            }
            Ok(())
        }
        SectionDef::Ellipse { a1, a2 } => {
            positive(&key("ellipse.a1"), a1)?;
            positive(&key("ellipse.a2"), a2)
        }
        SectionDef::Rectangle { width, thickness } => {
            positive(&key("rectangle.width"), width)?;
            positive(&key("rectangle.thickness"), thickness)
        }
    }
}

/// A circle's or an arc's centre, radius, normal and start direction.
fn plane(key: &str, center: [f64; 3], radius: f64, normal: [f64; 3], start: Option<[f64; 3]>) -> R {
    finite3(&format!("{key}.center"), &center)?;
    positive(&format!("{key}.radius"), radius)?;
    finite3(&format!("{key}.normal"), &normal)?;
    let norm = |v: &[f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if norm(&normal) <= 1e-12 {
        return err(format!("{key}.normal"), "the normal has zero length");
    }
    if let Some(u) = &start {
        finite3(&format!("{key}.start"), u)?;
        let along = (0..3).map(|k| u[k] * normal[k]).sum::<f64>() / (norm(u) * norm(&normal));
        if norm(u) <= 1e-12 || along.abs() > 1.0 - 1e-9 {
            return err(
                format!("{key}.start"),
                "is zero or along the normal: no direction in the plane",
            );
        }
    }
    Ok(())
}

/// A polyline keeps its points: a load or support at arc length s on one
/// must sit on one of them (to 1e-9 L).
fn on_a_point(at: &str, rod: &RodDef, sv: f64, len: f64) -> R {
    let Shape::Polyline(p) = &rod.shape else {
        return Ok(());
    };
    let mut acc = 0.0;
    let mut at_point = sv.abs() <= 1e-9 * len;
    for w in p.windows(2) {
        acc += (0..3)
            .map(|k| (w[1][k] - w[0][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        at_point |= (acc - sv).abs() <= 1e-9 * len;
    }
    if at_point {
        return Ok(());
    }
    err(
        at,
        format!(
            "rod {:?} is a polyline, which keeps its points: use one of their arc lengths, not s = {sv}",
            rod.name
        ),
    )
}

fn mesh_size(at: &str, v: Option<usize>) -> Result<usize, SceneError> {
    match v {
        None => Err(SceneError::new(at, "missing field")),
        Some(0) => Err(SceneError::new(at, "expected at least 1 edge, got 0")),
        Some(n) if n > MAX_EDGES_PER_ROD => Err(SceneError::new(
            at,
            format!("expected at most {MAX_EDGES_PER_ROD}, got {n}"),
        )),
        Some(n) => Ok(n),
    }
}

fn validate_assembly(s: &Scene, a: &Assembly) -> R {
    if s.model.is_none() {
        return err(
            "model",
            "missing field: an assembly's rods take the default `model`",
        );
    }
    if !s.materials.is_empty() {
        return err(
            "materials",
            "named materials are for explicit rods; an assembly takes `model`",
        );
    }
    if a.pairs == 0 || a.pairs > 1000 {
        return err(
            "assembly.pairs",
            format!("expected 1..1000, got {}", a.pairs),
        );
    }
    positive("assembly.turns", a.turns)?;
    positive("assembly.length", a.length)?;
    finite("assembly.height", a.height)?;
    if !(a.height > 0.0 && a.height < a.length) {
        return err(
            "assembly.height",
            format!("expected 0 < h0 < L = {}, got {}", a.length, a.height),
        );
    }
    if a.end_link != EndLink::None && (2.0 * a.turns - (2.0 * a.turns).round()).abs() > 1e-9 {
        return err(
            "assembly.turns",
            format!(
                "linked pair ends need 2n to be an integer, got n = {}",
                a.turns
            ),
        );
    }
    if let Some(only) = &a.only {
        let names: HashSet<String> = (0..a.pairs)
            .flat_map(|i| [format!("R{i}"), format!("L{i}")])
            .collect();
        for (k, n) in only.iter().enumerate() {
            if !names.contains(n) {
                return err(
                    format!("assembly.only[{k}]"),
                    format!(
                        "unknown rod {n:?} (rods are R0..R{p}, L0..L{p})",
                        p = a.pairs - 1
                    ),
                );
            }
        }
    }
    if !s.supports.is_empty() {
        return err(
            "supports",
            "an assembly's supports are set by `boundary`, not `supports`",
        );
    }
    if !s.loads.is_empty() {
        return err(
            "loads",
            "loads are not accepted with an assembly (its height is prescribed)",
        );
    }
    if !s.joints.is_empty() {
        return err(
            "joints",
            "an assembly's joints are placed at every crossing; `joints` is for explicit rods",
        );
    }
    match &s.boundary {
        None => {
            return err(
                "boundary",
                "missing field (an assembly needs {\"case\": 1..4} or {\"xy\", \"rotation\"})",
            )
        }
        Some(Boundary::Case { case }) if !(1..=4).contains(case) => {
            return err("boundary.case", format!("expected 1..4, got {case}"));
        }
        _ => {}
    }
    if s.mesh.edges.is_some() {
        return err(
            "mesh.edges",
            "an assembly is meshed by `edges_between_joints`",
        );
    }
    if s.mesh.edge_length.is_some() {
        return err(
            "mesh.edge_length",
            "an assembly is meshed by `edges_between_joints`",
        );
    }
    mesh_size("mesh.edges_between_joints", s.mesh.edges_between_joints)?;
    let c = &s.continuation;
    match (c.to_height, c.to_strain) {
        (Some(_), Some(_)) => err(
            "continuation",
            "give one of `to_height` and `to_strain`, not both",
        ),
        (None, None) => err("continuation", "missing `to_height` or `to_strain`"),
        (Some(h), None) => {
            finite("continuation.to_height", h)?;
            if h > 0.0 && h < a.length {
                Ok(())
            } else {
                err(
                    "continuation.to_height",
                    format!("expected 0 < h < L = {}, got {h}", a.length),
                )
            }
        }
        (None, Some(e)) => {
            finite("continuation.to_strain", e)?;
            if e <= -1.0 {
                return err(
                    "continuation.to_strain",
                    format!("expected a strain > -1, got {e}"),
                );
            }
            let h = a.height * (1.0 + e);
            if h >= a.length {
                return err(
                    "continuation.to_strain",
                    format!(
                        "the final height h0 (1 + strain) = {h} must be below L = {}",
                        a.length
                    ),
                );
            }
            Ok(())
        }
    }
}

fn validate_rods(s: &Scene, rods: &[RodDef]) -> R {
    if rods.is_empty() {
        return err("rods", "expected at least one rod");
    }
    let mut names = HashSet::new();
    let mut lengths = Vec::new();
    let mut needs_mesh = false;
    for (i, r) in rods.iter().enumerate() {
        let at = format!("rods[{i}]");
        if r.name.is_empty() {
            return err(format!("{at}.name"), "expected a non-empty name");
        }
        if !names.insert(r.name.clone()) {
            return err(
                format!("{at}.name"),
                format!("rod name {:?} is used twice", r.name),
            );
        }
        match &r.material {
            Some(m) if !s.materials.contains_key(m) => {
                return err(
                    format!("{at}.material"),
                    format!(
                        "unknown material {m:?} (materials: {:?})",
                        s.materials.keys().collect::<Vec<_>>()
                    ),
                )
            }
            None if s.model.is_none() => {
                return err(
                    format!("{at}.material"),
                    "missing field: the rod names no material and the scene has no default `model`",
                )
            }
            _ => {}
        }
        let len = match &r.shape {
            Shape::Helix(h) => {
                positive(&format!("{at}.shape.helix.radius"), h.radius)?;
                finite(&format!("{at}.shape.helix.pitch"), h.pitch)?;
                positive(&format!("{at}.shape.helix.turns"), h.turns)?;
                finite(&format!("{at}.shape.helix.phase"), h.phase)?;
                if let Some(b) = &h.base {
                    finite3(&format!("{at}.shape.helix.base"), b)?;
                }
                needs_mesh = true;
                let b = h.pitch / (2.0 * std::f64::consts::PI);
                2.0 * std::f64::consts::PI * h.turns * (h.radius * h.radius + b * b).sqrt()
            }
            Shape::Straight(st) => {
                finite3(&format!("{at}.shape.straight.from"), &st.from)?;
                finite3(&format!("{at}.shape.straight.to"), &st.to)?;
                let l = (0..3)
                    .map(|k| (st.to[k] - st.from[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if l.is_nan() || l <= 0.0 {
                    return err(
                        format!("{at}.shape.straight"),
                        "`from` and `to` coincide: the rod has zero length",
                    );
                }
                needs_mesh = true;
                l
            }
            Shape::Polyline(p) => {
                if p.len() < 2 {
                    return err(
                        format!("{at}.shape.polyline"),
                        format!("expected at least 2 points, got {}", p.len()),
                    );
                }
                if p.len() - 1 > MAX_EDGES_PER_ROD {
                    return err(
                        format!("{at}.shape.polyline"),
                        format!("expected at most {MAX_EDGES_PER_ROD} edges"),
                    );
                }
                let mut l = 0.0;
                for (k, q) in p.iter().enumerate() {
                    finite3(&format!("{at}.shape.polyline[{k}]"), q)?;
                    if k > 0 {
                        let d = (0..3)
                            .map(|j| (q[j] - p[k - 1][j]).powi(2))
                            .sum::<f64>()
                            .sqrt();
                        if d.is_nan() || d <= 0.0 {
                            return err(
                                format!("{at}.shape.polyline[{k}]"),
                                "repeats the previous point (an edge of zero length)",
                            );
                        }
                        l += d;
                    }
                }
                if r.closed {
                    if p.len() < 3 {
                        return err(
                            format!("{at}.shape.polyline"),
                            format!("a closed polyline needs at least 3 points, got {}", p.len()),
                        );
                    }
                    let (a, b) = (p[p.len() - 1], p[0]);
                    let d = (0..3).map(|j| (a[j] - b[j]).powi(2)).sum::<f64>().sqrt();
                    if d.is_nan() || d <= 0.0 {
                        return err(
                            format!("{at}.shape.polyline[{}]", p.len() - 1),
                            "repeats the first point: a closed polyline does not repeat it",
                        );
                    }
                    l += d;
                }
                l
            }
            Shape::Circle(c) => {
                let key = format!("{at}.shape.circle");
                plane(&key, c.center, c.radius, c.normal, c.start)?;
                if !r.closed {
                    return err(
                        format!("{at}.closed"),
                        "a circle is a closed rod: give \"closed\": true (an open one is an `arc`)",
                    );
                }
                needs_mesh = true;
                2.0 * std::f64::consts::PI * c.radius
            }
            Shape::Arc(a) => {
                let key = format!("{at}.shape.arc");
                plane(&key, a.center, a.radius, a.normal, a.start)?;
                finite(&format!("{key}.angle"), a.angle)?;
                if a.angle <= 0.0 || a.angle >= 2.0 * std::f64::consts::PI {
                    return err(
                        format!("{key}.angle"),
                        format!("expected an opening angle in (0, 2 pi), got {} (a whole circle is a `circle`)", a.angle),
                    );
                }
                needs_mesh = true;
                a.radius * a.angle
            }
        };
        if r.closed && !matches!(r.shape, Shape::Circle(_) | Shape::Polyline(_)) {
            return err(
                format!("{at}.closed"),
                "only a circle or a polyline can be closed",
            );
        }
        if let Some(tw) = &r.twist {
            if !r.closed {
                return err(
                    format!("{at}.twist"),
                    "a twist across the seam needs a closed rod (`\"closed\": true`)",
                );
            }
            finite(&format!("{at}.twist"), tw.parts().0)?;
        }
        if let Some(d2) = &r.d2 {
            let Shape::Polyline(p) = &r.shape else {
                return err(
                    format!("{at}.d2"),
                    "only a polyline takes per-edge d2 vectors",
                );
            };
            let n_edges = if r.closed { p.len() } else { p.len() - 1 };
            if d2.len() != n_edges {
                return err(
                    format!("{at}.d2"),
                    format!("expected one vector per edge ({n_edges}), got {}", d2.len()),
                );
            }
            for (k, v) in d2.iter().enumerate() {
                finite3(&format!("{at}.d2[{k}]"), v)?;
                let next = p[(k + 1) % p.len()];
                let e: Vec<f64> = (0..3).map(|j| next[j] - p[k][j]).collect();
                let en = e.iter().map(|x| x * x).sum::<f64>().sqrt();
                let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                let along = (0..3).map(|j| e[j] * v[j]).sum::<f64>() / (en * vn);
                if vn.is_nan() || vn <= 0.0 || along.abs() > 1.0 - 1e-9 {
                    return err(
                        format!("{at}.d2[{k}]"),
                        "is zero or along its edge: no normal direction",
                    );
                }
            }
        }
        if !(len.is_finite() && len > 0.0 && len < 1e100) {
            return err(
                format!("{at}.shape"),
                format!("the rod's length {len:e} is not a finite positive number"),
            );
        }
        lengths.push(len);
    }
    match (s.mesh.edges, s.mesh.edge_length) {
        (Some(_), Some(_)) => {
            return err(
                "mesh.edge_length",
                "give `edges` or `edge_length`, not both",
            )
        }
        (None, Some(h)) => {
            positive("mesh.edge_length", h)?;
            let longest = lengths.iter().fold(0.0f64, |a, &b| a.max(b));
            if longest / h > MAX_EDGES_PER_ROD as f64 {
                return err(
                    "mesh.edge_length",
                    format!(
                        "gives {:.0} edges on the longest rod, more than {MAX_EDGES_PER_ROD}",
                        longest / h
                    ),
                );
            }
        }
        _ if needs_mesh => {
            mesh_size("mesh.edges", s.mesh.edges)?;
        }
        _ => {}
    }
    if s.mesh.edges_between_joints.is_some() {
        return err(
            "mesh.edges_between_joints",
            "explicit rods are meshed by `edges`",
        );
    }
    if s.boundary.is_some() {
        return err(
            "boundary",
            "`boundary` is for assemblies; explicit rods take `supports`",
        );
    }
    let c = &s.continuation;
    if c.to_height.is_some() {
        return err(
            "continuation.to_height",
            "explicit rods are driven by their supports' `move` and `rotate` and by `loads`",
        );
    }
    if c.to_strain.is_some() {
        return err(
            "continuation.to_strain",
            "explicit rods are driven by their supports' `move` and `rotate` and by `loads`",
        );
    }
    let find = |at: String, name: &str| -> Result<usize, SceneError> {
        rods.iter()
            .position(|r| r.name == name)
            .ok_or_else(|| SceneError::new(at, format!("unknown rod {name:?}")))
    };
    let mut ends = HashSet::new();
    let mut interior: Vec<(usize, f64)> = Vec::new();
    for (i, sp) in s.supports.iter().enumerate() {
        let at = format!("supports[{i}]");
        let r = find(format!("{at}.rod"), &sp.rod)?;
        if rods[r].closed && sp.end.is_some() {
            return err(
                format!("{at}.end"),
                format!("rod {:?} is closed and has no ends: give `s`", sp.rod),
            );
        }
        match (sp.end, sp.s) {
            (Some(_), Some(_)) => return err(format!("{at}.s"), "give `end` or `s`, not both"),
            (None, None) => {
                return err(
                    format!("{at}.end"),
                    "missing field: the supported end, or `s`",
                )
            }
            (Some(end), None) => {
                if !ends.insert((r, end)) {
                    return err(
                        format!("{at}.end"),
                        format!("rod {:?} already has a support at this end", sp.rod),
                    );
                }
            }
            (None, Some(sv)) => {
                let len = lengths[r];
                finite(&format!("{at}.s"), sv)?;
                let closed = rods[r].closed;
                if closed && (sv < 0.0 || sv > len * (1.0 + 1e-12)) {
                    return err(
                        format!("{at}.s"),
                        format!("expected an arc length in [0, L] = [0, {len}] of the closed rod, got {sv}"),
                    );
                }
                if !closed && (sv <= 1e-12 * len || sv >= len * (1.0 - 1e-12)) {
                    return err(
                        format!("{at}.s"),
                        format!("expected an interior arc length in (0, L) = (0, {len}), got {sv} (use `end` at an end)"),
                    );
                }
                on_a_point(&format!("{at}.s"), &rods[r], sv, len)?;
                if interior
                    .iter()
                    .any(|&(q, t)| q == r && (t - sv).abs() <= 1e-9 * len)
                {
                    return err(
                        format!("{at}.s"),
                        format!("rod {:?} already has a support at s = {sv}", sp.rod),
                    );
                }
                interior.push((r, sv));
                if sp.rotation == RotationDef::TorsionLocked {
                    return err(
                        format!("{at}.rotation"),
                        "torsion_locked holds a free rod end; inside a rod use \"clamped\", \"about_d2\", {\"about\": [vx, vy, vz]} or \"free\"",
                    );
                }
            }
        }
        if let RotationDef::About(v) = &sp.rotation {
            finite3(&format!("{at}.rotation.about"), v)?;
            if v.iter().map(|c| c * c).sum::<f64>().sqrt() <= 1e-12 {
                return err(
                    format!("{at}.rotation.about"),
                    "the hinge's axis has zero length",
                );
            }
        }
        if matches!(sp.rotation, RotationDef::Free | RotationDef::TorsionLocked)
            && sp.rotate.is_some()
        {
            return err(
                format!("{at}.rotate"),
                "this support holds no frame to turn (rotation \"free\" or \"torsion_locked\")",
            );
        }
        if let Some(m) = &sp.moves {
            finite3(&format!("{at}.move"), m)?;
        }
        if let Some(m) = &sp.rotate {
            finite3(&format!("{at}.rotate"), m)?;
        }
    }
    for (i, ld) in s.loads.iter().enumerate() {
        let at = format!("loads[{i}]");
        if let Some(g) = &ld.gravity {
            if ld.rod.is_some()
                || ld.end.is_some()
                || ld.force.is_some()
                || ld.moment.is_some()
                || ld.distributed.is_some()
            {
                return err(
                    format!("{at}.gravity"),
                    "gravity acts on every rod with a mass: give it alone, as {\"gravity\": [gx, gy, gz]}",
                );
            }
            finite3(&format!("{at}.gravity"), g)?;
            let massive = rods.iter().any(|r| {
                super::material::rod_material(s, r)
                    .mass_per_length
                    .is_some()
            });
            if !massive {
                return err(
                    format!("{at}.gravity"),
                    "no rod's material has a mass: give `mass_per_length`, or `density` with a section",
                );
            }
            continue;
        }
        let Some(rod) = &ld.rod else {
            return err(
                format!("{at}.rod"),
                "missing field: the loaded rod (or `gravity` alone)",
            );
        };
        let r = find(format!("{at}.rod"), rod)?;
        if rods[r].closed && ld.end.is_some() {
            return err(
                format!("{at}.end"),
                format!("rod {rod:?} is closed and has no ends: give `s`"),
            );
        }
        let len = lengths[r];
        let within = |key: &str, v: f64| -> R {
            finite(&format!("{at}.{key}"), v)?;
            if v < 0.0 || v > len * (1.0 + 1e-12) {
                return err(
                    format!("{at}.{key}"),
                    format!("expected an arc length in [0, L] = [0, {len}], got {v}"),
                );
            }
            Ok(())
        };
        let point = ld.force.is_some() || ld.moment.is_some();
        match (&ld.end, point, &ld.distributed) {
            (Some(_), true, None) if ld.s.is_some() => {
                return err(format!("{at}.s"), "give `end` or `s`, not both")
            }
            (_, true, None) => {
                if let Some(f) = &ld.force {
                    finite3(&format!("{at}.force"), f)?;
                }
                if let Some(m) = &ld.moment {
                    finite3(&format!("{at}.moment"), m)?;
                }
                match ld.s {
                    Some(sv) => {
                        within("s", sv)?;
                        on_a_point(&format!("{at}.s"), &rods[r], sv, len)?;
                    }
                    None if ld.end.is_none() => {
                        return err(
                            format!("{at}.end"),
                            "a force or couple needs its place: `end` or `s`",
                        )
                    }
                    None => {}
                }
                for (key, v) in [("from", ld.from), ("to", ld.to)] {
                    if v.is_some() {
                        return err(format!("{at}.{key}"), "`from` and `to` are for a distributed load");
                    }
                }
            }
            (None, false, Some(q)) => {
                finite3(&format!("{at}.distributed"), q)?;
                if ld.s.is_some() {
                    return err(
                        format!("{at}.s"),
                        "a distributed load acts on an interval: give `from` and `to`, not `s`",
                    );
                }
                let a = ld.from.unwrap_or(0.0);
                let b = ld.to.unwrap_or(len);
                if let Some(v) = ld.from {
                    within("from", v)?;
                }
                if let Some(v) = ld.to {
                    within("to", v)?;
                }
                if a >= b {
                    return err(
                        format!("{at}.to"),
                        format!("expected from < to, got from = {a}, to = {b}"),
                    );
                }
            }
            (_, _, Some(_)) => {
                return err(
                    format!("{at}.distributed"),
                    "a distributed load acts on an interval of a rod (`from`, `to`): give it without `end`, `force` and `moment`",
                )
            }
            (None, false, None) => return err(
                format!("{at}.end"),
                "give `end` (or `s`) with `force` and/or `moment`, or `distributed` (per unit length)",
            ),
            (Some(_), false, None) => {
                return err(
                    format!("{at}.force"),
                    "a load at a rod end needs its `force` (or `moment`)",
                )
            }
        }
    }
    for (i, j) in s.joints.iter().enumerate() {
        let at = format!("joints[{i}]");
        if !(2..=MAX_JOINT_RODS).contains(&j.rods.len()) {
            return err(
                format!("{at}.rods"),
                format!(
                    "a joint ties 2 to {MAX_JOINT_RODS} rods, got {}",
                    j.rods.len()
                ),
            );
        }
        if j.s.len() != j.rods.len() {
            return err(
                format!("{at}.s"),
                format!(
                    "expected one arc length per rod ({}), got {}",
                    j.rods.len(),
                    j.s.len()
                ),
            );
        }
        let mut members: Vec<(usize, f64)> = Vec::new();
        for (k, (name, &sv)) in j.rods.iter().zip(&j.s).enumerate() {
            let r = find(format!("{at}.rods[{k}]"), name)?;
            finite(&format!("{at}.s[{k}]"), sv)?;
            let len = lengths[r];
            if sv < 0.0 || sv > len * (1.0 + 1e-12) {
                return err(
                    format!("{at}.s[{k}]"),
                    format!("expected s in [0, L] = [0, {len}], got {sv}"),
                );
            }
            // the same point of a rod twice (a closed rod's s = 0 and s = L too)
            let same = |q: f64| {
                let d = (q - sv).abs();
                d <= 1e-9 * len || (rods[r].closed && (d - len).abs() <= 1e-9 * len)
            };
            if members.iter().any(|&(q, t)| q == r && same(t)) {
                return err(
                    format!("{at}.s[{k}]"),
                    format!("rod {name:?} is already a member at this point: a rod joined to itself needs two different s"),
                );
            }
            members.push((r, sv));
        }
        if let Some(v) = &j.axis {
            finite3(&format!("{at}.axis"), v)?;
            if j.kind != JointKind::Pin {
                return err(format!("{at}.axis"), "only a pin has an axis");
            }
            if v.iter().map(|c| c * c).sum::<f64>().sqrt() <= 1e-12 {
                return err(format!("{at}.axis"), "the pin's axis has zero length");
            }
        }
    }
    Ok(())
}
