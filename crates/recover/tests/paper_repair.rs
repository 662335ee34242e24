//! The whole recovery chain on the paper's cases, as the run loop will do
//! it: the strategy of the current spec, the node running the skill, the
//! observed step, the monitor's violated set (exactly the paper's
//! assumption), relaxation with that node's rank, repair, resynthesis and
//! the independent strategy check (all inside [`Recovery`]).
//!
//! Reading of the paper: Violations 1-3 happen in one run, in sequence;
//! the triplets of Violations 2 and 3 contain the block in t0 and the stone
//! in t3, which only the strategy repaired after Violation 1 reaches. So
//! Violation 1 is tested from the factory spec, and Violations 2 and 3 on
//! the spec accumulated by the recoveries before them (1 -> 2 -> 3).

mod common;
use common::*;
use mend_logic::Spec;
use mend_recover::repair::{NewSkill, NoProgress, Unrecoverable};
use mend_recover::{Monitor, Recovered, Recovery, RecoveryConfig, RecoveryOutcome, StrategyTracker, Triplet};

/// Runs the chain from the node of `spec`'s strategy in `t.x` running `t.y`.
fn recover_at(w: &World, spec: &Spec, t: &Triplet, expect_violated: &str) -> Recovered {
    recover_with(w, spec, t, expect_violated, true)
}

fn recover_with(w: &World, spec: &Spec, t: &Triplet, expect_violated: &str, warm_start: bool) -> Recovered {
    let mut config = RecoveryConfig { controllable: Some(controllable(w, spec)), ..Default::default() };
    config.repair.warm_start = warm_start;
    let recovery = Recovery::new(config.clone());
    let opts = config.synth.clone();
    let mut solved =
        mend_synth::solve::<mend_bdd::OxiddManager>(spec, opts, &mend_synth::bdd_options_for(spec)).expect("solves");
    assert!(solved.realizable, "the spec before the violation is realizable");
    let strategy = solved.strategy().expect("strategy");
    let tracker = StrategyTracker::new(&spec.vars, &strategy).expect("tracker");
    let node = (0..strategy.nodes.len())
        .find(|&n| tracker.inputs(n).unwrap() == t.x && tracker.outputs(n).unwrap() == t.y)
        .expect("the strategy runs the paper's skill in the paper's state");
    let monitor = Monitor::with_controllable(spec, controllable(w, spec));
    let step = monitor.observe(&tracker, node, &t.x_next, None).expect("observes");
    let texts: Vec<&str> = step.violated.iter().map(|id| monitor.assumption(*id).unwrap().text.as_str()).collect();
    assert_eq!(texts, [expect_violated]);
    assert_eq!(step.successor, None, "the step leaves the strategy");
    let out = recovery
        .recover(spec, &step.triplet, Some(step.rank), Some(&step.violated), &mut Reach(&w.scenario), &mut NoProgress)
        .expect("recovers");
    assert_eq!(out.violated_text, [expect_violated]);
    out
}

/// The new skills, and the next spec (realizable: `Recovery` resynthesized
/// it and verified the strategy with the cooperative checks).
fn repaired(out: Recovered) -> (Vec<NewSkill>, Spec) {
    let RecoveryOutcome::Repaired { skills, .. } = out.outcome else {
        panic!("expected a repair (relaxation alone is unrealizable), got {:?}", out.outcome)
    };
    let spec = out.spec.expect("the next spec");
    assert!(out.strategy.is_some_and(|s| !s.nodes.is_empty()));
    // The spec stays readable text after the recovery.
    let text = mend_logic::print(&spec, mend_logic::Format::StructuredSlugsPlus).unwrap();
    mend_logic::parse_str("next", &text, mend_logic::Format::StructuredSlugsPlus).unwrap();
    (skills, spec)
}

fn paths(skills: &[NewSkill]) -> Vec<Vec<&str>> {
    skills.iter().map(|s| s.path()).collect()
}

#[test]
fn example_1_gets_one_skill_through_the_walkway() {
    let w = world("example1");
    let t = triplet(&w.spec, "example1_violation.json");
    let (skills, spec) = repaired(recover_at(&w, &w.spec, &t, "p_obs_wlkwy -> p_obs_wlkwy'"));
    assert_eq!(paths(&skills), [["robot: assm -> wlkwy", "robot: wlkwy -> load"]]);
    assert!(spec.vars.lookup(&skills[0].name).is_some());
}

fn violation_1(w: &World) -> (Vec<NewSkill>, Spec) {
    let t = triplet(&w.spec, "factory_violation1.json");
    repaired(recover_at(w, &w.spec, &t, "p_stone_t0 -> p_stone_t0'"))
}

#[test]
fn violation_1_places_the_block_on_t0() {
    let w = world("factory");
    let (skills, _) = violation_1(&w);
    assert_eq!(paths(&skills), [["block: ee -> t0"]]);
    assert_eq!(skills[0].name, "place4", "named after place3 as in the paper");
}

#[test]
fn violations_1_2_3_in_sequence() {
    let w = world("factory");
    let (s1, spec1) = violation_1(&w);

    let t2 = triplet(&spec1, "factory_violation2.json");
    let (s2, spec2) = repaired(recover_at(&w, &spec1, &t2, "!empty & empty' -> p_cup_t4"));
    // One skill, not the paper's two (x2 -> x1, x1 -> x4).
    assert_eq!(paths(&s2), [["base: x2 -> x4"]]);
    assert!(s2[0].steps[0].pre.true_inputs().contains(&"p_cup_ee"), "holding the cup");

    let t3 = triplet(&spec2, "factory_violation3.json");
    let (s3, spec3) = repaired(recover_at(&w, &spec2, &t3, "p_cone_x3 -> p_cone_x3'"));
    // The paper's route (x4 -> x1 -> x0, back x0 -> x3 -> x4) in two skills
    // instead of its three: of the equally short answers the one whose
    // routes share no region.
    assert_eq!(
        paths(&s3),
        [vec!["base: x4 -> x1", "base: x1 -> x0"], vec!["base: x0 -> x3", "base: x3 -> x4"]],
        "{:?}",
        paths(&s3)
    );
    assert!(s3.iter().all(|s| s.steps[0].pre.true_inputs().contains(&"p_cup_ee")), "holding the cup");

    // Names never collide across recoveries.
    let mut names: Vec<&str> = s1.iter().chain(&s2).chain(&s3).map(|s| s.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 4);
    for n in names {
        assert!(spec3.vars.lookup(n).is_some(), "{n}");
    }
}

#[test]
fn the_cone_moving_onto_the_base_is_unrecoverable() {
    let w = world("factory");
    let spec = &w.spec;
    let text = std::fs::read_to_string(mend_test_support::data("repair/factory_cone_into_base.json")).unwrap();
    let t = Triplet::from_json(&spec.vars, &text).unwrap();
    let config = RecoveryConfig { controllable: Some(controllable(&w, spec)), ..Default::default() };
    let out =
        Recovery::new(config).recover(spec, &t, None, None, &mut Reach(&w.scenario), &mut NoProgress).expect("runs");
    assert_eq!(out.violated_text, ["p_cone_x3 -> p_cone_x3'"]);
    match out.outcome {
        RecoveryOutcome::Unrecoverable { reason: Unrecoverable::ViolatesSafety { formulas, state }, .. } => {
            assert!(formulas.iter().any(|f| f.contains("p_base_x4") && f.contains("p_cone_x4")), "{formulas:?}");
            assert!(state.contains(&"p_cone_x4".to_string()));
        }
        other => panic!("expected unrecoverable, got {other:?}"),
    }
    assert!(out.spec.is_none() && out.strategy.is_none());
}

#[test]
fn the_answer_is_the_same_every_run() {
    let w = world("example1");
    let t = triplet(&w.spec, "example1_violation.json");
    let a = paths(&repaired(recover_at(&w, &w.spec, &t, "p_obs_wlkwy -> p_obs_wlkwy'")).0)
        .into_iter()
        .map(|p| p.join(";"))
        .collect::<Vec<_>>();
    let b = paths(&repaired(recover_at(&w, &w.spec, &t, "p_obs_wlkwy -> p_obs_wlkwy'")).0)
        .into_iter()
        .map(|p| p.join(";"))
        .collect::<Vec<_>>();
    assert_eq!(a, b);
}

/// Checks started from the iterates of the game they add to give the same
/// answers as checks from scratch, in fewer fixpoint steps.
#[test]
fn warm_started_checks_give_the_same_repairs() {
    let w = world("factory");
    let (_, spec1) = violation_1(&w);
    let t2 = triplet(&spec1, "factory_violation2.json");
    let (_, spec2) = repaired(recover_at(&w, &spec1, &t2, "!empty & empty' -> p_cup_t4"));
    let t3 = triplet(&spec2, "factory_violation3.json");
    let answer = |warm| {
        let out = recover_with(&w, &spec2, &t3, "p_cone_x3 -> p_cone_x3'", warm);
        let RecoveryOutcome::Repaired { skills, stats } = out.outcome else { panic!("{:?}", out.outcome) };
        (skills.iter().map(|s| s.path().join("; ")).collect::<Vec<_>>(), stats.realizability_checks)
    };
    let (warm, warm_checks) = answer(true);
    let (cold, cold_checks) = answer(false);
    assert_eq!(warm, cold);
    // The warm search decides its base games once more for their iterates.
    assert!(warm_checks >= cold_checks, "{warm_checks} vs {cold_checks}");
}
