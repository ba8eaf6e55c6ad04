//! Wall time of the tutorial case, 30000 steps with all its files (motion_data.txt, 300 VTK and VTP
//! frames, stats.csv). Target: under 0.1 s in a release build. `cargo bench -p grains-core --bench tutorial`.

use grains_core::output::folder::FolderMode;
use grains_core::run::{run_scene, RunOptions};
use grains_core::Scene;
use std::time::Instant;

fn main() {
    let scene = Scene::tutorial();
    let dir = std::env::temp_dir().join(format!("grains-bench-tutorial-{}", std::process::id()));
    let mut times = Vec::new();
    for _ in 0..7 {
        let t = Instant::now();
        // Each run replaces the one before it in the same folder.
        let mut quiet = |_: &str| {};
        let opts = RunOptions { mode: FolderMode::Force, ..RunOptions::new(&mut quiet) };
        run_scene(&scene, &dir, opts).expect("tutorial runs");
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "tutorial case (30000 steps, all files): min {:.4} s, median {:.4} s, max {:.4} s over {} runs (target < 0.1 s)",
        times[0],
        times[times.len() / 2],
        times[times.len() - 1],
        times.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
