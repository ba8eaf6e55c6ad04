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

use crate::field::{many_particles, three_quarter_direction, ColorField};
use crate::render::colormap::{cool_warm, normalise};
use crate::{PostError, RunDir};
use grains_core::faces::{drawn_walls, grow, REGION_GROWTH};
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
    /// Playback speed: `auto` gives one Blender frame per kept output frame at --fps (the
    /// tutorial's 300 frames play as 300 frames at 50 fps); a number S sets glTF time =
    /// simulation time / S (1 plays in real time, 0.1 ten times slower).
    #[arg(long, default_value = "auto")]
    pub speed: String,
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
    /// Render engine that open.py sets: WORKBENCH (quick, with shadows and cavity), EEVEE or CYCLES.
    #[arg(long, default_value = "WORKBENCH")]
    pub engine: String,
    /// Colour the particles by this field (Cool-to-Warm map over the whole run, with a colour bar)
    /// [default: speed for runs of more than 10 particles, else the texture].
    #[arg(long, value_enum)]
    pub color_by: Option<ColorField>,
    /// Texture image (PNG or JPEG) for the spheres, e.g. the tutorial's ptcl_pattern.png: copied
    /// into DIR/blender/ and wrapped once around each sphere [default: a built-in checker].
    #[arg(long, value_name = "FILE")]
    pub texture: Option<PathBuf>,
    /// Then render the animation to an MP4 (H.264 at --fps) with `blender -b` [FILE default:
    /// DIR/blender/scene.mp4]. Put it after DIR, or write --mp4=FILE.
    #[arg(long, value_name = "FILE", num_args = 0..=1)]
    pub mp4: Option<Option<PathBuf>>,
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
    /// The field the particles are coloured by, if any.
    pub field: Option<ColorField>,
    /// That field's value per node and frame, `[node][frame]` flattened (empty without a field).
    pub values: Vec<f32>,
    n_frames: usize,
    index: HashMap<u64, usize>,
}

impl Track {
    /// Start a track for `n_frames` frames, the first of which is `first`.
    pub fn new(first: &Frame, n_frames: usize) -> Result<Track, PostError> {
        Track::with_field(first, n_frames, None)
    }

    /// Start a track that also records `field` of every particle at every frame.
    pub fn with_field(first: &Frame, n_frames: usize, field: Option<ColorField>) -> Result<Track, PostError> {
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
            field,
            values: if field.is_some() { vec![0.0; n * n_frames] } else { Vec::new() },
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
            if let Some(f) = self.field {
                self.values[i * nf + k] = f.value(frame, j) as f32;
            }
        }
        for i in (0..n).filter(|&i| !seen[i]) {
            self.missing += 1;
            let (src, dst) = ((i * nf + k.max(1) - 1), (i * nf + k));
            if k > 0 {
                self.translation.copy_within(src * 3..src * 3 + 3, dst * 3);
                self.rotation.copy_within(src * 4..src * 4 + 4, dst * 4);
                if self.field.is_some() {
                    self.values[dst] = self.values[src];
                }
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
    /// Per wall of `walls`: the simulation time (s) at which it is removed, if it is.
    pub wall_removed: Vec<Option<f64>>,
    /// The up direction (against gravity): the three-quarter camera's and the sun's reference.
    pub up: [f64; 3],
    /// Frame the run from the oblique three-quarter direction (the many-particle view) instead
    /// of the side view along −z.
    pub three_quarter: bool,
    /// The box the particles occupy over the whole run (min, max corner, m), which the walls
    /// are cut to and the camera frames [default: the track's own bounds].
    pub region: Option<([f64; 3], [f64; 3])>,
    /// What the spheres look like.
    pub paint: Paint,
}

/// The particles' material.
#[derive(Debug, Clone, PartialEq)]
pub enum Paint {
    /// The built-in checker texture, embedded in the GLB.
    Checker,
    /// A texture image beside scene.glb, referenced by its file name (URI) and MIME type.
    Image {
        /// File name relative to scene.glb.
        uri: String,
        /// `image/png` or `image/jpeg`.
        mime: String,
    },
    /// Plain white: open.py colours each particle by its keyed object colour (`--color-by`).
    Field,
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
            wall_removed: Vec::new(),
            up: [0.0, 1.0, 0.0],
            three_quarter: false,
            region: None,
            paint: Paint::Checker,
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
/// For each wall drawn at t = 0 (the order of `Scene::wall_shapes`): the time (s) at which it is
/// removed, if ever.
pub fn wall_removed(scene: &grains_core::Scene) -> Vec<Option<f64>> {
    scene.walls.iter().filter(|w| w.present(0.0)).map(|w| w.remove_at.is_finite().then_some(w.remove_at)).collect()
}

/// The direction the sun shines along (unit vector) for a camera looking along `forward` with
/// `up` against gravity: down 1, to the camera's right 0.6 and away from it 0.3, so that the
/// camera sees the lit side of each particle and its shadow falling to the right and behind,
/// even in a side view at the particles' height. For the tutorial's side view (forward −z, up +y)
/// that is (0.6, −1, −0.3), normalised.
pub fn sun_direction(forward: [f64; 3], up: [f64; 3]) -> [f64; 3] {
    let u = norm3(up);
    let f = norm3(forward);
    let fu = dot(f, u);
    let mut h = [0, 1, 2].map(|a| f[a] - fu * u[a]);
    if dot(h, h) < 1e-12 {
        // Looking straight down or up: any horizontal direction.
        h = cross(u, if u[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] });
    }
    let h = norm3(h);
    let right = cross(h, u);
    norm3([0, 1, 2].map(|a| -u[a] + 0.3 * h[a] + 0.6 * right[a]))
}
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

/// The many-particle view: a camera at [`three_quarter_direction`]`(up)` from the centre of the
/// box `lo..hi` (m), looking at that centre with `up` up, at the distance where every corner of
/// the box lies inside the view with a 10 % margin on each side (at [`CAMERA_YFOV`]).
pub fn three_quarter_camera(lo: [f64; 3], hi: [f64; 3], up: [f64; 3], aspect: f64) -> CameraPose {
    let d = three_quarter_direction(up);
    let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let f = d.map(|c| -c);
    let right = norm3(cross(f, up));
    let cam_up = cross(right, f);
    let ty = (0.5 * CAMERA_YFOV).tan() / 1.1;
    let tx = ty * aspect;
    let mut dist: f64 = 0.0;
    for c in 0..8 {
        let corner = [0, 1, 2].map(|a| if c >> a & 1 == 0 { lo[a] } else { hi[a] });
        let r = [0, 1, 2].map(|a| corner[a] - centre[a]);
        let (x, y, z) = (dot(r, right), dot(r, cam_up), dot(r, d));
        dist = dist.max(z + x.abs() / tx).max(z + y.abs() / ty);
    }
    let dist = if dist > 0.0 && dist.is_finite() { dist } else { 1.0 };
    let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max).max(1e-9);
    CameraPose {
        position: [0, 1, 2].map(|a| centre[a] + d[a] * dist),
        rotation: look_rotation(f, up),
        yfov: CAMERA_YFOV,
        znear: dist * 0.01,
        zfar: (dist + size) * 100.0,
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

/// The walls' colour (linear RGBA): a blue-grey.
pub const WALL_COLOUR: [f64; 4] = [0.55, 0.57, 0.6, 1.0];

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
    /// The camera written.
    pub camera: CameraPose,
    /// The direction the sun shines along (unit vector).
    pub sun: [f64; 3],
    /// The region the walls were cut to and the camera frames (min, max corner, m).
    pub region: ([f64; 3], [f64; 3]),
}

/// The mean position of the particles in the track's first frame, m.
fn particles_centre(track: &Track) -> Option<[f64; 3]> {
    let (n, nf) = (track.n_particles(), track.n_frames);
    (n > 0 && nf > 0).then(|| {
        let mut c = [0.0; 3];
        for i in 0..n {
            for (a, s) in c.iter_mut().enumerate() {
                *s += track.translation[i * nf * 3 + a] as f64 / n as f64;
            }
        }
        c
    })
}

/// The triangles of a mesh, each wound counter-clockwise seen from the side of `target` (m), so
/// that its front face looks at `target` (a triangle through `target` is left as it is).
pub fn face_towards(vertices: &[[f64; 3]], triangles: &[[u32; 3]], target: [f64; 3]) -> Vec<[u32; 3]> {
    triangles
        .iter()
        .map(|t| {
            let Some(p) = t.iter().map(|&i| vertices.get(i as usize)).collect::<Option<Vec<_>>>() else {
                return *t;
            };
            let e1 = [0, 1, 2].map(|a| p[1][a] - p[0][a]);
            let e2 = [0, 1, 2].map(|a| p[2][a] - p[0][a]);
            let c = [0, 1, 2].map(|a| target[a] - (p[0][a] + p[1][a] + p[2][a]) / 3.0);
            if dot(cross(e1, e2), c) < 0.0 {
                [t[0], t[2], t[1]]
            } else {
                *t
            }
        })
        .collect()
}

/// `v` turned by the unit quaternion `q = [x, y, z, w]`.
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let u = [q[0], q[1], q[2]];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|a| v[a] + q[3] * t[a] + ut[a])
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
    let image = match &opts.paint {
        Paint::Checker => {
            Some(json!({"bufferView": bin.bytes(checker_png()?, None), "mimeType": "image/png", "name": "checker"}))
        }
        Paint::Image { uri, mime } => Some(json!({"uri": uri, "mimeType": mime, "name": "texture"})),
        Paint::Field => None,
    };

    // Materials: one per particle material used, all with the checker; then the walls' grey.
    let mut used: Vec<u32> = track.material.clone();
    used.sort_unstable();
    used.dedup();
    let mut materials: Vec<Value> = used
        .iter()
        .map(|&m| match &image {
            Some(_) => json!({"name": format!("particle_material_{m}"), "pbrMetallicRoughness": {
                "baseColorTexture": {"index": 0}, "baseColorFactor": tint(m), "metallicFactor": 0.0, "roughnessFactor": 0.55}}),
            // Coloured by a field: white here; open.py feeds the keyed object colour in.
            None => json!({"name": format!("particle_material_{m}"), "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.55}}),
        })
        .collect();
    // Walls: single-sided, their front faces towards the particles, so that a wall between the
    // camera and the particles shows its back and is culled (glTF 2.0 spec 3.9.5, doubleSided).
    let wall_material = materials.len();
    materials.push(json!({"name": "wall", "pbrMetallicRoughness": {"baseColorFactor": WALL_COLOUR, "metallicFactor": 0.0, "roughnessFactor": 0.9}}));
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

    // Walls: each plane as the container's finite face (cut by the other planes and the region the
    // particles occupy over the run, grown as in the renderer and the ParaView files), each finite
    // wall as its triangles, all facing the particles.
    let (lo, hi) = opts.region.unwrap_or(if n > 0 { (track.lo, track.hi) } else { ([-1.0; 3], [1.0; 3]) });
    let target = particles_centre(track).unwrap_or([0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a])));
    let (glo, ghi) = grow(lo, hi, REGION_GROWTH);
    let drawn = drawn_walls(&opts.walls, glo, ghi);
    let mut n_walls = 0;
    for (k, (wall, face)) in opts.walls.iter().zip(&drawn).enumerate() {
        let WallShape::Mesh { vertices, triangles } = face else { continue };
        // A plane's face is counter-clockwise seen from the side its normal points to, the
        // particles' side; a finite wall's triangles (STL files need not be consistent) are each
        // turned to face the particles' centre at the start.
        let triangles = match wall {
            WallShape::Plane { .. } => triangles.clone(),
            WallShape::Mesh { .. } => face_towards(vertices, triangles, target),
        };
        let idx: Vec<u32> =
            triangles.iter().filter(|t| t.iter().all(|&i| (i as usize) < vertices.len())).flatten().copied().collect();
        if idx.is_empty() {
            continue;
        }
        let pos: Vec<[f32; 3]> = vertices.iter().map(|v| v.map(|x| x as f32)).collect();
        let (wmin, wmax) = min_max3(&pos);
        let v = bin.bytes(vec3_bytes(&pos), Some(glb::ARRAY_BUFFER));
        let ap = add_accessor(
            json!({"bufferView": v, "componentType": 5126, "count": pos.len(), "type": "VEC3", "min": wmin, "max": wmax}),
        );
        let (ibytes, itype) = if pos.len() <= u16::MAX as usize {
            (idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(), 5123)
        } else {
            (idx.iter().flat_map(|&i| i.to_le_bytes()).collect(), 5125)
        };
        let v = bin.bytes(ibytes, Some(glb::ELEMENT_ARRAY_BUFFER));
        let ai = add_accessor(json!({"bufferView": v, "componentType": itype, "count": idx.len(), "type": "SCALAR"}));
        meshes.push(json!({"name": format!("wall_{k}"), "primitives": [{"attributes": {"POSITION": ap},
            "indices": ai, "material": wall_material, "mode": 4}]}));
        let node = nodes.len();
        let mut wall_node = json!({"name": format!("wall_{k}"), "mesh": meshes.len() - 1});
        // A moving wall's node is keyed like a particle's: translation and rotation at the output times.
        if let Some((tr, ro)) = wall_keys.get(k).and_then(|w| w.as_ref()) {
            let vt = bin.f32s(tr, None);
            let at = add_accessor(json!({"bufferView": vt, "componentType": 5126, "count": nf, "type": "VEC3"}));
            let vr = bin.f32s(ro, None);
            let ar = add_accessor(json!({"bufferView": vr, "componentType": 5126, "count": nf, "type": "VEC4"}));
            samplers.push(json!({"input": a_time, "output": at, "interpolation": "LINEAR"}));
            channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "translation"}}));
            samplers.push(json!({"input": a_time, "output": ar, "interpolation": "LINEAR"}));
            channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "rotation"}}));
            wall_node["translation"] = json!([tr[0], tr[1], tr[2]]);
            wall_node["rotation"] = json!([ro[0], ro[1], ro[2], ro[3]]);
        }
        // A wall removed during the run (an orifice's plug) shrinks to nothing at that time (STEP).
        if let Some(t_rm) = opts.wall_removed.get(k).copied().flatten() {
            let t_rm = (t_rm / opts.speed) as f32;
            if t_rm > times[0] && t_rm <= times[nf - 1] {
                let v = bin.bytes([times[0], t_rm].iter().flat_map(|t| t.to_le_bytes()).collect(), None);
                let a_in = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": 2, "type": "SCALAR",
                    "min": [times[0]], "max": [t_rm]}));
                let v = bin.bytes([1f32, 1.0, 1.0, 0.0, 0.0, 0.0].iter().flat_map(|t| t.to_le_bytes()).collect(), None);
                let a_out = add_accessor(json!({"bufferView": v, "componentType": 5126, "count": 2, "type": "VEC3"}));
                samplers.push(json!({"input": a_in, "output": a_out, "interpolation": "STEP"}));
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": "scale"}}));
            }
        }
        nodes.push(wall_node);
        n_walls += 1;
    }
    let animated = opts.wall_poses.iter().filter(|p| p.is_some()).count();
    let walls_note = (opts.walls_move && n_walls > 0 && animated == 0)
        .then(|| "the scene's walls move; they are drawn at their start position (t = 0 s)".to_string());

    // Camera and sun.
    let cam = match &opts.camera {
        Some(c) => scene_camera(c, lo, hi),
        None if opts.three_quarter => three_quarter_camera(lo, hi, opts.up, opts.aspect),
        None => framing_camera(lo, hi, opts.aspect),
    };
    nodes.push(json!({"name": "camera", "camera": 0, "translation": cam.position, "rotation": cam.rotation}));
    let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max);
    let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let sd = sun_direction(rotate(cam.rotation, [0.0, 0.0, -1.0]), opts.up);
    let sun_at = [0, 1, 2].map(|a| centre[a] - sd[a] * size);
    nodes.push(json!({"name": "sun", "extensions": {"KHR_lights_punctual": {"light": 0}},
        "translation": sun_at, "rotation": look_rotation(sd, opts.up)}));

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
        "cameras": [{"name": "camera", "type": "perspective", "perspective": {"yfov": cam.yfov, "aspectRatio": opts.aspect, "znear": cam.znear, "zfar": cam.zfar}}],
        "accessors": accessors,
        "bufferViews": std::mem::take(&mut bin.views),
        "buffers": [{"byteLength": bin_len}],
    });
    if let Some(img) = image {
        root["textures"] = json!([{"sampler": 0, "source": 0}]);
        root["samplers"] = json!([{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 33071}]);
        root["images"] = json!([img]);
    }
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
        camera: cam,
        sun: sd,
        region: (lo, hi),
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

/// The Blender script `open.py` for a scene exported with these settings; `info` is the JSON
/// object it reads its scene facts from (`size`, `radius`, `colors`, `mp4`, `shadows`: see open.py).
pub fn open_py(fps: u32, width: u32, height: u32, engine: &str, speed: f64, run_dir: &Path, info: &Value) -> String {
    OPEN_PY
        .replace("@VERSION@", grains_core::VERSION)
        .replace("@RUN_DIR@", &run_dir.display().to_string().replace(['\n', '\r'], " "))
        .replace("@FPS@", &fps.to_string())
        .replace("@WIDTH@", &width.to_string())
        .replace("@HEIGHT@", &height.to_string())
        .replace("@ENGINE@", engine)
        .replace("@SPEED@", &format!("{speed:?}"))
        // JSON is a Python literal once true/false/null are names; ASCII-only, no quotes' trouble.
        .replace(
            "@INFO@",
            &serde_json::to_string(info).unwrap_or_else(|_| "{}".into()).replace('\\', "\\\\").replace('\'', "\\'"),
        )
}

/// `--speed`: `auto` (None) or a positive number.
pub fn parse_speed(text: &str) -> Result<Option<f64>, PostError> {
    if text.eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s.is_finite() => Ok(Some(s)),
        _ => Err(PostError::Usage(format!("--speed {text}: must be `auto` or a positive number"))),
    }
}

/// The speed `--speed auto` picks: the one that puts the kept frames one Blender frame apart at
/// `fps` (first to last frame over as many frames less one); 1 for a single frame.
pub fn auto_speed(times: &[f64], fps: u32) -> f64 {
    let n = times.len();
    let span = if n > 1 { times[n - 1] - times[0] } else { 0.0 };
    if n > 1 && span > 0.0 && span.is_finite() && fps > 0 {
        span * fps as f64 / (n - 1) as f64
    } else {
        1.0
    }
}

/// The colour (linear RGB) of a field value: ParaView's Cool-to-Warm map (the one `grains render`
/// uses) at its place in `range`.
pub fn field_colour(value: f64, range: [f64; 2]) -> [f32; 3] {
    let c = cool_warm(normalise(value, range[0], range[1]));
    [c.x, c.y, c.z]
}

/// File names of the colour keys beside scene.glb.
pub const COLORS_JSON: &str = "colors.json";
/// The binary part: the field's values, f32 `[node][frame]`, then their colours, linear RGB f32
/// `[node][frame][3]`, all little-endian.
pub const COLORS_BIN: &str = "colors.bin";
/// The colour bar, an RGBA PNG of the render's size, laid over each frame by open.py.
pub const COLORBAR_PNG: &str = "colorbar.png";

/// Write `colors.json` and `colors.bin` into `dir` for the track's field over `range`, with the
/// glTF key times `key_times` (s) of its frames.
pub fn write_colors(track: &Track, range: [f64; 2], key_times: &[f64], dir: &Path) -> Result<(), PostError> {
    let field = track.field.ok_or_else(|| PostError::Usage("no field to colour by".into()))?;
    let mut bin: Vec<u8> = Vec::with_capacity(track.values.len() * 16);
    bin.extend(track.values.iter().flat_map(|v| v.to_le_bytes()));
    for &v in &track.values {
        for c in field_colour(v as f64, range) {
            bin.extend(c.to_le_bytes());
        }
    }
    let meta = json!({
        "field": field.name(), "title": field.title(), "range": range,
        "colormap": "Cool to Warm (Moreland 2009), linear RGB",
        "nodes": track.ids.iter().map(|&id| particle_node_name(id)).collect::<Vec<_>>(),
        "n_frames": track.n_frames(), "times": key_times, "bin": COLORS_BIN, "colorbar": COLORBAR_PNG,
    });
    let io = |p: &Path, e: std::io::Error| PostError::io(format!("writing {}", p.display()), e);
    let (pj, pb) = (dir.join(COLORS_JSON), dir.join(COLORS_BIN));
    write_atomic(&pb, &bin).map_err(|e| io(&pb, e))?;
    write_atomic(&pj, meta.to_string().as_bytes()).map_err(|e| io(&pj, e))?;
    Ok(())
}

/// The colour bar of `grains render` (its strip, title and labels) as an RGBA PNG of the render's
/// size, transparent around it: drawn once over black and once over white, which gives each
/// pixel's opacity and colour.
pub fn colour_bar_png(width: u32, height: u32, range: [f64; 2], title: &str) -> Result<Vec<u8>, PostError> {
    let (w, h) = (width as usize, height as usize);
    let draw = |bg: u8| {
        let mut rgb = vec![bg; w * h * 3];
        crate::render::overlay::Canvas { rgb: &mut rgb, width: w, height: h }.colour_bar(range[0], range[1], title);
        rgb
    };
    let (black, white) = (draw(0), draw(255));
    let img = image::RgbaImage::from_fn(width, height, |x, y| {
        let i = (y as usize * w + x as usize) * 3;
        let a = (0..3).map(|c| 1.0 - (white[i + c] as f32 - black[i + c] as f32) / 255.0).sum::<f32>() / 3.0;
        let a = a.clamp(0.0, 1.0);
        let px = [0, 1, 2].map(|c| if a > 0.0 { (black[i + c] as f32 / a).round().min(255.0) as u8 } else { 0 });
        image::Rgba([px[0], px[1], px[2], (a * 255.0).round() as u8])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| PostError::External(format!("encoding colour bar PNG: {e}")))?;
    Ok(out.into_inner())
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
        .ok_or_else(|| PostError::Usage(format!("--engine {}: choose WORKBENCH, EEVEE or CYCLES", args.engine)))?;
    if args.fps == 0 || args.width == 0 || args.height == 0 || args.every == 0 {
        return Err(PostError::Usage("--fps, --width, --height and --every must be at least 1".into()));
    }
    if !(3..=512).contains(&args.segments) {
        return Err(PostError::Usage(format!("--segments {}: must be between 3 and 512", args.segments)));
    }
    let speed_arg = parse_speed(&args.speed)?;
    if args.color_by.is_some() && args.texture.is_some() {
        return Err(PostError::Usage("--color-by and --texture: choose one".into()));
    }
    let texture_ext = match &args.texture {
        Some(t) => {
            let ext = t.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
            if !["png", "jpg", "jpeg"].contains(&ext.as_str()) {
                return Err(PostError::Usage(format!("--texture {}: a .png or .jpg image", t.display())));
            }
            if !t.is_file() {
                return Err(PostError::Missing { path: t.clone(), what: "no such texture image".into() });
            }
            Some(ext)
        }
        None => None,
    };
    let start = std::time::Instant::now();
    let run = RunDir::open(&args.dir)?;
    if run.frames.is_empty() {
        return Err(PostError::Missing { path: args.dir.join("particles.pvd"), what: "no frames listed".into() });
    }
    // Every frame, once: the region the walls are cut to and the colour range, over the whole run.
    let survey = run.survey()?;
    let many = many_particles(survey.max_particles);
    let field = match (args.color_by, &args.texture) {
        (Some(f), _) => Some(f),
        (None, Some(_)) => None,
        (None, None) => many.then_some(ColorField::Speed),
    };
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
    let mut track = Track::with_field(&first, keep.len(), field)?;
    drop(first);
    for &k in &keep[1..] {
        track.push(&run.read_frame(k)?)?;
    }
    if track.missing > 0 || track.extra > 0 {
        grains_core::warn!(
            "warning: {} particle-frames missing (held at the last pose), {} particles not in the first frame left out",
            track.missing,
            track.extra
        );
    }
    let speed = speed_arg.unwrap_or_else(|| auto_speed(&track.times, args.fps));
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
    let paint = match (&args.texture, texture_ext) {
        (Some(t), Some(ext)) => {
            let name = format!("texture.{ext}");
            std::fs::copy(t, out.join(&name))
                .map_err(|e| PostError::io(format!("copying {} into {}", t.display(), out.display()), e))?;
            Paint::Image { uri: name, mime: if ext == "png" { "image/png".into() } else { "image/jpeg".into() } }
        }
        _ if field.is_some() => Paint::Field,
        _ => Paint::Checker,
    };
    let g = run.scene.gravity;
    let gl = dot(g, g).sqrt();
    let up = if gl > 0.0 && gl.is_finite() { g.map(|c| -c / gl) } else { [0.0, 1.0, 0.0] };
    let opts = SceneOptions {
        speed,
        segments: args.segments,
        mesh_per_particle: args.mesh_per_particle,
        aspect: args.width as f64 / args.height as f64,
        camera,
        walls: if args.no_walls { Vec::new() } else { run.walls() },
        walls_move: run.walls_move(),
        wall_poses: if args.no_walls { Vec::new() } else { wall_poses(&run.scene, &track.times) },
        wall_removed: if args.no_walls { Vec::new() } else { wall_removed(&run.scene) },
        up,
        three_quarter: many,
        region: (survey.max_particles > 0).then_some((survey.lo, survey.hi)),
        paint,
    };
    let glb_path = out.join("scene.glb");
    let s = write_scene(&track, &opts, &glb_path)?;
    let colors = match field {
        Some(f) => {
            let range = survey.color_range(f);
            let key_times: Vec<f64> = track.times.iter().map(|t| t / speed).collect();
            write_colors(&track, range, &key_times, &out)?;
            let bar = out.join(COLORBAR_PNG);
            write_atomic(&bar, &colour_bar_png(args.width, args.height, range, f.title())?)
                .map_err(|e| PostError::io(format!("writing {}", bar.display()), e))?;
            grains_core::say!(
                "colour by {} over the whole run: {} .. {} ({} frames), keys in {}",
                f.name(),
                range[0],
                range[1],
                survey.n_frames,
                out.join(COLORS_JSON).display()
            );
            Some(COLORS_JSON)
        }
        None => {
            for stale in [COLORS_JSON, COLORS_BIN, COLORBAR_PNG] {
                let _ = std::fs::remove_file(out.join(stale));
            }
            None
        }
    };
    let (lo, hi) = s.region;
    let info = json!({
        "size": (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max),
        "radius": survey.max_radius,
        "colors": colors,
        "mp4": "scene.mp4",
        // Workbench's shadows are cheap for the tutorial's ball, 5-20 s a frame for 1000 spheres.
        "shadows": !many,
    });
    let py = out.join("open.py");
    let run_dir = std::fs::canonicalize(&args.dir).unwrap_or_else(|_| args.dir.clone());
    write_atomic(&py, open_py(args.fps, args.width, args.height, engine, speed, &run_dir, &info).as_bytes())
        .map_err(|e| PostError::io(format!("writing {}", py.display()), e))?;
    grains_core::say!(
        "wrote {} ({:.2} MB, {} particles, {} keys = Blender frames {:.0}..{:.0} at {} fps, t = {:.6}..{:.6} s) in {:.2} s",
        glb_path.display(),
        s.bytes as f64 / 1e6,
        s.n_particles,
        s.n_keys,
        s.time_range.0 * args.fps as f64,
        s.time_range.1 * args.fps as f64,
        args.fps,
        track.times[0],
        track.times[track.times.len() - 1],
        start.elapsed().as_secs_f64()
    );
    if let Some(note) = &s.walls_note {
        grains_core::say!("note: {note}");
    }
    grains_core::say!("wrote {}", py.display());
    match &args.mp4 {
        None => grains_core::say!("render: blender -b -P {} -a", py.display()),
        Some(file) => {
            let file = file.clone().unwrap_or_else(|| out.join("scene.mp4"));
            render_mp4(&py, &file)?;
        }
    }
    Ok(())
}

/// `blender -b -P open.py -a -- --mp4 FILE`: render the whole animation to an MP4 (the Blender
/// program is `$GRAINS_BLENDER`, else `blender` on the PATH).
fn render_mp4(py: &Path, file: &Path) -> Result<(), PostError> {
    let blender = std::env::var_os("GRAINS_BLENDER").unwrap_or_else(|| "blender".into());
    let file = if file.is_absolute() {
        file.to_path_buf()
    } else {
        std::env::current_dir().map(|d| d.join(file)).unwrap_or_else(|_| file.to_path_buf())
    };
    grains_core::say!(
        "rendering {} with {} -b -P {} -a -- --mp4 ...",
        file.display(),
        blender.to_string_lossy(),
        py.display()
    );
    let start = std::time::Instant::now();
    let status = std::process::Command::new(&blender)
        .arg("-b")
        .arg("-P")
        .arg(py)
        .arg("-a")
        .arg("--")
        .arg("--mp4")
        .arg(&file)
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| PostError::External(format!("--mp4: cannot start {} ({e})", blender.to_string_lossy())))?;
    if !status.success() || !file.is_file() {
        return Err(PostError::External(format!(
            "--mp4: blender failed ({status}); run `blender -b -P {} -a -- --mp4 {}` to see why",
            py.display(),
            file.display()
        )));
    }
    grains_core::say!("wrote {} in {:.1} s", file.display(), start.elapsed().as_secs_f64());
    Ok(())
}

#[cfg(test)]
mod tests;
