//! Periodic boundaries: momentum of a colliding gas is conserved (Newton's third law holds across the
//! boundary), and a contact that crosses the boundary keeps its history (the same forces as far from it).

mod common;
use common::{run, scene};
use grains_core::math::V3;
use grains_core::Simulation;

fn momentum(sim: &Simulation) -> (V3, f64) {
    let p = &sim.world.particles;
    let mut total = V3::ZERO;
    let mut scale = 0.0;
    for i in 0..p.len() {
        total += p.velocity[i] * p.mass[i];
        scale += p.velocity[i].length() * p.mass[i];
    }
    (total, scale)
}

#[test]
fn a_colliding_gas_in_a_periodic_box_conserves_momentum() {
    // Expectation: pair forces are equal and opposite, across the boundary too: Σ m v stays at its
    // start value to rounding (1e-12 of Σ m |v|), while the particles wrap and collide many times.
    let text = "[simulation]\ntime_step = 1e-5\nsteps = 1\nperiodic = [\"x\", \"y\", \"z\"]\n\
        domain_min = [0, 0, 0]\ndomain_max = [0.03, 0.03, 0.03]\n\
        [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e3\ntangential_stiffness = 1e3\n\
        restitution = 0.8\nsliding_friction = 0.4\nrolling_friction = 0.05\n\
        [[lattice]]\nmin = [0, 0, 0]\nmax = [0.03, 0.03, 0.03]\nspacing = 0.003\nradius = 1e-3\nrandom_velocity = 0.5\nseed = 4\n";
    let mut sim = Simulation::new(&scene(text));
    let (p0, scale) = momentum(&sim);
    let mut crossings = 0u64;
    let mut contacts = 0u64;
    let mut last: Vec<V3> = sim.world.particles.position.clone();
    run(&mut sim, 20_000, |s| {
        let p = &s.world.particles;
        for (x, y) in p.position.iter().zip(&last) {
            crossings += ((*x - *y).abs().max_element() > 0.01) as u64;
        }
        contacts += p.n_contacts.iter().map(|&c| c as u64).sum::<u64>();
        last.clone_from(&p.position);
    });
    let (p1, _) = momentum(&sim);
    assert!(crossings > 100, "only {crossings} boundary crossings");
    assert!(contacts > 1000, "only {contacts} contacts");
    assert!((p1 - p0).length() < 1e-12 * scale, "momentum {p0} → {p1} (scale {scale})");
    // Every particle is inside the box after the last build's wrap, give or take half a skin.
    for x in &sim.world.particles.position {
        assert!(x.min_element() > -3e-4 && x.max_element() < 0.03 + 3e-4, "{x}");
    }
}

#[test]
fn a_contact_crossing_the_periodic_boundary_keeps_its_spring() {
    // Expectation: two fixed spheres pressed together and sliding past each other feel the same force
    // at every step whether or not their contact crosses the boundary (1e-9 relative): the history
    // carries across; a reset spring at the crossing would show as a jump.
    let go = |periodic: bool| {
        let head = if periodic {
            "periodic = [\"x\"]\ndomain_min = [0, -0.1, -0.1]\ndomain_max = [0.05, 0.1, 0.1]\n"
        } else {
            ""
        };
        let text = format!(
            "[simulation]\ntime_step = 1e-5\nsteps = 1\nmax_initial_overlap = 0.1\n{head}\
             [[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e3\ntangential_stiffness = 1e3\n\
             restitution = 0.8\nsliding_friction = 0.9\nrolling_friction = 0.0\n\
             [[particle]]\nradius = 2e-3\nposition = [0.040, 0, 0]\nvelocity = [0.5, 0, 0.002]\nfixed = true\n\
             [[particle]]\nradius = 2e-3\nposition = [0.0439, 0, 0]\nvelocity = [0.5, 0, 0]\nfixed = true\n"
        );
        let mut sim = Simulation::new(&scene(&text));
        let mut forces = Vec::new();
        run(&mut sim, 4000, |s| {
            assert_eq!(s.world.particles.n_contacts[0], 1, "step {}", s.step);
            forces.push(s.world.particles.force[0]);
        });
        forces
    };
    let (a, b) = (go(false), go(true));
    // It crossed x = 0.05 (0.5 m/s × 0.04 s = 2 cm from x = 0.04): the spring grew all the way.
    assert!(a.last().unwrap().z.abs() > 10.0 * a[10].z.abs());
    for (k, (fa, fb)) in a.iter().zip(&b).enumerate() {
        assert!((*fa - *fb).length() <= 1e-9 * fa.length(), "step {k}: periodic {fb} vs open {fa}");
    }
}
