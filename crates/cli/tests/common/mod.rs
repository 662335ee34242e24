//! What the end-to-end tests of the `mend` binary share. Each test file is
//! its own binary and uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use mend_test_support::repo;

/// The `mend` binary, with colours off so messages compare as plain text.
pub fn command() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mend"));
    cmd.env("NO_COLOR", "1");
    cmd
}

/// Runs `mend ARGS` from the crate's folder.
pub fn mend(args: &[&str]) -> Output {
    command().args(args).output().expect("mend runs")
}

/// Runs `mend ARGS` from `dir`.
pub fn mend_in(dir: &Path, args: &[&str]) -> Output {
    command().args(args).current_dir(dir).output().expect("mend runs")
}

/// Runs `mend ARGS` from the repository root, where the paths the examples
/// and logs record resolve.
pub fn mend_at_root(args: &[&str]) -> Output {
    mend_in(&repo(""), args)
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A path as a command-line argument (the test paths are UTF-8).
pub fn arg(path: &Path) -> &str {
    path.to_str().expect("test paths are UTF-8")
}

/// A fresh folder of this test binary, named by `tag`.
pub fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mend-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A file in the scratch folder of this test binary.
pub fn tmp(name: &str) -> PathBuf {
    temp_dir("scratch").join(name)
}
