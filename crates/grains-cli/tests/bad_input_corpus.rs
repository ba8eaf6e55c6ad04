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
