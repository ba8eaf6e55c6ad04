//! The bad-input corpus (issue 9): every scene in `tests/bad-input/` at the repository root, run
//! through the real binary, must be refused with exit status 2, no panic, a message holding every
//! fragment of its `.expect` file (file and line, key, reason), and nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Fewest cases the corpus may hold (issue 9 asks for at least 60).
const MIN_CASES: usize = 60;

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
