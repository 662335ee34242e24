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
