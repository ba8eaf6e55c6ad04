//! Exit statuses (README, "Exit status": 0 success, 2 bad input, 3 physics failure, 1 anything
//! else) of the post-processing commands, and the memory check of issue 9, B10.

mod common;
use common::grains;
use std::path::PathBuf;
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    common::temp_in("exit", name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn post_processing_a_missing_run_folder_is_bad_input() {
    let d = temp("missing");
    let gone = d.join("no-such-run");
    let gone = gone.to_str().unwrap();
    for args in [
        vec!["plot", gone],
        vec!["render", gone],
        vec!["paraview", gone],
        vec!["repose", gone],
        vec!["export", "blender", gone],
    ] {
        let o = grains(&args, &d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("no-such-run"), "{args:?}: the message names the folder: {}", stderr(&o));
    }
}

#[test]
fn post_processing_a_folder_that_is_not_a_run_or_holds_a_corrupt_file_is_bad_input() {
    // An empty folder: no stats.csv, no frames.
    let d = temp("empty");
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    for args in [vec!["plot", "empty"], vec!["render", "empty"], vec!["paraview", "empty"]] {
        let o = grains(&args, &d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    // A stats.csv that is not one.
    let bad = d.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("stats.csv"), b"\xff\xfe not a table\n1,2\n").unwrap();
    let o = grains(&["plot", "bad"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("stats.csv"), "{}", stderr(&o));
}

#[test]
fn a_bad_option_value_is_bad_input() {
    let d = temp("option");
    let run = d.join("run");
    std::fs::create_dir_all(&run).unwrap();
    let o = grains(&["render", "run", "--fps", "0"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--fps"), "{}", stderr(&o));
}

/// A lattice of 366³ = 49,027,896 particles: floor((1.462 − 2 × 0.001) / 0.004 + 1e-9) + 1 = 366 per axis.
const BIG: &str = r#"[simulation]
time_step = 1e-6
steps = 10

[[material]]
name = "m"
density = 2500.0
normal_stiffness = 1e5
restitution = 0.5
sliding_friction = 0.3

[[lattice]]
min = [0.0, 0.0, 0.0]
max = [1.462, 1.462, 1.462]
spacing = 0.004
radius = 0.001
"#;

#[test]
fn a_lattice_beyond_the_address_space_limit_is_refused_before_allocating() {
    let d = temp("memory");
    std::fs::write(d.join("big.toml"), BIG).unwrap();
    // 6 GB of address space (ulimit -v counts KiB): far below 49 M particles at ~1 KB each.
    let script = format!("ulimit -v 6000000 && exec '{}' run big.toml --out out", env!("CARGO_BIN_EXE_grains"));
    let o = Command::new("sh").arg("-c").arg(&script).current_dir(&d).output().expect("sh runs");
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked") && !e.contains("memory allocation"), "{e}");
    for frag in ["big.toml:15", "lattice[0].spacing", "49027896 particles", "address-space limit"] {
        assert!(e.contains(frag), "lacks `{frag}`: {e}");
    }
    // The estimate it gives is count × bytes per particle + the program's share, in GB.
    let need = (49_027_896u64 * grains_bytes_per_particle() + (64u64 << 20)) as f64 / 1e9;
    assert!(e.contains(&format!("about {need:.2} GB")), "estimate {need:.2} GB not in: {e}");
    assert!(!d.join("out").exists());
    // The same limit leaves room for a small scene.
    let small = BIG.replace("max = [1.462, 1.462, 1.462]", "max = [0.04, 0.04, 0.04]");
    std::fs::write(d.join("small.toml"), small).unwrap();
    let script = format!("ulimit -v 6000000 && exec '{}' run small.toml --out out", env!("CARGO_BIN_EXE_grains"));
    let o = Command::new("sh").arg("-c").arg(&script).current_dir(&d).output().expect("sh runs");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// The figure the README and `grains_core::scene::memory` give.
fn grains_bytes_per_particle() -> u64 {
    1_320
}
