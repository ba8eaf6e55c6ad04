//! Time integration (physics.md, "Equations of motion and time integration").
//!
//! Symplectic Euler, the tutorial program's order: drift x += v Δt, θ += ω Δt, q ← exp(ω Δt) q with
//! the old velocities; forces at the new positions; kick v += a Δt, ω += α Δt.
//! Velocity Verlet: half kick, drift, forces, half kick.
//! Each pass is one sweep over the particles; finiteness and the neighbour-list displacement check
//! are folded into it rather than costing sweeps of their own.

use crate::math::{add, dot, quat_from_rotvec, quat_mul, scale, sub, V3};
use crate::neighbour::parallel;
use crate::world::Particles;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Zipped per-particle fields of the drift: (index, (((position, rotation), orientation), (velocity, ω))).
type DriftItem<'a> = (usize, (((&'a mut V3, &'a mut V3), &'a mut [f64; 4]), (&'a V3, &'a V3)));
/// Zipped per-particle fields of the kick: (index, ((velocity, ω), (((force, torque), 1/mass), 1/inertia))).
type KickItem<'a> = (usize, ((&'a mut V3, &'a mut V3), (((&'a V3, &'a V3), &'a f64), &'a f64)));

#[inline(always)]
fn finite(v: V3) -> bool {
    v[0].is_finite() && v[1].is_finite() && v[2].is_finite()
}

/// What a drift found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriftReport {
    /// Smallest index of a particle whose new position is not finite.
    pub non_finite: Option<usize>,
    /// Some particle moved farther than the limit from its reference position.
    pub moved_far: bool,
}

/// Advance positions, rotation vectors and orientations by `dt` (s) with the current velocities, and
/// report whether any particle is now farther than `√limit2` (m) from `reference` (the neighbour
/// list's positions at its last build; an empty or mismatched slice reports `moved_far`).
pub fn drift(p: &mut Particles, dt: f64, reference: &[V3], limit2: f64) -> DriftReport {
    let n = p.len();
    let bad = AtomicUsize::new(usize::MAX);
    let far = AtomicBool::new(reference.len() != n);
    let check_far = reference.len() == n;
    let one = |(i, (((x, th), q), (v, w))): DriftItem| {
        *x = add(*x, scale(*v, dt));
        *th = add(*th, scale(*w, dt));
        *q = rotate_orientation(*q, *w, dt);
        if !finite(*x) {
            bad.fetch_min(i, Ordering::Relaxed);
        }
        if check_far {
            let d = sub(*x, reference[i]);
            if dot(d, d) > limit2 {
                far.store(true, Ordering::Relaxed);
            }
        }
    };
    if parallel(n) {
        p.position
            .par_iter_mut()
            .zip(p.rotation.par_iter_mut())
            .zip(p.orientation.par_iter_mut())
            .zip(p.velocity.par_iter().zip(p.angular_velocity.par_iter()))
            .enumerate()
            .for_each(one);
    } else {
        p.position
            .iter_mut()
            .zip(p.rotation.iter_mut())
            .zip(p.orientation.iter_mut())
            .zip(p.velocity.iter().zip(p.angular_velocity.iter()))
            .enumerate()
            .for_each(one);
    }
    let b = bad.into_inner();
    DriftReport { non_finite: (b != usize::MAX).then_some(b), moved_far: far.into_inner() }
}

/// Advance velocities by `fraction` × `dt` (s) from the stored contact force and torque plus gravity
/// `g` (m/s²): v += (F/m + g) h, ω += T/I h. Returns the first particle with a non-finite velocity.
pub fn kick(p: &mut Particles, g: V3, dt: f64, fraction: f64) -> Option<usize> {
    let h = dt * fraction;
    let n = p.len();
    let bad = AtomicUsize::new(usize::MAX);
    let one = |(i, ((v, w), (((f, t), inv_m), inv_i))): KickItem| {
        *v = add(*v, scale(add(scale(*f, *inv_m), g), h));
        *w = add(*w, scale(*t, h * inv_i));
        if !finite(*v) {
            bad.fetch_min(i, Ordering::Relaxed);
        }
    };
    if parallel(n) {
        p.velocity
            .par_iter_mut()
            .zip(p.angular_velocity.par_iter_mut())
            .zip(p.force.par_iter().zip(p.torque.par_iter()).zip(p.inv_mass.par_iter()).zip(p.inv_inertia.par_iter()))
            .enumerate()
            .for_each(one);
    } else {
        p.velocity
            .iter_mut()
            .zip(p.angular_velocity.iter_mut())
            .zip(p.force.iter().zip(p.torque.iter()).zip(p.inv_mass.iter()).zip(p.inv_inertia.iter()))
            .enumerate()
            .for_each(one);
    }
    let b = bad.into_inner();
    (b != usize::MAX).then_some(b)
}

/// Symplectic Euler's kick of one step and drift of the next in one sweep: v += (F/m + g) Δt,
/// ω += T/I Δt, then x += v Δt, θ += ω Δt, q ← exp(ω Δt) q. The same operations in the same order as
/// [`kick`] then [`drift`], so the numbers are identical; it saves one pass over the particles.
/// Returns the first particle with a non-finite velocity and the drift's report.
pub fn kick_drift(p: &mut Particles, g: V3, dt: f64, reference: &[V3], limit2: f64) -> (Option<usize>, DriftReport) {
    let n = p.len();
    let bad_v = AtomicUsize::new(usize::MAX);
    let bad_x = AtomicUsize::new(usize::MAX);
    let far = AtomicBool::new(reference.len() != n);
    let check_far = reference.len() == n;
    type Item<'a> = (
        usize,
        (
            (((&'a mut V3, &'a mut V3), (&'a mut V3, &'a mut V3)), &'a mut [f64; 4]),
            (((&'a V3, &'a V3), &'a f64), &'a f64),
        ),
    );
    let one = |(i, ((((v, w), (x, th)), q), (((f, t), inv_m), inv_i))): Item| {
        *v = add(*v, scale(add(scale(*f, *inv_m), g), dt));
        *w = add(*w, scale(*t, dt * inv_i));
        if !finite(*v) {
            bad_v.fetch_min(i, Ordering::Relaxed);
        }
        *x = add(*x, scale(*v, dt));
        *th = add(*th, scale(*w, dt));
        *q = rotate_orientation(*q, *w, dt);
        if !finite(*x) {
            bad_x.fetch_min(i, Ordering::Relaxed);
        }
        if check_far {
            let d = sub(*x, reference[i]);
            if dot(d, d) > limit2 {
                far.store(true, Ordering::Relaxed);
            }
        }
    };
    if parallel(n) {
        p.velocity
            .par_iter_mut()
            .zip(p.angular_velocity.par_iter_mut())
            .zip(p.position.par_iter_mut().zip(p.rotation.par_iter_mut()))
            .zip(p.orientation.par_iter_mut())
            .zip(p.force.par_iter().zip(p.torque.par_iter()).zip(p.inv_mass.par_iter()).zip(p.inv_inertia.par_iter()))
            .enumerate()
            .for_each(one);
    } else {
        p.velocity
            .iter_mut()
            .zip(p.angular_velocity.iter_mut())
            .zip(p.position.iter_mut().zip(p.rotation.iter_mut()))
            .zip(p.orientation.iter_mut())
            .zip(p.force.iter().zip(p.torque.iter()).zip(p.inv_mass.iter()).zip(p.inv_inertia.iter()))
            .enumerate()
            .for_each(one);
    }
    let (bv, bx) = (bad_v.into_inner(), bad_x.into_inner());
    (
        (bv != usize::MAX).then_some(bv),
        DriftReport { non_finite: (bx != usize::MAX).then_some(bx), moved_far: far.into_inner() },
    )
}

/// q ← exp(ω Δt) q, renormalised only when it has drifted from unit length (a product of unit
/// quaternions stays unit to rounding).
#[inline(always)]
fn rotate_orientation(q: [f64; 4], w: V3, dt: f64) -> [f64; 4] {
    let r = quat_mul(quat_from_rotvec(scale(w, dt)), q);
    let n2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
    if (n2 - 1.0).abs() > 1e-13 {
        let inv = 1.0 / n2.sqrt();
        [r[0] * inv, r[1] * inv, r[2] * inv, r[3] * inv]
    } else {
        r
    }
}
