//! Memory limits never abort: `--max-memory` and `ulimit -v` size the BDD
//! store, a spec too big for them ends with a diagnostic naming the limit
//! (exit 1), and a bad `--max-memory` is refused by the argument parser.

mod common;

use common::{arg, mend, stderr};
use mend_test_support::data;
use std::process::{Command, Output};

/// Peak 1 128 nodes.
fn small() -> String {
    arg(&data("benchmarks/slugs-examples/firefighting.slugsin")).to_string()
}

/// Peak about 43 000 nodes (Cinderella's n5c2_6, the spec this used to be,
/// fits 4 096 nodes since its selector went to the top of the order).
fn large() -> String {
    arg(&data("benchmarks/slugs-generators/factory_assembly_5x3_1_0errors.slugsin")).to_string()
}

/// `mend ARGS` under `ulimit -v KIB` (set by a shell that then becomes
/// mend), with oxidd's worker stack at 16 MiB unless `stack` is false (then
/// it maps its default 1 GiB).
fn under_ulimit(kib: u64, stack: bool, args: &[&str]) -> Output {
    let mut sh = Command::new("sh");
    sh.env("NO_COLOR", "1").env_remove("OXIDD_STACK_SIZE");
    if stack {
        sh.env("OXIDD_STACK_SIZE", (16u64 << 20).to_string());
    }
    sh.arg("-c").arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\"")).arg(env!("CARGO_BIN_EXE_mend"));
    sh.args(args).output().expect("sh runs")
}

fn assert_clean_failure(o: &Output, source: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked") && !e.contains("memory allocation of"), "{e}");
    assert!(e.contains("out of memory while"), "{e}");
    assert!(e.contains("the BDD store reached its limit of 4 096 nodes"), "{e}");
    assert!(e.contains(source), "{e}");
    assert!(e.contains("help:") && e.contains("make the workspace smaller"), "{e}");
}

#[test]
fn max_memory_bounds_the_store_and_ends_with_the_limit_named() {
    let o = mend(&["synth", &large(), "--max-memory", "40M"]);
    assert_clean_failure(&o, "from --max-memory 40M");
    assert!(stderr(&o).contains("spec variables") && stderr(&o).contains("raise --max-memory"), "{}", stderr(&o));
    // The same spec with room, and a small one within the same limit.
    let o = mend(&["--max-memory", "1G", "synth", &large()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mend(&["synth", &small(), "--max-memory", "40M"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("RESULT: Specification is realizable."), "{}", stderr(&o));
}

#[test]
fn bad_max_memory_values_are_refused() {
    for (bad, why) in [("2X", "is not a memory size"), ("0.5K", "out of range"), ("inf", "is not a memory size")] {
        let o = mend(&["synth", &small(), "--max-memory", bad]);
        assert_eq!(o.status.code(), Some(64), "{bad}");
        let e = stderr(&o);
        assert!(e.contains("--max-memory") && e.contains(why), "{bad}: {e}");
    }
}

#[test]
fn a_lowered_address_space_limit_sizes_the_store() {
    // The bug this guards: under `ulimit -v 4000000` every synthesis aborted
    // reserving a store sized from the machine's memory.
    let o = under_ulimit(4_000_000, false, &["synth", &small()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = under_ulimit(150_000, true, &["synth", &small()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = under_ulimit(150_000, true, &["synth", &large()]);
    assert_clean_failure(&o, "from the address-space limit (ulimit -v) of 146.5 MiB");
    assert!(stderr(&o).contains("raise the address-space limit"), "{}", stderr(&o));
}

#[test]
fn no_room_for_the_worker_stack_is_a_message_not_a_panic() {
    let o = under_ulimit(900_000, false, &["synth", &small()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains("no BDD store could be made") && e.contains("OXIDD_STACK_SIZE"), "{e}");
}
