//! The paper's two examples: realizable under cooperative semantics, the
//! factory's strategy behaves as Section V-A describes, and Example 1's
//! poses ground as Section II-B says.

use mend_bdd::OxiddManager;
use mend_synth::{Strategy, SynthOptions};
use mend_test_support::example;
use mend_world::{compile, grounding, load_scenario, InputState, Poses, Scenario};

fn scenario(name: &str) -> Scenario {
    load_scenario(&example(name)).unwrap()
}

fn solve(s: &Scenario) -> mend_synth::Solved<OxiddManager> {
    let spec = compile(s).unwrap().spec;
    let opts = SynthOptions { cooperative: true, ..Default::default() };
    mend_synth::solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).unwrap()
}

/// The cooperative strategy of a realizable example and its skills' names.
fn strategy(name: &str) -> (Strategy, Vec<String>) {
    let s = scenario(name);
    let mut solved = solve(&s);
    assert!(solved.realizable, "{name} is unrealizable");
    let st = solved.strategy().unwrap();
    (st, s.skills.iter().map(|k| k.name.clone()).collect())
}

/// Walks the strategy from its initial node, the environment choosing the
/// successor where `input` has value `value` each step, and lists the skills
/// executed (consecutive steps of one skill count once) until `stop` holds.
fn walk(st: &Strategy, skills: &[&str], input: &str, value: bool, stop: &str) -> Vec<String> {
    let var = |n: &str| st.variables.iter().position(|v| v == n).unwrap_or_else(|| panic!("no variable {n}"));
    let (input, stop) = (var(input), var(stop));
    let skill_vars: Vec<(usize, &str)> = skills.iter().map(|s| (var(s), *s)).collect();
    let mut node = 0;
    let mut seq: Vec<String> = Vec::new();
    let mut last: Option<&str> = None;
    for _ in 0..50 {
        let n = &st.nodes[node];
        if n.state[stop] && n.state[input] == value {
            return seq;
        }
        let active: Vec<&str> = skill_vars.iter().filter(|(i, _)| n.state[*i]).map(|(_, s)| *s).collect();
        assert!(active.len() <= 1, "two skills at once: {active:?}");
        let now = active.first().copied();
        if now.is_some() && now != last {
            seq.push(now.unwrap_or_default().to_string());
        }
        last = now;
        node = *n
            .trans
            .iter()
            .find(|t| st.nodes[**t].state[input] == value)
            .unwrap_or_else(|| panic!("node {node} has no successor with the chosen input"));
    }
    panic!("the goal was not reached within 50 steps; skills so far: {seq:?}");
}

#[test]
fn factory_is_realizable_and_with_a_full_cup_does_what_the_paper_says() {
    let (st, skills) = strategy("factory.toml");
    let skills: Vec<&str> = skills.iter().map(String::as_str).collect();
    // The cup becomes full at the first step and stays full.
    let seq = walk(&st, &skills, "empty", false, "p_cup_t4");
    assert_eq!(seq, ["pick3", "place3", "pick1", "move2", "place2"]);
}

#[test]
fn factory_while_the_cup_stays_empty_the_robot_has_nothing_to_bring() {
    let (st, skills) = strategy("factory.toml");
    let skills: Vec<&str> = skills.iter().map(String::as_str).collect();
    // The first goal holds from the start (empty cup in t2).
    assert!(walk(&st, &skills, "empty", true, "p_cup_t2").is_empty());
}

#[test]
fn example1_is_realizable_and_moves_to_loading() {
    let (st, _) = strategy("example1.toml");
    // The obstacle never moves: follow the successor where it stays in wlkwy.
    assert_eq!(walk(&st, &["move1"], "p_obs_wlkwy", true, "p_robot_load"), ["move1"]);
}

#[test]
fn example1_poses_ground_as_in_section_2b() {
    let s = scenario("example1.toml");
    let poses = Poses {
        objects: [("robot".to_string(), vec![5.0, 1.0]), ("obs".to_string(), vec![3.8, 0.5])].into(),
        ..Poses::default()
    };
    let state = mend_world::inverse_ground(&s, &poses).unwrap();
    assert_eq!(state, InputState::from_true(["p_robot_assm", "p_obs_wlkwy"]));
    assert!(grounding::in_grounding(&s, &state, &poses));
    assert_eq!(s.initial_state().unwrap(), state);
    // On the boundary between aisle and wlkwy the obstacle is in both.
    let mut on_edge = poses.clone();
    on_edge.objects.insert("obs".into(), vec![3.0, 1.0]);
    let err = mend_world::inverse_ground(&s, &on_edge).unwrap_err();
    assert_eq!(err.to_string(), "`obs` at [3.0, 1.0] is in 2 locations at once: aisle, wlkwy");
}

#[test]
fn factory_initial_poses_ground_to_the_papers_initialization() {
    let s = scenario("factory.toml");
    assert_eq!(
        s.initial_state().unwrap(),
        InputState::from_true(["p_base_x4", "p_cup_t2", "p_block_t1", "p_stone_t0", "p_cone_x3", "empty"])
    );
    assert_eq!(s.disturbances.len(), 5);
}

#[test]
fn factory_without_constraint_2_the_block_stays_where_it_is() {
    // The behaviour above comes from the spec, not from the walk: without
    // "no picking the cup behind the block" the robot takes the cup at once.
    let mut s = scenario("factory.toml");
    s.task.constraints.retain(|c| !c.name.as_deref().unwrap_or_default().starts_with("Constraint 2"));
    assert_eq!(s.task.constraints.len(), 2);
    let mut solved = solve(&s);
    let st = solved.strategy().unwrap();
    let skills: Vec<&str> = s.skills.iter().map(|k| k.name.as_str()).collect();
    assert_eq!(walk(&st, &skills, "empty", false, "p_cup_t4"), ["pick1", "move2", "place2"]);
}

#[test]
fn factory_geometry_admits_the_papers_repaired_paths() {
    let s = scenario("factory.toml");
    let adjacent = |a: &str, b: &str| {
        let boxes = [a, b].map(|r| s.region(r).and_then(|r| r.aabb()).unwrap_or_else(|| panic!("no box {r}")));
        boxes[0].adjacent(boxes[1])
    };
    // move1/move2, and the detours of Violations 2 and 3.
    for (a, b) in [("x0", "x2"), ("x2", "x4"), ("x2", "x1"), ("x1", "x4"), ("x1", "x0"), ("x0", "x3"), ("x3", "x4")] {
        assert!(adjacent(a, b), "{a} and {b} should touch");
    }
    for (a, b) in [("x0", "x4"), ("x1", "x3")] {
        assert!(!adjacent(a, b), "{a} and {b} should not touch");
    }
}

/// The `[ENV_TRANS_HARD]` lines an observed step (X, Y, X') violates.
fn violated_hard_assumptions(s: &Scenario, x: &[&str], y: &str, x2: &[&str]) -> Vec<String> {
    let compiled = compile(s).unwrap();
    let spec = &compiled.spec;
    let mut a = mend_logic::Assignment::new(spec.vars.len());
    for (names, primes) in [(x, 0), (&[y][..], 0), (x2, 1)] {
        for n in names {
            match spec.vars.lookup(n) {
                Some(mend_logic::Symbol::Bool(v)) => a.set_var(v, primes, true),
                _ => panic!("no variable {n}"),
            }
        }
    }
    spec.formulas(mend_logic::Section::EnvTransHard)
        .filter(|f| !mend_logic::eval::eval(&f.formula, &spec.vars, &a))
        .map(|f| match &f.origin {
            mend_logic::Origin::Source { text, .. } => text.clone(),
            o => format!("{o:?}"),
        })
        .collect()
}

#[test]
fn factory_the_papers_violations_each_break_one_named_hard_assumption() {
    let s = scenario("factory.toml");
    let before = ["p_cup_t2", "p_base_x4", "p_cone_x3", "p_block_t1", "p_stone_t0"];
    let after = ["p_cup_t2", "p_base_x4", "p_cone_x3", "p_block_t1", "p_stone_t3"];
    assert_eq!(violated_hard_assumptions(&s, &before, "pick3", &after), ["p_stone_t0 -> p_stone_t0'"]);

    let before = ["p_cup_ee", "p_base_x2", "p_cone_x3", "p_block_t0", "p_stone_t3"];
    let after = ["p_cup_ee", "p_base_x2", "p_cone_x3", "p_block_t0", "p_stone_t3", "empty"];
    assert_eq!(violated_hard_assumptions(&s, &before, "move2", &after), ["!empty & empty' -> p_cup_t4"]);

    let before = ["p_cup_ee", "p_base_x4", "p_cone_x3", "p_block_t0", "p_stone_t3"];
    let after = ["p_cup_ee", "p_base_x4", "p_cone_x2", "p_block_t0", "p_stone_t3"];
    assert_eq!(violated_hard_assumptions(&s, &before, "move2", &after), ["p_cone_x3 -> p_cone_x3'"]);
}
