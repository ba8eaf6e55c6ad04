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
        for j in 0..c.len() {
            if j == i {
                continue;
            }
            let (pj, cj) = c[j];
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
            let sign = if p % 2 == 0 { 1.0 } else { -1.0 };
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

/// Closest point to `p` on the triangle abc, by the Voronoi regions of its vertices, edges and face
/// (the method of Ericson, Real-Time Collision Detection, §5.1.5). Degenerate triangles fall back to
/// the nearest of their edges.
pub fn closest_on_triangle(p: V3, a: V3, b: V3, c: V3) -> V3 {
    let ab = b - a;
    let ac = c - a;
    let area2 = ab.cross(ac).length_squared();
    if !(area2 > 1e-24 * ab.length_squared() * ac.length_squared()) {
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
