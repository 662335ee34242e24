//! `mend synth` behaves like Slugs for scripts: RESULT on stderr, exit 0 for
//! either answer, strategies on stdout or in a file, exit 1 on errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data").join(rel)
}

fn mend(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mend")).args(args).env("NO_COLOR", "1").output().expect("mend runs")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mend-synth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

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
    assert!(err(&o).contains("RESULT: Specification is realizable."), "{}", err(&o));
    assert_eq!(o.stdout, expected);
    // A trailing file name receives the strategy instead of stdout.
    let out = tmp("ff.json");
    let o = mend(&["synth", "--explicitStrategy", "--jsonOutput", spec.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stdout.is_empty());
    assert_eq!(std::fs::read(&out).unwrap(), expected);
    let v = mend(&["verify", spec.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "{}", err(&v));
}

#[test]
fn cooperative_flag_changes_the_env_repair_verdict() {
    let spec = data("fixtures/env_repair/three_violations/spec.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).contains("RESULT: Specification is realizable."), "{}", err(&o));
    let o = mend(&["synth", "--explicitStrategy", "--jsonOutput", "--cooperativeGR1Strategy", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).contains("RESULT: Specification is unrealizable."), "{}", err(&o));
    assert!(o.stdout.is_empty(), "no strategy for an unrealizable spec");
}

#[test]
fn timings_are_reported() {
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap(), "--timings"]);
    let e = err(&o);
    for phase in ["parse", "encode", "fixpoint", "initial check"] {
        assert!(e.contains(phase), "{e}");
    }
}

#[test]
fn order_files_round_trip_and_bad_ones_are_refused() {
    let spec = data("benchmarks/slugs-examples/firefighting.slugsin");
    let order = tmp("order.txt");
    let o = mend(&["synth", spec.to_str().unwrap(), "--dump-order", order.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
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
    assert!(err(&o).contains("unknown variable `nobody`"), "{}", err(&o));
}

#[test]
fn flag_combinations_slugs_refuses_are_errors() {
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    let o = mend(&["synth", spec.to_str().unwrap(), "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("--jsonOutput needs --explicitStrategy"), "{}", err(&o));
    let o = mend(&["synth", spec.to_str().unwrap(), "--frobnicate"]);
    assert_ne!(o.status.code(), Some(0));
}

#[test]
fn bad_input_is_a_clear_error_or_a_correct_verdict() {
    let o = mend(&["synth", "/nonexistent.slugsin"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("cannot read /nonexistent.slugsin"), "{}", err(&o));
    // An environment that can never move: vacuously realizable in standard
    // mode, unrealizable in cooperative mode (as Slugs answers).
    let stuck = write_spec("stuck.slugsin", "[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\n0\n[SYS_LIVENESS]\nb\n");
    let o = mend(&["synth", stuck.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).contains("is realizable"), "{}", err(&o));
    let o = mend(&["synth", stuck.to_str().unwrap(), "--cooperativeGR1Strategy"]);
    assert!(err(&o).contains("is unrealizable"), "{}", err(&o));
    // No inputs / no outputs are ordinary games.
    let no_inputs = write_spec("noin.slugsin", "[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b b'\n[SYS_LIVENESS]\nb\n");
    let o = mend(&["synth", no_inputs.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).contains("is realizable"), "{}", err(&o));
    let no_outputs = write_spec("noout.slugsin", "[INPUT]\na\n[SYS_LIVENESS]\na\n");
    let o = mend(&["synth", no_outputs.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(err(&o).contains("is unrealizable"), "{}", err(&o));
    // Nothing declared at all.
    let empty = write_spec("nothing.slugsin", "[INPUT]\n[OUTPUT]\n");
    let o = mend(&["synth", empty.to_str().unwrap(), "--explicitStrategy", "--jsonOutput"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("is realizable"), "{}", err(&o));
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
    assert!(err(&o).contains("no successor for the admissible next input"), "{}", err(&o));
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
    let e = err(&o);
    assert!(e.contains("RESULT: Specification is unrealizable."), "{e}");
    assert!(e.contains("goal on line 24"), "{e}");
}
