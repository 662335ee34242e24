//! The `mend` command line.

/// `print!` that ends the command quietly when stdout is closed (the
/// reader went away: `mend check big.structuredslugs | head`) instead of
/// panicking. `mend run` prints its timeline with [`run_cmd`]'s own
/// writer, which goes on running.
macro_rules! out {
    ($($arg:tt)*) => { $crate::stdout::write(format_args!($($arg)*)) };
}

/// [`out!`] with a newline.
macro_rules! outln {
    () => { out!("\n") };
    ($($arg:tt)*) => { $crate::stdout::write(format_args!("{}\n", format_args!($($arg)*))) };
}

mod bench_cmd;
mod bench_monitor;
mod bench_recovery;
mod bench_scale;
mod child;
mod diag;
mod files;
mod memory;
mod monitor_cmd;
mod numbers;
mod recover_cmd;
mod relax_cmd;
mod repair_cmd;
mod replay_cmd;
mod run_cmd;
mod stdout;
mod step_args;
mod synth_cmd;
mod verify_cmd;
mod world_cmd;

use clap::{Parser, Subcommand, ValueEnum};
use mend_logic::Format;
use miette::IntoDiagnostic;
use std::path::PathBuf;

/// Exit code of a command line mend cannot parse (sysexits' EX_USAGE):
/// apart from 2, which `mend run` uses for "unrecoverable", so a script
/// can tell the two apart.
const USAGE_EXIT: i32 = 64;

#[derive(Parser)]
#[command(
    name = "mend",
    version,
    about = "Keep a robot's GR(1) controller correct when the world breaks its assumptions",
    after_help = "Exit codes: 0 done (for `mend synth`, realizable or not); 1 an error (a bad file, an \
                  internal failure); 2 `mend run`: unrecoverable; 3 `mend run`: stalled (nothing changed and no goal \
                  was met for longer than the slowest skill takes); 64 a command line mend cannot parse."
)]
struct Cli {
    /// The most memory a BDD store may take, e.g. `2G` or `512M` (powers of
    /// 1024); the tightest of this, `ulimit -v`, the cgroup's limit and half
    /// the available memory applies.
    #[arg(long = "max-memory", global = true, value_name = "SIZE")]
    max_memory: Option<mend_bdd::MemorySize>,
    /// Threads a BDD store's operations may use once its BDDs are big (from
    /// 2^16 nodes; below, one thread is faster). Default: the cores this
    /// process may use, at most 4. The results are the same for any count.
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    threads: Option<u32>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum FormatArg {
    Slugsin,
    Structuredslugs,
    Structuredslugsplus,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Slugsin => Format::Slugsin,
            FormatArg::Structuredslugs => Format::StructuredSlugs,
            FormatArg::Structuredslugsplus => Format::StructuredSlugsPlus,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Parse a spec and print a summary: variables and formulas per section.
    Check {
        file: PathBuf,
        /// Input format (default: from the file extension).
        #[arg(long, value_enum)]
        format: Option<FormatArg>,
    },
    /// Convert a spec between slugsin, structuredslugs and structuredslugsplus.
    Convert {
        file: PathBuf,
        /// Output format.
        #[arg(long, value_enum)]
        to: FormatArg,
        /// Input format (default: from the file extension).
        #[arg(long, value_enum)]
        format: Option<FormatArg>,
        /// Output file (default: standard output).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Synthesize a strategy, with Slugs' flags (`mend synth SPEC [flags] [OUTFILE]`).
    Synth(synth_cmd::SynthArgs),
    /// Check that a strategy (Slugs' JSON) wins a spec, independently of the solver.
    Verify(verify_cmd::VerifyArgs),
    /// Solve every spec in folders or files and print a table; `bench monitor`, `bench recovery`: time those stages; `bench scale`: grow generated workspaces.
    Bench(bench_cmd::BenchArgs),
    /// Check an observed step (X, Y, X') against the environment safety assumptions.
    Monitor(monitor_cmd::MonitorArgs),
    /// Relax the assumptions an observed step violates (Formulas 2-4) and write the new spec.
    Relax(relax_cmd::RelaxArgs),
    /// Find new skills that make an unrealizable spec realizable, and write the spec with them.
    Repair(repair_cmd::RepairArgs),
    /// Recover from an observed violation: relax, repair if needed, resynthesize.
    Recover(recover_cmd::RecoverArgs),
    /// Generate the spec of a scenario (`*.toml`) or an env_repair `files.json`.
    Compile(world_cmd::CompileArgs),
    /// Map object poses to the input state (inverse grounding).
    Ground(world_cmd::GroundArgs),
    /// Write a generated grid workspace as a scenario (for scale tests; `mend bench scale` grows them).
    Gen(world_cmd::GenArgs),
    /// Print the timeline of a logged run (`--report OUT.html`: rebuild its report).
    Replay(replay_cmd::ReplayArgs),
    /// Run a scenario on the simulator: execute, monitor, recover, resume (exit 2: unrecoverable, 3: stalled).
    Run(run_cmd::RunArgs),
}

fn main() -> miette::Result<()> {
    // Unwrapped messages keep `file:line:column: message` on one line for
    // editors and scripts.
    miette::set_hook(Box::new(|_| Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())))?;
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout with exit 0, as clap does.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let _ = e.print();
            std::process::exit(USAGE_EXIT);
        }
    };
    mend_bdd::set_process_memory_limit(cli.max_memory);
    mend_bdd::set_process_threads(cli.threads);
    dispatch(cli).map_err(diag::without_repeated_causes)
}

fn dispatch(cli: Cli) -> miette::Result<()> {
    match cli.command {
        Command::Check { file, format } => {
            let spec = diag::load_spec(&file, format.map(Into::into))?;
            out!("{}", spec.summary());
            Ok(())
        }
        Command::Synth(args) => synth_cmd::run(args),
        Command::Bench(args) => bench_cmd::run(args),
        Command::Monitor(args) => monitor_cmd::run(args),
        Command::Relax(args) => relax_cmd::run(args),
        Command::Repair(args) => repair_cmd::run(args),
        Command::Recover(args) => recover_cmd::run(args),
        Command::Compile(args) => world_cmd::compile(args),
        Command::Ground(args) => world_cmd::ground(args),
        Command::Gen(args) => world_cmd::generate(args),
        Command::Replay(args) => replay_cmd::run(args),
        Command::Run(args) => {
            let code = run_cmd::run(args)?;
            if code != 0 {
                std::process::exit(code);
            }
            Ok(())
        }
        Command::Verify(args) => verify_cmd::run(args),
        Command::Convert { file, to, format, output } => {
            if let Some(out) = &output {
                files::refuse_overwriting(&[("-o", out)], &[file.as_path()])?;
            }
            let spec = diag::load_spec(&file, format.map(Into::into))?;
            let text = mend_logic::print(&spec, to.into()).into_diagnostic()?;
            match output {
                Some(path) => files::write_atomically(&path, &text),
                None => {
                    out!("{text}");
                    Ok(())
                }
            }
        }
    }
}
