//! Linear spring–dashpot: F_n = k_n δ_n + η_n v_n, η_n = 2 β_n √(m* k_n) (physics.md, "Normal force";
//! Cundall & Strack 1979).

use super::NormalForce;
use crate::world::PairParams;

/// Normal force at overlap `overlap` δ_n (m), approach speed `normal_velocity` v_n (m/s, positive when
/// approaching) and effective mass `effective_mass` (kg); β_n is the pair's damping factor.
#[inline(always)]
pub fn force(overlap: f64, normal_velocity: f64, effective_mass: f64, p: &PairParams) -> NormalForce {
    let k_n = p.normal_stiffness;
    let eta_n = 2.0 * p.normal_damping_factor * (effective_mass * k_n).sqrt();
    let elastic = k_n * overlap;
    NormalForce { total: elastic + eta_n * normal_velocity, elastic, stiffness: k_n }
}
