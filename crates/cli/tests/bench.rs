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
    // Its one output is a function of the next input: the step is split.
    assert!(out.trim_end().ends_with("split=2"), "{out}");
}

/// The shortcuts column names what the solver did, and `--threads` reaches
/// the children: factory_assembly 5x5's environment relation is clusters,
/// and its store (over 2^16 nodes) splits its operations unless one thread
/// is all there is.
#[test]
fn bench_reports_the_shortcuts_and_passes_threads_on() {
    let folder = data("benchmarks/slugs-generators");
    let spec = "factory_assembly_5x5_2_0errors.structuredslugs";
    let row = |threads: &str| {
        let o = mend(&["--threads", threads, "bench", arg(&folder), "--timeout", "60", "--filter", spec]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(out.lines().next().is_some_and(|h| h.ends_with("shortcuts")), "{out}");
        out.lines().find(|l| l.contains(spec)).map(str::to_string).unwrap_or_default()
    };
    let two = row("2");
    assert!(two.contains(" realizable ") && two.contains("clusters=") && two.ends_with(",parallel"), "{two}");
    let one = row("1");
    assert!(one.contains("clusters=") && !one.contains("parallel"), "{one}");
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
    assert_eq!(o.status.code(), Some(64), "a usage error: {}", stdout(&o));
    let o = mend(&["bench"]);
    assert_eq!(o.status.code(), Some(64), "a folder or a subcommand is required");
}

#[test]
fn bench_scale_grows_generated_workspaces_and_draws_the_curve() {
    let dir = temp_dir("scale");
    let chart = dir.join("scale.svg");
    let args = ["bench", "scale", "--sizes", "3,4", "--cycles", "0", "--timeout", "60", "--keep", arg(&dir)];
    let o = mend(&[&args[..], &["--chart", arg(&chart)]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let rows: Vec<&str> = out.lines().filter(|l| l.trim_start().starts_with(['3', '4'])).collect();
    assert_eq!(rows.len(), 2, "{out}");
    // 3 x 2 and 4 x 2 cells, a robot and a cone over them.
    assert!(rows[0].split_whitespace().take(3).eq(["3", "6", "12"]), "{out}");
    assert!(rows[1].split_whitespace().take(3).eq(["4", "8", "16"]), "{out}");
    assert!(dir.join("grid4x2_o1_c0_b1.toml").is_file());
    let svg = std::fs::read_to_string(&chart).unwrap();
    assert!(svg.starts_with("<svg") && svg.matches("<circle").count() >= 4, "{svg}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gen_writes_a_scenario_that_compiles_and_refuses_impossible_shapes() {
    let dir = temp_dir("gen");
    let toml = dir.join("w.toml");
    let o = mend(&[
        "gen",
        "--width",
        "6",
        "--height",
        "3",
        "--obstacles",
        "2",
        "--carried",
        "1",
        "--blockages",
        "2",
        "-o",
        arg(&toml),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mend(&["compile", arg(&toml), "-o", arg(&dir.join("w.structuredslugsplus"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The carried object rides in the gripper and is set down on the far
    // table: every reading grounds (it once had no height in the gripper).
    let o = mend(&["run", arg(&toml), "--cycles", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = format!("{}{}", stdout(&o), stderr(&o));
    assert!(out.contains("2 task cycle(s)") && !out.contains("reading skipped"), "{out}");
    let o = mend(&["gen", "--width", "5", "--obstacles", "1", "--blockages", "3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("3 blockages need as many obstacles"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// The children of `pid` (Linux), with their command lines.
#[cfg(target_os = "linux")]
fn children(pid: u32) -> Vec<(u32, String)> {
    let list = std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children")).unwrap_or_default();
    list.split_whitespace()
        .filter_map(|c| c.parse::<u32>().ok())
        .map(|c| (c, std::fs::read_to_string(format!("/proc/{c}/cmdline")).unwrap_or_default().replace('\0', " ")))
        .collect()
}

/// `mend bench` stopped by SIGTERM takes the case it runs down with it
/// (a `mend run` child used to go on alone).
#[cfg(target_os = "linux")]
#[test]
fn a_stopped_bench_leaves_no_child_running() {
    let dir = common::temp_dir("bench-sigterm");
    let mut bench = common::command()
        .args(["bench", "scale", "--family", "warehouse", "--sizes", "20", "--cycles", "50", "--timeout", "300"])
        .arg("--keep")
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("bench starts");
    let start = std::time::Instant::now();
    let run_child = loop {
        if let Some((pid, _)) = children(bench.id()).into_iter().find(|(_, cmd)| cmd.contains(" run ")) {
            break pid;
        }
        assert!(start.elapsed().as_secs() < 240, "the bench never started its run");
        assert!(bench.try_wait().unwrap().is_none(), "the bench ended before its run");
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    let kill = std::process::Command::new("kill").args(["-TERM", &bench.id().to_string()]).status().expect("kill runs");
    assert!(kill.success());
    let out = bench.wait_with_output().expect("bench ends");
    assert_eq!(out.status.code(), Some(143), "{}", String::from_utf8_lossy(&out.stderr));
    let gone = std::time::Instant::now();
    while std::path::Path::new(&format!("/proc/{run_child}")).exists() {
        // A zombie still has its entry until reaped by init; it no longer runs.
        let stat = std::fs::read_to_string(format!("/proc/{run_child}/stat")).unwrap_or_default();
        if stat.split_whitespace().nth(2) == Some("Z") {
            break;
        }
        assert!(gone.elapsed().as_secs() < 10, "the run child outlived the bench");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
