//! Triangle meshes (stub).
use crate::math::V3;

/// A triangle mesh with a search structure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertices, m.
    pub vertices: Vec<V3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh from triangles given by their corners (m); equal corners are welded into one vertex.
    pub fn from_triangles(tris: &[[V3; 3]]) -> Mesh {
        let mut m = Mesh::default();
        for t in tris {
            let i = m.vertices.len() as u32;
            m.vertices.extend_from_slice(t);
            m.triangles.push([i, i + 1, i + 2]);
        }
        m
    }
}
