//! Contact laws, composed in a fixed order: geometry → normal → tangential → rolling.
//! One file per part; [`resolve`] is the only place that lists them.

pub mod normal;
pub mod rolling;
pub mod tangential;

use crate::math::{add, dot, scale, sub, V3};
use crate::scene::{RollingModel, TangentialModel};
use crate::world::PairParams;

/// The models a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Models {
    /// Tangential spring behaviour when sliding.
    pub tangential: TangentialModel,
    /// Rolling resistance model.
    pub rolling: RollingModel,
}

/// Geometry and kinematics of one contact, seen from particle i.
#[derive(Debug, Clone, Copy)]
pub struct ContactInput<'a> {
    /// Unit normal from i's centre towards the partner.
    pub normal: V3,
    /// Overlap δ_n, m (> 0).
    pub overlap: f64,
    /// Relative velocity of i's surface point w.r.t. the partner's, m/s (physics.md, "Contact geometry").
    pub relative_velocity: V3,
    /// Relative angular velocity ω_i − ω_j, rad/s.
    pub relative_angular_velocity: V3,
    /// Effective mass, kg.
    pub effective_mass: f64,
    /// Effective radius, m.
    pub effective_radius: f64,
    /// Effective moment of inertia (1/I_i + 1/I_j)⁻¹, kg·m².
    pub effective_inertia: f64,
    /// Material pair parameters.
    pub params: &'a PairParams,
}

/// Forces of one contact on particle i (the partner gets the opposite force).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOutput {
    /// Total contact force on i (normal + tangential), N.
    pub force: V3,
    /// Tangential force on i, N (its torque about i is r_i n × F_t).
    pub tangential: V3,
    /// Rolling resistance torque on i, N·m.
    pub rolling_torque: V3,
    /// Magnitude of the normal force, N.
    pub normal_force: f64,
}

/// Resolve one contact: normal spring–dashpot, tangential spring with history `spring` (m), rolling torque.
#[inline(always)]
pub fn resolve(c: &ContactInput, spring: &mut V3, dt: f64, models: Models) -> ContactOutput {
    let p = c.params;
    let n = c.normal;
    // v_r·n > 0 means approaching, since n points from i to the partner.
    let vn = dot(c.relative_velocity, n);
    let k_n = p.normal_stiffness;
    let eta_n = 2.0 * p.normal_damping_factor * (c.effective_mass * k_n).sqrt();
    let fn_mag = normal::normal_force(c.overlap, vn, k_n, eta_n);
    let v_t = sub(c.relative_velocity, scale(n, vn));
    let k_t = p.tangential_stiffness;
    let eta_t = 2.0 * p.tangential_damping_factor * (c.effective_mass * k_t).sqrt();
    let law = tangential::TangentialLaw {
        stiffness: k_t,
        damping: eta_t,
        limit: p.sliding_friction * fn_mag,
        model: models.tangential,
    };
    let f_t = tangential::tangential_force(spring, n, v_t, dt, law);
    let rolling_torque = match models.rolling {
        RollingModel::Cdt => rolling::cdt_torque(
            c.relative_angular_velocity,
            p.rolling_friction,
            c.effective_radius,
            fn_mag,
            c.effective_inertia,
            dt,
        ),
        RollingModel::None => [0.0; 3],
    };
    ContactOutput { force: add(scale(n, -fn_mag), f_t), tangential: f_t, rolling_torque, normal_force: fn_mag }
}
