//! Normal force models (physics.md, "Normal force" and "More contact models").

pub mod hertz;
pub mod hertz_damping;
pub mod linear;

/// The normal force of one contact before the no-pull clamp and cohesion.
#[derive(Debug, Clone, Copy, Default)]
pub struct NormalForce {
    /// Elastic plus damping force, N: positive pushes the two apart.
    pub total: f64,
    /// Elastic part alone, N (k_n δ_n for the linear law).
    pub elastic: f64,
    /// Current normal stiffness, N/m: k_n (linear), S_n = 2 E* √(R* δ) (Hertz), 2 E* a (JKR).
    pub stiffness: f64,
}
