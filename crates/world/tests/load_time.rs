//! What was accepted and failed only at run time is refused at load time,
//! at the line that is wrong (issue 15, items 15 and 20).

use mend_test_support::scenarios::CORRIDOR;
use mend_world::{parse_scenario, ErrorKind};

/// The corridor (lines 1-8) with `more` after it, and a drive and a goal.
fn corridor_with(regions: &str, more: &str) -> String {
    let text = CORRIDOR.replacen("[objects]", &format!("{regions}[objects]"), 1);
    format!("{text}[skills]\ngo = \"a -> b\"\n[task]\ngoals = [\"p_base_b\"]\n{more}")
}

#[track_caller]
fn refused(text: &str, kind: ErrorKind, expected: &str) {
    let e = parse_scenario("s.toml", text).expect_err("refused");
    assert_eq!((e.kind, e.to_string()), (kind, expected.to_string()));
}

#[test]
fn a_bad_region_name_is_blamed_on_its_own_line() {
    // A disturbance condition is read against the propositions the region
    // names make: that error came first and named the disturbance.
    let text = corridor_with(
        "c-2 = { type = \"floor\", box = [[3.0, 4.0], [0.0, 1.0]] }\n",
        "[[disturbances]]\nwhen = { condition = \"p_base_b\" }\nset = {}\nmove = { cup = \"shelf\" }\n",
    );
    refused(
        &text,
        ErrorKind::Invalid,
        "s.toml:6: regions.c-2: `c-2` is not a valid region name: use letters, digits and `_`",
    );
}

#[test]
fn an_undefined_region_is_blamed_on_what_names_it() {
    let text =
        corridor_with("", "[[disturbances]]\nname = \"d1\"\nwhen = { skill = \"go\" }\nmove = { cup = \"desk\" }\n");
    refused(&text, ErrorKind::UnknownRegion, "s.toml:13: disturbances.d1: region `desk` is not defined");
    let text =
        corridor_with("", "[[disturbances]]\nname = \"d1\"\nwhen = { robot_in = \"hall\" }\nmove = { cup = \"ee\" }\n");
    refused(&text, ErrorKind::UnknownRegion, "s.toml:13: disturbances.d1: region `hall` is not defined");
    let text = CORRIDOR.replacen("at = \"a\"", "at = \"hall\"", 1) + "[task]\ngoals = [\"p_base_b\"]\n";
    refused(
        &text,
        ErrorKind::UnknownRegion,
        "s.toml:7: objects.base: at = \"hall\": no such region (regions: a, b, c, shelf, ee)",
    );
}

#[test]
fn a_region_named_like_the_end_effector_is_blamed_on_its_line() {
    // The end effector added for the cup was the duplicate, shown without a line.
    let text = corridor_with("ee = { type = \"table\", box = [[1.0, 2.0], [1.0, 2.0], [0.5, 0.8]] }\n", "");
    refused(
        &text,
        ErrorKind::Duplicate,
        "s.toml:6: regions.ee: `ee` is the name of the end effector, which objects the robot holds need: name this region otherwise, or declare the end effector with `type = \"end_effector\"`",
    );
    let text = corridor_with("a = { type = \"floor\", box = [[3.0, 4.0], [0.0, 1.0]] }\n", "");
    let e = parse_scenario("s.toml", &text).expect_err("a region declared twice");
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert!(e.to_string().starts_with("s.toml:6: "), "{e}");
}

#[test]
fn zero_size_and_duplicate_boxes_are_refused() {
    refused(
        &corridor_with("d = { type = \"floor\", box = [[3.0, 4.0], [1.0, 1.0]] }\n", ""),
        ErrorKind::Invalid,
        "s.toml:6: regions.d: dimension 1: the box has no extent (1 to 1): give it a size above 0",
    );
    refused(
        &corridor_with("d = { type = \"table\", box = [[0.0, 1.0], [0.0, 1.0]] }\n", ""),
        ErrorKind::Duplicate,
        "s.toml:6: regions.d: region `d` has the same box as region `a`: a pose could not tell them apart",
    );
    refused(
        &corridor_with("d = { type = \"floor\", box = [[2.0, 3.0], [0.0, 1.0]] }\n", ""),
        ErrorKind::Duplicate,
        "s.toml:6: regions.d: region `d` has the same box as region `c`: a pose could not tell them apart",
    );
}

#[test]
fn every_number_of_a_disturbance_is_checked() {
    let with = |when: &str, effect: &str| {
        corridor_with("", &format!("[[disturbances]]\nname = \"d1\"\nwhen = {{ skill = \"go\"{when} }}\n{effect}\n"))
    };
    refused(
        &with(", delay = nan", "move = { cup = \"ee\" }"),
        ErrorKind::Invalid,
        "s.toml:13: disturbances.d1: when.delay = NaN: expected a number of seconds from 0 to 1e7",
    );
    refused(
        &with(", delay = 1e300", "move = { cup = \"ee\" }"),
        ErrorKind::Invalid,
        "s.toml:13: disturbances.d1: when.delay = 1e300: expected a number of seconds from 0 to 1e7",
    );
    refused(
        &with("", "move = { cup = [0.5, inf, 0.6] }"),
        ErrorKind::Invalid,
        "s.toml:13: disturbances.d1: move.cup = [0.5, inf, 0.6]: every coordinate must be a finite number of metres (at most 1e6)",
    );
    let e = parse_scenario("s.toml", &with(", occurrence = -1", "move = { cup = \"ee\" }")).expect_err("negative");
    assert!(e.to_string().starts_with("s.toml:15: "), "{e}");
    refused(
        &corridor_with("", "[simulator]\nee_offset = [0.0, 0.0, -inf]\n"),
        ErrorKind::Invalid,
        "s.toml:14: simulator.ee_offset: simulator.ee_offset = [0.0, 0.0, -inf]: every coordinate must be a finite number of metres (at most 1e6)",
    );
}

#[test]
fn a_long_formula_is_quoted_around_the_error() {
    let long = vec!["p_base_b"; 20_000].join(" & ");
    let text = corridor_with("", "").replace("goals = [\"p_base_b\"]", &format!("goals = [\"{long} & zz\"]"));
    let e = parse_scenario("s.toml", &text).expect_err("unknown variable");
    let shown = e.to_string();
    assert!(shown.len() < 400, "{} bytes: {}", shown.len(), &shown[..400]);
    assert!(shown.starts_with("s.toml:12: task.goals[0]: `…"), "{shown}");
    assert!(shown.contains("& zz`: unknown variable `zz`"), "{shown}");
}
