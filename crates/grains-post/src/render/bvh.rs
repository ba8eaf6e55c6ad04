//! A bounding volume hierarchy over spheres: axis-aligned boxes, object-median split on the longest
//! axis of the centroids, up to [`LEAF_SIZE`] spheres per leaf. Built once per frame (about
//! 10–20 ms for 100 000 spheres), traversed front to back for the nearest hit and in any order for
//! shadow rays.

use glam::Vec3;

/// Most spheres in one leaf.
pub const LEAF_SIZE: usize = 4;

/// Flag of an interior node in `Node::count`.
const INTERIOR: u32 = 1 << 31;

/// One node: its box and either two children (`count` = [`INTERIOR`] | split axis, children at
/// `first` and `first + 1`, the lower half along the axis first) or `count` spheres starting at
/// `first` in [`Bvh::spheres`].
#[derive(Debug, Clone, Copy)]
#[repr(C)]
struct Node {
    lo: [f32; 3],
    first: u32,
    hi: [f32; 3],
    count: u32,
}

/// A sphere as the tracer sees it: centre (m, camera-relative) and radius (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Centre, m.
    pub c: Vec3,
    /// Radius, m.
    pub r: f32,
}

/// The hierarchy, with the spheres reordered into leaf order.
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Spheres in leaf order.
    pub spheres: Vec<Ball>,
    /// `index[k]` is the caller's index of `spheres[k]`.
    pub index: Vec<u32>,
}

/// Traversal stacks, reused from ray to ray (one per thread or image row) so that no ray pays
/// for clearing a fixed-size array.
#[derive(Debug, Default)]
pub struct Scratch {
    near: Vec<(u32, f32)>,
    any: Vec<u32>,
}

impl Scratch {
    /// Empty stacks with room for a deep tree.
    pub fn new() -> Scratch {
        Scratch { near: Vec::with_capacity(64), any: Vec::with_capacity(64) }
    }
}

/// A nearest hit: ray parameter (m) and the caller's sphere index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the unit ray, m.
    pub t: f32,
    /// Position of the sphere in leaf order ([`Bvh::spheres`]).
    pub slot: u32,
}

/// Entry distance of a ray (origin `o`, reciprocal direction `inv`) into the box, if it enters
/// before `tmax`; slab method (Kay & Kajiya 1986).
#[inline(always)]
fn slab(lo: &[f32; 3], hi: &[f32; 3], o: Vec3, inv: Vec3, tmax: f32) -> Option<f32> {
    let tx0 = (lo[0] - o.x) * inv.x;
    let tx1 = (hi[0] - o.x) * inv.x;
    let ty0 = (lo[1] - o.y) * inv.y;
    let ty1 = (hi[1] - o.y) * inv.y;
    let tz0 = (lo[2] - o.z) * inv.z;
    let tz1 = (hi[2] - o.z) * inv.z;
    let tmin = tx0.min(tx1).max(ty0.min(ty1)).max(tz0.min(tz1)).max(0.0);
    let tfar = tx0.max(tx1).min(ty0.max(ty1)).min(tz0.max(tz1)).min(tmax);
    if tmin <= tfar {
        Some(tmin)
    } else {
        None
    }
}

/// Nearest intersection distance (> `tmin`) of the unit-direction ray with the sphere, using the
/// form that stays accurate for small spheres far away: the discriminant is r² − |l|² with l the
/// offset of the centre from the ray (Haines et al., "Precision improvements for ray/sphere
/// intersection", Ray Tracing Gems, 2019, ch. 7).
#[inline(always)]
pub fn ray_sphere(o: Vec3, d: Vec3, s: &Ball, tmin: f32) -> Option<f32> {
    let oc = o - s.c;
    let b = oc.dot(d);
    let l = oc - d * b;
    let disc = s.r * s.r - l.dot(l);
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    if t > tmin {
        Some(t)
    } else {
        None
    }
}

impl Bvh {
    /// Build over `balls`; the caller's index of each sphere is its position in `balls`.
    pub fn build(balls: &[Ball]) -> Bvh {
        let n = balls.len();
        let mut index: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(if n == 0 { 1 } else { 2 * n.div_ceil(LEAF_SIZE) + 1 });
        nodes.push(Node { lo: [0.0; 3], first: 0, hi: [0.0; 3], count: 0 });
        if n > 0 {
            // Work stack of (node, start, end) so that deep trees cannot overflow the call stack.
            let mut work = vec![(0usize, 0usize, n)];
            while let Some((node, start, end)) = work.pop() {
                let items = &mut index[start..end];
                let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
                let (mut clo, mut chi) = (lo, hi);
                for &i in items.iter() {
                    let b = &balls[i as usize];
                    lo = lo.min(b.c - b.r);
                    hi = hi.max(b.c + b.r);
                    clo = clo.min(b.c);
                    chi = chi.max(b.c);
                }
                nodes[node].lo = lo.to_array();
                nodes[node].hi = hi.to_array();
                let len = end - start;
                let ext = chi - clo;
                if len <= LEAF_SIZE || (ext.x <= 0.0 && ext.y <= 0.0 && ext.z <= 0.0) && len <= 64 {
                    nodes[node].first = start as u32;
                    nodes[node].count = len as u32;
                    continue;
                }
                let axis = if ext.x >= ext.y && ext.x >= ext.z {
                    0
                } else if ext.y >= ext.z {
                    1
                } else {
                    2
                };
                let mid = len / 2;
                items.select_nth_unstable_by(mid, |&a, &b| {
                    balls[a as usize].c[axis].total_cmp(&balls[b as usize].c[axis])
                });
                let left = nodes.len();
                nodes.push(Node { lo: [0.0; 3], first: 0, hi: [0.0; 3], count: 0 });
                nodes.push(Node { lo: [0.0; 3], first: 0, hi: [0.0; 3], count: 0 });
                nodes[node].first = left as u32;
                nodes[node].count = INTERIOR | axis as u32;
                work.push((left + 1, start + mid, end));
                work.push((left, start, start + mid));
            }
        }
        let spheres = index.iter().map(|&i| balls[i as usize]).collect();
        Bvh { nodes, spheres, index }
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    /// True when there is no sphere.
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// The nearest sphere hit by the ray from `o` along unit `d` with tmin < t < tmax (m).
    pub fn nearest(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, scratch: &mut Scratch) -> Option<Hit> {
        self.nearest_by(o, d, tmax, scratch, |slot| ray_sphere(o, d, &self.spheres[slot as usize], tmin))
    }

    /// The nearest hit with t < tmax (m) of the ray from `o` along unit `d`, where `hit(slot)` is
    /// the ray parameter at which it meets the object whose bounding sphere is `spheres[slot]`
    /// (for spheres [`ray_sphere`]; for other shapes, such as wall triangles, the exact test).
    #[inline(always)]
    pub fn nearest_by(
        &self,
        o: Vec3,
        d: Vec3,
        tmax: f32,
        scratch: &mut Scratch,
        mut hit: impl FnMut(u32) -> Option<f32>,
    ) -> Option<Hit> {
        if self.spheres.is_empty() {
            return None;
        }
        let inv = d.recip();
        let mut best = tmax;
        let mut slot = u32::MAX;
        // Far children waiting, with the distance at which the ray enters them.
        let stack = &mut scratch.near;
        stack.clear();
        let root = &self.nodes[0];
        slab(&root.lo, &root.hi, o, inv, best)?;
        let mut node = 0u32;
        loop {
            let nd = &self.nodes[node as usize];
            if nd.count & INTERIOR == 0 {
                let s = nd.first as usize;
                for k in s..s + nd.count as usize {
                    if let Some(t) = hit(k as u32) {
                        if t < best {
                            best = t;
                            slot = k as u32;
                        }
                    }
                }
            } else {
                let (a, b) = (nd.first, nd.first + 1);
                let na = &self.nodes[a as usize];
                let nb = &self.nodes[b as usize];
                let ta = slab(&na.lo, &na.hi, o, inv, best);
                let tb = slab(&nb.lo, &nb.hi, o, inv, best);
                match (ta, tb) {
                    (Some(x), Some(y)) => {
                        let (near, far, tfar) = if x <= y { (a, b, y) } else { (b, a, x) };
                        stack.push((far, tfar));
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping subtrees that the ray enters only beyond the best hit.
            loop {
                let Some((cand, tnear)) = stack.pop() else {
                    return if slot == u32::MAX { None } else { Some(Hit { t: best, slot }) };
                };
                if tnear < best {
                    node = cand;
                    break;
                }
            }
        }
    }

    /// True when any sphere blocks the ray from `o` along unit `d` with tmin < t < tmax (m).
    pub fn occluded(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32, scratch: &mut Scratch) -> bool {
        if self.spheres.is_empty() {
            return false;
        }
        let inv = d.recip();
        let stack = &mut scratch.any;
        stack.clear();
        stack.push(0);
        while let Some(top) = stack.pop() {
            let nd = &self.nodes[top as usize];
            if slab(&nd.lo, &nd.hi, o, inv, tmax).is_none() {
                continue;
            }
            if nd.count & INTERIOR == 0 {
                let s = nd.first as usize;
                for ball in &self.spheres[s..s + nd.count as usize] {
                    if let Some(t) = ray_sphere(o, d, ball, tmin) {
                        if t < tmax {
                            return true;
                        }
                    }
                }
            } else {
                // Visit first the child on the ray's near side of the split: occluders near
                // the origin are found soonest.
                let lower_first = d[(nd.count & 3) as usize] >= 0.0;
                let (first, second) = if lower_first { (nd.first, nd.first + 1) } else { (nd.first + 1, nd.first) };
                stack.push(second);
                stack.push(first);
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic scatter of spheres (no RNG crate needed).
    fn scatter(n: usize) -> Vec<Ball> {
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n)
            .map(|_| Ball {
                c: Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 5.0),
                r: 0.01 + 0.05 * next(),
            })
            .collect()
    }

    #[test]
    fn bvh_nearest_and_occlusion_match_brute_force() {
        // Independent expectation: a loop over all spheres.
        let balls = scatter(3000);
        let bvh = Bvh::build(&balls);
        let mut scratch = Scratch::new();
        let mut hits = 0;
        for j in 0..40 {
            for i in 0..40 {
                let d = Vec3::new(-0.25 + i as f32 / 80.0, -0.25 + j as f32 / 80.0, -1.0).normalize();
                let brute = balls
                    .iter()
                    .enumerate()
                    .filter_map(|(k, b)| ray_sphere(Vec3::ZERO, d, b, 1e-6).map(|t| (t, k)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let got = bvh.nearest(Vec3::ZERO, d, 1e-6, f32::INFINITY, &mut scratch);
                match (brute, got) {
                    (None, None) => {}
                    (Some((t, k)), Some(h)) => {
                        hits += 1;
                        assert!((t - h.t).abs() <= 1e-6 * t, "t {t} vs {}", h.t);
                        assert_eq!(k as u32, bvh.index[h.slot as usize]);
                    }
                    other => panic!("mismatch {other:?}"),
                }
                assert_eq!(brute.is_some(), bvh.occluded(Vec3::ZERO, d, 1e-6, f32::INFINITY, &mut scratch));
            }
        }
        assert!(hits > 100, "too few rays hit anything ({hits}) for the test to mean much");
    }

    #[test]
    fn small_far_sphere_is_hit_at_the_right_distance() {
        // r = 1 mm at 100 m: the naive discriminant loses all precision in f32.
        let b = Ball { c: Vec3::new(0.0, 0.0, -100.0), r: 0.001 };
        let t = ray_sphere(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), &b, 0.0).unwrap();
        assert!((t - 99.999).abs() < 1e-4, "{t}");
        let d = Vec3::new(0.000_009_9, 0.0, -1.0).normalize(); // passes 0.99 mm from the centre
        assert!(ray_sphere(Vec3::ZERO, d, &b, 0.0).is_some());
        let d = Vec3::new(0.000_010_1, 0.0, -1.0).normalize(); // passes 1.01 mm from the centre
        assert!(ray_sphere(Vec3::ZERO, d, &b, 0.0).is_none());
    }
}
