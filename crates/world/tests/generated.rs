//! Generated workspaces compile to realizable specs, and the variable order
//! that interleaves one-hot location groups (mend-synth's heuristic) gives
//! the same verdict and the same winning region as the declared order.

use mend_bdd::OxiddManager;
use mend_synth::{OrderChoice, SynthOptions};
use mend_world::generate::GridWorkspace;
use mend_world::{compile, parse_scenario};

fn verdict_and_count(w: &GridWorkspace, order: OrderChoice) -> (bool, f64) {
    let text = w.to_toml().expect("generates");
    let scenario = parse_scenario(&format!("{}.toml", w.name()), &text).expect("parses");
    let spec = compile(&scenario).expect("compiles").spec;
    let opts = SynthOptions { cooperative: true, order, ..Default::default() };
    let solved = mend_synth::solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).expect("solves");
    (solved.realizable, solved.winning_count())
}

#[test]
fn generated_grids_are_realizable_whatever_the_order() {
    let shapes = [
        GridWorkspace { obstacles: 1, blockages: 1, ..GridWorkspace::grid(5, 2) },
        GridWorkspace { obstacles: 2, carried: 1, blockages: 2, ..GridWorkspace::grid(4, 4) },
        GridWorkspace { obstacles: 1, carried: 0, blockages: 1, ..GridWorkspace::grid(6, 1) },
        GridWorkspace::with_table_in_middle(4, 4),
        GridWorkspace::corridor_with_side_room(6),
    ];
    for w in shapes {
        let heuristic = verdict_and_count(&w, OrderChoice::Heuristic);
        let declared = verdict_and_count(&w, OrderChoice::Declared);
        assert!(heuristic.0, "{} is unrealizable", w.name());
        assert_eq!(heuristic, declared, "{}: the order changed the answer", w.name());
        assert!(heuristic.1 > 0.0);
    }
}

/// Verdict and winning states of the cooperative fixpoint with the
/// location groups as binary codes or one proposition a place, counting
/// only states where every group is exactly one-hot (the others have no
/// binary code; the groups are chosen so that none is initial or entered).
fn answers(spec: &mend_logic::Spec, compact: bool) -> (bool, f64) {
    use mend_bdd::BddManager;
    let groups = mend_synth::binary_groups(spec);
    let binary: &[Vec<mend_logic::VarId>] = if compact { &groups } else { &[] };
    let bdd = mend_synth::bdd_options_for(spec);
    let enc = mend_synth::Encoding::<OxiddManager>::with_binary_groups(spec, &bdd, &OrderChoice::Heuristic, binary)
        .expect("encodes");
    let m = &enc.mgr;
    let mut one_hot = m.tt();
    for g in &groups {
        let lits: Vec<_> = g.iter().map(|v| enc.literal(mend_logic::Lit { var: *v, primes: 0 }).unwrap()).collect();
        let mut one = m.ff();
        for (i, l) in lits.iter().enumerate() {
            let others = lits.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, o)| m.not(o).unwrap());
            one = m.or(&one, &others.fold(l.clone(), |acc, o| m.and(&acc, &o).unwrap())).unwrap();
        }
        one_hot = m.and(&one_hot, &one).unwrap();
    }
    let winning = enc.solve_cooperative().expect("solves").winning;
    let realizable = enc.check_initial(&winning, mend_synth::Semantics::Standard).unwrap();
    (realizable, enc.count_states(&m.and(&winning, &one_hot).unwrap()).unwrap())
}

#[test]
fn binary_location_codes_give_the_answers_of_one_hot_propositions() {
    let shapes = [
        GridWorkspace { obstacles: 1, blockages: 1, ..GridWorkspace::grid(5, 2) },
        GridWorkspace { obstacles: 2, carried: 1, blockages: 2, ..GridWorkspace::grid(4, 3) },
        GridWorkspace { obstacles: 1, blockages: 1, ..GridWorkspace::grid(9, 1) },
    ];
    for w in shapes {
        let text = w.to_toml().expect("generates");
        let scenario = parse_scenario(&format!("{}.toml", w.name()), &text).expect("parses");
        let spec = compile(&scenario).expect("compiles").spec;
        assert!(!mend_synth::binary_groups(&spec).is_empty(), "{}: no group in binary", w.name());
        let (binary, plain) = (answers(&spec, true), answers(&spec, false));
        assert!(binary.0, "{} is unrealizable", w.name());
        assert_eq!(binary, plain, "{}: the encodings disagree", w.name());
        // The strategy of the binary encoding, checked on the spec's own
        // propositions by the independent checker.
        let opts = SynthOptions { cooperative: true, ..Default::default() };
        let mut solved =
            mend_synth::solve::<OxiddManager>(&spec, opts, &mend_synth::bdd_options_for(&spec)).expect("solves");
        assert!(!solved.enc.is_plain());
        let strategy = solved.strategy().expect("extracts");
        let vopts = mend_synth::verify::VerifyOptions { cooperative: true, ..Default::default() };
        mend_synth::verify::verify(&spec, &strategy, &vopts).expect("the strategy wins");
    }
}
