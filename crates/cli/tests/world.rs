//! `mend compile` and `mend ground` end to end.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn mend(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mend")).args(args).env("NO_COLOR", "1").output().expect("mend runs")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mend-world-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn compiled_examples_are_realizable_under_cooperative_semantics() {
    for name in ["factory", "example1"] {
        let spec = tmp(&format!("{name}.structuredslugsplus"));
        let o = mend(&["compile", p(&repo(&format!("examples/{name}.toml"))), "-o", p(&spec)]);
        assert_eq!(o.status.code(), Some(0), "{}", err(&o));
        assert!(err(&o).contains(&format!("wrote {}", spec.display())), "{}", err(&o));
        let o = mend(&["synth", p(&spec), "--cooperativeGR1Strategy"]);
        assert_eq!(o.status.code(), Some(0), "{}", err(&o));
        assert!(err(&o).contains("RESULT: Specification is realizable."), "{name}: {}", err(&o));
    }
}

#[test]
fn compile_imports_an_env_repair_folder_and_takes_an_initial_state() {
    let files = repo("tests/data/fixtures/env_repair/three_violations/files.json");
    let o = mend(&["compile", p(&files)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    let env_init: Vec<&str> =
        text.split("[ENV_INIT]").nth(1).unwrap().lines().filter(|l| !l.is_empty() && !l.starts_with('!')).collect();
    let env_init = env_init.into_iter().take_while(|l| !l.starts_with('[')).collect::<Vec<_>>();
    assert_eq!(env_init, ["p_base_x4", "p_cone_x3", "p_cup_k2", "p_block_k1", "p_plate_k3"]);
    // The fixture's own initial state: every input false.
    let spec = tmp("three_violations.structuredslugsplus");
    let o = mend(&["compile", p(&files), "--init", "", "-o", p(&spec)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let check = mend(&["check", p(&spec)]);
    assert!(out(&check).contains("inputs: 29"), "{}", out(&check));
    assert!(out(&check).contains("outputs: 8"), "{}", out(&check));
    let o = mend(&["compile", p(&files), "--init", "p_cup_k9"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("--init: `p_cup_k9` is not an input of three_violations"), "{}", err(&o));
}

#[test]
fn ground_prints_the_input_state_of_example1() {
    let poses = tmp("poses.json");
    std::fs::write(&poses, r#"{"objects": {"robot": [5, 1], "obs": [3.8, 0.5]}}"#).unwrap();
    let scen = repo("examples/example1.toml");
    let o = mend(&["ground", p(&scen), "--poses", p(&poses)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(out(&o), "p_robot_assm\np_obs_wlkwy\n");
    let o = mend(&["ground", p(&scen), "--poses", p(&poses), "--json"]);
    assert_eq!(out(&o), "{\"true_inputs\":[\"p_obs_wlkwy\",\"p_robot_assm\"]}\n");

    std::fs::write(&poses, r#"{"objects": {"robot": [9, 1], "obs": [3, 1]}}"#).unwrap();
    let o = mend(&["ground", p(&scen), "--poses", p(&poses)]);
    assert_eq!(o.status.code(), Some(1));
    let e = err(&o);
    assert!(e.contains("`robot` at [9.0, 1.0] is in none of its locations"), "{e}");
    assert!(e.contains("`obs` at [3.0, 1.0] is in 2 locations at once: aisle, wlkwy"), "{e}");
}

#[test]
fn malformed_scenarios_fail_with_file_line_and_entry() {
    let scen = repo("tests/data/scenarios/not_adjacent.toml");
    let o = mend(&["compile", p(&scen)]);
    assert_eq!(o.status.code(), Some(1));
    let e = err(&o);
    assert!(
        e.contains(&format!(
            "{}:14: skills.move1: path `assm -> load`: regions `assm` and `load` are not adjacent",
            scen.display()
        )),
        "{e}"
    );
    // The offending line is shown.
    assert!(e.contains("move1 = \"assm -> load\""), "{e}");
    let o = mend(&["compile", p(&repo("tests/data/scenarios/missing.toml"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("cannot read"), "{}", err(&o));
}
