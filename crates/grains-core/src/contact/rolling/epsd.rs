//! Elastic–plastic spring–dashpot rolling resistance, EPSD (physics.md, "Rolling: EPSD"; Ai, Chen,
//! Rotter & Ooi 2011, model C; LIGGGHTS `epsd`, which with Hertz takes the secant F_n/δ for k_n where
//! grains takes the current stiffness S_n, as physics.md says):
//! M_k ← M_k − k_r ω_roll Δt, k_r = 2.25 k_n μ_r² R*², |M_k| ≤ M_max = μ_r R* |F_n|;
//! M_d = −η_r ω_roll, η_r = 2 η*_r √(I_r k_r), only while |M_k| < M_max.

use super::rolling_part;
use crate::contact::tangential::rotate_into_plane;
use crate::contact::ContactInput;
use crate::math::V3;

/// Rolling torque on particle i, N·m; advances the spring torque `spring` (M_k, N·m). `stiffness` is
/// the contact's current normal stiffness k_n (N/m), `normal_force` |F_n| (N), `dt` in s.
#[inline(always)]
pub fn torque(spring: &mut V3, c: &ContactInput, stiffness: f64, normal_force: f64, dt: f64) -> V3 {
    let p = c.params;
    let (mu_r, r) = (p.rolling_friction, c.effective_radius);
    if mu_r == 0.0 {
        *spring = V3::ZERO;
        return V3::ZERO;
    }
    let w_roll = rolling_part(c.relative_angular_velocity, c.normal);
    let k_r = 2.25 * stiffness * mu_r * mu_r * r * r;
    let m_max = mu_r * r * normal_force;
    let m_k = rotate_into_plane(*spring, c.normal) - w_roll * (k_r * dt);
    let len = m_k.length();
    if len >= m_max {
        // Plastic: the spring slips at the limit, and the dashpot is off.
        *spring = if len > 0.0 { m_k * (m_max / len) } else { V3::ZERO };
        return *spring;
    }
    *spring = m_k;
    let eta_r = 2.0 * p.rolling_damping * (c.rolling_inertia * k_r).sqrt();
    m_k - w_roll * eta_r
}
