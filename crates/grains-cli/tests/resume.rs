//! Issue 9: checkpoints and `grains run --resume`. A run stopped (`--stop-at`, SIGTERM, SIGKILL at
//! random moments, a write that fails) and resumed gives the same files, byte for byte, as the run
//! done in one go: the expectation is the uninterrupted run, made by the same binary.
//!
//! The scene has everything a checkpoint must carry: contact history (friction and rolling
//! springs), a rotating drum, a seeded pour that draws radii and places particles at random, and an
//! outlet that removes particles.

mod common;
use common::grains;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const SCENE: &str = r#"# A rotating drum fed by a pour, with an outlet.
[simulation]
time_step = 3e-5
steps = STEPS
gravity = [0.0, 0.0, -9.81]

[[material]]
name = "glass"
density = 2500.0
normal_stiffness = 500.0
tangential_stiffness = 500.0
restitution = 0.3
sliding_friction = 0.5
rolling_friction = 0.1

[[wall]]
name = "drum"
shape = "cylinder"
center = [0.0, 0.0, 0.0]
radius = 0.02
length = 0.01
axis = [0.0, 1.0, 0.0]
caps = "both"
[[wall.motion]]
type = "rotate"
axis = [0.0, 1.0, 0.0]
angular_velocity = 3.0

[[pour]]
region = { shape = "box", min = [-0.008, -0.004, 0.004], max = [0.008, 0.004, 0.012] }
rate = 2000.0
count = 150
velocity = [0.0, 0.0, -0.2]
size = { distribution = "uniform", min = 0.8e-3, max = 1.2e-3 }
seed = 11

[[outlet]]
name = "corner"
region = { shape = "box", min = [0.006, -0.01, -0.021], max = [0.009, 0.01, -0.017] }
every = 10

[output]
output_frequency = OUTPUT
stats_every = 50
checkpoint_every = CHECKPOINT
"#;

fn scene(steps: u64, output: u64, checkpoint: u64) -> String {
    SCENE
        .replace("STEPS", &steps.to_string())
        .replace("OUTPUT", &output.to_string())
        .replace("CHECKPOINT", &checkpoint.to_string())
}

fn temp(name: &str) -> PathBuf {
    common::temp_in("resume", name)
}

fn spawn(args: &[&str], cwd: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("grains starts")
}

fn ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "exit {:?}: {err}", out.status.code());
    err
}

/// Every file of a run folder but the ones that differ by nature between runs (run.log: wall time;
/// checkpoints; the folder's lock and manifest), with a hash of its bytes.
fn files(dir: &Path) -> BTreeMap<String, u64> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<String, u64>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
            if rel == "run.log" || rel == "checkpoints" || rel.starts_with(".grains") {
                continue;
            }
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(rel, grains_core::checkpoint::scene_hash(&std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn assert_same_run(got: &Path, want: &Path) {
    let (g, w) = (files(got), files(want));
    assert!(w.len() > 30, "the reference run wrote only {} files", w.len());
    let differ: Vec<&String> = w.keys().filter(|k| g.get(*k) != w.get(*k)).collect();
    let extra: Vec<&String> = g.keys().filter(|k| !w.contains_key(*k)).collect();
    assert!(differ.is_empty() && extra.is_empty(), "differ or missing: {differ:?}; extra: {extra:?}");
}

/// The temporary files anywhere in a folder.
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().ends_with(".tmp") {
                found.push(p);
            }
        }
    }
    found
}

/// The reference: the whole run in one go.
fn reference(d: &Path, text: &str) -> PathBuf {
    std::fs::write(d.join("drum.toml"), text).unwrap();
    ok(&grains(&["run", "drum.toml", "--out", "full"], d));
    let log = std::fs::read_to_string(d.join("full/run.log")).unwrap();
    assert!(log.contains("status: completed"), "{log}");
    d.join("full")
}

/// `--stop-at` mid-pour and after it, then `--resume`: the same files as the run in one go. A
/// damaged newest checkpoint is reported and the one before it is used, to the same result.
#[test]
fn a_run_stopped_and_resumed_gives_the_files_of_the_run_in_one_go() {
    let d = temp("stop");
    let full = reference(&d, &scene(6000, 250, 500));
    let stats = std::fs::read_to_string(full.join("stats.csv")).unwrap();
    let last: Vec<f64> = stats.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // The scene does what the test claims: particles poured, removed, in contact.
    assert!(last[13] == 150.0 && last[14] >= 10.0 && last[10] > 10.0, "{stats}");
    for stop in [1300u64, 3333] {
        let part = format!("part{stop}");
        let err = String::from_utf8_lossy(
            &grains(&["run", "drum.toml", "--out", &part, "--stop-at", &stop.to_string()], &d).stdout,
        )
        .into_owned();
        assert!(err.contains(&format!("stopped at step {stop}")) && err.contains("--resume"), "{err}");
        let log = std::fs::read_to_string(d.join(&part).join("run.log")).unwrap();
        assert!(log.contains(&format!("stopped at step {stop} of 6000")), "{log}");
        assert!(d.join(&part).join(format!("checkpoints/checkpoint_{stop:012}.ckpt")).is_file());
        let err = ok(&grains(&["run", "--resume", &part], &d));
        assert!(err.contains(&format!("from its checkpoint at step {stop}")), "{err}");
        assert_same_run(&d.join(&part), &full);
    }
    // Damage the newest checkpoint of a stopped run: the one before it (step 1000) is used.
    ok(&grains(&["run", "drum.toml", "--out", "damaged", "--stop-at", "1700"], &d));
    let newest = d.join("damaged/checkpoints/checkpoint_000000001700.ckpt");
    let bytes = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
    let err = ok(&grains(&["run", "--resume", "damaged"], &d));
    assert!(err.contains("checkpoint_000000001700.ckpt is not usable") && err.contains("truncated"), "{err}");
    assert!(err.contains("from its checkpoint at step 1500"), "{err}");
    assert_same_run(&d.join("damaged"), &full);
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 9: "kill -9 at 10 random moments of such a run, resuming each time, gives the same final
/// state and the same series as an uninterrupted run".
#[test]
fn kill_9_at_ten_random_moments_and_resuming_gives_the_uninterrupted_run() {
    let d = temp("kill");
    let full = reference(&d, &scene(20000, 250, 250));
    // How long the whole run takes here, so the kills fall inside it.
    let t0 = Instant::now();
    ok(&grains(&["run", "drum.toml", "--out", "timed"], &d));
    let whole = t0.elapsed().as_secs_f64();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut kills = 0;
    let mut first = true;
    for _ in 0..40 {
        if kills == 10 {
            break;
        }
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let frac = (seed >> 11) as f64 / (1u64 << 53) as f64;
        let args: Vec<&str> =
            if first { vec!["run", "drum.toml", "--out", "killed"] } else { vec!["run", "--resume", "killed"] };
        let mut child = spawn(&args, &d);
        std::thread::sleep(Duration::from_secs_f64(0.03 * whole + 0.09 * whole * frac));
        // A kill counts when it lands while the run still goes.
        if child.try_wait().unwrap().is_none() {
            kills += 1;
        }
        let _ = child.kill();
        let _ = child.wait();
        if first && !d.join("killed/stats.csv").exists() {
            // B5: `grains plot` on the killed run says it was stopped and how to finish it.
            let out = grains(&["plot", "killed"], &d);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                !out.status.success() && err.contains("stopped before it ended") && err.contains("--resume killed"),
                "{err}"
            );
        }
        first = false;
        if std::fs::read_to_string(d.join("killed/run.log")).is_ok_and(|l| l.contains("status: completed")) {
            break;
        }
    }
    // Go on to the end.
    for _ in 0..100 {
        let out = grains(&["run", "--resume", "killed"], &d);
        ok(&out);
        if std::fs::read_to_string(d.join("killed/run.log")).is_ok_and(|l| l.contains("status: completed")) {
            break;
        }
    }
    assert_eq!(kills, 10, "only {kills} kills landed inside the run");
    assert_same_run(&d.join("killed"), &full);
    assert!(temporaries(&d.join("killed")).is_empty(), "{:?}", temporaries(&d.join("killed")));
    let _ = std::fs::remove_dir_all(&d);
}

/// Wait until `path` exists.
fn wait_for(path: &Path, child: &mut std::process::Child) {
    let t = Instant::now();
    while !path.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before {}", path.display());
        assert!(t.elapsed() < Duration::from_secs(60), "no {} after a minute", path.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// SIGTERM: the run finishes its frame, writes a checkpoint, closes every file (no `.tmp`, the text
/// files in place, run.log saying what happened) and says how to resume; resumed, it is the run
/// done in one go.
#[cfg(unix)]
#[test]
fn sigterm_stops_cleanly_with_a_checkpoint_and_resumes_to_the_same_run() {
    let d = temp("term");
    let full = reference(&d, &scene(40000, 250, 0));
    let mut child = spawn(&["run", "drum.toml", "--out", "term"], &d);
    wait_for(&d.join("term/particles/particles_0004.vtp"), &mut child);
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + 15), "{err}");
    assert!(err.contains("interrupted by SIGTERM") && err.contains("grains run --resume term"), "{err}");
    let t = d.join("term");
    let log = std::fs::read_to_string(t.join("run.log")).unwrap();
    assert!(log.contains("status: interrupted by SIGTERM at step"), "{log}");
    for f in ["stats.csv", "motion_data.txt", "walls.csv", "particles.pvd"] {
        assert!(t.join(f).is_file(), "{f} missing after SIGTERM");
    }
    assert!(temporaries(&t).is_empty(), "{:?}", temporaries(&t));
    assert_eq!(std::fs::read_dir(t.join("checkpoints")).unwrap().count(), 1);
    ok(&grains(&["run", "--resume", "term"], &d));
    assert_same_run(&t, &full);
    let _ = std::fs::remove_dir_all(&d);
}

/// A write that fails part-way (here a directory in the way of a frame's temporary name, which
/// stops even root): exit 2 naming the file, a run.log that says where the run stopped and that the
/// last checkpoint is kept, no `.tmp` file, a series that names only frames on disk. With the
/// obstacle gone, `--resume` finishes the run as if nothing had happened.
#[test]
fn a_write_that_fails_part_way_leaves_a_log_the_checkpoint_and_no_temporary_file() {
    let d = temp("fail");
    let full = reference(&d, &scene(40000, 250, 1000));
    let mut child = spawn(&["run", "drum.toml", "--out", "fail"], &d);
    let f = d.join("fail");
    wait_for(&f.join("particles/particles_0001.vtp"), &mut child);
    let obstacle = f.join("particles/.particles_0030.vtp.tmp");
    std::fs::create_dir_all(&obstacle).unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("particles_0030.vtp"), "{err}");
    let log = std::fs::read_to_string(f.join("run.log")).unwrap();
    assert!(log.contains("status: stopped at step") && log.contains("the last checkpoint is at step"), "{log}");
    std::fs::remove_dir(&obstacle).unwrap();
    assert!(temporaries(&f).is_empty(), "{:?}", temporaries(&f));
    let pvd = std::fs::read_to_string(f.join("particles.pvd")).unwrap();
    for name in pvd.split("file=\"").skip(1).map(|s| &s[..s.find('"').unwrap()]) {
        assert!(f.join(name).is_file(), "particles.pvd names {name}, which is not on disk");
    }
    ok(&grains(&["run", "--resume", "fail"], &d));
    assert_same_run(&f, &full);
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 9, batch progress: with stderr not a terminal, status lines come every `--status-every`
/// seconds with the step, simulated time, steps/s, ETA, particles, contacts and largest overlap;
/// `run.log` is current while the run goes. The steps of successive lines grow, and each line's
/// simulated time is its step × Δt.
#[test]
fn a_batch_run_prints_status_lines_and_keeps_its_log_current() {
    let d = temp("status");
    std::fs::write(d.join("drum.toml"), scene(40000, 1000, 0)).unwrap();
    let mut child = spawn(&["run", "drum.toml", "--status-every", "0.05"], &d);
    let log = d.join("drum/run.log");
    wait_for(&log, &mut child);
    let text = std::fs::read_to_string(&log).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    assert!(text.contains("status: running: step "), "{text}");
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("step ")).collect();
    assert!(lines.len() >= 3, "{err}");
    let mut last = 0u64;
    for l in &lines {
        for word in ["steps/s", "eta ", "particles ", "contacts ", "max overlap "] {
            assert!(l.contains(word), "{l}");
        }
        let step: u64 = l["step ".len()..l.find('/').unwrap()].parse().unwrap();
        let t: f64 = l[l.find("t = ").unwrap() + 4..].split(' ').next().unwrap().parse().unwrap();
        assert!(step > last, "{err}");
        assert!((t - step as f64 * 3e-5).abs() <= 1e-6 * t.max(1e-9) + 1e-12, "{l}");
        last = step;
    }
    let _ = std::fs::remove_dir_all(&d);
}
