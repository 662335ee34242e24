//! The monitor against Definition 2 evaluated naively, on the env_repair
//! fixture, on random formulas, and on the paper's Example 1.

use mend_logic::{Format, Section, Spec, VarKind};
use mend_recover::sample::admitted_triplets;
use mend_recover::{AssumptionId, Controllable, ControllableSource, Kind, Monitor, Scope, StrategyTracker, Triplet};
use proptest::prelude::*;
use std::sync::OnceLock;

mod common;
use common::{load, EXAMPLE1, FIXTURE};
use mend_test_support::data;

struct Fixture {
    spec: Spec,
    monitor: Monitor,
    admitted: Vec<Triplet>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let spec = load(FIXTURE);
        let monitor = Monitor::new(&spec);
        let admitted = admitted_triplets(&monitor, 16, 7);
        Fixture { spec, monitor, admitted }
    })
}

/// I by Definition 2, one assumption at a time with the tree evaluator.
fn naive(spec: &Spec, m: &Monitor, t: &Triplet, scope: Scope) -> Vec<AssumptionId> {
    let mut a = mend_logic::Assignment::new(spec.vars.len());
    for (i, v) in spec.vars.of_kind(VarKind::Input).into_iter().enumerate() {
        a.set_var(v, 0, t.x[i]);
        a.set_var(v, 1, t.x_next[i]);
    }
    for (i, v) in spec.vars.of_kind(VarKind::Output).into_iter().enumerate() {
        a.set_var(v, 0, t.y[i]);
    }
    m.assumptions()
        .iter()
        .filter(|x| scope == Scope::Full || x.kind == Kind::Hard)
        .filter(|x| !mend_logic::eval::eval(&x.formula, &spec.vars, &a))
        .map(|x| x.id)
        .collect()
}

fn triplet(ni: usize, no: usize) -> impl Strategy<Value = Triplet> {
    (
        prop::collection::vec(any::<bool>(), ni),
        prop::collection::vec(any::<bool>(), no),
        prop::collection::vec(any::<bool>(), ni),
    )
        .prop_map(|(x, y, x_next)| Triplet { x, y, x_next })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fixture_checks_match_definition_2_on_random_triplets(t in triplet(29, 8)) {
        let f = fixture();
        for scope in [Scope::Full, Scope::HardOnly] {
            prop_assert_eq!(f.monitor.check_scope(&t, scope).unwrap(), naive(&f.spec, &f.monitor, &t, scope));
        }
    }

    #[test]
    fn fixture_checks_match_definition_2_near_admitted_triplets(
        pick in any::<prop::sample::Index>(),
        flips in prop::collection::vec((0usize..3, 0usize..29), 0..3),
    ) {
        let f = fixture();
        prop_assume!(!f.admitted.is_empty());
        let mut t = pick.get(&f.admitted).clone();
        for (part, i) in flips {
            match part {
                0 => t.x[i] = !t.x[i],
                1 => t.y[i % 8] = !t.y[i % 8],
                _ => t.x_next[i] = !t.x_next[i],
            }
        }
        let scope = f.monitor.scope_for(&t);
        prop_assert_eq!(f.monitor.check(&t).unwrap(), naive(&f.spec, &f.monitor, &t, scope));
    }
}

/// Random formulas over inputs a, b, c (with primes) and output s.
fn formula() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        prop::sample::select(vec!["a", "b", "c", "a'", "b'", "c'", "s", "TRUE", "FALSE"]).prop_map(String::from),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|x| format!("!({x})")),
            (inner.clone(), prop::sample::select(vec!["&", "|", "->", "<->", "^"]), inner)
                .prop_map(|(x, op, y)| format!("({x}) {op} ({y})")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_formulas_match_definition_2_on_every_triplet(fs in prop::collection::vec(formula(), 1..5)) {
        let text = format!("[INPUT]\na\nb\nc\n[OUTPUT]\ns\n[ENV_TRANS_HARD]\n{}\n", fs.join("\n"));
        let spec = mend_logic::parse_str("t", &text, Format::StructuredSlugsPlus).unwrap();
        let m = Monitor::new(&spec);
        for bits in 0u32..128 {
            let b = |i: u32| bits >> i & 1 == 1;
            let t = Triplet { x: vec![b(0), b(1), b(2)], y: vec![b(3)], x_next: vec![b(4), b(5), b(6)] };
            prop_assert_eq!(m.check_scope(&t, Scope::Full).unwrap(), naive(&spec, &m, &t, Scope::Full));
        }
    }
}

#[test]
fn inferred_controllable_inputs_match_the_scenario() {
    let f = fixture();
    let c = f.monitor.controllable();
    assert_eq!(c.source, ControllableSource::SkillAssumptions);
    let expected = std::fs::read_to_string(data("fixtures/env_repair/three_violations/test/controllable_inputs.json"))
        .expect("test data");
    assert_eq!(c.vars(), Controllable::from_json(&f.spec.vars, &expected).unwrap().vars());
    assert_eq!(c.vars().len(), 17);
}

#[test]
fn example_1_violates_only_the_static_obstacle_assumption() {
    let spec = load(EXAMPLE1);
    let m = Monitor::new(&spec);
    let t = Triplet::from_json(&spec.vars, &std::fs::read_to_string(data("recover/example1_violation.json")).unwrap())
        .unwrap();
    assert_eq!(m.scope_for(&t), Scope::HardOnly);
    let i = m.check(&t).unwrap();
    let texts: Vec<&str> = i.iter().map(|id| m.assumption(*id).unwrap().text.as_str()).collect();
    assert_eq!(texts, ["p_obs_wlkwy -> p_obs_wlkwy'"]);
    assert_eq!(m.assumption(i[0]).unwrap().line, Some(42));
    // Had move1 finished there, the robot not moving would break its
    // postcondition too.
    let full: Vec<AssumptionId> = m.check_scope(&t, Scope::Full).unwrap();
    assert_eq!(full, vec![AssumptionId { section: Section::EnvTrans, index: 0 }, i[0]]);
    assert!(m.impossible(&t.x_next).unwrap().is_empty());
}

#[test]
fn an_object_in_two_places_is_impossible_by_itself() {
    let f = fixture();
    let mut t = Triplet::empty(&f.spec.vars);
    for name in ["p_cup_ee", "p_block_ee", "p_base_x4", "p_cone_x3", "p_plate_k3"] {
        let pos = f.spec.vars.of_kind(VarKind::Input).iter().position(|v| f.spec.vars.name(*v) == name).unwrap();
        t.x_next[pos] = true;
    }
    let texts: Vec<&str> = f
        .monitor
        .impossible(&t.x_next)
        .unwrap()
        .iter()
        .map(|id| f.monitor.assumption(*id).unwrap().text.as_str())
        .collect();
    assert_eq!(texts, ["!(p_cup_ee & p_block_ee)", "!(p_cup_ee' & p_block_ee')"]);
}

#[test]
fn example_1_violation_leaves_the_strategy() {
    let spec = load(EXAMPLE1);
    let mut solved = mend_synth::solve::<mend_bdd::OxiddManager>(
        &spec,
        mend_synth::SynthOptions { cooperative: true, ..Default::default() },
        &mend_synth::bdd_options_for(&spec),
    )
    .unwrap();
    assert!(solved.realizable);
    let strategy = solved.strategy().unwrap();
    let tracker = StrategyTracker::new(&spec.vars, &strategy).unwrap();
    let m = Monitor::new(&spec);
    let names = |v: &[bool]| Triplet::true_names(&spec.vars, VarKind::Input, v).join(" ");
    let start =
        tracker.initial(&Triplet::from_true_names(&spec.vars, &["p_robot_assm", "p_obs_wlkwy"], &[], &[]).unwrap().x);
    let mut node = start.unwrap();
    // Follow the strategy until move1 runs in assm.
    while tracker.outputs(node).unwrap() != [true] {
        let next = strategy.nodes[node].trans[0];
        node = next;
    }
    assert_eq!(names(&tracker.inputs(node).unwrap()), "p_robot_assm p_obs_wlkwy");
    let expected =
        Triplet::from_true_names(&spec.vars, &["p_robot_assm"], &[], &["p_robot_aisle", "p_obs_wlkwy"]).unwrap();
    let step = m.observe(&tracker, node, &expected.x_next, None).unwrap();
    assert!(step.violated.is_empty() && step.successor.is_some(), "{step:?}");
    let surprise =
        Triplet::from_true_names(&spec.vars, &["p_robot_assm"], &[], &["p_robot_assm", "p_obs_aisle"]).unwrap();
    let step = m.observe(&tracker, node, &surprise.x_next, None).unwrap();
    assert_eq!(step.successor, None);
    assert_eq!(step.scope, Scope::HardOnly);
    assert_eq!(step.violated.len(), 1);
    assert_eq!(step.rank, 0);
}

#[test]
fn local_search_finds_admitted_fixture_triplets() {
    let f = fixture();
    assert!(f.admitted.len() >= 8, "{}", f.admitted.len());
    for t in &f.admitted {
        assert!(naive(&f.spec, &f.monitor, t, Scope::Full).is_empty());
    }
}
