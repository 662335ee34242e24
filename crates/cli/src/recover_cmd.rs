//! `mend recover SPEC --triplet T.json`: one whole recovery of an observed
//! violation (relax, repair if needed, resynthesize).

use crate::repair_cmd::{Bar, Mode, MoveArgs};
use crate::step_args::{GoalRank, ObservedStep};
use crate::{diag, files};
use mend_logic::Format;
use mend_recover::{Recovered, Recovery, RecoveryConfig, RecoveryOutcome};
use miette::{IntoDiagnostic, WrapErr};
use std::path::PathBuf;
use std::time::Duration;

#[derive(clap::Args)]
pub struct RecoverArgs {
    /// The spec the robot was running.
    pub spec: PathBuf,
    #[command(flatten)]
    pub step: ObservedStep,
    #[command(flatten)]
    pub rank: GoalRank,
    #[command(flatten)]
    pub moves: MoveArgs,
    /// Write the recovered spec here (structuredslugsplus).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the new strategy here (Slugs' JSON).
    #[arg(long = "strategy-out", value_name = "FILE")]
    pub strategy_out: Option<PathBuf>,
    /// Print the wall time of every stage.
    #[arg(long)]
    pub timings: bool,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

/// A stage's wall time as the recovery tables print it.
pub fn ms(d: Duration) -> String {
    format!("{:.1} ms", d.as_secs_f64() * 1e3)
}

/// Exits with code 2 when the violation is unrecoverable.
pub fn run(args: RecoverArgs) -> miette::Result<()> {
    let mut outputs: Vec<(&str, &std::path::Path)> = Vec::new();
    outputs.extend(args.output.as_deref().map(|p| ("-o", p)));
    outputs.extend(args.strategy_out.as_deref().map(|p| ("--strategy-out", p)));
    files::refuse_overwriting(&outputs, &[args.spec.as_path(), args.step.triplet.as_path()])?;
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let triplet = args.step.triplet(&spec)?;
    let controllable = args.step.given_controllable(&spec)?;
    let (mut feasible, moves) = args.moves.load(&spec)?;
    let mut config = RecoveryConfig { controllable, ..Default::default() };
    let cooperative = args.moves.mode == Mode::Cooperative;
    config.repair.moves = moves;
    config.repair.cooperative = cooperative;
    config.synth.cooperative = cooperative;
    let recovery = Recovery::new(config);
    let mut bar = Bar::new();
    let result = recovery.recover(&spec, &triplet, args.rank.rank, None, feasible.as_mut(), &mut bar);
    bar.finish();
    let out = result
        .map_err(|e| crate::memory::library_error(e, "recovering"))
        .wrap_err_with(|| args.spec.display().to_string())?;
    print_summary(&out, args.timings);
    let (Some(next), Some(strategy)) = (&out.spec, &out.strategy) else {
        std::process::exit(2);
    };
    if let Some(path) = &args.output {
        let text = mend_logic::print(next, Format::StructuredSlugsPlus).into_diagnostic()?;
        files::write_atomically(path, &text)?;
    }
    if let Some(path) = &args.strategy_out {
        files::write_atomically(path, &strategy.to_json())?;
    }
    Ok(())
}

fn print_summary(out: &Recovered, timings: bool) {
    for v in &out.violated_text {
        outln!("violated: {v}");
    }
    let t = &out.timings;
    outln!("relaxed in {} ({} assumption(s))", ms(t.relax), out.relaxation.relaxed.len());
    match &out.outcome {
        RecoveryOutcome::Relaxed => outln!("realizable after relaxation: no repair needed"),
        RecoveryOutcome::Repaired { skills, .. } => {
            outln!("repaired in {}:", ms(t.repair));
            for s in skills {
                outln!("  new skill {}: {}", s.name, s.path().join("; "));
            }
        }
        RecoveryOutcome::Unrecoverable { reason, .. } => {
            outln!("unrecoverable: {reason}");
        }
    }
    if out.spec.is_some() {
        outln!("resynthesized in {}", ms(t.resynthesis));
    }
    if timings {
        outln!(
            "timings: monitor {}, relax {}, realizability {}, repair {}, resynthesis {}, verify {}, total {}",
            ms(t.monitor),
            ms(t.relax),
            ms(t.realizability),
            ms(t.repair),
            ms(t.resynthesis),
            ms(t.verify),
            ms(t.total())
        );
    }
}
