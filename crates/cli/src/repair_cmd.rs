//! `mend repair SPEC`: new skills that make an unrealizable spec realizable.

use crate::{diag, files};
use mend_recover::repair::{
    repair, AllowedMoves, Feasibility, NewSkill, Progress, ProgressEvent, RepairOptions, RepairOutcome, Step,
};
use mend_run::feasible::{geometrically_possible, scenario_moves};
use miette::{IntoDiagnostic, WrapErr};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct RepairArgs {
    pub spec: PathBuf,
    #[command(flatten)]
    pub moves: MoveArgs,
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

/// What realizable means for a repair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Cooperatively realizable (Slugs' `--cooperativeGR1Strategy`), as a
    /// run resynthesizes.
    Cooperative,
    /// Realizable in the standard GR(1) sense.
    Standard,
}

/// Where new skills may go, shared by `mend repair` and `mend recover`.
#[derive(clap::Args)]
pub struct MoveArgs {
    /// Physically feasible moves, one per line as `object: from -> to`
    /// (e.g. `base: x2 -> x4`): new skills are searched over these moves,
    /// and a step using any other move is rejected. Every object, place
    /// and input must be the spec's; a line that is not a move is an error.
    #[arg(long = "feasible-transitions", value_name = "FILE")]
    pub feasible_transitions: Option<PathBuf>,
    /// The scenario the spec was compiled from: new skills move the base
    /// only between touching regions and pick and place only at tables
    /// reachable from where the base stands.
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Realizability the repaired spec must have.
    #[arg(long, value_enum, default_value = "cooperative")]
    pub mode: Mode,
}

impl MoveArgs {
    /// The feasibility hook and the allowed moves these arguments give
    /// (with neither file: every move, no explicit moves); a listed move
    /// must name `spec`'s inputs.
    pub(crate) fn load(&self, spec: &mend_logic::Spec) -> miette::Result<(Box<dyn Feasibility>, Option<AllowedMoves>)> {
        let listed = match &self.feasible_transitions {
            Some(path) => {
                let text = files::read(path)?;
                let moves = AllowedMoves::parse_for(&text, spec).map_err(|e| {
                    let file = path.display().to_string();
                    diag::source_error(&file, &text, e.line, e.column, e.offset, e.len, &e.message)
                })?;
                Some((Listed(parse_moves(&text)), moves))
            }
            None => None,
        };
        let scenario = match &self.scenario {
            Some(path) => Some(diag::load_scenario(path, None)?),
            None => None,
        };
        let mut moves: Option<AllowedMoves> = None;
        if let Some((_, m)) = &listed {
            moves.get_or_insert_with(AllowedMoves::default).moves.extend(m.moves.iter().cloned());
        }
        if let Some(s) = &scenario {
            moves.get_or_insert_with(AllowedMoves::default).moves.extend(scenario_moves(s).moves);
        }
        let hook = Hook { listed: listed.map(|(l, _)| l), scenario };
        Ok((Box::new(hook), moves))
    }
}

/// Accepts a step when each of its moves is listed.
struct Listed(BTreeSet<String>);

impl Feasibility for Listed {
    fn feasible(&mut self, _: &NewSkill, step: &Step) -> bool {
        step.description.split(", ").all(|m| self.0.contains(&normalize(m)))
    }
}

/// Accepts a step the list (if any) has and the scenario (if any) allows.
struct Hook {
    listed: Option<Listed>,
    scenario: Option<mend_world::Scenario>,
}

impl Feasibility for Hook {
    fn feasible(&mut self, skill: &NewSkill, step: &Step) -> bool {
        let listed = self.listed.as_mut().is_none_or(|l| l.feasible(skill, step));
        listed && self.scenario.as_ref().is_none_or(|s| geometrically_possible(s, step))
    }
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
            ProgressEvent::Detours => "searching detours over the allowed moves".to_string(),
            ProgressEvent::Verifying => "resynthesizing the repaired spec".to_string(),
        };
        b.set_message(msg);
    }
}

pub fn run(args: RepairArgs) -> miette::Result<()> {
    if let Some(out) = &args.output {
        files::refuse_overwriting(&[("-o", out)], &[args.spec.as_path()])?;
    }
    let spec = diag::load_spec(&args.spec, args.format.map(Into::into))?;
    let (mut feasible, moves) = args.moves.load(&spec)?;
    let opts = RepairOptions {
        seed: args.seed,
        attempts: args.attempts,
        prefer_type: args.prefer_type.clone(),
        moves,
        cooperative: args.moves.mode == Mode::Cooperative,
        ..Default::default()
    };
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
                outln!("{text}");
            } else if skills.is_empty() {
                outln!("the spec is realizable already: no new skill needed");
            } else {
                for s in &skills {
                    outln!("{} ({} {}, derived from {})", s.name, s.skill_type, s.primitive, s.derived_from);
                    for step in s.path() {
                        outln!("  {step}");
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
