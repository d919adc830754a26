//! The measure of a diagram (scene `continuation.measure`): one displacement
//! component of the point at arc length s of a rod, u_k(s) = x_k(s) - x0_k(s),
//! x(s) interpolated linearly between the rod's nodes and x0 the initial state's.

use crate::scene::format::{ComponentDef, MeasureDef};
use crate::scene::SceneError;
use crate::structure::{State, Structure};

/// A measure resolved on the discrete structure.
#[derive(Clone, Debug, PartialEq)]
pub struct Measure {
    /// The two nodes (point indices) around s and the weight of the second.
    nodes: (usize, usize, f64),
    /// The world component (0, 1, 2).
    component: usize,
    /// The component's initial value x0_k(s).
    initial: f64,
}

impl Measure {
    /// Resolve `def` on `s` with the initial state `x0`: the rod by name, s in [0, length].
    pub fn new(def: &MeasureDef, s: &Structure, x0: &State) -> Result<Self, SceneError> {
        let Some(rod) = s.rods.iter().find(|r| r.name == def.rod) else {
            let names: Vec<&str> = s.rods.iter().map(|r| r.name.as_str()).collect();
            return Err(SceneError::new(
                "continuation.measure.rod",
                format!("no rod named {:?} (rods: {})", def.rod, names.join(", ")),
            ));
        };
        let len = rod.length;
        if !(def.s >= 0.0 && def.s <= len * (1.0 + 1e-12)) {
            return Err(SceneError::new(
                "continuation.measure.s",
                format!(
                    "expected an arc length in [0, L] = [0, {len}] of rod {:?}, got {}",
                    def.rod, def.s
                ),
            ));
        }
        let k = rod
            .s_nodes
            .windows(2)
            .position(|w| def.s <= w[1])
            .unwrap_or(rod.s_nodes.len() - 2);
        let (s0, s1) = (rod.s_nodes[k], rod.s_nodes[k + 1]);
        let t = ((def.s - s0) / (s1 - s0)).clamp(0.0, 1.0);
        let component = match def.component {
            ComponentDef::X => 0,
            ComponentDef::Y => 1,
            ComponentDef::Z => 2,
        };
        let mut m = Measure {
            nodes: (rod.points[k], rod.points[k + 1], t),
            component,
            initial: 0.0,
        };
        m.initial = m.position(x0);
        Ok(m)
    }

    /// The interpolated component x_k(s) in `st`.
    fn position(&self, st: &State) -> f64 {
        let (a, b, t) = self.nodes;
        (1.0 - t) * st.x[a][self.component] + t * st.x[b][self.component]
    }

    /// The displacement component u_k(s) in `st`.
    pub fn value(&self, st: &State) -> f64 {
        self.position(st) - self.initial
    }
}
