//! results.json: the record of a continuation (its fields: README, "Outputs"), rewritten
//! atomically (temporary file + rename) after every accepted step.

use crate::continuation::{LeftSaddle, StepRecord};
use crate::energy::model::Material;
use crate::response::{self, Reaction};
use crate::scene::Scene;
use crate::structure::{State, Structure};
use serde::Serialize;
use std::path::Path;

#[derive(Clone, Debug, Serialize)]
pub struct Results {
    pub status: &'static str,
    pub failure: Option<String>,
    pub scene: Scene,
    pub rod_count: usize,
    pub length: f64,
    pub reference_stiffness: f64,
    pub steps: Vec<StepOut>,
    #[serde(rename = "final")]
    pub final_state: FinalOut,
    /// Solver statistics of the run (symbolic and numeric factorizations, wall time).
    pub statistics: Statistics,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Statistics {
    pub symbolic_factorizations: usize,
    pub numeric_factorizations: usize,
    pub unknowns: usize,
    pub constraints: usize,
    pub seconds: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct StepOut {
    pub lambda: f64,
    pub height: Option<f64>,
    pub strain: Option<f64>,
    pub force: Option<f64>,
    pub force_hat: Option<f64>,
    /// `--richardson`: F_2m + (F_2m - F_m)/3 from this mesh and the doubled one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_extrapolated: Option<f64>,
    /// `--richardson`: estimated error of `force`, |force_extrapolated - force|.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_error_estimate: Option<f64>,
    pub energy: f64,
    pub iterations: usize,
    pub residual: f64,
    /// Estimated round-off floor of the scaled residual when Newton stopped on it (else null).
    pub residual_floor: Option<f64>,
    pub constraint_violation: f64,
    pub negative_eigenvalues: usize,
    pub zero_eigenvalues: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_eigenvalue: Option<f64>,
    pub reactions: Vec<Reaction>,
    /// Per rod: the internal force in its last cell.
    pub end_force: Vec<NamedVector>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub left_saddle: Option<LeftSaddle>,
    /// Sadowsky scenes: kappa1 and Omega (times L) at the joints of rod R0 (Fig. 12).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_curvatures: Option<JointCurvatures>,
    pub seconds: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct JointCurvatures {
    pub rod: String,
    pub s: Vec<f64>,
    pub kappa1_hat: Vec<f64>,
    pub omega_hat: Vec<f64>,
}

/// The joint curvatures of rod R0 (else the first rod), for Sadowsky ribbons.
fn joint_curvatures(s: &Structure, st: &State) -> Option<JointCurvatures> {
    if !matches!(s.material, Material::Sadowsky { .. }) || s.rods.is_empty() {
        return None;
    }
    let r = s.rods.iter().position(|r| r.name == "R0").unwrap_or(0);
    let l = s.reference_length;
    let js = response::joint_strains(s, st, r);
    Some(JointCurvatures {
        rod: s.rods[r].name.clone(),
        s: js.iter().map(|x| x.0).collect(),
        kappa1_hat: js.iter().map(|x| l * x.1).collect(),
        omega_hat: js.iter().map(|x| l * x.2).collect(),
    })
}

#[derive(Clone, Debug, Serialize)]
pub struct NamedVector {
    pub rod: String,
    pub force: [f64; 3],
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct FinalOut {
    pub rods: Vec<RodOut>,
    pub joints: Vec<serde_json::Value>,
}

#[derive(Clone, Debug, Serialize)]
pub struct RodOut {
    pub name: String,
    pub s: Vec<f64>,
    pub positions: Vec<[f64; 3]>,
    pub s_curv: Vec<f64>,
    pub kappa1: Vec<f64>,
    pub kappa2: Vec<f64>,
    pub omega: Vec<f64>,
    /// Internal moments M_i = dW/dkappa_i at the samples, in the material frame
    /// (M1 about d1, M2 about d2, M3 the twisting moment).
    pub m1: Vec<f64>,
    pub m2: Vec<f64>,
    pub m3: Vec<f64>,
    pub end_force: [f64; 3],
}

impl Results {
    /// The error measure of a force curve against a closed form F^(h^):
    /// max over the steps |force_hat - exact| / max |exact| (or / `norm` where
    /// the exact force vanishes), h^ = height/L. Steps without a height are skipped.
    pub fn max_force_error(&self, exact: impl Fn(f64) -> f64, norm: Option<f64>) -> f64 {
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for s in &self.steps {
            if let (Some(h), Some(f)) = (s.height, s.force_hat) {
                let e = exact(h / self.length);
                num = num.max((f - e).abs());
                den = den.max(e.abs());
            }
        }
        num / norm.unwrap_or(den)
    }
}

/// How the continuation parameter maps to a height (assemblies) or not (explicit rods).
#[derive(Clone, Copy, Debug)]
pub enum Drive {
    Rods,
    Height { h0: f64, h1: f64 },
}

/// One step's output record.
pub fn step_out(s: &Structure, st: &State, drive: Drive, rec: &StepRecord) -> StepOut {
    let (height, strain) = match drive {
        Drive::Rods => (None, None),
        Drive::Height { h0, h1 } => {
            let h = h0 + rec.lambda * (h1 - h0);
            (Some(h), Some(h / h0 - 1.0))
        }
    };
    let l = s.reference_length;
    // assemblies: F = dE/dh, the e3 reaction summed over the top ends
    let force = match drive {
        Drive::Rods => rec.force,
        Drive::Height { .. } => Some(
            rec.reactions
                .iter()
                .filter(|r| r.end == "end")
                .map(|r| r.force[2])
                .sum(),
        ),
    };
    StepOut {
        lambda: rec.lambda,
        height,
        strain,
        force,
        force_hat: force.map(|f| l * l * f / (s.rods.len() as f64 * s.reference_stiffness)),
        force_extrapolated: None,
        force_error_estimate: None,
        energy: rec.energy,
        iterations: rec.iterations,
        residual: rec.residual,
        residual_floor: rec.residual_floor,
        constraint_violation: rec.constraint_violation,
        negative_eigenvalues: rec.negative_eigenvalues,
        zero_eigenvalues: rec.zero_eigenvalues,
        min_eigenvalue: rec.min_eigenvalue,
        reactions: rec.reactions.clone(),
        end_force: s
            .rods
            .iter()
            .zip(&rec.end_forces)
            .map(|(r, f)| NamedVector {
                rod: r.name.clone(),
                force: *f,
            })
            .collect(),
        left_saddle: rec.left_saddle.clone(),
        joint_curvatures: joint_curvatures(s, st),
        seconds: rec.seconds,
    }
}

/// The configuration and strains of every rod in a state.
pub fn final_out(
    s: &Structure,
    st: &State,
    end_forces: &[[f64; 3]],
    joint_reactions: &[[[f64; 6]; 2]],
) -> FinalOut {
    let rods = s
        .rods
        .iter()
        .enumerate()
        .map(|(r, rod)| {
            let strains = response::rod_strains(s, st, r);
            let rest: Vec<[f64; 3]> = s
                .stencils
                .iter()
                .filter(|x| x.rod == r)
                .map(|x| x.rest)
                .collect();
            let moments: Vec<[f64; 3]> = strains
                .iter()
                .zip(&rest)
                .map(|(x, r0)| s.material.moments(x.1, r0))
                .collect();
            RodOut {
                name: rod.name.clone(),
                s: rod.s_nodes.clone(),
                positions: rod
                    .points
                    .iter()
                    .map(|&p| [st.x[p][0], st.x[p][1], st.x[p][2]])
                    .collect(),
                s_curv: strains.iter().map(|x| x.0).collect(),
                kappa1: strains.iter().map(|x| x.1[0]).collect(),
                kappa2: strains.iter().map(|x| x.1[1]).collect(),
                omega: strains.iter().map(|x| x.1[2]).collect(),
                m1: moments.iter().map(|m| m[0]).collect(),
                m2: moments.iter().map(|m| m[1]).collect(),
                m3: moments.iter().map(|m| m[2]).collect(),
                end_force: end_forces.get(r).copied().unwrap_or([0.0; 3]),
            }
        })
        .collect();
    let joints = s
        .joints
        .iter()
        .zip(joint_reactions)
        .map(|(j, re)| {
            let names = [s.rods[j.rods[0]].name.clone(), s.rods[j.rods[1]].name.clone()];
            let vec3 = |v: &[f64]| serde_json::json!([v[0], v[1], v[2]]);
            let mut force_on = serde_json::Map::new();
            let mut moment_on = serde_json::Map::new();
            for k in 0..2 {
                force_on.insert(names[k].clone(), vec3(&re[k][0..3]));
                moment_on.insert(names[k].clone(), vec3(&re[k][3..6]));
            }
            serde_json::json!({"rods": names, "s": j.s, "force_on": force_on, "moment_on": moment_on})
        })
        .collect();
    FinalOut { rods, joints }
}

/// Write `value` as JSON to `path` atomically: a temporary file in the same
/// directory, flushed, then renamed over the target.
pub fn write_atomic<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    write_text_atomic(path, &[&text])
}

/// Write the concatenated `parts` and a final newline to `path` atomically.
fn write_text_atomic(path: &Path, parts: &[&str]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("results.json")
    ));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        for p in parts {
            f.write_all(p.as_bytes())?;
        }
        f.write_all(b"\n")?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// results.json of a run in progress, rewritten after every step at a cost that
/// does not grow with the steps already written: each step is serialized once,
/// when it first appears, and the file is assembled from those pieces and the
/// rest of [`Results`] (the same text as [`write_atomic`] of the whole).
/// Steps already written must not change afterwards.
pub struct ResultsFile {
    path: std::path::PathBuf,
    /// The steps serialized so far, each as it stands in the "steps" array
    /// (pretty-printed, indented to depth 2), with the separating commas.
    steps: String,
    written: usize,
}

/// The top-level "steps" entry of pretty-printed [`Results`] with no steps: top-level
/// keys are indented by two spaces, nested ones by four or more, and JSON strings
/// hold no raw newline, so this text occurs once.
const EMPTY_STEPS: &str = "\n  \"steps\": [],";

impl ResultsFile {
    pub fn new(path: std::path::PathBuf) -> Self {
        ResultsFile {
            path,
            steps: String::new(),
            written: 0,
        }
    }

    pub fn write(&mut self, results: &mut Results) -> std::io::Result<()> {
        for step in &results.steps[self.written.min(results.steps.len())..] {
            let text = serde_json::to_string_pretty(step).map_err(std::io::Error::other)?;
            self.steps.push_str(if self.written == 0 {
                "\n    "
            } else {
                ",\n    "
            });
            self.steps.push_str(&text.replace('\n', "\n    "));
            self.written += 1;
        }
        if self.written != results.steps.len() {
            return Err(std::io::Error::other("a written step was removed"));
        }
        let steps = std::mem::take(&mut results.steps);
        let head = serde_json::to_string_pretty(&*results);
        results.steps = steps;
        let head = head.map_err(std::io::Error::other)?;
        let at = head
            .find(EMPTY_STEPS)
            .ok_or_else(|| std::io::Error::other("no steps entry in results"))?;
        let split = at + EMPTY_STEPS.len() - 2;
        if self.written == 0 {
            write_text_atomic(&self.path, &[&head])
        } else {
            write_text_atomic(
                &self.path,
                &[&head[..split], &self.steps, "\n  ", &head[split..]],
            )
        }
    }
}
