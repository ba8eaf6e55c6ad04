//! The walls as drawn: every infinite plane becomes the finite face a user expects to see, and
//! finite walls stay as they are. The ParaView walls files, the renderer and the Blender export
//! all draw [`drawn_walls`], so the three show the same container.
//!
//! A plane is first cut by the inner half-spaces of the other planes (the side their normals
//! point to): six planes of a box give its six faces exactly. What is left unbounded (the
//! tutorial's lone floor, the open top of a box without a lid) is cut to the given region, the
//! part of space the particles occupy over the run, grown to take in every corner the planes
//! make between themselves (so a lid above the particles is drawn across the box, not out of
//! view).

use crate::frame::WallShape;

/// Relative margin added around the region on every side.
const MARGIN: f64 = 0.02;

/// How far the tools grow the particles' region before cutting planes to it, as a fraction of its
/// largest side on every side ([`grow`]): a floor reaches a quarter of the pile's size beyond it.
pub const REGION_GROWTH: f64 = 0.25;

/// The box `lo..hi` (m) grown by `fraction` of its largest side on every side.
pub fn grow(mut lo: [f64; 3], mut hi: [f64; 3], fraction: f64) -> ([f64; 3], [f64; 3]) {
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    for k in 0..3 {
        lo[k] -= fraction * size;
        hi[k] += fraction * size;
    }
    (lo, hi)
}

/// The walls as triangles to draw: each plane of `walls` as its face from [`plane_faces`] (a
/// triangle fan, counter-clockwise seen from the side its normal points to), meshes unchanged.
/// One entry per wall, in order; a plane that nothing is left of gives an empty mesh.
pub fn drawn_walls(walls: &[WallShape], lo: [f64; 3], hi: [f64; 3]) -> Vec<WallShape> {
    walls
        .iter()
        .zip(plane_faces(walls, lo, hi))
        .map(|(w, face)| match face {
            Some(poly) => fan(poly),
            None => w.clone(),
        })
        .collect()
}

/// The face of each plane of `walls` as a convex polygon (m, counter-clockwise seen from the
/// side its normal points to), cut by the other planes and by the region `lo..hi` (m) grown to
/// every corner the planes make and by a margin of 2 % of its largest side; `None` for a mesh
/// wall. A plane that nothing is left of (it lies outside the other planes) gives an empty
/// polygon.
pub fn plane_faces(walls: &[WallShape], lo: [f64; 3], hi: [f64; 3]) -> Vec<Option<Vec<[f64; 3]>>> {
    let planes: Vec<(usize, [f64; 3], [f64; 3])> = walls
        .iter()
        .enumerate()
        .filter_map(|(k, w)| match w {
            WallShape::Plane { point, normal } => unit(*normal).map(|n| (k, *point, n)),
            WallShape::Mesh { .. } => None,
        })
        .collect();
    let (mut lo, mut hi) = valid_region(lo, hi, &planes);
    // Corners between planes: cut a face far larger than the region, keep the vertices that did
    // not come from the large face's own edges.
    let size = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max).max(1e-9);
    let far = 50.0 * size;
    let (blo, bhi) = (lo.map(|x| x - far), hi.map(|x| x + far));
    let (rlo, rhi) = (lo, hi);
    for &(k, p, n) in &planes {
        let poly = cut_by_others(wall_quad(p, n, blo, bhi).to_vec(), &planes, k);
        for v in poly {
            if (0..3).all(|d| v[d] > rlo[d] - 0.5 * far && v[d] < rhi[d] + 0.5 * far) {
                for d in 0..3 {
                    lo[d] = lo[d].min(v[d]);
                    hi[d] = hi[d].max(v[d]);
                }
            }
        }
    }
    let m = MARGIN * (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max).max(1e-9);
    let (lo, hi) = (lo.map(|x| x - m), hi.map(|x| x + m));
    walls
        .iter()
        .enumerate()
        .map(|(k, w)| match w {
            WallShape::Mesh { .. } => None,
            WallShape::Plane { point, normal } => Some(match unit(*normal) {
                Some(n) => {
                    let poly = cut_by_others(wall_quad(*point, n, lo, hi).to_vec(), &planes, k);
                    if poly.len() >= 3 {
                        poly
                    } else {
                        Vec::new()
                    }
                }
                None => Vec::new(),
            }),
        })
        .collect()
}

/// A usable region: `lo..hi` where it is finite and not inverted, else a box around the planes'
/// points (the walls of a run with no particles left).
fn valid_region(lo: [f64; 3], hi: [f64; 3], planes: &[(usize, [f64; 3], [f64; 3])]) -> ([f64; 3], [f64; 3]) {
    if (0..3).all(|d| lo[d].is_finite() && hi[d].is_finite() && lo[d] <= hi[d]) {
        return (lo, hi);
    }
    let (mut a, mut b) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (_, p, _) in planes {
        for d in 0..3 {
            a[d] = a[d].min(p[d]);
            b[d] = b[d].max(p[d]);
        }
    }
    if a[0].is_finite() {
        (a.map(|x| x - 0.5), b.map(|x| x + 0.5))
    } else {
        ([-0.5; 3], [0.5; 3])
    }
}

/// `poly` (a convex polygon in plane `skip`) cut by the inner half-space of every other plane
/// (Sutherland–Hodgman clipping).
fn cut_by_others(mut poly: Vec<[f64; 3]>, planes: &[(usize, [f64; 3], [f64; 3])], skip: usize) -> Vec<[f64; 3]> {
    for &(k, p, n) in planes {
        if k == skip || poly.is_empty() {
            continue;
        }
        let side = |v: [f64; 3]| dot(sub(v, p), n);
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (sa, sb) = (side(a), side(b));
            if sa >= 0.0 {
                out.push(a);
            }
            if (sa >= 0.0) != (sb >= 0.0) {
                let t = sa / (sa - sb);
                out.push([0, 1, 2].map(|d| a[d] + t * (b[d] - a[d])));
            }
        }
        poly = out;
    }
    poly
}

/// A convex polygon as a triangle fan (nothing for fewer than 3 vertices).
fn fan(vertices: Vec<[f64; 3]>) -> WallShape {
    let triangles =
        if vertices.len() >= 3 { (1..vertices.len() as u32 - 1).map(|i| [0, i, i + 1]).collect() } else { Vec::new() };
    let vertices = if triangles.is_empty() { Vec::new() } else { vertices };
    WallShape::Mesh { vertices, triangles }
}

fn unit(n: [f64; 3]) -> Option<[f64; 3]> {
    let l = dot(n, n).sqrt();
    (l.is_finite() && l > 0.0).then(|| n.map(|x| x / l))
}

/// The four corners of the finite quad drawn for the plane through `point` (m) with `normal`:
/// the rectangle, in the plane, that covers the projection of the box `lo..hi` (m) onto it.
///
/// The in-plane axes are `u` (the coordinate axis least aligned with the normal, made
/// orthogonal to it) and `v = n × u`, so a plane normal to a coordinate axis gives exactly the
/// box's face (the floor `y = 0` in `[0,1]³` gives corners at x, z ∈ {0, 1}), and a tilted plane
/// gives a rectangle that contains its true section of the box. Unlike the true section (a 3- to
/// 6-gon), it exists even when the plane misses the box, e.g. a floor below particles still
/// falling. Corners are counter-clockwise seen from the side the normal points to.
pub fn wall_quad(point: [f64; 3], normal: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> [[f64; 3]; 4] {
    let Some(n) = unit(normal) else {
        return [point; 4];
    };
    let k = (0..3).min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(0);
    let mut a = [0.0; 3];
    a[k] = 1.0;
    let an = dot(a, n);
    let u0 = [a[0] - an * n[0], a[1] - an * n[1], a[2] - an * n[2]];
    let ul = dot(u0, u0).sqrt();
    let u = u0.map(|x| x / ul);
    let v = cross(n, u);
    let (mut s0, mut s1, mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for c in 0..8 {
        let corner = [
            if c & 1 == 0 { lo[0] } else { hi[0] },
            if c & 2 == 0 { lo[1] } else { hi[1] },
            if c & 4 == 0 { lo[2] } else { hi[2] },
        ];
        let d = sub(corner, point);
        let (s, t) = (dot(d, u), dot(d, v));
        s0 = s0.min(s);
        s1 = s1.max(s);
        t0 = t0.min(t);
        t1 = t1.max(t);
    }
    let at = |s: f64, t: f64| [0, 1, 2].map(|i| point[i] + s * u[i] + t * v[i]);
    [at(s0, t0), at(s1, t0), at(s1, t1), at(s0, t1)]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(point: [f64; 3], normal: [f64; 3]) -> WallShape {
        WallShape::Plane { point, normal }
    }

    fn verts(w: &WallShape) -> &[[f64; 3]] {
        match w {
            WallShape::Mesh { vertices, .. } => vertices,
            WallShape::Plane { .. } => panic!("a plane is left"),
        }
    }

    fn area(w: &WallShape) -> f64 {
        let WallShape::Mesh { vertices: v, triangles } = w else { panic!("a plane is left") };
        triangles
            .iter()
            .map(|t| {
                let c = cross(sub(v[t[1] as usize], v[t[0] as usize]), sub(v[t[2] as usize], v[t[0] as usize]));
                0.5 * dot(c, c).sqrt()
            })
            .sum()
    }

    /// The box of `tests/box` in the real-tool checks: x ∈ [−0.001, 0.121], y ∈ [0, 0.2] (a lid
    /// above the particles), z ∈ [−0.001, 0.121]; particles fill only y < 0.1.
    fn box_walls() -> Vec<WallShape> {
        vec![
            plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            plane([0.0, 0.2, 0.0], [0.0, -1.0, 0.0]),
            plane([-0.001, 0.0, 0.0], [1.0, 0.0, 0.0]),
            plane([0.121, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            plane([0.0, 0.0, -0.001], [0.0, 0.0, 1.0]),
            plane([0.0, 0.0, 0.121], [0.0, 0.0, -1.0]),
        ]
    }

    #[test]
    fn six_planes_give_the_six_faces_of_their_box() {
        let faces = drawn_walls(&box_walls(), [0.0, 0.0, 0.0], [0.12, 0.1, 0.12]);
        let (w, h) = (0.122, 0.2);
        // Floor and lid: 0.122 × 0.122 m²; the four sides 0.122 × 0.2 m² (relative 1e-12).
        let want = [w * w, w * w, w * h, w * h, w * h, w * h];
        for (f, a) in faces.iter().zip(want) {
            assert!((area(f) - a).abs() < 1e-12 * a, "area {} want {a}", area(f));
            for v in verts(f) {
                assert!(v[0] >= -0.001 - 1e-12 && v[0] <= 0.121 + 1e-12, "{v:?}");
                assert!(v[1] >= -1e-12 && v[1] <= 0.2 + 1e-12, "{v:?}");
            }
        }
        // The lid lies at y = 0.2 m, though no particle comes near it.
        assert!(verts(&faces[1]).iter().all(|v| (v[1] - 0.2).abs() < 1e-12));
    }

    #[test]
    fn a_lone_floor_covers_the_particles_region_with_a_margin() {
        let faces = drawn_walls(&[plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0])], [-0.01, 0.0, -0.01], [0.29, 0.02, 0.01]);
        let v = verts(&faces[0]);
        // The region's largest side is 0.3 m, so the margin is 0.02 · 0.3 = 6 mm.
        let (x0, x1) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
        assert!((x0 + 0.016).abs() < 1e-12 && (x1 - 0.296).abs() < 1e-12, "x {x0} .. {x1}");
        assert!(v.iter().all(|p| p[1] == 0.0));
        // Counter-clockwise seen from +y: the first triangle's normal points up.
        let WallShape::Mesh { vertices, triangles } = &faces[0] else { unreachable!() };
        let t = triangles[0].map(|i| vertices[i as usize]);
        assert!(cross(sub(t[1], t[0]), sub(t[2], t[0]))[1] > 0.0);
    }

    #[test]
    fn an_open_box_is_cut_at_the_particles_top_and_a_tilted_plane_by_the_floor() {
        // No lid: the sides end at the region's top (0.1 m) plus the margin (0.02 · 0.12 m).
        let walls: Vec<WallShape> =
            box_walls().into_iter().enumerate().filter(|(k, _)| *k != 1).map(|(_, w)| w).collect();
        let faces = drawn_walls(&walls, [0.0, 0.0, 0.0], [0.12, 0.1, 0.12]);
        let top = verts(&faces[1]).iter().map(|v| v[1]).fold(f64::NEG_INFINITY, f64::max);
        assert!((top - (0.1 + 0.02 * 0.122)).abs() < 1e-12, "top {top}");
        // A 45° ramp above the floor ends on the floor: no vertex below y = 0.
        let s = 0.5f64.sqrt();
        let ramp = vec![plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]), plane([0.05, 0.0, 0.0], [-s, s, 0.0])];
        let faces = drawn_walls(&ramp, [0.0, 0.0, 0.0], [0.1, 0.1, 0.1]);
        let low = verts(&faces[1]).iter().map(|v| v[1]).fold(f64::INFINITY, f64::min);
        assert!(low.abs() < 1e-12, "lowest ramp vertex {low}");
    }

    #[test]
    fn meshes_pass_through_and_bad_input_gives_no_nan() {
        let m =
            WallShape::Mesh { vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], triangles: vec![[0, 1, 2]] };
        let faces = drawn_walls(&[m.clone(), plane([0.0; 3], [0.0, 0.0, 0.0])], [f64::NAN; 3], [f64::NAN; 3]);
        assert_eq!(faces[0], m);
        assert!(verts(&faces[1]).is_empty());
        let faces = drawn_walls(&[plane([0.0; 3], [0.0, 1.0, 0.0])], [f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        assert!(verts(&faces[0]).iter().flatten().all(|x| x.is_finite()) && area(&faces[0]) > 0.0);
    }
}
