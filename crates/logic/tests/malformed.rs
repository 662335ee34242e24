//! Bad input gets an error with line, column and what was expected, never a panic.

use mend_logic::{parse_bytes, Format};

fn err(format: Format, text: &[u8]) -> mend_logic::ParseError {
    match parse_bytes("bad", text, format) {
        Ok(_) => panic!("accepted: {}", String::from_utf8_lossy(text)),
        Err(e) => e,
    }
}

fn check(mistake: &str, format: Format, text: &str, line: usize, column: usize, needle: &str) {
    let e = err(format, text.as_bytes());
    assert_eq!((e.line, e.column), (line, column), "{mistake}: {e}");
    assert!(e.message.contains(needle), "{mistake}: `{}` does not mention `{needle}`", e.message);
    assert!(e.to_string().starts_with(&format!("bad:{line}:{column}: ")), "{mistake}: {e}");
}

const S: Format = Format::StructuredSlugs;
const P: Format = Format::StructuredSlugsPlus;
const IN: Format = Format::Slugsin;

/// Every malformed input with the position its error must name and a word
/// of what the message must say: (mistake, format, text, line, column, needle).
const CASES: &[(&str, Format, &str, usize, usize, &str)] = &[
    ("empty file", S, "", 1, 1, "empty specification"),
    ("empty file", IN, "\n\n  \n", 1, 1, "empty specification"),
    ("empty file", P, "# only a comment\n", 1, 1, "empty specification"),
    ("truncated formula", S, "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\na & (b |", 6, 9, "premature end of line"),
    ("truncated formula", S, "[INPUT]\na\n[SYS_TRANS]\n(a & a", 4, 7, "expected `)`"),
    ("truncated formula", IN, "[INPUT]\na\n[ENV_TRANS]\n& a", 4, 4, "premature end of line"),
    ("truncated formula", IN, "[INPUT]\na\n[ENV_TRANS]\n$ 3 a ? 0", 4, 10, "expected 1 more operand"),
    ("truncated header", S, "[INPUT]\na\n[OUTP", 3, 1, "unknown section [OUTP"),
    ("unknown section", S, "[INPUT]\na\n\n  [FOO]\n", 4, 3, "unknown section [FOO]"),
    ("unknown section", IN, "[INPUT]\na\n[ENV_TRANS_HARD]\na'", 3, 1, "structuredslugsplus section"),
    ("undeclared variable", S, "[INPUT]\na\n[ENV_TRANS]\na -> bogus'", 4, 6, "unknown variable `bogus`"),
    ("undeclared variable", P, "[INPUT]\na\n[SYS_LIVENESS]\n!zz", 4, 2, "unknown variable `zz`"),
    ("undeclared variable", IN, "[INPUT]\na\n[ENV_TRANS]\n& a b", 4, 5, "unknown variable `b`"),
    (
        "declared after use is undeclared",
        IN,
        "[INPUT]\na\n[ENV_INIT]\nb\n[INPUT]\nb",
        4,
        1,
        "declared in [INPUT] or [OUTPUT] above this line",
    ),
    ("variable its section forbids", S, "[INPUT]\na\n[ENV_INIT]\na'", 4, 1, "not allowed in [ENV_INIT]"),
    ("variable its section forbids", S, "[INPUT]\na\n[ENV_INIT]\nnext(a)", 4, 6, "not allowed in [ENV_INIT]"),
    ("variable its section forbids", IN, "[INPUT]\na\n[ENV_INIT]\n! a'", 4, 3, "not allowed in [ENV_INIT]"),
    (
        "variable its section forbids",
        S,
        "[INPUT]\na\n[OUTPUT]\nb\n[ENV_INIT]\nb",
        6,
        1,
        "output `b` is not allowed in [ENV_INIT]",
    ),
    (
        "variable its section forbids",
        S,
        "[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\na' & b'",
        6,
        6,
        "not allowed in [ENV_TRANS]",
    ),
    (
        "variable its section forbids",
        S,
        "[INPUT]\na\n[OUTPUT]\nx:0...3\n[ENV_TRANS]\nx' = 2",
        6,
        1,
        "not allowed in [ENV_TRANS]",
    ),
    ("variable its section forbids", P, "[INPUT]\na\n[SYS_TRANS]\na''", 4, 1, "not allowed in [SYS_TRANS]"),
    ("bad integer range", S, "[INPUT]\nx:5...2\n", 2, 3, "maximum is below the minimum"),
    ("bad integer range", S, "[INPUT]\nx:0..3\n", 2, 3, "expected MIN...MAX"),
    ("bad integer range", S, "[INPUT]\nx: -1...3\n", 2, 3, "negative bound"),
    ("bad integer range", S, "[INPUT]\nx:0...y\n", 2, 3, "not a non-negative integer"),
    ("bad integer range", P, "[INPUT]\nx:0..3\n", 2, 3, "expected MIN...MAX"),
    ("text before first section", S, "hello\n[INPUT]\na", 1, 1, "before the first section"),
    ("duplicate variable", S, "[INPUT]\na\n[OUTPUT]\na", 4, 1, "declared twice"),
    ("duplicate variable", IN, "[INPUT]\na\na", 3, 1, "declared twice"),
    ("temporal and unsupported operators", S, "[INPUT]\na\n[SYS_LIVENESS]\nG a", 4, 1, "temporal operator `G`"),
    ("temporal and unsupported operators", S, "[INPUT]\na\n[SYS_LIVENESS]\na U a", 4, 3, "temporal operator `U`"),
    ("temporal and unsupported operators", S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx * 2 = 0", 4, 3, "multiplication"),
    ("temporal and unsupported operators", S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx - 1 = 0", 4, 3, "subtraction"),
    ("slugsin buffer errors", IN, "[INPUT]\na\n[ENV_INIT]\n? 0", 4, 1, "outside a `$` memory buffer"),
    ("slugsin buffer errors", IN, "[INPUT]\na\n[ENV_INIT]\n$ 2 ? 0 a", 4, 5, "has not been stored yet"),
    ("slugsin buffer errors", IN, "[INPUT]\na\n[ENV_INIT]\n$ 0 a", 4, 3, "positive element count"),
    ("slugsin buffer errors", IN, "[INPUT]\na\n[ENV_INIT]\na a", 4, 3, "stray text `a`"),
    ("int used as boolean", S, "[INPUT]\nx:0...3\n[ENV_INIT]\nx & x = 1", 4, 3, "expected a comparison"),
];

#[test]
fn malformed_input_is_reported_at_its_line_and_column() {
    for &(mistake, format, text, line, column, needle) in CASES {
        check(mistake, format, text, line, column, needle);
    }
}

#[test]
fn double_primes_only_in_repair_sections() {
    let ok = "[INPUT]\na\n[OUTPUT]\ns\n[CHANGE_CONS]\na' <-> a''\n[NOT_ALLOWED_REPAIR]\n!(a & a'')\n";
    parse_bytes("ok", ok.as_bytes(), P).unwrap();
}

#[test]
fn non_utf8_bytes() {
    let e = err(S, b"[INPUT]\nab\xffc\n");
    assert_eq!((e.line, e.column), (2, 3), "{e}");
    assert!(e.message.contains("invalid UTF-8"));
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = [
        (S, format!("[INPUT]\na\n[ENV_INIT]\n{}a{}", "(".repeat(100_000), ")".repeat(100_000))),
        (IN, format!("[INPUT]\na\n[ENV_INIT]\n{}a", "! ".repeat(100_000))),
        (S, format!("[INPUT]\na\n[ENV_INIT]\n{}a", "!".repeat(100_000))),
    ];
    for (format, text) in deep {
        let e = err(format, text.as_bytes());
        assert!(e.message.contains("nested"), "{e}");
    }
}
