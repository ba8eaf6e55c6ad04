//! Linear tangential spring–dashpot with history: F_t = −k_t δ_t − η_t v_t, η_t = 2 β_t √k_t √m*,
//! capped at μ|F_n| (physics.md, "Tangential force"; Cundall & Strack 1979).

use super::{rotate_into_plane, slide};
use crate::contact::{ContactInput, ContactLaw, SlidingModel};
use crate::math::V3;

/// Advance the spring `spring` (δ_t, m) by v_t Δt (`tangential_velocity` m/s, `dt` s) and return the
/// tangential force on i, N; `limit` is μ|F_n| (N).
#[inline(always)]
pub fn force(spring: &mut V3, c: &ContactInput, tangential_velocity: V3, dt: f64, limit: f64, law: ContactLaw) -> V3 {
    let (p, n) = (c.params, c.normal);
    let k_t = p.tangential_stiffness;
    let eta_t = p.tangential_damping_scale * c.sqrt_effective_mass;
    let s = rotate_into_plane(*spring, n) + tangential_velocity * dt;
    let trial = s * -k_t - tangential_velocity * eta_t;
    match slide(trial, limit) {
        None => {
            *spring = s;
            trial
        }
        Some(f) => {
            // Cundall–Strack: cut the spring back so that k_t δ_t matches the sliding force.
            *spring = match law.sliding {
                SlidingModel::CundallStrack if k_t > 0.0 => f * (-1.0 / k_t),
                _ => V3::ZERO,
            };
            f
        }
    }
}
