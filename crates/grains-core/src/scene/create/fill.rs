//! `[[fill]]`: random sequential addition (RSA) of particles into a region.
//!
//! Each particle in turn gets uniformly random centres (wholly inside the region) until one overlaps no
//! particle placed before it — lists, lattices, reads, earlier fills and this fill's — and no wall. A
//! hashed cell grid keeps each test O(1), so a fill is O(N). Polydisperse fills place the largest radii
//! first (the radii are drawn first, then sorted), which lets the small ones fill the gaps.

use super::keys::Tbl;
use super::region::{wall_gap, Obstacles, Region};
use super::sizes;
use crate::geometry::Scratch;
use crate::math::{SplitMix64, V3};
use crate::scene::{Material, ParticleInit, SceneError, Wall};

/// Largest solid fraction a fill accepts: RSA of spheres jams at about 0.38, and gets very slow above 0.3.
pub const MAX_FILL_FRACTION: f64 = 0.35;

/// Most particles one fill may create.
const MAX_COUNT: u64 = 50_000_000;

/// Check one `[[fill]]` table and add its particles; returns its report block.
pub(crate) fn fill(
    t: &Tbl,
    label: &str,
    materials: &[Material],
    walls: &[Wall],
    parts: &mut ParticleInit,
) -> Result<String, SceneError> {
    t.allow(&["region", "count", "solid_fraction", "size", "material", "velocity", "seed"], "[[fill]]")?;
    let region = Region::parse(
        &t.sub("region")?.ok_or_else(|| t.err("", "[[fill]] needs `region = { shape = ..., ... }`"))?,
        true,
    )?;
    let dist =
        sizes::parse_size(t, "size")?.ok_or_else(|| t.err("", "[[fill]] needs `size` (a radius or a distribution)"))?;
    let name = t.string("material")?.map(str::to_string);
    let material = t.ctx.material_index(&t.at("material"), &name, materials)?;
    let velocity = t.vec3_within("velocity", crate::scene::particles::MAX_SPEED, "m/s")?.unwrap_or([0.0; 3]);
    let seed = t.uint("seed")?.unwrap_or(1);
    let r_max = dist.max_radius();
    if !region.fits(r_max) {
        return Err(t.err("region", format!("the region is too small for a particle of radius {r_max:.4e} m")));
    }
    let volume = region.volume();
    let mut rng = SplitMix64::new(seed);
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let mut radii: Vec<f64> = match (t.uint("count")?, t.num("solid_fraction")?) {
        (Some(_), Some(_)) => return Err(t.err("solid_fraction", "give count or solid_fraction, not both")),
        (None, None) => return Err(t.err("", "[[fill]] needs `count` or `solid_fraction`")),
        (Some(n), None) => {
            if n > MAX_COUNT {
                return Err(t.err("count", format!("count = {n}: at most {MAX_COUNT}")));
            }
            crate::scene::memory::check(t.ctx, &t.at("count"), parts.radius.len() as u64 + n)?;
            (0..n).map(|_| dist.sample(&mut rng)).collect()
        }
        (None, Some(phi)) => {
            if phi.is_nan() || phi <= 0.0 {
                return Err(t.err("solid_fraction", format!("solid_fraction must be > 0, got {phi}")));
            }
            if phi > MAX_FILL_FRACTION {
                return Err(t.err(
                    "solid_fraction",
                    format!(
                        "solid_fraction = {phi} is more than random sequential addition reaches: it jams at \
                         about 0.3–0.38 (grains accepts up to {MAX_FILL_FRACTION}). Pour the particles in with a \
                         [[pour]], or fill fewer (e.g. solid_fraction = 0.3) and let them settle under gravity \
                         or compact them with a moving wall"
                    ),
                ));
            }
            let target = phi * volume;
            let expected = target / (4.0 / 3.0 * std::f64::consts::PI * dist.moment(3));
            if expected > MAX_COUNT as f64 {
                return Err(t.err(
                    "solid_fraction",
                    format!("solid_fraction = {phi} would need about {expected:.3e} particles; at most {MAX_COUNT}"),
                ));
            }
            crate::scene::memory::check(t.ctx, &t.at("solid_fraction"), parts.radius.len() as u64 + expected as u64)?;
            // Draw until the volume reaches the target: the overshoot is less than the last particle.
            let mut v = Vec::new();
            let mut sum = 0.0;
            while sum < target {
                let r = dist.sample(&mut rng);
                sum += ball(r);
                v.push(r);
            }
            v
        }
    };
    let target = radii.len();
    radii.sort_by(|a, b| b.total_cmp(a));

    // Existing particles that can touch a new one: centres in the region's box grown by the largest
    // radii (one linear scan).
    let r_exist = parts.radius.iter().cloned().fold(0.0, f64::max);
    let (lo, hi) = region.bounds();
    let grow = V3::splat(r_max + r_exist);
    let (glo, ghi) = (lo - grow, hi + grow);
    let mut obstacles = Obstacles::new(r_max, r_exist);
    for (x, &r) in parts.position.iter().zip(&parts.radius) {
        let x = V3::from_array(*x);
        if x.cmpge(glo).all() && x.cmple(ghi).all() {
            obstacles.insert(x, r);
        }
    }

    let mut scratch = Scratch::default();
    let max_misses = 1000u64.saturating_mul(target as u64).max(10_000);
    let mut misses = 0u64;
    let mut placed_volume = 0.0;
    for (k, &r) in radii.iter().enumerate() {
        let mut consecutive = 0u64;
        loop {
            let ok = region
                .sample_centre(r, &mut rng, &mut scratch)
                .filter(|x| walls.iter().all(|w| wall_gap(w, x.to_array(), r) >= r) && obstacles.clear(*x, r));
            if let Some(x) = ok {
                obstacles.insert(x, r);
                parts.radius.push(r);
                parts.position.push(x.to_array());
                parts.velocity.push(velocity);
                parts.angular_velocity.push([0.0; 3]);
                parts.material.push(material);
                parts.fixed.push(false);
                placed_volume += ball(r);
                break;
            }
            misses += 1;
            consecutive += 1;
            if misses > max_misses || consecutive > 1_000_000 {
                return Err(t.err(
                    if t.has("count") { "count" } else { "solid_fraction" },
                    format!(
                        "random sequential addition ran out of attempts ({misses} misses): placed {k} of \
                         {target} particles, solid fraction {:.4} of the region; the region is full (walls \
                         and other particles take room too): ask fewer particles, or pour them with [[pour]]",
                        placed_volume / volume
                    ),
                ));
            }
        }
    }
    let start = parts.radius.len() - target;
    let mut text = sizes::report(label, &dist, &parts.radius[start..]);
    text.push_str(&format!(
        "  region {}: solid fraction {:.4} ({} misses)\n",
        region.describe(),
        placed_volume / volume,
        misses
    ));
    Ok(text)
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::scene::Scene;

    pub(crate) const HEAD: &str = r#"
[simulation]
time_step = 1e-6
steps = 10

[[material]]
name = "glass"
density = 2500.0
normal_stiffness = 1e5
restitution = 0.5
sliding_friction = 0.3
"#;

    fn min_gap(s: &Scene) -> f64 {
        // All pairs: the test scenes are small. Returns min over pairs of d / (r_i + r_j).
        let p = &s.particles;
        let mut m = f64::INFINITY;
        for i in 0..p.radius.len() {
            for j in 0..i {
                let d = (0..3).map(|k| (p.position[i][k] - p.position[j][k]).powi(2)).sum::<f64>().sqrt();
                m = m.min(d / (p.radius[i] + p.radius[j]));
            }
        }
        m
    }

    #[test]
    fn fill_to_count_exact_no_overlap_inside() {
        let text = format!(
            "{HEAD}\n[[particle]]\nradius = 2e-3\nposition = [5e-3, 5e-3, 5e-3]\n\
             [[fill]]\ncount = 500\nsize = {{ distribution = \"uniform\", min = 3e-4, max = 6e-4 }}\n\
             region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.02] }}\n\
             [[wall]]\npoint = [0, 0, 0.015]\nnormal = [0, 0, -1]\n"
        );
        let s = Scene::parse(&text, "test.toml").unwrap();
        // Exactly 1 listed + 500 filled.
        assert_eq!(s.n_particles(), 501);
        // No overlap: d ≥ (r_i + r_j)(1 − 1e-12) (rounding of the distance only).
        assert!(min_gap(&s) >= 1.0 - 1e-12, "min gap {}", min_gap(&s));
        for (x, r) in s.particles.position.iter().zip(&s.particles.radius).skip(1) {
            assert!((0..2).all(|k| x[k] - r >= 0.0 && x[k] + r <= 0.01), "{x:?}");
            // Inside the box and below the wall at z = 0.015.
            assert!(x[2] - r >= 0.0 && x[2] + r <= 0.015 + 1e-15, "{x:?}");
            assert!((3e-4..=6e-4).contains(r));
        }
        assert!(s.size_report.contains("fill[0]: asked uniform"), "{}", s.size_report);
    }

    #[test]
    fn fill_cylinder_inside() {
        let text = format!(
            "{HEAD}\n[[fill]]\ncount = 300\nsize = 5e-4\nseed = 3\n\
             region = {{ shape = \"cylinder\", center = [0, 0, 0], axis = [1, 1, 0], radius = 5e-3, length = 0.02 }}\n"
        );
        let s = Scene::parse(&text, "test.toml").unwrap();
        assert_eq!(s.n_particles(), 300);
        assert!(min_gap(&s) >= 1.0 - 1e-12);
        let a = [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2, 0.0];
        for x in &s.particles.position {
            let along: f64 = (0..3).map(|k| x[k] * a[k]).sum();
            let radial = ((0..3).map(|k| (x[k] - along * a[k]).powi(2)).sum::<f64>()).sqrt();
            // Wholly inside, to rounding (1e-15 m).
            assert!(along.abs() + 5e-4 <= 0.01 + 1e-15 && radial + 5e-4 <= 5e-3 + 1e-15, "{x:?}");
        }
    }

    #[test]
    fn fill_to_solid_fraction() {
        let text = format!(
            "{HEAD}\n[[fill]]\nsolid_fraction = 0.2\n\
             size = {{ distribution = \"normal\", mean = 5e-4, std = 5e-5 }}\n\
             region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
        );
        let s = Scene::parse(&text, "test.toml").unwrap();
        let vol: f64 = s.particles.radius.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum();
        // Within one particle's volume (the largest possible) of 0.2 × 1e-6 m³.
        let one = 4.0 / 3.0 * std::f64::consts::PI * (5e-4f64 + 1.5e-4).powi(3);
        assert!((vol - 0.2e-6).abs() <= one, "volume {vol}");
        assert!(min_gap(&s) >= 1.0 - 1e-12);
    }

    #[test]
    fn fill_too_dense_refused() {
        let text = format!(
            "{HEAD}\n[[fill]]\nsolid_fraction = 0.5\nsize = 5e-4\n\
             region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
        );
        let e = Scene::parse(&text, "test.toml").unwrap_err();
        assert_eq!(e.key, "fill[0].solid_fraction");
        assert_eq!(e.line, Some(14));
        assert!(e.message.contains("about 0.3") && e.message.contains("[[pour]]"), "{e}");
    }

    #[test]
    fn fill_that_cannot_fit_fails_with_count() {
        // 1000 spheres of r = 1 mm cannot go into a 1 cm cube (φ would be 4.2).
        let text = format!(
            "{HEAD}\n[[fill]]\ncount = 1000\nsize = 1e-3\n\
             region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
        );
        let e = Scene::parse(&text, "test.toml").unwrap_err();
        assert!(e.message.contains("of 1000 particles") && e.message.contains("solid fraction"), "{e}");
    }

    #[test]
    fn same_seed_same_particles() {
        let mk = |seed: u64| {
            let text = format!(
                "{HEAD}\n[[fill]]\ncount = 200\nseed = {seed}\n\
                 size = {{ distribution = \"lognormal\", median = 4e-4, sigma = 0.2 }}\n\
                 region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
            );
            Scene::parse(&text, "test.toml").unwrap().particles
        };
        assert_eq!(mk(4), mk(4));
        assert_ne!(mk(4).position, mk(5).position);
    }

    #[test]
    fn lattice_with_size_distribution() {
        let text = format!(
            "{HEAD}\n[[lattice]]\nmin = [0, 0, 0]\nmax = [0.01, 0.01, 0.01]\nspacing = 2.5e-3\n\
             size = {{ distribution = \"discrete\", radii = [8e-4, 1.2e-3], number_fractions = [0.5, 0.5] }}\n"
        );
        let s = Scene::parse(&text, "test.toml").unwrap();
        // Counts from the largest radius: floor((0.01 − 2.4e-3) / 2.5e-3) + 1 = 4 per axis.
        assert_eq!(s.n_particles(), 64);
        assert!(s.particles.radius.iter().all(|r| *r == 8e-4 || *r == 1.2e-3));
        assert!(min_gap(&s) >= 1.0 - 1e-12);
        assert!(s.size_report.contains("lattice[0]: asked discrete"), "{}", s.size_report);
        // Spacing below the largest diameter is refused.
        let bad = text.replace("spacing = 2.5e-3", "spacing = 2e-3");
        let e = Scene::parse(&bad, "test.toml").unwrap_err();
        assert_eq!(e.key, "lattice[0].spacing");
        // radius and size together are refused.
        let both = text.replace("spacing = 2.5e-3", "spacing = 2.5e-3\nradius = 1e-3");
        assert!(Scene::parse(&both, "test.toml").unwrap_err().message.contains("not both"));
    }
}
