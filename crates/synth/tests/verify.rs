//! The independent strategy checker (`mend_synth::verify`): every strategy
//! mend produces for the corpus passes, Slugs' own JSON strategies pass, and
//! broken strategies are rejected for the right reason.

use mend_bdd::{BddOptions, OxiddManager};
use mend_logic::{parse_str, Assignment, Format, Formula, Section, Spec};
use mend_synth::verify::{
    parse_strategy_json, verify, verify_with, InitialNodes, VerifyError, VerifyOptions, VerifyReport,
};
use mend_synth::{solve, Semantics, Strategy, StrategyNode, SynthOptions};

mod common;
use common::checks::{check_witness, no_goal_free_cycle};
use common::{bench_dir, expected_jsons, load};
use std::time::Instant;

fn inline(text: &str) -> Spec {
    parse_str("inline.slugsin", text, Format::Slugsin).unwrap()
}

fn standard() -> VerifyOptions {
    VerifyOptions::default()
}

fn cooperative() -> VerifyOptions {
    VerifyOptions { cooperative: true, ..VerifyOptions::default() }
}

fn mend_strategy(spec: &Spec, cooperative: bool) -> Strategy {
    let mut solved = solve::<OxiddManager>(
        spec,
        SynthOptions { cooperative, ..SynthOptions::default() },
        &mend_synth::bdd_options_for(spec),
    )
    .unwrap();
    assert!(solved.realizable);
    solved.strategy().unwrap()
}

/// Strategies above this size are left out of the corpus run (none is, today).
const MAX_NODES: usize = 5000;

#[test]
fn corpus_strategies_are_winning() {
    let all = expected_jsons();
    assert!(all.len() > 50, "expected strategies missing");
    let mut failures = Vec::new();
    let mut checked = 0;
    let mut lines = Vec::new();
    // Cooperative strategies that use a rank pursuing an environment goal.
    let mut env_ranks = 0;
    // Standard strategies that win by leaving the environment without a move.
    let mut dead_end_wins = Vec::new();
    for (spec_path, json_path, coop) in all {
        let t0 = Instant::now();
        let spec = load(&spec_path);
        let text = std::fs::read_to_string(&json_path).unwrap();
        let expected = parse_strategy_json(&text).unwrap_or_else(|e| panic!("{}: {e}", json_path.display()));
        assert_eq!(expected.to_json(), text, "{}: JSON round trip", json_path.display());
        if expected.nodes.len() > MAX_NODES {
            eprintln!("skipped {} ({} nodes)", json_path.display(), expected.nodes.len());
            continue;
        }
        let mine = mend_strategy(&spec, coop);
        let t1 = Instant::now();
        let sys_goals = spec.count(Section::SysLiveness).max(1);
        if coop && mine.nodes.iter().any(|n| n.rank >= sys_goals) {
            env_ranks += 1;
        }
        let name = json_path.strip_prefix(bench_dir().join("expected")).unwrap().display().to_string();
        // Standard conditions for both; the cooperative extras for cooperative strategies.
        let mut runs: Vec<(&str, &Strategy, VerifyOptions)> =
            vec![("mend", &mine, standard()), ("slugs json", &expected, standard())];
        if coop {
            runs.push(("mend", &mine, cooperative()));
            runs.push(("slugs json", &expected, cooperative()));
        }
        let mut last: Option<VerifyReport> = None;
        for (who, s, opts) in runs {
            match verify(&spec, s, &opts) {
                Ok(r) => last = Some(r),
                Err(e) => failures.push(format!("{name} ({who}, cooperative check {}): {e}", opts.cooperative)),
            }
        }
        // Standard strategies may or may not meet the cooperative extras: record which.
        let extras = if coop {
            String::new()
        } else {
            match verify(&spec, &mine, &cooperative()) {
                Ok(_) => " (also meets the cooperative extras)".to_string(),
                Err(e) => {
                    if matches!(e, VerifyError::DeadEnd { .. }) {
                        dead_end_wins.push(name.clone());
                    }
                    format!(" (not the cooperative extras: {})", e.to_string().lines().next().unwrap())
                }
            }
        };
        if let Some(r) = last {
            lines.push(format!(
                "{name}: {} nodes, {} edges, {} initial, {} SCCs; solve {:.2}s, verify {:.2}s{extras}",
                r.nodes,
                r.edges,
                r.initial_nodes,
                r.sccs_examined,
                (t1 - t0).as_secs_f64(),
                t1.elapsed().as_secs_f64(),
            ));
        }
        checked += 1;
    }
    eprintln!("{}", lines.join("\n"));
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
    assert!(checked > 50, "only {checked} strategies checked");
    assert!(env_ranks >= 5, "only {env_ranks} cooperative strategies use environment ranks");
    // env_repair's fixture wins standard synthesis vacuously (and is
    // unrealizable in cooperative mode).
    assert!(dead_end_wins.iter().any(|n| n.contains("three_violations")), "{dead_end_wins:?}");
}

/// Under `--sysInitRoboticsSemantics` the initial nodes must be every state
/// allowed by both initial conditions: mend's robotics-realizable
/// strategies pass, and for specs realizable only under standard semantics
/// the robotics check names an uncovered state.
#[test]
fn robotics_semantics_coverage() {
    let robotics = VerifyOptions { semantics: Semantics::Robotics, ..VerifyOptions::default() };
    let (mut pass, mut fail) = (0, 0);
    // Every (spec, mode) with an expected strategy is realizable under
    // standard semantics; the large ones add nothing here but time.
    for (spec_path, json_path, coop) in expected_jsons() {
        if std::fs::metadata(&json_path).unwrap().len() > 100_000 {
            continue;
        }
        let spec = load(&spec_path);
        let opts = SynthOptions { cooperative: coop, semantics: Semantics::Robotics, ..SynthOptions::default() };
        let mut solved = solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).unwrap();
        let strategy = solved.strategy().unwrap();
        let res = verify(&spec, &strategy, &robotics);
        if solved.realizable {
            assert!(res.is_ok(), "{}: {}", json_path.display(), res.unwrap_err());
            pass += 1;
        } else {
            assert!(
                matches!(res, Err(VerifyError::StateNotCovered { .. })),
                "{}: expected an uncovered state, got {res:?}",
                json_path.display()
            );
            fail += 1;
        }
    }
    eprintln!("robotics semantics: {pass} strategies pass, {fail} rejected as expected");
    assert!(pass > 10 && fail > 0, "{pass} pass, {fail} rejected");
}

// ---------------------------------------------------------------------------
// Mutations on slugs-examples/simple_safety_example.slugsin:
//   inputs a b, output c; ENV_INIT !a | !b; SYS_INIT c; ENV_TRANS a' | b';
//   SYS_TRANS c' ^ a'. Slugs' (and mend's) strategy:
//   0 (a0 b0 c1) 1 (a0 b1 c1) 2 (a1 b0 c1) 3 (a1 b0 c0) 4 (a1 b1 c0),
//   every node -> [1, 3, 4].

fn simple_safety() -> (Spec, Strategy) {
    let spec = load(&bench_dir().join("slugs-examples/simple_safety_example.slugsin"));
    let s = mend_strategy(&spec, false);
    assert_eq!(s.nodes.len(), 5);
    assert!(s.nodes.iter().all(|n| n.trans == vec![1, 3, 4]));
    (spec, s)
}

#[test]
fn simple_safety_passes() {
    let (spec, s) = simple_safety();
    let r = verify(&spec, &s, &standard()).unwrap();
    assert_eq!((r.nodes, r.edges, r.initial_nodes, r.reachable_nodes), (5, 15, 3, 5));
    assert!(verify(&spec, &s, &cooperative()).is_ok());
    assert!(r.to_string().contains("5 nodes"), "{r}");
    // The other BDD backend gives the same report.
    let b = verify_with::<mend_bdd::BiodivineManager>(&spec, &s, &standard(), &BddOptions::small()).unwrap();
    assert_eq!(VerifyReport { elapsed: r.elapsed, ..b }, r);
}

#[test]
fn removed_edge_is_a_missing_input() {
    let (spec, mut s) = simple_safety();
    // Node 0 forgets its answer to a'=1, b'=1 (ρe allows it: a' | b').
    s.nodes[0].trans = vec![1, 3];
    let e = verify(&spec, &s, &standard()).unwrap_err();
    match &e {
        VerifyError::MissingInput { node: 0, inputs, admissible, successors: 2, .. } => {
            assert_eq!((inputs.get("a"), inputs.get("b")), (Some(true), Some(true)));
            assert_eq!(*admissible, 3.0);
        }
        other => panic!("wrong reason: {other}"),
    }
    let msg = e.to_string();
    assert!(msg.contains("node 0") && msg.contains("a=1, b=1"), "{msg}");
}

#[test]
fn redirected_edge_violates_safety() {
    let (spec, mut s) = simple_safety();
    // 0 -> 3 answers a'=1 b'=0 with c'=0; node 2 has the same input but c=1,
    // and c' ^ a' is false for a'=1, c'=1.
    s.nodes[0].trans = vec![1, 2, 4];
    let e = verify(&spec, &s, &standard()).unwrap_err();
    match &e {
        VerifyError::SysSafety { node: 0, successor: 2, place, from, to } => {
            assert_eq!(place.section, Section::SysTrans);
            assert_eq!(place.line, Some(18));
            assert_eq!(from.to_string(), "a=0, b=0, c=1");
            assert_eq!(to.to_string(), "a=1, b=0, c=1");
        }
        other => panic!("wrong reason: {other}"),
    }
    assert!(e.to_string().contains("edge 0 -> 2 violates the system safety [SYS_TRANS] formula #0 (line 18)"), "{e}");
}

#[test]
fn duplicate_input_is_rejected() {
    let (spec, mut s) = simple_safety();
    s.nodes[2].trans = vec![1, 3, 4, 3];
    let e = verify(&spec, &s, &standard()).unwrap_err();
    assert!(matches!(e, VerifyError::DuplicateInput { node: 2, first: 3, second: 3, .. }), "{e}");
    // Two different nodes with the same input: 2 and 3 both have a=1 b=0.
    let (spec, mut s) = simple_safety();
    s.nodes[1].trans = vec![1, 3, 4, 2];
    let e = verify(&spec, &s, &standard()).unwrap_err();
    assert!(matches!(e, VerifyError::DuplicateInput { node: 1, first: 3, second: 2, .. }), "{e}");
    assert!(e.to_string().contains("a=1, b=0"), "{e}");
}

#[test]
fn inadmissible_successor_is_rejected() {
    let (spec, mut s) = simple_safety();
    // An extra node with input a=0 b=0, which violates ρe (a' | b').
    s.nodes.push(StrategyNode { rank: 0, state: vec![false, false, false], trans: vec![1, 3, 4] });
    s.nodes[4].trans = vec![1, 3, 4, 5];
    let e = verify(&spec, &s, &standard()).unwrap_err();
    match &e {
        VerifyError::InputNotAdmissible { node: 4, successor: 5, place: Some(p), .. } => {
            assert_eq!((p.section, p.line), (Section::EnvTrans, Some(15)))
        }
        other => panic!("wrong reason: {other}"),
    }
}

#[test]
fn initial_coverage() {
    // Node 1 (the only initial node with input a=0 b=1) gets rank 1: then no
    // initial node answers that admissible initial input.
    let (spec, mut s) = simple_safety();
    s.nodes[1].rank = 1;
    let e = verify(&spec, &s, &standard()).unwrap_err();
    match &e {
        VerifyError::InputNotCovered { inputs } => assert_eq!(inputs.to_string(), "a=0, b=1"),
        other => panic!("wrong reason: {other}"),
    }
    // Explicit initial nodes: 0..3 covers, 0..2 misses a=1 b=0, and 0..4
    // includes node 3 (c=0), which violates SYS_INIT.
    let (spec, s) = simple_safety();
    let with = |k| VerifyOptions { initial: InitialNodes::Prefix(k), ..VerifyOptions::default() };
    assert_eq!(verify(&spec, &s, &with(3)).unwrap().initial_nodes, 3);
    let e = verify(&spec, &s, &with(2)).unwrap_err();
    assert!(matches!(&e, VerifyError::InputNotCovered { inputs } if inputs.to_string() == "a=1, b=0"), "{e}");
    assert!(matches!(verify(&spec, &s, &with(6)), Err(VerifyError::InitialCount { asked: 6, nodes: 5 })));
    let e = verify(&spec, &s, &with(4)).unwrap_err();
    match &e {
        VerifyError::InitialViolates { node: 3, place, state } => {
            assert_eq!(place.section, Section::SysInit);
            assert_eq!(state.to_string(), "a=1, b=0, c=0");
        }
        other => panic!("wrong reason: {other}"),
    }
    // Robotics semantics: the three initial nodes are all of θe ∧ θs.
    let robotics = VerifyOptions { semantics: Semantics::Robotics, ..VerifyOptions::default() };
    assert!(verify(&spec, &s, &robotics).is_ok());
}

#[test]
fn variables_are_matched_by_name() {
    let (spec, s) = simple_safety();
    // Permuting the variables (and every state alike) changes nothing.
    let perm = [2, 0, 1];
    let permuted = Strategy {
        variables: perm.iter().map(|&i| s.variables[i].clone()).collect(),
        nodes: s
            .nodes
            .iter()
            .map(|n| StrategyNode { state: perm.iter().map(|&i| n.state[i]).collect(), ..n.clone() })
            .collect(),
    };
    assert!(verify(&spec, &permuted, &standard()).is_ok());
    let mut extra = s.clone();
    extra.variables[2] = "d".into();
    let e = verify(&spec, &extra, &standard()).unwrap_err();
    assert!(matches!(&e, VerifyError::UnknownVariable { name } if name == "d"), "{e}");
    let mut missing = s.clone();
    missing.variables.pop();
    for n in &mut missing.nodes {
        n.state.pop();
    }
    let e = verify(&spec, &missing, &standard()).unwrap_err();
    assert!(matches!(&e, VerifyError::MissingVariable { name } if name == "c"), "{e}");
    let mut twice = s.clone();
    twice.variables[2] = "a".into();
    assert!(matches!(verify(&spec, &twice, &standard()), Err(VerifyError::DuplicateVariable { .. })));
    let mut short = s.clone();
    short.nodes[3].state.pop();
    assert!(matches!(verify(&spec, &short, &standard()), Err(VerifyError::Malformed { node: 3, .. })));
    let mut dangling = s;
    dangling.nodes[4].trans.push(9);
    assert!(matches!(verify(&spec, &dangling, &standard()), Err(VerifyError::Malformed { node: 4, .. })));
}

// ---------------------------------------------------------------------------
// Liveness on a tiny spec: input r, output g; g may only be set when r is
// (g' -> r'); the environment sets r infinitely often, the system must set
// g infinitely often. Nodes are (r, g).

const GRANT: &str = "[INPUT]\nr\n\n[OUTPUT]\ng\n\n[SYS_TRANS]\n| ! g' r'\n\n[ENV_LIVENESS]\nr\n\n[SYS_LIVENESS]\ng\n";

fn node(state: &[bool], trans: &[usize]) -> StrategyNode {
    StrategyNode { rank: 0, state: state.to_vec(), trans: trans.to_vec() }
}

fn grant_strategy(nodes: Vec<StrategyNode>) -> Strategy {
    Strategy { variables: vec!["r".into(), "g".into()], nodes }
}

#[test]
fn liveness_cycles() {
    let spec = inline(GRANT);
    let mine = mend_strategy(&spec, false);
    assert!(verify(&spec, &mine, &standard()).is_ok());
    assert!(verify(&spec, &mend_strategy(&spec, true), &cooperative()).is_ok());

    // Grant whenever r: 0 = (r0 g0), 1 = (r1 g1). The self-loop 0 -> 0 never
    // grants, but r never holds on it either: not a fair play, so accepted.
    let good = grant_strategy(vec![node(&[false, false], &[0, 1]), node(&[true, true], &[0, 1])]);
    let r = verify(&spec, &good, &standard()).unwrap();
    assert_eq!((r.initial_nodes, r.edges, r.sccs_examined), (2, 4, 1));

    // The goal-reaching path cut: node 1 never grants. The cycle 0 -> 1 -> 0
    // (or the loop at 1) sees r infinitely often and g never.
    let cut = grant_strategy(vec![node(&[false, false], &[0, 1]), node(&[true, false], &[0, 1])]);
    let e = verify(&spec, &cut, &standard()).unwrap_err();
    match &e {
        VerifyError::LosingCycle { goal, cycle, states } => {
            assert_eq!((goal.section, goal.index, goal.line), (Section::SysLiveness, 0, Some(14)));
            assert!(cycle.contains(&1), "{cycle:?}");
            assert_eq!(states.len(), cycle.len());
            check_witness(&spec, &cut, cycle, goal.index);
        }
        other => panic!("wrong reason: {other}"),
    }
    assert!(e.to_string().contains("[SYS_LIVENESS] formula #0 (line 14)"), "{e}");

    // Granting only on the second request in a row loses: 0 = (r0 g0),
    // 1 = (r1 g0), 2 = (r1 g1). The environment alternates 0 -> 1 -> 0: r
    // holds infinitely often, the grant at node 2 is never reached.
    let second = grant_strategy(vec![
        node(&[false, false], &[0, 1]),
        node(&[true, false], &[0, 2]),
        node(&[true, true], &[0, 1]),
    ]);
    let e = verify(&spec, &second, &standard()).unwrap_err();
    match &e {
        VerifyError::LosingCycle { cycle, goal, .. } => {
            assert!(!cycle.contains(&2), "{cycle:?}");
            check_witness(&spec, &second, cycle, goal.index);
        }
        other => panic!("wrong reason: {other}"),
    }
    // Granting the first request too (0 -> 2 instead of 0 -> 1) wins: the
    // only cycles without a grant are the loop at 0, where r never holds.
    let mut fixed = second.clone();
    fixed.nodes[0].trans = vec![0, 2];
    let r = verify(&spec, &fixed, &standard()).unwrap();
    assert_eq!(r.reachable_nodes, 3);
}

// ---------------------------------------------------------------------------
// Exhaustive single mutations of firefighting (9 variables, 6 system goals,
// environment liveness TRUE): removing any edge, duplicating any edge, and
// redirecting any edge to any other node with the same input.

#[test]
fn firefighting_mutations() {
    let spec = load(&bench_dir().join("slugs-examples/firefighting.slugsin"));
    let s = mend_strategy(&spec, false);
    let small = BddOptions::small();
    let check = |s: &Strategy| verify_with::<OxiddManager>(&spec, s, &standard(), &small);
    assert_eq!(check(&s).unwrap().initial_nodes, 1);
    assert!(spec.formulas(Section::EnvLiveness).all(|f| f.formula == Formula::tt()));
    let sys_trans = Formula::and_all(spec.slugs_view(Section::SysTrans).iter().map(|f| f.formula.clone()));
    let inputs: Vec<usize> = (0..s.variables.len())
        .filter(|&p| {
            let Some(mend_logic::Symbol::Bool(id)) = spec.vars.lookup(&s.variables[p]) else { panic!() };
            spec.vars.kind(id) == mend_logic::VarKind::Input
        })
        .collect();
    let input = |u: usize| -> Vec<bool> { inputs.iter().map(|&p| s.nodes[u].state[p]).collect() };
    let safe = |u: usize, v: usize| -> bool {
        let mut a = Assignment::new(spec.vars.len());
        for (p, name) in s.variables.iter().enumerate() {
            let Some(mend_logic::Symbol::Bool(id)) = spec.vars.lookup(name) else { panic!() };
            a.set_var(id, 0, s.nodes[u].state[p]);
            a.set_var(id, 1, s.nodes[v].state[p]);
        }
        mend_logic::eval::eval(&sys_trans, &spec.vars, &a)
    };
    let (mut removed, mut duplicated, mut unsafe_, mut losing, mut still_winning) = (0, 0, 0, 0, 0);
    for u in 0..s.nodes.len() {
        for k in 0..s.nodes[u].trans.len() {
            let v = s.nodes[u].trans[k];
            let mut m = s.clone();
            m.nodes[u].trans.remove(k);
            match check(&m) {
                Err(VerifyError::MissingInput { node, inputs: got, .. }) if node == u => {
                    let want: Vec<bool> = input(v);
                    assert_eq!(got.0.iter().map(|(_, b)| *b).collect::<Vec<_>>(), want);
                    removed += 1;
                }
                other => panic!("removing {u} -> {v}: {other:?}"),
            }
            let mut m = s.clone();
            m.nodes[u].trans.push(v);
            match check(&m) {
                Err(VerifyError::DuplicateInput { node, .. }) if node == u => duplicated += 1,
                other => panic!("duplicating {u} -> {v}: {other:?}"),
            }
            for w in (0..s.nodes.len()).filter(|&w| w != v && input(w) == input(v)) {
                let mut m = s.clone();
                m.nodes[u].trans[k] = w;
                match check(&m) {
                    Err(VerifyError::SysSafety { node, successor, .. }) if node == u && successor == w => {
                        assert!(!safe(u, w), "{u} -> {w} is safe");
                        unsafe_ += 1;
                    }
                    Err(VerifyError::LosingCycle { goal, cycle, .. }) => {
                        assert!(safe(u, w));
                        check_witness(&spec, &m, &cycle, goal.index);
                        assert!(!no_goal_free_cycle(&spec, &m));
                        losing += 1;
                    }
                    Ok(_) => {
                        assert!(safe(u, w));
                        assert!(no_goal_free_cycle(&spec, &m), "{u} -> {w}: accepted with a losing cycle");
                        still_winning += 1;
                    }
                    Err(other) => panic!("redirecting {u} -> {v} to {w}: {other}"),
                }
            }
        }
    }
    eprintln!(
        "firefighting: {removed} removals, {duplicated} duplications, redirections: {unsafe_} unsafe, {losing} \
         losing cycles, {still_winning} still winning"
    );
    assert!(removed > 50 && duplicated == removed && unsafe_ > 0 && losing > 0);
}

// ---------------------------------------------------------------------------
// Cooperative extras.

#[test]
fn cooperative_extras() {
    // The system can block the environment's goal (b -> !a') and has no goal
    // of its own (FALSE): it wins the standard game vacuously by keeping b.
    let spec =
        inline("[INPUT]\na\n\n[OUTPUT]\nb\n\n[ENV_TRANS]\n| ! b ! a'\n\n[ENV_LIVENESS]\na\n\n[SYS_LIVENESS]\n0\n");
    let blocking = Strategy {
        variables: vec!["a".into(), "b".into()],
        nodes: vec![node(&[false, true], &[0]), node(&[true, true], &[0])],
    };
    assert!(verify(&spec, &blocking, &standard()).is_ok());
    let e = verify(&spec, &blocking, &cooperative()).unwrap_err();
    match &e {
        VerifyError::EnvGoalUnreachable { node: 0, goal, state } => {
            assert_eq!(goal.section, Section::EnvLiveness);
            assert_eq!(state.to_string(), "a=0, b=1");
        }
        other => panic!("wrong reason: {other}"),
    }
    // And mend agrees: standard realizable, cooperative not.
    let coop = SynthOptions { cooperative: true, ..SynthOptions::default() };
    assert!(!solve::<OxiddManager>(&spec, coop, &mend_synth::bdd_options_for(&spec)).unwrap().realizable);
    assert!(verify(&spec, &mend_strategy(&spec, false), &standard()).is_ok());

    // The system may stop the environment dead (ENV_TRANS !b): standard
    // semantics count that as a win, cooperative semantics do not.
    let spec = inline("[INPUT]\na\n\n[OUTPUT]\nb\n\n[ENV_TRANS]\n! b\n\n[SYS_LIVENESS]\n0\n");
    let stuck = Strategy {
        variables: vec!["a".into(), "b".into()],
        nodes: vec![node(&[false, true], &[]), node(&[true, true], &[])],
    };
    let r = verify(&spec, &stuck, &standard()).unwrap();
    assert_eq!((r.dead_ends, r.edges), (2, 0));
    let e = verify(&spec, &stuck, &cooperative()).unwrap_err();
    assert!(matches!(e, VerifyError::DeadEnd { node: 0, .. }), "{e}");
    // A dead end must have no successors.
    let mut wrong = stuck.clone();
    wrong.nodes[0].trans = vec![0];
    assert!(matches!(verify(&spec, &wrong, &standard()), Err(VerifyError::InputNotAdmissible { node: 0, .. })));
}

// ---------------------------------------------------------------------------
// The JSON reader.

#[test]
fn json_reader() {
    let (_, s) = simple_safety();
    assert_eq!(Strategy::from_json(&s.to_json()).unwrap(), s);
    let empty = Strategy { variables: vec!["a".into()], nodes: vec![] };
    assert_eq!(parse_strategy_json(&empty.to_json()).unwrap(), empty);
    // Booleans are accepted for states, ids may come in any order.
    let t = r#"{"variables": ["a", "b"], "nodes": {"1": {"rank": 2, "state": [true, 0], "trans": [0]},
                "0": {"rank": 0, "state": [0, 1], "trans": [1, 0]}}}"#;
    let p = parse_strategy_json(t).unwrap();
    assert_eq!(p.nodes[1], StrategyNode { rank: 2, state: vec![true, false], trans: vec![0] });
    let bad = |text: &str, want: &str| {
        let e = parse_strategy_json(text).unwrap_err().to_string();
        assert!(e.contains(want), "{text}: {e}");
    };
    bad("{\"variables\": [\"a\"], \"nodes\": {", "line 1 column");
    bad("[]", "top level is not an object");
    bad(r#"{"nodes": {}}"#, "no \"variables\"");
    bad(r#"{"variables": ["a", 3], "nodes": {}}"#, "variable #1 is not a string");
    bad(r#"{"variables": ["a"]}"#, "no \"nodes\"");
    bad(r#"{"variables": ["a"], "nodes": {"x": {}}}"#, "node id \"x\"");
    bad(r#"{"variables": ["a"], "nodes": {"1": {"rank": 0, "state": [0], "trans": []}}}"#, "out of range");
    bad(r#"{"variables": ["a"], "nodes": {"0": {"state": [0], "trans": []}}}"#, "node 0 has no \"rank\"");
    bad(r#"{"variables": ["a"], "nodes": {"0": {"rank": 0, "state": [2], "trans": []}}}"#, "not 0 or 1");
    bad(r#"{"variables": ["a"], "nodes": {"0": {"rank": 0, "state": [0, 1], "trans": []}}}"#, "2 values for 1");
    bad(r#"{"variables": ["a"], "nodes": {"0": {"rank": 0, "state": [0], "trans": [1]}}}"#, "successor 1");
    bad(r#"{"variables": ["a"], "nodes": {"0": {"rank": -1, "state": [0], "trans": []}}}"#, "\"rank\"");
}
