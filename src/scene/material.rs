//! The materials of a scene (`model`, `materials`, `rods[].material`) as the
//! rods' densities, rest states and masses per length. Stiffnesses are given
//! directly (B1, B2, B3) or come from E, G (or Poisson's ratio) and a
//! cross-section (`energy::section`): B1 = E I1, B2 = E I2, B3 = G J; the mass
//! per length is given or is density x area.

use super::format::{Model, RestDef, RodDef, Scene};
use crate::energy::model::Material;
use crate::energy::section::shear_modulus;
use crate::structure::build::Rest;

/// A material of a scene, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    /// The energy density W and its stiffnesses.
    pub material: Material,
    /// Where the rest strains come from.
    pub rest: Rest,
    /// Mass per unit length (for `gravity`), if the material has one.
    pub mass_per_length: Option<f64>,
    /// The thickness of the proximity warning, if the material gives one.
    pub thickness: Option<f64>,
}

/// A validated material definition, resolved (`scene::validate` has checked
/// that it gives B1, B2, B3 or E, G or poisson and a section).
pub fn material(m: &Model) -> Resolved {
    match m {
        Model::Kirchhoff(k) => {
            let props = k.section.as_ref().map(|s| s.properties());
            let (b1, b2, b3) = match (k.b1, k.b2, k.b3, k.e, &props) {
                (Some(b1), Some(b2), Some(b3), _, _) => (b1, b2, b3),
                (_, _, _, Some(e), Some(p)) => {
                    let g =
                        k.g.unwrap_or_else(|| shear_modulus(e, k.poisson.expect("validated")));
                    (e * p.i1, e * p.i2, g * p.j)
                }
                _ => unreachable!("validated: B1, B2, B3 or E and a section"),
            };
            Resolved {
                material: Material::Kirchhoff { b1, b2, b3 },
                rest: match k.rest {
                    RestDef::Initial => Rest::Initial,
                    RestDef::Straight => Rest::Straight,
                },
                mass_per_length: k.mass_per_length.or_else(|| Some(k.density? * props?.area)),
                thickness: k.thickness,
            }
        }
        Model::Sadowsky(r) => Resolved {
            material: Material::Sadowsky {
                b: r.b,
                zeta: r.zeta,
                b2: r.b2,
            },
            rest: Rest::Straight,
            mass_per_length: r.mass_per_length,
            thickness: r.thickness,
        },
    }
}

/// The material of a rod: its named material, else the scene's `model`.
pub fn rod_material(scene: &Scene, rod: &RodDef) -> Resolved {
    match &rod.material {
        Some(name) => material(&scene.materials[name]),
        None => material(scene.model.as_ref().expect("validated: a default model")),
    }
}

/// The scene's default material: `model`, else (every rod naming one) the
/// rods' material with the largest reference stiffness (B1, or B for a
/// ribbon), which then sets `reference_stiffness`.
pub fn default_material(scene: &Scene) -> Resolved {
    if let Some(m) = &scene.model {
        return material(m);
    }
    scene
        .rods
        .iter()
        .flatten()
        .map(|r| rod_material(scene, r))
        .max_by(|a, b| {
            a.material
                .reference_stiffness()
                .total_cmp(&b.material.reference_stiffness())
        })
        .expect("validated: a model, or rods that name materials")
}
