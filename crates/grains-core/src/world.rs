//! The world: particles as structure-of-arrays, walls, and the per-material-pair contact table.

use crate::math::V3;
use crate::scene::{Material, Scene, Wall};
use std::f64::consts::PI;

/// Mass of a solid sphere, kg: m = 4/3 π r³ ρ (physics.md, "State of a particle").
pub fn sphere_mass(radius: f64, density: f64) -> f64 {
    4.0 / 3.0 * PI * radius * radius * radius * density
}

/// Moment of inertia of a solid sphere about its centre, kg·m²: I = 2/5 m r² (physics.md).
pub fn sphere_inertia(mass: f64, radius: f64) -> f64 {
    0.4 * mass * radius * radius
}

/// Effective mass of a pair, kg: m_i m_j / (m_i + m_j) (physics.md, "Normal force").
pub fn effective_mass(m_i: f64, m_j: f64) -> f64 {
    m_i * m_j / (m_i + m_j)
}

/// Effective radius of a pair, m: (1/r_i + 1/r_j)⁻¹ (physics.md, "Rolling resistance").
pub fn effective_radius(r_i: f64, r_j: f64) -> f64 {
    r_i * r_j / (r_i + r_j)
}

/// The damping factor β = −ln e / √(π² + ln² e), so that η = 2 β √(m_eff k) (physics.md, "Normal force").
pub fn damping_factor(restitution: f64) -> f64 {
    let l = restitution.ln();
    -l / (PI * PI + l * l).sqrt()
}

/// Damping coefficient η = −2 ln e √(m_eff k / (π² + ln² e)), N·s/m (physics.md, "Normal force").
pub fn damping_coefficient(restitution: f64, effective_mass: f64, stiffness: f64) -> f64 {
    2.0 * damping_factor(restitution) * (effective_mass * stiffness).sqrt()
}

/// Restitution of the no-tension linear spring–dashpot (force clamped at zero, contact ends when the
/// force vanishes) with damping ratio ζ = η/(2√(m_eff k)) (Schwager & Pöschel 2007, Granular Matter 9:465).
/// Analytic for ζ < 1; integrated (RK4, unit ω₀) for ζ ≥ 1.
pub fn no_tension_restitution(zeta: f64) -> f64 {
    if zeta <= 0.0 {
        return 1.0;
    }
    if zeta < 1.0 {
        let s = (1.0 - zeta * zeta).sqrt();
        // ω_d t at which k δ + η δ' = 0 during separation.
        let phi = PI - (2.0 * zeta * s).atan2(1.0 - 2.0 * zeta * zeta);
        return (-zeta * phi / s).exp() * (-phi.cos() + zeta / s * phi.sin());
    }
    // x'' = −x − 2ζx', x(0) = 0, x'(0) = 1; stop when x + 2ζx' ≤ 0.
    let f = |x: f64, v: f64| (v, -x - 2.0 * zeta * v);
    let (mut x, mut v, h) = (0.0f64, 1.0f64, 1e-4);
    for _ in 0..10_000_000 {
        let (k1x, k1v) = f(x, v);
        let (k2x, k2v) = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        let (k3x, k3v) = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        let (k4x, k4v) = f(x + h * k3x, v + h * k3v);
        let (nx, nv) =
            (x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v));
        let (g0, g1) = (x + 2.0 * zeta * v, nx + 2.0 * zeta * nv);
        if g1 <= 0.0 && nv < 0.0 {
            let w = g0 / (g0 - g1);
            return -(v + w * (nv - v));
        }
        x = nx;
        v = nv;
    }
    0.0
}

/// Damping factor β (= ζ) that makes the no-tension contact rebound with exactly `restitution`:
/// the inverse of [`no_tension_restitution`], by bisection.
pub fn no_tension_damping_factor(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while no_tension_restitution(hi) > restitution && hi < 1e3 {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if no_tension_restitution(mid) > restitution {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// How the normal damping is derived from the restitution coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalDamping {
    /// η_n chosen so the no-tension contact rebounds with exactly e ([`no_tension_damping_factor`]).
    Exact,
    /// physics.md's η_n = −2 ln e √(m_eff k_n/(π² + ln² e)); with the no-tension clamp the rebound
    /// is then above e (0.397 for e = 0.3, 0.902 for e = 0.9).
    Formula,
}

/// Contact parameters of one pair of materials. Different materials use the mean of their values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// Normal stiffness k_n, N/m.
    pub normal_stiffness: f64,
    /// Tangential stiffness k_t, N/m.
    pub tangential_stiffness: f64,
    /// Normal damping factor β_n (dimensionless): η_n = 2 β_n √(m_eff k_n).
    pub normal_damping_factor: f64,
    /// Tangential damping factor β_t = −ln e/√(π² + ln² e): η_t = 2 β_t √(m_eff k_t) (physics.md).
    pub tangential_damping_factor: f64,
    /// Sliding friction μ.
    pub sliding_friction: f64,
    /// Rolling friction μ_r.
    pub rolling_friction: f64,
}

impl PairParams {
    fn of(a: &Material, b: &Material, damping: NormalDamping) -> PairParams {
        let mean = |x: f64, y: f64| 0.5 * (x + y);
        let e = mean(a.restitution, b.restitution);
        PairParams {
            normal_damping_factor: match damping {
                NormalDamping::Exact => no_tension_damping_factor(e),
                NormalDamping::Formula => damping_factor(e),
            },
            tangential_damping_factor: damping_factor(e),
            normal_stiffness: mean(a.normal_stiffness, b.normal_stiffness),
            tangential_stiffness: mean(a.tangential_stiffness, b.tangential_stiffness),
            sliding_friction: mean(a.sliding_friction, b.sliding_friction),
            rolling_friction: mean(a.rolling_friction, b.rolling_friction),
        }
    }
}

/// Table of [`PairParams`] for every ordered pair of materials.
#[derive(Debug, Clone)]
pub struct PairTable {
    n: usize,
    params: Vec<PairParams>,
}

impl PairTable {
    /// Build the table for a material list.
    pub fn new(materials: &[Material], damping: NormalDamping) -> PairTable {
        let n = materials.len();
        let mut params = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                params.push(PairParams::of(a, b, damping));
            }
        }
        PairTable { n, params }
    }

    /// Parameters for materials `a` and `b`.
    #[inline(always)]
    pub fn get(&self, a: u32, b: u32) -> &PairParams {
        &self.params[a as usize * self.n + b as usize]
    }
}

/// Particle state, structure-of-arrays.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia, kg·m².
    pub inertia: Vec<f64>,
    /// 1 / mass, 1/kg.
    pub inv_mass: Vec<f64>,
    /// 1 / moment of inertia, 1/(kg·m²).
    pub inv_inertia: Vec<f64>,
    /// Material index.
    pub material: Vec<u32>,
    /// Centre position, m.
    pub position: Vec<V3>,
    /// Velocity, m/s.
    pub velocity: Vec<V3>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec<V3>,
    /// Orientation, unit quaternion `[w, x, y, z]` (body → world).
    pub orientation: Vec<[f64; 4]>,
    /// Accumulated rotation vector θ (θ += ω Δt), rad: the tutorial's `rx, ry, rz`.
    pub rotation: Vec<V3>,
    /// Contact force of the last force evaluation (gravity excluded), N.
    pub force: Vec<V3>,
    /// Contact torque of the last force evaluation, N·m.
    pub torque: Vec<V3>,
    /// Number of contacts at the last force evaluation.
    pub n_contacts: Vec<u32>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.radius.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }
}

/// Everything the time step needs: particles, walls and contact parameters.
#[derive(Debug, Clone)]
pub struct World {
    /// Particles.
    pub particles: Particles,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Material index of each wall.
    pub wall_material: Vec<u32>,
    /// Contact parameters.
    pub table: PairTable,
    /// Gravity, m/s².
    pub gravity: V3,
}

impl World {
    /// The world at the start of a scene.
    pub fn from_scene(scene: &Scene) -> World {
        let init = &scene.particles;
        let n = init.radius.len();
        let mut p = Particles {
            radius: init.radius.clone(),
            material: init.material.iter().map(|&m| m as u32).collect(),
            position: init.position.clone(),
            velocity: init.velocity.clone(),
            angular_velocity: init.angular_velocity.clone(),
            orientation: vec![[1.0, 0.0, 0.0, 0.0]; n],
            rotation: vec![[0.0; 3]; n],
            force: vec![[0.0; 3]; n],
            torque: vec![[0.0; 3]; n],
            n_contacts: vec![0; n],
            ..Default::default()
        };
        p.mass = (0..n).map(|i| sphere_mass(p.radius[i], scene.materials[init.material[i]].density)).collect();
        p.inertia = (0..n).map(|i| sphere_inertia(p.mass[i], p.radius[i])).collect();
        p.inv_mass = p.mass.iter().map(|m| 1.0 / m).collect();
        p.inv_inertia = p.inertia.iter().map(|i| 1.0 / i).collect();
        World {
            particles: p,
            walls: scene.walls.clone(),
            wall_material: scene.walls.iter().map(|w| w.material as u32).collect(),
            table: PairTable::new(&scene.materials, scene.normal_damping),
            gravity: scene.gravity,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tutorial_mass_inertia_and_damping_match_hand_values() {
        // Hand values for r = 0.01 m, ρ = 1000 kg/m³, k = 10000 N/m, e = 0.9:
        // m = 4/3 π 1e-6 · 1000 = 4.18879e-3 kg; I = 0.4 m r² = 1.67552e-7 kg·m²;
        // η = −2 ln 0.9 √(m k / (π² + ln² 0.9)) = 0.43387 (by hand).
        let m = sphere_mass(0.01, 1000.0);
        assert!((m - 4.188_790_2e-3).abs() < 1e-9);
        assert!((sphere_inertia(m, 0.01) - 1.675_516e-7).abs() < 1e-12);
        let eta = damping_coefficient(0.9, m, 1e4);
        let by_hand = -2.0 * 0.9f64.ln() * (m * 1e4 / (PI * PI + 0.9f64.ln().powi(2))).sqrt();
        assert!((eta - by_hand).abs() < 1e-15);
        assert!((eta - 0.43387).abs() < 1e-4, "eta = {eta}");
        assert_eq!(damping_coefficient(1.0, m, 1e4), 0.0);
        assert!((effective_mass(2.0, 2.0) - 1.0).abs() < 1e-15);
        assert!((effective_radius(0.01, 0.01) - 0.005).abs() < 1e-15);
    }

    #[test]
    fn no_tension_restitution_inverts_and_matches_the_undamped_and_formula_limits() {
        // ζ = 0 is elastic; the analytic and integrated branches agree near ζ = 1.
        assert_eq!(no_tension_restitution(0.0), 1.0);
        let below = no_tension_restitution(0.999_999);
        let above = no_tension_restitution(1.000_001);
        assert!((below - above).abs() < 1e-4, "{below} vs {above}");
        for e in [0.05, 0.3, 0.6, 0.9, 0.99] {
            let z = no_tension_damping_factor(e);
            assert!((no_tension_restitution(z) - e).abs() < 1e-9, "e = {e}");
            // Without the tensile end of the contact, more damping is needed for the same e.
            assert!(z > damping_factor(e), "e = {e}: {z} vs {}", damping_factor(e));
        }
    }
}
