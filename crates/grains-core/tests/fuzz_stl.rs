//! Fuzzing the STL reader (ASCII and binary) and the mesh built from what it reads: every input must
//! give triangles with finite corners, from which a mesh and a scene wall are built and queried
//! without a panic, or an error naming the file. `GRAINS_FUZZ_CASES=N` for a long run.

mod fuzz;

use fuzz::Verdict;
use grains_core::geometry::mesh::Mesh;
use grains_core::geometry::stl::read_stl;
use grains_core::math::V3;
use grains_core::{Scene, Simulation};

const SCENE: &str = "[simulation]\ntime_step = 1e-5\nsteps = 3\ngravity = [0, 0, -9.81]\n\
[[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.3\n\
[[wall]]\nshape = \"mesh\"\nfile = \"mesh.stl\"\nscale = 0.01\n\
[[particle]]\nradius = 1e-3\nposition = [0.002, 0.002, 0.002]\n\
[[particle]]\nradius = 1e-3\nposition = [0.5, 0.5, 0.5]\n";

fn check_stl(bytes: &[u8]) -> Verdict {
    let dir = fuzz::scratch("stl");
    let path = dir.join("mesh.stl");
    std::fs::write(&path, bytes).unwrap();
    let shown = path.display().to_string();
    match read_stl(&path) {
        Err(e) => {
            if !e.contains(&shown) {
                return Err(format!("the error does not name the file: {e}"));
            }
        }
        Ok(tris) => {
            if tris.is_empty() {
                return Err("Ok with no triangles".into());
            }
            if let Some(t) = tris.iter().find(|t| !t.iter().all(|c| c.is_finite())) {
                return Err(format!("a corner that is not finite: {t:?}"));
            }
            let mesh = Mesh::from_triangles(&tris);
            let _ = mesh.is_closed();
            let mut near = Vec::new();
            if let Some((lo, hi)) = mesh.bounds() {
                let mid = (lo + hi) * 0.5;
                for x in [lo, hi, mid, V3::ZERO, mid + (hi - lo), V3::new(0.25, 0.25, 0.25)] {
                    let _ = mesh.inside(x);
                    mesh.near(x, 1e-3, &mut near);
                    mesh.near(x, (hi - lo).length(), &mut near);
                }
            }
            for t in 0..mesh.triangles.len().min(8) {
                let _ = mesh.corners(t);
            }
        }
    }
    // The same file as a scene's mesh wall: parsed, then stepped.
    match Scene::parse_in(SCENE, "stl.toml", &dir) {
        Err(e) => {
            if e.key == "wall[0].file" && !e.message.contains("mesh.stl") || !e.to_string().contains("stl.toml") {
                return Err(format!("a scene error that does not name the files: {e}"));
            }
        }
        Ok(scene) => {
            let mut sim = Simulation::new(&scene);
            fuzz::step_a_few(&mut sim, false);
        }
    }
    Ok(())
}

#[test]
fn fuzz_stl_mutated() {
    fuzz::campaign("stl", 400, fuzz::mutated(fuzz::seeds("stl", &[".stl"]), 6), check_stl);
}

#[test]
fn stl_seeds_and_regressions_replay() {
    fuzz::replay("stl", "stl", &[".stl"], check_stl);
}
