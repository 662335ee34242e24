//! structuredslugsplus declares integers as structuredslugs does (the
//! original repair authors' own files use them), and writes them back.

use mend_logic::{parse_str, print, Format, Section, Symbol};

const SPEC: &str = "[INPUT]\nx: 0...7\nready\n\n[OUTPUT]\nstep:0...2\n\n[ENV_TRANS]\nx' = x + 1 | x' = 0\n\n[SYS_TRANS]\nready -> step' != step\n\n[SYS_LIVENESS]\nstep = 2\n\n[CHANGE_CONS]\nx' = x\n";

#[test]
fn a_plus_file_with_integers_parses_prints_and_parses_back() {
    let spec = parse_str("ints.structuredslugsplus", SPEC, Format::StructuredSlugsPlus).expect("parses");
    for name in ["x", "step"] {
        assert!(matches!(spec.vars.lookup(name), Some(Symbol::Int(_))), "{name} is an integer");
    }
    assert_eq!(spec.formulas(Section::ChangeCons).count(), 1);
    let text = print(&spec, Format::StructuredSlugsPlus).expect("prints");
    assert!(text.contains("x:0...7") && text.contains("step:0...2"), "{text}");
    let back = parse_str("back.structuredslugsplus", &text, Format::StructuredSlugsPlus).expect("parses back");
    let slugsin = |s: &mend_logic::Spec| print(s, Format::Slugsin).expect("slugsin");
    assert_eq!(slugsin(&back), slugsin(&spec));
}
