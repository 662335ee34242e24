//! `mend replay LOG`: print the timeline of a logged run, and rebuild its
//! HTML report.

use clap::Args;
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct ReplayArgs {
    /// The event log (`*.jsonl`) of a run.
    pub log: PathBuf,
    /// The scenario (`*.toml` or env_repair `files.json`) the report draws
    /// (default: the scenario file recorded in the log, relative to the
    /// working folder, else to the log's folder).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Write the HTML report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Also list every observed step and pose sample.
    #[arg(long)]
    pub verbose: bool,
}

/// The recorded scenario file, as written or relative to the log's folder.
fn recorded_scenario(log: &Path, events: &[mend_run::Event]) -> Option<PathBuf> {
    let file = events.iter().find_map(|e| match &e.kind {
        mend_run::EventKind::RunStarted { scenario_file, .. } => scenario_file.clone(),
        _ => None,
    })?;
    let as_given = PathBuf::from(&file);
    if as_given.is_absolute() || as_given.exists() {
        return Some(as_given);
    }
    let beside = log.parent().map(|d| d.join(&file)).filter(|p| p.exists());
    Some(beside.unwrap_or(as_given))
}

pub fn run(args: ReplayArgs) -> miette::Result<()> {
    let contents = mend_run::read_log(&args.log).into_diagnostic()?;
    if let Some(bad) = &contents.damaged {
        eprintln!(
            "warning: {}:{}: not an event ({}); the events from there on are left out",
            args.log.display(),
            bad.line,
            bad.message
        );
    }
    if contents.events.is_empty() {
        return Err(miette::miette!("{}: the log holds no events", args.log.display()));
    }
    if let Some(t) = &contents.truncated {
        // A crash mid-write leaves this; everything before it is intact.
        eprintln!(
            "warning: {}:{}: the last line is incomplete (the run was cut off while writing it); ignored",
            args.log.display(),
            t.line
        );
    }
    let options = mend_run::TimelineOptions { steps: args.verbose, poses: args.verbose };
    out!("{}", mend_run::format_timeline_with(&contents.events, options));
    let Some(out) = args.report else { return Ok(()) };
    let scenario_path = match args.scenario {
        Some(p) => p,
        None => recorded_scenario(&args.log, &contents.events).ok_or_else(|| {
            miette::miette!(
                "{}: the log names no scenario file; give one with --scenario to write the report",
                args.log.display()
            )
        })?,
    };
    let scenario = crate::diag::load_scenario(&scenario_path, None)
        .wrap_err_with(|| format!("cannot load the scenario {}", scenario_path.display()))?;
    let html = mend_run::render_report(&scenario, &contents.events);
    mend_run::write_atomically(&out, &html).into_diagnostic().wrap_err("cannot write the report")?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
