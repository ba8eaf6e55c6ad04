//! Triangle meshes: welded vertices, a bounding volume hierarchy (BVH) over the triangles' boxes for
//! proximity queries and ray casts, closedness and inside tests.
use crate::math::V3;
use std::collections::HashMap;

/// Triangles per BVH leaf.
const LEAF: usize = 4;
/// Traversal stack depth: a median-split BVH over fewer than 2³² triangles is at most 31 levels deep.
const STACK: usize = 64;

/// One BVH node: a box (m) and either a leaf range of `order` or two children.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    lo: V3,
    hi: V3,
    /// Leaf: first index into `order`; inner node: index of the right child (the left is the next node).
    start: u32,
    /// Leaf: number of triangles (> 0); inner node: 0.
    count: u32,
}

/// A triangle mesh with a search structure (a BVH over the triangles' bounding boxes).
///
/// `vertices` and `triangles` are public for reading; after changing them call [`Mesh::rebuild`], or
/// queries scan every triangle (correct but slow).
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Vertices, m.
    pub vertices: Vec<V3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    nodes: Vec<Node>,
    order: Vec<u32>,
    lo: V3,
    hi: V3,
    closed: bool,
}

impl PartialEq for Mesh {
    /// Equal vertices and triangles (the search structure follows from them).
    fn eq(&self, other: &Mesh) -> bool {
        self.vertices == other.vertices && self.triangles == other.triangles
    }
}

impl Mesh {
    /// A mesh from triangles given by their corners (m); equal corners (exactly, or within 1e-12 of
    /// the mesh's bounding-box diagonal) are welded into one vertex, and triangles that collapse to
    /// an edge or a point by welding are dropped.
    pub fn from_triangles(tris: &[[V3; 3]]) -> Mesh {
        let (mut lo, mut hi) = (V3::splat(f64::INFINITY), V3::splat(f64::NEG_INFINITY));
        for c in tris.iter().flatten() {
            if c.is_finite() {
                lo = lo.min(*c);
                hi = hi.max(*c);
            }
        }
        let size = if lo.x <= hi.x { (hi - lo).length() } else { 0.0 };
        let eps = 1e-12 * size;
        let cell = if eps > 0.0 { eps } else { 1.0 };
        let key = |c: V3| {
            let q = ((c - lo) / cell).floor();
            [q.x as i64, q.y as i64, q.z as i64]
        };
        let mut buckets: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let mut vertices: Vec<V3> = Vec::new();
        let mut triangles = Vec::with_capacity(tris.len());
        for t in tris {
            let mut idx = [0u32; 3];
            for (k, &c) in t.iter().enumerate() {
                let kc = key(c);
                let mut found = None;
                'search: for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            let kk = [kc[0].saturating_add(dx), kc[1].saturating_add(dy), kc[2].saturating_add(dz)];
                            if let Some(b) = buckets.get(&kk) {
                                for &i in b {
                                    let v = vertices[i as usize];
                                    if v == c || (v - c).length() <= eps {
                                        found = Some(i);
                                        break 'search;
                                    }
                                }
                            }
                        }
                    }
                }
                idx[k] = match found {
                    Some(i) => i,
                    None => {
                        let i = vertices.len() as u32;
                        vertices.push(c);
                        buckets.entry(kc).or_default().push(i);
                        i
                    }
                };
            }
            if idx[0] != idx[1] && idx[1] != idx[2] && idx[0] != idx[2] {
                triangles.push(idx);
            }
        }
        Mesh::new(vertices, triangles)
    }

    /// A mesh from vertices (m) and triangles (indices into `vertices`, each below its length), with
    /// its search structure built. No welding.
    pub fn new(vertices: Vec<V3>, triangles: Vec<[u32; 3]>) -> Mesh {
        let mut m = Mesh { vertices, triangles, ..Mesh::default() };
        m.rebuild();
        m
    }

    /// The same triangles with every vertex moved by `f` (m → m), search structure rebuilt.
    pub fn transformed(&self, f: impl Fn(V3) -> V3) -> Mesh {
        Mesh::new(self.vertices.iter().map(|&v| f(v)).collect(), self.triangles.clone())
    }

    /// Rebuild the search structure, bounds and closedness after `vertices` or `triangles` changed.
    pub fn rebuild(&mut self) {
        self.closed = closed(&self.triangles);
        let (mut lo, mut hi) = (V3::splat(f64::INFINITY), V3::splat(f64::NEG_INFINITY));
        for v in &self.vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        self.lo = lo;
        self.hi = hi;
        let n = self.triangles.len();
        self.order = (0..n as u32).collect();
        self.nodes.clear();
        if n == 0 {
            return;
        }
        let boxes: Vec<(V3, V3)> = (0..n).map(|t| self.tri_box(t)).collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF + 1);
        build(&mut nodes, &mut self.order, 0, &boxes);
        self.nodes = nodes;
    }

    /// Local axis-aligned bounding box (lo, hi) of the vertices, m; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(V3, V3)> {
        if self.vertices.is_empty() {
            None
        } else if self.lo.x <= self.hi.x {
            Some((self.lo, self.hi))
        } else {
            let (mut lo, mut hi) = (V3::splat(f64::INFINITY), V3::splat(f64::NEG_INFINITY));
            for v in &self.vertices {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
            Some((lo, hi))
        }
    }

    /// Corners of triangle `t`, m.
    #[inline]
    pub fn corners(&self, t: usize) -> [V3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    fn tri_box(&self, t: usize) -> (V3, V3) {
        let [a, b, c] = self.corners(t);
        (a.min(b).min(c), a.max(b).max(c))
    }

    fn search_ok(&self) -> bool {
        self.order.len() == self.triangles.len() && (self.triangles.is_empty() || !self.nodes.is_empty())
    }

    /// Replace `out` by the ids of the triangles whose bounding box is nearer than `reach` (m) to `x`
    /// (m): every triangle that can have a point nearer than `reach`. Allocates only when `out` grows.
    pub fn near(&self, x: V3, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        if reach.is_nan() || reach <= 0.0 {
            return;
        }
        let r2 = reach * reach;
        if !self.search_ok() {
            // Stale search structure (fields edited without `rebuild`): scan.
            for t in 0..self.triangles.len() {
                let (lo, hi) = self.tri_box(t);
                if box_dist2(x, lo, hi) < r2 {
                    out.push(t as u32);
                }
            }
            return;
        }
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top];
            let node = self.nodes[i as usize];
            if box_dist2(x, node.lo, node.hi) >= r2 {
                continue;
            }
            if node.count > 0 {
                for &t in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    let (lo, hi) = self.tri_box(t as usize);
                    if box_dist2(x, lo, hi) < r2 {
                        out.push(t);
                    }
                }
            } else {
                // The left child follows its parent; `start` is the right child.
                stack[top] = node.start;
                stack[top + 1] = i + 1;
                top += 2;
            }
        }
    }

    /// Whether every edge is shared by exactly two triangles (a closed surface, bounding a volume).
    pub fn is_closed(&self) -> bool {
        if self.search_ok() {
            self.closed
        } else {
            closed(&self.triangles)
        }
    }

    /// Whether `x` (m) lies inside the closed mesh: parity of the crossings of three rays in fixed,
    /// unrelated directions, the majority deciding (a ray grazing an edge or a vertex miscounts at
    /// most one of them). Meaningless for an open mesh (see [`Mesh::is_closed`]).
    pub fn inside(&self, x: V3) -> bool {
        let Some((lo, hi)) = self.bounds() else { return false };
        if !(x.cmpge(lo).all() && x.cmple(hi).all()) {
            return false;
        }
        const DIRS: [V3; 3] = [
            V3::new(0.5773790612, 0.5664132047, 0.5881307812),
            V3::new(-0.7071392, 0.3162611, -0.6324298),
            V3::new(0.1371743, -0.9561273, 0.2588190),
        ];
        let votes = DIRS.iter().filter(|d| self.crossings(x, d.normalize()) % 2 == 1).count();
        votes >= 2
    }

    /// Number of triangles the ray x + t d, t > 0, crosses (Möller–Trumbore ray–triangle test).
    fn crossings(&self, x: V3, d: V3) -> usize {
        let inv = d.recip();
        let hit = |t: usize| -> bool {
            let [a, b, c] = self.corners(t);
            ray_hits_triangle(x, d, a, b, c)
        };
        if !self.search_ok() {
            return (0..self.triangles.len()).filter(|&t| hit(t)).count();
        }
        let mut n = 0;
        if self.nodes.is_empty() {
            return 0;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top];
            let node = self.nodes[i as usize];
            if !ray_hits_box(x, inv, node.lo, node.hi) {
                continue;
            }
            if node.count > 0 {
                for &t in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    if hit(t as usize) {
                        n += 1;
                    }
                }
            } else {
                stack[top] = i + 1;
                stack[top + 1] = node.start;
                top += 2;
            }
        }
        n
    }
}

/// Squared distance from `x` to the box [lo, hi], m².
#[inline]
fn box_dist2(x: V3, lo: V3, hi: V3) -> f64 {
    let d = (lo - x).max(V3::ZERO).max(x - hi);
    d.length_squared()
}

/// Slab test: whether the ray x + t d (t ≥ 0), `inv` = 1/d, meets the box.
#[inline]
fn ray_hits_box(x: V3, inv: V3, lo: V3, hi: V3) -> bool {
    let t0 = (lo - x) * inv;
    let t1 = (hi - x) * inv;
    let tmin = t0.min(t1).max_element().max(0.0);
    let tmax = t0.max(t1).min_element();
    tmin <= tmax
}

/// Möller–Trumbore: whether the ray x + t d, t > 0, crosses the triangle abc.
fn ray_hits_triangle(x: V3, d: V3, a: V3, b: V3, c: V3) -> bool {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return false;
    }
    let s = x - a;
    let u = s.dot(p) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    e2.dot(q) / det > 0.0
}

/// Every undirected edge used by exactly two triangles (and at least one triangle).
fn closed(triangles: &[[u32; 3]]) -> bool {
    if triangles.is_empty() {
        return false;
    }
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * triangles.len());
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j] == edges[i] {
            j += 1;
        }
        if j - i != 2 {
            return false;
        }
        i = j;
    }
    true
}

/// Build the subtree over `order[start..start + ids.len()]` (median split along the widest axis of
/// the centroids); returns its node index. Nodes are stored parent, left subtree, right subtree.
fn build(nodes: &mut Vec<Node>, order: &mut [u32], start: usize, boxes: &[(V3, V3)]) -> u32 {
    let (mut lo, mut hi) = (V3::splat(f64::INFINITY), V3::splat(f64::NEG_INFINITY));
    let (mut clo, mut chi) = (lo, hi);
    for &t in order.iter() {
        let (a, b) = boxes[t as usize];
        lo = lo.min(a);
        hi = hi.max(b);
        let c = 0.5 * (a + b);
        clo = clo.min(c);
        chi = chi.max(c);
    }
    let me = nodes.len() as u32;
    nodes.push(Node { lo, hi, start: start as u32, count: order.len() as u32 });
    if order.len() <= LEAF {
        return me;
    }
    let ext = chi - clo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        let ca = boxes[a as usize].0[axis] + boxes[a as usize].1[axis];
        let cb = boxes[b as usize].0[axis] + boxes[b as usize].1[axis];
        ca.total_cmp(&cb)
    });
    let (left, right) = order.split_at_mut(mid);
    build(nodes, left, start, boxes);
    let r = build(nodes, right, start + mid, boxes);
    nodes[me as usize].start = r;
    nodes[me as usize].count = 0;
    me
}

#[cfg(test)]
mod tests {
    use super::super::{Scratch, Shape};
    use super::*;

    /// The 12 outward triangles of the cube [-h, h]³.
    fn cube(h: f64) -> Vec<[V3; 3]> {
        let (v, t) = Shape::Box { half: V3::splat(h) }.tessellate(4);
        t.iter().map(|t| t.map(|i| v[i as usize])).collect()
    }

    /// Square [0, n·h]² in z = 0 of n×n squares, two triangles each.
    fn grid(n: usize, h: f64) -> Vec<[V3; 3]> {
        let p = |i: usize, j: usize| V3::new(i as f64 * h, j as f64 * h, 0.0);
        let mut t = Vec::with_capacity(2 * n * n);
        for i in 0..n {
            for j in 0..n {
                t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
            }
        }
        t
    }

    #[test]
    fn welding_of_corners() {
        let (a, b, c, d) = (V3::ZERO, V3::X, V3::new(1.0, 1.0, 0.0), V3::Y);
        let m = Mesh::from_triangles(&[[a, b, c], [a, c, d]]);
        assert_eq!((m.vertices.len(), m.triangles.len()), (4, 2));
        // 1e-14 m apart on a mesh of size √2 m: welded; 1e-6 m: not.
        let m = Mesh::from_triangles(&[[a, b, c], [a + V3::splat(1e-14), c, d]]);
        assert_eq!(m.vertices.len(), 4);
        let m = Mesh::from_triangles(&[[a, b, c], [a + V3::splat(1e-6), c, d]]);
        assert_eq!(m.vertices.len(), 5);
        // A triangle collapsing to an edge is dropped.
        let m = Mesh::from_triangles(&[[a, b, c], [a, a + V3::splat(1e-15), d]]);
        assert_eq!(m.triangles.len(), 1);
        assert_eq!(Mesh::from_triangles(&cube(1.0)).vertices.len(), 8);
        // Equality by vertices and triangles.
        assert_eq!(Mesh::from_triangles(&cube(1.0)), Mesh::from_triangles(&cube(1.0)));
    }

    #[test]
    fn closedness() {
        let mut t = cube(1.0);
        assert!(Mesh::from_triangles(&t).is_closed());
        t.pop();
        assert!(!Mesh::from_triangles(&t).is_closed());
        assert!(!Mesh::from_triangles(&grid(3, 1.0)).is_closed());
        assert!(!Mesh::default().is_closed());
    }

    #[test]
    fn transformed_moves_vertices_and_search() {
        let m = Mesh::from_triangles(&cube(1.0)).transformed(|v| v * 2.0 + V3::new(10.0, 0.0, 0.0));
        assert_eq!(m.bounds(), Some((V3::new(8.0, -2.0, -2.0), V3::new(12.0, 2.0, 2.0))));
        let s = Shape::Mesh(Box::new(m));
        let (mut scratch, mut out) = (Scratch::default(), Vec::new());
        s.contacts(V3::new(10.5, 0.3, 2.25), 0.5, &mut scratch, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].distance - 0.25).abs() < 1e-12 && (out[0].normal - V3::Z).length() < 1e-12);
        assert!(s.inside(V3::new(11.9, 1.9, -1.9)) == Some(true));
        assert!(s.inside(V3::new(7.9, 0.0, 0.0)) == Some(false));
    }

    #[test]
    fn inside_cube_and_polygonal_prism() {
        let m = Mesh::from_triangles(&cube(1.0));
        // Points on the diagonal planes of the faces' triangulation and on the axes.
        for x in [V3::ZERO, V3::new(0.5, 0.5, 0.5), V3::new(-0.5, 0.5, 0.0), V3::new(0.99, -0.99, 0.99)] {
            assert!(m.inside(x), "{x}");
        }
        for x in [V3::new(1.01, 0.0, 0.0), V3::new(0.0, 0.0, -1.5), V3::splat(2.0), V3::new(1.5, 0.5, 0.5)] {
            assert!(!m.inside(x), "{x}");
        }
        // A 64-gon prism against the analytic cylinder, away from the boundary (the polygon is at
        // most 1 − cos(π/64) < 1.3e-3 m inside the circle).
        let (v, t) = Shape::Cylinder { radius: 1.0, z0: -1.0, z1: 1.0, caps: [true, true] }.tessellate(64);
        let tris: Vec<[V3; 3]> = t.iter().map(|t| t.map(|i| v[i as usize])).collect();
        let m = Mesh::from_triangles(&tris);
        assert!(m.is_closed());
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.5
        };
        let mut tested = 0;
        for _ in 0..2000 {
            let x = V3::new(rnd(), rnd(), rnd());
            let rho = (x.x * x.x + x.y * x.y).sqrt();
            if (rho - 1.0).abs() < 0.01 || (x.z.abs() - 1.0).abs() < 0.01 {
                continue;
            }
            assert_eq!(m.inside(x), rho < 1.0 && x.z.abs() < 1.0, "{x}");
            tested += 1;
        }
        assert!(tested > 1500);
    }

    #[test]
    fn query_of_a_20k_triangle_mesh_visits_only_nearby_triangles() {
        let tris = grid(100, 0.01);
        let m = Mesh::from_triangles(&tris);
        assert_eq!(m.triangles.len(), 20_000);
        let s = Shape::Mesh(Box::new(m.clone()));
        let (mut scratch, mut out) = (Scratch::default(), Vec::new());
        // 4 mm above square (50, 49), 3.5 mm from its nearest sides; reach 5 mm: in the plane the
        // reach is √(5² − 4²) = 3 mm, so only that square's two triangles are visited.
        let x = V3::new(0.5035, 0.4965, 0.004);
        s.contacts(x, 0.005, &mut scratch, &mut out);
        assert_eq!(scratch.triangles.len(), 2);
        assert_eq!(out.len(), 1);
        assert!((out[0].distance - 0.004).abs() < 1e-15 && (out[0].normal - V3::Z).length() < 1e-12);
        // Reach 20 mm: exactly the triangles whose boxes are within reach (counted by a full scan).
        out.clear();
        s.contacts(x, 0.02, &mut scratch, &mut out);
        let expect = (0..m.triangles.len()).filter(|&t| {
            let (lo, hi) = m.tri_box(t);
            box_dist2(x, lo, hi) < 0.02 * 0.02
        });
        assert_eq!(scratch.triangles.len(), expect.count());
        assert!(scratch.triangles.len() < 60, "{}", scratch.triangles.len());
        assert_eq!(out.len(), 1);
        assert!((out[0].distance - 0.004).abs() < 1e-15);
    }

    #[test]
    fn stale_search_structure_falls_back_to_a_scan() {
        let mut m = Mesh::from_triangles(&grid(2, 1.0));
        m.triangles.truncate(1);
        let mut ids = Vec::new();
        m.near(V3::new(0.9, 0.1, 0.1), 0.5, &mut ids);
        assert_eq!(ids, vec![0]);
        m.rebuild();
        m.near(V3::new(0.9, 0.1, 0.1), 0.5, &mut ids);
        assert_eq!(ids, vec![0]);
    }
}
