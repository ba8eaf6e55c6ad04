//! The `grains` binary as a user runs it: the tutorial with no file, bad scenes, bad folders.

mod common;
use common::grains;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    common::temp_in("cli", name)
}

const GOOD: &str = r#"[simulation]
time_step = 1e-5
steps = 10
gravity = [0.0, -9.81, 0.0]

[[material]]
name = "m"
density = 1000.0
normal_stiffness = 1e4
restitution = 0.9
sliding_friction = 0.3

[[particle]]
radius = 0.01
position = [0.0, 0.01, 0.0]
"#;

/// Run a scene whose text is `GOOD` with `from` replaced by `to`; expect exit 2, a message naming the
/// file, the line and the key, and no output folder.
fn expect_error(from: &str, to: &str, line: usize, key: &str, words: &str) {
    let d = temp(&format!("bad-{line}-{}", key.replace(['.', '[', ']'], "_")));
    let text = GOOD.replacen(from, to, 1);
    assert_ne!(text, GOOD, "replacement {from:?} not applied");
    std::fs::write(d.join("bad.toml"), &text).unwrap();
    let out = grains(&["run", "bad.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("bad.toml:{line}")), "no file:line {line} in: {err}");
    assert!(err.contains(key), "no key {key} in: {err}");
    assert!(err.contains(words), "no '{words}' in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!d.join("bad").exists(), "an output folder was written");
}

#[test]
fn bad_scenes_name_file_line_key_and_write_nothing() {
    expect_error(
        "sliding_friction = 0.3",
        "sliding_friction = 0.3\nfriction = 1",
        12,
        "friction",
        "unknown key `friction`",
    );
    expect_error("steps = 10", "steps = \"ten\"", 3, "simulation.steps", "wants a whole number");
    expect_error("radius = 0.01\n", "", 13, "particle.radius", "required key `radius` is missing");
    expect_error("radius = 0.01", "radius = -0.01", 14, "particle[0].radius", "> 0");
    expect_error("density = 1000.0", "density = 0.0", 8, "material[0].density", "outside [1e-6, 1e20]");
    expect_error("normal_stiffness = 1e4", "normal_stiffness = -1.0", 9, "material[0].normal_stiffness", "> 0");
    expect_error("restitution = 0.9", "restitution = 1.5", 10, "material[0].restitution", "[0, 1]");
    expect_error(
        "sliding_friction = 0.3",
        "sliding_friction = -0.3",
        11,
        "material[0].sliding_friction",
        "outside [0, 1e6]",
    );
    expect_error(
        "sliding_friction = 0.3",
        "sliding_friction = 0.3\nrolling_friction = -1.0",
        12,
        "material[0].rolling_friction",
        "outside [0, 1e6]",
    );
    expect_error("time_step = 1e-5", "time_step = 0.0", 2, "simulation.time_step", "> 0");
    expect_error(
        "position = [0.0, 0.01, 0.0]\n",
        "position = [0.0, 0.01, 0.0]\n[[particle]]\nradius = 0.01\nposition = [0.015, 0.01, 0.0]\n",
        16,
        "particle[1]",
        "overlapping",
    );
    expect_error(
        "[[particle]]",
        "[[wall]]\npoint = [0.0, 0.005, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n[[particle]]",
        17,
        "particle[0]",
        "overlaps wall",
    );
}

#[test]
fn a_wall_overlap_below_the_allowed_fraction_runs() {
    let d = temp("ok");
    std::fs::write(d.join("ok.toml"), GOOD).unwrap();
    let out = grains(&["run", "ok.toml"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    // The default run folder is named after the scene file: 10 steps, all 11 motion rows.
    let motion = std::fs::read_to_string(d.join("ok/motion_data.txt")).unwrap();
    assert_eq!(motion.lines().count(), 1 + 11);
}

#[test]
fn an_unwritable_output_folder_is_a_clear_error() {
    let d = temp("unwritable");
    std::fs::write(d.join("ok.toml"), GOOD).unwrap();
    std::fs::write(d.join("file"), "not a folder").unwrap();
    let out = grains(&["run", "ok.toml", "--out", "file/run"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot create the output folder file/run"), "{err}");
}

#[test]
fn a_time_step_above_the_stability_limit_is_refused_unless_allowed() {
    // m = 4.19e-3 kg, k = 1e4 N/m on a wall: 2√(m/k) ≈ 1.3e-3 s; Δt = 2e-3 s is beyond it.
    let d = temp("unstable");
    std::fs::write(d.join("u.toml"), GOOD.replace("time_step = 1e-5", "time_step = 2e-3")).unwrap();
    let out = grains(&["run", "u.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("stability limit") && err.contains("--allow-unstable"), "{err}");
    assert!(!d.join("u").exists());
    // Above π/10 √(m/k) = 2.0e-4 s but stable: a warning, and the run goes on.
    std::fs::write(d.join("w.toml"), GOOD.replace("time_step = 1e-5", "time_step = 4e-4")).unwrap();
    let out = grains(&["run", "w.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("warning") && err.contains("recommended"), "{err}");
}

#[test]
fn grains_run_without_a_file_runs_the_tutorial_and_writes_its_files() {
    let d = temp("tutorial");
    let out = grains(&["run", "--out", "tut"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let t = d.join("tut");
    // formats.md: 30001 motion rows, iterations / output_frequency = 300 VTK files, a series with real times.
    let motion = std::fs::read_to_string(t.join("motion_data.txt")).unwrap();
    assert_eq!(motion.lines().next(), Some("step,time,radius,x,y,z,rx,ry,rz"));
    assert_eq!(motion.lines().count(), 30002);
    assert!(motion.contains("\n1,1e-05,0.01,5e-06,0.01,0.0,0.0,0.0,0.0\n"), "row 1 as formats.md shows it");
    let vtk: Vec<_> = std::fs::read_dir(t.join("output"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".vtk"))
        .collect();
    assert_eq!(vtk.len(), 300);
    let series: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.join("output/ptcl.vtk.series")).unwrap()).unwrap();
    let files = series["files"].as_array().unwrap();
    assert_eq!(files.len(), 300);
    assert_eq!(files[299]["name"], "ptcl_0299.vtk");
    assert!((files[299]["time"].as_f64().unwrap() - 0.299).abs() < 1e-12);
    let first = std::fs::read_to_string(t.join("output/ptcl_0000.vtk")).unwrap();
    // formats.md's layout, with double precision declared: ParaView reads "float" data as 32-bit
    // and puts positions 2e-9 m off (issue 8); the values are written to full precision.
    for needle in [
        "# vtk DataFile Version 3.0",
        "POINTS 1 double",
        "VERTICES 1 2",
        "VECTORS trans_velocity double",
        "VECTORS rot_velocity double",
        "SCALARS radius double 1",
        "LOOKUP_TABLE default",
    ] {
        assert!(first.contains(needle), "{needle} missing");
    }
    assert!(t.join("scene.toml").exists() && t.join("run.log").exists() && t.join("stats.csv").exists());
    // No temporary file is left behind.
    let mut stack = vec![t.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            }
            assert!(!e.file_name().to_string_lossy().ends_with(".tmp"), "{:?}", e.path());
        }
    }
}

#[test]
fn help_scene_lists_every_key_with_units() {
    let out = grains(&["help", "scene"], Path::new("."));
    let text = String::from_utf8_lossy(&out.stdout);
    for key in
        ["time_step", "density", "kg/m³", "normal_stiffness", "N/m", "restitution", "output_frequency", "lattice"]
    {
        assert!(text.contains(key), "{key} missing from `grains help scene`");
    }
    // Issue 6's keys, each with its unit or choices.
    for key in [
        "normal ",
        "\"hertz\"",
        "\"mindlin\"",
        "\"epsd\"",
        "\"sjkr\"",
        "\"jkr\"",
        "normal_tension",
        "tangential_damping",
        "rolling_normal_force",
        "rolling_cdt",
        "youngs_modulus        Pa",
        "poisson_ratio",
        "rolling_damping",
        "cohesion_energy_density J/m³",
        "work_of_adhesion      J/m²",
        "[[pair]]",
        "fixed",
        "motion_velocities",
    ] {
        assert!(text.contains(key), "{key} missing from `grains help scene`");
    }
}

#[test]
fn physics_failures_stop_with_the_step_the_particle_and_the_cause() {
    let d = temp("physics");
    // A soft sphere thrown at the floor at 50 m/s goes through it: exploding overlap.
    let through = GOOD
        .replace("normal_stiffness = 1e4", "normal_stiffness = 10.0")
        .replace("time_step = 1e-5", "time_step = 1e-4")
        .replace("steps = 10", "steps = 1000")
        .replace("position = [0.0, 0.01, 0.0]", "position = [0.0, 0.02, 0.0]\nvelocity = [0.0, -50.0, 0.0]")
        .replace("[[particle]]", "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n[[particle]]");
    std::fs::write(d.join("through.toml"), through).unwrap();
    let out = grains(&["run", "through.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    // y = 0.02 − 0.005 s after s steps: overlap 0.005 m (the 50 % limit, not beyond) at step 3, 0.01 m at step 4.
    assert!(err.contains("at step 4") && err.contains("particle 0") && err.contains("exploding overlap"), "{err}");
    let log = std::fs::read_to_string(d.join("through/run.log")).unwrap();
    assert!(log.contains("status: stopped at step 4 of 1000: physics failure at step 4"), "{log}");
    // Leaving the domain box: particle lost.
    let lost =
        GOOD.replace("steps = 10", "steps = 20000\ndomain_min = [-1.0, -0.1, -1.0]\ndomain_max = [1.0, 1.0, 1.0]");
    std::fs::write(d.join("lost.toml"), lost).unwrap();
    let out = grains(&["run", "lost.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    // Free fall from y = 0.01 to y < −0.1: t = √(2·0.11/9.81) = 0.14975 s, step 14975 (± 3 for the scheme).
    let step: u64 =
        err.split("at step ").nth(1).and_then(|s| s.split(' ').next()).and_then(|s| s.parse().ok()).unwrap();
    assert!((14972..=14978).contains(&step) && err.contains("particle lost"), "{err}");
}

#[test]
fn an_interrupted_run_leaves_only_whole_readable_files() {
    // Kill a run part-way: every frame its series lists must exist and read back whole, and no
    // temporary file may pass for a real one.
    let d = temp("killed");
    let scene = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/box_settle.toml"))
        .unwrap()
        .replace("output_frequency = 500", "output_frequency = 50");
    std::fs::write(d.join("box.toml"), scene).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(["run", "box.toml"])
        .current_dir(&d)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let pvd = d.join("box/particles.pvd");
    let t0 = std::time::Instant::now();
    while !pvd.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(1500));
    child.kill().unwrap();
    let _ = child.wait();
    let run = grains_post::RunDir::open(&d.join("box")).unwrap_or_else(|e| panic!("{e}"));
    assert!(!run.frames.is_empty());
    for (k, entry) in run.frames.iter().enumerate() {
        let frame = run.read_frame(k).unwrap_or_else(|e| panic!("frame {k}: {e}"));
        assert_eq!(frame.len(), 1000, "{}", entry.path.display());
        // Frame k is step 50 k: its time is 50 k Δt (Δt = 2e-5 s).
        assert!((frame.time - k as f64 * 50.0 * 2e-5).abs() < 1e-12);
    }
    for name in ["motion_data.txt", "stats.csv"] {
        // Files still being written exist only under their temporary names.
        assert!(!d.join("box").join(name).exists(), "{name} visible before the run ended");
        assert!(d.join("box").join(format!(".{name}.tmp")).exists(), "{name} is not being written");
    }
}

#[test]
fn every_series_ends_with_the_state_at_the_last_step() {
    // 25 steps, frames every 10: the .vtp series holds steps 0, 10, 20 and the end state 25; motion and
    // stats rows reach step 25 although 25 is no multiple of their intervals.
    let d = temp("end-state");
    let scene = GOOD
        .replace("steps = 10", "steps = 25")
        .replace("[[particle]]", "[output]\noutput_frequency = 10\nmotion_every = 4\nstats_every = 10\n\n[[particle]]");
    std::fs::write(d.join("end.toml"), scene).unwrap();
    let out = grains(&["run", "end.toml"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let run = grains_post::RunDir::open(&d.join("end")).unwrap_or_else(|e| panic!("{e}"));
    let steps: Vec<u64> = (0..run.frames.len()).map(|k| run.read_frame(k).unwrap().step).collect();
    assert_eq!(steps, [0, 10, 20, 25]);
    let last = run.read_frame(3).unwrap();
    assert!((last.time - 25.0 * 1e-5).abs() < 1e-15, "{}", last.time);
    let last_row = |name: &str| {
        let text = std::fs::read_to_string(d.join("end").join(name)).unwrap();
        text.lines().last().unwrap().split(',').next().unwrap().to_string()
    };
    assert_eq!(last_row("motion_data.txt"), "25");
    assert_eq!(last_row("stats.csv"), "25");
    // The legacy series keeps the tutorial's layout: the multiples of output_frequency below `steps`.
    let series = std::fs::read_to_string(d.join("end/output/ptcl.vtk.series")).unwrap();
    assert_eq!(series.matches("\"name\"").count(), 3, "{series}");
}

#[test]
fn contact_law_keys_are_checked_with_the_file_line_and_what_is_allowed() {
    expect_error("steps = 10", "steps = 10\nnormal = \"hooke\"", 4, "simulation.normal", "allowed: linear, hertz");
    expect_error("steps = 10", "steps = 10\nrolling = \"epsd2\"", 4, "simulation.rolling", "allowed: cdt, epsd, none");
    expect_error("steps = 10", "steps = 10\ncohesion = \"jkr\"", 4, "simulation.cohesion", "needs normal = \"hertz\"");
    // Hertz needs moduli; a material with only a stiffness is refused, naming what it needs.
    expect_error("steps = 10", "steps = 10\nnormal = \"hertz\"", 7, "material[0]", "youngs_modulus");
    expect_error(
        "sliding_friction = 0.3",
        "sliding_friction = 0.3\npoisson_ratio = 0.7",
        12,
        "material[0].poisson_ratio",
        "[0, 0.5)",
    );
    // A JKR bond that would outlast the Verlet list's skin (very soft, very sticky): refused, with the fix.
    let d = temp("jkr-reach");
    let text = GOOD
        .replace("steps = 10", "steps = 10\nnormal = \"hertz\"\ncohesion = \"jkr\"")
        .replace("normal_stiffness = 1e4", "youngs_modulus = 1e3\npoisson_ratio = 0.3\nwork_of_adhesion = 10");
    std::fs::write(d.join("jkr.toml"), text).unwrap();
    let out = grains(&["run", "jkr.toml"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("simulation.neighbour_skin") && err.contains("raise neighbour_skin above"), "{err}");
    expect_error(
        "[[particle]]",
        "[[pair]]\nmaterials = [\"m\", \"steel\"]\n\n[[particle]]",
        14,
        "pair[0].materials",
        "no material named `steel`",
    );
}

#[test]
fn a_hertz_scene_with_a_rigid_wall_runs_from_the_command_line() {
    // A rigid wall material (E = inf) meets only particles: the time-step check must not see the
    // wall–wall pair's infinite stiffness. Expectation: exit 0 and a completed run.log.
    let d = temp("hertz-rigid");
    let scene = r#"[simulation]
time_step = 1e-6
steps = 200
gravity = [0.0, -9.81, 0.0]
normal = "hertz"
tangential = "mindlin"

[[material]]
name = "glass"
density = 2500.0
youngs_modulus = 7e10
poisson_ratio = 0.25
restitution = 0.5
sliding_friction = 0.3

[[material]]
name = "rigid"
density = 1.0
youngs_modulus = inf
poisson_ratio = 0.3
restitution = 0.5
sliding_friction = 0.3

[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "rigid"

[[particle]]
radius = 0.01
position = [0.0, 0.01, 0.0]
velocity = [0.1, -0.1, 0.0]
material = "glass"
"#;
    std::fs::write(d.join("h.toml"), scene).unwrap();
    let out = grains(&["run", "h.toml"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read_to_string(d.join("h/run.log")).unwrap().contains("status: completed"));
}

/// Issue 9, B15: `--render` into a folder whose name is not UTF-8 failed at the plot step, because
/// the name was converted lossily. The plots and the frames must land in that very folder.
#[cfg(unix)]
#[test]
fn run_with_render_keeps_a_non_utf8_folder_name() {
    use std::os::unix::ffi::OsStrExt;
    let d = temp("non-utf8");
    std::fs::write(
        d.join("s.toml"),
        GOOD.replace("steps = 10", "steps = 200")
            .replace("[[particle]]", "[output]\noutput_frequency = 100\n\n[[particle]]"),
    )
    .unwrap();
    let out = std::ffi::OsStr::from_bytes(b"run-\xff");
    let o = Command::new(env!("CARGO_BIN_EXE_grains"))
        .arg("run")
        .arg("s.toml")
        .arg("--out")
        .arg(out)
        .arg("--render")
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = d.join(out);
    assert!(run.join("plots/energy.png").is_file(), "no plots in the non-UTF-8 folder");
    assert!(run.join("render/frame_0002.png").is_file(), "no frames in the non-UTF-8 folder");
}

/// Issue 9, B1: with stdout on a full device, `grains scene`, `run` and `plot` panicked ("failed
/// printing to stdout", exit 101); with stderr full, a scene error gave 101 instead of 2. The
/// commands must end with their own exit status.
#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_or_stderr_does_not_change_the_exit_status() {
    use std::process::Stdio;
    let d = temp("dev-full");
    std::fs::write(d.join("good.toml"), GOOD).unwrap();
    std::fs::write(d.join("bad.toml"), GOOD.replace("radius = 0.01", "radius = -1")).unwrap();
    let full = || Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap());
    let bin = env!("CARGO_BIN_EXE_grains");
    for (args, code) in [(vec!["scene"], 0), (vec!["run", "good.toml", "--out", "o"], 0), (vec!["plot", "o"], 0)] {
        let o = Command::new(bin).args(&args).current_dir(&d).stdout(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{args:?} with stdout full: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"), "{args:?} panicked");
    }
    let o = Command::new(bin).args(["run", "bad.toml", "--out", "b"]).current_dir(&d).stderr(full()).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "a scene error with stderr full");
}

/// Issue 9 (README defects): `grains help scene` is the scene reference and ends with it, as
/// `grains scene` does; clap's usage block of the `scene` subcommand no longer follows it.
#[test]
fn help_scene_is_the_reference_without_a_usage_block() {
    let d = temp("help-scene");
    let help = grains(&["help", "scene"], &d);
    let scene = grains(&["scene"], &d);
    assert!(help.status.success() && scene.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(text.contains("[simulation]") && text.contains("fov"), "{text}");
    assert!(!text.contains("Usage:"), "{text}");
    assert_eq!(help.stdout, scene.stdout);
}

/// `grains run --render` gives the exit status `grains plot` would: a run without stats.csv is bad
/// input for the plot (2, was 1), and render is not started after plot failed.
#[test]
fn run_render_stops_at_a_failed_plot_with_the_plots_exit_status() {
    let d = temp("render-code");
    std::fs::write(d.join("s.toml"), format!("{GOOD}\n[output]\nstats = false\n")).unwrap();
    let out = grains(&["run", "s.toml", "--render"], &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("error: plot:") && err.contains("stats = false"), "{err}");
    assert!(!d.join("s/render").exists(), "render ran after plot failed");
}
