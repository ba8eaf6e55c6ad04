//! Rolling resistance: constant directional torque, CDT (physics.md, "Rolling resistance";
//! Ai, Chen, Rotter & Ooi 2011, model A).

use crate::math::{norm, scale, V3};

/// Rolling torque on particle i, N·m: −μ_r r_eff |F_n| ω̂_rel, limited to what brings ω_rel to zero
/// in one step (|M| ≤ I_eff |ω_rel| / Δt) so it never reverses the relative rotation.
/// `relative_angular_velocity` ω_i − ω_j in rad/s, `effective_radius` in m, `normal_force` in N,
/// `effective_inertia` (1/I_i + 1/I_j)⁻¹ in kg·m², `dt` in s.
#[inline(always)]
pub fn cdt_torque(
    relative_angular_velocity: V3,
    rolling_friction: f64,
    effective_radius: f64,
    normal_force: f64,
    effective_inertia: f64,
    dt: f64,
) -> V3 {
    let w = norm(relative_angular_velocity);
    if w == 0.0 || rolling_friction == 0.0 {
        return [0.0; 3];
    }
    let full = rolling_friction * effective_radius * normal_force;
    let stop = effective_inertia * w / dt;
    scale(relative_angular_velocity, -full.min(stop) / w)
}
