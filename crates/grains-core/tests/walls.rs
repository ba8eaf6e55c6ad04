//! Walls of any shape against independent expectations: a resting sphere feels m g (statics), a
//! bounce on an STL floor equals the bounce on a plane (the mesh is flat), a sphere in a slowly turning
//! drum climbs to tan θ = μ_r (CDT balance), a moving plate carries a sphere to 2/7 of its speed
//! (impulse balance of a sphere on a belt), and a settled bed weighs on its floor.

mod common;
use common::run;
use grains_core::math::V3;
use grains_core::world::sphere_mass;
use grains_core::Simulation;
use std::path::Path;

const G: f64 = 9.81;

fn mat(e: f64, mu: f64, mu_r: f64) -> String {
    format!(
        "[[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e4\ntangential_stiffness = 1e4\n\
         restitution = {e}\nsliding_friction = {mu}\nrolling_friction = {mu_r}\n"
    )
}

/// A scene with gravity −y, time step 1e-5 s, one material and the given walls and particles.
fn build(dir: &Path, e: f64, mu: f64, mu_r: f64, rest: &str) -> Simulation {
    let text =
        format!("[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n{}\n{rest}", mat(e, mu, mu_r));
    let s = grains_core::Scene::parse_in(&text, "<test>", dir).unwrap_or_else(|e| panic!("{e}"));
    Simulation::new(&s)
}

/// An ASCII STL of the square [−0.1, 0.1]² in the plane y = 0, split into 4 × 4 squares of two
/// triangles each (normals +y): interior vertices at multiples of 0.05 m, diagonals from (x0, z0).
fn write_floor_stl(path: &Path) {
    let mut s = String::from("solid floor\n");
    let h = 0.05;
    for a in 0..4 {
        for b in 0..4 {
            let (x0, z0) = (-0.1 + a as f64 * h, -0.1 + b as f64 * h);
            let (x1, z1) = (x0 + h, z0 + h);
            for t in [[(x0, z0), (x0, z1), (x1, z1)], [(x0, z0), (x1, z1), (x1, z0)]] {
                s.push_str("facet normal 0 1 0\nouter loop\n");
                for (x, z) in t {
                    s.push_str(&format!("vertex {x:e} 0 {z:e}\n"));
                }
                s.push_str("endloop\nendfacet\n");
            }
        }
    }
    s.push_str("endsolid floor\n");
    std::fs::write(path, s).unwrap();
}

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("grains-walls-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Let a sphere come to rest and return the contact force on it (N) and on the wall (N).
fn rest_force(sim: &mut Simulation, steps: u64) -> (V3, V3) {
    run(sim, steps, |_| {});
    (sim.world.particles.force[0], sim.wall_loads()[0][0])
}

#[test]
fn a_sphere_at_rest_on_a_cylinder_a_cone_and_an_stl_floor_feels_its_weight() {
    // Expectation: statics, the contact force balances gravity, F = m g, within 0.1 %.
    let dir = tempdir("rest");
    write_floor_stl(&dir.join("floor.stl"));
    let r = 0.005;
    let w = sphere_mass(r, 2500.0) * G;
    let cases = [
        // Inside the bottom of a horizontal cylinder (axis z).
        (
            "[[wall]]\nshape = \"cylinder\"\ncenter = [0, 0, 0]\naxis = [0, 0, 1]\nradius = 0.05\nlength = 0.1\n"
                .to_string(),
            format!("[0, {}, 0]", -0.05 + r - 1e-5),
        ),
        // On the outside slope of an upright cone (apex up, slope atan(0.02/0.2) = 5.7°), held by friction
        // and rolling resistance.
        (
            "[[wall]]\nshape = \"cone\"\ncenter = [0, 0.01, 0]\nradius_bottom = 0.2\nradius_top = 0\nlength = 0.02\n"
                .to_string(),
            {
                // The slope's outward normal (sin α, cos α) in the (ρ, y) plane, α = atan(0.1).
                let a = 0.1f64.atan();
                // The surface passes ρ = 0.1 m at y = 0.02 (1 − 0.1/0.2) = 0.01 m.
                let (rho, y) = (0.1 + (r - 1e-5) * a.sin(), 0.01 + (r - 1e-5) * a.cos());
                format!("[{rho}, {y}, 0]")
            },
        ),
        // On an STL floor, above a triangle's interior.
        ("[[wall]]\nshape = \"mesh\"\nfile = \"floor.stl\"\n".to_string(), format!("[0.013, {}, 0.031]", r - 1e-5)),
    ];
    for (wall, pos) in cases {
        let mut sim = build(&dir, 0.3, 0.8, 0.3, &format!("{wall}[[particle]]\nradius = {r}\nposition = {pos}\n"));
        let (f, on_wall) = rest_force(&mut sim, 60_000);
        let v = sim.world.particles.velocity[0].length();
        assert!(v < 1e-4, "{wall}: still moving at {v} m/s");
        assert!((f - V3::new(0.0, w, 0.0)).length() < 1e-3 * w, "{wall}: contact force {f} vs m g = {w} N");
        assert!((on_wall + f).length() < 1e-12 * w, "{wall}: the wall feels {on_wall}, the particle {f}");
    }
}

/// Drop a sphere from 5 mm above the floor and return its velocity after the bounce (m/s).
fn rebound(dir: &Path, wall: &str, at: [f64; 2]) -> V3 {
    let r = 0.005;
    let mut sim = build(
        dir,
        0.7,
        0.3,
        0.0,
        &format!(
            "{wall}[[particle]]\nradius = {r}\nposition = [{}, 0.01, {}]\nvelocity = [0.0, -0.5, 0.0]\n",
            at[0], at[1]
        ),
    );
    // Falling, contact, rebound: 3000 steps (30 ms), then in the air again.
    run(&mut sim, 3000, |_| {});
    assert_eq!(sim.world.particles.n_contacts[0], 0, "{wall}: still in contact");
    sim.world.particles.velocity[0]
}

#[test]
fn a_bounce_on_an_stl_floor_equals_the_bounce_on_a_plane_on_a_face_an_edge_and_a_vertex() {
    // Expectation: the mesh is the plane y = 0, so one contact with the same history gives the same
    // rebound as the plane, to rounding (1e-9 relative); two contacts at an edge would double it.
    let dir = tempdir("bounce");
    write_floor_stl(&dir.join("floor.stl"));
    let plane = "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n";
    let mesh = "[[wall]]\nshape = \"mesh\"\nfile = \"floor.stl\"\n";
    for (what, at) in
        [("face", [0.013, 0.031]), ("diagonal edge", [0.02, 0.02]), ("edge", [0.0, 0.02]), ("vertex", [0.0, 0.0])]
    {
        let a = rebound(&dir, plane, at);
        let b = rebound(&dir, mesh, at);
        assert!(a.y > 0.1, "the plane bounce rebounds at {a}");
        assert!((a - b).length() <= 1e-9 * a.length(), "{what}: mesh {b} vs plane {a}");
    }
}

#[test]
fn a_sphere_rolling_across_mesh_seams_keeps_its_speed() {
    // Expectation: the plane's rolling sphere (no rolling resistance, so it rolls on at constant speed);
    // crossing seams and vertices of the mesh must not change it (1e-9 relative).
    let dir = tempdir("roll");
    write_floor_stl(&dir.join("floor.stl"));
    let r = 0.005;
    let go = |wall: &str| {
        let mut sim = build(
            &dir,
            0.5,
            0.5,
            0.0,
            &format!(
                "{wall}[[particle]]\nradius = {r}\nposition = [-0.08, {}, -0.07]\nvelocity = [0.3, 0, 0.3]\nangular_velocity = [{}, 0, {}]\n",
                r - 9.81 * sphere_mass(r, 2500.0) / 1e4,
                0.3 / r,
                -0.3 / r
            ),
        );
        run(&mut sim, 40_000, |_| {});
        (sim.world.particles.position[0], sim.world.particles.velocity[0])
    };
    let (xa, va) = go("[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n");
    let (xb, vb) = go("[[wall]]\nshape = \"mesh\"\nfile = \"floor.stl\"\n");
    // It crossed x = 0 and z = 0 (seams) and the diagonal through the origin (a vertex).
    assert!(xa.x > 0.03 && xa.z > 0.03, "rolled to {xa}");
    assert!((va - vb).length() <= 1e-9 * va.length(), "mesh {vb} vs plane {va}");
    assert!((xa - xb).length() <= 1e-9, "mesh {xb} vs plane {xa}");
}

#[test]
fn a_sphere_in_a_slowly_turning_drum_climbs_to_the_angle_where_rolling_resistance_fails() {
    // Expectation: at rest in a turning drum the sphere spins against the wall; CDT's torque μ_r r F_n
    // balances gravity's m g sin θ · r about the contact when tan θ = μ_r (μ > μ_r, so it does not slide).
    let dir = tempdir("drum");
    let mu_r = 0.3;
    let r = 0.005;
    let mut sim = build(
        &dir,
        0.3,
        0.8,
        mu_r,
        &format!(
            "[[wall]]\nshape = \"cylinder\"\ncenter = [0, 0, 0]\naxis = [0, 0, 1]\nradius = 0.05\nlength = 0.1\n\
             [[wall.motion]]\ntype = \"rotate\"\naxis = [0, 0, 1]\nangular_velocity = 0.5\n\
             [[particle]]\nradius = {r}\nposition = [0, {}, 0]\n",
            -0.05 + r - 1e-5
        ),
    );
    // It turns with the drum as one body (ω = Ω) until the rolling resistance gives: the angle where
    // it first rolls relative to the wall (|ω − Ω| > 10 % of Ω) is the failure angle.
    let mut failed_at = None;
    run(&mut sim, 100_000, |s| {
        let p = &s.world.particles;
        if failed_at.is_none() && (p.angular_velocity[0].z - 0.5).abs() > 0.05 && s.step > 1000 {
            let x = p.position[0];
            failed_at = Some(x.x.atan2(-x.y).to_degrees());
        }
    });
    let theta = failed_at.expect("the sphere never rolled");
    let want = mu_r.atan().to_degrees();
    assert!((theta - want).abs() < 1.0, "carried to {theta:.2}°, analytic {want:.2}°");
}

#[test]
fn a_moving_plate_carries_a_resting_sphere_to_two_sevenths_of_its_speed() {
    // Expectation: friction's impulse J speeds the sphere up (m v = J) and spins it (2/5 m r² ω = J r)
    // until it rolls on the plate without slipping: v = 2/7 V (no rolling resistance), 0.5 %.
    let dir = tempdir("plate");
    let r = 0.005;
    let big = 0.5;
    let mut sim = build(
        &dir,
        0.3,
        0.5,
        0.0,
        &format!(
            "[[wall]]\nshape = \"rectangle\"\ncenter = [0, 0, 0]\nsize = [{big}, {big}]\n\
             [[wall.motion]]\ntype = \"translate\"\nvelocity = [0.2, 0, 0]\n\
             [[particle]]\nradius = {r}\nposition = [0, {}, 0]\n",
            r - 9.81 * sphere_mass(r, 2500.0) / 1e4
        ),
    );
    run(&mut sim, 50_000, |_| {});
    let v = sim.world.particles.velocity[0].x;
    assert!((v - 0.2 * 2.0 / 7.0).abs() < 0.005 * 0.2 * 2.0 / 7.0, "v = {v} m/s, want {}", 0.4 / 7.0);
}

#[test]
fn a_settled_bed_weighs_on_its_floor() {
    // Expectation: at rest the floor carries the whole bed's weight N m g (no side walls), 0.5 %.
    let dir = tempdir("bed");
    let mut sim = build(
        &dir,
        0.3,
        0.5,
        0.1,
        "[[wall]]\nname = \"floor\"\nshape = \"disc\"\ncenter = [0, 0, 0]\nradius = 0.2\n\
         [[lattice]]\nmin = [-0.02, 0.0, -0.02]\nmax = [0.02, 0.04, 0.02]\nspacing = 0.0105\nradius = 0.005\nrandom_velocity = 0.01\n",
    );
    let n = sim.world.particles.len();
    assert!(n >= 27);
    let weight = n as f64 * sphere_mass(0.005, 2500.0) * G;
    run(&mut sim, 100_000, |_| {});
    let f = sim.wall_loads()[0][0];
    assert!((f.y + weight).abs() < 0.005 * weight, "floor load {f} N vs weight {weight} N");
}

#[test]
fn a_sphere_in_a_concave_mesh_corner_gets_two_contacts_like_two_planes() {
    // Expectation: the corner of an L-shaped mesh (floor y = 0 and wall x = 0 at 90°) is two planes,
    // so the same force history to rounding (1e-9 relative), with exactly two wall contacts.
    let dir = tempdir("corner");
    let mut s = String::from("solid l\n");
    for t in [
        [[0.0, 0.0, -0.1], [0.0, 0.0, 0.1], [0.1, 0.0, 0.1]],
        [[0.0, 0.0, -0.1], [0.1, 0.0, 0.1], [0.1, 0.0, -0.1]],
        [[0.0, 0.0, -0.1], [0.0, 0.1, -0.1], [0.0, 0.1, 0.1]],
        [[0.0, 0.0, -0.1], [0.0, 0.1, 0.1], [0.0, 0.0, 0.1]],
    ] {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for v in t {
            s.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid l\n");
    std::fs::write(dir.join("l.stl"), s).unwrap();
    let go = |walls: &str| {
        let text = format!(
            "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [-6.9, -6.9, 0]\n{}\n{walls}\
             [[particle]]\nradius = 0.005\nposition = [0.006, 0.006, 0]\nvelocity = [-0.2, -0.1, 0.05]\n",
            mat(0.5, 0.4, 0.1)
        );
        let mut sim = Simulation::new(&grains_core::Scene::parse_in(&text, "<test>", &dir).unwrap());
        let mut most = 0;
        run(&mut sim, 20_000, |s| most = most.max(s.world.particles.n_contacts[0]));
        (sim.world.particles.position[0], sim.world.particles.force[0], sim.world.particles.n_contacts[0], most)
    };
    let planes =
        go("[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n[[wall]]\npoint = [0, 0, 0]\nnormal = [1, 0, 0]\n");
    let mesh = go("[[wall]]\nshape = \"mesh\"\nfile = \"l.stl\"\n");
    assert_eq!((planes.2, planes.3), (2, 2));
    assert_eq!((mesh.2, mesh.3), (2, 2), "contacts in the mesh corner");
    assert!((planes.0 - mesh.0).length() < 1e-9 * planes.0.length(), "{:?} vs {:?}", mesh.0, planes.0);
    assert!((planes.1 - mesh.1).length() < 1e-9 * planes.1.length(), "{:?} vs {:?}", mesh.1, planes.1);
}

/// Wall k of the drawings is always the scene's wall k: a plug removed at 0.1 s leaves an empty
/// drawing in its place, so the walls after it keep their numbers in walls.vtp's `wall` array
/// (view.py leaves out front walls by that number).
#[test]
fn drawn_walls_keep_their_scene_numbers_after_a_removal() {
    use grains_core::output::vtp::{decode_vtk_xml, encode_walls_vtp};
    use grains_core::WallShape;
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 1\ngravity = [0, -9.81, 0]\n{}\
         [[wall]]\nname = \"plug\"\nshape = \"disc\"\ncenter = [0, 0.05, 0]\nnormal = [0, 1, 0]\nradius = 0.01\nremove_at = 0.1\n\
         [[wall]]\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\
         [[particle]]\nradius = 0.005\nposition = [0.02, 0.1, 0]\n",
        mat(0.5, 0.3, 0.0)
    );
    let s = grains_core::Scene::parse(&text, "<test>").unwrap_or_else(|e| panic!("{e}"));
    let (before, after) = (s.wall_shapes_at(0.05), s.wall_shapes_at(0.2));
    assert_eq!((before.len(), after.len()), (2, 2));
    assert!(matches!(&after[0], WallShape::Mesh { triangles, .. } if triangles.is_empty()));
    assert!(matches!(&after[1], WallShape::Plane { .. }));
    let mut buf = Vec::new();
    encode_walls_vtp(&after, [-0.1, 0.0, -0.1], [0.1, 0.2, 0.1], &mut buf);
    let wall = decode_vtk_xml(&buf).unwrap().array("CellData", "wall").unwrap().values.to_f64();
    assert_eq!(wall, vec![1.0], "the floor is wall 1 after the plug is gone");
}
