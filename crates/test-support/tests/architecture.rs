//! ARCHITECTURE.md's crate dependency table says what the Cargo.toml files
//! say: every workspace crate is listed once, with exactly the mend crates
//! it lists under `[dependencies]`.

use mend_test_support::repo;
use std::collections::BTreeMap;

type Deps = BTreeMap<String, Vec<String>>;

/// The rows between the table markers: `| crate | dep, dep |`.
fn documented() -> Deps {
    let text = std::fs::read_to_string(repo("ARCHITECTURE.md")).expect("ARCHITECTURE.md at the repository root");
    let begin = text.find("<!-- dependency-table:begin -->").expect("the table's begin marker");
    let end = text.find("<!-- dependency-table:end -->").expect("the table's end marker");
    let mut out = Deps::new();
    for line in text[begin..end].lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let [krate, deps] = cells[..] else { panic!("a table row has two cells: {line}") };
        if krate == "crate" || krate.starts_with("---") {
            continue;
        }
        let mut deps: Vec<String> =
            deps.split(',').map(str::trim).filter(|d| !d.is_empty()).map(String::from).collect();
        deps.sort();
        assert!(out.insert(krate.to_string(), deps).is_none(), "{krate} is listed twice");
    }
    out
}

/// `name` and the `mend-*` entries of `[dependencies]` of one Cargo.toml.
fn manifest(text: &str) -> (String, Vec<String>) {
    let mut section = "";
    let mut name = None;
    let mut deps = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line;
            continue;
        }
        let key = line.split(['=', '.', ' ']).next().unwrap_or("");
        if section == "[package]" && key == "name" {
            name = line.split('"').nth(1).map(String::from);
        }
        if section == "[dependencies]" && key.starts_with("mend-") {
            deps.push(key.to_string());
        }
    }
    deps.sort();
    (name.expect("a [package] name"), deps)
}

fn actual() -> Deps {
    let mut out = Deps::new();
    for entry in std::fs::read_dir(repo("crates")).expect("crates/") {
        let path = entry.expect("crates/ entry").path().join("Cargo.toml");
        if let Ok(text) = std::fs::read_to_string(&path) {
            let (name, deps) = manifest(&text);
            out.insert(name, deps);
        }
    }
    out
}

#[test]
fn the_dependency_table_equals_the_manifests() {
    assert_eq!(
        documented(),
        actual(),
        "ARCHITECTURE.md's dependency table (left) against the Cargo.toml files (right)"
    );
}

#[test]
fn the_manifest_reader_sees_only_dependencies() {
    let text = "[package]\nname = \"mend-x\"\n\n[dependencies]\nmend-a.workspace = true\nmend-b = { path = \"../b\" }\nserde = \"1\"\n\n[dev-dependencies]\nmend-c.workspace = true\n";
    assert_eq!(manifest(text), ("mend-x".to_string(), vec!["mend-a".to_string(), "mend-b".to_string()]));
}
