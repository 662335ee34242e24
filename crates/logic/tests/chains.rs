//! A chain of one operator is not nesting: conjunctions and disjunctions of
//! any length parse in every format, print, parse back to the same tree and
//! survive every formula walk, while real nesting past the limit is still
//! refused.

use mend_logic::formula::MAX_LEFT_CHAIN;
use mend_logic::{parse_str, print, Assignment, BinOp, Compiled, Format, Formula, Node, Section, Spec};

const N: usize = 100_000;

fn declarations(n: usize) -> String {
    let mut t = String::from("[INPUT]\n");
    for i in 0..n {
        t.push_str(&format!("x{i}\n"));
    }
    t
}

fn spec(format: Format, formula: &str) -> Result<Spec, mend_logic::ParseError> {
    let text = format!("{}\n[ENV_TRANS]\n{formula}\n", declarations(N));
    parse_str("chain", &text, format)
}

fn the_formula(s: &Spec) -> Formula {
    s.formulas(Section::EnvTrans).next().expect("one formula").formula.clone()
}

fn depth(f: &Formula) -> usize {
    match f.node() {
        Node::Not(a) => 1 + depth(a),
        Node::Bin(_, a, b) => 1 + depth(a).max(depth(b)),
        _ => 1,
    }
}

fn infix(op: &str) -> String {
    (0..N).map(|i| format!("x{i}")).collect::<Vec<_>>().join(&format!(" {op} "))
}

#[test]
fn infix_chains_of_any_length_parse_shallow_in_both_structured_formats() {
    for format in [Format::StructuredSlugs, Format::StructuredSlugsPlus] {
        for op in ["&", "|"] {
            let s = spec(format, &infix(op)).unwrap_or_else(|e| panic!("{format:?} {op}: {}", e.message));
            let f = the_formula(&s);
            assert!(depth(&f) <= 20, "{format:?} {op}: depth {}", depth(&f));
            let bin = if op == "&" { BinOp::And } else { BinOp::Or };
            assert_eq!(f.chain_operands(bin, usize::MAX).len(), N);
        }
    }
}

#[test]
fn slugsin_chains_parse_whichever_way_they_nest() {
    let names: Vec<String> = (0..N).map(|i| format!("x{i}")).collect();
    let left = format!("{}{}", "& ".repeat(N - 1), names.join(" "));
    let right: String = names[..N - 1].iter().map(|n| format!("& {n} ")).collect::<String>() + &names[N - 1];
    for text in [left, right] {
        let s = spec(Format::Slugsin, &text).unwrap_or_else(|e| panic!("{}", e.message));
        let f = the_formula(&s);
        assert!(depth(&f) <= 20, "depth {}", depth(&f));
        let ops = f.chain_operands(BinOp::And, usize::MAX);
        assert_eq!(ops.len(), N);
        assert!(matches!(ops[N - 1].node(), Node::Var(_)));
    }
}

#[test]
fn a_long_chain_prints_and_parses_back_to_the_same_tree() {
    let s = spec(Format::StructuredSlugs, &format!("!({}) -> ({})", infix("&"), infix("|"))).expect("parses");
    let text = print(&s, Format::StructuredSlugs).expect("prints");
    assert!(text.lines().all(|l| !l.contains("((")), "a long chain is printed flat");
    let back = parse_str("back", &text, Format::StructuredSlugs).expect("parses back");
    assert!(the_formula(&back) == the_formula(&s), "printed and parsed back, the tree changed");
    let slugsin = parse_str("back.slugsin", &print(&s, Format::Slugsin).expect("prints"), Format::Slugsin)
        .expect("slugsin parses back");
    let back = the_formula(&slugsin);
    assert_eq!(back.chain_operands(BinOp::Or, usize::MAX).len(), N + 1, "slugsin: `!a | b`, b of {N}");
    assert!(depth(&back) <= 40, "slugsin: depth {}", depth(&back));
}

#[test]
fn every_walk_survives_a_long_chain() {
    let s = spec(Format::StructuredSlugs, &infix("&")).expect("parses");
    let f = the_formula(&s);
    assert_eq!(f.primed(1).max_primes(), 1);
    assert_eq!(f.lower(&s.vars).dag_size(), f.dag_size());
    let mut a = Assignment::new(s.vars.len());
    assert!(!Compiled::new(&f).eval(&s.vars, &a));
    for (id, _) in s.vars.bools() {
        a.set_var(id, 0, true);
    }
    assert!(Compiled::new(&f).eval(&s.vars, &a));
    assert!(mend_logic::eval::eval(&f, &s.vars, &a));
    // Built in memory, not parsed: as shallow.
    let built = Formula::and_all(f.chain_operands(BinOp::And, usize::MAX));
    assert!(depth(&built) <= 20);
}

#[test]
fn short_chains_keep_their_written_tree() {
    let s = spec(Format::StructuredSlugs, "x0 & x1 & x2 | x3 & (x4 & x5)").expect("parses");
    let text = print(&s, Format::StructuredSlugs).expect("prints");
    assert!(text.contains("x0 & x1 & x2 | x3 & (x4 & x5)"), "{text}");
    let chain: Vec<String> = (0..MAX_LEFT_CHAIN).map(|i| format!("x{i}")).collect();
    let f = the_formula(&spec(Format::StructuredSlugs, &chain.join(" & ")).expect("parses"));
    assert_eq!(depth(&f), MAX_LEFT_CHAIN, "a chain of {MAX_LEFT_CHAIN} stays left-nested");
}

#[test]
fn real_nesting_past_the_limit_is_still_refused() {
    let deep_infix = format!("{}x0{}", "!(x1 & ".repeat(1200), ")".repeat(1200));
    let deep_prefix = format!("{}x0", "! & x1 ".repeat(1200));
    for (format, text) in [(Format::StructuredSlugs, deep_infix), (Format::Slugsin, deep_prefix)] {
        let e = spec(format, &text).expect_err("too deep");
        assert!(e.message.contains("nested more than"), "{format:?}: {}", e.message);
    }
}

#[test]
fn an_error_on_a_huge_line_quotes_a_readable_piece_of_it() {
    let text = format!("{} & nope", infix("&"));
    let e = spec(Format::StructuredSlugs, &text).expect_err("unknown variable");
    let full = format!("{}\n[ENV_TRANS]\n{text}\n", declarations(N));
    let quote = e.excerpt(&full);
    assert!(quote.text.chars().count() <= mend_logic::error::QUOTE_WIDTH + 2, "{}", quote.text);
    assert!(quote.text.starts_with('…') && quote.text.contains("nope"), "{}", quote.text);
    assert_eq!(&quote.text[quote.at..quote.at + quote.len], "nope");
}
