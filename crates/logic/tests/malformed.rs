//! Bad input gets an error with line, column and what was expected, never a panic.

use mend_logic::{parse_bytes, Format};

fn err(format: Format, text: &[u8]) -> mend_logic::ParseError {
    match parse_bytes("bad", text, format) {
        Ok(_) => panic!("accepted: {}", String::from_utf8_lossy(text)),
        Err(e) => e,
    }
}

fn check(format: Format, text: &str, line: usize, column: usize, needle: &str) {
    let e = err(format, text.as_bytes());
    assert_eq!((e.line, e.column), (line, column), "{e}");
    assert!(e.message.contains(needle), "`{}` does not mention `{needle}`", e.message);
    assert!(e.to_string().starts_with(&format!("bad:{line}:{column}: ")), "{e}");
}

const S: Format = Format::StructuredSlugs;
const P: Format = Format::StructuredSlugsPlus;
const IN: Format = Format::Slugsin;

#[test]
fn empty_file() {
    check(S, "", 1, 1, "empty specification");
    check(IN, "\n\n  \n", 1, 1, "empty specification");
    check(P, "# only a comment\n", 1, 1, "empty specification");
}

#[test]
fn truncated_formula() {
    check(S, "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\na & (b |", 6, 9, "premature end of line");
    check(S, "[INPUT]\na\n[SYS_TRANS]\n(a & a", 4, 7, "expected `)`");
    check(IN, "[INPUT]\na\n[ENV_TRANS]\n& a", 4, 4, "premature end of line");
    check(IN, "[INPUT]\na\n[ENV_TRANS]\n$ 3 a ? 0", 4, 10, "expected 1 more operand");
}

#[test]
fn truncated_header() {
    check(S, "[INPUT]\na\n[OUTP", 3, 1, "unknown section [OUTP");
}

#[test]
fn unknown_section() {
    check(S, "[INPUT]\na\n\n  [FOO]\n", 4, 3, "unknown section [FOO]");
    check(IN, "[INPUT]\na\n[ENV_TRANS_HARD]\na'", 3, 1, "structuredslugsplus section");
}

#[test]
fn undeclared_variable() {
    check(S, "[INPUT]\na\n[ENV_TRANS]\na -> bogus'", 4, 6, "unknown variable `bogus`");
    check(P, "[INPUT]\na\n[SYS_LIVENESS]\n!zz", 4, 2, "unknown variable `zz`");
    check(IN, "[INPUT]\na\n[ENV_TRANS]\n& a b", 4, 5, "unknown variable `b`");
}

#[test]
fn declared_after_use_is_undeclared() {
    check(IN, "[INPUT]\na\n[ENV_INIT]\nb\n[INPUT]\nb", 4, 1, "declared in [INPUT] or [OUTPUT] above this line");
}

#[test]
fn primed_variable_in_env_init() {
    check(S, "[INPUT]\na\n[ENV_INIT]\na'", 4, 1, "not allowed in [ENV_INIT]");
    check(S, "[INPUT]\na\n[ENV_INIT]\nnext(a)", 4, 6, "not allowed in [ENV_INIT]");
    check(IN, "[INPUT]\na\n[ENV_INIT]\n! a'", 4, 3, "not allowed in [ENV_INIT]");
    check(S, "[INPUT]\na\n[OUTPUT]\nb\n[ENV_INIT]\nb", 6, 1, "output `b` is not allowed in [ENV_INIT]");
    check(S, "[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\na' & b'", 6, 6, "not allowed in [ENV_TRANS]");
    check(S, "[INPUT]\na\n[OUTPUT]\nx:0...3\n[ENV_TRANS]\nx' = 2", 6, 1, "not allowed in [ENV_TRANS]");
    check(P, "[INPUT]\na\n[SYS_TRANS]\na''", 4, 1, "not allowed in [SYS_TRANS]");
}

#[test]
fn double_primes_only_in_repair_sections() {
    let ok = "[INPUT]\na\n[OUTPUT]\ns\n[CHANGE_CONS]\na' <-> a''\n[NOT_ALLOWED_REPAIR]\n!(a & a'')\n";
    parse_bytes("ok", ok.as_bytes(), P).unwrap();
}

#[test]
fn bad_integer_range() {
    check(S, "[INPUT]\nx:5...2\n", 2, 3, "maximum is below the minimum");
    check(S, "[INPUT]\nx:0..3\n", 2, 3, "expected MIN...MAX");
    check(S, "[INPUT]\nx: -1...3\n", 2, 3, "negative bound");
    check(S, "[INPUT]\nx:0...y\n", 2, 3, "not a non-negative integer");
    check(P, "[INPUT]\nx:0...3\n", 2, 1, "Boolean variables only");
}

#[test]
fn non_utf8_bytes() {
    let e = err(S, b"[INPUT]\nab\xffc\n");
    assert_eq!((e.line, e.column), (2, 3), "{e}");
    assert!(e.message.contains("invalid UTF-8"));
}

#[test]
fn text_before_first_section() {
    check(S, "hello\n[INPUT]\na", 1, 1, "before the first section");
}

#[test]
fn duplicate_variable() {
    check(S, "[INPUT]\na\n[OUTPUT]\na", 4, 1, "declared twice");
    check(IN, "[INPUT]\na\na", 3, 1, "declared twice");
}

#[test]
fn temporal_and_unsupported_operators() {
    check(S, "[INPUT]\na\n[SYS_LIVENESS]\nG a", 4, 1, "temporal operator `G`");
    check(S, "[INPUT]\na\n[SYS_LIVENESS]\na U a", 4, 3, "temporal operator `U`");
    check(S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx * 2 = 0", 4, 3, "multiplication");
    check(S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx - 1 = 0", 4, 3, "subtraction");
}

#[test]
fn slugsin_buffer_errors() {
    check(IN, "[INPUT]\na\n[ENV_INIT]\n? 0", 4, 1, "outside a `$` memory buffer");
    check(IN, "[INPUT]\na\n[ENV_INIT]\n$ 2 ? 0 a", 4, 5, "has not been stored yet");
    check(IN, "[INPUT]\na\n[ENV_INIT]\n$ 0 a", 4, 3, "positive element count");
    check(IN, "[INPUT]\na\n[ENV_INIT]\na a", 4, 3, "stray text `a`");
}

#[test]
fn int_used_as_boolean() {
    check(S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx & x = 1", 4, 3, "expected a comparison");
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("[INPUT]\na\n[ENV_INIT]\n{}a{}", "(".repeat(100_000), ")".repeat(100_000));
    let e = err(S, deep.as_bytes());
    assert!(e.message.contains("nested"), "{e}");
    let deep = format!("[INPUT]\na\n[ENV_INIT]\n{}a", "! ".repeat(100_000));
    let e = err(IN, deep.as_bytes());
    assert!(e.message.contains("nested"), "{e}");
    let deep = format!("[INPUT]\na\n[ENV_INIT]\n{}a", "!".repeat(100_000));
    let e = err(S, deep.as_bytes());
    assert!(e.message.contains("nested"), "{e}");
}
