//! `mend monitor SPEC --triplet T.json`: which environment assumptions an
//! observed step violates, and whether it leaves a strategy.

use crate::step_args::{ObservedStep, SkillFinished};
use crate::{diag, files};
use mend_logic::Spec;
use mend_recover::{
    Assumption, AssumptionId, Controllable, ControllableSource, Monitor, Scope, StrategyTracker, Triplet,
};
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct MonitorArgs {
    /// The spec whose environment safety assumptions are monitored.
    pub spec: PathBuf,
    #[command(flatten)]
    pub step: ObservedStep,
    #[command(flatten)]
    pub finished: SkillFinished,
    /// A strategy (Slugs' JSON) to follow: report whether X' leaves it at --node.
    #[arg(long, value_name = "FILE", requires = "node")]
    pub strategy: Option<PathBuf>,
    /// The strategy node the step starts from.
    #[arg(long, requires = "strategy")]
    pub node: Option<usize>,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

/// Where an assumption is written: its section and line (or formula number).
pub fn location(a: &Assumption) -> String {
    match a.line {
        Some(l) => format!("{} line {l}", a.id.section.header()),
        None => format!("{} formula {}", a.id.section.header(), a.id.index + 1),
    }
}

fn describe_controllable(c: &Controllable, spec: &Spec) -> String {
    let how = match c.source {
        ControllableSource::Given => "given",
        ControllableSource::SkillAssumptions => "inferred from the skill assumptions",
        ControllableSource::AllInputs => "all inputs (no skill assumptions)",
    };
    format!("{} controllable inputs ({how})", c.names(&spec.vars).len())
}

fn print_assumptions(monitor: &Monitor, ids: &[AssumptionId]) {
    for id in ids {
        if let Some(a) = monitor.assumption(*id) {
            outln!("  {}: {}", location(a), a.text);
        }
    }
}

pub fn run(args: MonitorArgs) -> miette::Result<()> {
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let triplet = args.step.triplet(&spec)?;
    let monitor = Monitor::with_controllable(&spec, args.step.controllable(&spec)?);
    let mut violated = Vec::new();
    let scope = monitor.check_into(&triplet, args.finished.scope(), &mut violated).into_diagnostic()?;
    outln!("{}", describe_controllable(monitor.controllable(), &spec));
    match scope {
        Scope::Full => outln!("checked: all {} assumptions", monitor.assumptions().len()),
        Scope::HardOnly => outln!(
            "checked: the hard assumptions only (no controllable input changed, so the skill is still running; --skill-finished checks all)"
        ),
    }
    if violated.is_empty() {
        outln!("violated: none");
    } else {
        outln!("violated: {}", violated.len());
        print_assumptions(&monitor, &violated);
    }
    let impossible = monitor.impossible(&triplet.x_next).into_diagnostic()?;
    if !impossible.is_empty() {
        outln!("X' is impossible on its own (it breaks {} state invariants):", impossible.len());
        print_assumptions(&monitor, &impossible);
    }
    if let (Some(path), Some(node)) = (&args.strategy, args.node) {
        follow_strategy(&spec, &triplet, path, node)?;
    }
    Ok(())
}

/// Whether the strategy at `node` has a successor for the observed X'.
fn follow_strategy(spec: &Spec, triplet: &Triplet, path: &Path, node: usize) -> miette::Result<()> {
    let strategy = mend_synth::verify::parse_strategy_json(&files::read(path)?)
        .into_diagnostic()
        .wrap_err_with(|| path.display().to_string())?;
    let tracker = StrategyTracker::new(&spec.vars, &strategy).into_diagnostic()?;
    let x = tracker.inputs(node).into_diagnostic()?;
    let y = tracker.outputs(node).into_diagnostic()?;
    if x != triplet.x || y != triplet.y {
        outln!("note: the triplet's X and Y differ from node {node}'s state");
    }
    match tracker.successor(node, &triplet.x_next).into_diagnostic()? {
        Some(next) => outln!("strategy: node {node} -> node {next}"),
        None => outln!("strategy: X' leaves the strategy (node {node} has no successor for it)"),
    }
    Ok(())
}
