//! The crashes and bad answers the fuzzers found (docs/fuzzing.md), each as a plain test of the
//! message it must now give. The reproducers are also replayed by the harnesses from
//! `fuzz/regressions/<target>/`.

use grains_core::Scene;

fn regression(target: &str, name: &str) -> Vec<u8> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions").join(target).join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// scene: a NUL byte in a comment gave a scene error with an empty message (toml has none for it).
#[test]
fn a_control_character_in_a_comment_is_named() {
    let text = String::from_utf8(regression("scene", "nul_in_comment.toml")).unwrap();
    let e = Scene::parse(&text, "nul.toml").unwrap_err();
    assert_eq!((e.line, e.column), (Some(1), Some(49)), "{e}");
    assert!(e.message.contains("NUL byte"), "{e}");
    let e = Scene::parse("# bell \u{7}\n[simulation]\n", "bell.toml").unwrap_err();
    assert!(e.to_string().starts_with("bell.toml:1:8: ") && e.message.contains("U+0007"), "{e}");
}

/// particles-csv, particles-liggghts: two particles of a `[[read]]` file that overlap gave
/// "particle 1 of the file overlaps …", naming no file.
#[test]
fn an_overlap_in_a_read_file_names_the_file() {
    let dir = std::env::temp_dir().join(format!("grains-fuzz-regression-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("two.csv"), regression("particles-csv", "overlap_names_file.csv")).unwrap();
    let text = "[simulation]\ntime_step = 1e-5\nsteps = 3\ngravity = [0, 0, -9.81]\n[[material]]\nname = \"m\"\n\
                density = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.3\n\
                [[read]]\nfile = \"two.csv\"\n";
    let e = Scene::parse_in(text, "read.toml", &dir).unwrap_err();
    assert_eq!(e.key, "read[0].file");
    assert!(e.message.starts_with("particle 1 of two.csv overlaps particle 0 of the scene"), "{e}");
}

fn read_scene(file: &str, bytes: &[u8]) -> Result<Scene, grains_core::SceneError> {
    let dir = std::env::temp_dir().join(format!("grains-fuzz-regression-{}-{file}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(file), bytes).unwrap();
    let text = format!(
        "[simulation]\ntime_step = 1e-5\nsteps = 3\ngravity = [0, 0, -9.81]\n[[material]]\nname = \"glass\"\n\
         density = 2500\nnormal_stiffness = 1e4\nrestitution = 0.5\nsliding_friction = 0.3\n[[material]]\n\
         name = \"steel\"\ndensity = 7800\nnormal_stiffness = 1e5\nrestitution = 0.5\nsliding_friction = 0.3\n\
         [[read]]\nfile = \"{file}\"\n"
    );
    Scene::parse_in(&text, "read.toml", &dir)
}

/// particles-vtp: a frame whose velocity held a NaN (a damaged appended block) was read, and the
/// NaN went into the run. Velocities and angular velocities must be finite, like positions.
#[test]
fn a_vtp_frame_with_a_nan_velocity_is_refused() {
    let e = read_scene("nan.vtp", &regression("particles-vtp", "nan_velocity.vtp")).unwrap_err();
    assert_eq!(e.key, "read[0].file");
    assert!(e.message.contains("nan.vtp: particle 1 has a velocity that is not finite: [NaN, 0.0, -1.0]"), "{e}");
}

/// particles-liggghts: diameter 5e-324 (> 0) halves to radius 0, which was accepted.
#[test]
fn a_liggghts_diameter_whose_half_is_zero_is_refused() {
    let e = read_scene("tiny.data", &regression("particles-liggghts", "subnormal_diameter.data")).unwrap_err();
    assert_eq!(e.key, "read[0].file");
    assert!(e.message.contains("tiny.data:9: diameter must be > 0") && e.message.contains("5e-324"), "{e}");
}
