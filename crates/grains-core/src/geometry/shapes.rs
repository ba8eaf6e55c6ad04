//! Closest points, bounds, inside tests and drawing meshes of the analytic shapes (stub).
use super::{Scratch, Shape, SurfaceContact};
use crate::math::V3;

pub(super) fn contacts(_s: &Shape, _x: V3, _reach: f64, _scratch: &mut Scratch, _out: &mut Vec<SurfaceContact>) {}
pub(super) fn bounds(_s: &Shape) -> Option<(V3, V3)> {
    None
}
pub(super) fn inside(_s: &Shape, _x: V3) -> Option<bool> {
    None
}
pub(super) fn tessellate(_s: &Shape, _segments: usize) -> (Vec<V3>, Vec<[u32; 3]>) {
    (Vec::new(), Vec::new())
}
