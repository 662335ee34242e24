//! `mend relax SPEC --triplet T.json`: relax the assumptions an observed
//! step violates (the paper's Formulas 2-4) and write the new spec.

use crate::monitor_cmd::location;
use crate::step_args::{GoalRank, ObservedStep, SkillFinished};
use crate::{diag, files};
use mend_logic::Format;
use mend_recover::{relax, Kind, Monitor, RelaxOptions};
use miette::IntoDiagnostic;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct RelaxArgs {
    /// The spec to relax.
    pub spec: PathBuf,
    #[command(flatten)]
    pub step: ObservedStep,
    #[command(flatten)]
    pub rank: GoalRank,
    #[command(flatten)]
    pub finished: SkillFinished,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Output format (default: from the output's extension, else the input's format).
    #[arg(long, value_enum)]
    pub to: Option<crate::FormatArg>,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

pub fn run(args: RelaxArgs) -> miette::Result<()> {
    if let Some(out) = &args.output {
        files::refuse_overwriting(&[("-o", out)], &[args.spec.as_path(), args.step.triplet.as_path()])?;
    }
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let triplet = args.step.triplet(&spec)?;
    let controllable = args.step.controllable(&spec)?;
    let monitor = Monitor::with_controllable(&spec, controllable.clone());
    let mut violated = Vec::new();
    monitor.check_into(&triplet, args.finished.scope(), &mut violated).into_diagnostic()?;
    let r =
        relax(&spec, &violated, &triplet, &controllable, &RelaxOptions { rank: args.rank.rank }).into_diagnostic()?;
    let to: Format = match (args.to, &args.output) {
        (Some(f), _) => f.into(),
        (None, Some(p)) => Format::from_extension(p).unwrap_or(spec.format),
        (None, None) => spec.format,
    };
    let text = mend_logic::print(&r.spec, to).into_diagnostic()?;
    match &args.output {
        Some(p) => files::write_atomically(p, &text)?,
        None => out!("{text}"),
    }
    if r.relaxed.is_empty() {
        eprintln!("no assumption is violated: only [ENV_INIT] (and the goal order) changed");
    }
    for x in &r.relaxed {
        if let Some(a) = monitor.assumption(x.id) {
            let formula = if x.kind == Kind::Hard { 2 } else { 3 };
            eprintln!("relaxed {} (Formula {formula}): {}", location(a), a.text);
        }
    }
    eprintln!("[ENV_INIT] is now the observed X' (Formula 4)");
    if r.rotation > 0 {
        eprintln!("system goals rotated: goal {} comes first", r.rotation + 1);
    }
    Ok(())
}
