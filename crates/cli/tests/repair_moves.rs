//! Repair over the workspace's moves: on small grids the recovery finds the
//! shortest detour, every step of every new skill is one the scenario
//! allows (`Scenario::step_possible`), the repaired strategy passes
//! `mend verify`, and a corridor with no way round ends unrecoverable.

mod common;

use common::{arg, mend, stderr, stdout, temp_dir};
use mend_recover::repair::{NewSkill, NoProgress};
use mend_recover::{Recovery, RecoveryConfig, RecoveryOutcome, Triplet};
use mend_run::feasible::{geometrically_possible, scenario_moves};
use mend_test_support::data;
use mend_world::Scenario;
use std::path::{Path, PathBuf};

/// A scenario of the tests, or a W x 2 strip `mend gen` writes (`strip`:
/// 5 x 2, `strip20`: 20 x 2).
fn scenario_file(name: &str, dir: &Path) -> PathBuf {
    if let Some(width) = name.strip_prefix("strip") {
        let width = if width.is_empty() { "5" } else { width };
        let path = dir.join("strip.toml");
        let out =
            mend(&["gen", "--width", width, "--height", "2", "--obstacles", "1", "--blockages", "1", "-o", arg(&path)]);
        assert!(out.status.success(), "{}", stderr(&out));
        return path;
    }
    data(format!("repair/moves/{name}.toml"))
}

/// The violation the scenario's disturbance causes: the robot at its
/// start about to run its first skill, the cone moved.
fn violation(scenario: &Scenario) -> (Vec<String>, Vec<String>, Vec<String>) {
    let robot = scenario.robot().expect("a robot");
    let start = |o: &mend_world::Object| match &o.initial {
        Some(mend_world::Placement::Location(l)) => o.prop(l),
        other => panic!("{other:?}"),
    };
    let cone = scenario.objects.iter().find(|o| o.name == "cone0").expect("a cone");
    let d = &scenario.disturbances[0];
    let moved_to = d.effects.iter().find_map(|e| match e {
        mend_world::Effect::Move { object, to } if object == "cone0" => Some(to.clone()),
        _ => None,
    });
    let to = match moved_to {
        Some(mend_world::Target::Region(r)) => cone.prop(&r),
        other => panic!("{other:?}"),
    };
    let x = vec![start(robot), start(cone)];
    let first_skill = scenario.skills[0].name.clone();
    (x.clone(), vec![first_skill], vec![x[0].clone(), to])
}

/// Recovers from the scenario's violation with the scenario's moves.
fn recover(scenario: &Scenario) -> (mend_logic::Spec, mend_recover::Recovered) {
    recover_coded(scenario, true)
}

/// [`recover`], the repair game holding location groups as binary codes
/// or not (`codes`).
fn recover_coded(scenario: &Scenario, codes: bool) -> (mend_logic::Spec, mend_recover::Recovered) {
    let spec = mend_world::compile(scenario).expect("compiles").spec;
    let (x, y, xn) = violation(scenario);
    let triplet = Triplet::from_true_names(&spec.vars, &x, &y, &xn).expect("triplet");
    let mut config = RecoveryConfig::default();
    config.repair.moves = Some(scenario_moves(scenario));
    config.repair.binary_codes = codes;
    let mut hook = Geometry(scenario);
    let out =
        Recovery::new(config).recover(&spec, &triplet, Some(0), None, &mut hook, &mut NoProgress).expect("recovers");
    (spec, out)
}

/// The scenario's rule as the feasibility hook.
struct Geometry<'a>(&'a Scenario);

impl mend_recover::repair::Feasibility for Geometry<'_> {
    fn feasible(&mut self, _: &NewSkill, step: &mend_recover::repair::Step) -> bool {
        geometrically_possible(self.0, step)
    }
}

/// The new skills of a repaired recovery, each step checked against the
/// scenario's rule; their lengths.
fn detours(name: &str) -> Vec<(usize, Vec<String>)> {
    let dir = temp_dir(&format!("moves-{name}"));
    let path = scenario_file(name, &dir);
    let scenario = mend_world::load_scenario(&path).expect("loads");
    let (_, out) = recover(&scenario);
    let RecoveryOutcome::Repaired { skills, .. } = &out.outcome else { panic!("{name}: {:?}", out.outcome) };
    for s in skills {
        for step in &s.steps {
            assert!(scenario.step_possible(&step.pre.0, &step.post.0), "{name}: {} has {}", s.name, step.description);
        }
    }
    verify_on_cli(&path, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    skills.iter().map(|s| (s.steps.len(), s.path().into_iter().map(String::from).collect())).collect()
}

/// `mend recover --scenario` on the compiled spec gives a strategy `mend
/// verify` accepts.
fn verify_on_cli(scenario: &Path, dir: &Path) {
    let scen = mend_world::load_scenario(scenario).expect("loads");
    let spec = dir.join("w.structuredslugsplus");
    assert!(mend(&["compile", arg(scenario), "-o", arg(&spec)]).status.success());
    let compiled = mend_world::compile(&scen).expect("compiles").spec;
    let (x, y, xn) = violation(&scen);
    let t = Triplet::from_true_names(&compiled.vars, &x, &y, &xn).expect("triplet");
    let triplet = dir.join("t.json");
    std::fs::write(&triplet, t.to_json(&compiled.vars)).unwrap();
    let (spec_out, strat) = (dir.join("r.structuredslugsplus"), dir.join("r.json"));
    let r = mend(&[
        "recover",
        arg(&spec),
        "--triplet",
        arg(&triplet),
        "--rank",
        "0",
        "--scenario",
        arg(scenario),
        "-o",
        arg(&spec_out),
        "--strategy-out",
        arg(&strat),
    ]);
    assert!(r.status.success(), "{}{}", stdout(&r), stderr(&r));
    let v = mend(&["verify", arg(&spec_out), arg(&strat)]);
    assert!(v.status.success(), "{}{}", stdout(&v), stderr(&v));
}

#[test]
fn the_strip_gets_the_shortest_detour_out_and_back() {
    let d = detours("strip");
    // Round the cone at c2_0 through row 1: six moves each way.
    assert_eq!(d.iter().map(|(n, _)| *n).collect::<Vec<_>>(), [6, 6], "{d:?}");
}

#[test]
fn a_long_strip_detours_from_where_the_robot_stands() {
    // The states half way along the blocked route give shorter paths to
    // the goal, but no new skill can start there; they once used up the
    // candidates and the 20 x 2 strip ended unrecoverable.
    let d = detours("strip20");
    assert_eq!(d.iter().map(|(n, _)| *n).collect::<Vec<_>>(), [21, 21], "{d:?}");
}

#[test]
fn the_grid_with_a_table_goes_round_the_table() {
    let d = detours("grid4x4_table");
    // The cone at c1_0 and the table in the middle: round by rows 1-3.
    assert_eq!(d.iter().map(|(n, _)| *n).collect::<Vec<_>>(), [9, 9], "{d:?}");
}

#[test]
fn the_corridor_detours_through_the_side_room() {
    let d = detours("corridor_side_room");
    assert_eq!(d.len(), 2, "{d:?}");
    for (n, path) in &d {
        assert_eq!(*n, 4, "{path:?}");
        assert!(path.iter().any(|s| s.contains("room")), "{path:?}");
    }
}

#[test]
fn a_blocked_corridor_is_unrecoverable_and_says_why() {
    let path = data("repair/moves/corridor_blocked.toml");
    let scenario = mend_world::load_scenario(&path).expect("loads");
    let (_, out) = recover(&scenario);
    let RecoveryOutcome::Unrecoverable { reason, .. } = &out.outcome else { panic!("{:?}", out.outcome) };
    let text = reason.to_string();
    assert!(text.contains("stays unreachable") && text.contains("p_cone0_k2"), "{text}");
    // The robot stands at k0: the goal it cannot reach is the far end
    // (it was once named k0, the goal it stood in).
    assert!(text.contains("`p_robot_k4` stays unreachable"), "{text}");
}

#[test]
fn run_on_the_strip_recovers_and_completes_its_cycles() {
    let dir = temp_dir("moves-run");
    let path = scenario_file("strip", &dir);
    let log = dir.join("run.log");
    let r = mend(&["run", arg(&path), "--cycles", "3", "--log", arg(&log)]);
    let out = format!("{}{}", stdout(&r), stderr(&r));
    assert!(r.status.success(), "{out}");
    assert!(out.contains("run finished: ok, 3 cycles completed"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repair_of_a_realizable_spec_needs_no_skill() {
    let dir = temp_dir("moves-realizable");
    let path = scenario_file("strip", &dir);
    let spec = dir.join("w.structuredslugsplus");
    assert!(mend(&["compile", arg(&path), "-o", arg(&spec)]).status.success());
    let r = mend(&["repair", arg(&spec), "--scenario", arg(&path)]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stdout(&r).contains("no new skill needed"), "{}", stdout(&r));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `mend repair` on a legged robot's 3 x 3 grid (positions as bits `x0 x1
/// x2`, `y0 y1 y2`, a request bit `user`) with skills its repaired spec had
/// removed: a new skill is found and the spec is realizable in the mode
/// asked for.
fn repairs_bits(file: &str, mode: &str) {
    let dir = temp_dir(&format!("bits-{file}-{mode}"));
    let out = dir.join("r.structuredslugsplus");
    let spec = data(format!("repair/bits/{file}.structuredslugs"));
    let r = mend(&["repair", arg(&spec), "--mode", mode, "-o", arg(&out)]);
    assert!(r.status.success(), "{}{}", stdout(&r), stderr(&r));
    assert!(stderr(&r).contains("repaired with 1 new skill(s)"), "{}", stderr(&r));
    let synth: &[&str] = if mode == "standard" { &["synth"] } else { &["synth", "--cooperativeGR1Strategy"] };
    let s = mend(&[synth, &[arg(&out)]].concat());
    assert!(stderr(&s).contains("Specification is realizable"), "{}", stderr(&s));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bit_encoded_grids_get_their_missing_skills() {
    for file in ["nine_grids_without_skill14", "nine_grids_without_skill13_14", "nine_grids_without_skill10_14"] {
        repairs_bits(file, "cooperative");
    }
    repairs_bits("nine_grids_without_skill14", "standard");
}

/// The repair game on binary location codes finds the same skills as on
/// one BDD variable per place (grids large enough to have codes: 12, 16
/// and 24 cells).
#[test]
fn binary_codes_and_one_hot_places_give_the_same_repair() {
    for name in ["strip6", "grid4x4_table", "strip12"] {
        let dir = temp_dir(&format!("codes-{name}"));
        let scenario = mend_world::load_scenario(&scenario_file(name, &dir)).expect("loads");
        let spec = mend_world::compile(&scenario).expect("compiles").spec;
        assert!(!mend_synth::binary_groups(&spec).is_empty(), "{name} has a group to code");
        let skills = |codes: bool| match recover_coded(&scenario, codes).1.outcome {
            RecoveryOutcome::Repaired { skills, .. } => {
                skills.iter().map(|s| (s.name.clone(), s.path().into_iter().map(String::from).collect())).collect()
            }
            other => panic!("{name}: {other:?}"),
        };
        let coded: Vec<(String, Vec<String>)> = skills(true);
        assert!(!coded.is_empty(), "{name}");
        assert_eq!(coded, skills(false), "{name}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
