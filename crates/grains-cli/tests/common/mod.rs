//! What the binary's tests share: running `grains`, and a fresh folder per test.
#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `grains` binary with `args` in `cwd`.
pub fn grains(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grains")).args(args).current_dir(cwd).output().expect("grains runs")
}

/// An empty folder `grains-<group>-<pid>-<name>` in the temporary folder.
pub fn temp_in(group: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("grains-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
