//! The `[[particle]]` and `[[lattice]]` tables: the particles a run starts with.

use super::create::{sizes, SizeDist, Tbl};
use super::locate::{Ctx, Seg};
use super::{Material, SceneError, Wall};
use crate::math::V3;
use serde::Deserialize;

/// Largest radius accepted, m.
pub const MAX_RADIUS: f64 = 1e3;
/// Largest coordinate accepted, m (f32 files and squared distances stay finite far beyond it).
pub const MAX_COORD: f64 = 1e9;
/// Largest velocity component accepted, m/s.
pub const MAX_SPEED: f64 = 1e5;
/// Largest angular velocity component accepted, rad/s.
pub const MAX_SPIN: f64 = 1e8;

/// Smallest radius accepted, m (a sphere's mass r³ρ stays a normal number).
pub const MIN_RADIUS: f64 = 1e-9;
/// Largest acceleration component accepted (gravity), m/s².
pub const MAX_ACCEL: f64 = 1e9;
/// Latest time a scene may name (steps × Δt, starts and stops of motions and pours), s.
pub const MAX_TIME: f64 = 1e12;
/// Most steps one run may take.
pub const MAX_STEPS: u64 = 1_000_000_000_000;
/// Density range accepted, kg/m³.
pub const DENSITY_RANGE: (f64, f64) = (1e-6, 1e20);
/// Largest spring stiffness accepted (k_n, k_t), N/m.
pub const MAX_STIFFNESS: f64 = 1e20;
/// Largest finite Young's modulus accepted, Pa (`inf` still means rigid).
pub const MAX_MODULUS: f64 = 1e20;
/// Largest friction coefficient or damping ratio accepted (μ, μ_r, η*_r), dimensionless.
pub const MAX_COEFFICIENT: f64 = 1e6;
/// Largest SJKR cohesion energy density accepted, J/m³.
pub const MAX_ENERGY_DENSITY: f64 = 1e20;
/// Largest JKR work of adhesion accepted, J/m².
pub const MAX_ADHESION: f64 = 1e10;
/// Largest rotation angle accepted (a wall's `rotate`), degrees.
pub const MAX_ANGLE_DEG: f64 = 1e6;
/// Largest pour rate accepted, particles/s (mass rates: kg/s).
pub const MAX_RATE: f64 = 1e12;

/// The most particles one lattice may hold.
pub const MAX_PARTICLES: usize = 50_000_000;

/// Xor-ed into a lattice's seed for the stream its radii are drawn from.
const SIZE_STREAM: u64 = 0x0051_2E57_AB1E;

/// `grains help scene`: these tables' keys.
pub(crate) const HELP: &str = r#"[[particle]]            one particle.
  radius*               m        r (1e-9 to 1e3).
  position*             m        centre.
  velocity              m/s      default [0, 0, 0].
  angular_velocity      rad/s    default [0, 0, 0].
  material              –        material name (default: the first material).
  fixed                 –        true: infinite mass; it moves only with the velocity and angular
                                 velocity it is given, whatever hits it (default false).

[[lattice]]             a simple-cubic lattice of equal spheres filling a box.
  min*, max*            m        corners of the box; particles lie wholly inside it.
  spacing*              m        centre-to-centre distance.
  radius*               m        r (> 0); or
  size                  m        a size distribution (see size): each particle draws its radius;
                                 spacing must be ≥ 2 × the largest radius, and the particles lie
                                 wholly inside the box.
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
    #[serde(default)]
    radius: Option<f64>,
    #[serde(default)]
    size: Option<toml::Value>,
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
    domain: Option<([f64; 3], [f64; 3])>,
) -> Result<ParticleInit, SceneError> {
    use Seg::{Index as I, Key as K};
    let mut parts = ParticleInit::default();
    let mut origin: Vec<Vec<Seg>> = Vec::new();
    for (i, q) in particles.iter().enumerate() {
        let p = |k| [K("particle"), I(i), K(k)];
        parts.radius.push(ctx.radius(&p("radius"), q.radius)?);
        parts.position.push(ctx.within3(&p("position"), q.position, MAX_COORD, "position", "m")?);
        let v = q.velocity.unwrap_or([0.0; 3]);
        parts.velocity.push(ctx.within3(&p("velocity"), v, MAX_SPEED, "velocity", "m/s")?);
        parts.angular_velocity.push(ctx.within3(
            &p("angular_velocity"),
            q.angular_velocity.unwrap_or([0.0; 3]),
            MAX_SPIN,
            "angular_velocity",
            "rad/s",
        )?);
        parts.material.push(ctx.material_index(&p("material"), &q.material, materials)?);
        parts.fixed.push(q.fixed.unwrap_or(false));
        origin.push(vec![K("particle"), I(i)]);
    }
    for (i, l) in lattices.iter().enumerate() {
        let p = |k| [K("lattice"), I(i), K(k)];
        let dist = lattice_size(ctx, i, l)?;
        let radius = dist.max_radius();
        let spacing = ctx.positive(&p("spacing"), l.spacing, "spacing")?;
        if !matches!(dist, SizeDist::Constant(_)) && spacing < 2.0 * radius {
            return Err(ctx.err(
                &p("spacing"),
                format!(
                    "spacing {spacing} is less than the largest diameter {} of the size distribution",
                    2.0 * radius
                ),
            ));
        }
        if !(MIN_RADIUS..=MAX_RADIUS).contains(&radius) {
            let key = if l.size.is_some() { "size" } else { "radius" };
            return Err(ctx.err(&p(key), super::locate::range_message("radius", radius, MIN_RADIUS, MAX_RADIUS, "m")));
        }
        let lo = ctx.within3(&p("min"), l.min, MAX_COORD, "min", "m")?;
        let hi = ctx.within3(&p("max"), l.max, MAX_COORD, "max", "m")?;
        let mat = ctx.material_index(&p("material"), &l.material, materials)?;
        let v0 = ctx.within3(&p("velocity"), l.velocity.unwrap_or([0.0; 3]), MAX_SPEED, "velocity", "m/s")?;
        let amp = ctx.in_range(
            &p("random_velocity"),
            l.random_velocity.unwrap_or(0.0),
            0.0,
            MAX_SPEED,
            "random_velocity",
            "m/s",
        )?;
        let counts = match lattice_counts(lo, hi, radius, spacing) {
            Some(c) => c,
            None => {
                return Err(ctx.err(
                    &p("max"),
                    "the box is narrower than one particle along some axis: max − min must be ≥ 2 × radius",
                ));
            }
        };
        // In floats: a spacing of 1e-300 gives counts far beyond any integer (issue 9, B9).
        let total = counts[0] * counts[1] * counts[2];
        if total.is_nan() || total > MAX_PARTICLES as f64 {
            let shown = if total < 1e15 { format!("{total:.0}") } else { format!("{total:.3e}") };
            return Err(ctx.err(
                &p("spacing"),
                format!("the lattice would hold {shown} particles; at most {MAX_PARTICLES} (make spacing larger or the box smaller)"),
            ));
        }
        // Before a single particle of it is allocated (issue 9, B10).
        super::memory::check(ctx, &p("spacing"), parts.radius.len() as u64 + total as u64)?;
        let counts = counts.map(|c| c as usize);
        let mut rng = crate::math::SplitMix64::new(l.seed.unwrap_or(1));
        // Radii draw from their own stream, so a lattice's velocities do not depend on its size key.
        let mut size_rng = crate::math::SplitMix64::new(l.seed.unwrap_or(1) ^ SIZE_STREAM);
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
                    parts.radius.push(dist.sample(&mut size_rng));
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
    // An empty scene is refused after the [[fill]], [[read]] and [[pour]] tables are seen
    // (create::check_created).
    if let Some(i) = outside_domain(&parts.position, domain, 0) {
        return Err(ctx.err(&origin[i], domain_message(i, parts.position[i], domain)));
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

/// The first particle (from index `from`) whose centre lies outside the domain box (a particle
/// there would be lost at the first step; issue 9, B12).
pub(crate) fn outside_domain(pos: &[[f64; 3]], domain: Option<([f64; 3], [f64; 3])>, from: usize) -> Option<usize> {
    let (lo, hi) = domain?;
    (from..pos.len()).find(|&i| (0..3).any(|k| !(pos[i][k] >= lo[k] && pos[i][k] <= hi[k])))
}

/// What to say about particle `i` at `x` (m) outside `domain`.
pub(crate) fn domain_message(i: usize, x: [f64; 3], domain: Option<([f64; 3], [f64; 3])>) -> String {
    let (lo, hi) = domain.unwrap_or(([0.0; 3], [0.0; 3]));
    format!(
        "particle {i} starts at {x:?} m, outside the domain box {lo:?}..{hi:?} m (simulation.domain_min/domain_max): \
         move it inside or enlarge the box"
    )
}

/// Particles per axis of a lattice of spacing `spacing` whose spheres (radius ≤ `radius`) lie wholly in
/// [lo, hi], as floats (so that a tiny spacing cannot overflow an integer); None when the box is
/// narrower than one sphere.
fn lattice_counts(lo: [f64; 3], hi: [f64; 3], radius: f64, spacing: f64) -> Option<[f64; 3]> {
    let mut counts = [0.0; 3];
    for k in 0..3 {
        let span = hi[k] - lo[k] - 2.0 * radius;
        if span.is_nan() || span < 0.0 {
            return None;
        }
        counts[k] = (span / spacing + 1e-9).floor() + 1.0;
    }
    Some(counts)
}

/// The radii of lattice `i`: its `radius` or its `size`.
fn lattice_size(ctx: &Ctx, i: usize, l: &LatticeSpec) -> Result<SizeDist, SceneError> {
    use Seg::{Index as I, Key as K};
    match (l.radius, &l.size) {
        (Some(r), None) => Ok(SizeDist::Constant(ctx.positive(&[K("lattice"), I(i), K("radius")], r, "radius")?)),
        (None, Some(v)) => {
            let mut t = toml::Table::new();
            t.insert("size".into(), v.clone());
            let tbl = Tbl::new(ctx, &t, vec![K("lattice"), I(i)]);
            Ok(sizes::parse_size(&tbl, "size")?.expect("present"))
        }
        (Some(_), Some(_)) => Err(ctx.err(&[K("lattice"), I(i), K("size")], "give radius or size, not both")),
        (None, None) => Err(ctx.err(&[K("lattice"), I(i)], "[[lattice]] needs `radius` or `size`")),
    }
}

/// The size report of the `[[lattice]]` tables that use `size` (their radii are the ones in `parts`
/// after the `[[particle]]` ones, in table order).
pub(crate) fn lattice_size_report(ctx: &Ctx, parts: &ParticleInit) -> Result<String, SceneError> {
    #[derive(Deserialize)]
    struct Only {
        #[serde(default)]
        particle: Vec<toml::Value>,
        #[serde(default)]
        lattice: Vec<LatticeSpec>,
    }
    let Ok(only) = toml::from_str::<Only>(ctx.text) else { return Ok(String::new()) };
    let mut start = only.particle.len();
    let mut out = String::new();
    for (i, l) in only.lattice.iter().enumerate() {
        let dist = lattice_size(ctx, i, l)?;
        let n = lattice_counts(l.min, l.max, dist.max_radius(), l.spacing)
            .map(|c| (c[0] * c[1] * c[2]) as usize)
            .unwrap_or(0);
        let end = (start + n).min(parts.radius.len());
        if l.size.is_some() {
            out.push_str(&sizes::report(&format!("lattice[{i}]"), &dist, &parts.radius[start..end]));
        }
        start = end;
    }
    Ok(out)
}
