//! The independent checker (`mend_synth::verify`, `mend verify`) on a
//! generated 10 x 10 warehouse (403 inputs): mend's cooperative strategy
//! passes, and the mistakes a shortcut in the checker's per-node sets could
//! let through are rejected for the right reason: a node missing exactly one
//! of its admissible next inputs, a node missing its only one, a successor
//! whose input the environment may not choose, an edge that breaks the
//! system's safety.

mod common;

use common::{arg, mend, stderr, stdout, temp_dir};
use mend_bdd::OxiddManager;
use mend_logic::{Assignment, Compiled, Formula, Section, Spec, Symbol};
use mend_synth::verify::{verify, VerifyError, VerifyOptions};
use mend_synth::{solve, Strategy, StrategyNode, SynthOptions};
use mend_world::generate::GridWorkspace;

/// The scenario `mend gen --width 10 --height 10 --obstacles 3 --carried 1
/// --blockages 3` writes.
fn warehouse_toml() -> String {
    let w = GridWorkspace { obstacles: 3, carried: 1, blockages: 3, ..GridWorkspace::grid(10, 10) };
    w.to_toml().unwrap()
}

/// The warehouse's spec text; with `noise`, one more input that nothing
/// constrains, so every node has two admissible next inputs per move.
fn warehouse_text(noise: bool) -> String {
    let scenario = mend_world::parse_scenario("w10.toml", &warehouse_toml()).unwrap();
    let text = mend_world::compile(&scenario).unwrap().text;
    if noise {
        assert!(text.starts_with("[INPUT]\n"));
        text.replacen("[INPUT]\n", "[INPUT]\nnoise\n", 1)
    } else {
        text
    }
}

fn parse(text: &str) -> Spec {
    mend_logic::parse_str("w10.structuredslugsplus", text, mend_logic::Format::StructuredSlugsPlus).unwrap()
}

fn cooperative() -> VerifyOptions {
    VerifyOptions { cooperative: true, ..VerifyOptions::default() }
}

/// mend's cooperative strategy for `spec`; it passes the checker.
fn strategy(spec: &Spec) -> Strategy {
    let opts = SynthOptions { cooperative: true, ..SynthOptions::default() };
    let mut solved = solve::<OxiddManager>(spec, opts, &mend_synth::bdd_options_for(spec)).unwrap();
    assert!(solved.realizable);
    let s = solved.strategy().unwrap();
    let r = verify(spec, &s, &cooperative()).unwrap();
    assert_eq!(r.nodes, s.nodes.len());
    s
}

/// A strategy's input values of node `u`, by input position.
fn inputs_of(spec: &Spec, s: &Strategy, u: usize) -> Vec<(String, bool)> {
    s.variables
        .iter()
        .zip(&s.nodes[u].state)
        .filter(|(n, _)| match spec.vars.lookup(n) {
            Some(Symbol::Bool(id)) => spec.vars.kind(id) == mend_logic::VarKind::Input,
            _ => panic!("{n}"),
        })
        .map(|(n, v)| (n.clone(), *v))
        .collect()
}

/// Whether a section's formulas (with their `_HARD` part) hold from node
/// state `from` to `to`, by direct evaluation: the tests' own oracle.
fn holds(spec: &Spec, s: &Strategy, section: Section, from: &[bool], to: &[bool]) -> bool {
    let all = Compiled::new(&Formula::and_all(spec.slugs_view(section).iter().map(|f| f.formula.clone())));
    let mut a = Assignment::new(spec.vars.len());
    for (p, name) in s.variables.iter().enumerate() {
        let Some(Symbol::Bool(id)) = spec.vars.lookup(name) else { panic!("{name}") };
        a.set_var(id, 0, from[p]);
        a.set_var(id, 1, to[p]);
    }
    all.eval(&spec.vars, &a)
}

/// Node `u` with one of its two successors removed misses exactly that
/// successor's input, among two admissible ones.
#[test]
fn one_missing_input_among_several_is_found() {
    let spec = parse(&warehouse_text(true));
    let s = strategy(&spec);
    let branching: Vec<usize> = (0..s.nodes.len()).filter(|&u| s.nodes[u].trans.len() == 2).collect();
    assert!(branching.len() * 2 > s.nodes.len(), "{} of {} nodes branch", branching.len(), s.nodes.len());
    for &u in [branching[0], branching[branching.len() / 2], branching[branching.len() - 1]].iter() {
        for k in 0..2 {
            let mut m = s.clone();
            let gone = m.nodes[u].trans.remove(k);
            match verify(&spec, &m, &cooperative()) {
                Err(VerifyError::MissingInput { node, inputs, admissible, successors: 1, .. }) if node == u => {
                    assert_eq!(admissible, 2.0);
                    assert_eq!(inputs.0, inputs_of(&spec, &s, gone), "node {u}: the wrong input is missing");
                }
                other => panic!("removing {u} -> {gone}: {other:?}"),
            }
        }
    }
}

/// Every node of the plain warehouse has one admissible next input (the
/// environment carries out the skill); a node without successors misses it.
#[test]
fn a_node_without_its_only_successor_is_rejected() {
    let spec = parse(&warehouse_text(false));
    let s = strategy(&spec);
    assert!(s.nodes.iter().all(|n| n.trans.len() == 1));
    let u = s.nodes.len() / 2;
    let mut m = s.clone();
    let gone = m.nodes[u].trans.pop().unwrap();
    match verify(&spec, &m, &VerifyOptions::default()) {
        Err(VerifyError::MissingInput { node, inputs, admissible, successors: 0, .. }) if node == u => {
            assert_eq!(admissible, 1.0);
            assert_eq!(inputs.0, inputs_of(&spec, &s, gone));
        }
        other => panic!("{other:?}"),
    }
}

/// A copy of node `v` with one variable of kind `kind` flipped, for which
/// `keep` holds, appended to the strategy with `v`'s successors; returns
/// its number.
fn add_variant(
    spec: &Spec,
    s: &mut Strategy,
    v: usize,
    kind: mend_logic::VarKind,
    keep: impl Fn(&Strategy, &[bool]) -> bool,
) -> usize {
    let positions: Vec<usize> = (0..s.variables.len())
        .filter(|&p| matches!(spec.vars.lookup(&s.variables[p]), Some(Symbol::Bool(id)) if spec.vars.kind(id) == kind))
        .collect();
    for p in positions {
        let mut state = s.nodes[v].state.clone();
        state[p] = !state[p];
        if keep(s, &state) {
            let node = StrategyNode { rank: s.nodes[v].rank, state, trans: s.nodes[v].trans.clone() };
            s.nodes.push(node);
            return s.nodes.len() - 1;
        }
    }
    panic!("no such variant of node {v}");
}

/// An edge redirected to a state whose outputs break `[SYS_TRANS]` (its
/// input is the old successor's, so admissible) is rejected as unsafe; one
/// redirected to a state whose input breaks `[ENV_TRANS]`, as inadmissible.
#[test]
fn unsafe_and_inadmissible_edges_are_rejected() {
    let spec = parse(&warehouse_text(false));
    let s = strategy(&spec);
    let u = s.nodes.len() / 3;
    let v = s.nodes[u].trans[0];
    let from = s.nodes[u].state.clone();

    let mut m = s.clone();
    let w = add_variant(&spec, &mut m, v, mend_logic::VarKind::Output, |m, to| {
        !holds(&spec, m, Section::SysTrans, &from, to)
    });
    m.nodes[u].trans[0] = w;
    match verify(&spec, &m, &cooperative()) {
        Err(VerifyError::SysSafety { node, successor, place, .. }) if node == u && successor == w => {
            assert!(matches!(place.section, Section::SysTrans | Section::SysTransHard), "{place}")
        }
        other => panic!("{other:?}"),
    }

    let mut m = s.clone();
    let w = add_variant(&spec, &mut m, v, mend_logic::VarKind::Input, |m, to| {
        !holds(&spec, m, Section::EnvTrans, &from, to)
    });
    m.nodes[u].trans[0] = w;
    match verify(&spec, &m, &cooperative()) {
        Err(VerifyError::InputNotAdmissible { node, successor, place: Some(place), .. })
            if node == u && successor == w =>
        {
            assert!(matches!(place.section, Section::EnvTrans | Section::EnvTransHard), "{place}")
        }
        other => panic!("{other:?}"),
    }
}

/// `mend verify` on the generated warehouse: the strategy `mend synth`
/// writes passes, the same strategy with one edge removed is rejected with
/// the missing input named.
#[test]
fn mend_verify_on_a_generated_warehouse() {
    let dir = temp_dir("verify_scale");
    let (toml, spec, json) = (dir.join("w10.toml"), dir.join("w10.structuredslugsplus"), dir.join("s.json"));
    std::fs::write(&toml, warehouse_toml()).unwrap();
    let out = mend(&["compile", arg(&toml), "-o", arg(&spec)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = mend(&["synth", "--cooperativeGR1Strategy", "--explicitStrategy", "--jsonOutput", arg(&spec)]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::write(&json, stdout(&out)).unwrap();
    let out = mend(&["verify", "--cooperativeGR1Strategy", arg(&spec), arg(&json)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("strategy is winning"), "{}", stdout(&out));

    let mut s = mend_synth::verify::parse_strategy_json(&std::fs::read_to_string(&json).unwrap()).unwrap();
    s.nodes[3].trans.clear();
    let broken = dir.join("broken.json");
    std::fs::write(&broken, s.to_json()).unwrap();
    let out = mend(&["verify", "--cooperativeGR1Strategy", arg(&spec), arg(&broken)]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    let err = stderr(&out);
    assert!(err.contains("node 3 has no successor for the admissible next input"), "{err}");
    assert!(err.contains("(1 admissible inputs, 0 successors)"), "{err}");
}
