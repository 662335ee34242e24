//! `mend repair SPEC`: new skills that make an unrealizable spec realizable.

use crate::{diag, files};
use mend_recover::repair::{
    repair, AcceptAll, Feasibility, NewSkill, Progress, ProgressEvent, RepairOptions, RepairOutcome, Step,
};
use miette::{IntoDiagnostic, WrapErr};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct RepairArgs {
    pub spec: PathBuf,
    /// Physically feasible moves, one per line as `object: from -> to`
    /// (e.g. `base: x2 -> x4`); a new skill step using any other move is
    /// rejected and repair runs again without it.
    #[arg(long = "feasible-transitions", value_name = "FILE")]
    pub feasible_transitions: Option<PathBuf>,
    /// Write the spec with the new skills added here (structuredslugsplus).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print the new skills as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Seed of the first repair attempt.
    #[arg(long, default_value_t = 42)]
    pub seed: u64,
    /// Independent repair attempts (the smallest answer wins).
    #[arg(long, default_value_t = 8)]
    pub attempts: usize,
    /// Skill type to repair with first (e.g. `mobile`, `manipulation`).
    #[arg(long = "prefer-type")]
    pub prefer_type: Option<String>,
    /// Input format (default: from the file extension).
    #[arg(long, value_enum)]
    pub format: Option<crate::FormatArg>,
}

/// Accepts a step when each of its moves is listed.
struct Listed(BTreeSet<String>);

impl Feasibility for Listed {
    fn feasible(&mut self, _: &NewSkill, step: &Step) -> bool {
        step.description.split(", ").all(|m| self.0.contains(&normalize(m)))
    }
}

/// What `--feasible-transitions FILE` allows: the moves the file lists, or
/// every move without one.
pub(crate) fn feasibility(file: Option<&Path>) -> miette::Result<Box<dyn Feasibility>> {
    Ok(match file {
        Some(path) => Box::new(Listed(parse_moves(&files::read(path)?))),
        None => Box::new(AcceptAll),
    })
}

/// A feasible-transitions file: one move per line, `#` comments.
fn parse_moves(text: &str) -> BTreeSet<String> {
    text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).map(normalize).collect()
}

fn normalize(line: &str) -> String {
    line.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A spinner that appears only once a repair has run for a second.
pub(crate) struct Bar {
    start: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl Bar {
    pub(crate) fn new() -> Self {
        Bar { start: Instant::now(), bar: None }
    }

    pub(crate) fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Progress for Bar {
    fn event(&mut self, e: &ProgressEvent) {
        if self.bar.is_none() && self.start.elapsed() > Duration::from_secs(1) {
            let b = indicatif::ProgressBar::new_spinner();
            b.enable_steady_tick(Duration::from_millis(120));
            self.bar = Some(b);
        }
        let Some(b) = &self.bar else { return };
        let msg = match e {
            ProgressEvent::Attempt { round, attempt, of } => {
                format!("repair round {round}: attempt {}/{of}", attempt + 1)
            }
            ProgressEvent::Modification { attempt, count } => {
                format!("attempt {}: {count} modification(s)", attempt + 1)
            }
            ProgressEvent::Minimizing { attempt } => format!("attempt {}: minimizing", attempt + 1),
            ProgressEvent::Feasibility { round, rejected } => {
                format!("round {round}: {rejected} infeasible transition(s)")
            }
            ProgressEvent::ShortestPaths { max_len } => format!("trying one-skill paths of up to {max_len} steps"),
            ProgressEvent::Verifying => "resynthesizing the repaired spec".to_string(),
        };
        b.set_message(msg);
    }
}

pub fn run(args: RepairArgs) -> miette::Result<()> {
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let opts = RepairOptions {
        seed: args.seed,
        attempts: args.attempts,
        prefer_type: args.prefer_type.clone(),
        ..Default::default()
    };
    let mut feasible = feasibility(args.feasible_transitions.as_deref())?;
    let mut bar = Bar::new();
    let outcome = repair(&spec, &opts, feasible.as_mut(), &mut bar);
    bar.finish();
    let outcome = outcome
        .map_err(|e| crate::memory::library_error(e, "repairing"))
        .wrap_err_with(|| args.spec.display().to_string())?;
    match outcome {
        RepairOutcome::Repaired { skills, spec: repaired, stats } => {
            if args.json {
                let text = serde_json::to_string_pretty(&skills).into_diagnostic()?;
                println!("{text}");
            } else if skills.is_empty() {
                println!("the spec is realizable already: no new skill needed");
            } else {
                for s in &skills {
                    println!("{} ({} {}, derived from {})", s.name, s.skill_type, s.primitive, s.derived_from);
                    for step in s.path() {
                        println!("  {step}");
                    }
                }
            }
            eprintln!(
                "RESULT: repaired with {} new skill(s) in {:.3} s ({} attempts, {} modifications, {} realizability checks)",
                skills.len(),
                stats.elapsed.as_secs_f64(),
                stats.attempts,
                stats.modifications,
                stats.realizability_checks
            );
            if let Some(out) = &args.output {
                let text = mend_logic::print(&repaired, mend_logic::Format::StructuredSlugsPlus).into_diagnostic()?;
                files::write_atomically(out, &text)?;
            }
            Ok(())
        }
        RepairOutcome::Unrecoverable { reason, .. } => {
            eprintln!("RESULT: unrecoverable: {reason}");
            std::process::exit(2);
        }
    }
}
