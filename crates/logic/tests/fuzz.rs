//! Fuzzing the three parsers with proptest: arbitrary bytes and token soup
//! shaped like specs. Nothing may panic, and whatever parses must print and
//! parse again.
//!
//! The default case count keeps `cargo test` quick; for a real run:
//! `MEND_FUZZ_CASES=100000 cargo test --release -p mend-logic --test fuzz`

use mend_logic::{parse_bytes, print, Format};
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("MEND_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000)
}

const FORMATS: [Format; 3] = [Format::Slugsin, Format::StructuredSlugs, Format::StructuredSlugsPlus];

const PIECES: &[&str] = &[
    "[INPUT]",
    "[OUTPUT]",
    "[ENV_INIT]",
    "[SYS_INIT]",
    "[ENV_TRANS]",
    "[SYS_TRANS]",
    "[ENV_LIVENESS]",
    "[SYS_LIVENESS]",
    "[ENV_TRANS_HARD]",
    "[SYS_TRANS_HARD]",
    "[CHANGE_CONS]",
    "[NOT_ALLOWED_REPAIR]",
    "a",
    "b",
    "c'",
    "a'",
    "b''",
    "x",
    "x'",
    "x:0...5",
    "y:2...3",
    "z:1...1",
    "x@0.0.5",
    "x@1",
    "!",
    "&",
    "|",
    "^",
    "->",
    "<->",
    "(",
    ")",
    "[",
    "]",
    "=",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "+",
    "0",
    "1",
    "7",
    "TRUE",
    "FALSE",
    "next(",
    "$",
    "?",
    "$ 2",
    "? 0",
    "? 1",
    "#",
    "G",
    "U",
    "*",
    "-",
    "\n",
    "\n",
    "\n",
    " ",
    " ",
    "\t",
    "\u{e9}",
    "\r\n",
];

fn soup() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(prop::sample::select(PIECES), 0..60).prop_map(|v| {
        let mut out = Vec::new();
        for p in v {
            out.extend_from_slice(p.as_bytes());
            out.push(b' ');
        }
        out
    })
}

fn check(bytes: &[u8]) -> Result<(), TestCaseError> {
    for format in FORMATS {
        if let Ok(spec) = parse_bytes("fuzz", bytes, format) {
            let _ = spec.summary().to_string();
            for target in FORMATS {
                if let Ok(text) = print(&spec, target) {
                    let again = parse_bytes("printed", text.as_bytes(), target);
                    prop_assert!(again.is_ok(), "printed {:?} does not parse: {:?}\n{}", target, again.err(), text);
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        check(&bytes)?;
    }

    #[test]
    fn spec_shaped_soup_never_panics(bytes in soup()) {
        check(&bytes)?;
    }

    #[test]
    fn valid_prefix_then_garbage(tail in soup(), cut in 0usize..400) {
        // Truncated and corrupted versions of a real spec.
        let base = b"[INPUT]\na\nx:0...5\n[OUTPUT]\nb\n[ENV_TRANS]\nx' = x + 1 | a'\n[SYS_TRANS]\nb' <-> !a\n[SYS_LIVENESS]\nb & x = 3\n";
        let mut bytes = base[..cut.min(base.len())].to_vec();
        bytes.extend_from_slice(&tail);
        check(&bytes)?;
    }
}
