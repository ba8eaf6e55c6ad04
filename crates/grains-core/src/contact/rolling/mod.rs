//! Rolling resistance models (physics.md, "Rolling resistance" and "Rolling: EPSD"; Ai, Chen, Rotter &
//! Ooi 2011). Both act on the rolling part of the relative rotation only: spin about the contact normal
//! (twisting) is left alone.

pub mod cdt;
pub mod epsd;

use crate::math::V3;

/// The rolling part ω_roll = ω_rel − (ω_rel·n) n of the relative rotation `relative_angular_velocity`
/// (rad/s) at a contact of unit normal `n`.
#[inline(always)]
pub fn rolling_part(relative_angular_velocity: V3, n: V3) -> V3 {
    relative_angular_velocity - n * relative_angular_velocity.dot(n)
}
