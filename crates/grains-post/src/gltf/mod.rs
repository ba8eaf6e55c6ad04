//! `grains export blender DIR`: the run as an animated glTF 2.0 binary, `DIR/blender/scene.glb`,
//! and a Blender script `DIR/blender/open.py` that opens it ready to render.
//!
//! The scene (glTF 2.0 specification, Khronos, 2021):
//! - one unit UV-sphere mesh shared by every particle node (instancing: a node's scale is its radius,
//!   m), textured with a built-in checker PNG so that spin shows;
//! - per particle an animation channel for translation (m) and one for rotation (unit quaternion,
//!   glTF order `[x, y, z, w]`), keyed at every output frame with LINEAR interpolation; key times are
//!   simulation time in seconds divided by `--speed`, so playback runs at simulation speed by default;
//! - each plane wall as a square clipped to the region the particles visit, each finite wall (box,
//!   cylinder, cone, disc, STL mesh) as its triangles (a double-sided mesh, normals left to the
//!   importer), drawn where they are at t = 0; a moving wall's node is keyed like a particle's, with
//!   its rigid motion at each output time;
//! - a perspective camera looking along −z at the x–y plane, framing that region, and a sun
//!   (KHR_lights_punctual directional light).
//!
//! Coordinates are written as they are: glTF is Y-up metres, and the tutorial's scenes already use
//! y up (gravity −y). Blender's importer turns glTF (x, y, z) into Blender (x, −z, y).
//!
//! Written by hand with serde_json rather than with the `gltf-json` crate: the JSON is a few dozen
//! objects; `gltf-json` is a reader-oriented type model (`Checked<T>` wrappers, names and
//! KHR_lights_punctual behind features, a proc-macro dependency) and still leaves the GLB
//! container to the caller, so it would add code and build time, not remove them.

mod glb;

use crate::{PostError, RunDir};
use grains_core::output::atomic::{write_atomic, AtomicFile};
use grains_core::scene::Camera;
use grains_core::{Frame, WallShape};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub use glb::{CHUNK_BIN, CHUNK_JSON, MAGIC};

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct GltfArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
    /// Playback speed relative to the simulation: glTF time = simulation time / SPEED
    /// (0.1 plays ten times slower than real time).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Keep every N-th output frame (the last frame is always kept).
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Frames per second that open.py sets in Blender.
    #[arg(long, default_value_t = 50)]
    pub fps: u32,
    /// Render width that open.py sets, pixels (also the camera's aspect ratio).
    #[arg(long, default_value_t = 960)]
    pub width: u32,
    /// Render height that open.py sets, pixels.
    #[arg(long, default_value_t = 540)]
    pub height: u32,
    /// Render engine that open.py sets: EEVEE, WORKBENCH or CYCLES.
    #[arg(long, default_value = "EEVEE")]
    pub engine: String,
    /// Segments around the sphere mesh (its rings are half as many).
    #[arg(long, default_value_t = 32)]
    pub segments: u32,
    /// Use the scene's [camera] instead of a camera framing the run.
    #[arg(long)]
    pub scene_camera: bool,
    /// Give every particle its own mesh instead of sharing one (slower to load; for comparison).
    #[arg(long)]
    pub mesh_per_particle: bool,
    /// Leave the walls out.
    #[arg(long)]
    pub no_walls: bool,
}

/// Particle motion gathered from the frames, laid out node by node for the animation accessors.
#[derive(Debug, Clone)]
pub struct Track {
    /// Particle ids, in node order (the first frame's order).
    pub ids: Vec<u64>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Material index.
    pub material: Vec<u32>,
    /// Frame times, s (simulation time).
    pub times: Vec<f64>,
    /// Positions, m, as f32: `[node][frame][x, y, z]` flattened.
    pub translation: Vec<f32>,
    /// Orientations as glTF quaternions `[x, y, z, w]`: `[node][frame][4]` flattened; the sign of
    /// each key is chosen nearest the previous key so that interpolation never takes the long way.
    pub rotation: Vec<f32>,
    /// Lower corner of the box around every sphere in every frame, m.
    pub lo: [f64; 3],
    /// Upper corner of that box, m.
    pub hi: [f64; 3],
    /// Particle-frames where a particle of the first frame was absent (held at its last pose).
    pub missing: usize,
    /// Particles that appeared after the first frame (not animated).
    pub extra: usize,
    n_frames: usize,
    index: HashMap<u64, usize>,
}

impl Track {
    /// Start a track for `n_frames` frames, the first of which is `first`.
    pub fn new(first: &Frame, n_frames: usize) -> Result<Track, PostError> {
        let n = first.len();
        if first.id.len() != n || first.radius.len() != n || first.orientation.len() != n {
            return Err(PostError::Usage("frame arrays of unequal length".into()));
        }
        let index = first.id.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let mut t = Track {
            ids: first.id.clone(),
            radius: first.radius.clone(),
            material: if first.material.len() == n { first.material.clone() } else { vec![0; n] },
            times: Vec::with_capacity(n_frames),
            translation: vec![0.0; n * n_frames * 3],
            rotation: vec![0.0; n * n_frames * 4],
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            missing: 0,
            extra: 0,
            n_frames,
            index,
        };
        t.push(first)?;
        Ok(t)
    }

    /// Number of particles (nodes).
    pub fn n_particles(&self) -> usize {
        self.ids.len()
    }

    /// Number of frames pushed so far.
    pub fn n_frames(&self) -> usize {
        self.times.len()
    }

    /// Add the next frame.
    pub fn push(&mut self, frame: &Frame) -> Result<(), PostError> {
        let k = self.times.len();
        if k >= self.n_frames {
            return Err(PostError::Usage(format!("more than the {} frames announced", self.n_frames)));
        }
        let (nf, n) = (self.n_frames, self.ids.len());
        if frame.position.len() != frame.id.len() || frame.orientation.len() != frame.id.len() {
            return Err(PostError::Usage(format!("frame at t = {} s: arrays of unequal length", frame.time)));
        }
        let same_order = frame.id == self.ids;
        let mut seen = vec![same_order; n];
        for j in 0..frame.len() {
            let i = if same_order {
                j
            } else {
                match self.index.get(&frame.id[j]) {
                    Some(&i) => {
                        seen[i] = true;
                        i
                    }
                    None => {
                        self.extra += 1;
                        continue;
                    }
                }
            };
            let p = frame.position[j];
            let r = self.radius[i];
            let slot = (i * nf + k) * 3;
            for (a, &c) in p.iter().enumerate() {
                self.lo[a] = self.lo[a].min(c - r);
                self.hi[a] = self.hi[a].max(c + r);
                self.translation[slot + a] = c as f32;
            }
            let [w, x, y, z] = frame.orientation[j];
            let norm = (w * w + x * x + y * y + z * z).sqrt();
            let mut q = if norm > 0.0 && norm.is_finite() {
                [(x / norm) as f32, (y / norm) as f32, (z / norm) as f32, (w / norm) as f32]
            } else {
                [0.0, 0.0, 0.0, 1.0]
            };
            if k > 0 {
                let prev = &self.rotation[(i * nf + k - 1) * 4..(i * nf + k) * 4];
                if prev.iter().zip(&q).map(|(a, b)| a * b).sum::<f32>() < 0.0 {
                    q = q.map(|c| -c);
                }
            }
            self.rotation[(i * nf + k) * 4..(i * nf + k + 1) * 4].copy_from_slice(&q);
        }
        for i in (0..n).filter(|&i| !seen[i]) {
            self.missing += 1;
            let (src, dst) = ((i * nf + k.max(1) - 1), (i * nf + k));
            if k > 0 {
                self.translation.copy_within(src * 3..src * 3 + 3, dst * 3);
                self.rotation.copy_within(src * 4..src * 4 + 4, dst * 4);
            } else {
                self.rotation[dst * 4 + 3] = 1.0;
            }
        }
        self.times.push(frame.time);
        Ok(())
    }
}

/// What to put into the scene besides the particles.
#[derive(Debug, Clone)]
pub struct SceneOptions {
    /// Playback speed: glTF time = simulation time / speed.
    pub speed: f64,
    /// Segments around the sphere (rings = segments / 2).
    pub segments: u32,
    /// One mesh per particle instead of one shared mesh.
    pub mesh_per_particle: bool,
    /// Camera aspect ratio, width / height.
    pub aspect: f64,
    /// Use this camera instead of framing the run.
    pub camera: Option<Camera>,
    /// Walls to draw (planes and meshes, m), at the start of the run.
    pub walls: Vec<WallShape>,
    /// Whether the scene's walls move (they are still drawn as in `walls`; the summary says so).
    pub walls_move: bool,
    /// Per wall of `walls`: `None` when it stands still, else its rigid motion from its position in
    /// `walls` at each of the track's frames: (translation m, rotation quaternion x, y, z, w).
    pub wall_poses: Vec<Option<Vec<RigidKey>>>,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            speed: 1.0,
            segments: 32,
            mesh_per_particle: false,
            aspect: 16.0 / 9.0,
            camera: None,
            walls: Vec::new(),
            walls_move: false,
            wall_poses: Vec::new(),
        }
    }
}

/// A rigid motion key: translation (m) and rotation quaternion (x, y, z, w).
pub type RigidKey = ([f64; 3], [f64; 4]);

/// For each wall drawn at t = 0 (the order of `Scene::wall_shapes`): `None` if it stands still, else
/// its rigid motion since t = 0 at each of `times` (s): x(t) = R x(0) + t, as (t in m, R as x, y, z, w).
pub fn wall_poses(scene: &grains_core::Scene, times: &[f64]) -> Vec<Option<Vec<RigidKey>>> {
    scene
        .walls
        .iter()
        .filter(|w| w.present(0.0))
        .map(|w| {
            w.moves().then(|| {
                let p0 = w.pose_at(0.0).pose;
                times
                    .iter()
                    .map(|&t| {
                        let pt = w.pose_at(t).pose;
                        let r = pt.rotation * p0.rotation.inverse();
                        let tr = pt.translation - r * p0.translation;
                        (tr.to_array(), [r.x, r.y, r.z, r.w])
                    })
                    .collect()
            })
        })
        .collect()
}

/// Vertical field of view of the framing camera, rad (40°, as the tutorial's camera).
pub const CAMERA_YFOV: f64 = 40.0 * std::f64::consts::PI / 180.0;
/// Direction the sun shines along (not normalised): down, away from the camera and to the right.
pub const SUN_DIRECTION: [f64; 3] = [0.35, -1.0, -0.6];
/// Sun illuminance, lux (Blender's importer divides by 683 lm/W: about 2.9 W/m²).
pub const SUN_LUX: f64 = 2000.0;

/// A unit UV sphere with poles on ±y: positions (= normals), texture coordinates and triangle
/// indices, counter-clockwise seen from outside. `segments + 1` vertices a ring (the seam is
/// doubled so the texture wraps), `rings + 1` rings.
pub fn uv_sphere(segments: u32, rings: u32) -> (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<u32>) {
    let (s, r) = (segments.max(3), rings.max(2));
    let mut pos = Vec::with_capacity(((s + 1) * (r + 1)) as usize);
    let mut uv = Vec::with_capacity(pos.capacity());
    for j in 0..=r {
        let theta = std::f64::consts::PI * j as f64 / r as f64;
        for i in 0..=s {
            let phi = 2.0 * std::f64::consts::PI * i as f64 / s as f64;
            let p = [theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin()];
            // Exact poles and seam, so the mesh is closed to the last bit.
            let p = p.map(|c| if c.abs() < 1e-15 { 0.0 } else { c });
            pos.push(p.map(|c| c as f32));
            uv.push([i as f32 / s as f32, j as f32 / r as f32]);
        }
    }
    let mut idx = Vec::new();
    for j in 0..r {
        for i in 0..s {
            let a = j * (s + 1) + i;
            let b = a + s + 1;
            // The first ring's (a, b, a+1) and the last ring's (a+1, b, b+1) have two vertices on a pole.
            if j != 0 {
                idx.extend([a, b, a + 1]);
            }
            if j != r - 1 {
                idx.extend([a + 1, b, b + 1]);
            }
        }
    }
    (pos, uv, idx)
}

/// Checker texture size, pixels (width, height): equirectangular, so squares on the sphere.
pub const TEXTURE_SIZE: (u32, u32) = (512, 256);
/// Checker squares around the sphere and from pole to pole.
pub const CHECKER: (u32, u32) = (8, 4);
/// The checker's two colours (sRGB).
pub const CHECKER_COLOURS: [[u8; 3]; 2] = [[232, 118, 38], [246, 238, 222]];

/// The particle texture as PNG: an 8 × 4 checker in two colours.
pub fn checker_png() -> Result<Vec<u8>, PostError> {
    let (w, h) = TEXTURE_SIZE;
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        let cx = x * CHECKER.0 / w;
        let cy = y * CHECKER.1 / h;
        image::Rgb(CHECKER_COLOURS[((cx + cy) % 2) as usize])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| PostError::External(format!("encoding texture PNG: {e}")))?;
    Ok(out.into_inner())
}

fn norm3(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / n)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Quaternion `[x, y, z, w]` of the rotation matrix with columns `c` (Shepperd's method).
fn quat_from_columns(c: [[f64; 3]; 3]) -> [f64; 4] {
    let m = |r: usize, k: usize| c[k][r];
    let tr = m(0, 0) + m(1, 1) + m(2, 2);
    let q = if tr > 0.0 {
        let s = (tr + 1.0).sqrt() * 2.0;
        [(m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s, 0.25 * s]
    } else if m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2) {
        let s = (1.0 + m(0, 0) - m(1, 1) - m(2, 2)).sqrt() * 2.0;
        [0.25 * s, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s, (m(2, 1) - m(1, 2)) / s]
    } else if m(1, 1) > m(2, 2) {
        let s = (1.0 + m(1, 1) - m(0, 0) - m(2, 2)).sqrt() * 2.0;
        [(m(0, 1) + m(1, 0)) / s, 0.25 * s, (m(1, 2) + m(2, 1)) / s, (m(0, 2) - m(2, 0)) / s]
    } else {
        let s = (1.0 + m(2, 2) - m(0, 0) - m(1, 1)).sqrt() * 2.0;
        [(m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, 0.25 * s, (m(1, 0) - m(0, 1)) / s]
    };
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// Rotation `[x, y, z, w]` that turns a node's −z (where glTF cameras and lights point) along
/// `forward`, with its +y as near `up` as possible.
pub fn look_rotation(forward: [f64; 3], up: [f64; 3]) -> [f64; 4] {
    let f = norm3(forward);
    let mut right = cross(f, up);
    if dot(right, right) < 1e-24 {
        // `up` along `forward`: any perpendicular will do.
        right = cross(f, if f[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] });
    }
    let right = norm3(right);
    let y = cross(right, f);
    quat_from_columns([right, y, f.map(|c| -c)])
}

/// Camera placement: eye position (m), rotation `[x, y, z, w]`, vertical field of view (rad),
/// near and far clip distances (m).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraPose {
    /// Eye position, m.
    pub position: [f64; 3],
    /// Node rotation `[x, y, z, w]`.
    pub rotation: [f64; 4],
    /// Vertical field of view, rad.
    pub yfov: f64,
    /// Near clip distance, m.
    pub znear: f64,
    /// Far clip distance, m.
    pub zfar: f64,
}

/// A camera on the +z side looking along −z, centred on the box `lo..hi` (m) and far enough that
/// the box's front face fits in the view with a 15 % margin, at field of view [`CAMERA_YFOV`].
pub fn framing_camera(lo: [f64; 3], hi: [f64; 3], aspect: f64) -> CameraPose {
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let half_h = (0.5 * (hi[1] - lo[1])).max(0.5 * (hi[0] - lo[0]) / aspect) * 1.15;
    let half_h = if half_h > 0.0 && half_h.is_finite() { half_h } else { 1.0 };
    let dist = half_h / (0.5 * CAMERA_YFOV).tan();
    let depth = (hi[2] - lo[2]).max(0.0);
    CameraPose {
        position: [c[0], c[1], hi[2] + dist],
        rotation: [0.0, 0.0, 0.0, 1.0],
        yfov: CAMERA_YFOV,
        znear: dist * 0.01,
        zfar: (dist + depth) * 100.0,
    }
}

fn scene_camera(cam: &Camera, lo: [f64; 3], hi: [f64; 3]) -> CameraPose {
    let fwd = [cam.look_at[0] - cam.position[0], cam.look_at[1] - cam.position[1], cam.look_at[2] - cam.position[2]];
    let dist = dot(fwd, fwd).sqrt().max(1e-9);
    let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max);
    CameraPose {
        position: cam.position,
        rotation: look_rotation(fwd, cam.up),
        yfov: cam.fov_deg.to_radians(),
        znear: dist * 0.01,
        zfar: (dist + size) * 100.0,
    }
}

/// Corners (m) of the square drawn for a plane wall: centred at the projection of the box's centre
/// onto the plane, side 1.5 × the box's diagonal, so it reaches past everything the particles visit.
pub fn wall_quad(point: [f64; 3], normal: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> [[f64; 3]; 4] {
    let n = norm3(normal);
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
    let d = dot([c[0] - point[0], c[1] - point[1], c[2] - point[2]], n);
    let c = [c[0] - d * n[0], c[1] - d * n[1], c[2] - d * n[2]];
    let diag = ((0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>()).sqrt();
    let half = 0.75 * diag.max(1e-3);
    let e = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = norm3(cross(n, e));
    let v = cross(n, u);
    let corner = |a: f64, b: f64| [0, 1, 2].map(|k| c[k] + half * (a * u[k] + b * v[k]));
    // u × v = n: (−,−), (+,−), (+,+), (−,+) runs counter-clockwise seen from the normal's side.
    [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)]
}

fn min_max3(v: &[[f32; 3]]) -> (Value, Value) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in v {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (json!(lo), json!(hi))
}

fn vec3_bytes(v: &[[f32; 3]]) -> Vec<u8> {
    v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect()
}

/// Tint of material `k` multiplied onto the checker texture, so that materials tell apart.
fn tint(k: u32) -> [f64; 4] {
    const T: [[f64; 4]; 6] = [
        [1.0, 1.0, 1.0, 1.0],
        [0.45, 0.65, 1.0, 1.0],
        [0.55, 0.95, 0.55, 1.0],
        [1.0, 0.5, 0.8, 1.0],
        [0.8, 0.8, 0.35, 1.0],
        [0.6, 0.6, 0.6, 1.0],
    ];
    T[k as usize % T.len()]
}

/// Name of the node of the particle with this id (Blender names its object the same).
pub fn particle_node_name(id: u64) -> String {
    format!("particle_{id}")
}

/// What [`write_scene`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSummary {
    /// File size, bytes.
    pub bytes: u64,
    /// Size of the JSON chunk, bytes.
    pub json_bytes: usize,
    /// Animation start and end, glTF seconds.
    pub time_range: (f64, f64),
    /// Number of keyframes per channel.
    pub n_keys: usize,
    /// Number of particle nodes.
    pub n_particles: usize,
    /// Number of wall nodes (one per drawn wall).
    pub n_walls: usize,
    /// A note for the user about the walls, when they move: they are drawn at their start position.
    pub walls_note: Option<String>,
}

/// Write the GLB of `track` to `path` (atomically).
pub fn write_scene(track: &Track, opts: &SceneOptions, path: &Path) -> Result<SceneSummary, PostError> {
    let nf = track.n_frames();
    if nf != track.n_frames {
        return Err(PostError::Usage(format!("track has {nf} of its {} frames", track.n_frames)));
    }
    if !(opts.speed > 0.0 && opts.speed.is_finite()) {
        return Err(PostError::Usage(format!("--speed {}: must be a positive number", opts.speed)));
    }
    // Key times: glTF wants them ≥ 0 and strictly increasing (spec 3.11, "Animations").
    let times: Vec<f32> = track.times.iter().map(|t| (t / opts.speed) as f32).collect();
    if let Some(t) = times.first().filter(|t| **t < 0.0) {
        return Err(PostError::Usage(format!("frame time {t} s is negative: glTF animations start at 0")));
    }
    if let Some(k) = (1..nf).find(|&k| times[k] <= times[k - 1]) {
        return Err(PostError::Usage(format!(
            "frames {} and {k} have times {} s and {} s, not increasing in single precision (try --every N)",
            k - 1,
            track.times[k - 1],
            track.times[k]
        )));
    }
    let n = track.n_particles();
    // Moving walls' keys (translation, rotation per frame), here so that they outlive the buffer.
    let wall_keys: Vec<Option<(Vec<f32>, Vec<f32>)>> = opts
        .wall_poses
        .iter()
        .map(|p| {
            p.as_ref().filter(|p| p.len() == track.times.len()).map(|p| {
                (
                    p.iter().flat_map(|(t, _)| t.map(|x| x as f32)).collect(),
                    p.iter().flat_map(|(_, q)| q.map(|x| x as f32)).collect(),
                )
            })
        })
        .collect();
    let mut bin = glb::Bin::new();
    let mut accessors: Vec<Value> = Vec::new();
    let mut add_accessor = |acc: Value| {
        accessors.push(acc);
        accessors.len() - 1
    };

    // The sphere.
    let rings = (opts.segments / 2).max(2);
    let (pos, uv, idx) = uv_sphere(opts.segments, rings);
    let (pmin, pmax) = min_max3(&pos);
    let v = bin.bytes(vec3_bytes(&pos), Some(glb::ARRAY_BUFFER));
    let a_pos = add_accessor(
        json!({"bufferView": v, "componentType": 5126, "count": pos.len(), "type": "VEC3", "min": pmin, "max": pmax}),
    );
    let v = bin.bytes(vec3_bytes(&pos), Some(glb::ARRAY_BUFFER));
    let a_nrm = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": pos.len(), "type": "VEC3"}));
    let v = bin.bytes(uv.iter().flatten().flat_map(|c| c.to_le_bytes()).collect(), Some(glb::ARRAY_BUFFER));
    let a_uv = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": uv.len(), "type": "VEC2"}));
    let (ibytes, itype) = if pos.len() <= u16::MAX as usize {
        (idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(), 5123)
    } else {
        (idx.iter().flat_map(|&i| i.to_le_bytes()).collect(), 5125)
    };
    let v = bin.bytes(ibytes, Some(glb::ELEMENT_ARRAY_BUFFER));
    let a_idx = add_accessor(json!({"bufferView": v, "componentType": itype, "count": idx.len(), "type": "SCALAR"}));
    let v_img = bin.bytes(checker_png()?, None);

    // Materials: one per particle material used, all with the checker; then the walls' grey.
    let mut used: Vec<u32> = track.material.clone();
    used.sort_unstable();
    used.dedup();
    let mut materials: Vec<Value> = used
        .iter()
        .map(|&m| {
            json!({"name": format!("particle_material_{m}"), "pbrMetallicRoughness": {
                "baseColorTexture": {"index": 0}, "baseColorFactor": tint(m), "metallicFactor": 0.0, "roughnessFactor": 0.55}})
        })
        .collect();
    let wall_material = materials.len();
    materials.push(json!({"name": "wall", "pbrMetallicRoughness": {"baseColorFactor": [0.55, 0.57, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}}));
    // Mesh walls: their triangles' winding need not be consistent (STL files), so both faces show.
    let mesh_wall_material = materials.len();
    materials.push(json!({"name": "wall_mesh", "doubleSided": true, "pbrMetallicRoughness": {"baseColorFactor": [0.55, 0.57, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}}));
    let sphere_mesh = |m: u32, name: String| {
        let mi = used.binary_search(&m).unwrap_or(0);
        json!({"name": name, "primitives": [{"attributes": {"POSITION": a_pos, "NORMAL": a_nrm, "TEXCOORD_0": a_uv}, "indices": a_idx, "material": mi, "mode": 4}]})
    };
    let mut meshes: Vec<Value> = Vec::new();
    let mut mesh_of_material: HashMap<u32, usize> = HashMap::new();
    if !opts.mesh_per_particle {
        for &m in &used {
            mesh_of_material.insert(m, meshes.len());
            meshes.push(sphere_mesh(m, if used.len() == 1 { "sphere".into() } else { format!("sphere_{m}") }));
        }
    }

    // Animation data: one input accessor shared by every sampler; per particle one output accessor
    // for translation and one for rotation, each in its own tightly packed buffer view
    // (non-vertex buffer views must not have a byteStride, spec 3.6.2.4).
    let v = bin.bytes(times.iter().flat_map(|t| t.to_le_bytes()).collect(), None);
    let a_time = add_accessor(
        json!({"bufferView": v, "componentType": 5126, "count": nf, "type": "SCALAR", "min": [times[0]], "max": [times[nf - 1]]}),
    );
    let mut nodes: Vec<Value> = Vec::with_capacity(n + 8);
    let mut samplers: Vec<Value> = Vec::with_capacity(2 * n);
    let mut channels: Vec<Value> = Vec::with_capacity(2 * n);
    for i in 0..n {
        let tr = &track.translation[i * nf * 3..(i + 1) * nf * 3];
        let ro = &track.rotation[i * nf * 4..(i + 1) * nf * 4];
        let vt = bin.f32s(tr, None);
        let at = add_accessor(json!({"bufferView": vt, "componentType": 5126, "count": nf, "type": "VEC3"}));
        let vr = bin.f32s(ro, None);
        let ar = add_accessor(json!({"bufferView": vr, "componentType": 5126, "count": nf, "type": "VEC4"}));
        let mesh = if opts.mesh_per_particle {
            meshes.push(sphere_mesh(track.material[i], format!("sphere_{}", track.ids[i])));
            meshes.len() - 1
        } else {
            mesh_of_material[&track.material[i]]
        };
        let r = track.radius[i];
        nodes.push(json!({"name": particle_node_name(track.ids[i]), "mesh": mesh,
            "translation": &tr[..3], "rotation": &ro[..4], "scale": [r, r, r]}));
        samplers.push(json!({"input": a_time, "output": at, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": 2 * i, "target": {"node": i, "path": "translation"}}));
        samplers.push(json!({"input": a_time, "output": ar, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": 2 * i + 1, "target": {"node": i, "path": "rotation"}}));
    }

    // Walls.
    let (lo, hi) = if n > 0 { (track.lo, track.hi) } else { ([-1.0; 3], [1.0; 3]) };
    let quad_idx = bin
        .bytes([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()).collect(), Some(glb::ELEMENT_ARRAY_BUFFER));
    let a_quad_idx = add_accessor(json!({"bufferView": quad_idx, "componentType": 5123, "count": 6, "type": "SCALAR"}));
    let mut n_walls = 0;
    // A moving wall's node is keyed like a particle's: translation and rotation at the output times.
    /// Key wall `k`'s node `node` like a particle's; its first pose, or `None` when it stands still.
    #[allow(clippy::too_many_arguments)]
    fn animate<'a>(
        wall_keys: &'a [Option<(Vec<f32>, Vec<f32>)>],
        k: usize,
        node: usize,
        nf: usize,
        a_time: usize,
        bin: &mut glb::Bin<'a>,
        samplers: &mut Vec<Value>,
        channels: &mut Vec<Value>,
        accessors: &mut dyn FnMut(Value) -> usize,
    ) -> Option<([f32; 3], [f32; 4])> {
        let (tr, ro) = wall_keys.get(k)?.as_ref()?;
        let vt = bin.f32s(tr, None);
        let at = accessors(json!({"bufferView": vt, "componentType": 5126, "count": nf, "type": "VEC3"}));
        let vr = bin.f32s(ro, None);
        let ar = accessors(json!({"bufferView": vr, "componentType": 5126, "count": nf, "type": "VEC4"}));
        samplers.push(json!({"input": a_time, "output": at, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "translation"}}));
        samplers.push(json!({"input": a_time, "output": ar, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "rotation"}}));
        Some(([tr[0], tr[1], tr[2]], [ro[0], ro[1], ro[2], ro[3]]))
    }
    for (k, w) in opts.walls.iter().enumerate() {
        let (point, normal) = match w {
            WallShape::Plane { point, normal } => (point, normal),
            WallShape::Mesh { vertices, triangles } => {
                let idx: Vec<u32> = triangles
                    .iter()
                    .filter(|t| t.iter().all(|&i| (i as usize) < vertices.len()))
                    .flatten()
                    .copied()
                    .collect();
                if idx.is_empty() {
                    continue;
                }
                let pos: Vec<[f32; 3]> = vertices.iter().map(|v| v.map(|x| x as f32)).collect();
                let (wmin, wmax) = min_max3(&pos);
                let v = bin.bytes(vec3_bytes(&pos), Some(glb::ARRAY_BUFFER));
                let ap = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": pos.len(),
                    "type": "VEC3", "min": wmin, "max": wmax}));
                let (ibytes, itype) = if pos.len() <= u16::MAX as usize {
                    (idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(), 5123)
                } else {
                    (idx.iter().flat_map(|&i| i.to_le_bytes()).collect(), 5125)
                };
                let v = bin.bytes(ibytes, Some(glb::ELEMENT_ARRAY_BUFFER));
                let ai = add_accessor(
                    json!({"bufferView": v, "componentType": itype, "count": idx.len(), "type": "SCALAR"}),
                );
                meshes.push(json!({"name": format!("wall_{k}"), "primitives": [{"attributes": {"POSITION": ap},
                    "indices": ai, "material": mesh_wall_material, "mode": 4}]}));
                let node = nodes.len();
                match animate(
                    &wall_keys,
                    k,
                    node,
                    nf,
                    a_time,
                    &mut bin,
                    &mut samplers,
                    &mut channels,
                    &mut add_accessor,
                ) {
                    Some((t, r)) => nodes.push(
                        json!({"name": format!("wall_{k}"), "mesh": meshes.len() - 1, "translation": t, "rotation": r}),
                    ),
                    None => nodes.push(json!({"name": format!("wall_{k}"), "mesh": meshes.len() - 1})),
                }
                n_walls += 1;
                continue;
            }
        };
        let corners = wall_quad(*point, *normal, lo, hi).map(|c| c.map(|x| x as f32));
        let nrm = norm3(*normal).map(|x| x as f32);
        let (wmin, wmax) = min_max3(&corners);
        let v = bin.bytes(vec3_bytes(&corners), Some(glb::ARRAY_BUFFER));
        let ap = add_accessor(
            json!({"bufferView": v, "componentType": 5126, "count": 4, "type": "VEC3", "min": wmin, "max": wmax}),
        );
        let v = bin.bytes(vec3_bytes(&[nrm; 4]), Some(glb::ARRAY_BUFFER));
        let an = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": 4, "type": "VEC3"}));
        meshes.push(json!({"name": format!("wall_{k}"), "primitives": [{"attributes": {"POSITION": ap, "NORMAL": an}, "indices": a_quad_idx, "material": wall_material, "mode": 4}]}));
        let node = nodes.len();
        match animate(&wall_keys, k, node, nf, a_time, &mut bin, &mut samplers, &mut channels, &mut add_accessor) {
            Some((t, r)) => nodes
                .push(json!({"name": format!("wall_{k}"), "mesh": meshes.len() - 1, "translation": t, "rotation": r})),
            None => nodes.push(json!({"name": format!("wall_{k}"), "mesh": meshes.len() - 1})),
        }
        n_walls += 1;
    }
    let animated = opts.wall_poses.iter().filter(|p| p.is_some()).count();
    let walls_note = (opts.walls_move && n_walls > 0 && animated == 0)
        .then(|| "the scene's walls move; they are drawn at their start position (t = 0 s)".to_string());

    // Camera and sun.
    let cam = match &opts.camera {
        Some(c) => scene_camera(c, lo, hi),
        None => framing_camera(lo, hi, opts.aspect),
    };
    nodes.push(json!({"name": "camera", "camera": 0, "translation": cam.position, "rotation": cam.rotation}));
    let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max);
    let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let sd = norm3(SUN_DIRECTION);
    let sun_at = [0, 1, 2].map(|a| centre[a] - sd[a] * size);
    nodes.push(json!({"name": "sun", "extensions": {"KHR_lights_punctual": {"light": 0}},
        "translation": sun_at, "rotation": look_rotation(sd, [0.0, 1.0, 0.0])}));

    let bin_len = bin.padded_len();
    let mut root = json!({
        "asset": {"version": "2.0", "generator": format!("grains {}", grains_core::VERSION)},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"name": "sun", "type": "directional", "color": [1.0, 1.0, 1.0], "intensity": SUN_LUX}]}},
        "scene": 0,
        "scenes": [{"name": "grains run", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 33071}],
        "images": [{"bufferView": v_img, "mimeType": "image/png", "name": "checker"}],
        "cameras": [{"name": "camera", "type": "perspective", "perspective": {"yfov": cam.yfov, "aspectRatio": opts.aspect, "znear": cam.znear, "zfar": cam.zfar}}],
        "accessors": accessors,
        "bufferViews": std::mem::take(&mut bin.views),
        "buffers": [{"byteLength": bin_len}],
    });
    if n > 0 && nf > 1 {
        root["animations"] = json!([{"name": "simulation", "samplers": samplers, "channels": channels}]);
    }
    let json_text = serde_json::to_vec(&root).map_err(|e| PostError::External(format!("writing glTF JSON: {e}")))?;
    let io = |e: std::io::Error| PostError::io(format!("writing {}", path.display()), e);
    let mut f = AtomicFile::create(path).map_err(io)?;
    let bytes = glb::write_glb(f.writer(), &json_text, &bin).map_err(io)?;
    f.commit().map_err(io)?;
    Ok(SceneSummary {
        bytes,
        json_bytes: json_text.len(),
        time_range: (times[0] as f64, times[nf - 1] as f64),
        n_keys: nf,
        n_particles: n,
        n_walls,
        walls_note,
    })
}

/// The indices of the frames kept with `--every N`: 0, N, 2N, … and always the last.
pub fn kept_frames(n_frames: usize, every: usize) -> Vec<usize> {
    let every = every.max(1);
    let mut v: Vec<usize> = (0..n_frames).step_by(every).collect();
    if n_frames > 0 && v.last() != Some(&(n_frames - 1)) {
        v.push(n_frames - 1);
    }
    v
}

const OPEN_PY: &str = include_str!("open.py");

/// The Blender script `open.py` for a scene exported with these settings.
pub fn open_py(fps: u32, width: u32, height: u32, engine: &str, speed: f64, run_dir: &Path) -> String {
    OPEN_PY
        .replace("@VERSION@", grains_core::VERSION)
        .replace("@RUN_DIR@", &run_dir.display().to_string().replace(['\n', '\r'], " "))
        .replace("@FPS@", &fps.to_string())
        .replace("@WIDTH@", &width.to_string())
        .replace("@HEIGHT@", &height.to_string())
        .replace("@ENGINE@", engine)
        .replace("@SPEED@", &format!("{speed:?}"))
}

/// Blender's name of a render engine given as EEVEE, WORKBENCH or CYCLES (any case, with or
/// without Blender's `BLENDER_` prefix).
pub fn blender_engine(name: &str) -> Option<&'static str> {
    let n = name.to_ascii_uppercase();
    match n.strip_prefix("BLENDER_").unwrap_or(&n) {
        "EEVEE" => Some("BLENDER_EEVEE"),
        "WORKBENCH" => Some("BLENDER_WORKBENCH"),
        "CYCLES" => Some("CYCLES"),
        _ => None,
    }
}

/// Run the command.
pub fn run(args: &GltfArgs) -> Result<(), PostError> {
    let engine = blender_engine(&args.engine)
        .ok_or_else(|| PostError::Usage(format!("--engine {}: choose EEVEE, WORKBENCH or CYCLES", args.engine)))?;
    if args.fps == 0 || args.width == 0 || args.height == 0 || args.every == 0 {
        return Err(PostError::Usage("--fps, --width, --height and --every must be at least 1".into()));
    }
    if !(3..=512).contains(&args.segments) {
        return Err(PostError::Usage(format!("--segments {}: must be between 3 and 512", args.segments)));
    }
    if !(args.speed > 0.0 && args.speed.is_finite()) {
        return Err(PostError::Usage(format!("--speed {}: must be a positive number", args.speed)));
    }
    let start = std::time::Instant::now();
    let run = RunDir::open(&args.dir)?;
    if run.frames.is_empty() {
        return Err(PostError::Missing { path: args.dir.join("particles.pvd"), what: "no frames listed".into() });
    }
    let keep = kept_frames(run.frames.len(), args.every);
    let first = run.read_frame(keep[0])?;
    // 28 bytes a particle a frame of animation data, about 0.63 kB of JSON a particle: refuse before
    // allocating what could never fit a GLB file's 4 GiB.
    let need = first.len() as u64 * (keep.len() as u64 * 28 + 700);
    if need > u32::MAX as u64 {
        let per_frame = (first.len() as u64 * 28).max(1);
        let frames_fit = (u32::MAX as u64).saturating_sub(first.len() as u64 * 700) / per_frame;
        return Err(PostError::Usage(format!(
            "{} particles x {} frames need about {:.1} GiB, more than a GLB file holds (4 GiB): \
             keep at most {frames_fit} frames, e.g. --every {}",
            first.len(),
            keep.len(),
            need as f64 / (1u64 << 30) as f64,
            run.frames.len().div_ceil(frames_fit.max(1) as usize).max(2)
        )));
    }
    let mut track = Track::new(&first, keep.len())?;
    drop(first);
    for &k in &keep[1..] {
        track.push(&run.read_frame(k)?)?;
    }
    if track.missing > 0 || track.extra > 0 {
        eprintln!(
            "warning: {} particle-frames missing (held at the last pose), {} particles not in the first frame left out",
            track.missing, track.extra
        );
    }
    let out = args.dir.join("blender");
    std::fs::create_dir_all(&out).map_err(|e| PostError::io(format!("creating {}", out.display()), e))?;
    let camera = if args.scene_camera {
        Some(
            run.scene
                .camera
                .clone()
                .ok_or_else(|| PostError::Usage("--scene-camera: the scene has no [camera]".into()))?,
        )
    } else {
        None
    };
    let opts = SceneOptions {
        speed: args.speed,
        segments: args.segments,
        mesh_per_particle: args.mesh_per_particle,
        aspect: args.width as f64 / args.height as f64,
        camera,
        walls: if args.no_walls { Vec::new() } else { run.walls() },
        walls_move: run.walls_move(),
        wall_poses: if args.no_walls { Vec::new() } else { wall_poses(&run.scene, &track.times) },
    };
    let glb_path = out.join("scene.glb");
    let s = write_scene(&track, &opts, &glb_path)?;
    let py = out.join("open.py");
    let run_dir = std::fs::canonicalize(&args.dir).unwrap_or_else(|_| args.dir.clone());
    write_atomic(&py, open_py(args.fps, args.width, args.height, engine, args.speed, &run_dir).as_bytes())
        .map_err(|e| PostError::io(format!("writing {}", py.display()), e))?;
    println!(
        "wrote {} ({:.2} MB, {} particles, {} keys, t = {:.6}..{:.6} s) in {:.2} s",
        glb_path.display(),
        s.bytes as f64 / 1e6,
        s.n_particles,
        s.n_keys,
        s.time_range.0,
        s.time_range.1,
        start.elapsed().as_secs_f64()
    );
    if let Some(note) = &s.walls_note {
        println!("note: {note}");
    }
    println!("wrote {}", py.display());
    println!("render: blender -b -P {} -a", py.display());
    Ok(())
}

#[cfg(test)]
mod tests;
