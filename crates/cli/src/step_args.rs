//! The arguments `mend monitor`, `mend relax` and `mend recover` share to
//! describe an observed step, declared once so they mean (and say) the same
//! in every command.

use crate::files;
use mend_logic::Spec;
use mend_recover::{Controllable, Scope, Triplet};
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

/// The observed step and who controls which input.
#[derive(clap::Args)]
pub struct ObservedStep {
    /// The observed step: {"x": ..., "y": ..., "x_next": ...}, each an object of values or a list of true names.
    #[arg(long, value_name = "FILE")]
    pub triplet: PathBuf,
    /// The controllable inputs: a JSON list of names or env_repair's controllable_inputs.json
    /// (default: the inputs the skill assumptions mention).
    #[arg(long, value_name = "FILE")]
    pub controllable: Option<PathBuf>,
}

/// The strategy node's rank at the violation.
#[derive(clap::Args)]
pub struct GoalRank {
    /// Rank of the strategy node at the violation: the system goal it pursued comes first in the new spec.
    #[arg(long)]
    pub rank: Option<usize>,
}

/// Whether the step ends a skill.
#[derive(clap::Args)]
pub struct SkillFinished {
    /// The step ends a finished skill: the skill assumptions count even if no controllable input changed.
    #[arg(long)]
    pub skill_finished: bool,
}

impl SkillFinished {
    /// The scope to check the step in; `None` lets the monitor decide from
    /// whether a controllable input changed.
    pub fn scope(&self) -> Option<Scope> {
        self.skill_finished.then_some(Scope::Full)
    }
}

impl ObservedStep {
    /// The triplet, read against the spec's variables.
    pub fn triplet(&self, spec: &Spec) -> miette::Result<Triplet> {
        parse_in(&self.triplet, |text| Triplet::from_json(&spec.vars, text))
    }

    /// The controllable inputs given with `--controllable`, if any.
    pub fn given_controllable(&self, spec: &Spec) -> miette::Result<Option<Controllable>> {
        let Some(path) = &self.controllable else { return Ok(None) };
        parse_in(path, |text| Controllable::from_json(&spec.vars, text)).map(Some)
    }

    /// The controllable inputs: given, else inferred from the skill assumptions.
    pub fn controllable(&self, spec: &Spec) -> miette::Result<Controllable> {
        Ok(self.given_controllable(spec)?.unwrap_or_else(|| Controllable::infer(spec)))
    }
}

/// Reads `path` and parses it, naming the file when either fails.
fn parse_in<T, E>(path: &Path, parse: impl FnOnce(&str) -> Result<T, E>) -> miette::Result<T>
where
    E: std::error::Error + Send + Sync + 'static,
{
    let text = files::read(path)?;
    parse(&text).into_diagnostic().wrap_err_with(|| path.display().to_string())
}
