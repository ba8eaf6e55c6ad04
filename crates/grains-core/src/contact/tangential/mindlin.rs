//! Mindlin no-slip tangential spring, incremental: F_s ← F_s − S_t v_t Δt with S_t = 8 G* √(R* δ),
//! dashpot −2 √(5/6) β_t √(S_t m*) v_t, capped at μ|F_n| (physics.md, "Hertz–Mindlin"; Mindlin 1949,
//! as LIGGGHTS `tangential history` on `hertz` and EDEM's default).

use super::{rotate_into_plane, slide};
use crate::contact::{ContactInput, ContactLaw, SlidingModel};
use crate::math::V3;

/// √(5/6), the factor of the Hertz–Mindlin dashpots (Tsuji et al. 1992, as LIGGGHTS writes them).
pub const SQRT_5_6: f64 = 0.912_870_929_175_276_9;

/// The Hertz–Mindlin dashpot coefficient 2 √(5/6) β̃ √(S m*), N·s/m, for the current stiffness
/// `stiffness` S (N/m: S_n, S_t, or 2 E* a for JKR), `effective_mass` m* (kg) and damping factor β̃.
#[inline(always)]
pub fn dashpot(damping_factor: f64, stiffness: f64, effective_mass: f64) -> f64 {
    2.0 * SQRT_5_6 * damping_factor * (stiffness * effective_mass).sqrt()
}

/// Advance the elastic tangential force `spring` (F_s, N) and return the tangential force on i, N;
/// `tangential_velocity` v_t in m/s, `dt` in s, `limit` μ|F_n| in N.
#[inline(always)]
pub fn force(spring: &mut V3, c: &ContactInput, tangential_velocity: V3, dt: f64, limit: f64, law: ContactLaw) -> V3 {
    let p = c.params;
    let s_t = 8.0 * p.g_star * (c.effective_radius * c.overlap.max(0.0)).sqrt();
    let eta_t = dashpot(p.tangential_damping_factor, s_t, c.effective_mass);
    let f_s = rotate_into_plane(*spring, c.normal) - tangential_velocity * (s_t * dt);
    let trial = f_s - tangential_velocity * eta_t;
    match slide(trial, limit) {
        None => {
            *spring = f_s;
            trial
        }
        Some(f) => {
            *spring = match law.sliding {
                SlidingModel::CundallStrack => f,
                SlidingModel::Reset => V3::ZERO,
            };
            f
        }
    }
}
