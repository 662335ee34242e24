//! Unit tests of the generated spec's spelling.

use super::*;

#[test]
fn at_most_one_lists_each_one_hot_and_none() {
    let n = vec!["a".to_string(), "b".to_string()];
    assert_eq!(at_most_one(&n, false), "(a & !b) | (!a & b) | (!a & !b)");
    assert_eq!(at_most_one(&n, true), "(a' & !b') | (!a' & b') | (!a' & !b')");
}

#[test]
fn stay_and_changed_are_dual() {
    let n = vec!["a".to_string()];
    assert_eq!(stay(&n), "((a <-> a'))");
    assert_eq!(changed(&n), "((a <-> !a'))");
}

fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("p{i}")).collect()
}

fn formulas(lines: &[Line]) -> Vec<&str> {
    lines.iter().filter_map(|l| if let Line::Formula(f) = l { Some(f.as_str()) } else { None }).collect()
}

#[test]
fn exclusion_splits_halves_recursively() {
    let mut out = Vec::new();
    exclusion_lines(&names(5), &mut out);
    assert_eq!(formulas(&out), ["!((p0 | p1) & (p2 | p3 | p4))", "!(p0 & p1)", "!(p2 & (p3 | p4))", "!(p3 & p4)"]);
}

#[test]
fn exclusion_separates_every_pair_in_n_log_n_literals() {
    for n in 2..40 {
        let ps = names(n);
        let mut out = Vec::new();
        exclusion_lines(&ps, &mut out);
        assert_eq!(out.len(), n - 1);
        let side = |s: &str| -> Vec<String> {
            s.trim_matches(|c| c == '(' || c == ')').split(" | ").map(str::to_string).collect()
        };
        let sides: Vec<(Vec<String>, Vec<String>)> = formulas(&out)
            .iter()
            .map(|f| {
                let (l, r) = f[2..f.len() - 1].split_once(" & ").expect("one conjunction");
                (side(l), side(r))
            })
            .collect();
        for i in 0..n {
            for j in 0..n {
                let separated = sides.iter().any(|(l, r)| l.contains(&ps[i]) && r.contains(&ps[j]));
                assert_eq!(separated, i < j, "n = {n}: p{i} and p{j}");
            }
        }
        let literals: usize = sides.iter().map(|(l, r)| l.len() + r.len()).sum();
        assert!(literals <= n * (usize::BITS - n.leading_zeros()) as usize, "n = {n}: {literals} literals");
    }
}

fn grid(width: usize, height: usize, obstacles: usize, carried: usize) -> Scenario {
    let w = crate::generate::GridWorkspace {
        obstacles,
        carried,
        blockages: obstacles.min(1),
        ..crate::generate::GridWorkspace::grid(width, height)
    };
    crate::parse_scenario("grid.toml", &w.to_toml().expect("generates")).expect("parses")
}

fn text_with(s: &Scenario, compact_from: usize) -> String {
    spec_text_with(s, &s.initial_state().expect("initial state"), compact_from).expect("generates").0
}

#[test]
fn a_large_group_names_one_place_and_a_small_one_every_place() {
    let s = grid(5, 2, 0, 1);
    let text = text_with(&s, COMPACT_GROUP);
    // The robot has 10 places: one literal; the box has 3: all spelled.
    assert!(text.contains("!((p_robot_c0_0' & p_box0_tl0' & !p_box0_tr0' & !p_box0_ee')) -> !pickl0'"), "{text}");
    assert!(!text.contains("!p_robot_c1_0 &"), "{text}");
    assert!(text.contains("!(p_box0_tl0 & p_box0_tr0)"), "{text}");
}

#[test]
fn the_spec_grows_near_linearly_with_the_regions() {
    let lines = |n: usize| text_with(&grid(n, n, 3, 1), COMPACT_GROUP).len();
    let (small, large) = (lines(6), lines(12));
    // Four times the regions: about four times the text (a square law
    // would give sixteen).
    assert!(large < 6 * small, "{small} bytes for 6 x 6, {large} for 12 x 12");
}

#[test]
fn both_spellings_give_the_same_game() {
    use mend_synth::{OrderChoice, SynthOptions};
    for s in [grid(5, 2, 1, 0), grid(4, 3, 1, 1)] {
        let solve = |compact_from: usize| {
            let text = text_with(&s, compact_from);
            let spec =
                mend_logic::parse_str("g.structuredslugsplus", &text, Format::StructuredSlugsPlus).expect("parses");
            let opts = SynthOptions { cooperative: true, order: OrderChoice::Declared, ..Default::default() };
            let bdd = mend_synth::bdd_options_for(&spec);
            let solved = mend_synth::solve::<mend_bdd::OxiddManager>(&spec, opts, &bdd).expect("solves");
            (text.len(), solved.realizable, solved.winning_count())
        };
        let (compact, full) = (solve(COMPACT_GROUP), solve(usize::MAX));
        assert!(compact.0 < full.0, "{}: the compact spelling is not shorter", s.name);
        assert_eq!((compact.1, compact.2), (full.1, full.2), "{}: the spellings disagree", s.name);
        assert!(compact.1, "{} is unrealizable", s.name);
    }
}
