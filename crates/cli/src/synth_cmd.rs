//! `mend synth`: Slugs' command line, so scripts written for Slugs can call
//! mend unchanged, and `mend bench`.

use crate::diag;
use mend_bdd::{BddManager, OxiddManager};
use mend_synth::{solve, OrderChoice, Semantics, SynthOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct SynthArgs {
    /// The spec, then optionally the file to write the strategy to.
    #[arg(required = true, num_args = 1..=2)]
    pub files: Vec<PathBuf>,
    /// Compute an explicit-state strategy.
    #[arg(long = "explicitStrategy")]
    pub explicit_strategy: bool,
    /// Write the explicit strategy as JSON (with --explicitStrategy).
    #[arg(long = "jsonOutput")]
    pub json_output: bool,
    /// For an unrealizable spec, compute a counterstrategy.
    #[arg(long = "counterStrategy")]
    pub counter_strategy: bool,
    /// Realizable only if every initial state admitted by both initial conditions wins.
    #[arg(long = "sysInitRoboticsSemantics")]
    pub robotics: bool,
    /// Slugs' cooperative GR(1) semantics (the system may not win by blocking the environment).
    #[arg(long = "cooperativeGR1Strategy")]
    pub cooperative: bool,
    /// Strategy extraction ignores the environment's initial condition and safety.
    #[arg(long = "simpleRecovery")]
    pub simple_recovery: bool,
    /// Print each phase's wall time on stderr.
    #[arg(long)]
    pub timings: bool,
    /// BDD variable order from a file: one variable name per line, top first.
    #[arg(long, value_name = "FILE")]
    pub order: Option<PathBuf>,
    /// Write the variable order used to a file (usable with --order).
    #[arg(long = "dump-order", value_name = "FILE")]
    pub dump_order: Option<PathBuf>,
    /// Use the declaration order instead of the ordering heuristic.
    #[arg(long = "declared-order", conflicts_with = "order")]
    pub declared_order: bool,
    /// For an unrealizable spec, say in plain words why (on stderr).
    #[arg(long)]
    pub explain: bool,
    /// Dynamic reordering: sift the variable order when the BDDs have grown fourfold.
    #[arg(long)]
    pub reorder: bool,
    /// Compute the fixpoints over the states reachable from the initial ones only (same verdict and strategy; mend's own flag).
    #[arg(long)]
    pub reachable_only: bool,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

pub fn run(args: SynthArgs) -> miette::Result<()> {
    if args.json_output && !args.explicit_strategy {
        return Err(miette::miette!("--jsonOutput needs --explicitStrategy (as in Slugs)"));
    }
    if args.counter_strategy && (args.explicit_strategy || args.json_output) {
        return Err(miette::miette!(
            "--counterStrategy cannot be combined with --explicitStrategy or --jsonOutput (as in Slugs)"
        ));
    }
    let spec_path = &args.files[0];
    let start = Instant::now();
    let spec = diag::load_spec(spec_path, args.format.map(Into::into))?;
    let parse_time = start.elapsed();
    let order = match &args.order {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| miette::miette!("cannot read {}: {e}", path.display()))?;
            OrderChoice::Explicit(mend_synth::order::parse_order_file(&text).into_iter().map(|(_, n)| n).collect())
        }
        None if args.declared_order => OrderChoice::Declared,
        None => OrderChoice::Heuristic,
    };
    let options_semantics = if args.robotics { Semantics::Robotics } else { Semantics::Standard };
    let options = SynthOptions {
        semantics: options_semantics,
        cooperative: args.cooperative,
        simple_recovery: args.simple_recovery,
        order,
        deadline: None,
        reorder: args.reorder,
        within_reachable: args.reachable_only,
    };
    if let Some(path) = &args.dump_order {
        // Written before solving, so a run that takes too long still tells its order.
        let vars = mend_synth::order::variable_order(&spec, &options.order).map_err(|e| miette::miette!("{e}"))?;
        let mut text = String::from("# mend variable order, top BDD level first (primed copies follow each)\n");
        for v in vars {
            text.push_str(spec.vars.name(v));
            text.push('\n');
        }
        std::fs::write(path, text).map_err(|e| miette::miette!("cannot write {}: {e}", path.display()))?;
    }
    let mut solved =
        solve::<OxiddManager>(&spec, options, &mend_synth::bdd_options_for(&spec)).map_err(|e| {
            match (&e, &args.order) {
                (mend_synth::SynthError::Order(_), Some(p)) => miette::miette!("{}: {e}", p.display()),
                _ => miette::miette!("{e}"),
            }
        })?;
    eprintln!("RESULT: Specification is {}.", if solved.realizable { "realizable" } else { "unrealizable" });
    let mut output = String::new();
    if !solved.realizable && args.counter_strategy {
        if let Some(cs) = solved.counterstrategy().map_err(|e| miette::miette!("{e}"))? {
            output = cs.to_text();
        }
    }
    if !solved.realizable && args.explain {
        if let Some(why) = solved.enc.explain(&spec, options_semantics).map_err(|e| miette::miette!("{e}"))? {
            eprintln!("{why}");
        }
    }
    if solved.realizable && args.explicit_strategy {
        let strategy = solved.strategy().map_err(|e| miette::miette!("{e}"))?;
        output = if args.json_output { strategy.to_json() } else { strategy.to_text() };
    }
    if !output.is_empty() {
        match args.files.get(1) {
            Some(out) => std::fs::write(out, &output)
                .map_err(|e| miette::miette!("could not open output file {}: {e}", out.display()))?,
            None => {
                let mut stdout = std::io::stdout().lock();
                stdout.write_all(output.as_bytes()).map_err(|e| miette::miette!("writing the strategy failed: {e}"))?;
            }
        }
    }
    if args.timings {
        eprintln!("timings:");
        eprintln!("  {:<16}{:>10.3} ms", "parse", parse_time.as_secs_f64() * 1e3);
        for (name, d) in &solved.timings.phases {
            eprintln!("  {:<16}{:>10.3} ms", name, d.as_secs_f64() * 1e3);
        }
        eprintln!("  {:<16}{:>10}", "outer iterations", solved.solution.outer_iterations);
        eprintln!("  {:<16}{:>10}", "peak BDD nodes", solved.enc.mgr.peak_nodes());
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Folder of specs (searched recursively), or spec files.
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
    #[arg(long, default_value_t = 60.0)]
    pub timeout: f64,
    /// With `mend bench monitor`: the spec whose monitor is timed.
    #[arg(long, value_name = "FILE")]
    pub spec: Option<PathBuf>,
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

pub fn bench(args: BenchArgs) -> miette::Result<()> {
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
    println!("{:<60} {:>6} {:>13} {:>9} {:>11}", "spec", "vars", "verdict", "seconds", "peak nodes");
    let exe = std::env::current_exe().map_err(|e| miette::miette!("cannot find the mend binary: {e}"))?;
    for p in specs {
        let name = p.display().to_string();
        let short = if name.len() > 60 { format!("...{}", &name[name.len() - 57..]) } else { name.clone() };
        let spec = match diag::load_spec(&p, None) {
            Ok(s) => s,
            Err(_) => {
                println!("{short:<60} {:>6} {:>13} {:>9} {:>11}", "-", "parse error", "-", "-");
                continue;
            }
        };
        let run = bench_one(&exe, &p, &args)?;
        println!("{short:<60} {:>6} {:>13} {:>9.3} {:>11}", spec.vars.len(), run.verdict, run.seconds, run.peak);
        let _ = std::io::stdout().flush();
    }
    Ok(())
}

struct BenchRun {
    verdict: String,
    seconds: f64,
    peak: u64,
}

/// Solves one spec in a child `mend synth`, killed at the timeout. A
/// deadline inside the solver is only checked between fixpoint steps, and
/// one step of a large spec can run for minutes; a child process also gives
/// every spec a fresh node store, so one spec's memory never slows the next.
fn bench_one(exe: &Path, spec: &Path, args: &BenchArgs) -> miette::Result<BenchRun> {
    use std::process::{Command, Stdio};
    let mut cmd = Command::new(exe);
    cmd.arg("synth").arg("--timings");
    if args.cooperative {
        cmd.arg("--cooperativeGR1Strategy");
    }
    if args.explicit_strategy {
        cmd.arg("--explicitStrategy");
    }
    cmd.arg(spec).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    let start = Instant::now();
    let mut child = cmd.spawn().map_err(|e| miette::miette!("cannot run {}: {e}", exe.display()))?;
    let limit = std::time::Duration::from_secs_f64(args.timeout.max(0.0));
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| miette::miette!("waiting for mend synth: {e}"))? {
            break Some(status);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    let seconds = start.elapsed().as_secs_f64();
    let mut stderr = String::new();
    if let Some(mut e) = child.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut stderr);
    }
    let peak = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("peak BDD nodes"))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(0);
    let verdict = match status {
        None => "TIMEOUT".to_string(),
        Some(_) if stderr.contains("RESULT: Specification is realizable.") => "realizable".to_string(),
        Some(_) if stderr.contains("RESULT: Specification is unrealizable.") => "unrealizable".to_string(),
        Some(_) => {
            let why = stderr.lines().find(|l| !l.trim().is_empty()).unwrap_or("no output").trim().to_string();
            format!("error: {why}")
        }
    };
    Ok(BenchRun { verdict, seconds, peak })
}

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// The spec the strategy claims to win.
    pub spec: PathBuf,
    /// The strategy, in Slugs' JSON layout (`--explicitStrategy --jsonOutput`).
    pub strategy: PathBuf,
    /// Initial nodes must cover every initial state admitted by both initial conditions.
    #[arg(long = "sysInitRoboticsSemantics")]
    pub robotics: bool,
    /// Also check the cooperative guarantees (no environment dead end; environment goals stay reachable).
    #[arg(long = "cooperativeGR1Strategy")]
    pub cooperative: bool,
    /// Input format of the spec (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

/// `mend verify`: exit 0 when the strategy wins, 1 with the reason when not.
pub fn verify(args: VerifyArgs) -> miette::Result<()> {
    use mend_synth::verify::{verify, InitialNodes, VerifyOptions};
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let text = std::fs::read_to_string(&args.strategy)
        .map_err(|e| miette::miette!("cannot read {}: {e}", args.strategy.display()))?;
    let strategy = mend_synth::verify::parse_strategy_json(&text)
        .map_err(|e| miette::miette!("{}: {e}", args.strategy.display()))?;
    let opts = VerifyOptions {
        semantics: if args.robotics { Semantics::Robotics } else { Semantics::Standard },
        cooperative: args.cooperative,
        initial: InitialNodes::Inferred,
    };
    match verify(&spec, &strategy, &opts) {
        Ok(report) => {
            println!("strategy wins: {report}");
            Ok(())
        }
        Err(e) => Err(miette::miette!("strategy rejected: {e}")),
    }
}
