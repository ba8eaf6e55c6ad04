//! Insertion regions (box, cylinder, closed STL mesh), the distance to a wall, and a hashed cell grid
//! that random sequential addition inserts into as it goes.

use super::keys::Tbl;
use crate::geometry::{Scratch, Shape};
use crate::math::{SplitMix64, V3};
use crate::scene::particles::MAX_COORD;
use crate::scene::{SceneError, Wall};
use std::collections::HashMap;

/// A region particles are created in: they lie wholly inside it.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// Axis-aligned box.
    Box {
        /// Lower corner, m.
        min: V3,
        /// Upper corner, m.
        max: V3,
    },
    /// Circular cylinder (with its end discs).
    Cylinder {
        /// Middle of the axis segment, m.
        center: V3,
        /// Unit axis.
        axis: V3,
        /// Radius, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
    },
    /// The inside of a closed triangle mesh (world coordinates).
    Mesh {
        /// The mesh as a shape (for `inside` and the distance to its surface).
        shape: Box<Shape>,
        /// Bounding box, m.
        lo: V3,
        /// Bounding box, m.
        hi: V3,
        /// Enclosed volume, m³ (divergence theorem).
        volume: f64,
    },
}

/// Distance from `x` to the plane of wall `w`, positive on the particles' side, m. A particle of radius
/// r at x is clear of the wall when `wall_gap(w, x, r) >= r` (m; ∞ when farther than r).
pub fn wall_gap(w: &Wall, x: [f64; 3], r: f64) -> f64 {
    w.gap_at_start(x, r).unwrap_or(f64::INFINITY)
}

/// Two unit vectors perpendicular to the unit `axis` and to each other.
fn basis(axis: V3) -> (V3, V3) {
    let helper = if axis.x.abs() < 0.9 { V3::X } else { V3::Y };
    let e1 = axis.cross(helper).normalize();
    (e1, axis.cross(e1))
}

impl Region {
    /// Read a `region = { shape = ..., ... }` table. `allow_stl`: fills may use a mesh, pours may not.
    pub(crate) fn parse(t: &Tbl, allow_stl: bool) -> Result<Region, SceneError> {
        let shapes = if allow_stl { "\"box\", \"cylinder\" or \"stl\"" } else { "\"box\" or \"cylinder\"" };
        let shape = t.string("shape")?.ok_or_else(|| t.err("", format!("a region needs `shape`: {shapes}")))?;
        match shape {
            "box" => {
                t.allow(&["shape", "min", "max"], "a box region")?;
                let min = t.req_vec3("min", "a box region")?;
                let min = t.ctx.within3(&t.at("min"), min, MAX_COORD, "min", "m")?;
                let max = t.req_vec3("max", "a box region")?;
                let max = t.ctx.within3(&t.at("max"), max, MAX_COORD, "max", "m")?;
                if (0..3).any(|k| max[k] <= min[k]) {
                    return Err(t.err("max", format!("max {max:?} must exceed min {min:?} along every axis")));
                }
                Ok(Region::Box { min: V3::from_array(min), max: V3::from_array(max) })
            }
            "cylinder" => {
                t.allow(&["shape", "center", "axis", "radius", "length"], "a cylinder region")?;
                let center = t.req_vec3("center", "a cylinder region")?;
                let center = t.ctx.within3(&t.at("center"), center, MAX_COORD, "center", "m")?;
                let size = |k: &'static str| -> Result<f64, SceneError> {
                    let v = t.req_pos(k, "a cylinder region")?;
                    t.ctx.in_range(&t.at(k), v, 0.0, MAX_COORD, k, "m")
                };
                let axis = crate::math::unit_vector(V3::from_array(t.req_vec3("axis", "a cylinder region")?))
                    .ok_or_else(|| t.err("axis", "axis must not be the zero vector"))?;
                Ok(Region::Cylinder {
                    center: V3::from_array(center),
                    axis: axis.normalize(),
                    radius: size("radius")?,
                    length: size("length")?,
                })
            }
            "stl" if allow_stl => {
                t.allow(&["shape", "file", "scale", "translate"], "an stl region")?;
                let file = t.string("file")?.ok_or_else(|| t.err("", "an stl region needs `file`"))?;
                let scale = t.pos("scale")?.unwrap_or(1.0);
                let scale = t.ctx.in_range(&t.at("scale"), scale, 0.0, MAX_COORD, "scale", "")?;
                let shift = V3::from_array(t.vec3_within("translate", MAX_COORD, "m")?.unwrap_or([0.0; 3]));
                let path = t.ctx.path_of(file);
                let tris = crate::geometry::stl::read_stl(&path).map_err(|e| t.err("file", e))?;
                if tris.is_empty() {
                    return Err(t.err("file", format!("{}: the mesh has no triangles", path.display())));
                }
                let tris: Vec<[V3; 3]> = tris.iter().map(|tr| tr.map(|v| v * scale + shift)).collect();
                // Every vertex, scaled and placed, must be a place a run can reach (B13; a NaN in the file too).
                if let Some((k, v)) = tris
                    .iter()
                    .flatten()
                    .enumerate()
                    .find(|(_, v)| !(v.is_finite() && v.abs().max_element() <= MAX_COORD))
                {
                    return Err(t.err(
                        "file",
                        format!(
                            "{}: vertex {} of triangle {} is at {:?} once scaled and placed: every coordinate must \
                             be finite and within ±{MAX_COORD:e} m",
                            path.display(),
                            k % 3,
                            k / 3,
                            v.to_array()
                        ),
                    ));
                }
                let mut lo = V3::splat(f64::INFINITY);
                let mut hi = V3::splat(f64::NEG_INFINITY);
                let mut vol6 = 0.0;
                for tr in &tris {
                    for v in tr {
                        lo = lo.min(*v);
                        hi = hi.max(*v);
                    }
                    vol6 += tr[0].dot(tr[1].cross(tr[2]));
                }
                let shape = Shape::Mesh(Box::new(crate::geometry::Mesh::from_triangles(&tris)));
                if shape.inside((lo + hi) * 0.5).is_none() {
                    return Err(t.err(
                        "file",
                        format!(
                            "{}: the mesh does not bound a volume (it must be closed) or inside tests are unavailable",
                            path.display()
                        ),
                    ));
                }
                Ok(Region::Mesh { shape: Box::new(shape), lo, hi, volume: (vol6 / 6.0).abs() })
            }
            other => Err(t.err("shape", format!("unknown region shape `{other}`; allowed: {shapes}"))),
        }
    }

    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        match self {
            Region::Box { min, max } => {
                let d = *max - *min;
                d.x * d.y * d.z
            }
            Region::Cylinder { radius, length, .. } => std::f64::consts::PI * radius * radius * length,
            Region::Mesh { volume, .. } => *volume,
        }
    }

    /// Axis-aligned bounding box (lo, hi), m.
    pub fn bounds(&self) -> (V3, V3) {
        match self {
            Region::Box { min, max } => (*min, *max),
            Region::Cylinder { center, axis, radius, length } => {
                // Half extent along world axis k: |a_k| L/2 + R √(1 − a_k²).
                let h = V3::new(
                    axis.x.abs() * length / 2.0 + radius * (1.0 - axis.x * axis.x).max(0.0).sqrt(),
                    axis.y.abs() * length / 2.0 + radius * (1.0 - axis.y * axis.y).max(0.0).sqrt(),
                    axis.z.abs() * length / 2.0 + radius * (1.0 - axis.z * axis.z).max(0.0).sqrt(),
                );
                (*center - h, *center + h)
            }
            Region::Mesh { lo, hi, .. } => (*lo, *hi),
        }
    }

    /// Whether a sphere of radius r can lie wholly inside at all.
    pub fn fits(&self, r: f64) -> bool {
        match self {
            Region::Box { min, max } => (0..3).all(|k| max[k] - min[k] >= 2.0 * r),
            Region::Cylinder { radius, length, .. } => *radius >= r && *length >= 2.0 * r,
            Region::Mesh { lo, hi, .. } => (0..3).all(|k| hi[k] - lo[k] >= 2.0 * r),
        }
    }

    /// A uniformly random centre for a sphere of radius r lying wholly inside, or None when the draw
    /// missed (mesh regions and the cylinder's disc draw by rejection).
    pub fn sample_centre(&self, r: f64, rng: &mut SplitMix64, scratch: &mut Scratch) -> Option<V3> {
        let u = |rng: &mut SplitMix64, a: f64, b: f64| a + (b - a) * rng.next_f64();
        match self {
            Region::Box { min, max } => {
                Some(V3::new(u(rng, min.x + r, max.x - r), u(rng, min.y + r, max.y - r), u(rng, min.z + r, max.z - r)))
            }
            Region::Cylinder { center, axis, radius, length } => {
                let rr = radius - r;
                let h = length / 2.0 - r;
                let s = u(rng, -h, h);
                let a = u(rng, -1.0, 1.0);
                let b = u(rng, -1.0, 1.0);
                if a * a + b * b > 1.0 {
                    return None;
                }
                let (e1, e2) = basis(*axis);
                Some(*center + *axis * s + e1 * (a * rr) + e2 * (b * rr))
            }
            Region::Mesh { shape, lo, hi, .. } => {
                let x = V3::new(u(rng, lo.x + r, hi.x - r), u(rng, lo.y + r, hi.y - r), u(rng, lo.z + r, hi.z - r));
                if shape.inside(x) != Some(true) {
                    return None;
                }
                let mut out = Vec::new();
                shape.contacts(x, r, scratch, &mut out);
                if out.iter().any(|c| c.distance < r) {
                    return None;
                }
                Some(x)
            }
        }
    }

    /// Whether the sphere (x, r) lies wholly inside (tolerance 1e-12 of the region's size).
    pub fn holds(&self, x: V3, r: f64) -> bool {
        let (lo, hi) = self.bounds();
        let tol = 1e-12 * (hi - lo).max_element();
        match self {
            Region::Box { min, max } => (0..3).all(|k| x[k] - r >= min[k] - tol && x[k] + r <= max[k] + tol),
            Region::Cylinder { center, axis, radius, length } => {
                let d = x - *center;
                let s = d.dot(*axis);
                let radial = (d - *axis * s).length();
                s.abs() + r <= length / 2.0 + tol && radial + r <= radius + tol
            }
            Region::Mesh { shape, .. } => {
                let mut out = Vec::new();
                shape.contacts(x, r, &mut Scratch::default(), &mut out);
                shape.inside(x) == Some(true) && out.iter().all(|c| c.distance >= r - tol)
            }
        }
    }

    /// A short description for messages.
    pub fn describe(&self) -> String {
        match self {
            Region::Box { min, max } => format!("box {:?}–{:?} m", min.to_array(), max.to_array()),
            Region::Cylinder { center, axis, radius, length } => format!(
                "cylinder centre {:?} axis {:?} radius {radius} m length {length} m",
                center.to_array(),
                axis.to_array()
            ),
            Region::Mesh { volume, .. } => format!("closed mesh of volume {volume:.4e} m³"),
        }
    }
}

/// A hashed grid of spheres that grows as spheres are added: O(1) overlap tests per query.
#[derive(Debug, Clone)]
pub(crate) struct HashGrid {
    inv_cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
    pos: Vec<V3>,
    rad: Vec<f64>,
    r_max: f64,
}

impl HashGrid {
    /// A grid of cubic cells of edge `cell` (m; about the largest diameter).
    pub(crate) fn new(cell: f64) -> HashGrid {
        HashGrid {
            inv_cell: 1.0 / cell.max(1e-300),
            cells: HashMap::new(),
            pos: Vec::new(),
            rad: Vec::new(),
            r_max: 0.0,
        }
    }

    fn key(&self, x: V3) -> [i64; 3] {
        let c = |v: f64| (v * self.inv_cell).floor().clamp(-1e15, 1e15) as i64;
        [c(x.x), c(x.y), c(x.z)]
    }

    pub(crate) fn insert(&mut self, x: V3, r: f64) {
        let k = self.key(x);
        self.cells.entry(k).or_default().push(self.pos.len() as u32);
        self.pos.push(x);
        self.rad.push(r);
        self.r_max = self.r_max.max(r);
    }

    /// Whether a sphere (x, r) overlaps none of the spheres in the grid (|x − x_j| ≥ r + r_j).
    pub(crate) fn clear(&self, x: V3, r: f64) -> bool {
        let reach = r + self.r_max;
        let n = (reach * self.inv_cell).ceil().max(1.0) as i64;
        let c = self.key(x);
        for dz in -n..=n {
            for dy in -n..=n {
                for dx in -n..=n {
                    if let Some(list) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in list {
                            let j = j as usize;
                            let s = r + self.rad[j];
                            if self.pos[j].distance_squared(x) < s * s {
                                return false;
                            }
                        }
                    }
                }
            }
        }
        true
    }
}

/// Spheres to keep clear of: those up to `split` in radius in a grid of cell 2·split, larger ones in a
/// second grid sized to them, so that a few large particles do not make the small ones' cells large.
#[derive(Debug, Clone)]
pub(crate) struct Obstacles {
    split: f64,
    small: HashGrid,
    big: HashGrid,
}

impl Obstacles {
    /// `split`: the largest radius to be inserted; `r_big`: the largest radius of all.
    pub(crate) fn new(split: f64, r_big: f64) -> Obstacles {
        Obstacles { split, small: HashGrid::new(2.0 * split), big: HashGrid::new(2.0 * r_big.max(split)) }
    }

    pub(crate) fn insert(&mut self, x: V3, r: f64) {
        if r <= self.split {
            self.small.insert(x, r)
        } else {
            self.big.insert(x, r)
        }
    }

    pub(crate) fn clear(&self, x: V3, r: f64) -> bool {
        self.small.clear(x, r) && (self.big.pos.is_empty() || self.big.clear(x, r))
    }
}
