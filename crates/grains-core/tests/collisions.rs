//! Classic DEM checks (physics.md, "Analytic results"): restitution, contact duration, energy,
//! bounce height, a resting stack.

mod common;
use common::{material, run, scene};
use grains_core::world::{damping_factor, effective_mass, sphere_mass};
use grains_core::Simulation;
use std::f64::consts::PI;

const R: f64 = 0.01;
const RHO: f64 = 1000.0;
const K: f64 = 1e4;

/// Two equal spheres meeting head-on at ±v along x, no gravity, no friction.
fn binary(e: f64, extra: &str) -> Simulation {
    let text = format!(
        "[simulation]\ntime_step = 1e-6\nsteps = 1\n{extra}\n{}\n\
         [[particle]]\nradius = {R}\nposition = [-0.0105, 0, 0]\nvelocity = [0.1, 0, 0]\n\
         [[particle]]\nradius = {R}\nposition = [0.0105, 0, 0]\nvelocity = [-0.1, 0, 0]\n",
        material(RHO, K, e, 0.0, 0.0)
    );
    Simulation::new(&scene(&text))
}

/// Relative velocity after / before, and the number of steps with a non-zero contact force.
fn collide(sim: &mut Simulation) -> (f64, u64) {
    let before = sim.world.particles.velocity[1][0] - sim.world.particles.velocity[0][0];
    let mut force_steps = 0;
    let mut touched = false;
    let mut after = 0.0;
    run(sim, 200_000, |s| {
        let p = &s.world.particles;
        if p.force[0][0] != 0.0 {
            force_steps += 1;
            touched = true;
        }
        if touched && p.n_contacts[0] == 0 && after == 0.0 {
            after = p.velocity[1][0] - p.velocity[0][0];
        }
    });
    (-after / before, force_steps)
}

#[test]
fn head_on_restitution_equals_e() {
    for e in [0.3, 0.6, 0.9, 1.0] {
        let (measured, _) = collide(&mut binary(e, ""));
        assert!((measured - e).abs() / e < 0.005, "e = {e}: measured {measured}");
    }
}

#[test]
fn formula_damping_rebounds_as_the_no_tension_theory_predicts() {
    // With physics.md's η_n and no tensile force the rebound follows Schwager & Pöschel (2007):
    // e' = exp(−ζφ/s)(−cos φ + ζ/s sin φ), s = √(1−ζ²), φ = π − atan2(2ζs, 1−2ζ²), written out here.
    for e in [0.3f64, 0.9] {
        let z = damping_factor(e);
        let s = (1.0 - z * z).sqrt();
        let phi = PI - (2.0 * z * s).atan2(1.0 - 2.0 * z * z);
        let expected = (-z * phi / s).exp() * (-phi.cos() + z / s * phi.sin());
        let (measured, _) = collide(&mut binary(e, "normal_damping = \"formula\""));
        assert!((measured - expected).abs() / expected < 0.005, "e = {e}: {measured} vs {expected}");
    }
}

#[test]
fn contact_duration_matches_the_damped_oscillator() {
    let m_eff = effective_mass(sphere_mass(R, RHO), sphere_mass(R, RHO));
    let omega0 = (K / m_eff).sqrt();
    // Elastic: π/√(k/m_eff) (physics.md).
    let (_, steps) = collide(&mut binary(1.0, ""));
    let expected = PI / omega0;
    let t = steps as f64 * 1e-6;
    assert!((t - expected).abs() / expected < 0.01, "e = 1: {t} s vs {expected} s");
    // Damped (formula η): π/√(k/m_eff − (η/2m_eff)²) until the force would turn tensile at ω_d t = φ.
    let z = damping_factor(0.9);
    let eta = 2.0 * z * (m_eff * K).sqrt();
    let omega_d = (K / m_eff - (eta / (2.0 * m_eff)).powi(2)).sqrt();
    let s = (1.0 - z * z).sqrt();
    let phi = PI - (2.0 * z * s).atan2(1.0 - 2.0 * z * z);
    let (_, steps) = collide(&mut binary(0.9, "normal_damping = \"formula\""));
    let t = steps as f64 * 1e-6;
    assert!((t - phi / omega_d).abs() / (phi / omega_d) < 0.01, "e = 0.9: {t} s vs {} s", phi / omega_d);
}

/// A sphere dropped from height `h` (centre at r + h) on the floor.
fn drop(e: f64, h: f64, steps: u64) -> (Simulation, u64) {
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = {steps}\ngravity = [0, -9.81, 0]\n{}\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = {R}\nposition = [0, {}, 0]\n",
        material(RHO, K, e, 0.0, 0.0),
        R + h
    );
    (Simulation::new(&scene(&text)), steps)
}

#[test]
fn particle_on_a_wall_rebounds_with_e() {
    for e in [0.3, 0.6, 0.9, 1.0] {
        let (mut sim, _) = drop(e, 0.0, 1);
        sim.world.gravity = grains_core::math::V3::ZERO;
        sim.dt = 1e-6; // resolve the contact as finely as the binary test does
        sim.world.particles.position[0][1] = R + 1e-4;
        sim.world.particles.velocity[0][1] = -0.2;
        let mut touched = false;
        let mut after = 0.0;
        run(&mut sim, 20_000, |s| {
            let p = &s.world.particles;
            touched |= p.n_contacts[0] > 0;
            if touched && p.n_contacts[0] == 0 && after == 0.0 {
                after = p.velocity[0][1];
            }
        });
        let measured = after / 0.2;
        assert!((measured - e).abs() / e < 0.005, "e = {e}: {measured}");
    }
}

#[test]
fn bounce_height_is_e_squared_of_the_drop() {
    let h = 0.02;
    let e = 0.9;
    let (mut sim, steps) = drop(e, h, 200_000);
    let mut touched = false;
    let mut apex: f64 = 0.0;
    let mut done = false;
    run(&mut sim, steps, |s| {
        let p = &s.world.particles;
        if done {
            return;
        }
        touched |= p.n_contacts[0] > 0;
        if touched && p.n_contacts[0] == 0 {
            apex = apex.max(p.position[0][1] - R);
            if p.velocity[0][1] < 0.0 {
                done = true;
            }
        }
    });
    let expected = e * e * h;
    assert!((apex - expected).abs() / expected < 0.01, "apex {apex} m vs e² h = {expected} m");
}

#[test]
fn energy_is_conserved_over_many_elastic_bounces() {
    // e = 1, μ = 0: kinetic + potential energy between bounces stays that of the drop (within 0.1 %).
    let h = 0.02;
    let (mut sim, steps) = drop(1.0, h, 400_000);
    let m = sphere_mass(R, RHO);
    let e0 = m * 9.81 * (R + h);
    let mut worst = 0.0f64;
    let mut bounces = 0;
    let mut was_touching = false;
    run(&mut sim, steps, |s| {
        let p = &s.world.particles;
        let touching = p.n_contacts[0] > 0;
        if was_touching && !touching {
            bounces += 1;
        }
        was_touching = touching;
        if !touching {
            let v = p.velocity[0];
            let energy = 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + m * 9.81 * p.position[0][1];
            worst = worst.max((energy - e0).abs() / e0);
        }
    });
    assert!(bounces >= 30, "only {bounces} bounces");
    assert!(worst < 1e-3, "energy drifted by {:.3} %", 100.0 * worst);
}

#[test]
fn a_ball_resting_on_a_ball_on_the_floor_stays_put() {
    // Equilibrium: the floor carries 2 m g, the upper contact m g.
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n{}\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = {R}\nposition = [0, {R}, 0]\n\
         [[particle]]\nradius = {R}\nposition = [0, {}, 0]\n",
        material(RHO, K, 0.5, 0.5, 0.1),
        3.0 * R
    );
    let mut sim = Simulation::new(&scene(&text));
    run(&mut sim, 50_000, |_| {});
    let p = &sim.world.particles;
    let m = sphere_mass(R, RHO);
    let y0 = R - 2.0 * m * 9.81 / K;
    let y1 = y0 + 2.0 * R - m * 9.81 / K;
    assert!((p.position[0][1] - y0).abs() < 1e-8, "lower ball at {} vs {y0}", p.position[0][1]);
    assert!((p.position[1][1] - y1).abs() < 1e-8, "upper ball at {} vs {y1}", p.position[1][1]);
    for i in 0..2 {
        assert!(p.position[i][0].abs() < 1e-12 && p.position[i][2].abs() < 1e-12, "ball {i} moved sideways");
        let v = p.velocity[i];
        assert!((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() < 1e-6, "ball {i} still moving: {v:?}");
    }
}
