//! Linear spring–dashpot: F_n = k_n δ_n + η_n v_n, η_n = 2 β_n √k_n √m* (physics.md, "Normal force";
//! Cundall & Strack 1979).

use super::NormalForce;
use crate::world::PairParams;

/// Normal force at overlap `overlap` δ_n (m), approach speed `normal_velocity` v_n (m/s, positive when
/// approaching) and `sqrt_effective_mass` √m* (√kg); the pair table holds 2 β_n √k_n.
#[inline(always)]
pub fn force(overlap: f64, normal_velocity: f64, sqrt_effective_mass: f64, p: &PairParams) -> NormalForce {
    let k_n = p.normal_stiffness;
    let eta_n = p.normal_damping_scale * sqrt_effective_mass;
    let elastic = k_n * overlap;
    NormalForce { total: elastic + eta_n * normal_velocity, elastic, stiffness: k_n }
}
