//! Helpers shared by the physics tests.
#![allow(dead_code)]

use grains_core::{Scene, Simulation};

/// Parse a scene from TOML text (panics with the scene error: tests write valid scenes).
pub fn scene(text: &str) -> Scene {
    Scene::parse(text, "<test>").unwrap_or_else(|e| panic!("{e}"))
}

/// One material table with the given properties.
pub fn material(density: f64, k: f64, e: f64, mu: f64, mu_r: f64) -> String {
    format!(
        "[[material]]\nname = \"m\"\ndensity = {density:e}\nnormal_stiffness = {k:e}\ntangential_stiffness = {k:e}\n\
         restitution = {e:e}\nsliding_friction = {mu:e}\nrolling_friction = {mu_r:e}\n"
    )
}

/// Step `sim` until `steps` are done, calling `f` after each step.
pub fn run(sim: &mut Simulation, steps: u64, mut f: impl FnMut(&Simulation)) {
    sim.compute_forces().unwrap();
    for _ in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        f(sim);
    }
}

/// Step `sim` until `f` returns true after a step, or `max_steps` are done; the steps taken.
pub fn run_until(sim: &mut Simulation, max_steps: u64, mut f: impl FnMut(&Simulation) -> bool) -> u64 {
    sim.compute_forces().unwrap();
    for k in 1..=max_steps {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        if f(sim) {
            return k;
        }
    }
    max_steps
}
