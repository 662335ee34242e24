//! `mend bench`: folders of specs, and the `monitor` and `recovery`
//! subcommands.

mod common;

use common::{arg, mend, mend_in, stderr, stdout, temp_dir};
use mend_test_support::data;

#[test]
fn bench_monitor_prints_the_timings() {
    let o = mend(&["bench", "monitor", "--spec", arg(&data("recover/example1.structuredslugsplus"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("2 skill + 33 hard assumptions"), "{out}");
    assert!(out.contains("ns/check") && out.contains("admitted") && out.contains("uniformly random"), "{out}");
}

#[test]
fn bench_solves_a_folder_of_specs() {
    let o = mend(&["bench", arg(&data("benchmarks/slugs-examples")), "--timeout", "20", "--filter", "simple_safety"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("simple_safety_example.slugsin") && out.contains("realizable"), "{out}");
    assert_eq!(out.lines().count(), 2, "the header and the one spec the filter keeps: {out}");
}

#[test]
fn a_folder_named_like_a_subcommand_is_benched_when_written_as_a_path() {
    let dir = temp_dir("subcommand-folder");
    std::fs::create_dir_all(dir.join("monitor")).unwrap();
    let spec = data("benchmarks/slugs-examples/simple_safety_example.slugsin");
    std::fs::copy(spec, dir.join("monitor/simple_safety_example.slugsin")).unwrap();
    for args in [&["bench", "./monitor"][..], &["bench", "--", "monitor"], &["bench", "--timeout", "20", "monitor"]] {
        let o = mend_in(&dir, args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).contains("monitor/simple_safety_example.slugsin"), "{args:?}: {}", stdout(&o));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_subcommands_have_their_own_help_and_refuse_the_folder_options() {
    let o = mend(&["bench", "monitor", "--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("--spec <FILE>"), "{}", stdout(&o));
    let o = mend(&["bench", "recovery", "--help"]);
    assert!(o.status.success() && stdout(&o).contains("Usage: mend bench recovery"), "{}", stdout(&o));
    let o = mend(&["bench", "monitor", "--timeout", "5"]);
    assert_eq!(o.status.code(), Some(2), "clap's usage error: {}", stdout(&o));
    let o = mend(&["bench"]);
    assert_eq!(o.status.code(), Some(2), "a folder or a subcommand is required");
}
