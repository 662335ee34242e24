//! `mend bench`: solve every spec in folders or files and print a table;
//! `mend bench monitor`, `mend bench recovery` and `mend bench scale` time
//! the other stages and generated workspaces of growing size.

use crate::{bench_monitor, bench_recovery, bench_scale, child, diag};
use miette::{IntoDiagnostic, WrapErr};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true, disable_help_subcommand = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub command: Option<BenchCommand>,
    #[command(flatten)]
    pub solve: SolveBench,
}

#[derive(clap::Subcommand)]
pub enum BenchCommand {
    /// Time the monitor: nanoseconds per checked step (X, Y, X').
    Monitor {
        /// The spec whose monitor is timed.
        #[arg(long, value_name = "FILE", default_value = bench_monitor::DEFAULT_SPEC)]
        spec: PathBuf,
    },
    /// Time the paper's four recoveries stage by stage.
    Recovery,
    /// Grow generated workspaces and time compile, synthesis and a run of each.
    Scale(bench_scale::ScaleArgs),
}

/// The specs to solve and how.
#[derive(clap::Args)]
pub struct SolveBench {
    /// Folder of specs (searched recursively), or spec files (a folder named
    /// `monitor` or `recovery`: write `./monitor`).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Slugs' cooperative semantics.
    #[arg(long = "cooperativeGR1Strategy", alias = "cooperative")]
    pub cooperative: bool,
    /// Also extract the explicit strategy of realizable specs.
    #[arg(long = "explicitStrategy")]
    pub explicit_strategy: bool,
    /// Only specs whose path contains this text.
    #[arg(long)]
    pub filter: Option<String>,
    /// Stop a spec after this many seconds (each spec runs in its own process, killed at the limit).
    #[arg(long, default_value_t = 60.0, value_parser = crate::numbers::seconds)]
    pub timeout: f64,
}

pub fn run(args: BenchArgs) -> miette::Result<()> {
    match args.command {
        Some(BenchCommand::Monitor { spec }) => bench_monitor::run(&spec),
        Some(BenchCommand::Recovery) => bench_recovery::run(),
        Some(BenchCommand::Scale(scale)) => bench_scale::run(&scale),
        None => solve_all(&args.solve),
    }
}

fn collect_specs(p: &Path, out: &mut Vec<PathBuf>) {
    if p.is_dir() {
        let mut entries: Vec<PathBuf> =
            std::fs::read_dir(p).into_iter().flatten().flatten().map(|e| e.path()).collect();
        entries.sort();
        for e in entries {
            if !e.ends_with("expected") {
                collect_specs(&e, out);
            }
        }
    } else if mend_logic::Format::from_extension(p).is_some() {
        out.push(p.to_path_buf());
    }
}

fn solve_all(args: &SolveBench) -> miette::Result<()> {
    let mut specs = Vec::new();
    for p in &args.paths {
        if !p.exists() {
            return Err(miette::miette!("{} does not exist", p.display()));
        }
        collect_specs(p, &mut specs);
    }
    if let Some(f) = &args.filter {
        specs.retain(|p| p.display().to_string().contains(f.as_str()));
    }
    outln!("{:<60} {:>6} {:>13} {:>9} {:>11}  shortcuts", "spec", "vars", "verdict", "seconds", "peak nodes");
    let exe = std::env::current_exe().into_diagnostic().wrap_err("cannot find the mend binary")?;
    for p in specs {
        let name = p.display().to_string();
        let short = if name.len() > 60 { format!("...{}", &name[name.len() - 57..]) } else { name.clone() };
        let spec = match diag::load_spec(&p, None) {
            Ok(s) => s,
            Err(_) => {
                outln!("{short:<60} {:>6} {:>13} {:>9} {:>11}", "-", "parse error", "-", "-");
                continue;
            }
        };
        let run = solve_one(&exe, &p, args)?;
        outln!(
            "{short:<60} {:>6} {:>13} {:>9.3} {:>11}  {}",
            spec.vars.len(),
            run.verdict,
            run.seconds,
            run.peak,
            run.shortcuts
        );
        let _ = std::io::stdout().flush();
    }
    Ok(())
}

struct SolveRun {
    verdict: String,
    seconds: f64,
    peak: u64,
    /// The solver's own shortcuts this spec took, from `--timings`.
    shortcuts: String,
}

/// Solves one spec in a child `mend synth`, killed at the timeout. A
/// deadline inside the solver is only checked between fixpoint steps, and
/// one step of a large spec can run for minutes; a child process also gives
/// every spec a fresh node store, so one spec's memory never slows the next.
fn solve_one(exe: &Path, spec: &Path, args: &SolveBench) -> miette::Result<SolveRun> {
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("synth").arg("--timings");
    // The global options this process was given hold for its children too.
    if let Some(limit) = mend_bdd::process_memory_limit() {
        cmd.arg("--max-memory").arg(limit.to_string());
    }
    if let Some(threads) = mend_bdd::process_threads() {
        cmd.arg("--threads").arg(threads.to_string());
    }
    if args.cooperative {
        cmd.arg("--cooperativeGR1Strategy");
    }
    if args.explicit_strategy {
        cmd.arg("--explicitStrategy");
    }
    cmd.arg(spec);
    let done = child::run(cmd, Duration::from_secs_f64(args.timeout.max(0.0)))?;
    Ok(SolveRun {
        verdict: synth_verdict(&done),
        seconds: done.seconds,
        peak: peak_nodes(&done.stderr),
        shortcuts: shortcuts(&done.stderr),
    })
}

/// A `--timings` line's value: `name   value`.
fn timing<'a>(stderr: &'a str, name: &str) -> Option<&'a str> {
    stderr.lines().find_map(|l| l.trim().strip_prefix(name)).map(str::trim)
}

/// What varies per spec among the solver's speed-ups (`-`: none, or the
/// run ended before saying): `clusters=N` where rho_e was kept as N
/// clusters, `split=N` where each step was split into N cases by the
/// outputs the system's step determines, `parallel` where operations were
/// split across threads, `cache=2^K` where the apply cache grew to 2^K
/// entries.
fn shortcuts(stderr: &str) -> String {
    let mut out = Vec::new();
    if let Some(n) = timing(stderr, "env clusters").filter(|n| *n != "1") {
        out.push(format!("clusters={n}"));
    }
    if let Some(n) = timing(stderr, "step cases").filter(|n| *n != "0") {
        out.push(format!("split={n}"));
    }
    if timing(stderr, "parallel apply") == Some("yes") {
        out.push("parallel".to_string());
    }
    if let Some(entries) = timing(stderr, "apply cache").and_then(|c| c.strip_suffix(" grown")) {
        out.push(format!("cache={entries}"));
    }
    if out.is_empty() {
        "-".to_string()
    } else {
        out.join(",")
    }
}

/// `peak BDD nodes` of `mend synth --timings`, or 0.
pub fn peak_nodes(stderr: &str) -> u64 {
    timing(stderr, "peak BDD nodes").and_then(|n| n.parse().ok()).unwrap_or(0)
}

/// `realizable`, `unrealizable`, `TIMEOUT` or the error of a `mend synth` child.
pub fn synth_verdict(done: &child::Finished) -> String {
    match done.status {
        None => "TIMEOUT".to_string(),
        Some(_) if done.stderr.contains("RESULT: Specification is realizable.") => "realizable".to_string(),
        Some(_) if done.stderr.contains("RESULT: Specification is unrealizable.") => "unrealizable".to_string(),
        Some(_) => format!("error: {}", done.first_error_line()),
    }
}
