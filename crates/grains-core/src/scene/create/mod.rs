//! Particles made by the scene rather than listed: `[[fill]]`, `[[read]]` and `[[pour]]`, and the size
//! distributions they draw from.
//!
//! Order: the `[[read]]` tables first (checked for overlaps like listed particles), then the `[[fill]]`
//! tables in order, each clear of every particle before it. `[[pour]]` tables become [`Pour`]s that the
//! engine runs through [`PourState`] (see [`pour`] for that API).

pub mod fill;
mod keys;
pub mod outlet;
pub mod pour;
mod read;
pub mod region;
pub mod sizes;

pub use outlet::Outlet;
pub use pour::{Pour, PourRate, PourSaved, PourState, PourStop};
pub use region::{wall_gap, Region};
pub use sizes::{SizeDist, SizeStats};

pub(crate) use keys::Tbl;

use super::locate::{Ctx, Seg};
use super::simulation::SimulationSettings;
use super::{Material, ParticleInit, SceneError, Wall};
use crate::math::V3;
use serde::Deserialize;

/// `grains help scene`: the creation tables' keys and the `size` key.
pub(crate) const HELP: &str = r#"size                    a size distribution of radii (m), in [[lattice]] (instead of radius),
                        [[fill]] and [[pour]]. A plain number is one radius: size = 1e-3. Or a table:
  distribution*         –        "constant", "uniform", "normal", "lognormal" or "discrete".
  radius                m        "constant": the radius.
  min, max              m        "uniform": the range (0 < min < max). "normal", "lognormal": the
                                 truncation (defaults mean ± 3 std, median·exp(∓3 sigma)); min > 0.
  mean, std             m        "normal": mean and standard deviation before truncation.
  median, sigma         m, –     "lognormal": median of r and standard deviation of ln r.
  radii                 m        "discrete": the radii, with one of
  number_fractions      –          the number fraction of each radius, or
  mass_fractions        –          the mass fraction w_i of each (number fraction ∝ w_i / r_i³).
                                 Fractions are normalised.
  e.g. size = { distribution = "normal", mean = 1e-3, std = 1e-4 }. The truncation must keep at least
  0.1 % of the distribution. The same seed gives the same radii on every platform. The run log shows,
  per table, the distribution asked and the radii inserted: count, number-mean diameter, mass-mean
  diameter Σd⁴/Σd³, d10/d50/d90 by number and by mass.

region                  where [[fill]] and [[pour]] put particles (wholly inside); an inline table:
  { shape = "box", min, max }                      m        corners.
  { shape = "cylinder", center, axis, radius, length }  m   center: middle of the axis segment.
  { shape = "stl", file, scale, translate }        –, m     the inside of a closed STL mesh ([[fill]]
                                                   only): vertices × scale (default 1) + translate
                                                   (default [0, 0, 0]); the file is relative to the
                                                   scene file.

[[fill]]                random sequential addition: particles at random places in a region, one at a
                        time, each overlapping no particle before it (listed, lattice, read, earlier
                        fills) and no wall. The largest radii are placed first.
  region*               –        see region.
  count                 –        number of particles; or
  solid_fraction        –        particle volume / region volume, at most 0.35 (RSA jams at about
                                 0.3–0.38: pour, or fill less and let the particles settle).
  size*                 m        see size.
  material              –        material name (default: the first material).
  velocity              m/s      velocity of every particle, default [0, 0, 0].
  seed                  –        random seed (default 1); the same seed gives the same particles.

[[read]]                particles from a file (read before the fills).
  file*                 –        the file, relative to the scene file.
  format                –        "csv", "vtp" or "liggghts"; default from the name: .csv, .vtp;
                                 .data, .lmp, .liggghts and data.* are "liggghts".
                                 csv: a header row naming the columns x, y, z, radius (or diameter),
                                 and optionally vx, vy, vz, wx, wy, wz, material (a name); # lines are
                                 comments. vtp: one frame of a grains run (particles/particles_NNNN.vtp):
                                 positions, radii, velocities, angular velocities, material indices.
                                 liggghts: a read_data file of atom style granular (Atoms lines
                                 `id type diameter density x y z`, optional Velocities lines
                                 `id vx vy vz wx wy wz`); the box lines are shown in the log only.
  material              –        material of every particle (default: the file's, else the first).
  materials             –        liggghts: the material of each atom type, e.g. ["glass", "steel"]
                                 (default: every type `material`). Each atom's density must equal its
                                 material's to 1e-9 relative.
  velocity              m/s      replaces every particle's velocity (default: the file's, else 0).

[[pour]]                particles inserted during the run, at random places in a region, clear of the
                        particles there and of the walls.
  region*               –        see region (box or cylinder).
  rate                  1/s      particles per second; or
  mass_rate             kg/s     mass per second (whole particles, never ahead of the rate).
  start                 s        when the pour starts (default 0).
  count                 –        stop after this many particles; or
  mass                  kg       stop before the inserted mass would pass this.
  velocity              m/s      velocity of every new particle, default [0, 0, 0].
  size*                 m        see size.
  material              –        material name (default: the first material).
  seed                  –        random seed (default 1).
  The run stops with an error when the region is too full to place the particles due.
"#;

/// A `[[fill]]` table as written (its keys are read by hand: see [`fill`]).
#[derive(Debug, Deserialize)]
#[serde(transparent)]
pub(crate) struct FillSpec(toml::Table);

/// A `[[read]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(transparent)]
pub(crate) struct ReadSpec(toml::Table);

/// A `[[pour]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(transparent)]
pub(crate) struct PourSpec(toml::Table);

/// An `[[outlet]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(transparent)]
pub(crate) struct OutletSpec(toml::Table);

/// Add the particles of `[[fill]]` and `[[read]]` tables to `particles`; returns the size report.
pub(crate) fn check_created(
    ctx: &Ctx,
    fills: &[FillSpec],
    reads: &[ReadSpec],
    materials: &[Material],
    walls: &[Wall],
    sim: &SimulationSettings,
    particles: &mut ParticleInit,
) -> Result<String, SceneError> {
    use Seg::{Index as I, Key as K};
    let mut report = super::particles::lattice_size_report(ctx, particles)?;
    let first_read = particles.radius.len();
    let mut read_ranges = Vec::new();
    for (i, spec) in reads.iter().enumerate() {
        let t = Tbl::new(ctx, &spec.0, vec![K("read"), I(i)]);
        let start = particles.radius.len();
        report.push_str(&read::read(&t, &format!("read[{i}]"), materials, particles)?);
        read_ranges.push(start..particles.radius.len());
    }
    if !reads.is_empty() {
        let table_of = |k: usize| read_ranges.iter().position(|r| r.contains(&k)).unwrap_or(0);
        // The file as the scene names it, so that the message names it (the key alone does not).
        let file_of = |j: usize| reads[j].0.get("file").and_then(|v| v.as_str()).unwrap_or("the file").to_string();
        let f = sim.max_initial_overlap;
        for k in first_read..particles.radius.len() {
            let (x, r) = (particles.position[k], particles.radius[k]);
            for w in walls {
                let gap = wall_gap(w, x, r);
                if r - gap > f * r {
                    return Err(ctx.err(
                        &[K("read"), I(table_of(k)), K("file")],
                        format!(
                            "particle {} of {} at {x:?} overlaps wall `{}` by {:.3e} m, more than \
                             max_initial_overlap = {f} × radius",
                            k - read_ranges[table_of(k)].start,
                            file_of(table_of(k)),
                            w.name,
                            r - gap
                        ),
                    ));
                }
            }
        }
        let pos: Vec<V3> = particles.position.iter().map(|x| V3::from_array(*x)).collect();
        if let Some((a, b)) = crate::neighbour::first_overlap(&pos, &particles.radius, f) {
            let d = pos[a].distance(pos[b]);
            let j = table_of(b);
            return Err(ctx.err(
                &[K("read"), I(j), K("file")],
                format!(
                    "particle {} of {} overlaps particle {a} of the scene by {:.3e} m, more than \
                     max_initial_overlap = {f} × radius",
                    b - read_ranges[j].start,
                    file_of(j),
                    particles.radius[a] + particles.radius[b] - d
                ),
            ));
        }
    }
    for (i, spec) in fills.iter().enumerate() {
        let t = Tbl::new(ctx, &spec.0, vec![K("fill"), I(i)]);
        report.push_str(&fill::fill(&t, &format!("fill[{i}]"), materials, walls, particles)?);
    }
    let has_pour = toml::from_str::<toml::Table>(ctx.text).map(|t| t.contains_key("pour")).unwrap_or(false);
    if particles.radius.is_empty() && !has_pour {
        return Err(ctx.whole(
            "particle",
            "the scene has no particles: add [[particle]], [[lattice]], [[fill]], [[read]] or [[pour]] tables",
        ));
    }
    Ok(report)
}

/// Check the `[[pour]]` tables.
/// Check the `[[outlet]]` tables.
pub(crate) fn check_outlets(ctx: &Ctx, outlets: &[OutletSpec]) -> Result<Vec<Outlet>, SceneError> {
    use Seg::{Index as I, Key as K};
    outlets
        .iter()
        .enumerate()
        .map(|(i, spec)| outlet::check(&Tbl::new(ctx, &spec.0, vec![K("outlet"), I(i)]), i))
        .collect()
}

pub(crate) fn check_pours(ctx: &Ctx, pours: &[PourSpec], materials: &[Material]) -> Result<Vec<Pour>, SceneError> {
    use Seg::{Index as I, Key as K};
    pours
        .iter()
        .enumerate()
        .map(|(i, spec)| pour::check(&Tbl::new(ctx, &spec.0, vec![K("pour"), I(i)]), &format!("pour[{i}]"), materials))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::fill::tests::HEAD;
    use crate::scene::Scene;

    #[test]
    fn pour_only_scene_is_valid_and_empty_scene_is_not() {
        let s = Scene::parse(
            &format!(
                "{HEAD}\n[[pour]]\nrate = 100.0\ncount = 10\nsize = 1e-3\n\
                 region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
            ),
            "test.toml",
        )
        .unwrap();
        assert_eq!(s.n_particles(), 0);
        assert_eq!(s.pours.len(), 1);
        let e = Scene::parse(HEAD, "test.toml").unwrap_err();
        assert!(e.message.contains("no particles"), "{e}");
    }

    #[test]
    fn unknown_keys_and_distributions_named() {
        let e = Scene::parse(
            &format!(
                "{HEAD}\n[[fill]]\ncount = 3\nsize = {{ distribution = \"gamma\", mean = 1e-3 }}\n\
                 region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
            ),
            "test.toml",
        )
        .unwrap_err();
        assert_eq!(e.key, "fill[0].size.distribution");
        assert!(e.line.is_some() && e.message.contains("allowed: constant, uniform"), "{e}");
        let e = Scene::parse(
            &format!(
                "{HEAD}\n[[fill]]\ncount = 3\nsize = {{ distribution = \"normal\", mean = 1e-3, sd = 1e-4 }}\n\
                 region = {{ shape = \"box\", min = [0, 0, 0], max = [0.01, 0.01, 0.01] }}\n"
            ),
            "test.toml",
        )
        .unwrap_err();
        assert_eq!(e.key, "fill[0].size.sd");
        assert!(e.message.contains("unknown key `sd`"), "{e}");
    }

    #[test]
    fn read_overlapping_listed_particle_refused() {
        let dir = std::env::temp_dir().join(format!("grains-create-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("o.csv"), "x,y,z,radius\n0.0015,0,0,1e-3\n").unwrap();
        let text = format!("{HEAD}\n[[particle]]\nradius = 1e-3\nposition = [0, 0, 0]\n[[read]]\nfile = \"o.csv\"\n");
        let e = crate::scene::Scene::parse_in(&text, "test.toml", &dir).unwrap_err();
        assert_eq!(e.key, "read[0].file");
        assert!(e.message.contains("overlaps particle 0"), "{e}");
    }

    #[test]
    fn stl_fill_region_errors_at_its_file() {
        // The STL reader and Mesh inside tests are another branch's: whatever they give, a missing file is
        // an error at fill[0].region.file (STL fills themselves are untested here).
        let e = Scene::parse(
            &format!(
                "{HEAD}\n[[fill]]\ncount = 3\nsize = 1e-3\n\
                 region = {{ shape = \"stl\", file = \"no-such-file.stl\", scale = 1e-3 }}\n"
            ),
            "test.toml",
        )
        .unwrap_err();
        assert_eq!(e.key, "fill[0].region.file");
        assert!(e.message.contains("no-such-file.stl"), "{e}");
    }
}
