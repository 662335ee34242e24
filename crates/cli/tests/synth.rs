//! `mend synth` behaves like Slugs for scripts: RESULT on stderr, exit 0 for
//! either answer, strategies on stdout or in a file, exit 1 on errors.

mod common;

use common::{mend, stderr, tmp};
use mend_test_support::data;
use std::path::PathBuf;

fn write_spec(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn realizable_spec_prints_slugs_json_byte_for_byte() {
    let spec = data("benchmarks/slugs-examples/firefighting.slugsin");
    let expected =
        std::fs::read(data("benchmarks/expected/slugs-examples/firefighting.slugsin.standard.json")).unwrap();
    let o = mend(&["synth", spec.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("RESULT: Specification is realizable."), "{}", stderr(&o));
    assert_eq!(o.stdout, expected);
    // A trailing file name receives the strategy instead of stdout.
    let out = tmp("ff.json");
    let o = mend(&["synth", "--explicitStrategy", "--jsonOutput", spec.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stdout.is_empty());
    assert_eq!(std::fs::read(&out).unwrap(), expected);
    let v = mend(&["verify", spec.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
}

#[test]
fn cooperative_flag_changes_the_env_repair_verdict() {
    let spec = data("fixtures/env_repair/three_violations/spec.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("RESULT: Specification is realizable."), "{}", stderr(&o));
    let o = mend(&["synth", "--explicitStrategy", "--jsonOutput", "--cooperativeGR1Strategy", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("RESULT: Specification is unrealizable."), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "no strategy for an unrealizable spec");
}

#[test]
fn timings_are_reported() {
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap(), "--timings"]);
    let e = stderr(&o);
    for phase in ["parse", "encode", "fixpoint", "initial check"] {
        assert!(e.contains(phase), "{e}");
    }
}

/// moving_obstacle's step is split on whether the obstacle stays;
/// `--no-step-split` keeps it whole, and the strategy is Slugs' either way.
#[test]
fn the_step_split_is_reported_and_changes_no_strategy() {
    let spec = data("benchmarks/slugs-generators/moving_obstacle_8x8_0glitches.slugsin");
    let expected =
        std::fs::read(data("benchmarks/expected/slugs-generators/moving_obstacle_8x8_0glitches.slugsin.standard.json"))
            .unwrap();
    for (flag, cases) in [(None, "2"), (Some("--no-step-split"), "0")] {
        let mut args = vec!["synth", spec.to_str().unwrap(), "--explicitStrategy", "--jsonOutput", "--timings"];
        args.extend(flag);
        let o = mend(&args);
        assert_eq!(o.status.code(), Some(0), "{flag:?}: {}", stderr(&o));
        let line = stderr(&o).lines().find(|l| l.trim_start().starts_with("step cases")).map(str::to_string);
        assert_eq!(line.as_deref().map(|l| l.split_whitespace().last()), Some(Some(cases)), "{flag:?}");
        assert!(o.stdout == expected, "{flag:?}: the strategy differs from Slugs'");
    }
}

#[test]
fn order_files_round_trip_and_bad_ones_are_refused() {
    let spec = data("benchmarks/slugs-examples/firefighting.slugsin");
    let order = tmp("order.txt");
    let o = mend(&["synth", spec.to_str().unwrap(), "--dump-order", order.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let a = mend(&[
        "synth",
        spec.to_str().unwrap(),
        "--explicitStrategy",
        "--jsonOutput",
        "--order",
        order.to_str().unwrap(),
    ]);
    let b = mend(&["synth", spec.to_str().unwrap(), "--explicitStrategy", "--jsonOutput", "--declared-order"]);
    assert_eq!(a.stdout, b.stdout, "the order never changes the strategy");
    std::fs::write(&order, "person\nnobody\n").unwrap();
    let o = mend(&["synth", spec.to_str().unwrap(), "--order", order.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unknown variable `nobody`"), "{}", stderr(&o));
}

#[test]
fn flag_combinations_slugs_refuses_are_errors() {
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap(), "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--jsonOutput needs --explicitStrategy"), "{}", stderr(&o));
    let o = mend(&["synth", spec.to_str().unwrap(), "--frobnicate"]);
    assert_ne!(o.status.code(), Some(0));
}

#[test]
fn bad_input_is_a_clear_error_or_a_correct_verdict() {
    let o = mend(&["synth", "/nonexistent.slugsin"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot read /nonexistent.slugsin"), "{}", stderr(&o));
    // An environment that can never move: vacuously realizable in standard
    // mode, unrealizable in cooperative mode (as Slugs answers).
    let stuck = write_spec("stuck.slugsin", "[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\n0\n[SYS_LIVENESS]\nb\n");
    let o = mend(&["synth", stuck.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("is realizable"), "{}", stderr(&o));
    let o = mend(&["synth", stuck.to_str().unwrap(), "--cooperativeGR1Strategy"]);
    assert!(stderr(&o).contains("is unrealizable"), "{}", stderr(&o));
    // No inputs / no outputs are ordinary games.
    let no_inputs = write_spec("noin.slugsin", "[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b b'\n[SYS_LIVENESS]\nb\n");
    let o = mend(&["synth", no_inputs.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("is realizable"), "{}", stderr(&o));
    let no_outputs = write_spec("noout.slugsin", "[INPUT]\na\n[SYS_LIVENESS]\na\n");
    let o = mend(&["synth", no_outputs.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("is unrealizable"), "{}", stderr(&o));
    // Nothing declared at all.
    let empty = write_spec("nothing.slugsin", "[INPUT]\n[OUTPUT]\n");
    let o = mend(&["synth", empty.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("is realizable"), "{}", stderr(&o));
}

#[test]
fn verify_rejects_a_broken_strategy() {
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    let text =
        std::fs::read_to_string(data("benchmarks/expected/slugs-examples/simple_safety_example.slugsin.standard.json"))
            .unwrap();
    let broken = tmp("broken.json");
    std::fs::write(&broken, text.replacen("\"trans\": [1, 3, 4]", "\"trans\": [1, 3]", 1)).unwrap();
    let o = mend(&["verify", spec.to_str().unwrap(), broken.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no successor for the admissible next input"), "{}", stderr(&o));
}

#[test]
fn counterstrategy_and_explanation_for_an_unrealizable_spec() {
    let spec = data("benchmarks/slugs-examples/unrealizable1.slugsin");
    let expected =
        std::fs::read(data("benchmarks/expected/slugs-examples/unrealizable1.slugsin.standard.counterstrategy.txt"))
            .unwrap();
    let o = mend(&["synth", spec.to_str().unwrap(), "--counterStrategy", "--explain"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(o.stdout, expected);
    let e = stderr(&o);
    assert!(e.contains("RESULT: Specification is unrealizable."), "{e}");
    assert!(e.contains("goal on line 24"), "{e}");
}
