//! The scenes added to `examples/` (pile, hopper, drum, packing, bench): each loads, and a reduced
//! version of each (fewer particles, earlier events, a fraction of a second) runs and meets an
//! independent expectation: particles are conserved (in the system + removed = inserted or filled),
//! the hopper's plug holds until removed, the drum's torque opposes its rotation, the tapped bed is
//! denser than the fill, and the bench file holds the deck's lattice.

use grains_core::{Scene, Simulation};
use std::path::{Path, PathBuf};

const NEW: [&str; 5] = ["pile", "hopper", "drum", "packing", "bench"];

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// The example `name` with each (from, to) text replacement applied (each `from` must occur once).
fn reduced(name: &str, edits: &[(&str, &str)]) -> Scene {
    let path = dir().join(format!("{name}.toml"));
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert_eq!(text.matches(from).count(), 1, "{name}: `{from}` should occur once");
        text = text.replace(from, to);
    }
    Scene::parse_in(&text, &path.display().to_string(), &dir()).unwrap_or_else(|e| panic!("{e}"))
}

/// Step `steps` times, inserting and removing at every tenth step (the pours' and outlets' periods,
/// 50 and 10 steps, are multiples of 10), calling `f` after each step.
fn run(sim: &mut Simulation, steps: u64, mut f: impl FnMut(&Simulation)) {
    sim.compute_forces().unwrap();
    for _ in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        if sim.step.is_multiple_of(10) {
            sim.handle_events().unwrap_or_else(|e| panic!("{e}"));
        }
        f(sim);
    }
}

fn removed(sim: &Simulation) -> u64 {
    sim.removed.iter().map(|r| r.0).sum()
}

#[test]
fn every_new_example_loads() {
    for name in NEW {
        let scene = Scene::load(&dir().join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(scene.steps > 0 && scene.time_step > 0.0, "{name}");
    }
}

#[test]
fn the_bench_file_holds_the_decks_lattice_and_velocities() {
    // 10 × 10 × 10 spheres, r = 1 mm, centres at (i + ½)·2.1 mm, each velocity component in
    // [−0.1, 0.1] m/s; the mean kinetic energy of U(−a, a) per component is m a²/6, so the total is
    // N · 3 · m a² / 6 = N m a² / 2 (statistical spread for N = 1000: ≈ 2 %; tolerance 6 %).
    let scene = Scene::load(&dir().join("bench.toml")).unwrap();
    let mut sim = Simulation::new(&scene);
    let p = &sim.world.particles;
    assert_eq!(p.len(), 1000);
    let a = 2.1e-3;
    for i in 0..p.len() {
        assert!((p.radius[i] - 1e-3).abs() < 1e-12);
        for c in p.position[i].to_array() {
            let k = c / a - 0.5;
            assert!((k - k.round()).abs() < 1e-6 && (-0.5..9.5).contains(&k), "position {c}");
        }
        assert!(p.velocity[i].to_array().iter().all(|v| v.abs() <= 0.1));
    }
    let m = 4.0 / 3.0 * std::f64::consts::PI * 1e-9 * 2500.0;
    let expect = 1000.0 * m * 0.01 / 2.0;
    let ke = sim.stats().kinetic_translational;
    assert!((ke - expect).abs() / expect < 0.06, "KE {ke:e} J, expected {expect:e} J");
    // 200 steps (2 ms): nothing explodes and nothing leaves the box.
    run(&mut sim, 200, |_| {});
    assert_eq!(sim.world.particles.len(), 1000);
}

#[test]
fn the_pile_pours_every_particle_and_keeps_or_removes_each() {
    // 300 beads at 2000/s (done by 0.15 s), 0.3 s in all: inserted = present + removed at every step.
    let scene = reduced("pile", &[("count = 1200", "count = 300"), ("steps = 25000 ", "steps = 7500 ")]);
    let mut sim = Simulation::new(&scene);
    run(&mut sim, scene.steps, |s| {
        assert_eq!(s.inserted(), s.world.particles.len() as u64 + removed(s), "t = {}", s.time());
    });
    assert_eq!(sim.inserted(), 300);
    assert!(sim.world.particles.len() >= 250, "most beads stay on the disc: {}", sim.world.particles.len());
}

#[test]
fn the_hopper_holds_until_the_plug_goes_then_drains_and_conserves_particles() {
    // 300 beads (less than a layer), plug removed at 0.1 s, run to 0.3 s.
    let scene = reduced(
        "hopper",
        &[
            ("count = 2500 ", "count = 300 "),
            ("remove_at = 0.4 ", "remove_at = 0.1 "),
            ("steps = 30000 ", "steps = 7500 "),
        ],
    );
    let mut sim = Simulation::new(&scene);
    assert_eq!(sim.world.particles.len(), 300);
    run(&mut sim, scene.steps, |s| {
        assert_eq!(300, s.world.particles.len() as u64 + removed(s), "t = {}", s.time());
        if s.time() < 0.1 {
            assert_eq!(removed(s), 0, "a bead got past the plug at t = {}", s.time());
        }
    });
    // Beads over the orifice (area π 8² / 40² = 12.6 % of the floor) fall ≥ 3 cm into the outlet.
    assert!(removed(&sim) >= 10, "removed {}", removed(&sim));
    let mass = 4.0 / 3.0 * std::f64::consts::PI * 1e-9 * 2500.0;
    let rm: f64 = sim.removed.iter().map(|r| r.1).sum();
    assert!((rm - removed(&sim) as f64 * mass).abs() < 1e-12, "removed mass {rm}");
}

#[test]
fn the_drums_torque_opposes_its_rotation() {
    // 300 beads, rotation (ω = +1 rad/s about +y) from 0.15 s, run to 0.5 s. The bed is carried up the
    // rising side, so its weight acts against the rotation: the torque on the drum about its axis has
    // y < 0, and |T_y| ≤ M g R (the whole weight at the rim).
    let scene = reduced(
        "drum",
        &[("count = 1200 ", "count = 300 "), ("start = 0.3 ", "start = 0.15 "), ("steps = 50000 ", "steps = 12500 ")],
    );
    let mut sim = Simulation::new(&scene);
    let (mut sum, mut n) = (0.0, 0);
    run(&mut sim, scene.steps, |s| {
        if s.time() > 0.35 {
            sum += s.wall_loads()[0][1].y;
            n += 1;
        }
    });
    let t = sum / n as f64;
    let m = 300.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9 * 2500.0;
    assert!(t < 0.0 && t.abs() <= m * 9.81 * 0.03, "mean torque {t:e} N·m (M g R = {:e})", m * 9.81 * 0.03);
}

#[test]
fn the_tapped_bed_is_denser_than_the_fill() {
    // 400 beads filled at solid fraction 400 · 4.19e-9 / 3.15e-5 = 0.053; taps from 0.15 s to 0.55 s
    // (10 periods), settle to 0.65 s. The bed (height = highest bead top) must be denser than the fill,
    // and below random close packing (0.64) with margin for the wall-bounded, layered bed.
    let scene = reduced(
        "packing",
        &[
            ("count = 1500 ", "count = 400 "),
            ("start = 0.3 ", "start = 0.15 "),
            ("stop = 1.1 ", "stop = 0.55 "),
            ("steps = 35000 ", "steps = 16250 "),
        ],
    );
    let mut sim = Simulation::new(&scene);
    run(&mut sim, scene.steps, |_| {});
    let p = &sim.world.particles;
    assert_eq!(p.len(), 400);
    let top = (0..p.len()).map(|i| p.position[i].z + p.radius[i]).fold(0.0, f64::max);
    let phi = 400.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9 / (0.03 * 0.03 * top);
    let fill = 400.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9 / (0.03 * 0.03 * 0.035);
    assert!(phi > fill && phi < 0.64, "bed solid fraction {phi} (fill {fill}, bed {top} m high)");
}

/// Issue 8: box_settle.toml's comment said 50 frames while the run wrote 100. Every example whose
/// `output_frequency` comment gives "N frames" must write N legacy frames: steps / output_frequency
/// (the tutorial's count, frames at the multiples below `steps`; the .vtp series adds the end state).
#[test]
fn frame_counts_in_the_examples_comments_are_what_the_runs_write() {
    let mut checked = 0;
    for e in std::fs::read_dir(dir()).unwrap().flatten() {
        let path = e.path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let Some(line) = text.lines().find(|l| l.trim_start().starts_with("output_frequency")) else { continue };
        let Some(comment) = line.split_once('#').map(|(_, c)| c.trim()) else { continue };
        let Some(said) = comment.split_whitespace().next().and_then(|w| w.parse::<u64>().ok()) else { continue };
        if !comment.split_whitespace().nth(1).is_some_and(|w| w.starts_with("frames")) {
            continue;
        }
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let writes = scene.steps / scene.output.output_frequency;
        assert_eq!(said, writes, "{}: the comment says {said} frames, the run writes {writes}", path.display());
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} examples state their frame count");
}
