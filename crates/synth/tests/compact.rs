//! The compact encoding (binary codes for large exactly-one location
//! groups) against the plain one, on the corpus and on specs built here:
//! the same verdicts, and the same winning regions counted as valuations
//! of the spec's own propositions. Only valuations that keep every group
//! exactly one-hot are counted: a valuation that breaks it has no binary
//! code, and the groups are chosen so that no such state is initial or
//! entered.

mod common;

use mend_bdd::{BddManager, OxiddManager};
use mend_logic::{parse_str, Format, Lit, Spec, VarId};
use mend_synth::{Encoding, OrderChoice, Semantics};

/// Verdict (standard and cooperative, standard initial semantics) and the
/// number of exactly-one winning states of each fixpoint.
fn answers(spec: &Spec, groups: &[Vec<VarId>], compact: bool) -> Vec<(bool, f64)> {
    let bdd = mend_synth::bdd_options_for(spec);
    let no_groups: &[Vec<VarId>] = &[];
    let binary = if compact { groups } else { no_groups };
    let enc =
        Encoding::<OxiddManager>::with_binary_groups(spec, &bdd, &OrderChoice::Heuristic, binary).expect("encodes");
    assert_eq!(enc.is_plain(), binary.is_empty());
    let one_hot = exactly_one(&enc, groups);
    let mut out = Vec::new();
    for winning in [enc.solve_standard().expect("solves").winning, enc.solve_cooperative().expect("solves").winning] {
        let realizable = enc.check_initial(&winning, Semantics::Standard).expect("checks");
        let states = enc.count_states(&enc.mgr.and(&winning, &one_hot).unwrap()).unwrap();
        out.push((realizable, states));
    }
    out
}

/// Every group exactly one-hot, over the current state.
fn exactly_one<M: BddManager>(enc: &Encoding<M>, groups: &[Vec<VarId>]) -> M::Bdd {
    let m = &enc.mgr;
    let mut all = m.tt();
    for g in groups {
        let lits: Vec<M::Bdd> = g.iter().map(|v| enc.literal(Lit { var: *v, primes: 0 }).unwrap()).collect();
        let mut one = m.ff();
        for (i, l) in lits.iter().enumerate() {
            let mut only = l.clone();
            for (j, o) in lits.iter().enumerate() {
                if i != j {
                    only = m.and(&only, &m.not(o).unwrap()).unwrap();
                }
            }
            one = m.or(&one, &only).unwrap();
        }
        all = m.and(&all, &one).unwrap();
    }
    all
}

#[test]
fn the_corpus_gets_the_same_answers_in_both_encodings() {
    let mut compared = 0;
    for path in mend_test_support::spec_files(common::bench_dir()) {
        let text = std::fs::read_to_string(&path).unwrap();
        let Some(format) = Format::from_extension(&path) else { continue };
        // The corpus keeps some specs Slugs rejects too.
        let Ok(spec) = parse_str(&path.display().to_string(), &text, format) else { continue };
        // The corpus has no group of 8 places (what the solver encodes in
        // binary): every exactly-one group is tried here, down to two places.
        let groups = mend_synth::binary_groups_of(&spec, 2);
        if groups.is_empty() {
            continue;
        }
        assert_eq!(answers(&spec, &groups, true), answers(&spec, &groups, false), "{}", path.display());
        compared += 1;
    }
    eprintln!("{compared} corpus specs have binary groups");
}

/// A robot and a cone on a corridor of `n` cells: the robot moves one
/// cell a step while `go` is set, the cone stays where it starts; they
/// never share a cell; the robot must visit both ends. Exclusions are
/// written pairwise or in the compact divide-and-conquer form.
fn corridor(n: usize, compact_exclusions: bool, cone_at: usize) -> String {
    let cell = |o: &str, i: usize| format!("{o}_{i}");
    let mut t = String::from("[INPUT]\n");
    for o in ["r", "c"] {
        for i in 0..n {
            t += &format!("{}\n", cell(o, i));
        }
    }
    t += "[OUTPUT]\nleft\n[ENV_INIT]\nr_0\n";
    for i in 1..n {
        t += &format!("!r_{i}\n");
    }
    for i in 0..n {
        t += &format!("{}c_{i}\n", if i == cone_at { "" } else { "!" });
    }
    t += "[ENV_TRANS]\n";
    for o in ["r", "c"] {
        for p in ["", "'"] {
            let members: Vec<String> = (0..n).map(|i| format!("{}{p}", cell(o, i))).collect();
            t += &format!("({})\n", members.join(" | "));
            exclusions(&members, compact_exclusions, &mut t);
        }
    }
    for i in 0..n {
        t += &format!("c_{i} -> c_{i}'\n");
        let (l, r) = (i.saturating_sub(1), (i + 1).min(n - 1));
        t += &format!("r_{i} & left -> r_{l}'\nr_{i} & !left -> r_{r}'\n");
    }
    t += "[SYS_TRANS]\n";
    for i in 0..n {
        t += &format!("!(r_{i}' & c_{i}')\n");
    }
    t += &format!("[SYS_LIVENESS]\nr_0\nr_{}\n", n - 1);
    t
}

fn exclusions(members: &[String], compact: bool, out: &mut String) {
    if members.len() < 2 {
        return;
    }
    if !compact {
        for (i, a) in members.iter().enumerate() {
            for b in &members[i + 1..] {
                *out += &format!("!({a} & {b})\n");
            }
        }
        return;
    }
    let (l, r) = members.split_at(members.len() / 2);
    *out += &format!("!(({}) & ({}))\n", l.join(" | "), r.join(" | "));
    exclusions(l, true, out);
    exclusions(r, true, out);
}

/// [`corridor`] where the cone may share its cell with the robot: the
/// way is open.
fn open_corridor(n: usize, compact_exclusions: bool, cone_at: usize) -> String {
    corridor(n, compact_exclusions, cone_at).replace(&format!("!(r_{cone_at}' & c_{cone_at}')\n"), "")
}

#[test]
fn corridors_get_the_same_answers_in_both_encodings() {
    // A cone in the way (unrealizable) or passable (realizable), at an
    // end, in the middle, under the robot's start.
    for (n, cone) in [(9, 4), (9, 8), (12, 0), (10, 5)] {
        for compact_form in [false, true] {
            for text in [corridor(n, compact_form, cone), open_corridor(n, compact_form, cone)] {
                let spec = parse_str("corridor", &text, Format::StructuredSlugs).unwrap();
                assert_eq!(mend_synth::binary_groups(&spec).len(), 2, "{n} cells, compact form {compact_form}");
                let groups = mend_synth::binary_groups(&spec);
                let (binary, plain) = (answers(&spec, &groups, true), answers(&spec, &groups, false));
                assert_eq!(binary, plain, "{n} cells, cone at {cone}");
            }
            let open = parse_str("corridor", &open_corridor(n, compact_form, cone), Format::StructuredSlugs).unwrap();
            assert!(answers(&open, &mend_synth::binary_groups(&open), true)
                .iter()
                .all(|(realizable, states)| *realizable && *states > 0.0));
        }
    }
}

#[test]
fn counterstrategies_and_explanations_name_the_specs_propositions() {
    let spec = parse_str("corridor", &corridor(10, true, 9), Format::StructuredSlugs).unwrap();
    let opts = mend_synth::SynthOptions::default();
    let mut solved = mend_synth::solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).unwrap();
    assert!(!solved.enc.is_plain());
    assert!(!solved.realizable, "the cone at the far end keeps the robot from its goal");
    let cs = solved.counterstrategy().unwrap().expect("unrealizable");
    assert_eq!(cs.variables.len(), 21);
    for node in cs.nodes.iter().filter(|n| !n.deadlock) {
        assert_eq!(node.state.len(), 21);
        // One robot cell and one cone cell in every state.
        assert_eq!(node.state[..10].iter().filter(|b| **b).count(), 1);
        assert_eq!(node.state[10..20].iter().filter(|b| **b).count(), 1);
    }
    let why = solved.enc.explain(&spec, Semantics::Standard).unwrap().expect("unrealizable");
    assert!(why.starts.iter().all(|v| v.inputs.len() == 20), "{why:?}");
}

#[test]
fn strategies_of_the_compact_encoding_pass_the_checker() {
    let spec = parse_str("corridor", &open_corridor(10, true, 5), Format::StructuredSlugs).unwrap();
    for cooperative in [false, true] {
        let opts = mend_synth::SynthOptions { cooperative, ..Default::default() };
        let mut solved = mend_synth::solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).unwrap();
        assert!(!solved.enc.is_plain());
        assert!(solved.realizable);
        let strategy = solved.strategy().unwrap();
        assert_eq!(strategy.variables.len(), 21);
        let vopts = mend_synth::verify::VerifyOptions { cooperative, ..Default::default() };
        mend_synth::verify::verify(&spec, &strategy, &vopts).expect("the strategy wins");
        mend_synth::verify::verify_encoded(&spec, &strategy, &vopts, solved.enc).expect("the strategy wins");
    }
}
