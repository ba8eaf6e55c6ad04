//! Bad input from issue 9's list (B9, B11–B14): each scene must be refused as a scene error that
//! names the key, or (B14) accepted with the meaning the user wrote. Each case failed before.

use grains_core::run::{check_time_step, floor_digits};
use grains_core::Scene;

const HEAD: &str = "[simulation]\ntime_step = 1e-5\nsteps = 10\ngravity = [0, -9.81, 0]\n\
[[material]]\nname = \"m\"\ndensity = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.3\n";

fn refused(text: &str) -> String {
    match Scene::parse(text, "bad.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn b9_a_lattice_spacing_that_overflows_the_count_is_refused_alone_or_beside_a_particle() {
    let lattice = "[[lattice]]\nmin = [0, 0, 0]\nmax = [0.1, 0.1, 0.1]\nspacing = 1e-300\nradius = 1e-3\n";
    let particle = "[[particle]]\nradius = 0.01\nposition = [1, 1, 1]\n";
    for text in [format!("{HEAD}{lattice}"), format!("{HEAD}{particle}{lattice}")] {
        let e = refused(&text);
        assert!(e.contains("lattice[0].spacing") && e.contains("at most 50000000"), "{e}");
    }
}

#[test]
fn b11_the_time_step_suggested_for_a_tiny_restitution_is_itself_accepted() {
    // e = 0.005: the damped stability limit falls below π/10·√(m/k_n); the suggestion must pass.
    let text = format!(
        "{}[[particle]]\nradius = 0.01\nposition = [0, 0.01, 0]\n",
        HEAD.replace("time_step = 1e-5", "time_step = 1e-3").replace("restitution = 0.5", "restitution = 0.005")
    );
    let scene = Scene::parse(&text, "b11.toml").unwrap();
    let mut warn = |_: &str| {};
    let e = check_time_step(&scene, false, &mut warn).unwrap_err().to_string();
    let at = e.find("use Δt ≤ ").unwrap() + "use Δt ≤ ".len();
    let suggested: f64 = e[at..].split_whitespace().next().unwrap().parse().unwrap();
    let again =
        Scene::parse(&text.replace("time_step = 1e-3", &format!("time_step = {suggested:e}")), "b11.toml").unwrap();
    assert!(check_time_step(&again, false, &mut warn).is_ok(), "suggested {suggested} s is refused: {e}");
    assert_eq!(floor_digits(1.47269e-4, 4), 1.472e-4);
    assert!(floor_digits(0.3, 1) <= 0.3);
}

#[test]
fn b12_a_particle_outside_the_domain_is_a_scene_error_naming_it() {
    let text = format!(
        "{}[[particle]]\nradius = 0.01\nposition = [0, 5, 0]\n",
        HEAD.replace("steps = 10\n", "steps = 10\ndomain_min = [-1, -1, -1]\ndomain_max = [1, 1, 1]\n")
    );
    let e = refused(&text);
    assert!(e.contains("particle[0]") && e.contains("outside the domain box"), "{e}");
}

#[test]
fn b13_radius_speed_spin_and_position_beyond_any_run_are_refused() {
    for (key, value, what) in [
        ("radius", "1e200", "radius"),
        ("velocity", "[1e307, 0, 0]", "velocity"),
        ("angular_velocity", "[0, 0, 1e300]", "angular_velocity"),
        ("position", "[1e308, 0, 0]", "position"),
    ] {
        let mut fields = vec![("radius", "0.01"), ("position", "[0, 1, 0]")];
        if let Some(f) = fields.iter_mut().find(|f| f.0 == key) {
            f.1 = value;
        } else {
            fields.push((key, value));
        }
        let body: String = fields.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
        let e = refused(&format!("{HEAD}[[particle]]\n{body}"));
        assert!(e.contains(&format!("particle[0].{key}")) && e.contains(what) && e.contains("range"), "{key}: {e}");
    }
}

#[test]
fn b14_huge_and_tiny_normals_mean_their_direction() {
    for n in ["[0, 1e200, 0]", "[0, 1e-200, 0]"] {
        let text = format!(
            "{HEAD}[[wall]]\npoint = [0, 0, 0]\nnormal = {n}\n[[particle]]\nradius = 0.01\nposition = [0, 0.02, 0]\n"
        );
        let scene = Scene::parse(&text, "b14.toml").unwrap_or_else(|e| panic!("{n}: {e}"));
        match &scene.wall_shapes()[0] {
            grains_core::WallShape::Plane { normal, .. } => assert_eq!(*normal, [0.0, 1.0, 0.0], "{n}"),
            w => panic!("{w:?}"),
        }
    }
}

#[test]
fn b17_camera_problems_are_scene_errors() {
    let base = format!("{HEAD}[[particle]]\nradius = 0.01\nposition = [0, 1, 0]\n");
    for (camera, key) in [
        ("position = [0, 0, 1]\nlook_at = [0, 0, 1]\n", "camera.look_at"),
        ("position = [0, 1, 0]\nlook_at = [0, 0, 0]\nup = [0, 1, 0]\n", "camera.up"),
        ("position = [0, 0, 1]\nlook_at = [0, 0, 0]\nup = [0, 0, 0]\n", "camera.up"),
    ] {
        let e = refused(&format!("{base}[camera]\n{camera}"));
        assert!(e.contains(key), "{camera}: {e}");
    }
}

#[test]
fn type_errors_are_in_plain_words_with_the_key_and_a_fix() {
    let base = format!("{HEAD}[[particle]]\nradius = 0.01\nposition = [0, 1, 0]\n");
    // (from, to, key, words the message must hold)
    for (from, to, key, words) in [
        ("steps = 10", "steps = 3e4", "simulation.steps", ["whole number", "write 30000"]),
        ("steps = 10", "steps = 2.5", "simulation.steps", ["whole number", "2.5"]),
        ("steps = 10", "steps = -4", "simulation.steps", ["whole number", "must not be negative"]),
        ("density = 2500", "density = \"x\"", "material.density", ["wants a number", "\"x\""]),
        ("gravity = [0, -9.81, 0]", "gravity = [0, 1]", "simulation.gravity", ["three numbers", "got 2 values"]),
        ("steps = 10", "steps = 10\nintegrator = 3", "simulation.integrator", ["a string in quotes", "3"]),
        (
            "steps = 10",
            "steps = 10\ntime_stepp = 1",
            "simulation.time_stepp",
            ["unknown key `time_stepp`", "time_step"],
        ),
    ] {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base);
        let e = Scene::parse(&text, "plain.toml").unwrap_err();
        let shown = e.to_string();
        assert_eq!(e.key, key, "{shown}");
        assert!(e.line.is_some(), "{shown}");
        for w in words {
            assert!(shown.contains(w), "`{w}` not in: {shown}");
        }
        for jargon in ["expected u64", "expected f64", "invalid type", "floating point", "sequence", "did not match"] {
            assert!(!shown.contains(jargon), "`{jargon}` in: {shown}");
        }
    }
}

#[test]
fn the_memory_estimate_is_the_measured_bytes_per_particle_and_the_program() {
    use grains_core::scene::memory::{estimate, BASE_BYTES, BYTES_PER_PARTICLE};
    // Measured: 1,313 B per particle with six contacts each (memory.rs); the constant is above it.
    assert!((1_313..=1_500).contains(&BYTES_PER_PARTICLE));
    assert_eq!(estimate(0), BASE_BYTES);
    assert_eq!(estimate(1_000_000), BASE_BYTES + 1_000_000 * BYTES_PER_PARTICLE);
    assert_eq!(estimate(u64::MAX), u64::MAX);
}

#[test]
fn every_table_refuses_numbers_beyond_any_run() {
    let base = format!("{HEAD}[[particle]]\nradius = 0.01\nposition = [0, 1, 0]\n");
    for (from, to, key) in [
        ("density = 2500", "density = 1e300", "material[0].density"),
        ("normal_stiffness = 1e4", "normal_stiffness = 1e300", "material[0].normal_stiffness"),
        ("sliding_friction = 0.3", "sliding_friction = 1e300", "material[0].sliding_friction"),
        ("gravity = [0, -9.81, 0]", "gravity = [0, -1e300, 0]", "simulation.gravity"),
        ("time_step = 1e-5", "time_step = 1e300", "simulation.time_step"),
        ("radius = 0.01", "radius = 1e-300", "particle[0].radius"),
    ] {
        let text = base.replacen(from, to, 1);
        let e = Scene::parse(&text, "range.toml").unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
    // steps × Δt beyond 1e12 s: 1e11 steps of 100 s.
    let text =
        base.replacen("steps = 10", "steps = 100000000000", 1).replacen("time_step = 1e-5", "time_step = 100.0", 1);
    let e = Scene::parse(&text, "range.toml").unwrap_err();
    assert!(e.key == "simulation.steps" && e.message.contains("1e13 s"), "{e}");
}
