//! The material model of a scene (`model`), as the structure's material and
//! the rods' rest state.

use super::format::{Model, RestDef};
use crate::energy::model::Material;
use crate::structure::build::Rest;

/// The material model of a scene.
pub fn material(m: &Model) -> (Material, Rest) {
    match m {
        Model::Kirchhoff(k) => (
            Material::Kirchhoff {
                b1: k.b1,
                b2: k.b2,
                b3: k.b3,
            },
            match k.rest {
                RestDef::Initial => Rest::Initial,
                RestDef::Straight => Rest::Straight,
            },
        ),
        Model::Sadowsky(r) => (
            Material::Sadowsky {
                b: r.b,
                zeta: r.zeta,
                b2: r.b2,
            },
            Rest::Straight,
        ),
    }
}
