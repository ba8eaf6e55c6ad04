//! The bad-input corpus (issue 9): every scene in `tests/bad-input/` at the repository root, run
//! through the real binary, must be refused with exit status 2, no panic, a message holding every
//! fragment of its `.expect` file (file and line, key, reason), and nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Fewest cases the corpus may hold (issue 9 asks for at least 60).
const MIN_CASES: usize = 60;

/// serde and toml phrases no message may hold (issue 9: "expected u64" for `steps = 3e4`).
const JARGON: &[&str] = &[
    "expected u64",
    "expected f64",
    "expected i64",
    "expected usize",
    "invalid type",
    "invalid value",
    "floating point `",
    "did not match any variant",
    "unknown field",
    "missing field",
    "sequence",
    "expected a map",
    "struct ",
];

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad-input")
}

fn cases() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(corpus())
        .expect("tests/bad-input exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn the_corpus_holds_at_least_60_cases_each_with_its_expectation() {
    let cases = cases();
    assert!(cases.len() >= MIN_CASES, "the corpus holds {} cases, fewer than {MIN_CASES}", cases.len());
    for c in &cases {
        let expect = c.with_extension("expect");
        let text = std::fs::read_to_string(&expect).unwrap_or_else(|e| panic!("{}: {e}", expect.display()));
        assert!(text.lines().filter(|l| !l.trim().is_empty()).count() >= 2, "{}: too few fragments", expect.display());
    }
}

#[test]
fn every_bad_input_is_refused_with_exit_2_its_message_and_nothing_written() {
    let tmp = std::env::temp_dir().join(format!("grains-bad-input-corpus-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    let cases = cases();
    for case in &cases {
        let name = case.file_name().unwrap().to_string_lossy().into_owned();
        let out = tmp.join(format!("out-{name}"));
        let r = Command::new(env!("CARGO_BIN_EXE_grains"))
            .arg("run")
            .arg(case)
            .arg("--out")
            .arg(&out)
            .current_dir(&tmp)
            .output()
            .expect("the binary starts");
        let stderr = String::from_utf8_lossy(&r.stderr);
        let mut why = Vec::new();
        if r.status.code() != Some(2) {
            why.push(format!("exit status {:?}, not 2", r.status.code()));
        }
        if stderr.contains("panicked") {
            why.push("it panicked".to_string());
        }
        let expect = std::fs::read_to_string(case.with_extension("expect")).unwrap_or_default();
        for frag in expect.lines().map(str::trim).filter(|l| !l.is_empty()) {
            if !stderr.contains(frag) {
                why.push(format!("the message lacks `{frag}`"));
            }
        }
        // serde's own words mean nothing to someone writing a scene.
        for jargon in JARGON {
            if stderr.contains(jargon) {
                why.push(format!("the message says `{jargon}`"));
            }
        }
        if out.exists() {
            why.push(format!("it wrote {}", out.display()));
        }
        if !why.is_empty() {
            failures.push(format!("{name}: {}\n  stderr: {}", why.join("; "), stderr.trim()));
        }
    }
    // Nothing may appear in the working folder either.
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().map(|e| e.unwrap().file_name()).collect();
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(left.is_empty(), "the runs wrote {left:?}");
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

/// Scenes at the edges of every accepted range (radius 1e3 m and 1e-9 m, positions at ±1e9 m,
/// speeds 1e5 m/s, spins 1e8 rad/s, densities and stiffnesses at both ends, gravity 1e9 m/s²)
/// run with finite numbers in stats.csv (issue 9, B13: nothing accepted may give inf or NaN).
#[test]
fn scenes_at_the_edges_of_the_accepted_ranges_give_finite_stats() {
    let tmp = std::env::temp_dir().join(format!("grains-edges-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let scene = |density: &str, k_n: &str| {
        format!(
            "[simulation]\ntime_step = 1e-6\nsteps = 50\ngravity = [0, -1e9, 0]\n\
             [[material]]\nname = \"m\"\ndensity = {density}\nnormal_stiffness = {k_n}\nrestitution = 0.0\n\
             sliding_friction = 1e6\nrolling_friction = 1e6\n\
             [[wall]]\npoint = [0, -1e9, 0]\nnormal = [0, 1, 0]\n\
             [[particle]]\nradius = 1e3\nposition = [1e9, 1e9, 1e9]\nvelocity = [1e5, -1e5, 1e5]\n\
             angular_velocity = [1e8, 1e8, -1e8]\n\
             [[particle]]\nradius = 1e3\nposition = [-1e9, -0.99e9, -1e9]\nvelocity = [-1e5, -1e5, -1e5]\n\
             angular_velocity = [-1e8, 1e8, -1e8]\n\
             [[particle]]\nradius = 1e3\nposition = [0, 0, 0]\nvelocity = [1e5, 0, 0]\n\
             [[particle]]\nradius = 1e3\nposition = [2001, 0, 0]\nvelocity = [-1e5, 0, 0]\n\
             angular_velocity = [0, 0, 1e8]\n\
             [[particle]]\nradius = 1e-9\nposition = [0, 1e6, 0]\nvelocity = [1e5, 1e5, 1e5]\n\
             angular_velocity = [1e8, 1e8, 1e8]\n\
             [output]\nstats_every = 1\n"
        )
    };
    for (i, (density, k_n)) in
        [("1e20", "1e20"), ("1e-6", "1e20"), ("1e20", "1e-300"), ("1e-6", "1e-300")].iter().enumerate()
    {
        let file = tmp.join(format!("edge{i}.toml"));
        std::fs::write(&file, scene(density, k_n)).unwrap();
        let out = tmp.join(format!("out{i}"));
        let r = Command::new(env!("CARGO_BIN_EXE_grains"))
            .args(["run", "--allow-unstable", "--out"])
            .arg(&out)
            .arg(&file)
            .current_dir(&tmp)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(!stderr.contains("panicked"), "{density}, {k_n}: {stderr}");
        // A physics failure (exit 3) may stop such a run; what it wrote must still be finite.
        assert!(matches!(r.status.code(), Some(0) | Some(3)), "{density}, {k_n}: {stderr}");
        let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
        assert!(stats.lines().count() > 1, "{stats}");
        for line in stats.lines().skip(1) {
            for v in line.split(',') {
                let x: f64 = v.parse().unwrap_or_else(|_| panic!("{density}, {k_n}: `{v}` in {line}"));
                assert!(x.is_finite(), "{density}, {k_n}: {line}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

/// B11 through the binary: the time step the refusal of the corpus's tiny-restitution case suggests
/// is itself accepted, and the run completes.
#[test]
fn the_time_step_a_refusal_suggests_runs() {
    let case = corpus().join("03-b11-tiny-restitution-time-step.toml");
    let text = std::fs::read_to_string(&case).unwrap();
    let tmp = std::env::temp_dir().join(format!("grains-b11-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let run = |file: &Path| {
        Command::new(env!("CARGO_BIN_EXE_grains"))
            .arg("run")
            .arg(file)
            .arg("--out")
            .arg(tmp.join("out"))
            .current_dir(&tmp)
            .output()
            .unwrap()
    };
    let r = run(&case);
    let e = String::from_utf8_lossy(&r.stderr).into_owned();
    assert_eq!(r.status.code(), Some(2), "{e}");
    let at = e.find("use Δt ≤ ").expect("a suggestion") + "use Δt ≤ ".len();
    let suggested: f64 = e[at..].split_whitespace().next().unwrap().parse().unwrap();
    assert!(suggested > 0.0 && suggested < 1e-3, "{e}");
    let line = text.lines().find(|l| l.starts_with("time_step")).unwrap();
    let fixed = tmp.join("fixed.toml");
    std::fs::write(&fixed, text.replacen(line, &format!("time_step = {suggested:e}"), 1)).unwrap();
    let r = run(&fixed);
    assert_eq!(r.status.code(), Some(0), "Δt = {suggested:e} s: {}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&tmp);
}

/// The damaged checkpoints of `tests/bad-input/checkpoints/` (issue 9: "a corrupt checkpoint"),
/// and two made here from a real one (another scene's, and one whose payload is garbage behind a
/// correct checksum): each alone in a stopped run's folder, `grains run --resume` must refuse with
/// exit 2, no panic, its fragments in the message, and the folder left as it was.
#[test]
fn every_damaged_checkpoint_is_reported_and_changes_nothing() {
    let tmp = std::env::temp_dir().join(format!("grains-bad-checkpoints-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let dir = corpus().join("checkpoints");
    let grains =
        |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_grains")).args(args).current_dir(&tmp).output().unwrap();
    let scene = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    std::fs::write(tmp.join("small.toml"), &scene).unwrap();
    std::fs::write(tmp.join("other.toml"), scene.replace("restitution = 0.9", "restitution = 0.8")).unwrap();
    for s in ["small", "other"] {
        let out = grains(&["run", &format!("{s}.toml"), "--stop-at", "1000"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let ckpt = |run: &str| tmp.join(run).join("checkpoints/checkpoint_000000001000.ckpt");
    let good = std::fs::read(ckpt("small")).unwrap();
    let mut cases: Vec<(String, Vec<u8>, Vec<String>)> = Vec::new();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ckpt"))
        .collect();
    names.sort();
    for p in names {
        let expect = std::fs::read_to_string(p.with_extension("expect")).unwrap();
        let frags = expect.lines().filter(|l| !l.trim().is_empty()).map(str::to_string).collect();
        cases.push((p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap(), frags));
    }
    assert!(cases.len() >= 6, "only {} damaged checkpoints in the corpus", cases.len());
    cases.push(("another scene's".into(), std::fs::read(ckpt("other")).unwrap(), vec!["another scene.toml".into()]));
    let mut garbage = good.clone();
    for (k, b) in garbage[40..].iter_mut().enumerate() {
        *b = (k as u8).wrapping_mul(37) ^ 0xa5;
    }
    let crc = grains_crc(&garbage[40..]);
    garbage[36..40].copy_from_slice(&crc.to_le_bytes());
    cases.push(("garbage payload".into(), garbage, vec!["the file is damaged".into()]));
    let snapshot = |d: &Path| -> Vec<(PathBuf, Vec<u8>)> {
        let mut v: Vec<(PathBuf, Vec<u8>)> =
            walk(d).into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect();
        v.sort();
        v
    };
    for (name, bytes, frags) in cases {
        std::fs::write(ckpt("small"), &bytes).unwrap();
        let before = snapshot(&tmp.join("small"));
        let out = grains(&["run", "--resume", "small"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        for f in &frags {
            assert!(err.contains(f.as_str()), "{name}: no '{f}' in: {err}");
        }
        assert!(snapshot(&tmp.join("small")) == before, "{name}: the run folder changed");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

/// CRC-32 (IEEE), bit by bit: an independent check of the header's checksum field.
fn grains_crc(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xedb8_8320 } else { c >> 1 };
        }
    }
    !c
}

/// Every file under `d` but the folder's lock and manifest.
fn walk(d: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(d).unwrap().flatten() {
        let p = e.path();
        if p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".grains")) {
            continue;
        }
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
