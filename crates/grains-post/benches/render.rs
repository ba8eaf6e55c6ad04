//! Benchmark of the built-in renderer: one synthetic frame of 100 000 spheres (a box of spheres
//! packed on a floor, inside side walls), rendered at 1280×720 with the default settings (4
//! samples per pixel, beach-ball texture, sun and shadows, camera framed automatically).
//! Prints seconds for the BVH build, the render and the PNG encoding; writes the PNG to the
//! system temp folder so it can be looked at.
//!
//! `cargo bench -p grains-post --bench render` (release build). Figures, not a test.

use grains_core::{Frame, WallShape};
use grains_post::render::camera::PinholeCamera;
use grains_post::render::scene::{Bounds, Paint, RenderScene, Setup};
use grains_post::render::texture::Texture;
use grains_post::render::{encode_png, shade};
use std::sync::Arc;
use std::time::Instant;

/// xorshift64: reproducible jitter without a random-number crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 50 × 40 × 50 spheres of radius 5 mm ± 10 %, on a jittered grid of pitch 10 mm standing on
/// the floor y = 0, with random orientations and speeds.
fn packed_box() -> Frame {
    let (nx, ny, nz) = (50, 40, 50);
    let r = 0.005;
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut f = Frame::default();
    for j in 0..ny {
        for k in 0..nz {
            for i in 0..nx {
                let rad = r * (0.9 + 0.1 * rng.next());
                let jit = |g: &mut Rng| (g.next() - 0.5) * 0.1 * r;
                let p = [
                    r + 2.0 * r * i as f64 + jit(&mut rng),
                    rad + 2.0 * r * j as f64,
                    r + 2.0 * r * k as f64 + jit(&mut rng),
                ];
                // A random unit quaternion (uniform on S³ via normalised Gaussians-ish sums).
                let mut q = [0.0; 4];
                for c in q.iter_mut() {
                    *c = rng.next() + rng.next() + rng.next() - 1.5;
                }
                f.id.push(f.id.len() as u64);
                f.radius.push(rad);
                f.position.push(p);
                f.velocity.push([rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5]);
                f.angular_velocity.push([0.0; 3]);
                f.orientation.push(q);
                f.force.push([0.0; 3]);
                f.n_contacts.push(0);
                f.material.push(0);
            }
        }
    }
    f
}

/// CPU seconds used by this process so far (user + system), from /proc/self/stat on Linux
/// (clock ticks of 1/100 s, the usual USER_HZ); `None` elsewhere. With other jobs on the machine,
/// CPU time / threads is the wall time the render would take on idle cores.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let (w, h, samples) = (1280u32, 720u32, 4u32);
    let frame = packed_box();
    let n = frame.len();
    let l = 0.5; // box edge, m
    let walls = [
        WallShape::Plane { point: [0.0; 3], normal: [0.0, 1.0, 0.0] },
        WallShape::Plane { point: [0.0; 3], normal: [1.0, 0.0, 0.0] },
        WallShape::Plane { point: [l, 0.0, 0.0], normal: [-1.0, 0.0, 0.0] },
        WallShape::Plane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] },
        WallShape::Plane { point: [0.0, 0.0, l], normal: [0.0, 0.0, -1.0] },
    ];
    let up = [0.0, 1.0, 0.0];
    let mut bounds = Bounds::empty();
    bounds.add_frame(&frame, up);
    let camera = PinholeCamera::frame_box(bounds.lo, bounds.hi, up, 40.0, w, h).expect("camera");
    let paint = Paint::Texture(Arc::new(Texture::BeachBall));
    let setup = Setup::new(&bounds, &walls, [0.0, -9.81, 0.0], paint, camera.position);
    println!(
        "render bench: {n} spheres, {w}x{h}, {samples} samples/pixel, {} rayon threads",
        rayon::current_num_threads()
    );

    let mut builds = Vec::new();
    let mut renders = Vec::new();
    let mut last = None;
    for run in 0..4 {
        let t = Instant::now();
        let scene = RenderScene::build(&frame, &setup, &camera);
        let build_total = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let c0 = cpu_seconds();
        let img = shade::render(&scene, &camera, samples);
        let render = t.elapsed().as_secs_f64();
        let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a);
        // Run 0 warms caches and the thread pool; it is not counted.
        if run > 0 {
            builds.push(scene.bvh_seconds);
            renders.push(render);
        }
        println!(
            "  run {run}: BVH build {:.4} s (scene set-up in all {:.4} s), render {:.3} s wall, {} CPU{}",
            scene.bvh_seconds,
            build_total,
            render,
            cpu.map_or("?".to_string(), |c| format!("{c:.2} s")),
            if run == 0 { " (warm-up)" } else { "" }
        );
        last = Some(img);
    }
    let img = last.expect("rendered");
    let t = Instant::now();
    let png = encode_png(&img.rgb, w, h).expect("png");
    let encode = t.elapsed().as_secs_f64();
    let path = std::env::temp_dir().join("grains_render_bench.png");
    std::fs::write(&path, &png).expect("write png");
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (b, r) = (med(&mut builds), med(&mut renders));
    println!("median of 3: BVH build {b:.4} s, render {r:.3} s, frame total {:.3} s", b + r);
    println!("PNG encode {encode:.3} s, {} bytes -> {}", png.len(), path.display());
    let covered = img.coverage.iter().filter(|&&c| c > 0.0).count();
    println!("pixels showing a sphere: {covered} of {}", w * h);
}
