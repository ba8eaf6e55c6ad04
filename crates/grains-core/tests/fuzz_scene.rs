//! Fuzzing the scene parser: mutated example scenes and scenes generated from the documented keys.
//! Every input must give either a scene with finite, in-range particles that
//! `Simulation::new` and a few steps accept without a panic, or an error naming the scene file.
//! `GRAINS_FUZZ_CASES=N` runs N cases per test (see docs/fuzzing.md).

mod fuzz;

use fuzz::Verdict;
use grains_core::{Scene, Simulation};

/// The name the fuzzed scene is parsed under (errors must name it).
const NAME: &str = "fuzzed.toml";
/// Scenes with more particles are only parsed and checked, not stepped (to keep cases fast).
const STEP_AT_MOST: usize = 20_000;

/// Judge one scene text: parsed in `fuzz/seeds/scene`, whose STL and particle files it may name.
pub fn check_scene_in(bytes: &[u8], dir: &std::path::Path, name: &str) -> Verdict {
    let text = String::from_utf8_lossy(bytes);
    match Scene::parse_in(&text, name, dir) {
        Err(e) => {
            if e.file != name || e.message.trim().is_empty() || !e.to_string().contains(name) {
                return Err(format!("an error that does not name the file, or is empty: {e:?}"));
            }
            Ok(())
        }
        Ok(scene) => check_ok(&scene),
    }
}

/// An accepted scene: finite particles with positive radii, a positive finite time step; then the
/// run's own checks, `Simulation::new` and three steps (a physics error is an answer, a panic not).
pub fn check_ok(scene: &Scene) -> Verdict {
    if !(scene.time_step.is_finite() && scene.time_step > 0.0) {
        return Err(format!("accepted time step {}", scene.time_step));
    }
    let p = &scene.particles;
    for (i, r) in p.radius.iter().enumerate() {
        if !(r.is_finite() && *r > 0.0) {
            return Err(format!("particle {i}: accepted radius {r}"));
        }
    }
    for (what, v) in [("position", &p.position), ("velocity", &p.velocity), ("angular velocity", &p.angular_velocity)] {
        if v.len() != p.radius.len() {
            return Err(format!("{} {what}s for {} radii", v.len(), p.radius.len()));
        }
        if let Some(i) = v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            return Err(format!("particle {i}: accepted {what} {:?}", v[i]));
        }
    }
    let _ = grains_core::run::check_time_step(scene, false, &mut |_| {});
    let _ = scene.relocated();
    if p.radius.len() <= STEP_AT_MOST {
        let mut sim = Simulation::new(scene);
        fuzz::step_a_few(&mut sim, false);
    }
    Ok(())
}

fn seed_dir() -> std::path::PathBuf {
    fuzz::repo_root().join("fuzz/seeds/scene")
}

fn check_scene(bytes: &[u8]) -> Verdict {
    check_scene_in(bytes, &seed_dir(), NAME)
}

#[test]
fn fuzz_scene_mutated() {
    let seeds = fuzz::seeds("scene", &[".toml"]);
    fuzz::campaign("scene", 200, fuzz::mutated(seeds, 6), check_scene);
}

#[test]
fn fuzz_scene_generated() {
    fuzz::campaign("scene-gen", 300, fuzz::generated_scene(6), check_scene);
}

#[test]
fn scene_seeds_and_regressions_replay() {
    fuzz::replay("scene", "scene", &[".toml"], check_scene);
    fuzz::replay("scene-gen", "scene", &[".toml"], check_scene);
}

#[test]
fn the_key_list_is_read_from_the_help() {
    let keys = fuzz::scene_keys();
    for (t, k) in
        [("[simulation]", "time_step"), ("[[material]]", "density"), ("[[wall]]", "shape"), ("[[read]]", "file")]
    {
        assert!(keys.iter().any(|(a, b)| a == t && b == k), "{t} {k} missing from {keys:?}");
    }
}

/// Prints how generated scenes end (a histogram of the errors), to judge the generator's reach.
#[test]
#[ignore]
fn generated_scene_outcomes() {
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::default();
    let mut hist: std::collections::BTreeMap<String, usize> = Default::default();
    let s = fuzz::generated_scene(6);
    for k in 0..2000 {
        let case = s.new_tree(&mut runner).unwrap().current();
        let text = String::from_utf8_lossy(&case.bytes).into_owned();
        let what = match Scene::parse_in(&text, NAME, &seed_dir()) {
            Ok(_) => "OK".to_string(),
            Err(e) => format!(
                "{}: {}",
                e.key.split('.').next_back().unwrap_or(""),
                e.message.chars().take(50).collect::<String>()
            ),
        };
        if k < 3 {
            println!("{text}\n=> {what}\n");
        }
        *hist.entry(what).or_default() += 1;
    }
    let mut v: Vec<_> = hist.into_iter().collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.1));
    for (w, n) in v.iter().take(40) {
        println!("{n:6} {w}");
    }
}
