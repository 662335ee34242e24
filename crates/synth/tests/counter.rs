//! Counterstrategies: byte-identical agreement with Slugs' `--counterStrategy`
//! text on every expected file, the environment's region is the complement
//! of the system's on the corpus (so verdicts agree in both semantics), and
//! explanations name the right goal.

use mend_bdd::{BddManager, BiodivineManager, OxiddManager};
use mend_logic::{parse_str, Format, Spec};
use mend_synth::counter::{explain_unrealizability, Cause};
use mend_synth::{bdd_options_for, Encoding, OrderChoice, Semantics};
use std::path::{Path, PathBuf};

mod common;
use common::{bench_dir, load};
use std::time::Instant;

fn encode(spec: &Spec) -> Encoding<OxiddManager> {
    Encoding::new(spec, &bdd_options_for(spec), &OrderChoice::default()).unwrap()
}

/// Encodes the spec at `p`. A `.slugsin` file compiled from a
/// `.structuredslugs` twin gets the twin's heuristic variable order: the
/// heuristic cannot see the integers behind compiled comparison circuits,
/// and on the moving_obstacle slugsin files its order makes the system's own
/// fixpoint (`solve_standard`) take 20 s to many minutes instead of about a
/// second. The order never changes an answer, only its speed.
fn encode_path(p: &Path, spec: &Spec) -> Encoding<OxiddManager> {
    let twin = p.with_extension("structuredslugs");
    if p.extension().is_some_and(|e| e == "slugsin") && twin.exists() {
        let names = encode(&load(&twin)).level_names();
        if let Ok(enc) = Encoding::new(spec, &bdd_options_for(spec), &OrderChoice::Explicit(names)) {
            return enc;
        }
    }
    encode(spec)
}

fn only() -> Option<String> {
    std::env::var("MEND_PARITY_ONLY").ok()
}

/// Whether `path` is among the specs `MEND_PARITY_ONLY` selects (all when unset).
fn selected(path: &std::path::Path) -> bool {
    only().is_none_or(|o| path.display().to_string().contains(o.as_str()))
}

/// `(spec, expected counterstrategy)` pairs, mapped as the JSON parity test
/// maps them.
fn expected_counterstrategies() -> Vec<(PathBuf, PathBuf)> {
    common::expected_outputs(&[".standard.counterstrategy.txt"]).into_iter().map(|(spec, txt, _)| (spec, txt)).collect()
}

#[test]
fn counterstrategies_are_byte_identical() {
    let all = expected_counterstrategies();
    assert!(all.len() >= 20, "expected counterstrategies missing");
    let mut failures = Vec::new();
    let mut checked = 0;
    for (spec_path, txt) in all {
        if !selected(&txt) {
            continue;
        }
        let start = Instant::now();
        let spec = load(&spec_path);
        let enc = encode_path(&spec_path, &spec);
        let expected = std::fs::read_to_string(&txt).unwrap();
        let Some(cs) = enc.counterstrategy().unwrap() else {
            failures.push(format!("{}: mend says realizable", txt.display()));
            continue;
        };
        let got = cs.to_text();
        checked += 1;
        eprintln!("{:>7.3}s {} nodes {}", start.elapsed().as_secs_f64(), cs.nodes.len(), txt.display());
        if got != expected {
            let line = got.lines().zip(expected.lines()).position(|(a, b)| a != b).unwrap_or(0) + 1;
            failures.push(format!(
                "{}: differs from line {line} ({} vs {} bytes)\n  mend:  {}\n  slugs: {}",
                txt.display(),
                got.len(),
                expected.len(),
                got.lines().nth(line - 1).unwrap_or(""),
                expected.lines().nth(line - 1).unwrap_or("")
            ));
        }
    }
    assert!(failures.is_empty(), "{} of {checked} counterstrategies differ:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn biodivine_backend_gives_the_same_counterstrategies() {
    let mut compared = 0;
    for (spec_path, txt) in expected_counterstrategies() {
        // Biodivine has no shared node table and is slow on big fixpoints
        // and long extractions; the small cases suffice.
        let spec = load(&spec_path);
        if spec.vars.len() > 20 || std::fs::metadata(&txt).unwrap().len() > 50_000 {
            continue;
        }
        let enc: Encoding<BiodivineManager> =
            Encoding::new(&spec, &bdd_options_for(&spec), &OrderChoice::default()).unwrap();
        let start = Instant::now();
        let got = enc.counterstrategy().unwrap().expect("unrealizable").to_text();
        eprintln!("{:>7.3}s {} vars {}", start.elapsed().as_secs_f64(), spec.vars.len(), txt.display());
        assert_eq!(got, std::fs::read_to_string(&txt).unwrap(), "{}", txt.display());
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} compared");
}

/// Standard-mode rows of MANIFEST.tsv that Slugs decided in under 10 s.
fn manifest() -> Vec<common::Row> {
    common::manifest().into_iter().filter(|r| !r.cooperative && r.seconds < 10.0).collect()
}

#[test]
fn environment_region_is_the_complement_of_the_systems() {
    let mut failures = Vec::new();
    let mut checked = 0;
    let mut unrealizable = 0;
    for row in manifest() {
        if !selected(&row.path) {
            continue;
        }
        let start = Instant::now();
        let spec = load(&row.path);
        let enc = encode_path(&row.path, &spec);
        let encoded = start.elapsed();
        let env = enc.env_fixpoint(&enc.sys_goals, false).unwrap();
        let env_time = start.elapsed() - encoded;
        let sys = enc.solve_standard().unwrap();
        let sys_time = start.elapsed() - encoded - env_time;
        let name = row.path.display();
        let env_wins = enc.env_wins_initially(&env.winning, Semantics::Standard).unwrap();
        if env_wins == row.realizable {
            failures.push(format!("{name}: slugs says realizable={}, the environment wins={env_wins}", row.realizable));
        }
        let sys_wins = enc.check_initial(&sys.winning, Semantics::Standard).unwrap();
        if sys_wins == env_wins {
            failures.push(format!("{name}: system and environment both win (or both lose): {sys_wins}"));
        }
        let robotics_env = enc.env_wins_initially(&env.winning, Semantics::Robotics).unwrap();
        let robotics_sys = enc.check_initial(&sys.winning, Semantics::Robotics).unwrap();
        if robotics_env == robotics_sys {
            failures.push(format!("{name}: robotics semantics: system wins={robotics_sys}, environment too"));
        }
        if env.winning != enc.mgr.not(&sys.winning).unwrap() {
            failures.push(format!("{name}: the winning regions are not complementary"));
        }
        checked += 1;
        unrealizable += usize::from(!row.realizable);
        eprintln!(
            "{:>7.3}s (encode {:.3}s, environment {:.3}s, system {:.3}s) {name}",
            start.elapsed().as_secs_f64(),
            encoded.as_secs_f64(),
            env_time.as_secs_f64(),
            sys_time.as_secs_f64()
        );
    }
    assert!(failures.is_empty(), "{} problems in {checked} specs:\n{}", failures.len(), failures.join("\n"));
    assert!(checked > 50 || only().is_some(), "only {checked} specs checked");
    assert!(unrealizable > 10 || only().is_some(), "only {unrealizable} unrealizable specs checked");
}

#[test]
fn every_unrealizable_spec_is_explained() {
    let mut explained = 0;
    for row in manifest().into_iter().filter(|r| !r.realizable) {
        if !selected(&row.path) {
            continue;
        }
        let start = Instant::now();
        let spec = load(&row.path);
        let enc = encode_path(&row.path, &spec);
        let e = explain_unrealizability(&spec, &enc, Semantics::Standard).unwrap().expect("unrealizable");
        let text = e.to_string();
        assert!(text.starts_with("The specification is unrealizable"), "{text}");
        if !matches!(e.cause, Cause::InitialCondition { .. }) {
            assert!(e.losing_starts >= 1.0 && !e.starts.is_empty(), "{}: {text}", row.path.display());
        }
        let kind = match &e.cause {
            Cause::InitialCondition { .. } => "initial",
            Cause::Safety { .. } => "safety",
            Cause::Liveness { alone: true, .. } => "liveness",
            Cause::Liveness { alone: false, .. } => "liveness (together)",
        };
        eprintln!("{:>7.3}s {kind:<20} {}\n  {text}", start.elapsed().as_secs_f64(), row.path.display());
        explained += 1;
    }
    assert!(explained > 10 || only().is_some(), "only {explained} explanations");
}

#[test]
fn realizable_specs_have_no_counterstrategy() {
    let spec = load(&bench_dir().join("slugs-examples/simple_safety_example.slugsin"));
    let enc = encode(&spec);
    assert!(enc.counterstrategy().unwrap().is_none());
    assert!(explain_unrealizability(&spec, &enc, Semantics::Standard).unwrap().is_none());
}

/// The explanation of a corpus spec, and its text (printed).
fn explain(path: &str) -> (mend_synth::counter::Explanation, String) {
    let spec = load(&bench_dir().join(path));
    let enc = encode(&spec);
    shown(explain_unrealizability(&spec, &enc, Semantics::Standard).unwrap().expect("unrealizable"))
}

/// `text` contains every one of `parts`.
fn assert_says(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{text}");
    }
}

fn shown(e: mend_synth::counter::Explanation) -> (mend_synth::counter::Explanation, String) {
    let text = e.to_string();
    eprintln!("{text}");
    (e, text)
}

#[test]
fn explains_unrealizable1() {
    let (e, text) = explain("slugs-examples/unrealizable1.slugsin");
    match &e.cause {
        Cause::Liveness { goal, alone, .. } => {
            assert_eq!(goal.line, Some(24));
            assert_eq!(goal.text, "& a b");
            assert!(alone);
        }
        c => panic!("wrong cause {c:?}"),
    }
    assert_says(&text, &["line 24", "a=0, b=0; outputs x=0, y=0", "liveness problem"]);
}

#[test]
fn explains_nine_squares() {
    let (e, text) = explain("robot-repair/nine_squares/nine_squares_a.structuredslugs");
    match &e.cause {
        Cause::Liveness { goal, alone, others, .. } => {
            assert_eq!(goal.line, Some(100));
            assert_eq!(goal.text, "x2 & y2");
            assert!(alone);
            assert!(others.is_empty());
        }
        c => panic!("wrong cause {c:?}"),
    }
    assert_says(&text, &["line 100", "x0=1"]);
}

/// The explanation of an inline slugsin spec, and its text (printed).
fn explain_text(src: &str, semantics: Semantics) -> (mend_synth::counter::Explanation, String) {
    let spec = parse_str("inline.slugsin", src, Format::Slugsin).unwrap();
    let enc = encode(&spec);
    shown(explain_unrealizability(&spec, &enc, semantics).unwrap().expect("unrealizable"))
}

#[test]
fn explains_an_initial_condition_without_start() {
    let (e, text) = explain_text("[INPUT]\na\n[OUTPUT]\nx\n[SYS_INIT]\n^ a x\n& a x\n", Semantics::Standard);
    match &e.cause {
        Cause::InitialCondition { inputs, count } => {
            assert_eq!(*count, 2.0);
            assert_eq!(inputs.len(), 2);
        }
        c => panic!("wrong cause {c:?}"),
    }
    assert_says(&text, &["initial condition", "No initial state satisfies both", "(inputs a=0), (inputs a=1)"]);
}

#[test]
fn explains_a_forced_deadlock() {
    // The system must copy the input with one step of delay... but may
    // never output 1 after an input of 1.
    let src = "[INPUT]\na\n[OUTPUT]\nx\n[SYS_INIT]\n! x\n[SYS_TRANS]\n| ! a x'\n| ! a' ! x'\n[SYS_LIVENESS]\nx\n";
    let (e, text) = explain_text(src, Semantics::Standard);
    match &e.cause {
        Cause::Safety { trace, deadlock_inputs, conflict } => {
            assert!(!trace.is_empty());
            assert_eq!(deadlock_inputs.inputs, vec![("a".to_string(), 1)]);
            // Both guarantees are needed for the conflict.
            assert_eq!(conflict.iter().map(|c| c.line).collect::<Vec<_>>(), vec![Some(8), Some(9)]);
        }
        c => panic!("wrong cause {c:?}"),
    }
    assert!(text.contains("safety problem"), "{text}");
    // Slugs' counterstrategy shows the same deadlock.
    let spec = parse_str("inline.slugsin", src, Format::Slugsin).unwrap();
    let cs = encode(&spec).counterstrategy().unwrap().unwrap();
    assert!(cs.nodes.iter().any(|n| n.deadlock));
}

#[test]
fn explains_goals_blocked_only_together() {
    // Each goal alone is easy, but the environment forbids switching.
    let src = "[INPUT]\na\n[OUTPUT]\nx\n[SYS_TRANS]\n| ! a ^ x ! x'\n[ENV_TRANS]\na'\n[SYS_LIVENESS]\nx\n! x\n";
    let (e, text) = explain_text(src, Semantics::Standard);
    match &e.cause {
        Cause::Liveness { alone, .. } => assert!(!alone),
        c => panic!("wrong cause {c:?}"),
    }
    assert!(text.contains("on its own"), "{text}");
}

#[test]
fn robotics_semantics_counterstrategy() {
    // semantics_diference flips to unrealizable under the robotics semantics.
    let spec = load(&bench_dir().join("slugs-examples/semantics_diference.slugsin"));
    let enc = encode(&spec);
    assert!(enc.counterstrategy().unwrap().is_none());
    let cs = enc.counterstrategy_with(Semantics::Robotics).unwrap().expect("unrealizable under robotics semantics");
    assert!(!cs.nodes.is_empty());
    let e = explain_unrealizability(&spec, &enc, Semantics::Robotics).unwrap().unwrap();
    eprintln!("{e}");
    assert!(e.to_string().contains("robotics"));
    // SYS_TRANS `bit0` (unprimed) leaves no move from a state with bit0=0.
    match &e.cause {
        Cause::Safety { conflict, .. } => {
            assert_eq!(conflict.iter().map(|c| c.line).collect::<Vec<_>>(), vec![Some(17)])
        }
        c => panic!("wrong cause {c:?}"),
    }
}
