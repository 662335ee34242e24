//! Relaxation (Formulas 2-4): what it admits, that it only adds behaviour,
//! that it is idempotent, that it prints back readably, and that relaxing
//! the paper's violations makes the spec unrealizable.

use mend_logic::{Entry, Format, Section, Spec, VarKind};
use mend_recover::sample::admitted_triplets;
use mend_recover::{relax, AssumptionId, Controllable, Kind, Monitor, RelaxOptions, Scope, Triplet};
use proptest::prelude::*;
use std::sync::OnceLock;

mod common;
use common::{load, EXAMPLE1, FIXTURE};
use mend_test_support::data;

struct Case {
    spec: Spec,
    monitor: Monitor,
    controllable: Controllable,
    admitted: Vec<Triplet>,
}

fn case(rel: &'static str) -> &'static Case {
    static FIX: OnceLock<Case> = OnceLock::new();
    static EX1: OnceLock<Case> = OnceLock::new();
    let cell = if rel == FIXTURE { &FIX } else { &EX1 };
    cell.get_or_init(|| {
        let spec = load(rel);
        let monitor = Monitor::new(&spec);
        let admitted = admitted_triplets(&monitor, 12, 3);
        Case { controllable: Controllable::infer(&spec), spec, monitor, admitted }
    })
}

fn names(spec: &Spec, kind: VarKind) -> usize {
    spec.vars.of_kind(kind).len()
}

/// A triplet: uniformly random, or an admitted one with a few bits flipped
/// (closer to what a robot observes).
fn triplet_for(c: &'static Case) -> impl Strategy<Value = Triplet> {
    let (ni, no) = (names(&c.spec, VarKind::Input), names(&c.spec, VarKind::Output));
    let random = (
        prop::collection::vec(any::<bool>(), ni),
        prop::collection::vec(any::<bool>(), no),
        prop::collection::vec(any::<bool>(), ni),
    )
        .prop_map(|(x, y, x_next)| Triplet { x, y, x_next });
    let near = (any::<prop::sample::Index>(), prop::collection::vec((0usize..3, any::<prop::sample::Index>()), 1..4))
        .prop_map(move |(pick, flips)| {
            let mut t = pick.get(&c.admitted).clone();
            for (part, i) in flips {
                let v = match part {
                    0 => &mut t.x,
                    1 => &mut t.y,
                    _ => &mut t.x_next,
                };
                if !v.is_empty() {
                    let k = i.index(v.len());
                    v[k] = !v[k];
                }
            }
            t
        });
    prop_oneof![random, near]
}

fn relax_with(c: &Case, spec: &Spec, t: &Triplet, scope: Scope, rank: Option<usize>) -> mend_recover::Relaxation {
    let monitor = Monitor::with_controllable(spec, c.controllable.clone());
    let i = monitor.check_scope(t, scope).unwrap();
    relax(spec, &i, t, &c.controllable, &RelaxOptions { rank }).unwrap()
}

fn formulas(spec: &Spec, s: Section) -> Vec<mend_logic::Formula> {
    spec.formulas(s).map(|f| f.formula.clone()).collect()
}

fn properties(
    c: &'static Case,
    t: Triplet,
    others: Vec<Triplet>,
    scope: Scope,
    rank: usize,
) -> Result<(), TestCaseError> {
    let before = c.monitor.check_scope(&t, scope).unwrap();
    let r = relax_with(c, &c.spec, &t, scope, Some(rank));
    prop_assert_eq!(r.relaxed.len(), before.len());
    let after = Monitor::with_controllable(&r.spec, c.controllable.clone());
    // The relaxed spec admits the triplet.
    prop_assert_eq!(after.check_scope(&t, scope).unwrap(), vec![]);
    // Relaxing only adds behaviours: whatever an assumption admitted, it
    // still admits.
    for o in others.iter().chain(&c.admitted) {
        for sc in [Scope::Full, Scope::HardOnly] {
            let was = c.monitor.check_scope(o, sc).unwrap();
            let now = after.check_scope(o, sc).unwrap();
            prop_assert!(now.iter().all(|id| was.contains(id)), "{:?} newly violates {:?}", o, now);
        }
    }
    // Relaxing the relaxed spec with the same triplet changes nothing (its
    // pursued goal is first now, so its rank is 0).
    let again = relax_with(c, &r.spec, &t, scope, Some(0));
    prop_assert!(again.relaxed.is_empty());
    prop_assert_eq!(&again.spec, &r.spec);
    // The original is untouched, and the relaxed spec prints and parses back
    // to the same formulas.
    prop_assert_eq!(&c.spec, &load(if std::ptr::eq(c, case(FIXTURE)) { FIXTURE } else { EXAMPLE1 }));
    let text = mend_logic::print(&r.spec, Format::StructuredSlugsPlus).unwrap();
    let back = mend_logic::parse_str("relaxed", &text, Format::StructuredSlugsPlus).unwrap();
    for s in Section::ALL {
        prop_assert_eq!(formulas(&back, s), formulas(&r.spec, s), "{}", s);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn fixture_relaxation_admits_adds_and_is_idempotent(
        t in triplet_for(case(FIXTURE)),
        others in prop::collection::vec(triplet_for(case(FIXTURE)), 4),
        full in any::<bool>(),
        rank in 0usize..3,
    ) {
        let scope = if full { Scope::Full } else { case(FIXTURE).monitor.scope_for(&t) };
        properties(case(FIXTURE), t, others, scope, rank)?;
    }

    #[test]
    fn example_1_relaxation_admits_adds_and_is_idempotent(
        t in triplet_for(case(EXAMPLE1)),
        others in prop::collection::vec(triplet_for(case(EXAMPLE1)), 8),
        full in any::<bool>(),
    ) {
        let scope = if full { Scope::Full } else { case(EXAMPLE1).monitor.scope_for(&t) };
        properties(case(EXAMPLE1), t, others, scope, 0)?;
    }
}

fn cooperative_realizable(spec: &Spec) -> bool {
    let options = mend_synth::SynthOptions { cooperative: true, ..Default::default() };
    mend_synth::solve::<mend_bdd::OxiddManager>(spec, options, &mend_synth::bdd_options_for(spec)).unwrap().realizable
}

fn example1_violation(spec: &Spec) -> Triplet {
    Triplet::from_json(&spec.vars, &std::fs::read_to_string(data("recover/example1_violation.json")).unwrap()).unwrap()
}

#[test]
fn example_1_relaxed_is_unrealizable() {
    let c = case(EXAMPLE1);
    assert!(cooperative_realizable(&c.spec));
    let t = example1_violation(&c.spec);
    let r = relax_with(c, &c.spec, &t, Scope::HardOnly, None);
    assert_eq!(r.relaxed.len(), 1);
    assert_eq!(r.relaxed[0].kind, Kind::Hard);
    assert!(!cooperative_realizable(&r.spec), "the obstacle in the aisle blocks move1");
}

#[test]
fn relaxed_formulas_print_as_readable_conjunctions() {
    let c = case(EXAMPLE1);
    let t = example1_violation(&c.spec);
    let r = relax_with(c, &c.spec, &t, Scope::HardOnly, None);
    let text = mend_logic::print(&r.spec, Format::StructuredSlugsPlus).unwrap();
    let expected = "# relaxed (Formula 2): admits the observed step\n\
        (p_obs_wlkwy -> p_obs_wlkwy') | p_robot_assm & !p_robot_aisle & !p_robot_wlkwy & !p_robot_load & !p_obs_assm \
        & !p_obs_aisle & p_obs_wlkwy & !p_obs_load & move1 & p_robot_assm' & !p_robot_aisle' & !p_robot_wlkwy' & \
        !p_robot_load' & !p_obs_assm' & p_obs_aisle' & !p_obs_wlkwy' & !p_obs_load'\n";
    assert!(text.contains(expected), "{text}");
    let init = "[ENV_INIT]\n# the observed input state X' (relaxation, Formula 4)\np_robot_assm\n!p_robot_aisle\n\
        !p_robot_wlkwy\n!p_robot_load\n!p_obs_assm\np_obs_aisle\n!p_obs_wlkwy\n!p_obs_load\n\n";
    assert!(text.contains(init), "{text}");
}

#[test]
fn skill_assumptions_relax_over_controllable_inputs_only() {
    // move1 "finished" without moving the robot: a skill failure.
    let c = case(EXAMPLE1);
    let t = Triplet::from_true_names(
        &c.spec.vars,
        &["p_robot_assm", "p_obs_wlkwy"],
        &["move1"],
        &["p_robot_assm", "p_obs_wlkwy"],
    )
    .unwrap();
    let r = relax_with(c, &c.spec, &t, Scope::Full, None);
    assert_eq!(r.relaxed.len(), 1);
    assert_eq!(r.relaxed[0].id, AssumptionId { section: Section::EnvTrans, index: 0 });
    let disjunct = mend_logic::print::formula_to_structured(&r.relaxed[0].disjunct, &c.spec.vars);
    assert_eq!(
        disjunct,
        "p_robot_assm & !p_robot_aisle & !p_robot_wlkwy & !p_robot_load & move1 & p_robot_assm' & !p_robot_aisle' & \
         !p_robot_wlkwy' & !p_robot_load'"
    );
    // An explicit controllable set is used as given.
    let only_assm = Controllable::from_names(&c.spec.vars, &["p_robot_assm"]).unwrap();
    let i = c.monitor.check_scope(&t, Scope::Full).unwrap();
    let r = relax(&c.spec, &i, &t, &only_assm, &RelaxOptions::default()).unwrap();
    let disjunct = mend_logic::print::formula_to_structured(&r.relaxed[0].disjunct, &c.spec.vars);
    assert_eq!(disjunct, "p_robot_assm & move1 & p_robot_assm'");
}

#[test]
fn the_pursued_goal_comes_first() {
    let c = case(FIXTURE);
    let t = c.admitted[0].clone();
    let goals = |s: &Spec| formulas(s, Section::SysLiveness);
    let r = relax_with(c, &c.spec, &t, Scope::Full, Some(1));
    assert_eq!(r.rotation, 1);
    let mut rotated = goals(&c.spec);
    rotated.rotate_left(1);
    assert_eq!(goals(&r.spec), rotated);
    // A cooperative rank past the system goals (an environment goal) keeps
    // the order.
    assert_eq!(goals(&relax_with(c, &c.spec, &t, Scope::Full, Some(2)).spec), goals(&c.spec));
    assert!(r.spec.entries(Section::EnvInit).iter().any(|e| matches!(e, Entry::Comment(_))));
}

/// Violation 1 of Section V on env_repair's version of the factory
/// (`three_violations`: the paper's t0..t3 are its k0..k3, its plate is the
/// stone), which the solver decides in about a second.
#[test]
fn violation_1_on_the_env_repair_fixture_makes_the_spec_unrealizable() {
    let c = case(FIXTURE);
    let at = |x: &[&str], y: &[&str], xn: &[&str]| Triplet::from_true_names(&c.spec.vars, x, y, xn).unwrap();
    let x = ["p_cup_k2", "p_base_x4", "p_cone_x3", "p_block_k1", "p_plate_k0"];
    // Before the violation: the spec started where the paper's run starts.
    let start = relax_with(c, &c.spec, &at(&x, &[], &x), Scope::Full, None);
    assert!(start.relaxed.is_empty());
    assert!(cooperative_realizable(&start.spec));
    let mut x_next = x;
    x_next[4] = "p_plate_k3";
    let t = at(&x, &["skill4"], &x_next);
    let m = Monitor::new(&start.spec);
    let i = m.check(&t).unwrap();
    let texts: Vec<&str> = i.iter().map(|id| m.assumption(*id).unwrap().text.as_str()).collect();
    assert_eq!(texts, ["p_plate_k0 -> p_plate_k0'"]);
    let r = relax(&start.spec, &i, &t, &c.controllable, &RelaxOptions::default()).unwrap();
    assert!(!cooperative_realizable(&r.spec), "the plate in k3 blocks the block's place skill");
}

/// A relaxed assumption is named by what was assumed, not by the disjunct
/// that spells a whole observed state (a kilobyte on a grid).
#[test]
fn a_relaxed_assumption_reads_as_the_original() {
    let c = case(EXAMPLE1);
    let t = example1_violation(&c.spec);
    let r = relax_with(c, &c.spec, &t, Scope::HardOnly, None);
    let texts: Vec<String> = mend_recover::monitor::env_safety(&r.spec).into_iter().map(|a| a.text).collect();
    assert!(texts.iter().any(|t| t == "p_obs_wlkwy -> p_obs_wlkwy' (relaxed)"), "{texts:?}");
    assert!(texts.iter().all(|t| t.len() < 200), "{texts:?}");
}
