//! Agreement with Slugs on every spec of the benchmark corpus: verdicts in
//! both modes (MANIFEST.tsv) and byte-identical JSON strategies (expected/).

use mend_bdd::{BddOptions, OxiddManager};
use mend_synth::{solve, SynthOptions};
mod common;
use common::{expected_jsons, load, manifest};

fn opts(cooperative: bool) -> SynthOptions {
    SynthOptions { cooperative, ..SynthOptions::default() }
}

#[test]
fn verdicts_match_slugs() {
    let only = std::env::var("MEND_PARITY_ONLY").ok();
    let mut checked = 0;
    let mut failures = Vec::new();
    for (i, row) in manifest().into_iter().filter(|r| r.seconds < 10.0).enumerate() {
        if let Some(o) = &only {
            if !row.path.display().to_string().contains(o.as_str()) {
                continue;
            }
        }
        let spec = load(&row.path);
        // Every other pair of rows (a spec in both modes) with the fixpoints
        // restricted to the reachable states, and independently of that,
        // every other two pairs with the system's step never split.
        let options =
            SynthOptions { within_reachable: (i / 2) % 2 == 1, whole_step: (i / 4) % 2 == 1, ..opts(row.cooperative) };
        let solved = solve::<OxiddManager>(&spec, options, &mend_synth::bdd_options_for(&spec)).unwrap();
        if solved.realizable != row.realizable {
            failures.push(format!(
                "{} ({}): slugs {} mend {}",
                row.path.display(),
                if row.cooperative { "cooperative" } else { "standard" },
                row.realizable,
                solved.realizable
            ));
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{} of {checked} verdicts differ:\n{}", failures.len(), failures.join("\n"));
    assert!(checked > 50 || only.is_some(), "only {checked} verdicts checked");
}

#[test]
fn json_strategies_are_byte_identical() {
    json_strategies(SynthOptions::default(), |b| b);
}

/// Fixpoints restricted to the reachable states give the very same strategies.
#[test]
fn json_strategies_within_reachable_states_are_byte_identical() {
    json_strategies(SynthOptions { within_reachable: true, ..SynthOptions::default() }, |b| b);
}

/// The system's step never split by the outputs it determines (by default
/// moving_obstacle's and simple_safety_example's are): the very same
/// strategies.
#[test]
fn json_strategies_with_the_whole_step_are_byte_identical() {
    json_strategies(SynthOptions { whole_step: true, ..SynthOptions::default() }, |b| b);
}

/// Every operation split across two threads from the first node on (by
/// default only big stores split): the very same strategies.
#[test]
fn json_strategies_with_parallel_apply_are_byte_identical() {
    json_strategies(SynthOptions::default(), |b| BddOptions { threads: 2, parallel_from_nodes: 0, ..b });
}

/// Every expected strategy, solved with `base` in the strategy's mode.
fn json_strategies(base: SynthOptions, bdd: impl Fn(BddOptions) -> BddOptions) {
    let only = std::env::var("MEND_PARITY_ONLY").ok();
    let mut failures = Vec::new();
    let all = expected_jsons();
    assert!(all.len() > 50, "expected strategies missing");
    for (spec_path, json_path, cooperative) in all {
        if let Some(o) = &only {
            if !json_path.display().to_string().contains(o.as_str()) {
                continue;
            }
        }
        let spec = load(&spec_path);
        let options = SynthOptions { cooperative, ..base.clone() };
        let mut solved = solve::<OxiddManager>(&spec, options, &bdd(mend_synth::bdd_options_for(&spec))).unwrap();
        let expected = std::fs::read_to_string(&json_path).unwrap();
        if !solved.realizable {
            failures.push(format!("{}: mend says unrealizable", json_path.display()));
            continue;
        }
        let got = solved.strategy().unwrap().to_json();
        if got != expected {
            let line = got.lines().zip(expected.lines()).position(|(a, b)| a != b).unwrap_or(0) + 1;
            failures.push(format!(
                "{}: differs from line {line} ({} vs {} bytes)",
                json_path.display(),
                got.len(),
                expected.len()
            ));
        }
    }
    assert!(failures.is_empty(), "{} strategies differ:\n{}", failures.len(), failures.join("\n"));
}

/// The early-exit decision repair uses gives Slugs' cooperative verdict,
/// with and without a goal to start from, on specs with and without
/// environment liveness.
#[test]
fn cooperative_decision_matches_slugs() {
    let mut checked = 0;
    let mut with_env_goals = 0;
    let mut failures = Vec::new();
    for row in manifest().into_iter().filter(|r| r.cooperative && r.seconds < 2.0) {
        let spec = load(&row.path);
        let bdd = mend_synth::bdd_options_for(&spec);
        let enc: mend_synth::Encoding<OxiddManager> =
            mend_synth::Encoding::new(&spec, &bdd, &mend_synth::OrderChoice::Heuristic).unwrap();
        for first in [None, Some(enc.sys_goals.len().saturating_sub(1))] {
            let d = enc.decide_cooperative(mend_synth::Semantics::Standard, first).unwrap();
            if d.realizable != row.realizable {
                failures.push(format!("{} (first goal {first:?}): slugs {}", row.path.display(), row.realizable));
            }
        }
        with_env_goals += usize::from(spec.formulas(mend_logic::Section::EnvLiveness).next().is_some());
        checked += 1;
    }
    assert!(failures.is_empty(), "{} decisions differ:\n{}", failures.len(), failures.join("\n"));
    assert!(checked > 30 && with_env_goals > 5, "only {checked} specs ({with_env_goals} with environment goals)");
}
