//! Time integration (physics.md, "Equations of motion and time integration").
//!
//! Symplectic Euler, the tutorial program's order: drift x += v Δt, θ += ω Δt, q ← exp(ω Δt) q with
//! the old velocities; forces at the new positions; kick v += a Δt, ω += α Δt.
//! Velocity Verlet: half kick, drift, forces, half kick.

use crate::math::{add, quat_from_rotvec, quat_mul, scale, V3};
use crate::neighbour::PARALLEL_MIN;
use crate::world::Particles;
use rayon::prelude::*;

/// Zipped per-particle fields of the drift: ((position, rotation), orientation), (velocity, ω).
type DriftItem<'a> = (((&'a mut V3, &'a mut V3), &'a mut [f64; 4]), (&'a V3, &'a V3));
/// Zipped per-particle fields of the kick: (velocity, ω), (((force, torque), mass), inertia).
type KickItem<'a> = ((&'a mut V3, &'a mut V3), (((&'a V3, &'a V3), &'a f64), &'a f64));

/// Advance positions, rotation vectors and orientations by `dt` (s) with the current velocities.
/// Returns the smallest index of a particle whose new position is not finite, if any.
pub fn drift(p: &mut Particles, dt: f64) -> Option<usize> {
    let n = p.len();
    let one = |(((x, th), q), (v, w)): DriftItem| {
        *x = add(*x, scale(*v, dt));
        *th = add(*th, scale(*w, dt));
        let dq = quat_from_rotvec(scale(*w, dt));
        let mut r = quat_mul(dq, *q);
        let len = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
        for c in r.iter_mut() {
            *c /= len;
        }
        *q = r;
    };
    if n >= PARALLEL_MIN {
        p.position
            .par_iter_mut()
            .zip(p.rotation.par_iter_mut())
            .zip(p.orientation.par_iter_mut())
            .zip(p.velocity.par_iter().zip(p.angular_velocity.par_iter()))
            .for_each(one);
        p.position.par_iter().position_first(|x| !(x[0].is_finite() && x[1].is_finite() && x[2].is_finite()))
    } else {
        p.position
            .iter_mut()
            .zip(p.rotation.iter_mut())
            .zip(p.orientation.iter_mut())
            .zip(p.velocity.iter().zip(p.angular_velocity.iter()))
            .for_each(one);
        p.position.iter().position(|x| !(x[0].is_finite() && x[1].is_finite() && x[2].is_finite()))
    }
}

/// Advance velocities by `fraction` × `dt` (s) from the stored contact force and torque plus gravity
/// `g` (m/s²): v += (F/m + g) h, ω += T/I h. Returns the first particle with a non-finite velocity.
pub fn kick(p: &mut Particles, g: V3, dt: f64, fraction: f64) -> Option<usize> {
    let h = dt * fraction;
    let n = p.len();
    let one = |((v, w), (((f, t), m), i)): KickItem| {
        *v = add(*v, scale(add(scale(*f, 1.0 / m), g), h));
        *w = add(*w, scale(*t, h / i));
    };
    let bad = |v: &V3| !(v[0].is_finite() && v[1].is_finite() && v[2].is_finite());
    if n >= PARALLEL_MIN {
        p.velocity
            .par_iter_mut()
            .zip(p.angular_velocity.par_iter_mut())
            .zip(p.force.par_iter().zip(p.torque.par_iter()).zip(p.mass.par_iter()).zip(p.inertia.par_iter()))
            .for_each(one);
        p.velocity.par_iter().position_first(bad)
    } else {
        p.velocity
            .iter_mut()
            .zip(p.angular_velocity.iter_mut())
            .zip(p.force.iter().zip(p.torque.iter()).zip(p.mass.iter()).zip(p.inertia.iter()))
            .for_each(one);
        p.velocity.iter().position(bad)
    }
}
