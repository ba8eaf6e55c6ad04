//! The contact law's parts against independent expectations (physics.md, "More contact models"):
//! conservation laws, Hertz theory and Chung & Ooi (2011), the rigid-body closed form of an oblique
//! impact, EPSD at rest and on a slope, JKR and SJKR cohesion, fixed particles, `[[pair]]` tables.

mod common;
use common::{run, run_until, scene};
use grains_core::math::V3;
use grains_core::run::check_time_step;
use grains_core::sim::TimeStepLimits;
use grains_core::world::{effective_mass, sphere_mass};
use grains_core::Simulation;
use std::f64::consts::PI;

/// Linear momentum Σ m v (kg·m/s) and angular momentum about the origin Σ (m x × v + I ω) (kg·m²/s).
fn momenta(sim: &Simulation) -> (V3, V3) {
    let p = &sim.world.particles;
    let (mut lin, mut ang) = (V3::ZERO, V3::ZERO);
    for i in 0..p.len() {
        lin += p.velocity[i] * p.mass[i];
        ang += p.position[i].cross(p.velocity[i]) * p.mass[i] + p.angular_velocity[i] * p.inertia[i];
    }
    (lin, ang)
}

/// Two spheres of different size and density meeting obliquely with spin, no gravity: `law` is the
/// `[simulation]` lines that choose the contact law, `mat` the material lines besides the density.
fn oblique_pair(law: &str, mat: &str) -> Simulation {
    let text = format!(
        "[simulation]\ntime_step = 2e-7\nsteps = 1\n{law}\n\
         [[material]]\nname = \"a\"\ndensity = 2500\n{mat}\n\
         [[material]]\nname = \"b\"\ndensity = 4000\n{mat}\n\
         [[particle]]\nradius = 0.01\nposition = [0, 0, 0]\nvelocity = [1.0, 0.1, 0]\nangular_velocity = [10, -20, 50]\nmaterial = \"a\"\n\
         [[particle]]\nradius = 0.008\nposition = [0.013, 0.013, 0.003]\nvelocity = [-0.8, -0.1, 0.05]\nangular_velocity = [-30, 15, -40]\nmaterial = \"b\"\n"
    );
    Simulation::new(&scene(&text))
}

const LINEAR: &str = "normal_stiffness = 1e5\ntangential_stiffness = 8e4\nrestitution = 0.5\nsliding_friction = 0.3\nrolling_friction = 0.02";
const HERTZ: &str =
    "youngs_modulus = 1e8\npoisson_ratio = 0.3\nrestitution = 0.5\nsliding_friction = 0.3\nrolling_friction = 0.02";

#[test]
fn oblique_frictional_impact_with_spin_conserves_both_momenta() {
    // Expectation: Newton's third law and the arms a_i + a_j = |x_j − x_i| make both momenta exact
    // invariants; 1e-10 relative (issue 6), for every combination of parts.
    for (law, mat) in [
        ("", LINEAR),
        ("rolling = \"epsd\"", LINEAR),
        ("normal = \"hertz\"\ntangential = \"mindlin\"", HERTZ),
        (
            "normal = \"hertz\"\ntangential = \"mindlin\"\nrolling = \"epsd\"\ncohesion = \"jkr\"",
            &format!("{HERTZ}\nwork_of_adhesion = 0.5"),
        ),
        ("cohesion = \"sjkr\"\nnormal_tension = true", &format!("{LINEAR}\ncohesion_energy_density = 1e5")),
    ] {
        let mut sim = oblique_pair(law, mat);
        let (l0, a0) = momenta(&sim);
        let mut touched = 0u64;
        run(&mut sim, 20_000, |s| touched += (s.world.particles.n_contacts[0] > 0) as u64);
        let (l1, a1) = momenta(&sim);
        assert!(touched > 100, "{law}: the spheres touched for only {touched} steps");
        assert!((l1 - l0).length() <= 1e-10 * l0.length(), "{law}: momentum {l0} → {l1}");
        assert!((a1 - a0).length() <= 1e-10 * a0.length(), "{law}: angular momentum {a0} → {a1}");
        // The impact did something: the spins changed.
        assert!((sim.world.particles.angular_velocity[0] - V3::new(10.0, -20.0, 50.0)).length() > 1.0, "{law}");
    }
}

#[test]
fn a_sphere_spinning_about_the_floor_normal_keeps_its_spin_under_cdt_and_epsd() {
    // Expectation: spin about the contact normal is twisting, not rolling (physics.md): no torque acts on it.
    for rolling in ["cdt", "epsd"] {
        let text = format!(
            "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\nrolling = \"{rolling}\"\n\
             [[material]]\nname = \"m\"\ndensity = 1000\nnormal_stiffness = 1e4\nrestitution = 0.9\nsliding_friction = 0.3\nrolling_friction = 0.2\n\
             [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
             [[particle]]\nradius = 0.01\nposition = [0, 0.01, 0]\nangular_velocity = [0, 10, 0]\n"
        );
        let mut sim = Simulation::new(&scene(&text));
        run(&mut sim, 20_000, |_| {});
        let w = sim.world.particles.angular_velocity[0];
        assert!((w.y - 10.0).abs() < 1e-9 && w.x.abs() < 1e-9 && w.z.abs() < 1e-9, "{rolling}: ω = {w}");
    }
}

/// Two equal spheres meeting head-on at ±v (m/s) with Hertz's law and `extra` material lines.
fn hertz_head_on(e_mod: f64, nu: f64, rho: f64, r: f64, v: f64, e: f64, dt: f64) -> Simulation {
    let gap = 1e-6;
    let text = format!(
        "[simulation]\ntime_step = {dt:e}\nsteps = 1\nnormal = \"hertz\"\ntangential = \"mindlin\"\nrolling = \"none\"\n\
         [[material]]\nname = \"m\"\ndensity = {rho:e}\nyoungs_modulus = {e_mod:e}\npoisson_ratio = {nu}\nrestitution = {e}\nsliding_friction = 0\n\
         [[particle]]\nradius = {r:e}\nposition = [{:e}, 0, 0]\nvelocity = [{v:e}, 0, 0]\n\
         [[particle]]\nradius = {r:e}\nposition = [{:e}, 0, 0]\nvelocity = [{:e}, 0, 0]\n",
        -(r + gap),
        r + gap,
        -v
    );
    Simulation::new(&scene(&text))
}

/// Peak overlap (m), peak force (N), contact time (s) and rebound speed ratio of a head-on collision.
fn measure_impact(sim: &mut Simulation) -> (f64, f64, f64, f64) {
    let before = sim.world.particles.velocity[0].x - sim.world.particles.velocity[1].x;
    let (mut d_max, mut f_max, mut steps, mut after) = (0.0f64, 0.0f64, 0u64, None);
    let r = sim.world.particles.radius[0] + sim.world.particles.radius[1];
    run_until(sim, 10_000_000, |s| {
        let p = &s.world.particles;
        let overlap = r - (p.position[1] - p.position[0]).length();
        if p.n_contacts[0] > 0 {
            steps += 1;
            d_max = d_max.max(overlap);
            f_max = f_max.max(p.force[0].length());
        } else if steps > 0 {
            after = Some(p.velocity[0].x - p.velocity[1].x);
        }
        after.is_some()
    });
    (d_max, f_max, steps as f64 * sim.dt, -after.expect("the spheres separate") / before)
}

/// Hertz theory for a head-on elastic impact at approach speed `v` (m/s): δ_max (m), F_max (N), t_c (s)
/// (physics.md, "Hertz–Mindlin"; t_c = 2.868 (m*²/(R* E*² v))^{1/5}).
fn hertz_theory(m: f64, r: f64, e_star: f64, v: f64) -> (f64, f64, f64) {
    let d = (15.0 * m * v * v / (16.0 * e_star * r.sqrt())).powf(0.4);
    (d, 4.0 / 3.0 * e_star * r.sqrt() * d.powf(1.5), 2.868 * (m * m / (r * e_star * e_star * v)).powf(0.2))
}

#[test]
fn hertz_head_on_impact_matches_hertz_theory_for_chung_and_ooi_test_1() {
    // Chung & Ooi (2011) test 1: glass (E = 48 GPa, ν = 0.20, ρ = 2800) and limestone (E = 20 GPa,
    // ν = 0.25, ρ = 2500), r = 10 mm, each sphere at 10 m/s (approach speed 20 m/s); within 1 %.
    for (name, e_mod, nu, rho) in [("glass", 48e9, 0.20, 2800.0), ("limestone", 20e9, 0.25, 2500.0)] {
        let r = 0.01;
        let mut sim = hertz_head_on(e_mod, nu, rho, r, 10.0, 1.0, 2e-8);
        let (d, f, t, e) = measure_impact(&mut sim);
        let m = sphere_mass(r, rho);
        let e_star = e_mod / (2.0 * (1.0 - nu * nu));
        let (d0, f0, t0) = hertz_theory(effective_mass(m, m), 0.5 * r, e_star, 20.0);
        for (what, got, want) in [("δ_max", d, d0), ("F_max", f, f0), ("t_c", t, t0)] {
            assert!((got - want).abs() / want < 0.01, "{name}: {what} = {got:e}, Hertz {want:e}");
        }
        assert!((e - 1.0).abs() < 1e-3, "{name}: elastic rebound {e}");
        if name == "glass" {
            // The published figures (physics.md): δ_max ≈ 274 µm, F_max ≈ 10.7 kN, t_c ≈ 40.3 µs.
            assert!((d - 274e-6).abs() < 3e-6 && (f - 10.7e3).abs() < 110.0 && (t - 40.3e-6).abs() < 0.4e-6);
        }
    }
}

#[test]
fn hertz_sphere_on_a_rigid_plane_matches_hertz_theory_for_chung_and_ooi_test_2() {
    // Chung & Ooi (2011) test 2: a sphere of r = 0.1 m on a rigid plane (wall material E = ∞), aluminium
    // alloy (E = 70 GPa, ν = 0.33, ρ = 2699) and magnesium alloy (E = 40 GPa, ν = 0.35, ρ = 1800) at 0.2 m/s;
    // E* = E/(1−ν²), R* = r, m* = m; within 1 %.
    for (name, e_mod, nu, rho) in [("Al alloy", 70e9, 0.33, 2699.0), ("Mg alloy", 40e9, 0.35, 1800.0)] {
        let (r, v) = (0.1, 0.2);
        let text = format!(
            "[simulation]\ntime_step = 2e-8\nsteps = 1\nnormal = \"hertz\"\ntangential = \"mindlin\"\nrolling = \"none\"\n\
             [[material]]\nname = \"ball\"\ndensity = {rho}\nyoungs_modulus = {e_mod:e}\npoisson_ratio = {nu}\nrestitution = 1\nsliding_friction = 0\n\
             [[material]]\nname = \"rigid\"\ndensity = 1\nyoungs_modulus = inf\npoisson_ratio = 0.3\nrestitution = 1\nsliding_friction = 0\n\
             [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\nmaterial = \"rigid\"\n\
             [[particle]]\nradius = {r}\nposition = [0, {}, 0]\nvelocity = [0, {}, 0]\nmaterial = \"ball\"\n",
            r + 1e-7,
            -v
        );
        let mut sim = Simulation::new(&scene(&text));
        let (mut d_max, mut f_max, mut steps, mut after) = (0.0f64, 0.0f64, 0u64, None);
        run_until(&mut sim, 2_000_000, |s| {
            let p = &s.world.particles;
            if p.n_contacts[0] > 0 {
                steps += 1;
                d_max = d_max.max(r - p.position[0].y);
                f_max = f_max.max(p.force[0].length());
            } else if steps > 0 {
                after = Some(p.velocity[0].y);
            }
            after.is_some()
        });
        let (d0, f0, t0) = hertz_theory(sphere_mass(r, rho), r, e_mod / (1.0 - nu * nu), v);
        let t = steps as f64 * 2e-8;
        for (what, got, want) in [("δ_max", d_max, d0), ("F_max", f_max, f0), ("t_c", t, t0)] {
            assert!((got - want).abs() / want < 0.01, "{name}: {what} = {got:e}, Hertz {want:e}");
        }
        assert!((after.unwrap() / v - 1.0).abs() < 1e-3, "{name}: rebound {}", after.unwrap());
    }
}

#[test]
fn hertz_exact_damping_rebounds_with_e_at_every_speed() {
    // Expectation: e itself, within 0.5 %, for e ∈ {0.1 … 0.9} at 0.1, 1 and 10 m/s (issue 6).
    let (e_mod, nu, rho, r) = (48e9, 0.2, 2800.0, 0.01);
    let m = sphere_mass(r, rho);
    let e_star = e_mod / (2.0 * (1.0 - nu * nu));
    for v in [0.1, 1.0, 10.0] {
        // About 1000 steps per contact: t_c at approach speed 2v.
        let (_, _, t_c) = hertz_theory(effective_mass(m, m), 0.5 * r, e_star, 2.0 * v);
        for e in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let mut sim = hertz_head_on(e_mod, nu, rho, r, v, e, t_c / 1000.0);
            let (_, _, _, measured) = measure_impact(&mut sim);
            assert!((measured - e).abs() / e < 0.005, "v = {v} m/s, e = {e}: rebound {measured}");
        }
    }
}

#[test]
fn the_hertz_time_step_warning_comes_at_a_fifth_of_the_rayleigh_time() {
    // Δt_R = π r √(ρ/G)/(0.1631 ν + 0.8766), G = E/(2(1+ν)), written out here: glass, r = 10 mm.
    let (e_mod, nu, rho, r) = (48e9f64, 0.2f64, 2800.0f64, 0.01f64);
    let g = e_mod / (2.0 * (1.0 + nu));
    let rayleigh = PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766);
    for (dt, warns) in [(0.19 * rayleigh, false), (0.21 * rayleigh, true)] {
        let text = format!(
            "[simulation]\ntime_step = {dt:e}\nsteps = 1\nnormal = \"hertz\"\n\
             [[material]]\nname = \"m\"\ndensity = {rho}\nyoungs_modulus = {e_mod:e}\npoisson_ratio = {nu}\nrestitution = 0.5\nsliding_friction = 0\n\
             [[particle]]\nradius = {r}\nposition = [0, 0, 0]\n[[particle]]\nradius = {r}\nposition = [0.03, 0, 0]\n"
        );
        let sc = scene(&text);
        let lim = TimeStepLimits::of(&sc);
        assert!(
            (lim.recommended - 0.2 * rayleigh).abs() < 1e-12 * rayleigh,
            "{} vs {}",
            lim.recommended,
            0.2 * rayleigh
        );
        let mut warned = false;
        check_time_step(&sc, false, &mut |_| warned = true).expect("stable");
        assert_eq!(warned, warns, "Δt = {dt:e} s");
    }
}

#[test]
fn mindlin_oblique_impact_in_gross_sliding_matches_the_rigid_body_closed_form() {
    // Rigid-body impulse theory with Coulomb sliding throughout: v_t' = v_t − μ(1+e)v_n,
    // ω' = 5/2 μ(1+e) v_n / r (Maw, Barber & Fawcett 1976; issue 6), within 0.5 %.
    let (r, mu, e, v_n, v_t) = (0.01, 0.1, 0.5, 1.0, 2.0);
    let text = format!(
        "[simulation]\ntime_step = 1e-8\nsteps = 1\nnormal = \"hertz\"\ntangential = \"mindlin\"\nrolling = \"none\"\n\
         [[material]]\nname = \"glass\"\ndensity = 2500\nyoungs_modulus = 7e10\npoisson_ratio = 0.25\nrestitution = {e}\nsliding_friction = {mu}\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = {r}\nposition = [0, {}, 0]\nvelocity = [{v_t}, {}, 0]\n",
        r + 1e-7,
        -v_n
    );
    let mut sim = Simulation::new(&scene(&text));
    let mut touched = false;
    let mut after = None;
    run_until(&mut sim, 2_000_000, |s| {
        let p = &s.world.particles;
        touched |= p.n_contacts[0] > 0;
        if touched && p.n_contacts[0] == 0 {
            after = Some((p.velocity[0], p.angular_velocity[0]));
        }
        after.is_some()
    });
    let (v, w) = after.expect("the sphere leaves the wall");
    let vt_expected = v_t - mu * (1.0 + e) * v_n;
    let w_expected = -2.5 * mu * (1.0 + e) * v_n / r; // about −z for motion along +x on a floor
    assert!((v.x - vt_expected).abs() / vt_expected < 0.005, "v_t' = {} vs {vt_expected}", v.x);
    assert!((w.z - w_expected).abs() / w_expected.abs() < 0.005, "ω' = {} vs {w_expected}", w.z);
    assert!((v.y / v_n - e).abs() / e < 0.005, "normal restitution {}", v.y / v_n);
}

/// A sphere (tutorial material, EPSD rolling, μ_r = 0.2) on a floor whose gravity is tilted by `angle`
/// (rad) along x, started with velocity `v0` (m/s) along x, rolling without slip.
fn epsd_on_floor(angle: f64, v0: f64) -> Simulation {
    let r = 0.01;
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [{:e}, {:e}, 0]\nrolling = \"epsd\"\n\
         [[material]]\nname = \"m\"\ndensity = 1000\nnormal_stiffness = 1e4\nrestitution = 0.9\nsliding_friction = 0.5\nrolling_friction = 0.2\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = {r}\nposition = [0, {r}, 0]\nvelocity = [{v0}, 0, 0]\nangular_velocity = [0, 0, {}]\n",
        9.81 * angle.sin(),
        -9.81 * angle.cos(),
        -v0 / r
    );
    Simulation::new(&scene(&text))
}

#[test]
fn epsd_stops_a_rolling_sphere_without_chatter() {
    // Expectation: at rest means |ω| < 1e-6 rad/s, reached and then kept (issue 6); CDT-style chatter
    // would flip ω's sign every step at ~M_max Δt/I.
    let mut sim = epsd_on_floor(0.0, 0.1);
    let mut last_moving = 0u64;
    run(&mut sim, 100_000, |s| {
        if s.world.particles.angular_velocity[0].length() >= 1e-6 {
            last_moving = s.step;
        }
    });
    // At rest from 0.8 s at the latest, and every step after it (the run ends at 1 s).
    assert!(last_moving < 80_000, "still turning at step {last_moving}");
    // It rolled before it stopped: a CDT-like deceleration 5/7 μ_r g gives v0²/(2a) = 3.6 mm.
    let x = sim.world.particles.position[0].x;
    let expected = 0.1f64.powi(2) / (2.0 * 5.0 / 7.0 * 0.2 * 9.81);
    assert!((x - expected).abs() / expected < 0.1, "rolled {x} m, expected about {expected} m");
}

#[test]
fn epsd_holds_a_sphere_below_the_critical_slope_and_rolls_above_it() {
    // Static balance: rolling resistance μ_r R |F_n| holds the sphere while tan θ < μ_r (physics.md);
    // above it the sphere rolls away (checked at tan θ = μ_r ∓ 0.05).
    for (tan, holds) in [(0.15f64, true), (0.25f64, false)] {
        let mut sim = epsd_on_floor(tan.atan(), 0.0);
        run(&mut sim, 50_000, |_| {});
        let x = sim.world.particles.position[0].x;
        let v = sim.world.particles.velocity[0].length();
        if holds {
            assert!(x.abs() < 1e-4 && v < 1e-5, "tan θ = {tan}: moved {x} m, v = {v} m/s");
        } else {
            // Rolling down with a ≈ 5/7 g (sin θ − μ_r cos θ) over 0.5 s: well beyond a centimetre.
            assert!(x > 0.01 && v > 0.05, "tan θ = {tan}: moved only {x} m, v = {v} m/s");
        }
    }
}

/// Two fixed spheres (they move only with their given velocities) with JKR cohesion: sphere 1 starts
/// overlapping sphere 0 by `overlap` and moves away at `speed` (m/s).
fn jkr_pull(w: f64, overlap: f64, speed: f64) -> Simulation {
    let r = 0.01;
    let text = format!(
        "[simulation]\ntime_step = 1e-6\nsteps = 1\nnormal = \"hertz\"\ncohesion = \"jkr\"\nrolling = \"none\"\n\
         [[material]]\nname = \"m\"\ndensity = 1000\nyoungs_modulus = 1e8\npoisson_ratio = 0.3\nrestitution = 0.5\nsliding_friction = 0.3\nwork_of_adhesion = {w}\nfixed = true\n\
         [[particle]]\nradius = {r}\nposition = [0, 0, 0]\n\
         [[particle]]\nradius = {r}\nposition = [{:e}, 0, 0]\nvelocity = [{speed:e}, 0, 0]\n",
        2.0 * r - overlap
    );
    Simulation::new(&scene(&text))
}

#[test]
fn jkr_pull_off_force_and_break_overlap_match_the_theory() {
    // JKR (1971): the most tensile force on the way out is 3/2 π w R*, and the contact breaks at
    // δ_c = −(3/4)(π² w² R*/E*²)^{1/3}, written out here; within 1 %.
    let (w, r_star, e_mod, nu) = (0.1, 0.005, 1e8, 0.3);
    let e_star = e_mod / (2.0 * (1.0 - nu * nu));
    let pull_off = 1.5 * PI * w * r_star;
    let delta_c = -0.75 * (PI * PI * w * w * r_star / (e_star * e_star)).cbrt();
    let mut sim = jkr_pull(w, 1e-6, 1e-4);
    let (mut most_tensile, mut last_overlap, mut broke_at) = (0.0f64, f64::NAN, None);
    run(&mut sim, 40_000, |s| {
        let p = &s.world.particles;
        let overlap = 0.02 - (p.position[1] - p.position[0]).length();
        if p.n_contacts[0] > 0 {
            // Sphere 1 is to the +x side: a pull on sphere 0 is +x.
            most_tensile = most_tensile.max(p.force[0].x);
            last_overlap = overlap;
        } else if broke_at.is_none() {
            broke_at = Some(overlap);
        }
    });
    assert!((most_tensile - pull_off).abs() / pull_off < 0.01, "pull-off {most_tensile} N vs {pull_off} N");
    let broke = broke_at.expect("the contact breaks");
    // The bond holds at the last contact step (above δ_c) and has broken one step (1e-10 m) below.
    assert!(
        last_overlap >= delta_c && broke < delta_c,
        "held to {last_overlap:e} m, broke at {broke:e} m, δ_c = {delta_c:e} m"
    );
    assert!((last_overlap - delta_c).abs() / delta_c.abs() < 0.01);
    // Approaching again from apart: no force until the surfaces touch (hysteresis).
    let mut sim = jkr_pull(w, -1e-7, 0.0);
    run(&mut sim, 10, |_| {});
    assert_eq!(sim.world.particles.n_contacts[0], 0, "a JKR contact formed before touching");
}

#[test]
fn sjkr_force_is_k_c_times_the_contact_area() {
    // At overlap δ the attraction is k_c π a², a the radius of the circle where the spheres' surfaces meet:
    // a² = r_i² − x², x = (d² + r_i² − r_j²)/(2d); the total normal force is k_n δ − k_c π a².
    let (r_i, r_j, k_n, k_c, overlap) = (0.01f64, 0.006f64, 1e4f64, 2e5f64, 1e-4f64);
    let d = r_i + r_j - overlap;
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 1\ncohesion = \"sjkr\"\nmax_initial_overlap = 0.05\n\
         [[material]]\nname = \"m\"\ndensity = 1000\nnormal_stiffness = {k_n}\nrestitution = 0.5\nsliding_friction = 0.3\ncohesion_energy_density = {k_c}\nfixed = true\n\
         [[wall]]\npoint = [0, {}, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = {r_i}\nposition = [0, 0, 0]\n\
         [[particle]]\nradius = {r_j}\nposition = [{d:e}, 0, 0]\n",
        -r_i + overlap
    );
    let mut sim = Simulation::new(&scene(&text));
    sim.compute_forces().unwrap();
    let x = (d * d + r_i * r_i - r_j * r_j) / (2.0 * d);
    let area = PI * (r_i * r_i - x * x);
    let f = sim.world.particles.force[1];
    assert!(
        (f.x - (k_n * overlap - k_c * area)).abs() < 1e-9 * k_n * overlap,
        "pair: {f} vs {}",
        k_n * overlap - k_c * area
    );
    // On the wall the circle has radius² = 2 r δ − δ² (a plane section of the sphere).
    let wall_area = PI * (2.0 * r_i * overlap - overlap * overlap);
    let f0 = sim.world.particles.force[0];
    let expected_y = k_n * overlap - k_c * wall_area;
    assert!((f0.y - expected_y).abs() < 1e-9 * k_n * overlap, "wall: {} vs {expected_y}", f0.y);
}

#[test]
fn a_fixed_particle_moves_only_with_its_given_velocity() {
    // A fixed sphere moving at 0.05 m/s along x, hit from above by a heavy falling sphere: its velocity
    // and spin stay as given (exactly) and its position is x0 + v t (to rounding).
    let text = "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n\
         [[material]]\nname = \"m\"\ndensity = 8000\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.5\nrolling_friction = 0.1\n\
         [[particle]]\nradius = 0.01\nposition = [0, 0, 0]\nvelocity = [0.05, 0, 0]\nangular_velocity = [0, 0, 3]\nfixed = true\n\
         [[particle]]\nradius = 0.01\nposition = [0.002, 0.0205, 0]\n";
    let mut sim = Simulation::new(&scene(text));
    let mut hits = 0u64;
    run(&mut sim, 20_000, |s| hits += (s.world.particles.n_contacts[0] > 0) as u64);
    let p = &sim.world.particles;
    assert!(hits > 100, "the falling sphere touched for {hits} steps");
    assert_eq!(p.velocity[0], V3::new(0.05, 0.0, 0.0));
    assert_eq!(p.angular_velocity[0], V3::new(0.0, 0.0, 3.0));
    assert!((p.position[0] - V3::new(0.05 * sim.time(), 0.0, 0.0)).length() < 1e-12, "{}", p.position[0]);
    // The same through `advance`, whose kick is fused with the next drift.
    sim.advance(5_000).unwrap();
    let p = &sim.world.particles;
    assert_eq!(p.velocity[0], V3::new(0.05, 0.0, 0.0));
    assert!((p.position[0] - V3::new(0.05 * sim.time(), 0.0, 0.0)).length() < 1e-12, "{}", p.position[0]);
}

#[test]
fn a_free_sphere_bouncing_on_a_fixed_one_with_e_1_keeps_its_energy() {
    // Elastic, frictionless: kinetic + potential energy of the free sphere stays m g h (0.1 %).
    let (r, h) = (0.01, 0.02);
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n\
         [[material]]\nname = \"m\"\ndensity = 1000\nnormal_stiffness = 1e4\nrestitution = 1\nsliding_friction = 0\n\
         [[particle]]\nradius = {r}\nposition = [0, 0, 0]\nfixed = true\n\
         [[particle]]\nradius = {r}\nposition = [0, {}, 0]\n",
        2.0 * r + h
    );
    let mut sim = Simulation::new(&scene(&text));
    let m = sim.world.particles.mass[1];
    let e0 = m * 9.81 * (2.0 * r + h);
    let (mut worst, mut bounces, mut was) = (0.0f64, 0, false);
    run(&mut sim, 100_000, |s| {
        let p = &s.world.particles;
        let touching = p.n_contacts[1] > 0;
        bounces += (was && !touching) as u32;
        was = touching;
        if !touching {
            let e = 0.5 * m * p.velocity[1].length_squared() + m * 9.81 * p.position[1].y;
            worst = worst.max((e - e0).abs() / e0);
        }
    });
    assert!(bounces >= 5, "{bounces} bounces");
    assert!(worst < 1e-3, "energy changed by {:.3} %", 100.0 * worst);
    assert_eq!(sim.world.particles.position[0], V3::ZERO);
}

#[test]
fn a_pair_table_sets_friction_and_restitution_between_two_materials() {
    // A sphere sliding on a floor reaches pure rolling at t₁ = 2 v₀/(7 μ g) (μ_r = 0, physics.md), with the
    // μ of the [[pair]] table (0.2), not the mean of the materials' (0.5 and 0.9).
    let v0 = 0.5;
    let text = "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n\
         [[material]]\nname = \"ball\"\ndensity = 1000\nnormal_stiffness = 1e4\nrestitution = 0.9\nsliding_friction = 0.5\n\
         [[material]]\nname = \"floor\"\ndensity = 1000\nnormal_stiffness = 1e4\nrestitution = 0.9\nsliding_friction = 0.9\n\
         [[pair]]\nmaterials = [\"floor\", \"ball\"]\nsliding_friction = 0.2\nrestitution = 0.3\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\nmaterial = \"floor\"\n\
         [[particle]]\nradius = 0.01\nposition = [0, 0.01, 0]\nvelocity = [0.5, 0, 0]\nmaterial = \"ball\"\n";
    let sc = scene(text);
    let mut sim = Simulation::new(&sc);
    let params = sim.world.table.get(0, 1);
    assert_eq!((params.sliding_friction, params.restitution), (0.2, 0.3));
    let mut onset = None;
    run(&mut sim, 20_000, |s| {
        let p = &s.world.particles;
        if onset.is_none() && s.step > 100 && p.velocity[0].x + p.angular_velocity[0].z * 0.01 <= 0.0 {
            onset = Some(s.time());
        }
    });
    let t1 = 2.0 * v0 / (7.0 * 0.2 * 9.81);
    let t = onset.expect("pure rolling starts");
    assert!((t - t1).abs() / t1 < 0.01, "pure rolling at {t} s, expected {t1} s");
    // 5/7 of v₀ remains (physics.md).
    assert!((sim.world.particles.velocity[0].x - 5.0 / 7.0 * v0).abs() < 0.01 * v0);
}

#[test]
fn the_step_0_evaluation_does_not_advance_the_tangential_spring() {
    // A sphere starting in contact with the floor, sliding slowly along x, sticking (μ = 1), no tangential
    // dashpot (e = 1): one step later its spring holds one increment v Δt, so F_x = −k_t v Δt (LIGGGHTS's
    // setup does not update history either); counting the step-0 evaluation too would give twice that.
    let (k_t, v, dt) = (8e3, 0.01, 1e-5);
    let text = format!(
        "[simulation]\ntime_step = {dt:e}\nsteps = 1\n\
         [[material]]\nname = \"m\"\ndensity = 1000\nnormal_stiffness = 1e4\ntangential_stiffness = {k_t:e}\nrestitution = 1\nsliding_friction = 1\n\
         [[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = 0.01\nposition = [0, 0.009999, 0]\nvelocity = [{v}, 0, 0]\n"
    );
    let mut sim = Simulation::new(&scene(&text));
    run(&mut sim, 1, |_| {});
    let f = sim.world.particles.force[0];
    let expected = -k_t * v * dt;
    assert!((f.x - expected).abs() < 1e-6 * expected.abs(), "F_x = {} N, expected {expected} N", f.x);
}
