//! The tracer: primary rays through stratified sub-pixel samples, nearest hit among spheres (BVH),
//! planes and wall triangles (a second BVH), a sun with shadow rays through the same BVH, a sky-dome ambient term, and a small
//! specular highlight on the spheres. Shading is in linear light; pixels are stored as sRGB.

use super::bvh::Scratch;
use super::camera::PinholeCamera;
use super::math::floor_i;
use super::scene::{PlaneR, RenderScene, TriR};
use super::texture::{linear_to_srgb, rgb8};
use glam::Vec3;
use rayon::prelude::*;

/// Sun irradiance on a surface facing it (linear units; 1 = full white).
const SUN: f32 = 0.95;
/// Sky (ambient) light on an upward-facing surface.
const SKY: f32 = 0.32;
/// Strength of the specular highlight on spheres.
const SPECULAR: f32 = 0.22;
/// Blinn–Phong exponent of the highlight.
const SHININESS: i32 = 48;

/// A rendered frame.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Row-major sRGB bytes, top row first.
    pub rgb: Vec<u8>,
    /// Per pixel, the fraction of its samples that hit a sphere (0..1).
    pub coverage: Vec<f32>,
}

/// A cheap integer hash (the finaliser of MurmurHash3) for reproducible sample jitter.
#[inline]
fn hash(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// Sub-pixel offsets in [0, 1)² of `samples` stratified samples: a kx × ky grid of cells (kx ≥ ky,
/// kx·ky ≥ samples), one jittered sample in each of the first `samples` cells. One sample is the
/// pixel centre.
pub fn sample_offsets(samples: u32, px: u32, py: u32) -> impl Iterator<Item = (f32, f32)> {
    let n = samples.max(1);
    let kx = (n as f32).sqrt().ceil() as u32;
    let ky = n.div_ceil(kx);
    let seed = hash(px.wrapping_mul(0x9e37_79b9) ^ py.wrapping_mul(0x7f4a_7c15));
    (0..n).map(move |s| {
        if n == 1 {
            return (0.5, 0.5);
        }
        let h1 = hash(seed ^ s.wrapping_mul(0x68e3_1da4));
        let h2 = hash(h1 ^ 0x1b87_3593);
        let jx = (h1 >> 8) as f32 / (1u32 << 24) as f32;
        let jy = (h2 >> 8) as f32 / (1u32 << 24) as f32;
        (((s % kx) as f32 + jx) / kx as f32, ((s / kx) as f32 + jy) / ky as f32)
    })
}

/// Linear → sRGB byte via a table (4096 steps over [0, 1]).
struct SrgbLut(Vec<u8>);

impl SrgbLut {
    fn new() -> SrgbLut {
        SrgbLut((0..4096).map(|i| (linear_to_srgb(i as f32 / 4095.0) * 255.0).round() as u8).collect())
    }
    #[inline]
    fn get(&self, c: f32) -> u8 {
        self.0[(c.clamp(0.0, 1.0) * 4095.0 + 0.5) as usize]
    }
}

/// What a primary ray sees.
struct Sample {
    colour: Vec3,
    sphere: bool,
}

/// Ray–plane: distance along unit `d` from the origin (camera) to the front face of `pl`, if the
/// hit lies in its clip box and before `tmax`.
#[inline]
fn hit_plane(pl: &PlaneR, d: Vec3, tmax: f32) -> Option<f32> {
    let dn = d.dot(pl.n);
    if dn >= -1e-7 {
        return None;
    }
    let t = pl.p.dot(pl.n) / dn;
    if !(t > 0.0 && t < tmax) {
        return None;
    }
    let x = d * t;
    for k in 0..3 {
        if k != pl.skip && (x[k] < pl.lo[k] || x[k] > pl.hi[k]) {
            return None;
        }
    }
    Some(t)
}

/// Ray–triangle (Möller & Trumbore 1997): distance along unit `d` from `o` to the triangle, if
/// beyond `tmin`. Both faces are hit; the tracer keeps only triangles facing the camera.
#[inline(always)]
fn ray_tri(o: Vec3, d: Vec3, tr: &TriR, tmin: f32) -> Option<f32> {
    let p = d.cross(tr.e2);
    let det = tr.e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tr.a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(tr.e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = tr.e2.dot(q) * inv;
    (t > tmin).then_some(t)
}

/// Background: a soft studio gradient from the horizon to the zenith.
#[inline]
fn sky(scene: &RenderScene, d: Vec3) -> Vec3 {
    let h = d.dot(scene.up);
    let horizon = rgb8(226, 229, 236);
    if h >= 0.0 {
        horizon.lerp(rgb8(150, 168, 198), h.min(1.0).sqrt())
    } else {
        horizon.lerp(rgb8(176, 178, 184), (-h).min(1.0).sqrt())
    }
}

/// Trace one primary ray from the camera along unit `d`; `pixel_angle` is the angular size of a
/// pixel (rad), used to fade the floor checker where tiles get smaller than pixels.
#[inline]
fn trace(scene: &RenderScene, d: Vec3, pixel_angle: f32, scratch: &mut Scratch) -> Sample {
    let o = Vec3::ZERO;
    let sphere_hit = scene.bvh.nearest(o, d, 0.0, f32::INFINITY, scratch);
    let mut tmax = sphere_hit.map_or(f32::INFINITY, |h| h.t);
    let mut plane = None;
    for pl in &scene.planes {
        if let Some(t) = hit_plane(pl, d, tmax) {
            tmax = t;
            plane = Some(pl);
        }
    }
    let tri = scene.tri_bvh.nearest_by(o, d, tmax, scratch, |k| ray_tri(o, d, &scene.tris[k as usize], 0.0));
    let l = scene.sun;
    let ambient = |n: Vec3| SKY * (0.7 + 0.3 * n.dot(scene.up));
    // A wall point x at distance t with unit normal n (towards the viewer), checker cell parity
    // `odd`, tile size 1/inv_tile and colours ca, cb: lit by the sun unless a sphere shadows it.
    let mut wall = |x: Vec3, t: f32, n: Vec3, odd: bool, inv_tile: f32, (ca, cb): (Vec3, Vec3)| {
        let ndl = n.dot(l).max(0.0);
        let lit = if ndl > 0.0 && !scene.bvh.occluded(x + n * (t * 1e-5), l, 0.0, f32::INFINITY, scratch) {
            ndl
        } else {
            0.0
        };
        // Contrast fades as a tile shrinks to a few pixels.
        let footprint = t * pixel_angle * inv_tile / (-d.dot(n)).max(0.05);
        let fade = (1.0 - (footprint - 0.25) / 0.5).clamp(0.0, 1.0);
        let mean = (ca + cb) * 0.5;
        let base = mean.lerp(if odd { cb } else { ca }, fade);
        Sample { colour: base * (SUN * lit + ambient(n)), sphere: false }
    };
    if let Some(h) = tri {
        let tr = &scene.tris[h.slot as usize];
        let x = d * h.t;
        // Checker in world coordinates on the two axes other than the normal's (on a floor
        // y = const: the planes' x–z checker).
        let c = x * scene.inv_tile + scene.phase3;
        let cells: i64 = (0..3).filter(|&k| k != tr.skip).map(|k| floor_i(c[k])).sum();
        let odd = (cells & 1) == 1;
        return wall(x, h.t, tr.n, odd, scene.inv_tile, (tr.ca, tr.cb));
    }
    if let Some(pl) = plane {
        let x = d * tmax;
        // Checker in world coordinates.
        let a = x.dot(pl.e1) * pl.inv_tile + pl.phase.0;
        let b = x.dot(pl.e2) * pl.inv_tile + pl.phase.1;
        let odd = ((floor_i(a) + floor_i(b)) & 1) == 1;
        return wall(x, tmax, pl.n, odd, pl.inv_tile, (pl.ca, pl.cb));
    }
    let Some(h) = sphere_hit else {
        return Sample { colour: sky(scene, d), sphere: false };
    };
    let ball = &scene.bvh.spheres[h.slot as usize];
    let x = d * h.t;
    let n = ((x - ball.c) * (1.0 / ball.r)).normalize();
    let base = match &scene.texture {
        Some(tex) => tex.sample(scene.to_body[h.slot as usize] * n),
        None => scene.colour[h.slot as usize],
    };
    let ndl = n.dot(l).max(0.0);
    let lit = if ndl > 0.0 && !scene.bvh.occluded(x + n * (ball.r * 1e-3), l, 0.0, f32::INFINITY, scratch) {
        ndl
    } else {
        0.0
    };
    let mut c = base * (SUN * lit + ambient(n));
    if lit > 0.0 {
        // l − d is zero only for a view ray pointing straight at the sun: no highlight then, not NaN.
        let half = (l - d).normalize_or_zero();
        c += SPECULAR * n.dot(half).max(0.0).powi(SHININESS);
    }
    Sample { colour: c, sphere: true }
}

/// Render `scene` through `camera` with `samples` stratified samples per pixel, rows in parallel.
pub fn render(scene: &RenderScene, camera: &PinholeCamera, samples: u32) -> Rendered {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let basis = camera.ray_basis();
    let pixel_angle = (1.0 / camera.focal_px()) as f32;
    let lut = SrgbLut::new();
    let mut rgb = vec![0u8; w * h * 3];
    let mut coverage = vec![0f32; w * h];
    let inv_n = 1.0 / samples.max(1) as f32;
    rgb.par_chunks_mut(w * 3).zip(coverage.par_chunks_mut(w)).enumerate().for_each(|(j, (row, cov))| {
        let mut scratch = Scratch::new();
        for i in 0..w {
            let mut acc = Vec3::ZERO;
            let mut hits = 0u32;
            for (sx, sy) in sample_offsets(samples, i as u32, j as u32) {
                let d = basis.dir(i as f32 + sx, j as f32 + sy);
                let s = trace(scene, d, pixel_angle, &mut scratch);
                acc += s.colour;
                hits += s.sphere as u32;
            }
            let c = acc * inv_n;
            row[3 * i] = lut.get(c.x);
            row[3 * i + 1] = lut.get(c.y);
            row[3 * i + 2] = lut.get(c.z);
            cov[i] = hits as f32 * inv_n;
        }
    });
    Rendered { width: w, height: h, rgb, coverage }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stratified_offsets_put_one_sample_in_each_cell() {
        // 4 samples: a 2×2 grid, one sample in each quarter of the pixel.
        let mut cells = [0; 4];
        for (x, y) in sample_offsets(4, 17, 3) {
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(x >= 0.5) as usize + 2 * (y >= 0.5) as usize] += 1;
        }
        assert_eq!(cells, [1, 1, 1, 1]);
        assert_eq!(sample_offsets(1, 5, 5).collect::<Vec<_>>(), vec![(0.5, 0.5)]);
        assert_eq!(sample_offsets(9, 5, 5).count(), 9);
    }
}
