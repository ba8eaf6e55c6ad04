//! Many-particle checks: a settling lattice in a closed box, and thread-count independence.

mod common;
use grains_core::run::{run_scene, RunOptions};
use grains_core::{Scene, Simulation};
use std::path::{Path, PathBuf};

fn box_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/box_settle.toml");
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_thousand_particle_lattice_settles_at_rest_inside_its_box() {
    let scene = box_scene();
    assert_eq!(scene.n_particles(), 1000);
    let mut sim = Simulation::new(&scene);
    let mut peak = 0.0f64;
    common::run(&mut sim, scene.steps, |s| {
        if s.step % 100 == 0 {
            peak = peak.max(s.stats().kinetic_translational);
        }
    });
    let p = &sim.world.particles;
    let st = sim.stats();
    // At rest: kinetic energy below 1e-4 of its peak during the fall, speeds below 1 mm/s mean, 1 cm/s max.
    assert!(st.mean_speed < 1e-3, "mean speed {} m/s", st.mean_speed);
    assert!(st.max_speed < 1e-2, "max speed {} m/s", st.max_speed);
    assert!(st.kinetic_translational < 1e-4 * peak, "kinetic energy {} J of peak {peak} J", st.kinetic_translational);
    for (i, x) in p.position.iter().enumerate() {
        let r = p.radius[i];
        // Inside the box, allowing the contact overlap (at most 1 % of r at rest here).
        let inside = |v: f64, lo: f64, hi: f64| v >= lo + 0.99 * r && v <= hi - 0.99 * r;
        assert!(inside(x[0], 0.0, 0.12) && inside(x[1], 0.0, 0.2) && inside(x[2], 0.0, 0.12), "particle {i} at {x:?}");
    }
    // Packed on the floor: the highest centre is below the lattice's initial top (0.11 m).
    let top = p.position.iter().map(|x| x[1]).fold(0.0, f64::max);
    assert!(top < 0.11, "top at {top}");
}

fn run_with_threads(threads: usize, dir: &Path) {
    let scene = box_scene();
    // 10 × 10 × 30 = 3000 particles: above the size where loops go parallel.
    let text: String = scene
        .source_text
        .replace("max = [0.115, 0.115, 0.115]", "max = [0.115, 0.325, 0.115]")
        .replace("point = [0.0, 0.2, 0.0]", "point = [0.0, 0.4, 0.0]")
        .lines()
        .map(|l| match l.split('=').next().map(str::trim) {
            Some("steps") => "steps = 400\n".to_string(),
            Some("output_frequency") => "output_frequency = 100\n".to_string(),
            _ => format!("{l}\n"),
        })
        .collect();
    let scene = Scene::parse(&text, "threads-test").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.n_particles(), 3000);
    assert_eq!((scene.steps, scene.output.output_frequency), (400, 100));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| run_scene(&scene, dir, RunOptions::new(&mut |_| {})).unwrap());
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "run.log" {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn one_and_two_threads_write_identical_files() {
    let base = std::env::temp_dir().join(format!("grains-threads-{}", std::process::id()));
    let (a, b) = (base.join("t1"), base.join("t2"));
    run_with_threads(1, &a);
    run_with_threads(2, &b);
    let fa = files(&a);
    assert_eq!(fa, files(&b));
    assert!(fa.len() >= 10, "{fa:?}");
    for f in &fa {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{} differs between 1 and 2 threads", f.display());
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn advancing_many_steps_at_once_gives_the_numbers_of_single_steps() {
    // Symplectic Euler fuses each kick with the next drift in `advance`; the arithmetic must not change.
    let mut scene = box_scene();
    scene.steps = 300;
    let mut one = Simulation::new(&scene);
    let mut many = one.clone();
    one.compute_forces().unwrap();
    many.compute_forces().unwrap();
    for _ in 0..300 {
        one.step().unwrap();
    }
    many.advance(120).unwrap();
    many.advance(180).unwrap();
    assert_eq!(one.step, many.step);
    let (a, b) = (&one.world.particles, &many.world.particles);
    assert!(a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity);
    assert!(a.orientation == b.orientation && a.rotation == b.rotation);
}
