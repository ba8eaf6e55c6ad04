//! Throughput on the peer benchmark case (shared/peers/liggghts/bench.in): R = 1 mm, ρ = 2500, simple-cubic
//! lattice a = 2.1 mm, U(−0.1, 0.1) m/s, k_n = k_t = 200 N/m, e = 0.5, μ = 0.5, CDT μ_r = 0.1, six walls,
//! g = −z, Δt = 1e-5. Prints particle-steps per second per thread count.
//! `cargo bench -p grains-core --bench lattice -- [N_X N_Y N_Z] [STEPS]` (default 25 25 16 = 10,000, 1000 steps).

use grains_core::{Scene, Simulation};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let num = |i: usize, d: usize| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (nx, ny, nz, steps) = (num(0, 25), num(1, 25), num(2, 16), num(3, 1000) as u64);
    let a = 0.0021;
    // Box and lattice as shared/peers/gen_lattice.py: centres at (i + ½) a, box n a (+ 2 mm in z).
    let (lx, ly, lz) = (nx as f64 * a, ny as f64 * a, nz as f64 * a + 0.002);
    let text = format!(
        r#"[simulation]
time_step = 1e-5
steps = {steps}
gravity = [0.0, 0.0, -9.81]
normal_damping = "formula"
[[material]]
name = "glass"
density = 2500.0
normal_stiffness = 200.0
restitution = 0.5
sliding_friction = 0.5
rolling_friction = 0.1
[[wall]]
point = [0, 0, 0]
normal = [1, 0, 0]
[[wall]]
point = [{lx}, 0, 0]
normal = [-1, 0, 0]
[[wall]]
point = [0, 0, 0]
normal = [0, 1, 0]
[[wall]]
point = [0, {ly}, 0]
normal = [0, -1, 0]
[[wall]]
point = [0, 0, 0]
normal = [0, 0, 1]
[[wall]]
point = [0, 0, {lz}]
normal = [0, 0, -1]
[[lattice]]
min = [0.00005, 0.00005, 0.00005]
max = [{}, {}, {}]
spacing = {a}
radius = 0.001
random_velocity = 0.1
seed = 12345
"#,
        0.00205 + (nx as f64 - 0.5) * a,
        0.00205 + (ny as f64 - 0.5) * a,
        0.00205 + (nz as f64 - 0.5) * a
    );
    let scene = Scene::parse(&text, "lattice-bench").expect("bench scene");
    let n = scene.n_particles();
    for threads in [1, rayon::current_num_threads()] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(&scene);
            sim.compute_forces().unwrap();
            let t = Instant::now();
            sim.advance(steps).expect("bench runs");
            let s = t.elapsed().as_secs_f64();
            println!(
                "lattice {n} particles, {steps} steps, {threads} thread(s): {s:.3} s, {:.0} steps/s, {:.3e} particle-steps/s, {:.1} ns per particle-step per thread; {} list builds, {} contacts",
                steps as f64 / s,
                n as f64 * steps as f64 / s,
                s * threads as f64 / (n as f64 * steps as f64) * 1e9,
                sim.list.builds,
                sim.stats().contacts
            );
        });
    }
}
