//! Neighbour search with a 10:1 size ratio against one size: 20,000 particles filled at random into a
//! box (0.2 % of them 10× larger by radius), the first list build and 500 steps of each, side by side.
//! `cargo bench -p grains-core --bench polydisperse`. Prints the times and the ratios.

use grains_core::{Scene, Simulation};
use std::time::Instant;

fn scene(size: &str) -> Scene {
    let text = format!(
        "[simulation]\ntime_step = 2e-6\nsteps = 500\ngravity = [0, -9.81, 0]\n\
         [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e3\ntangential_stiffness = 1e3\n\
         restitution = 0.5\nsliding_friction = 0.5\nrolling_friction = 0.05\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[fill]]\ncount = 20000\n{size}\nseed = 2\nregion = {{ shape = \"box\", min = [0, 0, 0], max = [0.06, 0.03, 0.06] }}\n"
    );
    Scene::parse(&text, "bench").expect("bench scene")
}

/// (first build and force evaluation, s; 500 steps, s).
fn time(s: &Scene) -> (f64, f64) {
    let t0 = Instant::now();
    let mut sim = Simulation::new(s);
    sim.compute_forces().expect("forces");
    let build = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    sim.advance(500).expect("steps");
    (build, t1.elapsed().as_secs_f64())
}

fn main() {
    let mono = scene("size = 5e-4");
    let poly = scene("size = { distribution = \"discrete\", radii = [5e-4, 5e-3], number_fractions = [0.998, 0.002] }");
    let mut best = [(f64::INFINITY, f64::INFINITY); 2];
    for _ in 0..3 {
        for (k, s) in [&mono, &poly].into_iter().enumerate() {
            let (b, r) = time(s);
            best[k] = (best[k].0.min(b), best[k].1.min(r));
        }
    }
    let [(mb, mr), (pb, pr)] = best;
    println!("one size (r = 0.5 mm):     first build {:.4} s, 500 steps {:.3} s (best of 3)", mb, mr);
    println!("10:1 (0.2 % of r = 5 mm):  first build {:.4} s, 500 steps {:.3} s (best of 3)", pb, pr);
    println!("ratio 10:1 / one size: build {:.2}, steps {:.2}", pb / mb, pr / mr);
}
