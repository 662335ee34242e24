//! Every class of scenario error names the file, the line and the entry.

mod common;

use common::fixture;
use mend_test_support::data;
use mend_world::{import_files_json, load_scenario, ErrorKind};
use std::path::{Path, PathBuf};

fn scenario_error(name: &str) -> (ErrorKind, String) {
    let path = data("scenarios").join(name);
    let e = load_scenario(&path).expect_err("the scenario is malformed");
    let text = e.to_string();
    let prefix = format!("{}:", path.display());
    assert!(text.starts_with(&prefix), "{text}");
    (e.kind, format!("{name}:{}", &text[prefix.len()..]))
}

#[track_caller]
fn check(name: &str, kind: ErrorKind, expected: &str) {
    assert_eq!(scenario_error(name), (kind, expected.to_string()));
}

#[test]
fn unknown_region() {
    check(
        "unknown_region.toml",
        ErrorKind::UnknownRegion,
        "unknown_region.toml:14: skills.move1: path: region `attic` is not defined (regions: assm, aisle, wlkwy, load)",
    );
}

#[test]
fn path_through_regions_that_do_not_touch() {
    check(
        "not_adjacent.toml",
        ErrorKind::NotAdjacent,
        "not_adjacent.toml:14: skills.move1: path `assm -> load`: regions `assm` and `load` are not adjacent (their boxes share no face)",
    );
}

#[test]
fn path_onto_a_table() {
    check(
        "wrong_type_path.toml",
        ErrorKind::WrongType,
        "wrong_type_path.toml:15: skills.move1: path: object `robot` (mobile) cannot be in `shelf` (manipulation)",
    );
}

#[test]
fn object_in_two_places() {
    check(
        "two_places_pose.toml",
        ErrorKind::TwoPlaces,
        "two_places_pose.toml:10: objects.robot: object `robot` is in two places: at = \"assm\" but its pose [3.0, 0.5] lies in `wlkwy`",
    );
    check(
        "two_places_boundary.toml",
        ErrorKind::TwoPlaces,
        "two_places_boundary.toml:11: objects.obs: pose: `obs` at [3.0, 1.0] is in 2 locations at once: aisle, wlkwy",
    );
    check(
        "two_places_state.toml",
        ErrorKind::TwoPlaces,
        "two_places_state.toml:16: skills.jump: steps[0]: object `robot` is put in two places at once: `assm` and `aisle`",
    );
    check(
        "two_objects_one_region.toml",
        ErrorKind::TwoPlaces,
        "two_objects_one_region.toml:11: objects.obs: objects `robot` and `obs` both start in `assm`, but a region holds one object at a time",
    );
}

#[test]
fn unknown_object() {
    check(
        "unknown_object.toml",
        ErrorKind::UnknownObject,
        "unknown_object.toml:18: task.static[0]: object `ghost` is not defined (objects: robot, obs)",
    );
}

#[test]
fn formulas_are_checked_where_they_land_in_the_spec() {
    check(
        "bad_formula.toml",
        ErrorKind::Formula,
        "bad_formula.toml:19: task.goals[1]: `p_robot_load & (p_obs_aisle`: expected `)` to close the `(` opened at column 16, found the end of the line (column 28 of the formula)",
    );
    check(
        "unknown_variable.toml",
        ErrorKind::Formula,
        "unknown_variable.toml:19: task.constraints[0]: `!p_robot_attic'`: unknown variable `p_robot_attic`: expected a variable declared in [INPUT] or [OUTPUT] (column 2 of the formula)",
    );
    check(
        "primed_output_in_assumption.toml",
        ErrorKind::Formula,
        "primed_output_in_assumption.toml:19: task.assumptions[0]: `p_robot_assm -> move1'`: output `move1'` is not allowed in [ENV_TRANS_HARD]: it may use inputs, outputs and primed inputs (no primed outputs) (column 17 of the formula)",
    );
}

#[test]
fn toml_errors_keep_their_line() {
    check("toml_syntax.toml", ErrorKind::Syntax, "toml_syntax.toml:20: unclosed table, expected `]`");
    check(
        "unknown_field.toml",
        ErrorKind::Syntax,
        "unknown_field.toml:7: unknown field `bx`, expected one of `type`, `box`, `reach`, `description`",
    );
}

#[test]
fn disturbances_name_existing_things() {
    check(
        "bad_disturbance.toml",
        ErrorKind::UnknownName,
        "bad_disturbance.toml:20: disturbances.obstacle moves: skill `move9` is not defined",
    );
}

/// A copy of the env_repair fixture with one file edited.
fn edited_fixture(tag: &str, file: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mend-world-malformed-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("abstraction")).unwrap();
    for f in [
        "files.json",
        "spec.json",
        "opts.json",
        "abstraction/locations.json",
        "abstraction/objects.json",
        "abstraction/skills.json",
        "abstraction/user_inputs.json",
    ] {
        let text = std::fs::read_to_string(fixture(f)).unwrap();
        let text = if f == file { edit(&text) } else { text };
        std::fs::write(dir.join(f), text).unwrap();
    }
    dir
}

fn import_error(dir: &Path) -> (ErrorKind, String) {
    let e = import_files_json(&dir.join("files.json"), None).expect_err("the folder is malformed");
    let text = e.to_string().replace(&dir.display().to_string(), "DIR");
    std::fs::remove_dir_all(dir).ok();
    (e.kind, text)
}

#[test]
fn env_repair_skill_over_an_unknown_input() {
    let dir = edited_fixture("skill", "abstraction/skills.json", |t| {
        t.replacen("\"p_base_x1\": false", "\"p_base_x9\": false", 1)
    });
    assert_eq!(
        import_error(&dir),
        (
            ErrorKind::UnknownName,
            "DIR/abstraction/skills.json:2: skills.skill0: initial precondition: `p_base_x9` is not an input".into()
        )
    );
}

#[test]
fn env_repair_object_starting_in_two_places() {
    let dir = edited_fixture("init", "spec.json", |t| t.replacen("\"p_cup_k2\",", "\"p_cup_k2\", \"p_cup_t\",", 1));
    assert_eq!(
        import_error(&dir),
        (
            ErrorKind::TwoPlaces,
            "DIR/spec.json:2: env_init_true: object `cup` starts in two places: `k2` and `t`".into()
        )
    );
}

#[test]
fn env_repair_json_syntax_and_types() {
    let dir = edited_fixture("json", "abstraction/objects.json", |t| t.replacen("\"mobile\",", "\"mobile\"", 1));
    let (kind, msg) = import_error(&dir);
    assert_eq!(kind, ErrorKind::Syntax);
    assert_eq!(msg, "DIR/abstraction/objects.json:12: expected `,` or `}` (column 9)");

    let dir = edited_fixture("type", "abstraction/locations.json", |t| t.replacen("\"manipulation\"", "\"shelf\"", 1));
    assert_eq!(
        import_error(&dir),
        (
            ErrorKind::Syntax,
            "DIR/abstraction/locations.json:2: locations.t: type `shelf`: expected `mobile` or `manipulation`".into()
        )
    );
}

/// Example 1 with one line replaced, parsed: the error's text, or `None`.
fn example1_with(from: &str, to: &str) -> Option<String> {
    let text = std::fs::read_to_string(mend_test_support::repo("examples/example1.toml")).expect("example 1");
    assert!(text.contains(from), "{from}");
    mend_world::parse_scenario("e1.toml", &text.replacen(from, to, 1)).err().map(|e| e.to_string())
}

/// Numbers in a scenario are finite and in range, refused with their line
/// (`dt = 1e-320` hung while the log grew, a NaN pose failed at run time).
#[test]
fn numbers_out_of_range_are_refused_with_their_line() {
    let line = |needle: &str| {
        let text = std::fs::read_to_string(mend_test_support::repo("examples/example1.toml")).unwrap();
        text.lines().position(|l| l.contains(needle)).expect("the line") + 1
    };
    let cases = [
        ("dt = 0.1", "dt = 1e-320", "simulator.dt", line("dt = 0.1")),
        ("dt = 0.1", "dt = nan", "simulator.dt", line("dt = 0.1")),
        ("dt = 0.1", "dt = -0.1", "simulator.dt", line("dt = 0.1")),
        ("base_speed = 0.5", "base_speed = inf", "simulator.base_speed", line("base_speed = 0.5")),
        ("max_time = 120.0", "max_time = -5.0", "simulator.max_time", line("max_time = 120.0")),
        ("max_time = 120.0", "max_time = 9e6", "max_time / dt", line("max_time = 120.0")),
        (
            "max_time = 120.0",
            "max_time = 120.0\nee_offset = [0.0, nan]",
            "simulator.ee_offset",
            line("max_time = 120.0") + 1,
        ),
        ("move = { obs = \"aisle\" }", "move = { obs = [1.0, nan] }", "move.obs", line("[[disturbances]]")),
    ];
    for (from, to, what, at) in cases {
        let e = example1_with(from, to).unwrap_or_else(|| panic!("{to} is refused"));
        assert!(e.starts_with(&format!("e1.toml:{at}:")), "{to}: {e}");
        assert!(e.contains(what), "{to}: {e}");
    }
    assert!(example1_with("dt = 0.1", "dt = 0.05").is_none(), "a sound dt is accepted");
}

/// A name cannot inject a section into the generated spec: a newline and a
/// header in a constraint's name once made the constraints after it
/// vanish, and the robot was commanded into an occupied region.
#[test]
fn a_name_with_a_newline_cannot_inject_a_section() {
    let text = std::fs::read_to_string(mend_test_support::repo("examples/example1.toml")).expect("example 1");
    let hostile = "name = \"note\\n[CHANGE_CONS]\\n# \"";
    let edited = text.replacen(
        "static = [\"obs\"]",
        &format!(
            "static = [\"obs\"]\nconstraints = [{{ {hostile}, formula = \"!p_robot_load\" }}, \"!(p_robot_aisle & p_obs_aisle')\"]"
        ),
        1,
    );
    let scenario = mend_world::parse_scenario("e1.toml", &edited).expect("the scenario loads");
    let compiled = mend_world::compile(&scenario).expect("compiles");
    let sys_hard: Vec<String> = compiled
        .spec
        .formulas(mend_logic::Section::SysTransHard)
        .map(|f| mend_logic::print::formula_to_structured(&f.formula, &compiled.spec.vars))
        .collect();
    assert!(sys_hard.iter().any(|f| f == "!p_robot_load"), "{sys_hard:?}");
    assert!(sys_hard.iter().any(|f| f.contains("p_obs_aisle'")), "{sys_hard:?}");
    assert!(compiled.text.contains("# note [CHANGE_CONS] # "), "the name is one comment line");
    assert_eq!(compiled.spec.formulas(mend_logic::Section::ChangeCons).count(), {
        let plain = mend_world::compile(&mend_world::parse_scenario("e1.toml", &text).unwrap()).unwrap();
        plain.spec.formulas(mend_logic::Section::ChangeCons).count()
    });
}

/// A scenario without a goal is refused at load time (a run of one idled
/// to its time limit), with the line of its `[task]`.
#[test]
fn a_task_without_goals_is_refused() {
    let text = std::fs::read_to_string(mend_test_support::repo("examples/example1.toml")).unwrap();
    let task_line = text.lines().position(|l| l.starts_with("[task]")).unwrap() + 1;
    let e = example1_with("goals = [\"p_robot_load\"]", "goals = []").expect("refused");
    assert!(e.starts_with(&format!("e1.toml:{task_line}: task.goals: the task has no goal")), "{e}");
}
