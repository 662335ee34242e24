//! The scenario parser returns errors, never panics, on damaged input.

use proptest::prelude::*;

fn factory() -> String {
    std::fs::read_to_string(mend_test_support::example("factory.toml")).unwrap()
}

#[test]
fn every_truncation_of_the_factory_parses_or_fails_cleanly() {
    let text = factory();
    let mut ok = 0;
    for end in (0..text.len()).step_by(23) {
        if !text.is_char_boundary(end) {
            continue;
        }
        if let Ok(s) = mend_world::parse_scenario("cut.toml", &text[..end]) {
            ok += 1;
            // Whatever parses also compiles.
            assert!(mend_world::compile(&s).is_ok(), "cut at {end}");
        }
    }
    // Cuts at line ends inside the comments and the disturbance script still parse.
    assert!(ok > 0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn byte_edits_never_panic(edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let mut bytes = factory().into_bytes();
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(s) = mend_world::parse_scenario("edit.toml", &text) {
            prop_assert!(mend_world::compile(&s).is_ok());
        }
    }

    #[test]
    fn token_soup_never_panics(words in prop::collection::vec(
        prop::sample::select(vec!["[regions]", "[objects]", "[skills]", "[task]", "x0", "=", "\"", "{", "}", "[", "]",
            ",", "type", "\"floor\"", "box", "1.0", "->", "\n", "pick", "at", "\"x0\"", "goals", "static"]), 0..40)) {
        let _ = mend_world::parse_scenario("soup.toml", &words.join(" "));
    }
}
