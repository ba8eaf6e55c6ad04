//! Closest points, bounds, inside tests and drawing meshes of the shapes.
//!
//! Every finite shape is a set of patches (box faces, lateral surfaces, caps, triangles). The
//! contacts of a sphere centre are the local minima of its distance over the union of the patches:
//! each patch's closest point is a candidate, dropped when another patch contains it and has its own
//! closest point elsewhere (then the distance still decreases into that patch, since every patch has
//! one local minimum), and candidates at the same point merge into one.
use super::{Scratch, Shape, SurfaceContact, MAX_CONTACTS};
use crate::math::V3;

/// Flag on a candidate's patch id: dropped.
const DROPPED: u32 = 1 << 31;

pub(super) fn contacts(s: &Shape, x: V3, reach: f64, scratch: &mut Scratch, out: &mut Vec<SurfaceContact>) {
    if let Shape::Plane { normal } = s {
        let d = x.dot(*normal);
        if d < reach {
            out.push(SurfaceContact { point: x - d * *normal, normal: *normal, distance: d });
        }
        return;
    }
    if reach.is_nan() || reach <= 0.0 || !x.is_finite() {
        return;
    }
    let tol = 1e-9 * size(s).max(reach);
    scratch.candidates.clear();
    match s {
        Shape::Mesh(m) => {
            m.near(x, reach, &mut scratch.triangles);
            for &t in &scratch.triangles {
                candidate(s, t, x, reach, &mut scratch.candidates);
            }
        }
        _ => {
            for p in 0..patch_count(s) {
                candidate(s, p, x, reach, &mut scratch.candidates);
            }
        }
    }
    select(s, tol, &mut scratch.candidates, out);
}

/// Push patch `p`'s closest point to `x` when nearer than `reach`.
#[inline]
fn candidate(s: &Shape, p: u32, x: V3, reach: f64, c: &mut Vec<(u32, SurfaceContact)>) {
    if let Some((q, n)) = closest_on_patch(s, p, x) {
        let v = x - q;
        let d = v.length();
        if d < reach {
            let normal = if d > 0.0 { v / d } else { n };
            c.push((p, SurfaceContact { point: q, normal, distance: d }));
        }
    }
}

/// Keep the local minima among the candidates (see the module doc), merged, nearest first, at most
/// [`MAX_CONTACTS`]. `tol`: length below which points coincide and a point lies on a patch, m.
fn select(s: &Shape, tol: f64, c: &mut [(u32, SurfaceContact)], out: &mut Vec<SurfaceContact>) {
    c.sort_unstable_by(|a, b| a.1.distance.total_cmp(&b.1.distance));
    let mut kept = 0;
    for i in 0..c.len() {
        let ci = c[i].1;
        let mut keep = true;
        for (j, &(pj, cj)) in c.iter().enumerate() {
            if j == i {
                continue;
            }
            if cj.distance > ci.distance + tol {
                break;
            }
            if (cj.point - ci.point).length() <= tol {
                if j < i {
                    keep = false; // same point as an earlier (nearer or equal) candidate: merged
                    break;
                }
                continue;
            }
            // Patch j has its minimum elsewhere, no farther: drop i if patch j contains i's point.
            if let Some((q, _)) = closest_on_patch(s, pj & !DROPPED, ci.point) {
                if (q - ci.point).length() <= tol {
                    keep = false;
                    break;
                }
            }
        }
        if keep {
            if kept < MAX_CONTACTS {
                out.push(ci);
            }
            kept += 1;
        } else {
            c[i].0 |= DROPPED;
        }
    }
}

/// Length scale of the shape for tolerances: largest coordinate of its bounding box, m.
fn size(s: &Shape) -> f64 {
    match bounds(s) {
        Some((lo, hi)) => lo.abs().max(hi.abs()).max_element(),
        None => 1.0,
    }
}

/// Number of patches of an analytic shape (disabled caps included; they have no closest point).
fn patch_count(s: &Shape) -> u32 {
    match s {
        Shape::Plane { .. } => 0,
        Shape::Box { .. } => 6,
        Shape::Cylinder { .. } | Shape::Cone { .. } => 3,
        Shape::Disc { .. } | Shape::Rectangle { .. } => 1,
        Shape::Mesh(m) => m.triangles.len() as u32,
    }
}

/// Closest point to `x` on patch `p` and the patch's geometric normal there (used when `x` lies on
/// the patch); `None` for a patch that is not there (a cap switched off or of radius 0).
fn closest_on_patch(s: &Shape, p: u32, x: V3) -> Option<(V3, V3)> {
    match s {
        Shape::Plane { normal } => Some((x - x.dot(*normal) * *normal, *normal)),
        Shape::Box { half } => {
            let axis = (p / 2) as usize;
            let sign = if p.is_multiple_of(2) { 1.0 } else { -1.0 };
            let mut q = x.clamp(-*half, *half);
            q[axis] = sign * half[axis];
            let mut n = V3::ZERO;
            n[axis] = sign;
            Some((q, n))
        }
        Shape::Cylinder { radius, z0, z1, caps } => match p {
            0 => {
                let u = radial(x);
                Some((V3::new(radius * u.x, radius * u.y, x.z.clamp(*z0, *z1)), u))
            }
            1 if caps[0] => Some((disc_closest(x, *z0, *radius, 0.0), V3::NEG_Z)),
            2 if caps[1] => Some((disc_closest(x, *z1, *radius, 0.0), V3::Z)),
            _ => None,
        },
        Shape::Cone { r0, r1, z0, z1, caps } => match p {
            0 => Some(cone_closest(x, *r0, *r1, *z0, *z1)),
            1 if caps[0] && *r0 > 0.0 => Some((disc_closest(x, *z0, *r0, 0.0), V3::NEG_Z)),
            2 if caps[1] && *r1 > 0.0 => Some((disc_closest(x, *z1, *r1, 0.0), V3::Z)),
            _ => None,
        },
        Shape::Disc { radius, hole } => Some((disc_closest(x, 0.0, *radius, *hole), V3::Z)),
        Shape::Rectangle { half, hole } => {
            let q = V3::new(x.x.clamp(-half[0], half[0]), x.y.clamp(-half[1], half[1]), 0.0);
            let q = if *hole > 0.0 && q.x * q.x + q.y * q.y < hole * hole {
                let u = radial(q);
                V3::new(hole * u.x, hole * u.y, 0.0)
            } else {
                q
            };
            Some((q, V3::Z))
        }
        Shape::Mesh(m) => {
            let [a, b, c] = m.corners(p as usize);
            let n = (b - a).cross(c - a).normalize_or(V3::Z);
            Some((closest_on_triangle(x, a, b, c), n))
        }
    }
}

/// Unit vector from the z axis towards `x` in the xy plane (+x on the axis).
#[inline]
fn radial(x: V3) -> V3 {
    let r = (x.x * x.x + x.y * x.y).sqrt();
    if r > 0.0 {
        V3::new(x.x / r, x.y / r, 0.0)
    } else {
        V3::X
    }
}

/// Closest point to `x` on the annulus hole ≤ ρ ≤ radius in the plane z = `z` (m): projection onto
/// the plane, radius clamped into [hole, radius].
#[inline]
fn disc_closest(x: V3, z: f64, radius: f64, hole: f64) -> V3 {
    let rho = (x.x * x.x + x.y * x.y).sqrt();
    let r = rho.clamp(hole, radius);
    if r == rho {
        V3::new(x.x, x.y, z)
    } else {
        let u = radial(x);
        V3::new(r * u.x, r * u.y, z)
    }
}

/// Closest point on the lateral surface of the frustum (r0 at z0, r1 at z1) and its outward normal:
/// closest point on the generating segment in the (ρ, z) half-plane of `x`, turned back.
fn cone_closest(x: V3, r0: f64, r1: f64, z0: f64, z1: f64) -> (V3, V3) {
    let u = radial(x);
    let rho = (x.x * x.x + x.y * x.y).sqrt();
    let (dr, dz) = (r1 - r0, z1 - z0);
    let l2 = dr * dr + dz * dz;
    let t = if l2 > 0.0 { (((rho - r0) * dr + (x.z - z0) * dz) / l2).clamp(0.0, 1.0) } else { 0.0 };
    let (r, z) = (r0 + t * dr, z0 + t * dz);
    let l = l2.sqrt();
    let n = if l > 0.0 { (u * dz - V3::Z * dr) / l } else { u };
    (V3::new(r * u.x, r * u.y, z), n)
}

/// Closest point to `p` on the segment ab.
#[inline]
fn closest_on_segment(p: V3, a: V3, b: V3) -> V3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 > 0.0 {
        a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        a
    }
}

/// Closest point (m) to `p` on the triangle abc (corners in m), by the Voronoi regions of its vertices, edges and face
/// (the method of Ericson, Real-Time Collision Detection, §5.1.5). Degenerate triangles fall back to
/// the nearest of their edges.
pub fn closest_on_triangle(p: V3, a: V3, b: V3, c: V3) -> V3 {
    let ab = b - a;
    let ac = c - a;
    let area2 = ab.cross(ac).length_squared();
    let flat = 1e-24 * ab.length_squared() * ac.length_squared(); // sin² of the angle at a ≤ 1e-24
    if area2 <= flat || area2.is_nan() {
        let cands = [closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)];
        let mut best = cands[0];
        for q in &cands[1..] {
            if (p - *q).length_squared() < (p - best).length_squared() {
                best = *q;
            }
        }
        return best;
    }
    // Projections of p − a, p − b, p − c onto the two edge directions from a.
    let ap = p - a;
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    // Scaled barycentric coordinates of the projection: (va, vb, vc) ∝ (u, v, w).
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 >= d3 && d5 >= d6 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    let sum = va + vb + vc;
    a + ab * (vb / sum) + ac * (vc / sum)
}

pub(super) fn bounds(s: &Shape) -> Option<(V3, V3)> {
    match s {
        Shape::Plane { .. } => None,
        Shape::Box { half } => Some((-*half, *half)),
        Shape::Cylinder { radius, z0, z1, .. } => {
            Some((V3::new(-radius, -radius, *z0), V3::new(*radius, *radius, *z1)))
        }
        Shape::Cone { r0, r1, z0, z1, .. } => {
            let r = r0.max(*r1);
            Some((V3::new(-r, -r, *z0), V3::new(r, r, *z1)))
        }
        Shape::Disc { radius, .. } => Some((V3::new(-radius, -radius, 0.0), V3::new(*radius, *radius, 0.0))),
        Shape::Rectangle { half, .. } => Some((V3::new(-half[0], -half[1], 0.0), V3::new(half[0], half[1], 0.0))),
        Shape::Mesh(m) => m.bounds(),
    }
}

pub(super) fn inside(s: &Shape, x: V3) -> Option<bool> {
    match s {
        Shape::Box { half } => Some(x.abs().cmple(*half).all()),
        Shape::Cylinder { radius, z0, z1, caps } => {
            (caps[0] && caps[1]).then(|| x.z >= *z0 && x.z <= *z1 && x.x * x.x + x.y * x.y <= radius * radius)
        }
        Shape::Cone { r0, r1, z0, z1, caps } => {
            let closed = (caps[0] || *r0 == 0.0) && (caps[1] || *r1 == 0.0);
            closed.then(|| {
                if x.z < *z0 || x.z > *z1 {
                    return false;
                }
                let t = if z1 > z0 { (x.z - z0) / (z1 - z0) } else { 0.0 };
                let r = r0 + t * (r1 - r0);
                x.x * x.x + x.y * x.y <= r * r
            })
        }
        Shape::Mesh(m) => m.is_closed().then(|| m.inside(x)),
        Shape::Plane { .. } | Shape::Disc { .. } | Shape::Rectangle { .. } => None,
    }
}

/// Index of the next vertex.
fn next(v: &[V3]) -> u32 {
    v.len() as u32
}

/// Append a ring of `n` points of radius `r` at height `z`; returns its first index.
fn ring(v: &mut Vec<V3>, n: usize, r: f64, z: f64) -> u32 {
    let i0 = next(v);
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        v.push(V3::new(r * a.cos(), r * a.sin(), z));
    }
    i0
}

/// Quads between two rings of `n` points (lower `b`, upper `t`), counter-clockwise seen from outside
/// (+ρ; +z for two rings in one plane with `b` the outer); skips triangles at a ring of radius 0.
fn band(tris: &mut Vec<[u32; 3]>, n: usize, b: u32, t: u32, b_point: bool, t_point: bool) {
    for k in 0..n as u32 {
        let k1 = (k + 1) % n as u32;
        if !b_point {
            tris.push([b + k, b + k1, t + k1]);
        }
        if !t_point {
            tris.push([b + k, t + k1, t + k]);
        }
    }
}

/// A fan closing a ring of `n` points at height `z`, facing +z (`up`) or −z.
fn fan(v: &mut Vec<V3>, tris: &mut Vec<[u32; 3]>, n: usize, r: f64, z: f64, up: bool) {
    let rim = ring(v, n, r, z);
    let c = next(v);
    v.push(V3::new(0.0, 0.0, z));
    for k in 0..n as u32 {
        let k1 = (k + 1) % n as u32;
        tris.push(if up { [c, rim + k, rim + k1] } else { [c, rim + k1, rim + k] });
    }
}

pub(super) fn tessellate(s: &Shape, segments: usize) -> (Vec<V3>, Vec<[u32; 3]>) {
    let n = segments.max(3);
    let mut v = Vec::new();
    let mut t = Vec::new();
    match s {
        Shape::Plane { .. } => {}
        Shape::Box { half } => {
            for k in 0..8 {
                let sx = if k & 1 == 0 { -1.0 } else { 1.0 };
                let sy = if k & 2 == 0 { -1.0 } else { 1.0 };
                let sz = if k & 4 == 0 { -1.0 } else { 1.0 };
                v.push(*half * V3::new(sx, sy, sz));
            }
            // Faces as corner quads (bit 0 = x, 1 = y, 2 = z), counter-clockwise from outside.
            const QUADS: [[u32; 4]; 6] =
                [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
            for q in QUADS {
                t.push([q[0], q[1], q[2]]);
                t.push([q[0], q[2], q[3]]);
            }
        }
        Shape::Cylinder { radius, z0, z1, caps } => {
            let b = ring(&mut v, n, *radius, *z0);
            let tp = ring(&mut v, n, *radius, *z1);
            band(&mut t, n, b, tp, false, false);
            if caps[0] {
                fan(&mut v, &mut t, n, *radius, *z0, false);
            }
            if caps[1] {
                fan(&mut v, &mut t, n, *radius, *z1, true);
            }
        }
        Shape::Cone { r0, r1, z0, z1, caps } => {
            let b = ring(&mut v, n, *r0, *z0);
            let tp = ring(&mut v, n, *r1, *z1);
            band(&mut t, n, b, tp, *r0 == 0.0, *r1 == 0.0);
            if caps[0] && *r0 > 0.0 {
                fan(&mut v, &mut t, n, *r0, *z0, false);
            }
            if caps[1] && *r1 > 0.0 {
                fan(&mut v, &mut t, n, *r1, *z1, true);
            }
        }
        Shape::Disc { radius, hole } => {
            if *hole > 0.0 {
                let outer = ring(&mut v, n, *radius, 0.0);
                let inner = ring(&mut v, n, *hole, 0.0);
                band(&mut t, n, outer, inner, false, false);
            } else {
                fan(&mut v, &mut t, n, *radius, 0.0, true);
            }
        }
        Shape::Rectangle { half, hole } => {
            let (hx, hy) = (half[0], half[1]);
            if *hole > 0.0 {
                // Angles: uniform plus the four corners, so that consecutive outer points lie on one
                // side of the rectangle; quads from the hole's rim out to the rectangle.
                let mut ang: Vec<f64> = (0..n).map(|k| std::f64::consts::TAU * k as f64 / n as f64).collect();
                for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                    ang.push(f64::atan2(sy * hy, sx * hx).rem_euclid(std::f64::consts::TAU));
                }
                ang.sort_by(f64::total_cmp);
                ang.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
                let m = ang.len() as u32;
                for &a in &ang {
                    let (s, c) = a.sin_cos();
                    let k = (hx / c.abs().max(1e-300)).min(hy / s.abs().max(1e-300));
                    v.push(V3::new(hole * c, hole * s, 0.0));
                    v.push(V3::new(k * c, k * s, 0.0));
                }
                for i in 0..m {
                    let j = (i + 1) % m;
                    let (ri, oi, rj, oj) = (2 * i, 2 * i + 1, 2 * j, 2 * j + 1);
                    t.push([ri, oi, oj]);
                    t.push([ri, oj, rj]);
                }
            } else {
                v.extend([V3::new(-hx, -hy, 0.0), V3::new(hx, -hy, 0.0), V3::new(hx, hy, 0.0), V3::new(-hx, hy, 0.0)]);
                t.extend([[0, 1, 2], [0, 2, 3]]);
            }
        }
        Shape::Mesh(m) => {
            v = m.vertices.clone();
            t = m.triangles.clone();
        }
    }
    (v, t)
}

#[cfg(test)]
mod tests {
    use super::super::Mesh;
    use super::*;
    use std::f64::consts::{FRAC_1_SQRT_2, PI};

    /// Tolerance of analytic comparisons, m (and for unit normals).
    const TOL: f64 = 1e-12;

    fn query(s: &Shape, x: V3, reach: f64) -> Vec<SurfaceContact> {
        let mut scratch = Scratch::default();
        let mut out = Vec::new();
        s.contacts(x, reach, &mut scratch, &mut out);
        out
    }

    fn close(a: V3, b: V3, tol: f64) -> bool {
        (a - b).length() <= tol
    }

    #[track_caller]
    fn one(s: &Shape, x: V3, reach: f64, point: V3, normal: V3, distance: f64) {
        let c = query(s, x, reach);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(close(c[0].point, point, 1e-9), "{c:?} vs {point}");
        assert!(close(c[0].normal, normal, 1e-9), "{c:?} vs {normal}");
        assert!((c[0].distance - distance).abs() < 1e-9, "{c:?} vs {distance}");
        assert!(close(c[0].point + c[0].normal * c[0].distance, x, 1e-9));
    }

    /// The 12 triangles of the axis-aligned cube [-h, h]³ (outward, via the box's tessellation).
    fn cube_tris(h: f64) -> Vec<[V3; 3]> {
        let (v, t) = Shape::Box { half: V3::splat(h) }.tessellate(8);
        t.iter().map(|t| t.map(|i| v[i as usize])).collect()
    }

    fn mesh(tris: &[[V3; 3]]) -> Shape {
        Shape::Mesh(Box::new(Mesh::from_triangles(tris)))
    }

    /// Square [0, n·h]² in z = 0 of n×n squares, each split into two triangles along its diagonal.
    fn grid(n: usize, h: f64) -> Vec<[V3; 3]> {
        let p = |i: usize, j: usize| V3::new(i as f64 * h, j as f64 * h, 0.0);
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..n {
                t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
            }
        }
        t
    }

    #[test]
    fn plane_signed_distance_even_behind() {
        let n = V3::new(0.0, 0.6, 0.8);
        let s = Shape::Plane { normal: n };
        let x = V3::new(1.0, 2.0, -3.0); // d = 1.2 - 2.4 = -1.2
        one(&s, x, 0.1, x + 1.2 * n, n, -1.2);
        let x = V3::new(0.0, 0.0, 1.0); // d = 0.8
        assert!(query(&s, x, 0.8).is_empty());
        one(&s, x, 0.81, x - 0.8 * n, n, 0.8);
    }

    #[test]
    fn triangle_closest_point_against_brute_force() {
        let (a, b, c) = (V3::new(0.1, -0.2, 0.3), V3::new(1.3, 0.1, -0.2), V3::new(0.4, 0.9, 0.5));
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        let m = 400;
        for _ in 0..200 {
            let p = V3::new(rnd(), rnd(), rnd());
            let q = closest_on_triangle(p, a, b, c);
            let mut best = f64::INFINITY;
            for i in 0..=m {
                for j in 0..=m - i {
                    let y = a + (b - a) * (i as f64 / m as f64) + (c - a) * (j as f64 / m as f64);
                    best = best.min((p - y).length());
                }
            }
            let d = (p - q).length();
            // The sampled minimum is at most one grid step (< 1.5/400 m) above the true one.
            assert!(d <= best + 1e-12 && d >= best - 4e-3, "{p}: {d} vs {best}");
        }
        // Regions by construction: a vertex, an edge, the face.
        assert!(close(closest_on_triangle(a - V3::X - V3::Y, a, b, c), a, TOL));
        let mid = 0.5 * (a + b);
        let out = (b - a).cross(c - a).cross(b - a).normalize();
        assert!(close(closest_on_triangle(mid - 0.3 * out, a, b, c), mid, TOL));
        let g = (a + b + c) / 3.0;
        let n = (b - a).cross(c - a).normalize();
        assert!(close(closest_on_triangle(g + 0.7 * n, a, b, c), g, TOL));
        // Degenerate (collinear) triangle: nearest point of its segment.
        let q = closest_on_triangle(V3::new(0.5, 1.0, 0.0), V3::ZERO, V3::X, V3::X * 2.0);
        assert!(close(q, V3::new(0.5, 0.0, 0.0), TOL));
    }

    #[test]
    fn box_face_edge_corner_outside_one_contact() {
        let s = Shape::Box { half: V3::new(1.0, 2.0, 3.0) };
        one(&s, V3::new(0.3, 0.4, 3.5), 1.0, V3::new(0.3, 0.4, 3.0), V3::Z, 0.5);
        // Convex edge x = 1, z = 3: diagonal normal.
        one(&s, V3::new(1.3, 0.5, 3.4), 1.0, V3::new(1.0, 0.5, 3.0), V3::new(0.6, 0.0, 0.8), 0.5);
        // Exactly on the bisector of the edge.
        let e = 0.2 * FRAC_1_SQRT_2;
        one(&s, V3::new(1.0 + e, -0.5, 3.0 + e), 0.3, V3::new(1.0, -0.5, 3.0), V3::new(1.0, 0.0, 1.0).normalize(), 0.2);
        // Convex corner.
        let x = V3::new(1.1, 2.2, 3.3);
        one(
            &s,
            x,
            1.0,
            V3::new(1.0, 2.0, 3.0),
            V3::new(1.0, 2.0, 3.0).normalize(),
            (x - V3::new(1.0, 2.0, 3.0)).length(),
        );
    }

    #[test]
    fn box_concave_corner_inside_three_contacts() {
        let s = Shape::Box { half: V3::new(1.0, 2.0, 3.0) };
        let x = V3::new(0.9, 1.8, 2.7);
        let mut c = query(&s, x, 0.35);
        assert_eq!(c.len(), 3, "{c:?}");
        c.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        let want = [(-V3::X, 0.1), (-V3::Y, 0.2), (-V3::Z, 0.3)];
        for (c, (n, d)) in c.iter().zip(want) {
            assert!(close(c.normal, n, TOL) && (c.distance - d).abs() < TOL, "{c:?}");
        }
        // Only two faces within reach, then one.
        assert_eq!(query(&s, x, 0.25).len(), 2);
        one(&s, x, 0.15, V3::new(1.0, 1.8, 2.7), -V3::X, 0.1);
    }

    #[test]
    fn cylinder_inside_outside_and_rim() {
        let s = Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 2.0, caps: [true, true] };
        // Inside, near the wall at mid-height: normal towards the axis.
        one(&s, V3::new(0.0, 0.8, 1.0), 0.5, V3::new(0.0, 1.0, 1.0), -V3::Y, 0.2);
        // Outside the lateral surface.
        one(&s, V3::new(1.5, 0.0, 0.7), 0.6, V3::new(1.0, 0.0, 0.7), V3::X, 0.5);
        // Outside near the top rim: one contact, from the rim diagonally.
        let x = V3::new(0.6 * 1.3, 0.8 * 1.3, 2.4);
        one(&s, x, 1.0, V3::new(0.6, 0.8, 2.0), V3::new(0.6 * 0.6, 0.8 * 0.6, 0.8), 0.5);
        // Above the top cap.
        one(&s, V3::new(0.2, -0.3, 2.25), 0.3, V3::new(0.2, -0.3, 2.0), V3::Z, 0.25);
        // Inside the bottom corner: lateral and cap.
        let mut c = query(&s, V3::new(0.9, 0.0, 0.2), 0.3);
        c.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        assert_eq!(c.len(), 2, "{c:?}");
        assert!(close(c[0].normal, -V3::X, TOL) && (c[0].distance - 0.1).abs() < TOL);
        assert!(close(c[1].normal, V3::Z, TOL) && (c[1].distance - 0.2).abs() < TOL);
        // Without caps, on the axis above the top: the rim, at distance √(R² + h²).
        let open = Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 2.0, caps: [false, false] };
        let c = query(&open, V3::new(0.0, 0.0, 2.5), 2.0);
        assert!(!c.is_empty() && (c[0].distance - 1.25f64.sqrt()).abs() < TOL, "{c:?}");
        assert!(query(&open, V3::new(0.0, 0.0, 2.5), 1.0).is_empty());
    }

    #[test]
    fn cone_lateral_and_caps() {
        // Cone of radius 1 at z = 0 to a point at z = 1: lateral line ρ + z = 1.
        let s = Shape::Cone { r0: 1.0, r1: 0.0, z0: 0.0, z1: 1.0, caps: [true, false] };
        let x = V3::new(0.0, 1.0, 1.0);
        one(&s, x, 1.0, V3::new(0.0, 0.5, 0.5), V3::new(0.0, 1.0, 1.0).normalize(), FRAC_1_SQRT_2);
        // Inside near the base centre: the cap (and the lateral, farther).
        let c = query(&s, V3::new(0.0, 0.0, 0.1), 0.5);
        assert!((c[0].distance - 0.1).abs() < TOL && close(c[0].normal, V3::Z, TOL), "{c:?}");
        let lateral = (1.0 - 0.1) * FRAC_1_SQRT_2;
        assert_eq!(c.len(), 1 + (lateral < 0.5) as usize);
        // Beyond the apex along the axis: the apex.
        one(&s, V3::new(0.0, 0.0, 1.5), 1.0, V3::new(0.0, 0.0, 1.0), V3::Z, 0.5);
        // Frustum r0 = 1 at z = 0, r1 = 2 at z = 1, outside beside the middle.
        let f = Shape::Cone { r0: 1.0, r1: 2.0, z0: 0.0, z1: 1.0, caps: [false, false] };
        let (rho, z) = (2.5, 0.5); // line ρ = 1 + z; distance |ρ − 1 − z| / √2
        let d = (rho - 1.0 - z) / 2f64.sqrt();
        let foot = V3::new(rho, 0.0, z) - d * V3::new(1.0, 0.0, -1.0).normalize();
        one(&f, V3::new(rho, 0.0, z), 2.0, foot, V3::new(1.0, 0.0, -1.0).normalize(), d);
    }

    #[test]
    fn disc_with_hole_closest_points() {
        let s = Shape::Disc { radius: 1.0, hole: 0.3 };
        one(&s, V3::new(0.5, 0.0, 0.2), 0.5, V3::new(0.5, 0.0, 0.0), V3::Z, 0.2);
        one(&s, V3::new(0.5, 0.0, -0.2), 0.5, V3::new(0.5, 0.0, 0.0), -V3::Z, 0.2);
        // Above the hole: the rim.
        let x = V3::new(0.0, 0.1, 0.2);
        let p = V3::new(0.0, 0.3, 0.0);
        one(&s, x, 0.5, p, (x - p).normalize(), (x - p).length());
        // Beyond the outer edge.
        let x = V3::new(0.0, -1.3, 0.4);
        let p = V3::new(0.0, -1.0, 0.0);
        one(&s, x, 1.0, p, (x - p).normalize(), 0.5);
    }

    #[test]
    fn rectangle_with_hole_closest_points() {
        let s = Shape::Rectangle { half: [2.0, 1.0], hole: 0.5 };
        one(&s, V3::new(1.5, 0.7, 0.1), 0.5, V3::new(1.5, 0.7, 0.0), V3::Z, 0.1);
        // Above the hole: radially to the rim.
        let x = V3::new(0.3 * 0.6, 0.3 * 0.8, 0.4);
        let p = V3::new(0.5 * 0.6, 0.5 * 0.8, 0.0);
        one(&s, x, 1.0, p, (x - p).normalize(), (x - p).length());
        // Outside the corner.
        let x = V3::new(2.3, -1.4, 0.0);
        one(&s, x, 1.0, V3::new(2.0, -1.0, 0.0), V3::new(0.6, -0.8, 0.0), 0.5);
    }

    #[test]
    fn mesh_coplanar_seam_vertex_and_near_edge_give_one_contact() {
        // Two triangles sharing the diagonal of the unit square.
        let s = mesh(&grid(1, 1.0));
        one(&s, V3::new(0.5, 0.5, 0.3), 0.5, V3::new(0.5, 0.5, 0.0), V3::Z, 0.3);
        // Interior of one triangle, 1e-4 from the seam, and 1e-7 from it.
        for e in [1e-4, 1e-7] {
            one(&s, V3::new(0.5 + e, 0.5 - e, 0.3), 0.5, V3::new(0.5 + e, 0.5 - e, 0.0), V3::Z, 0.3);
        }
        // A fan of 6 coplanar triangles round the origin.
        let ring: Vec<V3> =
            (0..6).map(|k| V3::new((k as f64 * PI / 3.0).cos(), (k as f64 * PI / 3.0).sin(), 0.0)).collect();
        let fan: Vec<[V3; 3]> = (0..6).map(|k| [V3::ZERO, ring[k], ring[(k + 1) % 6]]).collect();
        let s = mesh(&fan);
        one(&s, V3::new(0.0, 0.0, 0.2), 0.5, V3::ZERO, V3::Z, 0.2);
        one(&s, V3::new(0.0, 0.0, -0.2), 0.5, V3::ZERO, -V3::Z, 0.2);
        // Close to the vertex, inside one triangle: still one.
        one(&s, V3::new(1e-3, 2e-4, 0.2), 0.5, V3::new(1e-3, 2e-4, 0.0), V3::Z, 0.2);
        // On a grid: above a vertex shared by 6 triangles and above an edge midpoint.
        let s = mesh(&grid(4, 0.25));
        one(&s, V3::new(0.5, 0.5, 0.1), 0.3, V3::new(0.5, 0.5, 0.0), V3::Z, 0.1);
        one(&s, V3::new(0.625, 0.5, 0.1), 0.3, V3::new(0.625, 0.5, 0.0), V3::Z, 0.1);
    }

    #[test]
    fn mesh_cube_concave_corner_and_convex_edge() {
        let s = mesh(&cube_tris(1.0));
        let mut c = query(&s, V3::new(0.9, -0.8, 0.7), 0.35);
        assert_eq!(c.len(), 3, "{c:?}");
        c.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        let want = [(-V3::X, 0.1), (V3::Y, 0.2), (-V3::Z, 0.3)];
        for (c, (n, d)) in c.iter().zip(want) {
            assert!(close(c.normal, n, 1e-12) && (c.distance - d).abs() < 1e-12, "{c:?}");
        }
        // Convex edge x = 1, y = 1 (where the side faces' diagonals do not meet) and its corner.
        one(&s, V3::new(1.3, 1.4, 0.2), 1.0, V3::new(1.0, 1.0, 0.2), V3::new(0.6, 0.8, 0.0), 0.5);
        one(&s, V3::new(1.5, 1.5, 1.5), 1.0, V3::splat(1.0), V3::splat(1.0).normalize(), 0.75f64.sqrt());
        // Above a face's diagonal seam, outside.
        one(&s, V3::new(0.2, 0.2, 1.4), 0.5, V3::new(0.2, 0.2, 1.0), V3::Z, 0.4);
    }

    #[test]
    fn at_most_max_contacts_nearest_kept() {
        // Inside a 16-sided closed prism: 16 sides + 2 caps are local minima from the centre.
        let (v, t) = Shape::Cylinder { radius: 1.0, z0: -0.3, z1: 0.3, caps: [true, true] }.tessellate(16);
        let s = Shape::Mesh(Box::new(Mesh::new(v, t)));
        let c = query(&s, V3::ZERO, 2.0);
        assert_eq!(c.len(), MAX_CONTACTS);
        let apothem = (PI / 16.0).cos();
        let mut d: Vec<f64> = c.iter().map(|c| c.distance).collect();
        d.sort_by(f64::total_cmp);
        assert!((d[0] - 0.3).abs() < TOL && (d[1] - 0.3).abs() < TOL, "{d:?}");
        for d in &d[2..] {
            assert!((d - apothem).abs() < 1e-12, "{d}");
        }
    }

    #[test]
    fn out_is_appended_and_scratch_stops_growing() {
        let s = mesh(&grid(10, 0.1));
        let mut scratch = Scratch::default();
        let mut out = vec![SurfaceContact { point: V3::ZERO, normal: V3::Z, distance: 9.0 }];
        s.contacts(V3::new(0.5, 0.5, 0.05), 0.3, &mut scratch, &mut out);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].distance, 9.0);
        let caps = (scratch.candidates.capacity(), scratch.triangles.capacity());
        for k in 0..50 {
            out.clear();
            let x = V3::new(0.2 + 0.01 * k as f64, 0.5, 0.05);
            s.contacts(x, 0.3, &mut scratch, &mut out);
            assert_eq!(out.len(), 1);
        }
        assert_eq!((scratch.candidates.capacity(), scratch.triangles.capacity()), caps);
    }

    #[test]
    fn centre_on_the_surface_takes_the_patch_normal() {
        let b = Shape::Box { half: V3::splat(1.0) };
        one(&b, V3::new(0.2, 0.3, 1.0), 0.1, V3::new(0.2, 0.3, 1.0), V3::Z, 0.0);
        let m = mesh(&grid(1, 1.0));
        one(&m, V3::new(0.5, 0.5, 0.0), 0.1, V3::new(0.5, 0.5, 0.0), V3::Z, 0.0);
        let c = Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 1.0, caps: [false; 2] };
        one(&c, V3::new(0.0, -1.0, 0.5), 0.1, V3::new(0.0, -1.0, 0.5), -V3::Y, 0.0);
    }

    #[test]
    fn bounds_of_shapes() {
        assert_eq!(bounds(&Shape::Plane { normal: V3::Z }), None);
        let b = bounds(&Shape::Cone { r0: 0.5, r1: 2.0, z0: -1.0, z1: 1.0, caps: [false; 2] });
        assert_eq!(b, Some((V3::new(-2.0, -2.0, -1.0), V3::new(2.0, 2.0, 1.0))));
        let b = bounds(&Shape::Rectangle { half: [2.0, 1.0], hole: 0.5 });
        assert_eq!(b, Some((V3::new(-2.0, -1.0, 0.0), V3::new(2.0, 1.0, 0.0))));
        let b = bounds(&mesh(&cube_tris(0.5)));
        assert_eq!(b, Some((V3::splat(-0.5), V3::splat(0.5))));
    }

    #[test]
    fn inside_tests() {
        let b = Shape::Box { half: V3::new(1.0, 2.0, 3.0) };
        assert_eq!(inside(&b, V3::new(0.9, -1.9, 2.9)), Some(true));
        assert_eq!(inside(&b, V3::new(1.1, 0.0, 0.0)), Some(false));
        let c = Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 2.0, caps: [true, true] };
        assert_eq!(inside(&c, V3::new(0.7, 0.7, 1.0)), Some(true));
        assert_eq!(inside(&c, V3::new(0.71, 0.71, 1.0)), Some(false));
        assert_eq!(inside(&c, V3::new(0.0, 0.0, 2.1)), Some(false));
        let open = Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 2.0, caps: [true, false] };
        assert_eq!(inside(&open, V3::ZERO), None);
        // Cone closed by its point: ρ ≤ 1 − z.
        let k = Shape::Cone { r0: 1.0, r1: 0.0, z0: 0.0, z1: 1.0, caps: [true, false] };
        assert_eq!(inside(&k, V3::new(0.49, 0.0, 0.5)), Some(true));
        assert_eq!(inside(&k, V3::new(0.51, 0.0, 0.5)), Some(false));
        let k = Shape::Cone { r0: 1.0, r1: 0.0, z0: 0.0, z1: 1.0, caps: [false, false] };
        assert_eq!(inside(&k, V3::ZERO), None);
        assert_eq!(inside(&Shape::Disc { radius: 1.0, hole: 0.0 }, V3::ZERO), None);
        assert_eq!(inside(&Shape::Plane { normal: V3::Z }, V3::ZERO), None);
        let m = mesh(&cube_tris(1.0));
        assert_eq!(inside(&m, V3::new(0.5, 0.5, 0.5)), Some(true));
        assert_eq!(inside(&m, V3::ZERO), Some(true));
        assert_eq!(inside(&m, V3::new(1.5, 0.0, 0.0)), Some(false));
        assert_eq!(inside(&mesh(&grid(2, 1.0)), V3::ZERO), None);
    }

    fn area(v: &[V3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| 0.5 * (v[t[1] as usize] - v[t[0] as usize]).cross(v[t[2] as usize] - v[t[0] as usize]).length())
            .sum()
    }

    /// Sum over triangles of (area vector · centroid): 3 × enclosed volume for an outward closed surface.
    fn flux(v: &[V3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                0.5 * (b - a).cross(c - a).dot((a + b + c) / 3.0)
            })
            .sum()
    }

    #[test]
    fn tessellations_counts_areas_orientation() {
        assert_eq!(tessellate(&Shape::Plane { normal: V3::Z }, 16).1.len(), 0);
        let (v, t) = tessellate(&Shape::Box { half: V3::new(1.0, 2.0, 3.0) }, 16);
        assert_eq!((v.len(), t.len()), (8, 12));
        assert!((area(&v, &t) - 8.0 * (2.0 + 6.0 + 3.0)).abs() < 1e-12);
        assert!((flux(&v, &t) - 3.0 * 48.0).abs() < 1e-12); // volume 2·4·6 = 48 m³, outward
        let n = 32;
        let (v, t) = tessellate(&Shape::Cylinder { radius: 1.0, z0: 0.0, z1: 2.0, caps: [true, true] }, n);
        assert_eq!(t.len(), 4 * n);
        let poly = 0.5 * n as f64 * (2.0 * PI / n as f64).sin(); // area of the inscribed n-gon
        assert!((flux(&v, &t) - 3.0 * poly * 2.0).abs() < 1e-9);
        // Caps have their own rim vertices (flat shading); welded, the surface is closed.
        assert!(!Mesh::new(v.clone(), t.clone()).is_closed());
        let tris: Vec<[V3; 3]> = t.iter().map(|t| t.map(|i| v[i as usize])).collect();
        assert!(Mesh::from_triangles(&tris).is_closed());
        let (v, t) = tessellate(&Shape::Cone { r0: 1.0, r1: 0.0, z0: 0.0, z1: 1.0, caps: [true, true] }, n);
        assert_eq!(t.len(), 2 * n);
        assert!((flux(&v, &t) - poly).abs() < 1e-9); // 3 × (poly · 1 / 3)
        let (v, t) = tessellate(&Shape::Disc { radius: 1.0, hole: 0.5 }, n);
        assert_eq!(t.len(), 2 * n);
        assert!((area(&v, &t) - 0.75 * poly).abs() < 1e-12);
        for t in &t {
            let [a, b, c] = t.map(|i| v[i as usize]);
            assert!((b - a).cross(c - a).z > 0.0);
        }
        let (v, t) = tessellate(&Shape::Rectangle { half: [2.0, 1.0], hole: 0.5 }, 64);
        assert_eq!(t.len(), 2 * (64 + 4));
        let exact = 8.0 - PI * 0.25;
        assert!((area(&v, &t) - exact).abs() < 2e-3 * exact);
        for t in &t {
            let [a, b, c] = t.map(|i| v[i as usize]);
            assert!((b - a).cross(c - a).z > 0.0);
            for p in [a, b, c] {
                assert!(p.x.abs() <= 2.0 + 1e-12 && p.y.abs() <= 1.0 + 1e-12);
            }
        }
        let (v, t) = tessellate(&Shape::Rectangle { half: [2.0, 1.0], hole: 0.0 }, 64);
        assert!((area(&v, &t) - 8.0).abs() < 1e-12);
    }
}
