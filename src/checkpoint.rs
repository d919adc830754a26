//! Checkpoints of arc-length paths (`rodnet run --checkpoints K`) and the
//! restart from one (scene `continuation.start_from`).
//!
//! A checkpoint is the whole restartable state of a path at an accepted step,
//! as JSON (floats written in their shortest round-trip form and read back
//! exactly): the configuration (positions, the edges' reference frames and
//! material angles, body frames, pin angles, multipliers, the energy terms'
//! memory, lambda), and what the next arc-length step starts from (the
//! oriented unit tangent, the next step's length, the zero modes held by
//! phase conditions, the count of negative eigenvalues, the arc length run).
//! A restart traces the path on from it with exactly the steps the
//! uninterrupted run takes.
//!
//! Files: DIR/states/step_NNNN.state.json on the primary path,
//! DIR/states/branch_BB_step_NNNN.state.json on branch BB, and
//! DIR/states/critical_NN.state.json at each located critical point (its
//! direction the path's secant across the point, its count unknown: a
//! restart there continues the path through the point).
//!
//! A checkpoint belongs to a structure: it carries a fingerprint of the
//! scene without its `name`, `solver` and the `continuation` keys that do not
//! change the problem (all but `to_strain` and `to_height`), and the sizes of
//! the discrete structure; a restart refuses a checkpoint of another scene.

use crate::continuation::{PathPoint, PathStart};
use crate::evaluation::System;
use crate::scene::{Scene, SceneError};
use crate::solver::arclength::Tangent;
use crate::solver::EquilibriumProblem;
use crate::structure::{State, Structure};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The format tag of a checkpoint file.
pub const FORMAT: &str = "rodnet-checkpoint-1";

/// A checkpoint file's content (module doc).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// [`FORMAT`].
    pub format: String,
    /// The scene's fingerprint (module doc), hexadecimal.
    pub fingerprint: String,
    /// Points, edges, bodies, unknowns and constraints of the discrete structure.
    pub sizes: [usize; 5],
    /// The path: 0 the primary one, else the branch's id.
    pub branch: usize,
    /// The step (1-based on its path); null at a critical point.
    pub step: Option<usize>,
    /// The critical point's id, at a critical point.
    pub critical_point: Option<usize>,
    /// The scaled arc length run on the path to this state.
    pub arclength: f64,
    /// Negative eigenvalues of the reduced Hessian; null at a critical point.
    pub negative_eigenvalues: Option<usize>,
    /// The next step's arc length.
    pub next_step: f64,
    /// The oriented unit tangent: on the KKT unknowns (unknowns, then multipliers).
    pub tangent_z: Vec<f64>,
    /// ... and its lambda component.
    pub tangent_lambda: f64,
    /// The zero modes held by phase conditions on the next step (unknown space).
    pub zero_modes: Vec<Vec<f64>>,
    /// The configuration.
    pub state: StateRecord,
}

/// A [`State`] in plain arrays.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateRecord {
    /// lambda.
    pub lambda: f64,
    /// Point positions.
    pub x: Vec<[f64; 3]>,
    /// Material angles.
    pub theta: Vec<f64>,
    /// Tangents of the reference frames.
    pub t_ref: Vec<[f64; 3]>,
    /// Reference d1 of each edge.
    pub u_ref: Vec<[f64; 3]>,
    /// Body frames, column-major.
    pub body_frames: Vec<[f64; 9]>,
    /// Pin angles.
    pub pin_angles: Vec<f64>,
    /// Constraint multipliers.
    pub multipliers: Vec<f64>,
    /// The energy terms' memory.
    pub term_memory: Vec<Vec<f64>>,
}

fn triple(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

impl StateRecord {
    /// The record of `st`.
    pub fn of(st: &State) -> Self {
        StateRecord {
            lambda: st.lambda,
            x: st.x.iter().map(triple).collect(),
            theta: st.theta.clone(),
            t_ref: st.t_ref.iter().map(triple).collect(),
            u_ref: st.u_ref.iter().map(triple).collect(),
            body_frames: st
                .body_frames
                .iter()
                .map(|f| f.as_slice().try_into().expect("a 3x3 frame"))
                .collect(),
            pin_angles: st.pin_angles.clone(),
            multipliers: st.multipliers.clone(),
            term_memory: st.term_memory.clone(),
        }
    }

    /// The state it records.
    pub fn state(&self) -> State {
        let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
        State {
            lambda: self.lambda,
            x: self.x.iter().map(v).collect(),
            theta: self.theta.clone(),
            t_ref: self.t_ref.iter().map(v).collect(),
            u_ref: self.u_ref.iter().map(v).collect(),
            body_frames: self
                .body_frames
                .iter()
                .map(|f| Matrix3::from_column_slice(f))
                .collect(),
            pin_angles: self.pin_angles.clone(),
            multipliers: self.multipliers.clone(),
            term_memory: self.term_memory.clone(),
        }
    }

    /// The sizes of the arrays match the structure's state.
    fn fits(&self, template: &State) -> bool {
        self.x.len() == template.x.len()
            && self.theta.len() == template.theta.len()
            && self.t_ref.len() == template.t_ref.len()
            && self.u_ref.len() == template.u_ref.len()
            && self.body_frames.len() == template.body_frames.len()
            && self.pin_angles.len() == template.pin_angles.len()
            && self.multipliers.len() == template.multipliers.len()
    }
}

/// The scene's fingerprint (module doc): FNV-1a of its canonical JSON.
pub fn fingerprint(scene: &Scene) -> String {
    let mut v = serde_json::to_value(scene).expect("a scene serializes");
    if let Some(o) = v.as_object_mut() {
        o.remove("name");
        o.remove("solver");
        if let Some(c) = o.get_mut("continuation").and_then(|c| c.as_object_mut()) {
            c.retain(|k, _| k == "to_strain" || k == "to_height");
        }
    }
    let text = v.to_string();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The sizes a checkpoint of the system's structure carries.
pub fn sizes(sys: &System) -> [usize; 5] {
    let s = sys.s;
    [
        s.n_points,
        s.edges.len(),
        s.bodies.len(),
        sys.n_unknowns(),
        sys.n_constraints(),
    ]
}

/// What a checkpoint is written for: a step of a path, or a critical point.
#[derive(Clone, Copy, Debug)]
pub enum Site {
    /// The step (1-based) of the path `branch`.
    Step {
        /// The path.
        branch: usize,
        /// The step.
        step: usize,
    },
    /// The critical point `id` on the path `branch`.
    Critical {
        /// The path.
        branch: usize,
        /// Its id in results.json's `critical_points`.
        id: usize,
    },
}

impl Site {
    /// The file's name in DIR/states/ (module doc).
    pub fn file_name(&self) -> String {
        match *self {
            Site::Step { branch: 0, step } => format!("step_{step:04}.state.json"),
            Site::Step { branch, step } => format!("branch_{branch:02}_step_{step:04}.state.json"),
            Site::Critical { id, .. } => format!("critical_{id:02}.state.json"),
        }
    }
}

impl Checkpoint {
    /// The checkpoint of `st` with the path's `next` point, at `site`, for a
    /// structure of [`sizes`] `sizes` built from `scene`.
    pub fn new(
        sizes: [usize; 5],
        scene: &Scene,
        site: Site,
        st: &State,
        next: &PathPoint,
        arclength: f64,
        negative_eigenvalues: Option<usize>,
    ) -> Self {
        let (branch, step, critical_point) = match site {
            Site::Step { branch, step } => (branch, Some(step), None),
            Site::Critical { branch, id } => (branch, None, Some(id)),
        };
        Checkpoint {
            format: FORMAT.into(),
            fingerprint: fingerprint(scene),
            sizes,
            branch,
            step,
            critical_point,
            arclength,
            negative_eigenvalues,
            next_step: next.next_step,
            tangent_z: next.tangent.z.clone(),
            tangent_lambda: next.tangent.lambda,
            zero_modes: next.zero.modes().to_vec(),
            state: StateRecord::of(st),
        }
    }

    /// Write it as DIR/states/NAME (module doc).
    pub fn write(&self, dir: &Path, site: Site) -> std::io::Result<()> {
        let d = dir.join("states");
        std::fs::create_dir_all(&d)?;
        let text = serde_json::to_string(self).map_err(std::io::Error::other)?;
        let path = d.join(site.file_name());
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, text)?;
        std::fs::rename(tmp, path)
    }

    /// Read the checkpoint the scene's `start_from` names, and check that it
    /// belongs to `scene` and its structure `s` (errors at
    /// `continuation.start_from.state` or `.results`).
    pub fn read_for(
        scene: &Scene,
        s: &Structure,
        template: &State,
    ) -> Result<Option<Self>, SceneError> {
        let Some(from) = &scene.continuation.start_from else {
            return Ok(None);
        };
        let (path, at) = match (&from.state, &from.results) {
            (Some(p), _) => (PathBuf::from(p), "continuation.start_from.state"),
            (None, Some(r)) => {
                let site = Site::Step {
                    branch: from.branch.unwrap_or(0).max(0) as usize,
                    step: from.step.unwrap_or(1).max(1) as usize,
                };
                let dir = Path::new(r).parent().unwrap_or(Path::new("."));
                (
                    dir.join("states").join(site.file_name()),
                    "continuation.start_from.results",
                )
            }
            (None, None) => {
                return Err(SceneError::new(
                    "continuation.start_from",
                    "no checkpoint named",
                ))
            }
        };
        let bad = |msg: String| SceneError::new(at, format!("{}: {msg}", path.display()));
        let text = std::fs::read_to_string(&path).map_err(|e| {
            bad(format!(
                "cannot read the checkpoint ({e}); checkpoints are written by `rodnet run --checkpoints K`"
            ))
        })?;
        let c: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a rodnet checkpoint: {e}")))?;
        if c.format != FORMAT {
            return Err(bad(format!("format `{}`, expected `{FORMAT}`", c.format)));
        }
        let own = fingerprint(scene);
        if c.fingerprint != own {
            return Err(bad(format!(
                "a checkpoint of another scene (fingerprint {} against this scene's {own}: the structure, supports, loads or model differ)",
                c.fingerprint
            )));
        }
        let counts = [s.n_points, s.edges.len(), s.bodies.len()];
        if c.sizes[..3] != counts || !c.state.fits(template) {
            return Err(bad(format!(
                "sizes {:?} do not match this structure's {counts:?}",
                &c.sizes[..3]
            )));
        }
        Ok(Some(c))
    }

    /// Where the restarted path starts; None if the sizes do not match `sys`.
    pub fn start(&self, sys: &System) -> Option<PathStart> {
        if self.sizes != sizes(sys)
            || self.tangent_z.len() != sys.n_unknowns() + sys.n_constraints()
        {
            return None;
        }
        let zero = crate::continuation::zero_modes::ZeroModes::new(sys, self.zero_modes.clone());
        Some(PathStart {
            state: self.state.state(),
            tangent: Tangent {
                z: self.tangent_z.clone(),
                lambda: self.tangent_lambda,
            },
            ds: self.next_step,
            zero,
            count: self.negative_eigenvalues,
            arclength: self.arclength,
            // a restarted branch no longer knows its bifurcation point
            closes: false,
            ends_at: Vec::new(),
        })
    }
}
