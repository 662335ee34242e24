//! `mend compile` and `mend ground` end to end.

mod common;

use common::{arg, mend, stderr, stdout, tmp};
use mend_test_support::{data, example};

#[test]
fn compiled_examples_are_realizable_under_cooperative_semantics() {
    for name in ["factory", "example1"] {
        let spec = tmp(&format!("{name}.structuredslugsplus"));
        let o = mend(&["compile", arg(&example(format!("{name}.toml"))), "-o", arg(&spec)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("wrote {}", spec.display())), "{}", stderr(&o));
        let o = mend(&["synth", arg(&spec), "--cooperativeGR1Strategy"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(stderr(&o).contains("RESULT: Specification is realizable."), "{name}: {}", stderr(&o));
    }
}

#[test]
fn compile_imports_an_env_repair_folder_and_takes_an_initial_state() {
    let files = data("fixtures/env_repair/three_violations/files.json");
    let o = mend(&["compile", arg(&files)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let env_init: Vec<&str> =
        text.split("[ENV_INIT]").nth(1).unwrap().lines().filter(|l| !l.is_empty() && !l.starts_with('!')).collect();
    let env_init = env_init.into_iter().take_while(|l| !l.starts_with('[')).collect::<Vec<_>>();
    assert_eq!(env_init, ["p_base_x4", "p_cone_x3", "p_cup_k2", "p_block_k1", "p_plate_k3"]);
    // The fixture's own initial state: every input false.
    let spec = tmp("three_violations.structuredslugsplus");
    let o = mend(&["compile", arg(&files), "--init", "", "-o", arg(&spec)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let check = mend(&["check", arg(&spec)]);
    assert!(stdout(&check).contains("inputs: 29"), "{}", stdout(&check));
    assert!(stdout(&check).contains("outputs: 8"), "{}", stdout(&check));
    let o = mend(&["compile", arg(&files), "--init", "p_cup_k9"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--init: `p_cup_k9` is not an input of three_violations"), "{}", stderr(&o));
}

#[test]
fn ground_prints_the_input_state_of_example1() {
    let poses = tmp("poses.json");
    std::fs::write(&poses, r#"{"objects": {"robot": [5, 1], "obs": [3.8, 0.5]}}"#).unwrap();
    let scen = example("example1.toml");
    let o = mend(&["ground", arg(&scen), "--poses", arg(&poses)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o), "p_robot_assm\np_obs_wlkwy\n");
    let o = mend(&["ground", arg(&scen), "--poses", arg(&poses), "--json"]);
    assert_eq!(stdout(&o), "{\"true_inputs\":[\"p_obs_wlkwy\",\"p_robot_assm\"]}\n");

    std::fs::write(&poses, r#"{"objects": {"robot": [9, 1], "obs": [3, 1]}}"#).unwrap();
    let o = mend(&["ground", arg(&scen), "--poses", arg(&poses)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("`robot` at [9.0, 1.0] is in none of its locations"), "{e}");
    assert!(e.contains("`obs` at [3.0, 1.0] is in 2 locations at once: aisle, wlkwy"), "{e}");
}

#[test]
fn malformed_scenarios_fail_with_file_line_and_entry() {
    let scen = data("scenarios/not_adjacent.toml");
    let o = mend(&["compile", arg(&scen)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "{}:14: skills.move1: path `assm -> load`: regions `assm` and `load` are not adjacent",
            scen.display()
        )),
        "{e}"
    );
    // The offending line is shown.
    assert!(e.contains("move1 = \"assm -> load\""), "{e}");
    let o = mend(&["compile", arg(&data("scenarios/missing.toml"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot read"), "{}", stderr(&o));
}
