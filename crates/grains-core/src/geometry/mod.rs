//! Wall geometry: the surfaces particles touch, in each wall's own (local) frame.
//!
//! A wall is a [`Shape`] placed in the world by a pose (rotation + translation, see `crate::wall`).
//! Contact detection works in the local frame: the sphere centre is brought into it, the shape
//! returns its [`SurfaceContact`]s, and the caller turns them back into the world.
//!
//! Contacts are the local minima of the distance from the sphere centre over the surface: a finite
//! surface is made of patches (faces, lateral surfaces, caps, triangles); a candidate closest point on
//! one patch counts only if no other patch that contains that point is nearer, and candidates at the
//! same point merge into one. So a sphere on the seam of two coplanar triangles, on an edge or on a
//! vertex of a mesh gets one contact, and a sphere in a concave corner gets one per face.
//!
//! Finite surfaces are two-sided and of zero thickness: the normal points from the surface to the
//! sphere centre, whichever side it is on, so a cylinder holds particles inside and deflects them
//! outside with the same code. Only [`Shape::Plane`] is one-sided (signed distance, as before).

pub mod mesh;
pub mod shapes;
pub mod stl;

pub use mesh::Mesh;

use crate::math::V3;

/// One contact of a sphere centre with a surface, in the shape's local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// Closest point on the surface, m.
    pub point: V3,
    /// Unit normal from the surface towards the sphere centre (for a plane: the plane's normal).
    pub normal: V3,
    /// Distance from the sphere centre to the surface along `normal`, m (signed for a plane, ≥ 0
    /// otherwise): the overlap is r − distance.
    pub distance: f64,
}

/// A wall surface in its local frame. Lengths in m, angles in rad.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Infinite plane through the origin with unit normal `normal`, one-sided.
    Plane {
        /// Unit normal, towards the side the particles are on.
        normal: V3,
    },
    /// Box centred at the origin with half-sizes `half` along the local axes: its six faces.
    Box {
        /// Half-sizes, m.
        half: V3,
    },
    /// Lateral surface of a circular cylinder about the local z axis from z = `z0` to `z1`, with an
    /// optional disc at each end.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Lower end, m.
        z0: f64,
        /// Upper end, m (> z0).
        z1: f64,
        /// Disc caps at z0 and z1.
        caps: [bool; 2],
    },
    /// Lateral surface of a cone or frustum about the local z axis: radius `r0` at z = `z0`, `r1` at
    /// `z1` (either may be 0: a cone), with optional end discs.
    Cone {
        /// Radius at z0, m.
        r0: f64,
        /// Radius at z1, m.
        r1: f64,
        /// Lower end, m.
        z0: f64,
        /// Upper end, m (> z0).
        z1: f64,
        /// Disc caps at z0 and z1 (a cap of radius 0 is nothing).
        caps: [bool; 2],
    },
    /// Disc in the local z = 0 plane centred at the origin, radius `radius`, with a concentric round
    /// hole of radius `hole` (0 = none): an annulus, i.e. a plate with an orifice.
    Disc {
        /// Outer radius, m.
        radius: f64,
        /// Hole radius, m (0 ≤ hole < radius).
        hole: f64,
    },
    /// Rectangle in the local z = 0 plane centred at the origin, half-sizes `half` along x and y, with
    /// a round hole of radius `hole` at the centre (0 = none).
    Rectangle {
        /// Half-sizes along local x and y, m.
        half: [f64; 2],
        /// Hole radius, m (0 = none; smaller than both half-sizes).
        hole: f64,
    },
    /// Triangle mesh (from an STL file), vertices already in the local frame.
    Mesh(Box<Mesh>),
}

impl Shape {
    /// Push every contact of a sphere centred at `x` (local frame, m) whose distance is below `reach`
    /// (m) into `out` (not cleared). At most [`MAX_CONTACTS`] contacts per shape. `scratch` is reused
    /// working memory, so no call allocates once it has grown.
    pub fn contacts(&self, x: V3, reach: f64, scratch: &mut Scratch, out: &mut Vec<SurfaceContact>) {
        shapes::contacts(self, x, reach, scratch, out)
    }

    /// Axis-aligned bounding box of the surface in the local frame (lo, hi), m; `None` for a plane.
    pub fn bounds(&self) -> Option<(V3, V3)> {
        shapes::bounds(self)
    }

    /// Whether the local point `x` lies inside the closed volume the shape bounds (box; cylinder or
    /// cone with both caps, or a capped cone ending in a point; closed mesh), `None` when the shape
    /// bounds no volume. Used by fills.
    pub fn inside(&self, x: V3) -> Option<bool> {
        shapes::inside(self, x)
    }

    /// A triangle mesh of the surface in the local frame for drawing (`segments` around a circle):
    /// vertices (m) and triangles (indices, counter-clockwise seen from the side the particles are on
    /// when the shape has one). A plane gives nothing (it is drawn clipped to a region elsewhere).
    pub fn tessellate(&self, segments: usize) -> (Vec<V3>, Vec<[u32; 3]>) {
        shapes::tessellate(self, segments)
    }
}

/// Most contacts one shape gives one sphere (a sphere in a box's corner touches three faces; a mesh
/// may have more concave faces around it, and the nearest are kept).
pub const MAX_CONTACTS: usize = 6;

/// Reusable working memory of [`Shape::contacts`].
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Candidate closest points (patch id, contact).
    pub candidates: Vec<(u32, SurfaceContact)>,
    /// Triangle ids near the query (meshes).
    pub triangles: Vec<u32>,
}
