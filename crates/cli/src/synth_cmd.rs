//! `mend synth`: Slugs' command line, so scripts written for Slugs can call
//! mend unchanged.

use crate::{diag, files, memory};
use mend_bdd::{BddManager, OxiddManager};
use mend_logic::Spec;
use mend_synth::{solve, OrderChoice, Semantics, Solved, SynthError, SynthOptions};
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
    /// Never split the fixpoint's steps by the outputs the system's step determines (same verdict and strategy; for measuring).
    #[arg(long = "no-step-split")]
    pub no_step_split: bool,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

pub fn run(args: SynthArgs) -> miette::Result<()> {
    check_flag_combinations(&args)?;
    let start = Instant::now();
    let spec = diag::load_spec(&args.files[0], args.format.map(Into::into))?;
    let parse_time = start.elapsed();
    let options = synth_options(&args)?;
    if let Some(path) = &args.dump_order {
        // Written before solving, so a run that takes too long still tells its order.
        dump_order(path, &spec, &options.order)?;
    }
    let mut solved = solve::<OxiddManager>(&spec, options, &mend_synth::bdd_options_for(&spec))
        .map_err(|e| solve_error(e, args.order.as_deref()))?;
    eprintln!("RESULT: Specification is {}.", if solved.realizable { "realizable" } else { "unrealizable" });
    let output = strategy_output(&args, &spec, &mut solved)?;
    if !output.is_empty() {
        write_output(args.files.get(1).map(PathBuf::as_path), &output)?;
    }
    if args.timings {
        print_timings(parse_time, &solved);
    }
    Ok(())
}

/// Refuses what Slugs refuses.
fn check_flag_combinations(args: &SynthArgs) -> miette::Result<()> {
    if args.json_output && !args.explicit_strategy {
        return Err(miette::miette!("--jsonOutput needs --explicitStrategy (as in Slugs)"));
    }
    if args.counter_strategy && (args.explicit_strategy || args.json_output) {
        return Err(miette::miette!(
            "--counterStrategy cannot be combined with --explicitStrategy or --jsonOutput (as in Slugs)"
        ));
    }
    Ok(())
}

fn semantics(args: &SynthArgs) -> Semantics {
    if args.robotics {
        Semantics::Robotics
    } else {
        Semantics::Standard
    }
}

fn synth_options(args: &SynthArgs) -> miette::Result<SynthOptions> {
    let order = match &args.order {
        Some(path) => {
            let text = files::read(path)?;
            OrderChoice::Explicit(mend_synth::order::parse_order_file(&text).into_iter().map(|(_, n)| n).collect())
        }
        None if args.declared_order => OrderChoice::Declared,
        None => OrderChoice::Heuristic,
    };
    Ok(SynthOptions {
        semantics: semantics(args),
        cooperative: args.cooperative,
        simple_recovery: args.simple_recovery,
        order,
        deadline: None,
        reorder: args.reorder,
        within_reachable: args.reachable_only,
        whole_step: args.no_step_split,
    })
}

fn dump_order(path: &Path, spec: &Spec, order: &OrderChoice) -> miette::Result<()> {
    let vars = mend_synth::order::variable_order(spec, order).into_diagnostic()?;
    let mut text = String::from("# mend variable order, top BDD level first (primed copies follow each)\n");
    for v in vars {
        text.push_str(spec.vars.name(v));
        text.push('\n');
    }
    files::write_atomically(path, &text)
}

/// An order error names the `--order` file it came from.
fn solve_error(e: SynthError, order_file: Option<&Path>) -> miette::Report {
    let is_order = matches!(e, SynthError::Order(_));
    let report = crate::memory::library_error(e, "synthesizing");
    match order_file {
        Some(p) if is_order => report.wrap_err(p.display().to_string()),
        _ => report,
    }
}

/// The counterstrategy or the strategy the flags ask for (empty: none),
/// and the explanation of an unrealizable spec on stderr.
fn strategy_output(args: &SynthArgs, spec: &Spec, solved: &mut Solved<OxiddManager>) -> miette::Result<String> {
    let mut output = String::new();
    if !solved.realizable && args.counter_strategy {
        let cs = solved.counterstrategy().map_err(|e| memory::library_error(e, "computing the counterstrategy"))?;
        if let Some(cs) = cs {
            output = cs.to_text();
        }
    }
    if !solved.realizable && args.explain {
        let why = solved.enc.explain(spec, semantics(args)).map_err(|e| memory::library_error(e, "explaining"))?;
        if let Some(why) = why {
            eprintln!("{why}");
        }
    }
    if solved.realizable && args.explicit_strategy {
        let strategy = solved.strategy().map_err(|e| memory::library_error(e, "extracting the strategy"))?;
        output = if args.json_output { strategy.to_json() } else { strategy.to_text() };
    }
    Ok(output)
}

/// To the trailing OUTFILE if given (atomically), else to stdout (as
/// Slugs does).
fn write_output(file: Option<&Path>, output: &str) -> miette::Result<()> {
    match file {
        Some(out) => files::write_atomically(out, output)
            .wrap_err_with(|| format!("could not open output file {}", out.display())),
        None => {
            out!("{output}");
            Ok(())
        }
    }
}

fn print_timings(parse_time: Duration, solved: &Solved<OxiddManager>) {
    eprintln!("timings:");
    eprintln!("  {:<16}{:>10.3} ms", "parse", parse_time.as_secs_f64() * 1e3);
    for (name, d) in &solved.timings.phases {
        eprintln!("  {:<16}{:>10.3} ms", name, d.as_secs_f64() * 1e3);
    }
    eprintln!("  {:<16}{:>10}", "outer iterations", solved.solution.outer_iterations);
    eprintln!("  {:<16}{:>10}", "peak BDD nodes", solved.enc.mgr.peak_nodes());
    eprintln!("  {:<16}{:>10}", "env clusters", solved.enc.env.clusters());
    eprintln!("  {:<16}{:>10}", "step cases", solved.solution.step_cases);
    eprintln!("  {:<16}{:>10}", "parallel apply", if solved.enc.mgr.went_parallel() { "yes" } else { "no" });
    let entries = solved.enc.mgr.apply_cache_entries();
    let grown = if entries > solved.enc.mgr.store_size().start_cache_entries { " grown" } else { "" };
    eprintln!("  {:<16}{:>10}{grown}", "apply cache", format!("2^{}", entries.trailing_zeros()));
}
