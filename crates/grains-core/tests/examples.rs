//! The scenes in `examples/`: each one loads and has a stable time step, and the Chung & Ooi example
//! reproduces its published figures.

use grains_core::run::check_time_step;
use grains_core::{Scene, Simulation};
use std::path::Path;

fn examples() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_example_loads_and_its_time_step_is_within_the_recommendation() {
    let all = examples();
    assert!(all.len() >= 3, "{all:?}");
    for path in all {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut warnings = Vec::new();
        check_time_step(&scene, false, &mut |w| warnings.push(w.to_string()))
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(warnings.is_empty(), "{}: {warnings:?}", path.display());
    }
}

#[test]
fn the_chung_and_ooi_example_gives_the_published_peak_overlap_force_and_contact_time() {
    // Chung & Ooi (2011) test 1 as physics.md quotes it: δ_max ≈ 274 µm, F_max ≈ 10.7 kN, t_c ≈ 40.3 µs.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/chung_ooi_glass.toml");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&scene);
    sim.compute_forces().unwrap();
    let (mut d_max, mut f_max, mut steps) = (0.0f64, 0.0f64, 0u64);
    for _ in 0..scene.steps {
        sim.step().unwrap();
        let p = &sim.world.particles;
        if p.n_contacts[0] > 0 {
            steps += 1;
            d_max = d_max.max(0.02 - (p.position[1] - p.position[0]).length());
            f_max = f_max.max(p.force[0].length());
        }
    }
    let t_c = steps as f64 * scene.time_step;
    assert!((d_max - 274e-6).abs() / 274e-6 < 0.01, "δ_max {d_max:e} m");
    assert!((f_max - 10.7e3).abs() / 10.7e3 < 0.01, "F_max {f_max} N");
    assert!((t_c - 40.3e-6).abs() / 40.3e-6 < 0.01, "t_c {t_c:e} s");
    // And it has rebounded elastically by the end: the spheres move apart at 10 m/s each.
    let v = sim.world.particles.velocity[1].x;
    assert!((v - 10.0).abs() < 0.01, "rebound {v} m/s");
}
