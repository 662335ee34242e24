//! The paper's violations on the specs mend-world compiles from
//! `examples/example1.toml` (Example 1) and `examples/factory.toml`
//! (Section V), with the triplets exactly as the paper writes them: the
//! monitor names exactly the assumption the paper names, and relaxing
//! Violation 1 leaves the repair work to do.

use mend_logic::{Spec, VarKind};
use mend_recover::{relax, Controllable, Monitor, RelaxOptions, Scope, StrategyTracker, Triplet};
use mend_world::ObjectType;
use std::sync::OnceLock;

mod common;
use common::{controllable, triplet, world, World};

fn factory() -> &'static World {
    static F: OnceLock<World> = OnceLock::new();
    F.get_or_init(|| world("factory"))
}

/// The texts of the violated assumptions.
fn violated(w: &World, t: &Triplet) -> Vec<String> {
    let m = Monitor::with_controllable(&w.spec, controllable(w, &w.spec));
    m.check(t).unwrap().iter().map(|id| m.assumption(*id).unwrap().text.clone()).collect()
}

#[test]
fn the_inferred_controllable_inputs_are_the_scenarios() {
    for w in [&world("example1"), factory()] {
        assert_eq!(Controllable::infer(&w.spec).vars(), controllable(w, &w.spec).vars(), "{}", w.scenario.name);
    }
}

#[test]
fn example_1_obstacle_moves_into_the_aisle() {
    let w = world("example1");
    let t = Triplet::from_true_names(
        &w.spec.vars,
        &["p_robot_assm", "p_obs_wlkwy"],
        &["move1"],
        &["p_robot_assm", "p_obs_aisle"],
    )
    .unwrap();
    assert_eq!(violated(&w, &t), ["p_obs_wlkwy -> p_obs_wlkwy'"]);
    assert_eq!(t, triplet(&w.spec, "example1_violation.json"));
}

#[test]
fn violation_1_the_stone_leaves_t0() {
    let w = factory();
    assert_eq!(violated(w, &triplet(&w.spec, "factory_violation1.json")), ["p_stone_t0 -> p_stone_t0'"]);
}

#[test]
fn violation_2_the_cup_empties_in_x2() {
    let w = factory();
    assert_eq!(violated(w, &triplet(&w.spec, "factory_violation2.json")), ["!empty & empty' -> p_cup_t4"]);
}

#[test]
fn violation_3_the_cone_moves_to_x2() {
    let w = factory();
    assert_eq!(violated(w, &triplet(&w.spec, "factory_violation3.json")), ["p_cone_x3 -> p_cone_x3'"]);
}

/// Mobile objects' propositions, then the skills, the user inputs, and the
/// manipulation objects': for this spec a far better BDD order than the
/// default heuristic's (under a second instead of about a minute; the order
/// never changes an answer).
fn factory_order(w: &World) -> mend_synth::OrderChoice {
    let props = w.scenario.propositions();
    let of = |kind: Option<ObjectType>| props.iter().filter(move |p| p.kind == kind).map(|p| p.name.clone());
    let mut order: Vec<String> = of(Some(ObjectType::Mobile)).collect();
    order.extend(w.spec.vars.of_kind(VarKind::Output).into_iter().map(|v| w.spec.vars.name(v).to_string()));
    order.extend(of(None));
    order.extend(of(Some(ObjectType::Manipulation)));
    mend_synth::OrderChoice::Explicit(order)
}

fn solve(w: &World, spec: &Spec) -> mend_synth::Solved<mend_bdd::OxiddManager> {
    let options = mend_synth::SynthOptions { cooperative: true, order: factory_order(w), ..Default::default() };
    mend_synth::solve::<mend_bdd::OxiddManager>(spec, options, &mend_synth::bdd_options_for(spec)).expect("solves")
}

#[test]
fn violation_1_relaxed_is_unrealizable() {
    let w = factory();
    let mut solved = solve(w, &w.spec);
    assert!(solved.realizable, "the factory task is realizable before the violation");
    let strategy = solved.strategy().unwrap();
    let t = triplet(&w.spec, "factory_violation1.json");
    // The strategy node at the violation: the robot starts pick3 once the
    // cup is full (Section V, Behavior).
    let tracker = StrategyTracker::new(&w.spec.vars, &strategy).unwrap();
    let node = (0..strategy.nodes.len())
        .find(|&n| tracker.inputs(n).unwrap() == t.x && tracker.outputs(n).unwrap() == t.y)
        .expect("the strategy executes pick3 in the paper's state");
    let ctrl = controllable(w, &w.spec);
    let m = Monitor::with_controllable(&w.spec, ctrl.clone());
    let step = m.observe(&tracker, node, &t.x_next, None).unwrap();
    assert_eq!(step.scope, Scope::HardOnly);
    assert_eq!(step.successor, None, "the stone's move leaves the strategy");
    let r = relax(&w.spec, &step.violated, &t, &ctrl, &RelaxOptions { rank: Some(step.rank) }).unwrap();
    assert_eq!(r.relaxed.len(), 1);
    assert!(Monitor::with_controllable(&r.spec, ctrl).check(&t).unwrap().is_empty());
    assert!(!solve(w, &r.spec).realizable, "the stone in t3 blocks place3");
}
