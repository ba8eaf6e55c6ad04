//! Constant directional torque, CDT: M = −μ_r R* |F_n| ω̂_roll (physics.md, "Rolling resistance"; Ai,
//! Chen, Rotter & Ooi 2011, model A).

use super::rolling_part;
use crate::math::V3;

/// Rolling torque on particle i, N·m, limited to what brings ω_roll to zero in one step
/// (|M| ≤ I_eff |ω_roll| / Δt) so that it never reverses the rolling.
/// `relative_angular_velocity` ω_i − ω_j in rad/s, `n` the unit normal, `effective_radius` R* in m,
/// `normal_force` |F_n| in N, `inverse_inertia_share` c_i/I_i + c_j/I_j in 1/(kg·m²) (this contact may stop
/// the share (c_i/I_i + c_j/I_j)⁻¹ of the rotation; c the contact counts), `dt` in s.
#[inline(always)]
pub fn torque(
    relative_angular_velocity: V3,
    n: V3,
    rolling_friction: f64,
    effective_radius: f64,
    normal_force: f64,
    inverse_inertia_share: f64,
    dt: f64,
) -> V3 {
    if rolling_friction == 0.0 {
        return V3::ZERO;
    }
    let w_roll = rolling_part(relative_angular_velocity, n);
    let w = w_roll.length();
    if w == 0.0 {
        return V3::ZERO;
    }
    let full = rolling_friction * effective_radius * normal_force;
    // |M| = min(full, I_share w/Δt), compared without dividing (the limit binds only near rest).
    let scale = if full * dt * inverse_inertia_share <= w { full / w } else { 1.0 / (dt * inverse_inertia_share) };
    w_roll * -scale
}

/// LIGGGHTS 3.8's CDT (`rolling_model_cdt.h`), N·m: −μ_r R* |F_n| ω_rel/|ω_rel| with its component along
/// `n` removed afterwards, so twisting shrinks it; nothing stops it reversing the rolling (it chatters
/// about rest). For decks moved over from LIGGGHTS (`rolling_cdt = "liggghts"`).
#[inline(always)]
pub fn torque_liggghts(
    relative_angular_velocity: V3,
    n: V3,
    rolling_friction: f64,
    effective_radius: f64,
    normal_force: f64,
) -> V3 {
    let w = relative_angular_velocity.length();
    if w == 0.0 || rolling_friction == 0.0 {
        return V3::ZERO;
    }
    let m = relative_angular_velocity * (-rolling_friction * effective_radius * normal_force / w);
    m - n * m.dot(n)
}
