//! The `[[particle]]` and `[[lattice]]` tables: the particles a run starts with.

use super::locate::{Ctx, Seg};
use super::{Material, SceneError, Wall};
use crate::math::V3;
use serde::Deserialize;

/// `grains help scene`: these tables' keys.
pub(crate) const HELP: &str = r#"[[particle]]            one particle.
  radius*               m        r (> 0).
  position*             m        centre.
  velocity              m/s      default [0, 0, 0].
  angular_velocity      rad/s    default [0, 0, 0].
  material              –        material name (default: the first material).
  fixed                 –        true: infinite mass; it moves only with the velocity and angular
                                 velocity it is given, whatever hits it (default false).

[[lattice]]             a simple-cubic lattice of equal spheres filling a box.
  min*, max*            m        corners of the box; particles lie wholly inside it.
  spacing*              m        centre-to-centre distance.
  radius*               m        r (> 0).
  material              –        material name (default: the first material).
  velocity              m/s      velocity of every particle, default [0, 0, 0].
  random_velocity       m/s      adds U(−a, a) to each velocity component, default 0.
  seed                  –        random seed (default 1); the same seed gives the same particles.
"#;

/// A `[[particle]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ParticleSpec {
    radius: f64,
    position: [f64; 3],
    #[serde(default)]
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    angular_velocity: Option<[f64; 3]>,
    #[serde(default)]
    material: Option<String>,
    #[serde(default)]
    fixed: Option<bool>,
}

/// A `[[lattice]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LatticeSpec {
    min: [f64; 3],
    max: [f64; 3],
    spacing: f64,
    radius: f64,
    #[serde(default)]
    material: Option<String>,
    #[serde(default)]
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    random_velocity: Option<f64>,
    #[serde(default)]
    seed: Option<u64>,
}

/// Initial particle state, structure-of-arrays.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleInit {
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Centre position, m.
    pub position: Vec<[f64; 3]>,
    /// Velocity, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec<[f64; 3]>,
    /// Index into [`super::Scene::materials`].
    pub material: Vec<usize>,
    /// Infinite mass: moves only with its given velocity (or its material is `fixed`).
    pub fixed: Vec<bool>,
}

/// Check the particle tables, build the particles and refuse initial overlaps beyond
/// `max_initial_overlap` × radius.
pub(crate) fn check(
    ctx: &Ctx,
    particles: &[ParticleSpec],
    lattices: &[LatticeSpec],
    materials: &[Material],
    walls: &[Wall],
    max_initial_overlap: f64,
) -> Result<ParticleInit, SceneError> {
    use Seg::{Index as I, Key as K};
    let mut parts = ParticleInit::default();
    let mut origin: Vec<Vec<Seg>> = Vec::new();
    for (i, q) in particles.iter().enumerate() {
        let p = |k| [K("particle"), I(i), K(k)];
        parts.radius.push(ctx.positive(&p("radius"), q.radius, "radius")?);
        parts.position.push(ctx.finite3(&p("position"), q.position, "position")?);
        parts.velocity.push(ctx.finite3(&p("velocity"), q.velocity.unwrap_or([0.0; 3]), "velocity")?);
        parts.angular_velocity.push(ctx.finite3(
            &p("angular_velocity"),
            q.angular_velocity.unwrap_or([0.0; 3]),
            "angular_velocity",
        )?);
        parts.material.push(ctx.material_index(&p("material"), &q.material, materials)?);
        parts.fixed.push(q.fixed.unwrap_or(false));
        origin.push(vec![K("particle"), I(i)]);
    }
    for (i, l) in lattices.iter().enumerate() {
        let p = |k| [K("lattice"), I(i), K(k)];
        let radius = ctx.positive(&p("radius"), l.radius, "radius")?;
        let spacing = ctx.positive(&p("spacing"), l.spacing, "spacing")?;
        let lo = ctx.finite3(&p("min"), l.min, "min")?;
        let hi = ctx.finite3(&p("max"), l.max, "max")?;
        let mat = ctx.material_index(&p("material"), &l.material, materials)?;
        let v0 = ctx.finite3(&p("velocity"), l.velocity.unwrap_or([0.0; 3]), "velocity")?;
        let amp = ctx.non_negative(&p("random_velocity"), l.random_velocity.unwrap_or(0.0), "random_velocity")?;
        let mut counts = [0usize; 3];
        for k in 0..3 {
            let span = hi[k] - lo[k] - 2.0 * radius;
            if span < 0.0 {
                return Err(ctx.err(
                    &p("max"),
                    format!("the box is narrower than one particle along axis {k}: max − min must be ≥ 2 × radius"),
                ));
            }
            counts[k] = (span / spacing + 1e-9).floor() as usize + 1;
        }
        let total = counts[0].saturating_mul(counts[1]).saturating_mul(counts[2]);
        if total > 50_000_000 {
            return Err(ctx.err(&p("spacing"), format!("the lattice would hold {total} particles; at most 50,000,000")));
        }
        let mut rng = crate::math::SplitMix64::new(l.seed.unwrap_or(1));
        for iz in 0..counts[2] {
            for iy in 0..counts[1] {
                for ix in 0..counts[0] {
                    let c = [ix as f64, iy as f64, iz as f64];
                    let pos = [
                        lo[0] + radius + c[0] * spacing,
                        lo[1] + radius + c[1] * spacing,
                        lo[2] + radius + c[2] * spacing,
                    ];
                    let mut v = v0;
                    if amp > 0.0 {
                        for vk in v.iter_mut() {
                            *vk += amp * (2.0 * rng.next_f64() - 1.0);
                        }
                    }
                    parts.radius.push(radius);
                    parts.position.push(pos);
                    parts.velocity.push(v);
                    parts.angular_velocity.push([0.0; 3]);
                    parts.material.push(mat);
                    parts.fixed.push(false);
                    origin.push(vec![K("lattice"), I(i)]);
                }
            }
        }
    }
    if parts.radius.is_empty() {
        return Err(ctx.whole("particle", "the scene has no particles: add [[particle]] or [[lattice]] tables"));
    }
    // Initial overlaps with walls and between particles.
    for (i, (&r, x)) in parts.radius.iter().zip(&parts.position).enumerate() {
        for w in walls {
            let Some(d) = w.gap_at_start(*x, r) else { continue };
            if r - d > max_initial_overlap * r {
                return Err(ctx.err(
                    &origin[i],
                    format!(
                    "particle {i} at {x:?} overlaps wall `{}` by {:.3e} m, more than max_initial_overlap = {} × radius",
                    w.name, r - d, max_initial_overlap
                ),
                ));
            }
        }
    }
    let pos: Vec<V3> = parts.position.iter().map(|x| V3::from_array(*x)).collect();
    if let Some((a, b)) = crate::neighbour::first_overlap(&pos, &parts.radius, max_initial_overlap) {
        let d = pos[a].distance(pos[b]);
        return Err(ctx.err(
            &origin[b],
            format!(
                "particles {a} and {b} start overlapping by {:.3e} m, more than max_initial_overlap = {} × radius",
                parts.radius[a] + parts.radius[b] - d,
                max_initial_overlap
            ),
        ));
    }
    Ok(parts)
}
