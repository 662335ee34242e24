//! The benchmark corpus as the solver tests see it: loading specs, Slugs'
//! verdicts from MANIFEST.tsv, and the expected outputs of `expected/`
//! matched to their specs.

#![allow(dead_code)]

pub mod checks;

use mend_logic::{parse_str, Format, Spec};
use mend_test_support::data;
use std::path::{Path, PathBuf};

pub fn bench_dir() -> PathBuf {
    data("benchmarks")
}

pub fn load(p: &Path) -> Spec {
    let text = std::fs::read_to_string(p).unwrap();
    parse_str(&p.display().to_string(), &text, Format::from_extension(p).unwrap()).unwrap()
}

/// One decided row of MANIFEST.tsv (rows where Slugs timed out are left out).
pub struct Row {
    pub path: PathBuf,
    pub cooperative: bool,
    pub realizable: bool,
    pub seconds: f64,
}

pub fn manifest() -> Vec<Row> {
    let text = std::fs::read_to_string(bench_dir().join("MANIFEST.tsv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            if f.len() < 4 {
                return None;
            }
            let realizable = match f[2] {
                "realizable" => true,
                "unrealizable" => false,
                _ => return None,
            };
            Some(Row {
                path: bench_dir().join(f[0]),
                cooperative: f[1] == "cooperative",
                realizable,
                seconds: f[3].parse().ok()?,
            })
        })
        .collect()
}

/// `(spec, expected file, suffix)` for every file under `expected/` whose
/// name is a spec's name plus one of `suffixes`, sorted. `expected/A/B.x.json`
/// belongs to `A/B.x`; `expected/fixtures/...` to the repo's `tests/data/fixtures/...`.
pub fn expected_outputs(suffixes: &[&'static str]) -> Vec<(PathBuf, PathBuf, &'static str)> {
    let root = bench_dir().join("expected");
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            let Some((stem, suffix)) =
                suffixes.iter().find_map(|s| name.strip_suffix(s).map(|stem| (stem.to_string(), *s)))
            else {
                continue;
            };
            let rel = p.parent().unwrap().strip_prefix(&root).unwrap();
            let spec =
                if rel.starts_with("fixtures") { data(rel).join(&stem) } else { bench_dir().join(rel).join(&stem) };
            out.push((spec, p, suffix));
        }
    }
    out.sort();
    out
}

/// (spec, expected JSON, cooperative) for every expected strategy.
pub fn expected_jsons() -> Vec<(PathBuf, PathBuf, bool)> {
    expected_outputs(&[".standard.json", ".cooperative.json"])
        .into_iter()
        .map(|(spec, json, suffix)| (spec, json, suffix == ".cooperative.json"))
        .collect()
}
