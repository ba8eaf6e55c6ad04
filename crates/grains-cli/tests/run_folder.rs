//! A run folder is always one run (issue 9, item 1): B2 (a second run into a folder), B3 (`--out .`
//! over the user's own files), B6 (a killed run's files beside a new run) and B7 (two runs at once).
//! Each test runs the real binary in a folder of its own.

mod common;
use common::grains;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn temp(name: &str) -> PathBuf {
    common::temp_in("folder", name)
}

/// One sphere resting on a floor, `steps` steps, a frame every `every` steps (motion rows every
/// step, or every 100,000 steps in a long run).
fn scene(steps: u64, every: u64) -> String {
    let motion_every = if steps > 1_000_000 { 100_000 } else { 1 };
    format!(
        r#"[simulation]
time_step = 1e-5
steps = {steps}
gravity = [0.0, -9.81, 0.0]

[[material]]
name = "m"
density = 1000.0
normal_stiffness = 1e4
restitution = 0.5
sliding_friction = 0.3

[[wall]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]

[[particle]]
radius = 0.01
position = [0.0, 0.01, 0.0]
velocity = [0.1, 0.0, 0.0]

[output]
output_frequency = {every}
motion_every = {motion_every}
"#
    )
}

/// Every file and folder under `dir` (relative, `/` separators, folders ending in `/`), with the
/// bytes of each file.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((d, prefix)) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let name = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type().unwrap().is_dir() {
                stack.push((e.path(), format!("{name}/")));
                out.insert(format!("{name}/"), Vec::new());
            } else {
                out.insert(name, std::fs::read(e.path()).unwrap());
            }
        }
    }
    out
}

fn names(dir: &Path) -> Vec<String> {
    snapshot(dir).into_keys().collect()
}

/// The paths `dir/.grains-manifest` lists, read here without grains' reader: a header line, then
/// one path a line.
fn manifest(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(".grains-manifest")).expect("a manifest");
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("# grains run folder manifest"), "{text}");
    lines.map(String::from).collect()
}

/// The folder holds exactly what its manifest lists, with the lock and the manifest.
fn assert_only_the_listed_files(dir: &Path) {
    let mut want = manifest(dir);
    want.push(".grains.lock".into());
    want.push(".grains-manifest".into());
    want.sort();
    assert_eq!(names(dir), want, "the folder against its manifest");
}

/// The last step in `stats.csv`.
fn last_stats_step(dir: &Path) -> u64 {
    let text = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
    text.lines().last().unwrap().split(',').next().unwrap().parse().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A long run (kill it when done with it).
struct LongRun(Child);

impl LongRun {
    fn start(cwd: &Path, args: &[&str]) -> LongRun {
        let child = Command::new(env!("CARGO_BIN_EXE_grains"))
            .args(args)
            .current_dir(cwd)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        LongRun(child)
    }

    /// Wait until `path` exists (at most a minute).
    fn wait_for(&mut self, path: &Path) {
        let t0 = Instant::now();
        while !path.exists() {
            assert!(self.0.try_wait().unwrap().is_none(), "the long run ended before {} appeared", path.display());
            assert!(t0.elapsed() < Duration::from_secs(60), "{} did not appear", path.display());
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// SIGKILL, as an out-of-memory killer or a batch system's time limit would.
    fn kill(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for LongRun {
    fn drop(&mut self) {
        self.kill();
    }
}

/// B2: a second run into a folder is refused (exit 2) and changes nothing; with `--force` the
/// earlier run's files — frames past the new run's last, plots/, view.py, render/, blender/ — are
/// gone, and the folder holds only the new run's files.
#[test]
fn b2_a_second_run_is_refused_and_force_leaves_only_the_new_run() {
    let d = temp("b2");
    std::fs::write(d.join("long.toml"), scene(300, 20)).unwrap();
    std::fs::write(d.join("short.toml"), scene(40, 20)).unwrap();
    let out = grains(&["run", "long.toml", "--out", "run"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let run = d.join("run");
    for args in [["plot", "run"], ["paraview", "run"]] {
        let out = grains(&args, &d);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
    }
    // What `grains render` and `grains export blender` leave (their own tests cover how).
    std::fs::create_dir_all(run.join("render")).unwrap();
    std::fs::write(run.join("render/frame_0000.png"), b"png").unwrap();
    std::fs::create_dir_all(run.join("blender")).unwrap();
    std::fs::write(run.join("blender/open.py"), b"py").unwrap();
    for f in ["view.py", "plots/", "particles/particles_0015.vtp", "output/ptcl_0014.vtk", "motion_data.txt"] {
        assert!(run.join(f).exists(), "{f} missing after the first run");
    }
    let before = snapshot(&run);

    let out = grains(&["run", "short.toml", "--out", "run"], &d);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("the run folder run already holds a grains run") && err.contains("--force"), "{err}");
    assert!(snapshot(&run) == before, "a refused run changed the folder");

    let out = grains(&["run", "short.toml", "--out", "run", "--force"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for gone in ["view.py", "plots/", "render/", "blender/", "particles/particles_0003.vtp", "output/ptcl_0002.vtk"] {
        assert!(!run.join(gone).exists(), "{gone} of the earlier run is still there");
    }
    // 40 steps, a frame every 20: .vtp frames at steps 0, 20, 40; legacy frames at 0 and 20.
    let vtp: Vec<String> = names(&run).into_iter().filter(|n| n.starts_with("particles/particles_")).collect();
    assert_eq!(vtp, ["particles/particles_0000.vtp", "particles/particles_0001.vtp", "particles/particles_0002.vtp"]);
    assert_eq!(last_stats_step(&run), 40);
    assert_only_the_listed_files(&run);
}

/// B3: `--out .` in a folder that holds the user's own `scene.toml` and `run.log` is refused, with
/// or without `--force`, and leaves them byte for byte; with only unrelated files of the user's,
/// `--force` runs beside them and never touches them, also when it replaces its own earlier run.
#[test]
fn b3_a_run_never_overwrites_the_users_own_files() {
    let d = temp("b3");
    std::fs::write(d.join("other.toml"), scene(40, 20)).unwrap();
    std::fs::write(d.join("scene.toml"), "# my own scene\n").unwrap();
    std::fs::write(d.join("run.log"), "my own notes\n").unwrap();
    let before = snapshot(&d);
    let out = grains(&["run", "other.toml", "--out", "."], &d);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("grains did not write") && err.contains("scene.toml"), "{err}");
    assert!(snapshot(&d) == before, "a refused run changed the folder");
    let out = grains(&["run", "other.toml", "--out", ".", "--force"], &d);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("run.log, scene.toml") && err.contains("move them away"), "{err}");
    assert!(snapshot(&d) == before, "--force changed the user's files");

    // Only files a run does not write: refused without --force, run beside them with it.
    let e = temp("b3-beside");
    std::fs::write(e.join("other.toml"), scene(40, 20)).unwrap();
    std::fs::create_dir_all(e.join("data")).unwrap();
    std::fs::write(e.join("data/keep.csv"), "1,2,3\n").unwrap();
    let out = grains(&["run", "other.toml", "--out", "."], &e);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("data/") && err.contains("other.toml") && err.contains("--force"), "{err}");
    let mine = snapshot(&e);
    for _ in 0..2 {
        let out = grains(&["run", "other.toml", "--out", ".", "--force"], &e);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let now = snapshot(&e);
        for (name, bytes) in &mine {
            assert!(now.get(name) == Some(bytes), "{name} changed");
        }
        assert!(now.contains_key("particles.pvd") && now.contains_key("scene.toml"));
        // Everything else is the run's.
        let mut want = manifest(&e);
        want.extend([".grains.lock", ".grains-manifest"].map(String::from));
        want.extend(mine.keys().cloned());
        want.sort();
        assert_eq!(now.into_keys().collect::<Vec<_>>(), want);
    }
    let out = grains(&["run", "other.toml", "--out", "."], &e);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("already holds a grains run (")
            && err.contains("beside files grains did not write (data/, other.toml)"),
        "{err}"
    );

    // The home folder is never a run folder, even empty of the run's names and with --force.
    let h = temp("b3-home");
    std::fs::write(h.join("other.toml"), scene(40, 20)).unwrap();
    let before = snapshot(&h);
    let out = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(["run", "other.toml", "--out", ".", "--force"])
        .current_dir(&h)
        .env("HOME", &h)
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("home folder"), "{err}");
    assert!(snapshot(&h) == before);
}

/// B6: a run killed part-way leaves its manifest; the next run into the folder is refused, and
/// `--force` removes every file of the killed run (frames, stats.csv, motion_data.txt and their
/// temporary files), so nothing of it is read beside the new run.
#[test]
fn b6_a_killed_runs_files_never_sit_beside_a_new_run() {
    let d = temp("b6");
    std::fs::write(d.join("long.toml"), scene(200_000_000, 500)).unwrap();
    std::fs::write(d.join("short.toml"), scene(40, 20)).unwrap();
    let run = d.join("run");
    let mut long = LongRun::start(&d, &["run", "long.toml", "--out", "run"]);
    long.wait_for(&run.join("particles.pvd"));
    long.wait_for(&run.join("output").join(format!("ptcl_{:06}.vtk", 3)));
    long.kill();
    let killed = names(&run);
    for f in [".stats.csv.tmp", ".motion_data.txt.tmp", "particles/", "scene.toml"] {
        assert!(killed.iter().any(|n| n == f), "the killed run left no {f}: {killed:?}");
    }
    assert!(!killed.iter().any(|n| n == "run.log"), "{killed:?}");

    let out = grains(&["run", "short.toml", "--out", "run"], &d);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("already holds a grains run") && err.contains("--force"), "{err}");
    assert_eq!(names(&run), killed, "a refused run changed the folder");

    let out = grains(&["run", "short.toml", "--out", "run", "--force"], &d);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let now = names(&run);
    assert!(!now.iter().any(|n| n.ends_with(".tmp")), "{now:?}");
    assert!(!now.iter().any(|n| n.contains("_00000")), "a frame of the killed run is left: {now:?}");
    assert_eq!(last_stats_step(&run), 40);
    let motion = std::fs::read_to_string(run.join("motion_data.txt")).unwrap();
    assert_eq!(motion.lines().count(), 1 + 41, "the motion rows of the new run alone");
    assert_only_the_listed_files(&run);
}

/// B7: a folder locked by another run (here: by this test, holding `.grains.lock` as grains does)
/// is refused at once with exit 2, naming the pid, with or without `--force`, and nothing is written.
/// A real second run beside a running one is refused the same way.
#[test]
fn b7_a_folder_in_use_is_refused_and_left_alone() {
    let d = temp("b7");
    std::fs::write(d.join("s.toml"), scene(40, 20)).unwrap();
    let run = d.join("run");
    std::fs::create_dir_all(&run).unwrap();
    let lock = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(run.join(".grains.lock"))
        .unwrap();
    lock.try_lock().expect("the test takes the lock");
    std::fs::write(run.join(".grains.lock"), format!("{}\n", std::process::id())).unwrap();
    let before = snapshot(&run);
    for force in [false, true] {
        let mut args = vec!["run", "s.toml", "--out", "run"];
        if force {
            args.push("--force");
        }
        let t0 = Instant::now();
        let out = grains(&args, &d);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("in use by another grains run") && err.contains(&format!("pid {}", std::process::id())),
            "{err}"
        );
        assert!(t0.elapsed() < Duration::from_secs(10), "refused at once, not after waiting");
        assert!(snapshot(&run) == before, "a refused run wrote into the folder");
    }
    drop(lock);

    // Two real runs: the second is refused while the first goes on, and the first is unharmed.
    let e = temp("b7-two");
    std::fs::write(e.join("long.toml"), scene(200_000_000, 500)).unwrap();
    std::fs::write(e.join("s.toml"), scene(40, 20)).unwrap();
    let mut long = LongRun::start(&e, &["run", "long.toml", "--out", "run"]);
    long.wait_for(&e.join("run/particles.pvd"));
    let pid = long.0.id();
    let out = grains(&["run", "s.toml", "--out", "run", "--force"], &e);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("in use by another grains run (pid {pid})")), "{err}");
    assert!(long.0.try_wait().unwrap().is_none(), "the first run goes on");
    let scene_toml = std::fs::read_to_string(e.join("run/scene.toml")).unwrap();
    assert!(scene_toml.contains("steps = 200000000"), "the first run's scene is still there");
    long.kill();
    // Its lock went with it: the folder can be replaced now.
    let out = grains(&["run", "s.toml", "--out", "run", "--force"], &e);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_only_the_listed_files(&e.join("run"));
}
