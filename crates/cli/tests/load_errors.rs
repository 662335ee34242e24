//! Inputs given by path are refused at load time with the file, the line
//! and the column, quoting only the line that is wrong, cut to a readable
//! width (issue 15, items 15 and 20).

mod common;

use common::{arg, mend, stderr, temp_dir};
use mend_test_support::{data, scenarios::CORRIDOR};
use std::path::{Path, PathBuf};

/// Most bytes an error about one bad line may print.
const READABLE: usize = 2_000;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("writes");
    p
}

/// `mend repair` of Example 1 with `moves` as its feasible transitions: the exit code and stderr.
fn repair_with(dir: &Path, name: &str, moves: &str) -> (Option<i32>, String, PathBuf) {
    let list = write(dir, name, moves);
    let spec = data("repair/example1/example1.structuredslugsplus");
    let o = mend(&["repair", arg(&spec), "--feasible-transitions", arg(&list)]);
    (o.status.code(), stderr(&o), list)
}

#[test]
fn a_bad_feasible_transition_is_an_error_at_its_line_and_column() {
    let dir = temp_dir("bad-moves");
    let cases = [
        (
            "arrow.txt",
            "# moves\nrobot: assm -> wlkwy\nrobot: assm => load\n",
            "3:13: `=>` is not the arrow: expected `from -> to`",
            "3 │ robot: assm => load",
        ),
        (
            "object.txt",
            "robt: assm -> wlkwy\n",
            "1:1: no object `robt` in the spec (no input `p_robt_...`)",
            "1 │ robt: assm -> wlkwy",
        ),
        (
            "place.txt",
            "robot: assm -> wlkwy\nrobot: wlkwy -> lobby\n",
            "2:17: object `robot` has no place `lobby` in the spec (its places: assm, aisle, wlkwy, load)",
            "2 │ robot: wlkwy -> lobby",
        ),
        (
            "junk.txt",
            "robot: assm -> wlkwy\nfly to load\n",
            "2:1: `fly to load` is not a move: expected `object: from -> to`",
            "2 │ fly to load",
        ),
        (
            "input.txt",
            "p_robot_assm -> p_robot_attic\n",
            "1:17: `p_robot_attic` is not an input of the spec",
            "1 │ p_robot_assm",
        ),
    ];
    for (name, moves, expected, quoted) in cases {
        let (code, err, list) = repair_with(&dir, name, moves);
        assert_eq!(code, Some(1), "{name}: {err}");
        assert!(err.contains(&format!("{}:{expected}", list.display())), "{name}: {err}");
        assert!(err.contains(quoted), "{name}: the line is quoted: {err}");
        assert!(!err.contains("unrecoverable"), "{name}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_900_kb_line_is_cut_to_a_readable_width() {
    let dir = temp_dir("long-lines");
    // A spec whose one formula is a 900 kB line with an error at its end.
    let formula = vec!["y"; 225_000].join(" & ");
    let spec =
        write(&dir, "long.structuredslugs", &format!("[INPUT]\nx\n\n[OUTPUT]\ny\n\n[SYS_TRANS]\n{formula} & )\n"));
    let column = formula.len() + 4;
    let o = mend(&["check", arg(&spec)]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.len() < READABLE, "{} bytes", err.len());
    assert!(err.contains(&format!("{}:8:{column}: expected a variable", spec.display())), "{err}");
    assert!(err.contains("8 │ …") && err.contains("& y & y & )\n"), "the end of the line is shown: {err}");

    // A scenario whose goal is a 900 kB formula with an unknown variable at its end.
    let goal = vec!["p_base_b"; 90_000].join(" & ");
    let text = format!("{CORRIDOR}[skills]\ngo = \"a -> b\"\n[task]\ngoals = [\"{goal} & zz\"]\n");
    let scen = write(&dir, "long.toml", &text);
    let o = mend(&["compile", arg(&scen), "-o", arg(&dir.join("out.structuredslugsplus"))]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}", &err[..err.len().min(READABLE)]);
    assert!(err.len() < READABLE, "{} bytes", err.len());
    assert!(err.contains(&format!("{}:12: task.goals[0]: `…", scen.display())), "{err}");
    assert!(err.contains("& p_base_b & zz`: unknown variable `zz`"), "{err}");

    // A feasible-transitions line of 900 kB with a misspelt object at its end.
    let moves = vec!["robot: assm -> wlkwy"; 40_000].join(", ") + ", robt: assm -> load\n";
    let (code, err, list) = repair_with(&dir, "long.txt", &moves);
    assert_eq!(code, Some(1), "{}", &err[..err.len().min(READABLE)]);
    assert!(err.len() < READABLE, "{} bytes", err.len());
    let column = moves.len() - "robt: assm -> load\n".len() + 1;
    assert!(err.contains(&format!("{}:1:{column}: no object `robt`", list.display())), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_region_name_is_shown_at_its_own_line() {
    let dir = temp_dir("bad-region");
    // Its propositions reach the disturbance's condition, which was blamed.
    let text = CORRIDOR.replacen("c = {", "c-2 = {", 1)
        + "[skills]\ngo = \"a -> b\"\n[task]\ngoals = [\"p_base_b\"]\n[[disturbances]]\nwhen = { condition = \"p_base_b\" }\nmove = { cup = \"shelf\" }\n";
    let scen = write(&dir, "bad_region.toml", &text);
    let o = mend(&["compile", arg(&scen), "-o", arg(&dir.join("out.structuredslugsplus"))]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "{}:4: regions.c-2: `c-2` is not a valid region name: use letters, digits and `_`",
            scen.display()
        )),
        "{err}"
    );
    assert!(err.contains("4 │ c-2 = { type = \"floor\""), "{err}");
    assert!(!err.contains("disturbance"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_explicit_step_between_rooms_that_do_not_touch_is_refused() {
    let dir = temp_dir("hop");
    let text = format!(
        "{CORRIDOR}[skills]\nhop = {{ primitive = \"move_base\", steps = [\"base in a -> base in c\"] }}\n[task]\ngoals = [\"p_base_c\"]\n"
    );
    let scen = write(&dir, "hop.toml", &text);
    let o = mend(&["compile", arg(&scen), "-o", arg(&dir.join("out.structuredslugsplus"))]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "{}:10: skills.hop: step 1 of skill `hop` moves `base` from `a` to `c`: regions `a` and `c` are not adjacent (their boxes share no face)",
            scen.display()
        )),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
