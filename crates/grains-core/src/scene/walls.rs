//! The `[[wall]]` table: planes, boxes, cylinders, cones, discs, rectangles and STL meshes, and how
//! they move.

use super::locate::{range_message, Ctx, Seg};
use super::particles::{MAX_ANGLE_DEG, MAX_COORD, MAX_SPEED, MAX_SPIN, MAX_TIME};
use super::{Material, SceneError};
use crate::geometry::{Mesh, Scratch, Shape, SurfaceContact};
use crate::math::{DQuat, V3};
use crate::wall::{pose_at, Motion, MotionKind, Pose, WallPose};
use serde::Deserialize;

/// `grains help scene`: this table's keys.
pub(crate) const HELP: &str = r#"[[wall]]                a wall; `shape` says which (default "plane"). Finite walls are two-sided
                        surfaces: the same cylinder holds particles inside and deflects them outside.
  name                  –        name in messages and in walls.csv (default wallN).
  shape                 –        plane | box | cylinder | cone | disc | rectangle | mesh.
  material              –        material name (default: the first material); `youngs_modulus = inf`
                                 makes a rigid wall material.
  plane:     point*, normal*     m, –   a point on the plane; normal towards the particles' side.
  box:       min*, max*          m      corners (axis-aligned before `rotate`); or center* + size* (m).
  cylinder:  center*, radius*, length*  m   centre of the axis segment, radius, length;
             axis                –      direction of the axis (default [0, 1, 0]);
             caps                –      "none" (default) | "both" | "bottom" | "top" (bottom: the end
                                        at center − axis·length/2).
  cone:      center*, radius_bottom*, radius_top*, length*, axis, caps: a cone or frustum; a radius
                                 may be 0. A hopper: radius_bottom = the orifice, radius_top = the bin.
  disc:      center*, radius*, normal (default [0, 1, 0]), hole (m, radius of a central hole: an orifice).
  rectangle: center*, size* ([a, b], m), normal (default [0, 1, 0]), hole (m); side a runs along the
                                 coordinate axis least aligned with the normal, made perpendicular to it.
  mesh:      file*               –      STL file (ASCII or binary), relative to the scene file;
             scale               –      factor on the file's coordinates (default 1; e.g. 0.001 for mm);
             translate           m      added after scaling and rotating (default [0, 0, 0]).
  rotate                deg      [rx, ry, rz]: turn a box, rectangle or mesh about x, then y, then z
                                 (about its centre; a mesh about the file's origin, before translate).
  remove_at             s        the wall disappears at this time (open an orifice, drop a gate).
  torque_point          m        walls.csv reports the torque about this point (default: the rotation
                                 pivot of a rotating wall, else the wall's centre; for a plane, `point`).

[[wall.motion]]         a motion of the wall above it (several may be given; at most one rotation).
  type*                 –        translate | rotate | oscillate.
  velocity              m/s      translate: the wall's velocity.
  axis, angular_velocity –, rad/s  rotate: about `axis` (right-handed) through `pivot` (m, default the
                                 wall's centre); `rpm` may be given instead of angular_velocity.
  amplitude, frequency, direction  m, Hz, –  oscillate: x(t) = amplitude · sin(2π f (t − start)) · direction.
  start, stop           s        the motion is on from start (default 0) to stop (default: never);
                                 after stop the wall stays where it got to.
"#;

/// A `[[wall]]` table as written.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct WallSpec {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    shape: Option<String>,
    #[serde(default)]
    material: Option<String>,
    #[serde(default)]
    point: Option<[f64; 3]>,
    #[serde(default)]
    normal: Option<[f64; 3]>,
    #[serde(default)]
    min: Option<[f64; 3]>,
    #[serde(default)]
    max: Option<[f64; 3]>,
    #[serde(default)]
    center: Option<[f64; 3]>,
    #[serde(default)]
    size: Option<Vec<f64>>,
    #[serde(default)]
    radius: Option<f64>,
    #[serde(default)]
    radius_bottom: Option<f64>,
    #[serde(default)]
    radius_top: Option<f64>,
    #[serde(default)]
    length: Option<f64>,
    #[serde(default)]
    axis: Option<[f64; 3]>,
    #[serde(default)]
    caps: Option<String>,
    #[serde(default)]
    hole: Option<f64>,
    #[serde(default)]
    file: Option<String>,
    #[serde(default)]
    scale: Option<f64>,
    #[serde(default)]
    translate: Option<[f64; 3]>,
    #[serde(default)]
    rotate: Option<[f64; 3]>,
    #[serde(default)]
    remove_at: Option<f64>,
    #[serde(default)]
    torque_point: Option<[f64; 3]>,
    #[serde(default)]
    motion: Vec<MotionSpec>,
}

/// A `[[wall.motion]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotionSpec {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    axis: Option<[f64; 3]>,
    #[serde(default)]
    pivot: Option<[f64; 3]>,
    #[serde(default)]
    angular_velocity: Option<f64>,
    #[serde(default)]
    rpm: Option<f64>,
    #[serde(default)]
    amplitude: Option<f64>,
    #[serde(default)]
    frequency: Option<f64>,
    #[serde(default)]
    direction: Option<[f64; 3]>,
    #[serde(default)]
    start: Option<f64>,
    #[serde(default)]
    stop: Option<f64>,
}

/// A wall: a shape in its local frame, placed at t = 0 by `base`, moved by `motions`.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name for messages and output.
    pub name: String,
    /// The surface, in the local frame.
    pub shape: Shape,
    /// Local → world at t = 0.
    pub base: Pose,
    /// Motions (empty: the wall stands still).
    pub motions: Vec<Motion>,
    /// Index into [`super::Scene::materials`].
    pub material: usize,
    /// Time the wall disappears, s (∞: never).
    pub remove_at: f64,
    /// Point that walls.csv's torque is taken about at t = 0, m (it moves with the wall).
    pub torque_point: [f64; 3],
    /// A plane: a point on it at t = 0 (m); another wall: its centre.
    pub point: [f64; 3],
    /// A plane: its unit normal at t = 0; another wall: its local z axis in the world.
    pub normal: [f64; 3],
}

impl Wall {
    /// Where the wall is at time `t`, s.
    pub fn pose_at(&self, t: f64) -> WallPose {
        pose_at(&self.base, &self.motions, t)
    }

    /// Whether the wall exists at time `t`, s.
    pub fn present(&self, t: f64) -> bool {
        t < self.remove_at
    }

    /// Whether the wall ever moves.
    pub fn moves(&self) -> bool {
        !self.motions.is_empty()
    }

    /// Contacts (world frame: point, normal from the wall to the centre, distance) of a sphere centre
    /// `x` (m) within `reach` (m) of the wall at pose `pose`; `out` is cleared first.
    pub fn contacts_at(&self, pose: &Pose, x: V3, reach: f64, scratch: &mut Scratch, out: &mut Vec<SurfaceContact>) {
        out.clear();
        if let Shape::Plane { normal } = &self.shape {
            let n = pose.rotation * *normal;
            let d = (x - pose.translation).dot(n);
            if d < reach {
                out.push(SurfaceContact { point: x - n * d, normal: n, distance: d });
            }
            return;
        }
        self.shape.contacts(pose.to_local(x), reach, scratch, out);
        for c in out.iter_mut() {
            c.point = pose.to_world(c.point);
            c.normal = pose.rotation * c.normal;
        }
    }

    /// Smallest distance (m) from `x` to the wall at t = 0 when it is below `reach` (m), else `None`
    /// (signed for a plane: negative behind it).
    pub fn gap_at_start(&self, x: [f64; 3], reach: f64) -> Option<f64> {
        let mut scratch = Scratch::default();
        let mut out = Vec::new();
        self.contacts_at(&self.base, V3::from_array(x), reach, &mut scratch, &mut out);
        out.iter().map(|c| c.distance).reduce(f64::min)
    }
}

/// The rotation that takes the local z axis onto the unit vector `to`.
fn z_onto(to: V3) -> DQuat {
    DQuat::from_rotation_arc(V3::Z, to)
}

/// Rotation of `rotate = [rx, ry, rz]` (degrees): about x, then y, then z.
fn euler_deg(r: [f64; 3]) -> DQuat {
    let [x, y, z] = r.map(f64::to_radians);
    DQuat::from_rotation_z(z) * DQuat::from_rotation_y(y) * DQuat::from_rotation_x(x)
}

const SHAPES: &[&str] = &["plane", "box", "cylinder", "cone", "disc", "rectangle", "mesh"];

/// Check the `[[wall]]` tables.
pub(crate) fn check(ctx: &Ctx, specs: &[WallSpec], materials: &[Material]) -> Result<Vec<Wall>, SceneError> {
    let mut walls: Vec<Wall> = Vec::new();
    for (i, w) in specs.iter().enumerate() {
        let wall = check_one(ctx, i, w, materials)?;
        if let Some(j) = walls.iter().position(|o| o.name == wall.name) {
            return Err(ctx.err(
                &[Seg::Key("wall"), Seg::Index(i), Seg::Key("name")],
                format!("wall[{j}] is already named `{}`; walls.csv needs a different name for each wall", wall.name),
            ));
        }
        walls.push(wall);
    }
    Ok(walls)
}

fn check_one(ctx: &Ctx, i: usize, w: &WallSpec, materials: &[Material]) -> Result<Wall, SceneError> {
    use Seg::{Index as I, Key as K};
    let p = |k| [K("wall"), I(i), K(k)];
    let shape_name = w.shape.clone().unwrap_or_else(|| "plane".into());
    if !SHAPES.contains(&shape_name.as_str()) {
        return Err(ctx.err(&p("shape"), format!("unknown shape `{shape_name}`; allowed: {}", SHAPES.join(", "))));
    }
    // Keys each shape takes (besides name, shape, material, remove_at, torque_point, motion).
    let allowed: &[&str] = match shape_name.as_str() {
        "plane" => &["point", "normal"],
        "box" => &["min", "max", "center", "size", "rotate"],
        "cylinder" => &["center", "radius", "length", "axis", "caps"],
        "cone" => &["center", "radius_bottom", "radius_top", "length", "axis", "caps"],
        "disc" => &["center", "radius", "normal", "hole"],
        "rectangle" => &["center", "size", "normal", "hole", "rotate"],
        _ => &["file", "scale", "translate", "rotate"],
    };
    let given: [(&str, bool); 18] = [
        ("point", w.point.is_some()),
        ("normal", w.normal.is_some()),
        ("min", w.min.is_some()),
        ("max", w.max.is_some()),
        ("center", w.center.is_some()),
        ("size", w.size.is_some()),
        ("radius", w.radius.is_some()),
        ("radius_bottom", w.radius_bottom.is_some()),
        ("radius_top", w.radius_top.is_some()),
        ("length", w.length.is_some()),
        ("axis", w.axis.is_some()),
        ("caps", w.caps.is_some()),
        ("hole", w.hole.is_some()),
        ("file", w.file.is_some()),
        ("scale", w.scale.is_some()),
        ("translate", w.translate.is_some()),
        ("rotate", w.rotate.is_some()),
        ("remove_at", false),
    ];
    for (k, present) in given {
        if present && !allowed.contains(&k) {
            return Err(ctx.err(
                &p(k),
                format!("key `{k}` does not apply to shape `{shape_name}`; it takes: {}", allowed.join(", ")),
            ));
        }
    }
    let need3 = |k: &'static str, v: Option<[f64; 3]>| -> Result<[f64; 3], SceneError> {
        match v {
            // A normal is a direction (any length: issue 9, B14); everything else is a place.
            Some(v) if k == "normal" => ctx.finite3(&p(k), v, k),
            Some(v) => ctx.within3(&p(k), v, MAX_COORD, k, "m"),
            None => Err(ctx.err(&[K("wall"), I(i)], format!("shape `{shape_name}` needs key `{k}`"))),
        }
    };
    let need_pos = |k: &'static str, v: Option<f64>| -> Result<f64, SceneError> {
        match v {
            Some(v) => ctx.positive_at_most(&p(k), v, MAX_COORD, k, "m"),
            None => Err(ctx.err(&[K("wall"), I(i)], format!("shape `{shape_name}` needs key `{k}`"))),
        }
    };
    let unit = |k: &'static str, v: [f64; 3]| -> Result<V3, SceneError> {
        let v = V3::from_array(ctx.finite3(&p(k), v, k)?);
        crate::math::unit_vector(v).ok_or_else(|| ctx.err(&p(k), format!("{k} must not be the zero vector")))
    };
    let wall_size = |path: &[Seg], x: f64| ctx.positive_at_most(path, x, 2.0 * MAX_COORD, "size", "m");
    let caps = |v: &Option<String>| -> Result<[bool; 2], SceneError> {
        ctx.choice(
            &p("caps"),
            v,
            [false, false],
            &[("none", [false, false]), ("both", [true, true]), ("bottom", [true, false]), ("top", [false, true])],
        )
    };
    let rotation = match w.rotate {
        Some(r) => euler_deg(ctx.within3(&p("rotate"), r, MAX_ANGLE_DEG, "rotate", "degrees")?),
        None => DQuat::IDENTITY,
    };
    let (shape, base) = match shape_name.as_str() {
        "plane" => {
            let n = unit("normal", need3("normal", w.normal)?)?;
            let point = V3::from_array(need3("point", w.point)?);
            (Shape::Plane { normal: n }, Pose { rotation: DQuat::IDENTITY, translation: point })
        }
        "box" => {
            let (c, half) = match (w.min, w.max, w.center, &w.size) {
                (Some(a), Some(b), None, None) => {
                    let a = V3::from_array(ctx.within3(&p("min"), a, MAX_COORD, "min", "m")?);
                    let b = V3::from_array(ctx.within3(&p("max"), b, MAX_COORD, "max", "m")?);
                    if !(b.cmpgt(a).all()) {
                        return Err(ctx.err(&p("max"), "max must be greater than min along every axis"));
                    }
                    (0.5 * (a + b), 0.5 * (b - a))
                }
                (None, None, Some(c), Some(s)) if s.len() == 3 => {
                    let s: Vec<f64> = s.iter().map(|&x| wall_size(&p("size"), x)).collect::<Result<_, _>>()?;
                    (
                        V3::from_array(ctx.within3(&p("center"), c, MAX_COORD, "center", "m")?),
                        0.5 * V3::new(s[0], s[1], s[2]),
                    )
                }
                _ => {
                    return Err(ctx.err(
                        &[K("wall"), I(i)],
                        "a box takes either `min` and `max`, or `center` and `size` = [x, y, z]",
                    ))
                }
            };
            (Shape::Box { half }, Pose { rotation, translation: c })
        }
        "cylinder" | "cone" => {
            let c = V3::from_array(need3("center", w.center)?);
            let axis = unit("axis", w.axis.unwrap_or([0.0, 1.0, 0.0]))?;
            let len = need_pos("length", w.length)?;
            let caps = caps(&w.caps)?;
            let shape = if shape_name == "cylinder" {
                Shape::Cylinder { radius: need_pos("radius", w.radius)?, z0: -0.5 * len, z1: 0.5 * len, caps }
            } else {
                let r0 = ctx.non_negative(&p("radius_bottom"), w.radius_bottom.unwrap_or(f64::NAN), "radius_bottom")?;
                let r0 = ctx.in_range(&p("radius_bottom"), r0, 0.0, MAX_COORD, "radius_bottom", "m")?;
                let r1 = ctx.non_negative(&p("radius_top"), w.radius_top.unwrap_or(f64::NAN), "radius_top")?;
                let r1 = ctx.in_range(&p("radius_top"), r1, 0.0, MAX_COORD, "radius_top", "m")?;
                if r0 == 0.0 && r1 == 0.0 {
                    return Err(ctx.err(&p("radius_top"), "a cone needs at least one radius > 0"));
                }
                Shape::Cone { r0, r1, z0: -0.5 * len, z1: 0.5 * len, caps }
            };
            (shape, Pose { rotation: z_onto(axis), translation: c })
        }
        "disc" => {
            let c = V3::from_array(need3("center", w.center)?);
            let n = unit("normal", w.normal.unwrap_or([0.0, 1.0, 0.0]))?;
            let radius = need_pos("radius", w.radius)?;
            let hole = ctx.in_range(&p("hole"), w.hole.unwrap_or(0.0), 0.0, MAX_COORD, "hole", "m")?;
            if hole >= radius {
                return Err(ctx.err(&p("hole"), format!("hole must be smaller than radius = {radius} m")));
            }
            (Shape::Disc { radius, hole }, Pose { rotation: z_onto(n), translation: c })
        }
        "rectangle" => {
            let c = V3::from_array(need3("center", w.center)?);
            let n = unit("normal", w.normal.unwrap_or([0.0, 1.0, 0.0]))?;
            let size = match &w.size {
                Some(s) if s.len() == 2 => [wall_size(&p("size"), s[0])?, wall_size(&p("size"), s[1])?],
                _ => return Err(ctx.err(&[K("wall"), I(i)], "a rectangle needs `size` = [a, b] (m)")),
            };
            let hole = ctx.in_range(&p("hole"), w.hole.unwrap_or(0.0), 0.0, MAX_COORD, "hole", "m")?;
            if 2.0 * hole >= size[0].min(size[1]) {
                return Err(ctx.err(&p("hole"), "hole must fit inside the rectangle: 2 × hole < both sides"));
            }
            // Local x along the coordinate axis least aligned with n, made perpendicular to it.
            let k = (0..3).min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(0);
            let mut a = V3::ZERO;
            a[k] = 1.0;
            let u = (a - n * a.dot(n)).normalize();
            let v = n.cross(u);
            let frame = DQuat::from_mat3(&glam::DMat3::from_cols(u, v, n));
            (
                Shape::Rectangle { half: [0.5 * size[0], 0.5 * size[1]], hole },
                Pose { rotation: rotation * frame, translation: c },
            )
        }
        _ => {
            let file = w.file.clone().ok_or_else(|| ctx.err(&[K("wall"), I(i)], "shape `mesh` needs key `file`"))?;
            let path = ctx.path_of(&file);
            let tris = crate::geometry::stl::read_stl(&path).map_err(|e| ctx.err(&p("file"), e))?;
            let scale = ctx.positive_at_most(&p("scale"), w.scale.unwrap_or(1.0), MAX_COORD, "scale", "")?;
            let shift = V3::from_array(ctx.within3(
                &p("translate"),
                w.translate.unwrap_or([0.0; 3]),
                MAX_COORD,
                "translate",
                "m",
            )?);
            let placed: Vec<[V3; 3]> = tris.iter().map(|t| t.map(|x| rotation * (x * scale) + shift)).collect();
            // Every vertex, once scaled and placed, must be a place a run can reach (B13; a NaN in the file too).
            if let Some((k, v)) = placed
                .iter()
                .flatten()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && v.abs().max_element() <= MAX_COORD))
            {
                return Err(ctx.err(
                    &p("file"),
                    format!(
                        "{}: vertex {} of triangle {} is at {:?} once scaled and placed: every coordinate must be \
                         finite and within ±{MAX_COORD:e} m",
                        path.display(),
                        k % 3,
                        k / 3,
                        v.to_array()
                    ),
                ));
            }
            // Vertices stay in world coordinates at t = 0 (identity pose).
            (Shape::Mesh(Box::new(Mesh::from_triangles(&placed))), Pose::IDENTITY)
        }
    };
    let centre = match (&shape, shape.bounds()) {
        (Shape::Mesh(_), Some((lo, hi))) => 0.5 * (lo + hi),
        _ => base.translation,
    };
    let mut motions = Vec::new();
    let mut rotations = 0;
    for (j, m) in w.motion.iter().enumerate() {
        let q = |k| [K("wall"), I(i), K("motion"), I(j), K(k)];
        let start = ctx.in_range(&q("start"), m.start.unwrap_or(0.0), 0.0, MAX_TIME, "start", "s")?;
        let stop = m.stop.unwrap_or(f64::INFINITY);
        if stop.is_finite() && stop > MAX_TIME {
            return Err(ctx.err(&q("stop"), range_message("stop", stop, start, MAX_TIME, "s")));
        }
        if stop.is_nan() || stop <= start {
            return Err(ctx.err(&q("stop"), format!("stop must be after start = {start} s")));
        }
        let kind = match m.kind.as_str() {
            "translate" => MotionKind::Translate {
                velocity: V3::from_array(ctx.within3(
                    &q("velocity"),
                    m.velocity.ok_or_else(|| ctx.err(&q("type"), "a translate motion needs `velocity` (m/s)"))?,
                    MAX_SPEED,
                    "velocity",
                    "m/s",
                )?),
            },
            "rotate" => {
                rotations += 1;
                if rotations > 1 {
                    return Err(ctx.err(&q("type"), "a wall takes at most one rotate motion"));
                }
                let axis = m.axis.ok_or_else(|| ctx.err(&q("type"), "a rotate motion needs `axis`"))?;
                let axis = crate::math::unit_vector(V3::from_array(ctx.finite3(&q("axis"), axis, "axis")?))
                    .ok_or_else(|| ctx.err(&q("axis"), "axis must not be the zero vector"))?;
                let omega = match (m.angular_velocity, m.rpm) {
                    (Some(w), None) if w.is_finite() => w,
                    (None, Some(r)) if r.is_finite() => r * 2.0 * std::f64::consts::PI / 60.0,
                    _ => {
                        return Err(ctx.err(
                            &q("type"),
                            "a rotate motion needs one of `angular_velocity` (rad/s) or `rpm`, a finite number",
                        ))
                    }
                };
                let rpm_max = (MAX_SPIN * 60.0 / (2.0 * std::f64::consts::PI)).floor();
                if let Some(r) = m.rpm {
                    ctx.in_range(&q("rpm"), r, -rpm_max, rpm_max, "rpm", "rev/min")?;
                }
                let omega =
                    ctx.in_range(&q("angular_velocity"), omega, -MAX_SPIN, MAX_SPIN, "angular_velocity", "rad/s")?;
                let pivot = match m.pivot {
                    Some(v) => V3::from_array(ctx.within3(&q("pivot"), v, MAX_COORD, "pivot", "m")?),
                    None => centre,
                };
                MotionKind::Rotate { axis: axis.normalize(), pivot, omega }
            }
            "oscillate" => {
                let dir = m.direction.ok_or_else(|| ctx.err(&q("type"), "an oscillate motion needs `direction`"))?;
                let dir = crate::math::unit_vector(V3::from_array(ctx.finite3(&q("direction"), dir, "direction")?))
                    .ok_or_else(|| ctx.err(&q("direction"), "direction must not be the zero vector"))?;
                let amplitude = ctx.positive(&q("amplitude"), m.amplitude.unwrap_or(f64::NAN), "amplitude")?;
                let amplitude = ctx.in_range(&q("amplitude"), amplitude, 0.0, MAX_COORD, "amplitude", "m")?;
                let frequency = ctx.positive(&q("frequency"), m.frequency.unwrap_or(f64::NAN), "frequency")?;
                let top = MAX_SPIN / (2.0 * std::f64::consts::PI);
                let frequency = ctx.in_range(&q("frequency"), frequency, 0.0, top, "frequency", "Hz")?;
                // The peak speed 2π f A must be a speed a particle may have.
                let peak = 2.0 * std::f64::consts::PI * frequency * amplitude;
                if peak > MAX_SPEED {
                    return Err(ctx.err(
                        &q("frequency"),
                        format!(
                            "the wall's peak speed 2π × frequency × amplitude = {peak:.4e} m/s is above \
                             {MAX_SPEED:e} m/s, the range grains accepts"
                        ),
                    ));
                }
                MotionKind::Oscillate { amplitude, frequency, direction: dir.normalize() }
            }
            other => {
                return Err(ctx
                    .err(&q("type"), format!("unknown motion type `{other}`; allowed: translate, rotate, oscillate")))
            }
        };
        motions.push(Motion { kind, start, stop });
    }
    let remove_at = match w.remove_at {
        Some(t) => {
            let t = ctx.positive(&p("remove_at"), t, "remove_at")?;
            ctx.in_range(&p("remove_at"), t, 0.0, MAX_TIME, "remove_at", "s")?
        }
        None => f64::INFINITY,
    };
    let pivot = motions.iter().find_map(|m| match m.kind {
        MotionKind::Rotate { pivot, .. } => Some(pivot),
        _ => None,
    });
    let torque_point = match w.torque_point {
        Some(t) => ctx.within3(&p("torque_point"), t, MAX_COORD, "torque_point", "m")?,
        None => pivot.unwrap_or(centre).to_array(),
    };
    let normal = match &shape {
        Shape::Plane { normal } => *normal,
        _ => base.rotation * V3::Z,
    };
    Ok(Wall {
        name: w.name.clone().unwrap_or_else(|| format!("wall{i}")),
        shape,
        base,
        motions,
        material: ctx.material_index(&p("material"), &w.material, materials)?,
        remove_at,
        torque_point,
        point: base.translation.to_array(),
        normal: normal.to_array(),
    })
}
