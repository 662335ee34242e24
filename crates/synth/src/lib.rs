//! mend-synth: GR(1) synthesis at Slugs parity (encoding, fixpoints,
//! realizability under each semantics, explicit strategies and
//! counterstrategies, an independent strategy checker).
