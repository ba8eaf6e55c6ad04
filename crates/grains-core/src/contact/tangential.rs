//! Tangential force: spring–dashpot with history and a Coulomb limit (physics.md, "Tangential force";
//! Cundall & Strack 1979).

use crate::math::{add, dot, norm, scale, sub, V3};
use crate::scene::TangentialModel;

/// Rotate the stored spring into the tangent plane of the current normal `n`, keeping its length
/// (the contact frame turns as the particles move).
#[inline(always)]
pub fn rotate_into_plane(spring: V3, n: V3) -> V3 {
    let len2 = dot(spring, spring);
    if len2 == 0.0 {
        return spring;
    }
    let projected = sub(spring, scale(n, dot(spring, n)));
    let plen2 = dot(projected, projected);
    if plen2 == 0.0 {
        return [0.0; 3];
    }
    scale(projected, (len2 / plen2).sqrt())
}

/// The tangential law of one contact.
#[derive(Debug, Clone, Copy)]
pub struct TangentialLaw {
    /// k_t, N/m.
    pub stiffness: f64,
    /// η_t, N·s/m.
    pub damping: f64,
    /// Coulomb limit μ |F_n|, N.
    pub limit: f64,
    /// What sliding does to the spring.
    pub model: TangentialModel,
}

/// Advance the spring `spring` (δ_t, m) by `v_t Δt` (`tangential_velocity` in m/s, `dt` in s) and
/// return the tangential force on particle i, N.
#[inline(always)]
pub fn tangential_force(spring: &mut V3, n: V3, tangential_velocity: V3, dt: f64, law: TangentialLaw) -> V3 {
    let TangentialLaw { stiffness, damping, limit, model } = law;
    let s = add(rotate_into_plane(*spring, n), scale(tangential_velocity, dt));
    let trial = sub(scale(s, -stiffness), scale(tangential_velocity, damping));
    let mag = norm(trial);
    if mag <= limit {
        *spring = s;
        return trial;
    }
    // Sliding: force of magnitude μ|F_n| along the trial force.
    let force = if mag > 0.0 { scale(trial, limit / mag) } else { [0.0; 3] };
    *spring = match model {
        // Cut the spring back so that k_t δ_t matches the sliding force.
        TangentialModel::CundallStrack if stiffness > 0.0 => scale(force, -1.0 / stiffness),
        _ => [0.0; 3],
    };
    force
}
