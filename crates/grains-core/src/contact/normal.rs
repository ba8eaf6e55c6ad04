//! Normal force: linear spring–dashpot without tension (physics.md, "Normal force").

/// Magnitude of the repulsive normal force, N: k_n δ_n + η_n v_n, clamped at zero so a contact
/// never pulls (the tensile damping force is the classic artefact of this model).
/// `overlap` δ_n in m, `normal_velocity` v_n = v_r·n in m/s (positive when approaching),
/// `stiffness` in N/m, `damping` η_n in N·s/m.
#[inline(always)]
pub fn normal_force(overlap: f64, normal_velocity: f64, stiffness: f64, damping: f64) -> f64 {
    (stiffness * overlap + damping * normal_velocity).max(0.0)
}
