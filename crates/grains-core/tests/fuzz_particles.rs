//! Fuzzing the `[[read]]` particle-file readers (CSV, grains VTP frames, LIGGGHTS data files): every
//! mutated file must give particles with finite positions and velocities and radii > 0 that a
//! simulation steps without a panic, or an error naming the file. `GRAINS_FUZZ_CASES=N` for a long run.

mod fuzz;

use fuzz::Verdict;
use grains_core::{Scene, Simulation};

/// Two materials whose densities match the LIGGGHTS seeds' types, then the `[[read]]` table.
const HEAD: &str = "[simulation]\ntime_step = 1e-5\nsteps = 3\ngravity = [0, 0, -9.81]\n\
[[material]]\nname = \"glass\"\ndensity = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.3\n\
[[material]]\nname = \"steel\"\ndensity = 7800\nnormal_stiffness = 1e5\nrestitution = 0.5\nsliding_friction = 0.3\n";

/// Judge one particle file of format `ext` (csv, vtp, data).
fn check_file(bytes: &[u8], ext: &str, materials: &str) -> Verdict {
    let dir = fuzz::scratch(&format!("particles-{ext}"));
    let file = format!("p.{ext}");
    std::fs::write(dir.join(&file), bytes).unwrap();
    if ext == "vtp" {
        if let Err(e) = grains_core::output::vtp::decode_particles_vtp(bytes) {
            if e.to_string().trim().is_empty() {
                return Err("an empty VTP error".into());
            }
        }
    }
    let text = format!("{HEAD}[[read]]\nfile = \"{file}\"\n{materials}");
    match Scene::parse_in(&text, "read.toml", &dir) {
        Err(e) => {
            let shown = e.to_string();
            if !shown.contains("read.toml") || e.message.trim().is_empty() {
                return Err(format!("an error that does not name the scene: {shown}"));
            }
            if e.key == "read[0].file" && !e.message.contains(&file) {
                return Err(format!("an error that does not name the particle file: {shown}"));
            }
            Ok(())
        }
        Ok(scene) => {
            let p = &scene.particles;
            if p.radius.is_empty() {
                return Err("no particles, no error".into());
            }
            if let Some(r) = p.radius.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
                return Err(format!("accepted radius {r}"));
            }
            for v in [&p.position, &p.velocity, &p.angular_velocity] {
                if v.len() != p.radius.len() || !v.iter().flatten().all(|c| c.is_finite()) {
                    return Err(format!("accepted vectors {v:?}"));
                }
            }
            if p.material.iter().any(|&m| m >= scene.materials.len()) {
                return Err(format!("material index out of range: {:?}", p.material));
            }
            let mut sim = Simulation::new(&scene);
            fuzz::step_a_few(&mut sim, false);
            Ok(())
        }
    }
}

fn check_csv(b: &[u8]) -> Verdict {
    check_file(b, "csv", "")
}
fn check_vtp(b: &[u8]) -> Verdict {
    check_file(b, "vtp", "")
}
fn check_liggghts(b: &[u8]) -> Verdict {
    check_file(b, "data", "materials = [\"glass\", \"steel\"]\n")
}
fn check_liggghts_one(b: &[u8]) -> Verdict {
    check_file(b, "data", "material = \"glass\"\n")
}

#[test]
fn fuzz_particles_csv() {
    fuzz::campaign("particles-csv", 400, fuzz::mutated(fuzz::seeds("particles", &[".csv"]), 6), check_csv);
}

#[test]
fn fuzz_particles_vtp() {
    fuzz::campaign("particles-vtp", 400, fuzz::mutated(fuzz::seeds("particles", &[".vtp"]), 6), check_vtp);
}

#[test]
fn fuzz_particles_liggghts() {
    let seeds = fuzz::seeds("particles", &[".data"]);
    fuzz::campaign("particles-liggghts", 300, fuzz::mutated(seeds.clone(), 6), check_liggghts);
    fuzz::campaign("particles-liggghts-one", 100, fuzz::mutated(seeds, 6), check_liggghts_one);
}

#[test]
fn particle_seeds_and_regressions_replay() {
    fuzz::replay("particles-csv", "particles", &[".csv"], check_csv);
    fuzz::replay("particles-vtp", "particles", &[".vtp"], check_vtp);
    fuzz::replay("particles-liggghts", "particles", &[".data"], check_liggghts);
}

/// Writes the VTP seeds (binary and compressed frames of four particles); run with `--ignored` after a
/// change to the frame format.
#[test]
#[ignore]
fn write_vtp_seeds() {
    let f = grains_core::Frame {
        step: 40,
        time: 4e-4,
        id: vec![0, 1, 2, 3],
        radius: vec![1e-3, 1.5e-3, 1e-3, 5e-4],
        position: vec![[0.0, 0.0, 0.01], [0.004, 0.001, 0.01], [-0.004, 0.0, 0.01], [0.0, 0.004, 0.012]],
        velocity: vec![[0.1, -0.2, 0.3], [0.0, 0.0, -1.0], [0.0; 3], [1.0, 0.0, 0.0]],
        angular_velocity: vec![[1.0, 2.0, 3.0], [0.0; 3], [0.0; 3], [0.0, 0.0, 10.0]],
        orientation: vec![[1.0, 0.0, 0.0, 0.0]; 4],
        force: vec![[0.0; 3]; 4],
        n_contacts: vec![0; 4],
        material: vec![1, 0, 0, 1],
    };
    let dir = fuzz::repo_root().join("fuzz/seeds/particles");
    grains_core::output::vtp::write_particles_vtp(&dir.join("frame_raw.vtp"), &f, false).unwrap();
    grains_core::output::vtp::write_particles_vtp(&dir.join("frame_zlib.vtp"), &f, true).unwrap();
}
