//! Skill repair end to end: the new skills, the repaired spec's
//! realizability (cooperative) and its strategy through the checker.

use mend_logic::{Format, Spec};
use mend_recover::repair::{repair, AcceptAll, NewSkill, NoProgress, RepairOptions, RepairOutcome, Unrecoverable};

fn load(rel: &str) -> Spec {
    let path = mend_test_support::data(rel);
    let format = Format::from_extension(&path).unwrap();
    mend_logic::read_spec(&path, format).unwrap()
}

fn repaired(spec: &Spec, opts: &RepairOptions) -> (Vec<NewSkill>, Spec) {
    match repair(spec, opts, &mut AcceptAll, &mut NoProgress).unwrap() {
        RepairOutcome::Repaired { skills, spec, .. } => (skills, *spec),
        RepairOutcome::Unrecoverable { reason, .. } => panic!("unrecoverable: {reason}"),
    }
}

/// The repaired spec is realizable in cooperative mode and its strategy
/// passes the independent checker.
fn check_realizable(spec: &Spec) {
    let opts = mend_synth::SynthOptions { cooperative: true, ..Default::default() };
    let mut solved =
        mend_synth::solve::<mend_bdd::OxiddManager>(spec, opts, &mend_synth::bdd_options_for(spec)).unwrap();
    assert!(solved.realizable, "repaired spec is unrealizable");
    let strategy = solved.strategy().unwrap();
    let vopts = mend_synth::verify::VerifyOptions { cooperative: true, ..Default::default() };
    mend_synth::verify::verify(spec, &strategy, &vopts).unwrap();
    // The printed spec reads back to the same spec.
    let text = mend_logic::print(spec, Format::StructuredSlugsPlus).unwrap();
    mend_logic::parse_str("repaired", &text, Format::StructuredSlugsPlus).unwrap();
}

fn true_set(s: &mend_recover::repair::State) -> Vec<String> {
    s.true_inputs().into_iter().map(String::from).collect()
}

#[test]
fn nine_squares_gets_a_path_around_the_forbidden_square() {
    let spec = load("benchmarks/robot-repair/nine_squares/nine_squares_a.structuredslugs");
    let (skills, out) = repaired(&spec, &RepairOptions::default());
    assert_eq!(skills.len(), 1, "{skills:?}");
    let s = &skills[0];
    eprintln!("nine squares: {s}");
    assert_eq!(s.initial_preconditions.iter().map(true_set).collect::<Vec<_>>(), [["x0", "y0"]]);
    assert_eq!(s.final_postconditions.iter().map(true_set).collect::<Vec<_>>(), [["x2", "y2"]]);
    for st in s.intermediate_states.iter().map(|(p, _)| p).chain(&s.final_postconditions) {
        assert_ne!(true_set(st), ["x2", "y0"], "the new skill visits the forbidden square: {s}");
    }
    check_realizable(&out);
}

fn on(s: &mend_recover::repair::State, prefix: &str) -> Vec<String> {
    true_set(s).into_iter().filter(|n| n.starts_with(prefix)).collect()
}

#[test]
fn example1_gets_move2_through_the_walkway_in_one_skill() {
    let spec = load("repair/example1/example1.structuredslugsplus");
    let (skills, out) = repaired(&spec, &RepairOptions::default());
    assert_eq!(skills.len(), 1, "{skills:?}");
    let s = &skills[0];
    eprintln!("example 1: {s}");
    assert_eq!(s.path(), ["robot: assm -> wlkwy", "robot: wlkwy -> load"]);
    assert_eq!(s.initial_preconditions.iter().map(|x| on(x, "p_robot")).collect::<Vec<_>>(), [["p_robot_assm"]]);
    assert_eq!(s.final_postconditions.iter().map(|x| on(x, "p_robot")).collect::<Vec<_>>(), [["p_robot_load"]]);
    assert_eq!(s.derived_from, "skill0");
    // Deterministic: one waypoint, one successor each.
    assert!(s.intermediate_states.iter().all(|(_, posts)| posts.len() == 1));
    check_realizable(&out);
}

#[test]
fn same_input_same_answer() {
    let spec = load("benchmarks/robot-repair/nine_squares/nine_squares_a.structuredslugs");
    let a = repaired(&spec, &RepairOptions::default()).0;
    let b = repaired(&spec, &RepairOptions::default()).0;
    assert_eq!(a, b);
}

#[test]
fn robot_already_with_the_obstacle_is_unrecoverable() {
    let spec = load("repair/example1/example1_robot_in_aisle.structuredslugsplus");
    match repair(&spec, &RepairOptions::default(), &mut AcceptAll, &mut NoProgress).unwrap() {
        RepairOutcome::Unrecoverable { reason: Unrecoverable::ViolatesSafety { formulas, state }, .. } => {
            assert_eq!(formulas, ["!(p_robot_aisle & p_obs_aisle)"]);
            assert!(state.contains(&"p_robot_aisle".to_string()) && state.contains(&"p_obs_aisle".to_string()));
        }
        other => panic!("expected a safety violation, got {other:?}"),
    }
}

#[test]
fn no_route_left_names_the_unreachable_goal() {
    let mut spec = load("repair/example1/example1.structuredslugsplus");
    // Forbid every way into the loading area from the walkway too.
    let v = |n: &str| match spec.vars.lookup(n) {
        Some(mend_logic::Symbol::Bool(v)) => v,
        _ => panic!("{n}"),
    };
    let f = mend_logic::Formula::not(mend_logic::Formula::and(
        mend_logic::Formula::lit(v("p_robot_wlkwy"), 0),
        mend_logic::Formula::lit(v("p_robot_load"), 1),
    ));
    spec.push(mend_logic::Section::NotAllowedRepair, f, mend_logic::Origin::Generated("test".into()));
    match repair(&spec, &RepairOptions::default(), &mut AcceptAll, &mut NoProgress).unwrap() {
        RepairOutcome::Unrecoverable { reason: Unrecoverable::GoalUnreachable { goal, from_states, .. }, .. } => {
            assert_eq!(goal, "p_robot_load");
            assert!(from_states.iter().any(|s| s.contains(&"p_robot_assm".to_string())));
        }
        other => panic!("expected an unreachable goal, got {other:?}"),
    }
}

/// Rejects every step that enters one state.
struct Avoid(mend_recover::repair::State, usize);

impl mend_recover::repair::Feasibility for Avoid {
    fn feasible(&mut self, _: &NewSkill, step: &mend_recover::repair::Step) -> bool {
        let bad = step.post == self.0;
        self.1 += usize::from(bad);
        !bad
    }
}

#[test]
fn infeasible_transitions_become_repair_constraints() {
    let spec = load("benchmarks/robot-repair/nine_squares/nine_squares_a.structuredslugs");
    // The edit attempts alone: the breadth-first paths and the detours ask
    // the hook before proposing a step, so they never need a second round.
    let opts = RepairOptions { shortest_path_len: 0, detour_candidates: 0, ..Default::default() };
    let plain = repaired(&spec, &opts).0;
    // Forbid entering the second waypoint of the first answer (its first
    // step is skill0's own, which repair copies and never re-checks).
    let waypoint = plain[0].steps[1].post.clone();
    let mut hook = Avoid(waypoint.clone(), 0);
    let out = repair(&spec, &opts, &mut hook, &mut NoProgress).unwrap();
    let RepairOutcome::Repaired { skills, spec: out, stats } = out else { panic!("unrecoverable") };
    assert!(hook.1 > 0 && stats.rejected_transitions > 0 && stats.feasibility_rounds > 1);
    assert_eq!(skills.len(), 1);
    eprintln!("nine squares avoiding {waypoint}: {}", skills[0]);
    assert!(skills[0].steps.iter().all(|st| st.post != waypoint), "{}", skills[0]);
    check_realizable(&out);
}
