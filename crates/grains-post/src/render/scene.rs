//! What is drawn: the spheres of one frame (in a BVH), the walls (or a ground plane), the sun.
//!
//! [`Setup`] holds what stays fixed over a whole render (bounds over all rendered frames, the wall
//! region, colours); [`RenderScene::build`] turns one [`Frame`] into camera-relative single
//! precision geometry for the tracer.
//!
//! Walls: every wall is drawn as triangles, in a BVH of their bounding spheres. An infinite plane
//! becomes the container's finite face (`grains_core::faces`: cut by the other planes and by the
//! region the particles occupy over the whole run, grown by a quarter), so a floor holds still
//! through the video and a box of six planes is a box, not a corridor; a finite wall (box,
//! cylinder, cone, disc, STL mesh: [`WallShape::Mesh`]) is drawn as its triangles. Each
//! triangle's normal is turned towards the particles' centre of mass and the triangle is drawn
//! only when the camera is on that side, so the front walls of a box and the near side of a drum
//! or hopper are left out and their far, inner side shows behind the particles. Walls receive the
//! particles' shadows but cast none. A scene without walls gets a ground plane under the
//! particles, clipped to [`Setup::region`].

use super::bvh::{Ball, Bvh};
use super::camera::PinholeCamera;
use super::colormap::{cool_warm, normalise};
use super::math::{camera_relative, quat_from_wxyz, unit};
use super::texture::{rgb8, Texture};
use crate::field::ColorField;
use glam::{DVec3, Quat, Vec3};
use grains_core::faces::{drawn_walls, grow, REGION_GROWTH};
use grains_core::{Frame, WallShape};
use std::sync::Arc;

/// How spheres are coloured.
#[derive(Debug, Clone)]
pub enum Paint {
    /// A texture in the body frame (the default beach ball, or an image).
    Texture(Arc<Texture>),
    /// A field (speed, force, …) through the Cool-to-Warm map, `lo..hi` in the field's unit.
    Field { field: ColorField, lo: f64, hi: f64 },
}

/// Bounds of the particles over the frames to be rendered.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lowest corner of all spheres (centre − radius), m.
    pub lo: [f64; 3],
    /// Highest corner of all spheres (centre + radius), m.
    pub hi: [f64; 3],
    /// Largest radius, m.
    pub max_radius: f64,
    /// Lowest point of any sphere along the up direction (min of c·up − r), m.
    pub min_height: f64,
    /// Smallest and largest speed, m/s.
    pub speed: (f64, f64),
    /// Particles skipped for non-finite position or radius.
    pub skipped: usize,
}

impl Bounds {
    /// Empty bounds (no sphere yet).
    pub fn empty() -> Bounds {
        Bounds {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            max_radius: 0.0,
            min_height: f64::INFINITY,
            speed: (f64::INFINITY, f64::NEG_INFINITY),
            skipped: 0,
        }
    }

    /// True when no sphere was added.
    pub fn is_empty(&self) -> bool {
        // Also true for NaN bounds, which cannot arise from finite spheres.
        self.lo[0].partial_cmp(&self.hi[0]).is_none_or(|o| o == std::cmp::Ordering::Greater)
    }

    /// Add the spheres of `frame`; `up` is the unit up direction.
    pub fn add_frame(&mut self, frame: &Frame, up: [f64; 3]) {
        for i in 0..frame.len() {
            let p = frame.position[i];
            let r = frame.radius.get(i).copied().unwrap_or(0.0);
            if !(p.iter().all(|v| v.is_finite()) && r.is_finite() && r > 0.0) {
                self.skipped += 1;
                continue;
            }
            for ((lo, hi), c) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(p) {
                *lo = lo.min(c - r);
                *hi = hi.max(c + r);
            }
            self.max_radius = self.max_radius.max(r);
            self.min_height = self.min_height.min(DVec3::from(p).dot(DVec3::from(up)) - r);
            if let Some(v) = frame.velocity.get(i) {
                let s = DVec3::from(*v).length();
                if s.is_finite() {
                    self.speed.0 = self.speed.0.min(s);
                    self.speed.1 = self.speed.1.max(s);
                }
            }
        }
    }

    /// Merge two bounds.
    pub fn merge(mut self, o: &Bounds) -> Bounds {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
        self.max_radius = self.max_radius.max(o.max_radius);
        self.min_height = self.min_height.min(o.min_height);
        self.speed = (self.speed.0.min(o.speed.0), self.speed.1.max(o.speed.1));
        self.skipped += o.skipped;
        self
    }
}

/// A wall to draw: an infinite plane clipped to a box around the particles.
#[derive(Debug, Clone, PartialEq)]
pub struct WallDraw {
    /// A point of the plane, m.
    pub point: [f64; 3],
    /// Unit normal, towards the particles.
    pub normal: [f64; 3],
}

/// What stays fixed over all frames of one render.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Unit up direction (against gravity), world.
    pub up: [f64; 3],
    /// The stand-in ground plane under the particles when the scene has no wall at all, else empty.
    pub walls: Vec<WallDraw>,
    /// True when `walls` is that stand-in ground plane.
    pub ground: bool,
    /// The walls as drawn ([`Setup::drawn`] of the walls given to [`Setup::new`]); drawn when a
    /// frame comes without walls of its own ([`RenderScene::build`]).
    pub meshes: Vec<WallShape>,
    /// The region planes are cut to ([`Setup::drawn`]), m: the particles' bounds grown by
    /// `REGION_GROWTH`.
    pub face_region: ([f64; 3], [f64; 3]),
    /// Centre of the particle bounds, m: where mesh normals turn to when a frame has no particle.
    pub centre: [f64; 3],
    /// Walls are drawn only inside this box (m), ignoring the axis nearest each wall's normal.
    pub region: ([f64; 3], [f64; 3]),
    /// Edge of a floor checker tile, m.
    pub tile: f64,
    /// Sphere colouring.
    pub paint: Paint,
}

/// The nearest of 1, 2, 5 × 10^k to `x` (> 0).
pub fn nice_length(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

impl Setup {
    /// Fix the look of a render from the particle bounds over all its frames, the scene's walls,
    /// gravity (m/s²; up is against it, +y when it is zero) and the camera position (m).
    pub fn new(bounds: &Bounds, walls: &[WallShape], gravity: [f64; 3], paint: Paint, camera: [f64; 3]) -> Setup {
        let up = unit(-DVec3::from(gravity)).unwrap_or(DVec3::Y);
        let (lo, hi, rmax) = if bounds.is_empty() {
            (DVec3::splat(-0.5), DVec3::splat(0.5), 0.1)
        } else {
            (DVec3::from(bounds.lo), DVec3::from(bounds.hi), bounds.max_radius)
        };
        let max_ext = (hi - lo).max_element().max(2.0 * rmax);
        // Walls reach as far from the particles as the camera is (so a floor runs out under the
        // camera and fills the bottom of the picture) or one particle-cloud size, whichever is
        // more, plus a few radii: enough to read as a floor and to catch the shadows, not an
        // endless plane.
        let centre = 0.5 * (lo + hi);
        let cam_dist = (DVec3::from(camera) - centre).length();
        let margin = max_ext.max(if cam_dist.is_finite() { cam_dist } else { 0.0 }) + 4.0 * rmax;
        let region = ((lo - margin).to_array(), (hi + margin).to_array());
        let face_region = grow(lo.to_array(), hi.to_array(), REGION_GROWTH);
        let meshes = drawn_walls(walls, face_region.0, face_region.1);
        let mut draw = Vec::new();
        let ground = walls.is_empty();
        if ground {
            let h = if bounds.is_empty() { lo.dot(up) } else { bounds.min_height };
            draw.push(WallDraw { point: (up * h).to_array(), normal: up.to_array() });
        }
        Setup {
            up: up.to_array(),
            walls: draw,
            ground,
            meshes,
            face_region,
            centre: centre.to_array(),
            region,
            // Tiles of about an eighth of the particle cloud, never smaller than a particle radius.
            tile: nice_length((max_ext / 8.0).max(rmax)),
            paint,
        }
    }
}

impl Setup {
    /// `walls` (the scene's, at some time) as drawn: planes as their faces cut to
    /// [`Setup::face_region`], meshes as they are.
    pub fn drawn(&self, walls: &[WallShape]) -> Vec<WallShape> {
        drawn_walls(walls, self.face_region.0, self.face_region.1)
    }
}

/// A wall triangle as the tracer sees it (camera-relative, m).
#[derive(Debug, Clone, Copy)]
pub struct TriR {
    /// First vertex, m (camera-relative).
    pub a: Vec3,
    /// Edges b − a and c − a, m.
    pub e1: Vec3,
    pub e2: Vec3,
    /// Unit normal, on the side of the particles' centre of mass (and of the camera).
    pub n: Vec3,
    /// The coordinate axis nearest the normal: the checker is drawn in the other two.
    pub skip: usize,
    /// The two checker colours (linear RGB): the floor's when facing up (n·up > 0.7).
    pub ca: Vec3,
    pub cb: Vec3,
}

/// Checker colours (linear RGB) of a wall with unit normal `n`: a floor's when it faces `up`.
fn wall_colours(n: DVec3, up: DVec3) -> (Vec3, Vec3) {
    if n.dot(up) > 0.7 {
        (rgb8(206, 204, 200), rgb8(170, 168, 166))
    } else {
        (rgb8(196, 204, 214), rgb8(168, 178, 192))
    }
}

/// A plane as the tracer sees it (camera-relative).
#[derive(Debug, Clone, Copy)]
pub struct PlaneR {
    /// A point of the plane, m (camera-relative).
    pub p: Vec3,
    /// Unit normal.
    pub n: Vec3,
    /// In-plane unit axes for the checker.
    pub e1: Vec3,
    pub e2: Vec3,
    /// Checker phase offset: world coordinates of the camera along e1, e2, in tiles.
    pub phase: (f32, f32),
    /// 1 / tile edge, 1/m.
    pub inv_tile: f32,
    /// Clip box (camera-relative, m); the axis `skip` is not clipped.
    pub lo: Vec3,
    pub hi: Vec3,
    pub skip: usize,
    /// The two checker colours (linear RGB).
    pub ca: Vec3,
    pub cb: Vec3,
}

/// One frame, ready to trace.
#[derive(Debug, Clone)]
pub struct RenderScene {
    /// Spheres (camera-relative) in a BVH.
    pub bvh: Bvh,
    /// World→body rotation of each sphere, in BVH leaf order.
    pub to_body: Vec<Quat>,
    /// Per-sphere colour (speed mode), in BVH leaf order; empty for textures.
    pub colour: Vec<Vec3>,
    /// Texture, when painting by texture.
    pub texture: Option<Arc<Texture>>,
    /// Walls that face the camera.
    pub planes: Vec<PlaneR>,
    /// Bounding spheres of the wall triangles that face the camera, in a BVH.
    pub tri_bvh: Bvh,
    /// Those triangles, in `tri_bvh` leaf order.
    pub tris: Vec<TriR>,
    /// Checker of the triangles, in world coordinates projected along each triangle's dominant
    /// normal axis: the cell of camera-relative x is ⌊x·inv_tile + phase3⌋ on the other two axes
    /// (phase3 = camera position / tile, modulo 2), so a floor triangle's checker is the floor
    /// plane's.
    pub phase3: Vec3,
    /// 1 / tile edge, 1/m.
    pub inv_tile: f32,
    /// Unit direction towards the sun.
    pub sun: Vec3,
    /// Unit up.
    pub up: Vec3,
    /// Time of the frame, s.
    pub time: f64,
    /// Seconds spent building the BVH.
    pub bvh_seconds: f64,
}

impl RenderScene {
    /// Build the frame's geometry relative to `camera`, with the walls of the setup.
    pub fn build(frame: &Frame, setup: &Setup, camera: &PinholeCamera) -> RenderScene {
        RenderScene::build_at(frame, None, setup, camera)
    }

    /// Build the frame's geometry relative to `camera`, with `walls` (the walls at the frame's
    /// time as drawn, [`Setup::drawn`], for walls that move) or, when `None`, the walls of the
    /// setup.
    pub fn build_at(frame: &Frame, walls: Option<&[WallShape]>, setup: &Setup, camera: &PinholeCamera) -> RenderScene {
        let cam = DVec3::from(camera.position);
        let rel = |p: [f64; 3]| camera_relative(p, cam);
        let n = frame.len();
        let mut balls = Vec::with_capacity(n);
        let mut keep = Vec::with_capacity(n);
        // Centre of mass (weights r³, equal densities), m.
        let (mut msum, mut mc) = (0.0, DVec3::ZERO);
        for i in 0..n {
            let p = frame.position[i];
            let r = frame.radius.get(i).copied().unwrap_or(0.0);
            if p.iter().all(|v| v.is_finite()) && r.is_finite() && r > 0.0 {
                balls.push(Ball { c: rel(p), r: r as f32 });
                keep.push(i);
                let m = r * r * r;
                msum += m;
                mc += m * DVec3::from(p);
            }
        }
        let com = if msum > 0.0 && (mc / msum).is_finite() { mc / msum } else { DVec3::from(setup.centre) };
        let t0 = std::time::Instant::now();
        let bvh = Bvh::build(&balls);
        let bvh_seconds = t0.elapsed().as_secs_f64();
        let src = |slot: usize| keep[bvh.index[slot] as usize];
        let to_body = (0..bvh.len())
            .map(|k| frame.orientation.get(src(k)).map(|q| quat_from_wxyz(*q).conjugate()).unwrap_or(Quat::IDENTITY))
            .collect();
        let (colour, texture) = match &setup.paint {
            Paint::Texture(t) => (Vec::new(), Some(t.clone())),
            Paint::Field { field, lo, hi } => {
                ((0..bvh.len()).map(|k| cool_warm(normalise(field.value(frame, src(k)), *lo, *hi))).collect(), None)
            }
        };

        let up = DVec3::from(setup.up);
        let planes = setup
            .walls
            .iter()
            .filter(|w| DVec3::from(w.normal).dot(cam - DVec3::from(w.point)) > 0.0)
            .map(|w| {
                let n = DVec3::from(w.normal);
                let skip = (0..3).max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(1);
                // In-plane axes: any vector not along n, then the cross products.
                let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Z };
                let e1 = unit(helper.cross(n)).unwrap_or(DVec3::X);
                let e2 = n.cross(e1);
                let inv_tile = 1.0 / setup.tile;
                let (ca, cb) = wall_colours(n, up);
                PlaneR {
                    p: rel(w.point),
                    n: n.as_vec3(),
                    e1: e1.as_vec3(),
                    e2: e2.as_vec3(),
                    phase: ((cam.dot(e1) * inv_tile) as f32, (cam.dot(e2) * inv_tile) as f32),
                    inv_tile: inv_tile as f32,
                    lo: rel(setup.region.0),
                    hi: rel(setup.region.1),
                    skip,
                    ca,
                    cb,
                }
            })
            .collect();

        // Wall triangles: normal towards the centre of mass, kept when the camera is on that side.
        let mut tris = Vec::new();
        let colours = [wall_colours(up, up), wall_colours(DVec3::ZERO, up)];
        for w in walls.unwrap_or(&setup.meshes) {
            let WallShape::Mesh { vertices, triangles } = w else { continue };
            for t in triangles {
                let get = |i: u32| vertices.get(i as usize).copied();
                let (Some(a), Some(b), Some(c)) = (get(t[0]), get(t[1]), get(t[2])) else { continue };
                let (a, b, c) = (DVec3::from(a), DVec3::from(b), DVec3::from(c));
                let Some(mut nrm) = unit((b - a).cross(c - a)) else { continue };
                if nrm.dot(com - a) < 0.0 {
                    nrm = -nrm;
                }
                if nrm.dot(cam - a) <= 0.0 {
                    continue;
                }
                let k = if nrm.dot(up) > 0.7 { 0 } else { 1 };
                tris.push(TriR {
                    a: (a - cam).as_vec3(),
                    e1: (b - a).as_vec3(),
                    e2: (c - a).as_vec3(),
                    n: nrm.as_vec3(),
                    skip: (0..3).max_by(|&i, &j| nrm[i].abs().total_cmp(&nrm[j].abs())).unwrap_or(1),
                    ca: colours[k].0,
                    cb: colours[k].1,
                });
            }
        }
        let bounds: Vec<Ball> = tris
            .iter()
            .map(|t| {
                let c = t.a + (t.e1 + t.e2) * (1.0 / 3.0);
                let r = [t.a, t.a + t.e1, t.a + t.e2].iter().map(|v| (*v - c).length()).fold(0.0f32, f32::max);
                // A little slack for the rounding of the hit test.
                Ball { c, r: r * (1.0 + 1e-5) + 1e-7 }
            })
            .collect();
        let tri_bvh = Bvh::build(&bounds);
        let tris = tri_bvh.index.iter().map(|&k| tris[k as usize]).collect();
        let inv_tile = 1.0 / setup.tile;
        let phase3 = (cam * inv_tile).to_array().map(|x| x.rem_euclid(2.0) as f32);

        // The sun: high, a little behind the camera and to its left, so shadows fall down, away
        // and to the right, and the lit side faces the viewer.
        let back = -DVec3::from(camera.forward);
        let left = -DVec3::from(camera.right);
        let sun = unit(up + back * 0.6 + left * 0.45).unwrap_or(up);
        RenderScene {
            bvh,
            to_body,
            colour,
            texture,
            planes,
            tri_bvh,
            tris,
            phase3: Vec3::from_array(phase3),
            inv_tile: inv_tile as f32,
            sun: sun.as_vec3(),
            up: up.as_vec3(),
            time: frame.time,
            bvh_seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_lengths_are_1_2_5_decades() {
        assert_eq!(nice_length(0.009), 0.01);
        assert!((nice_length(0.27) - 0.2).abs() < 1e-12);
        assert!((nice_length(4.0) - 5.0).abs() < 1e-12);
        assert!((nice_length(80.0) - 100.0).abs() < 1e-9);
    }

    #[test]
    fn ground_plane_goes_under_the_lowest_sphere_when_there_are_no_walls() {
        let frame = Frame {
            radius: vec![0.5, 1.0],
            position: vec![[0.0, 3.0, 0.0], [5.0, 2.5, 1.0]],
            velocity: vec![[0.0; 3], [3.0, 4.0, 0.0]],
            ..Frame::default()
        };
        let mut b = Bounds::empty();
        b.add_frame(&frame, [0.0, 1.0, 0.0]);
        // Lowest point: 2.5 − 1.0 = 1.5 m; speeds 0 and 5 m/s.
        assert!((b.min_height - 1.5).abs() < 1e-12);
        assert_eq!(b.speed, (0.0, 5.0));
        let s = Setup::new(
            &b,
            &[],
            [0.0, -9.81, 0.0],
            Paint::Field { field: ColorField::Speed, lo: 0.0, hi: 1.0 },
            [0.0, 3.0, 10.0],
        );
        assert_eq!(s.walls.len(), 1);
        assert!((s.walls[0].point[1] - 1.5).abs() < 1e-12);
        assert_eq!(s.walls[0].normal, [0.0, 1.0, 0.0]);
    }
}
