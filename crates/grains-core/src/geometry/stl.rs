//! STL files (stub).
use crate::math::V3;

/// Read the triangles of an ASCII or binary STL file.
pub fn read_stl(path: &std::path::Path) -> Result<Vec<[V3; 3]>, String> {
    Err(format!("{}: STL reading not yet built", path.display()))
}
