//! The env_repair input folder `three_violations`, imported and compiled,
//! gives a spec whose every section is logically equivalent to the one
//! env_repair generated for it.

mod common;

use common::{differing_sections, fixture};
use mend_logic::{Format, Node, Section, Spec};
use mend_world::{compile_at, import_files_json, InputState};

fn expected() -> Spec {
    mend_logic::read_spec(&fixture("spec.structuredslugsplus"), Format::StructuredSlugsPlus).unwrap()
}

/// The fixture's `[ENV_INIT]` as an input state (one literal per line).
fn env_init_of(spec: &Spec) -> InputState {
    let mut s = InputState::new();
    for f in spec.formulas(Section::EnvInit) {
        if let Node::Var(l) = f.formula.node() {
            s.set(spec.vars.name(l.var), true);
        }
    }
    s
}

fn names(spec: &Spec, kind: mend_logic::VarKind) -> std::collections::BTreeSet<String> {
    spec.vars.of_kind(kind).into_iter().map(|v| spec.vars.name(v).to_string()).collect()
}

#[test]
fn every_section_is_equivalent_to_env_repairs_spec() {
    let scen = import_files_json(&fixture("files.json"), None).unwrap();
    let expected = expected();
    let compiled = compile_at(&scen, &env_init_of(&expected)).unwrap();
    for kind in [mend_logic::VarKind::Input, mend_logic::VarKind::Output] {
        assert_eq!(names(&compiled.spec, kind), names(&expected, kind));
    }
    assert_eq!(differing_sections(&compiled.spec, &expected).unwrap(), Vec::<Section>::new());
}

#[test]
fn the_comparison_notices_a_missing_assumption_and_a_changed_skill() {
    let mut scen = import_files_json(&fixture("files.json"), None).unwrap();
    let expected = expected();
    let init = env_init_of(&expected);
    scen.task.assumptions.pop();
    let compiled = compile_at(&scen, &init).unwrap();
    assert_eq!(differing_sections(&compiled.spec, &expected).unwrap(), vec![Section::EnvTransHard]);

    let mut scen = import_files_json(&fixture("files.json"), None).unwrap();
    let last = scen.skills[0].steps.len() - 1;
    scen.skills[0].steps[last].posts[0].set("p_base_x4", false);
    scen.skills[0].steps[last].posts[0].set("p_base_x3", true);
    scen.skills[0].finals = scen.skills[0].steps[last].posts.clone();
    let compiled = compile_at(&scen, &init).unwrap();
    let diff = differing_sections(&compiled.spec, &expected).unwrap();
    assert!(diff.contains(&Section::EnvTrans), "{diff:?}");
}

#[test]
fn the_default_initial_state_comes_from_spec_json() {
    let scen = import_files_json(&fixture("files.json"), None).unwrap();
    let init = scen.initial_state().unwrap();
    assert_eq!(init, InputState::from_true(["p_cup_k2", "p_cone_x3", "p_base_x4", "p_block_k1", "p_plate_k3"]));
    assert_eq!(scen.robot().map(|o| o.name.as_str()), Some("base"));
    assert!(!scen.repair.not_allowed_frame);
}

#[test]
fn a_base_dir_resolves_env_repairs_relative_paths() {
    // files.json says `inputs/three_violations/...`: a folder holding
    // `inputs/three_violations/` as env_repair's `scripts/` does.
    let root = std::env::temp_dir().join(format!("mend-world-basedir-{}", std::process::id()));
    let inputs = root.join("inputs/three_violations");
    std::fs::create_dir_all(inputs.join("abstraction")).unwrap();
    for f in ["spec.json", "opts.json"] {
        std::fs::copy(fixture(f), inputs.join(f)).unwrap();
    }
    for f in ["locations", "objects", "skills", "user_inputs"] {
        let name = format!("abstraction/{f}.json");
        std::fs::copy(fixture(&name), inputs.join(&name)).unwrap();
    }
    let elsewhere = root.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::copy(fixture("files.json"), elsewhere.join("files.json")).unwrap();
    let scen = import_files_json(&elsewhere.join("files.json"), Some(&root)).unwrap();
    assert_eq!(scen.skills.len(), 8);
    let err = import_files_json(&elsewhere.join("files.json"), Some(&elsewhere)).unwrap_err();
    assert!(err.to_string().contains("cannot find `inputs/three_violations/abstraction/locations.json`"), "{err}");
    std::fs::remove_dir_all(&root).ok();
}
