//! `grains export blender` on a synthetic run folder of 10,000 particles and 50 frames: prints the
//! export time and the file size, for the shared sphere mesh (the default) and one mesh per particle.
//!
//! `cargo bench -p grains-post --bench gltf_export [-- N_PARTICLES N_FRAMES]`
//! Set `GRAINS_BENCH_KEEP=DIR` to keep the run folders (`DIR/shared`, `DIR/per_particle`) for timing
//! Blender's import (scripts/realtools/blender.sh does that).

use grains_core::output::vtp::{write_particles_vtp, write_pvd};
use grains_core::Frame;
use grains_post::gltf::{run, write_scene, GltfArgs, SceneOptions, Track};
use std::path::Path;
use std::time::Instant;

/// Lattice scene whose particles the frames move: 25 × 20 × 20 spheres of r = 0.01 m at 0.025 m.
fn scene_text(n: usize) -> String {
    let nx = 25usize;
    let layers = n.div_ceil(nx * 20);
    format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 5000\ngravity = [0.0, -9.81, 0.0]\n\n\
         [[material]]\nname = \"glass\"\ndensity = 2500.0\nnormal_stiffness = 1e5\nrestitution = 0.5\nsliding_friction = 0.3\n\n\
         [[wall]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n\
         [[lattice]]\nmin = [0.0, 0.0, 0.0]\nmax = [{}, {}, 0.5]\nspacing = 0.025\nradius = 0.01\n",
        0.025 * nx as f64 - 0.004,
        0.025 * layers as f64 - 0.004
    )
}

/// Frame k of the synthetic run: the lattice drifting in x, falling and spinning about z.
fn frame(n: usize, k: usize) -> Frame {
    let t = k as f64 * 1e-3;
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let (ix, iy, iz) = (i % 25, (i / 25) % 20, i / 500);
            [
                0.01 + 0.025 * ix as f64 + 0.2 * t,
                0.01 + 0.025 * iy as f64 + (0.5 - 4.9 * t) * t,
                0.01 + 0.025 * iz as f64,
            ]
        })
        .collect();
    let q: Vec<[f64; 4]> = (0..n)
        .map(|i| {
            let a = 0.5 * (20.0 + i as f64 * 1e-3) * t;
            [a.cos(), 0.0, 0.0, a.sin()]
        })
        .collect();
    Frame {
        step: k as u64 * 100,
        time: t,
        id: (0..n as u64).collect(),
        radius: vec![0.01; n],
        position: pos,
        velocity: vec![[0.2, 0.0, 0.0]; n],
        angular_velocity: vec![[0.0, 0.0, 20.0]; n],
        orientation: q,
        force: vec![[0.0; 3]; n],
        n_contacts: vec![0; n],
        material: vec![0; n],
    }
}

fn write_run(dir: &Path, n: usize, nf: usize) {
    std::fs::create_dir_all(dir.join("particles")).unwrap();
    std::fs::write(dir.join("scene.toml"), scene_text(n)).unwrap();
    let mut entries = Vec::new();
    for k in 0..nf {
        let name = format!("particles_{k:04}.vtp");
        write_particles_vtp(&dir.join("particles").join(&name), &frame(n, k), false).unwrap();
        entries.push((k as f64 * 1e-3, format!("particles/{name}")));
    }
    write_pvd(&dir.join("particles.pvd"), &entries).unwrap();
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let n: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let nf: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let keep = std::env::var_os("GRAINS_BENCH_KEEP").map(std::path::PathBuf::from);
    let base =
        keep.clone().unwrap_or_else(|| std::env::temp_dir().join(format!("grains-gltf-bench-{}", std::process::id())));
    for (label, per_particle) in [("shared", false), ("per_particle", true)] {
        let dir = base.join(label);
        let t = Instant::now();
        write_run(&dir, n, nf);
        let t_write = t.elapsed().as_secs_f64();
        let gargs = GltfArgs {
            dir: dir.clone(),
            speed: "1".into(),
            every: 1,
            fps: 50,
            width: 320,
            height: 180,
            engine: "WORKBENCH".into(),
            color_by: None,
            texture: None,
            mp4: None,
            segments: 32,
            scene_camera: false,
            mesh_per_particle: per_particle,
            no_walls: false,
        };
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            run(&gargs).expect("export");
            best = best.min(t.elapsed().as_secs_f64());
        }
        let size = std::fs::metadata(dir.join("blender/scene.glb")).unwrap().len();
        println!(
            "gltf_export {label}: {n} particles x {nf} frames: export {best:.3} s (best of 3, includes reading {nf} .vtp), \
             scene.glb {:.2} MB; run folder written in {t_write:.2} s",
            size as f64 / 1e6
        );
    }
    // The exporter alone, from frames in memory (no .vtp reading).
    let frames: Vec<Frame> = (0..nf).map(|k| frame(n, k)).collect();
    let out = base.join("memory.glb");
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let mut track = Track::new(&frames[0], nf).unwrap();
        for f in &frames[1..] {
            track.push(f).unwrap();
        }
        write_scene(&track, &SceneOptions::default(), &out).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("gltf_export in memory: track + write_scene {best:.3} s (best of 3)");
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&base);
    }
}
