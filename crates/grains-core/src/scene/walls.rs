//! The `[[wall]]` table: infinite planes.

use super::locate::{Ctx, Seg};
use super::{Material, SceneError};
use serde::Deserialize;

/// `grains help scene`: this table's keys.
pub(crate) const HELP: &str = r#"[[wall]]                an infinite plane.
  name                  –        name used in messages (default wallN).
  point*                m        a point on the plane.
  normal*               –        normal pointing to the side the particles are on (normalised).
  material              –        material name (default: the first material); a wall may have a
                                 material of its own (`youngs_modulus = inf` for a rigid one).
"#;

/// A `[[wall]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WallSpec {
    #[serde(default)]
    name: Option<String>,
    point: [f64; 3],
    normal: [f64; 3],
    #[serde(default)]
    material: Option<String>,
}

/// An infinite plane wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name for messages and output.
    pub name: String,
    /// A point on the plane, m.
    pub point: [f64; 3],
    /// Unit normal, pointing to the side the particles are on.
    pub normal: [f64; 3],
    /// Index into [`super::Scene::materials`].
    pub material: usize,
}

/// Check the `[[wall]]` tables.
pub(crate) fn check(ctx: &Ctx, specs: &[WallSpec], materials: &[Material]) -> Result<Vec<Wall>, SceneError> {
    use Seg::{Index as I, Key as K};
    let mut walls = Vec::new();
    for (i, w) in specs.iter().enumerate() {
        let p = |k| [K("wall"), I(i), K(k)];
        let point = ctx.finite3(&p("point"), w.point, "point")?;
        let n = ctx.finite3(&p("normal"), w.normal, "normal")?;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len <= 0.0 {
            return Err(ctx.err(&p("normal"), "normal must not be the zero vector"));
        }
        walls.push(Wall {
            name: w.name.clone().unwrap_or_else(|| format!("wall{i}")),
            point,
            normal: [n[0] / len, n[1] / len, n[2] / len],
            material: ctx.material_index(&p("material"), &w.material, materials)?,
        });
    }
    Ok(walls)
}
