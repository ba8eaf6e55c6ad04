//! `grains run --profile`: the stage times it reports are sound, and its list builds and contacts
//! per particle are the figures the run reports elsewhere (run.log, stats.csv).

mod common;
use common::grains;
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    common::temp_in("profile", name)
}

/// The benchmark scene (examples/bench.toml, 1000 spheres) cut to 600 steps, with a frame and a
/// checkpoint every 200, so that every stage has work.
fn bench_scene(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(root.join("examples/bench.data"), dir.join("bench.data")).unwrap();
    let text = std::fs::read_to_string(root.join("examples/bench.toml")).unwrap();
    let text = text
        .replace("steps = 20000", "steps = 600")
        .replace("output_frequency = 2000", "output_frequency = 200\ncheckpoint_every = 200")
        .replace("stats_every = 100", "stats_every = 50");
    assert!(text.contains("steps = 600") && text.contains("checkpoint_every = 200"));
    let path = dir.join("bench.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The number after `key` on the line of `text` that starts with it (after any indent).
fn figure(text: &str, key: &str) -> f64 {
    let line =
        text.lines().find(|l| l.trim_start().starts_with(key)).unwrap_or_else(|| panic!("no `{key}` in\n{text}"));
    let rest = line.trim_start()[key.len()..].trim_start();
    let word = rest.split_whitespace().next().unwrap().trim_end_matches([')', ';', ',']);
    word.parse().unwrap_or_else(|_| panic!("`{key}` is not followed by a number: {line}"))
}

const STAGES: [&str; 6] = [
    "neighbour search (list builds):",
    "particle-particle contacts and forces:",
    "particle-wall contacts (with the per-particle sums):",
    "integration:",
    "output (statistics, frames):",
    "checkpoints:",
];

#[test]
fn a_profiled_run_reports_sound_stage_times_and_the_runs_own_builds_and_contacts() {
    let d = temp("on");
    let scene = bench_scene(&d);
    let o = grains(&["run", scene.to_str().unwrap(), "--out", "run", "--profile"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let log = std::fs::read_to_string(d.join("run/run.log")).unwrap();
    assert!(log.contains("status: completed"), "{log}");

    // Printed at the end, and the same report in run.log.
    let report = &log[log.find("profile (wall time per stage):").expect("run.log has the profile")..];
    assert!(stdout.contains(report.lines().next().unwrap()), "{stdout}");
    for stage in STAGES {
        assert!(stdout.contains(stage), "stdout lacks {stage}:\n{stdout}");
    }

    let wall = figure(&log, "wall time:");
    let times: Vec<f64> = STAGES.iter().map(|s| figure(report, s)).collect();
    for (s, t) in STAGES.iter().zip(&times) {
        assert!(*t >= 0.0, "{s} {t}");
    }
    // Every stage had work in this run (lists built, contacts, walls, frames, checkpoints).
    assert!(times.iter().all(|&t| t > 0.0), "{times:?}\n{report}");
    // Printed to a microsecond: the sum of six rounded figures may exceed the true sum by 3 µs.
    let sum: f64 = times.iter().sum();
    assert!(sum <= wall + 3e-6, "stages {sum} s > wall time {wall} s\n{log}");
    assert!((figure(report, "profiled total:") - sum).abs() <= 4e-6, "{report}");

    // List builds: the run's own count.
    let builds = figure(&log, "neighbour list builds:");
    assert!(builds >= 1.0);
    assert_eq!(figure(report, "list builds:"), builds, "{log}");

    // Contacts per particle: stats.csv's contacts / particles at the last row (step 600).
    let stats = std::fs::read_to_string(d.join("run/stats.csv")).unwrap();
    let header: Vec<&str> = stats.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<&str> = stats.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col("step")], "600");
    let contacts: f64 = last[col("contacts")].parse().unwrap();
    let particles: f64 = last[col("n_particles")].parse().unwrap();
    assert_eq!(particles, 1000.0);
    assert!(contacts > 0.0, "the lattice should touch by step 600");
    let per = figure(report, "contacts per particle:");
    assert!((per - contacts / particles).abs() <= 5e-7, "{per} vs {contacts}/{particles}");
    let z = figure(report.split("coordination number").nth(1).unwrap(), "");
    assert!((z - 2.0 * contacts / particles).abs() <= 5e-7, "{z}");
}

#[test]
fn without_profile_the_run_log_has_no_profile() {
    let d = temp("off");
    let scene = bench_scene(&d);
    let o = grains(&["run", scene.to_str().unwrap(), "--out", "run"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = std::fs::read_to_string(d.join("run/run.log")).unwrap();
    assert!(!log.contains("wall time per stage"), "{log}");
    assert!(!String::from_utf8_lossy(&o.stdout).contains("wall time per stage"));
}
