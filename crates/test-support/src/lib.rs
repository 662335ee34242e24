//! What mend's tests share: where the repository's test data lives, the walk
//! over the spec corpus, and small scenarios used by several crates' unit
//! tests. A dev-dependency only (`publish = false`); it depends on no mend
//! crate, so any crate's tests can use it without a dependency cycle.

#![warn(missing_docs)]

pub mod scenarios;

use std::path::{Path, PathBuf};

/// A path relative to the repository root (the folder of the workspace's
/// `Cargo.toml`).
pub fn repo(rel: impl AsRef<Path>) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// A path under `tests/data/`.
pub fn data(rel: impl AsRef<Path>) -> PathBuf {
    repo("tests/data").join(rel)
}

/// A path under `examples/`.
pub fn example(name: impl AsRef<Path>) -> PathBuf {
    repo("examples").join(name)
}

/// The file extensions of the three Slugs formats mend reads.
pub const SPEC_EXTENSIONS: [&str; 3] = ["slugsin", "structuredslugs", "structuredslugsplus"];

/// Whether `p` names a spec file by its extension.
pub fn is_spec_file(p: &Path) -> bool {
    p.extension().and_then(|e| e.to_str()).is_some_and(|e| SPEC_EXTENSIONS.contains(&e))
}

/// Every spec file below `root`, sorted; folders named `expected` (Slugs'
/// outputs) are skipped.
///
/// # Panics
/// When a folder cannot be read: the test data is part of the repository.
pub fn spec_files(root: impl AsRef<Path>) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.as_ref().to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("test data {}: {e}", dir.display()));
        for entry in entries {
            let p = entry.unwrap_or_else(|e| panic!("test data {}: {e}", dir.display())).path();
            if p.is_dir() {
                if !p.ends_with("expected") {
                    stack.push(p);
                }
            } else if is_spec_file(&p) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corpus_is_found_and_expected_outputs_are_not_specs() {
        let files = spec_files(data(""));
        assert!(files.len() > 100, "found {} specs", files.len());
        assert!(files.iter().all(|p| !p.components().any(|c| c.as_os_str() == "expected")));
        assert!(example("factory.toml").is_file());
    }
}
