//! Time to encode and write one 100,000-particle `.vtp` frame, raw and zlib-compressed, against
//! the engine's time between frames (the lead's estimate: ~40 ms per step for 100k particles on
//! 2 cores, a frame every 100 steps, so ~4 s between frames).
//!
//! `cargo bench -p grains-core --bench vtp_write` (optionally `-- N_PARTICLES`).

use grains_core::output::vtp::{decode_particles_vtp, write_particles_vtp, VtpEncoder};
use grains_core::Frame;
use std::time::Instant;

/// A frame like a settling packing: positions on a jittered lattice, small random velocities.
fn frame(n: usize) -> Frame {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        // SplitMix64 (Steele, Lea, Flood 2014).
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let side = (n as f64).cbrt().ceil() as usize;
    let mut f = Frame { step: 12_300, time: 0.123, ..Frame::default() };
    for i in 0..n {
        let c = [i % side, (i / side) % side, i / (side * side)];
        f.id.push(i as u64);
        f.radius.push(0.005 * (1.0 + 0.1 * rnd()));
        f.position.push(c.map(|k| 0.011 * k as f64 + 0.001 * rnd()));
        f.velocity.push([0.1 * rnd(), 0.1 * rnd() - 0.3, 0.1 * rnd()]);
        f.angular_velocity.push([10.0 * rnd(), 10.0 * rnd(), 10.0 * rnd()]);
        let q = [1.0, 0.1 * rnd(), 0.1 * rnd(), 0.1 * rnd()];
        let l = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        f.orientation.push(q.map(|x| x / l));
        f.force.push([rnd() * 1e-2, rnd() * 1e-2 + 0.05, rnd() * 1e-2]);
        f.n_contacts.push(((rnd() + 0.5) * 8.0) as u32);
        f.material.push(0);
    }
    f
}

fn best_of(reps: usize, mut job: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        job();
        best = best.min(t.elapsed().as_secs_f64());
    }
    best * 1e3
}

fn main() {
    let n: usize = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(100_000);
    let f = frame(n);
    let dir = std::env::temp_dir().join(format!("grains-vtp-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let between_frames_ms = 40.0 * 100.0;
    println!("vtp_write: {n} particles, Float64; engine time between frames ≈ {between_frames_ms:.0} ms (40 ms/step × 100 steps)");
    println!("{:<22} {:>10} {:>12} {:>10} {:>14}", "case", "MB", "encode ms", "write ms", "% of frame gap");
    let mut buf = Vec::new();
    for (label, compress, level) in [("raw", false, 0), ("zlib level 1 (default)", true, 1), ("zlib level 6", true, 6)]
    {
        let mut enc = VtpEncoder::with_level(level);
        enc.encode_particles(&f, compress, &mut buf); // warm-up: buffers grow once
        let reps = if compress { 3 } else { 5 };
        let enc_ms = best_of(reps, || enc.encode_particles(&f, compress, &mut buf));
        let mb = buf.len() as f64 / 1e6;
        let back = decode_particles_vtp(&buf).expect("decodes");
        assert_eq!(back.position.len(), n);
        let path = dir.join(format!("bench_{level}.vtp"));
        // write_particles_vtp uses the default level; time it only where that is what it writes.
        let write_ms = if !compress || level == grains_core::output::vtp::DEFAULT_ZLIB_LEVEL {
            best_of(reps, || write_particles_vtp(&path, &f, compress).expect("write"))
        } else {
            f64::NAN
        };
        let total = if write_ms.is_nan() { enc_ms } else { write_ms };
        println!("{label:<22} {mb:>10.2} {enc_ms:>12.1} {write_ms:>10.1} {:>13.1}%", 100.0 * total / between_frames_ms);
    }
    let t = Instant::now();
    let bytes = std::fs::read(dir.join("bench_1.vtp")).expect("read back");
    let back = decode_particles_vtp(&bytes).expect("decode");
    println!(
        "read + decode of the compressed frame: {:.1} ms ({} particles)",
        t.elapsed().as_secs_f64() * 1e3,
        back.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
