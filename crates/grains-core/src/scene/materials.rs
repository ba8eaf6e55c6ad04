//! The `[[material]]` and `[[pair]]` tables: what each material is, and what a pair of them does.

use super::locate::{Ctx, Seg};
use super::particles::{DENSITY_RANGE, MAX_ADHESION, MAX_COEFFICIENT, MAX_ENERGY_DENSITY, MAX_MODULUS, MAX_STIFFNESS};
use super::SceneError;
use crate::contact::{CohesionModel, ContactLaw, NormalModel, TangentialModel};
use serde::Deserialize;

/// `grains help scene`: these tables' keys.
pub(crate) const HELP: &str = r#"[[material]]            one table per material; particles and walls name one (default: the first).
  name*                 –        a unique name.
  density*              kg/m³    ρ (1e-6 to 1e20); mass m = 4/3·π·r³·ρ, inertia I = 2/5·m·r².
  normal_stiffness      N/m      k_n (> 0), alias k_n; required by normal = "linear".
  tangential_stiffness  N/m      k_t (≥ 0, default k_n), alias k_t; the linear tangential spring.
  youngs_modulus        Pa       E (> 0; `inf` makes a rigid wall), alias E; required by "hertz" and
                                 "mindlin": E* = ((1−ν_i²)/E_i + (1−ν_j²)/E_j)⁻¹,
                                 G* = (2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j)⁻¹.
  poisson_ratio         –        ν in [0, 0.5), alias nu; with youngs_modulus.
  restitution*          –        e in [0, 1], alias e; sets the normal and tangential damping
                                 (e = 0: critical damping).
  sliding_friction*     –        μ (≥ 0), alias mu.
  rolling_friction      –        μ_r (≥ 0, default 0), alias mu_r: CDT and EPSD.
  rolling_damping       –        EPSD's rolling damping ratio η*_r (≥ 0, default 0.3).
  cohesion_energy_density J/m³   SJKR's k_c (≥ 0, default 0).
  work_of_adhesion      J/m²     JKR's w (≥ 0, default 0); w = 2γ for two like surfaces of surface
                                 energy γ (EDEM asks for γ).
  fixed                 –        true: every particle of this material has infinite mass and moves only
                                 with the velocity it is given (rough walls, a sphere held still).
                                 Default false.
  Two different materials in contact use the mean of their e, μ, μ_r, η*_r, k_c, w, k_n and k_t,
  unless a [[pair]] table says otherwise.

[[pair]]                the contact of two materials (walls' included), overriding the mean rule.
  materials*            –        two material names, e.g. ["glass", "steel"] (the same name twice for
                                 like contacts).
  restitution           –        e in [0, 1].
  sliding_friction      –        μ (≥ 0).
  rolling_friction      –        μ_r (≥ 0).
  rolling_damping       –        η*_r (≥ 0).
  cohesion_energy_density J/m³   k_c (≥ 0).
  work_of_adhesion      J/m²     w (≥ 0).
"#;

/// A `[[material]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialSpec {
    name: String,
    density: f64,
    #[serde(alias = "k_n", default)]
    normal_stiffness: Option<f64>,
    #[serde(alias = "k_t", default)]
    tangential_stiffness: Option<f64>,
    #[serde(alias = "E", default)]
    youngs_modulus: Option<f64>,
    #[serde(alias = "nu", default)]
    poisson_ratio: Option<f64>,
    #[serde(alias = "e")]
    restitution: f64,
    #[serde(alias = "mu")]
    sliding_friction: f64,
    #[serde(alias = "mu_r", default)]
    rolling_friction: Option<f64>,
    #[serde(default)]
    rolling_damping: Option<f64>,
    #[serde(default)]
    cohesion_energy_density: Option<f64>,
    #[serde(default)]
    work_of_adhesion: Option<f64>,
    #[serde(default)]
    fixed: Option<bool>,
}

/// A `[[pair]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PairSpec {
    materials: Vec<String>,
    #[serde(alias = "e", default)]
    restitution: Option<f64>,
    #[serde(alias = "mu", default)]
    sliding_friction: Option<f64>,
    #[serde(alias = "mu_r", default)]
    rolling_friction: Option<f64>,
    #[serde(default)]
    rolling_damping: Option<f64>,
    #[serde(default)]
    cohesion_energy_density: Option<f64>,
    #[serde(default)]
    work_of_adhesion: Option<f64>,
}

/// A contact material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name used by particles and walls to refer to it.
    pub name: String,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Linear normal spring stiffness k_n, N/m.
    pub normal_stiffness: Option<f64>,
    /// Linear tangential spring stiffness k_t, N/m.
    pub tangential_stiffness: Option<f64>,
    /// Young's modulus E, Pa (infinite: rigid).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio ν, dimensionless.
    pub poisson_ratio: Option<f64>,
    /// Coefficient of restitution e, dimensionless, 0 ≤ e ≤ 1.
    pub restitution: f64,
    /// Sliding (Coulomb) friction coefficient μ, dimensionless, ≥ 0.
    pub sliding_friction: f64,
    /// Rolling friction coefficient μ_r, dimensionless, ≥ 0.
    pub rolling_friction: f64,
    /// EPSD rolling damping ratio η*_r, dimensionless, ≥ 0.
    pub rolling_damping: f64,
    /// SJKR cohesion energy density k_c, J/m³.
    pub cohesion_energy_density: f64,
    /// JKR work of adhesion w, J/m².
    pub work_of_adhesion: f64,
    /// Its particles have infinite mass and move only with their given velocity.
    pub fixed: bool,
}

/// A `[[pair]]` table: values for one pair of materials that replace the mean of the two.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairOverride {
    /// Indices of the two materials in [`super::Scene::materials`].
    pub materials: (usize, usize),
    /// Coefficient of restitution e, dimensionless.
    pub restitution: Option<f64>,
    /// Sliding friction μ, dimensionless.
    pub sliding_friction: Option<f64>,
    /// Rolling friction μ_r, dimensionless.
    pub rolling_friction: Option<f64>,
    /// EPSD rolling damping ratio η*_r, dimensionless.
    pub rolling_damping: Option<f64>,
    /// SJKR cohesion energy density k_c, J/m³.
    pub cohesion_energy_density: Option<f64>,
    /// JKR work of adhesion w, J/m².
    pub work_of_adhesion: Option<f64>,
}

fn restitution(ctx: &Ctx, path: &[Seg], e: f64) -> Result<f64, SceneError> {
    if (0.0..=1.0).contains(&e) {
        Ok(e)
    } else {
        Err(ctx.err(path, format!("restitution must be in [0, 1], got {e}")))
    }
}

/// Check the `[[material]]` tables against the contact law (which moduli it needs).
pub(crate) fn check_materials(
    ctx: &Ctx,
    specs: &[MaterialSpec],
    law: &ContactLaw,
) -> Result<Vec<Material>, SceneError> {
    use Seg::{Index as I, Key as K};
    if specs.is_empty() {
        return Err(ctx.whole("material", "the scene needs at least one [[material]] table"));
    }
    let hertzian = law.normal == NormalModel::Hertz || law.tangential == TangentialModel::Mindlin;
    let mut materials: Vec<Material> = Vec::new();
    for (i, m) in specs.iter().enumerate() {
        let p = |k| [K("material"), I(i), K(k)];
        if materials.iter().any(|x| x.name == m.name) {
            return Err(ctx.err(&p("name"), format!("material name `{}` is used twice", m.name)));
        }
        let k_n = m
            .normal_stiffness
            .map(|v| ctx.positive_at_most(&p("normal_stiffness"), v, MAX_STIFFNESS, "normal_stiffness", "N/m"))
            .transpose()?;
        if law.normal == NormalModel::Linear && k_n.is_none() {
            return Err(ctx.err(
                &[K("material"), I(i)],
                format!(
                    "material `{}` needs normal_stiffness (N/m) for the linear normal law; \
                     to use youngs_modulus and poisson_ratio, set [simulation] normal = \"hertz\"",
                    m.name
                ),
            ));
        }
        let k_t = match m.tangential_stiffness {
            Some(v) => {
                Some(ctx.in_range(&p("tangential_stiffness"), v, 0.0, MAX_STIFFNESS, "tangential_stiffness", "N/m")?)
            }
            None => k_n,
        };
        let youngs = match m.youngs_modulus {
            Some(e) if e > 0.0 && (e <= MAX_MODULUS || e == f64::INFINITY) => Some(e),
            Some(e) if e > MAX_MODULUS && e.is_finite() => {
                return Err(ctx.err(
                    &p("youngs_modulus"),
                    format!(
                        "youngs_modulus = {e:e} Pa is above {MAX_MODULUS:e} Pa, the range grains accepts \
                         (write inf for a rigid material)"
                    ),
                ))
            }
            Some(e) => {
                return Err(
                    ctx.err(&p("youngs_modulus"), format!("youngs_modulus must be > 0 (Pa; inf for rigid), got {e}"))
                )
            }
            None => None,
        };
        let nu = match m.poisson_ratio {
            Some(v) if (0.0..0.5).contains(&v) => Some(v),
            Some(v) => return Err(ctx.err(&p("poisson_ratio"), format!("poisson_ratio must be in [0, 0.5), got {v}"))),
            None => None,
        };
        if youngs.is_some() != nu.is_some() {
            let missing = if youngs.is_some() { "poisson_ratio" } else { "youngs_modulus" };
            return Err(ctx.err(
                &[K("material"), I(i)],
                format!("material `{}` gives one of youngs_modulus and poisson_ratio: it needs {missing} too", m.name),
            ));
        }
        if hertzian && youngs.is_none() {
            return Err(ctx.err(
                &[K("material"), I(i)],
                format!(
                    "material `{}` needs youngs_modulus (Pa) and poisson_ratio for the Hertz–Mindlin law \
                     (normal = \"hertz\" or tangential = \"mindlin\")",
                    m.name
                ),
            ));
        }
        let work_of_adhesion = ctx.in_range(
            &p("work_of_adhesion"),
            m.work_of_adhesion.unwrap_or(0.0),
            0.0,
            MAX_ADHESION,
            "work_of_adhesion",
            "J/m²",
        )?;
        let coefficient = |k: &'static str, v: f64| ctx.in_range(&p(k), v, 0.0, MAX_COEFFICIENT, k, "");
        materials.push(Material {
            name: m.name.clone(),
            density: ctx.in_range(&p("density"), m.density, DENSITY_RANGE.0, DENSITY_RANGE.1, "density", "kg/m³")?,
            normal_stiffness: k_n,
            tangential_stiffness: k_t,
            youngs_modulus: youngs,
            poisson_ratio: nu,
            restitution: restitution(ctx, &p("restitution"), m.restitution)?,
            sliding_friction: coefficient("sliding_friction", m.sliding_friction)?,
            rolling_friction: coefficient("rolling_friction", m.rolling_friction.unwrap_or(0.0))?,
            rolling_damping: coefficient("rolling_damping", m.rolling_damping.unwrap_or(0.3))?,
            cohesion_energy_density: ctx.in_range(
                &p("cohesion_energy_density"),
                m.cohesion_energy_density.unwrap_or(0.0),
                0.0,
                MAX_ENERGY_DENSITY,
                "cohesion_energy_density",
                "J/m³",
            )?,
            work_of_adhesion,
            fixed: m.fixed.unwrap_or(false),
        });
    }
    if law.cohesion == CohesionModel::Jkr && materials.iter().all(|m| m.work_of_adhesion == 0.0) {
        return Err(ctx.err(
            &[K("simulation"), K("cohesion")],
            "cohesion = \"jkr\" but no material gives work_of_adhesion (J/m²)",
        ));
    }
    Ok(materials)
}

/// Check the `[[pair]]` tables.
pub(crate) fn check_pairs(
    ctx: &Ctx,
    specs: &[PairSpec],
    materials: &[Material],
) -> Result<Vec<PairOverride>, SceneError> {
    use Seg::{Index as I, Key as K};
    let mut pairs = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        let p = |k| [K("pair"), I(i), K(k)];
        if s.materials.len() != 2 {
            return Err(ctx.err(
                &p("materials"),
                format!("materials must name exactly two materials, e.g. [\"a\", \"b\"]; got {}", s.materials.len()),
            ));
        }
        let a = ctx.material_index(&p("materials"), &Some(s.materials[0].clone()), materials)?;
        let b = ctx.material_index(&p("materials"), &Some(s.materials[1].clone()), materials)?;
        let nn = |k: &'static str, v: Option<f64>| {
            let hi = match k {
                "cohesion_energy_density" => MAX_ENERGY_DENSITY,
                "work_of_adhesion" => MAX_ADHESION,
                _ => MAX_COEFFICIENT,
            };
            v.map(|x| ctx.in_range(&p(k), x, 0.0, hi, k, "")).transpose()
        };
        pairs.push(PairOverride {
            materials: (a, b),
            restitution: s.restitution.map(|e| restitution(ctx, &p("restitution"), e)).transpose()?,
            sliding_friction: nn("sliding_friction", s.sliding_friction)?,
            rolling_friction: nn("rolling_friction", s.rolling_friction)?,
            rolling_damping: nn("rolling_damping", s.rolling_damping)?,
            cohesion_energy_density: nn("cohesion_energy_density", s.cohesion_energy_density)?,
            work_of_adhesion: nn("work_of_adhesion", s.work_of_adhesion)?,
        });
    }
    Ok(pairs)
}
