//! Hertz normal force: F_n = 4/3 E* √R* δ^{3/2} − 2 √(5/6) β √(S_n m*) v_n, S_n = 2 E* √(R* δ)
//! (physics.md, "Hertz–Mindlin"; Hertz 1882, damping of Tsuji et al. 1992 as LIGGGHTS writes it).

use super::NormalForce;
use crate::contact::tangential::mindlin::dashpot;
use crate::world::PairParams;

/// Normal force at overlap `overlap` δ (m, > 0), approach speed `normal_velocity` v_n (m/s, positive when
/// approaching), effective mass (kg) and radius R* (m). The pair's damping factor β̃ = −β ≥ 0 is the
/// formula's or the exact one ([`super::super::normal::hertz_damping`]).
#[inline(always)]
pub fn force(
    overlap: f64,
    normal_velocity: f64,
    effective_mass: f64,
    effective_radius: f64,
    p: &PairParams,
) -> NormalForce {
    let s_n = 2.0 * p.e_star * (effective_radius * overlap).sqrt();
    // 4/3 E* √R* δ^{3/2} = 2/3 S_n δ.
    let elastic = 2.0 / 3.0 * s_n * overlap;
    let eta_n = dashpot(p.normal_damping_factor, s_n, effective_mass);
    NormalForce { total: elastic + eta_n * normal_velocity, elastic, stiffness: s_n }
}
