//! `mend verify SPEC STRATEGY.json`: check that a strategy wins a spec,
//! independently of the solver's fixpoint code.

use crate::{diag, files};
use mend_synth::verify::{parse_strategy_json, verify, InitialNodes, VerifyOptions};
use mend_synth::Semantics;
use miette::{IntoDiagnostic, WrapErr};
use std::path::PathBuf;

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

/// Exit 0 when the strategy wins, 1 with the reason when not.
pub fn run(args: VerifyArgs) -> miette::Result<()> {
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let strategy = parse_strategy_json(&files::read(&args.strategy)?)
        .into_diagnostic()
        .wrap_err_with(|| args.strategy.display().to_string())?;
    let opts = VerifyOptions {
        semantics: if args.robotics { Semantics::Robotics } else { Semantics::Standard },
        cooperative: args.cooperative,
        initial: InitialNodes::Inferred,
    };
    let report = verify(&spec, &strategy, &opts).into_diagnostic().wrap_err("strategy rejected")?;
    outln!("strategy wins: {report}");
    Ok(())
}
