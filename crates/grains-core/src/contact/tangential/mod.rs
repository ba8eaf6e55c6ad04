//! Tangential force models: a spring with history and a Coulomb limit (physics.md, "Tangential force";
//! Cundall & Strack 1979). The spring each contact keeps means a displacement δ_t (m) for the linear
//! spring and an elastic force F_s (N) for Mindlin's incremental one.

pub mod linear;
pub mod mindlin;

use crate::math::V3;

/// Rotate the stored spring into the tangent plane of the current normal `n`, keeping its length
/// (the contact frame turns as the particles move).
#[inline(always)]
pub fn rotate_into_plane(spring: V3, n: V3) -> V3 {
    let len2 = spring.length_squared();
    if len2 == 0.0 {
        return spring;
    }
    let projected = spring - n * spring.dot(n);
    let plen2 = projected.length_squared();
    if plen2 == 0.0 {
        return V3::ZERO;
    }
    projected * (len2 / plen2).sqrt()
}

/// The Coulomb limit: `None` while |F_trial| ≤ μ|F_n| (`limit`, N) sticks, else the sliding force of
/// magnitude μ|F_n| along the trial force (N).
#[inline(always)]
pub fn slide(trial: V3, limit: f64) -> Option<V3> {
    let mag = trial.length();
    if mag <= limit {
        return None;
    }
    Some(if mag > 0.0 { trial * (limit / mag) } else { V3::ZERO })
}
