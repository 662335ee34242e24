//! One recovery from an assumption violation (lines 11-18 of the paper's
//! Algorithm 1): monitor (unless the violated set is given), relax,
//! check realizability, repair if needed, add the new skills, resynthesize
//! and check the strategy. This is what the run loop calls on every
//! violation, so it takes the current spec and the observed step and hands
//! back the next spec and strategy, with each stage's wall time.

use crate::monitor::{AssumptionId, Monitor, MonitorError};
use crate::relax::{relax, RelaxError, RelaxOptions, Relaxation};
use crate::repair::{
    repair, Feasibility, NewSkill, Progress, RepairError, RepairOptions, RepairOutcome, RepairStats, SkillContext,
    Unrecoverable,
};
use crate::triplet::{Controllable, Triplet};
use mend_logic::{Spec, VarKind};
use mend_synth::{Strategy, SynthError, SynthOptions};
use std::time::{Duration, Instant};

/// Why a recovery stopped without an answer (an unrecoverable spec is an
/// answer: [`RecoveryOutcome::Unrecoverable`]).
#[derive(Debug, thiserror::Error)]
pub enum RecoveryError {
    /// The monitor could not check the step.
    #[error(transparent)]
    Monitor(#[from] MonitorError),
    /// The violated assumptions could not be relaxed.
    #[error(transparent)]
    Relax(#[from] RelaxError),
    /// Repair could not run.
    #[error(transparent)]
    Repair(#[from] RepairError),
    /// A synthesis (realizability check or resynthesis) failed.
    #[error(transparent)]
    Synth(#[from] SynthError),
    /// The new strategy fails `mend_synth::verify`.
    #[error("the strategy of the recovered spec fails the independent check: {0}")]
    Verify(String),
    /// The monitor found no violated assumption.
    #[error("the observed step violates no environment safety assumption: nothing to recover from")]
    NoViolation,
    /// The resynthesis disagrees with the stage (named) that found the
    /// spec realizable: a bug in mend.
    #[error("the recovered spec is unrealizable although {0} said it is realizable")]
    Inconsistent(&'static str),
}

/// Everything a recovery is configured with; one per run.
#[derive(Clone, Debug)]
pub struct RecoveryConfig {
    /// Synthesis settings for the realizability check and the
    /// resynthesis (cooperative, as env_repair runs Slugs, by default).
    pub synth: SynthOptions,
    /// The controllable inputs (Formula 3 and the monitor's scope);
    /// `None`: inferred from the skill assumptions.
    pub controllable: Option<Controllable>,
    /// Repair settings (its own check of the answer is turned off: the
    /// resynthesis checks it).
    pub repair: RepairOptions,
    /// Run `mend_synth::verify` on the new strategy (cooperative checks
    /// when the semantics is cooperative).
    pub verify: bool,
    /// Repair first with the skill type whose symbols share a location
    /// with an uncontrollable input the step changed (env_repair repairs
    /// with manipulation skills when an uncontrollable manipulation object
    /// moved), unless `repair.prefer_type` is set.
    pub prefer_type_from_step: bool,
    /// BDD settings of the realizability check and the resynthesis (one
    /// synthesis each); `None`: [`one_shot_bdd_options`].
    pub bdd: Option<mend_bdd::BddOptions>,
}

impl Default for RecoveryConfig {
    fn default() -> Self {
        RecoveryConfig {
            synth: SynthOptions { cooperative: true, ..Default::default() },
            controllable: None,
            repair: RepairOptions::default(),
            verify: true,
            prefer_type_from_step: true,
            bdd: None,
        }
    }
}

/// Wall time of each stage (zero for stages that did not run).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RecoveryTimings {
    /// Compiling the monitor and checking the step.
    pub monitor: Duration,
    /// Relaxing the violated assumptions.
    pub relax: Duration,
    /// Deciding the relaxed spec (repair's first check when repair decides).
    pub realizability: Duration,
    /// Repair, without its first check.
    pub repair: Duration,
    /// Synthesizing the strategy of the spec to run next.
    pub resynthesis: Duration,
    /// Checking that strategy.
    pub verify: Duration,
}

impl RecoveryTimings {
    /// The sum of the stages.
    pub fn total(&self) -> Duration {
        self.monitor + self.relax + self.realizability + self.repair + self.resynthesis + self.verify
    }
}

/// What a recovery did to the spec.
#[derive(Clone, Debug)]
pub enum RecoveryOutcome {
    /// Relaxation alone kept the spec realizable.
    Relaxed,
    /// New skills were added.
    Repaired {
        /// The new skills.
        skills: Vec<NewSkill>,
        /// What repair did.
        stats: RepairStats,
    },
    /// No skill can help; the run must stop and tell the user why.
    Unrecoverable {
        /// Why.
        reason: Unrecoverable,
        /// What repair tried.
        stats: RepairStats,
    },
}

/// The result of one recovery.
#[derive(Debug)]
pub struct Recovered {
    /// What was done to the spec.
    pub outcome: RecoveryOutcome,
    /// The violated set I.
    pub violated: Vec<AssumptionId>,
    /// Each violated assumption's text, in the order of `violated`.
    pub violated_text: Vec<String>,
    /// The relaxation of I.
    pub relaxation: Relaxation,
    /// The spec to run next (`None` when unrecoverable).
    pub spec: Option<Spec>,
    /// Its strategy (`None` when unrecoverable).
    pub strategy: Option<Strategy>,
    /// Wall time of each stage.
    pub timings: RecoveryTimings,
}

impl Recovered {
    /// Whether there is a spec to run next.
    pub fn is_recovered(&self) -> bool {
        !matches!(self.outcome, RecoveryOutcome::Unrecoverable { .. })
    }
}

/// The recovery pipeline with one configuration.
#[derive(Clone, Debug, Default)]
pub struct Recovery {
    /// The configuration every recovery uses.
    pub config: RecoveryConfig,
}

impl Recovery {
    /// The pipeline with `config`.
    pub fn new(config: RecoveryConfig) -> Self {
        Recovery { config }
    }

    /// Recovers from the step `triplet` observed while running `spec`'s
    /// strategy at a node of rank `rank` (the goal pursued; `None` keeps
    /// the goal order). `violated: None` runs the monitor.
    pub fn recover(
        &self,
        spec: &Spec,
        triplet: &Triplet,
        rank: Option<usize>,
        violated: Option<&[AssumptionId]>,
        feasibility: &mut dyn Feasibility,
        progress: &mut dyn Progress,
    ) -> Result<Recovered, RecoveryError> {
        let mut timings = RecoveryTimings::default();
        let ctrl = self.config.controllable.clone().unwrap_or_else(|| Controllable::infer(spec));
        let (violated, violated_text) = self.violated_set(spec, triplet, violated, &ctrl, &mut timings)?;

        let t = Instant::now();
        let relaxation = relax(spec, &violated, triplet, &ctrl, &RelaxOptions { rank })?;
        timings.relax = t.elapsed();

        let repaired = self.repair_if_needed(&relaxation.spec, triplet, &ctrl, feasibility, progress, &mut timings)?;
        let (outcome, next) = match repaired {
            None => (RecoveryOutcome::Relaxed, relaxation.spec.clone()),
            Some(RepairOutcome::Repaired { skills, spec, .. }) if skills.is_empty() => {
                (RecoveryOutcome::Relaxed, *spec)
            }
            Some(RepairOutcome::Repaired { skills, spec, stats }) => {
                (RecoveryOutcome::Repaired { skills, stats }, *spec)
            }
            Some(RepairOutcome::Unrecoverable { reason, stats }) => {
                return Ok(Recovered {
                    outcome: RecoveryOutcome::Unrecoverable { reason, stats },
                    violated,
                    violated_text,
                    relaxation,
                    spec: None,
                    strategy: None,
                    timings,
                });
            }
        };

        let strategy = self.resynthesize_and_verify(&next, &outcome, &mut timings)?;
        Ok(Recovered {
            outcome,
            violated,
            violated_text,
            relaxation,
            spec: Some(next),
            strategy: Some(strategy),
            timings,
        })
    }

    /// The violated set I (given, or the monitor's) with each assumption's
    /// text; an empty set is an error, there is nothing to recover from.
    fn violated_set(
        &self,
        spec: &Spec,
        triplet: &Triplet,
        given: Option<&[AssumptionId]>,
        ctrl: &Controllable,
        timings: &mut RecoveryTimings,
    ) -> Result<(Vec<AssumptionId>, Vec<String>), RecoveryError> {
        let t = Instant::now();
        let monitor = Monitor::with_controllable(spec, ctrl.clone());
        let violated = match given {
            Some(v) => v.to_vec(),
            None => monitor.check(triplet)?,
        };
        timings.monitor = t.elapsed();
        if violated.is_empty() {
            return Err(RecoveryError::NoViolation);
        }
        let text =
            violated.iter().map(|id| monitor.assumption(*id).map_or_else(String::new, |a| a.text.clone())).collect();
        Ok((violated, text))
    }

    /// Decides the relaxed spec and repairs it when it is unrealizable:
    /// `None` when it needs no repair.
    fn repair_if_needed(
        &self,
        relaxed: &Spec,
        triplet: &Triplet,
        ctrl: &Controllable,
        feasibility: &mut dyn Feasibility,
        progress: &mut dyn Progress,
        timings: &mut RecoveryTimings,
    ) -> Result<Option<RepairOutcome>, RecoveryError> {
        let mut opts = self.config.repair.clone();
        // The resynthesis checks the repaired spec.
        opts.verify = false;
        // Repair answers "realizable already" with the check this one
        // would make (cooperative, standard semantics), on the manager it
        // then repairs with: one encoding instead of two.
        let synth = &self.config.synth;
        // The repaired spec is resynthesized in the same mode.
        opts.cooperative = synth.cooperative;
        let ask_repair = synth.cooperative && synth.semantics == mend_synth::Semantics::Standard;
        let t = Instant::now();
        let realizable = if ask_repair { None } else { Some(self.solve(relaxed)?.realizable) };
        timings.realizability = t.elapsed();
        if realizable == Some(true) {
            return Ok(None);
        }
        let t = Instant::now();
        let mut attempt = || -> Result<RepairOutcome, RepairError> {
            if opts.prefer_type.is_none() && self.config.prefer_type_from_step {
                opts.prefer_type = preferred_type(relaxed, &opts, triplet, ctrl)?;
            }
            repair(relaxed, &opts, feasibility, progress)
        };
        match (attempt(), realizable) {
            (Ok(out), _) => {
                timings.repair = t.elapsed();
                if let (None, RepairOutcome::Repaired { stats, .. } | RepairOutcome::Unrecoverable { stats, .. }) =
                    (realizable, &out)
                {
                    // Repair's first check was the realizability check.
                    timings.realizability = stats.first_check;
                    timings.repair = timings.repair.saturating_sub(stats.first_check);
                }
                Ok(Some(out))
            }
            // Repair could not start (no skill context, a constraint it
            // cannot read): a realizable spec needs none, as before.
            (Err(e), None) => {
                let t = Instant::now();
                let ok = self.solve(relaxed)?.realizable;
                timings.realizability = t.elapsed();
                if !ok {
                    return Err(e.into());
                }
                Ok(None)
            }
            (Err(e), Some(_)) => Err(e.into()),
        }
    }

    /// The strategy of the spec to run next, checked independently when
    /// [`RecoveryConfig::verify`] asks for it. `outcome` says which stage
    /// vouched for its realizability.
    fn resynthesize_and_verify(
        &self,
        next: &Spec,
        outcome: &RecoveryOutcome,
        timings: &mut RecoveryTimings,
    ) -> Result<Strategy, RecoveryError> {
        let t = Instant::now();
        let mut solved = self.solve(next)?;
        if !solved.realizable {
            return Err(RecoveryError::Inconsistent(match outcome {
                RecoveryOutcome::Relaxed => "the realizability check",
                _ => "repair",
            }));
        }
        let strategy = solved.strategy()?;
        timings.resynthesis = t.elapsed();
        if self.config.verify {
            let t = Instant::now();
            let vopts = mend_synth::verify::VerifyOptions {
                semantics: self.config.synth.semantics,
                cooperative: self.config.synth.cooperative,
                ..Default::default()
            };
            // The checker builds BDDs of its own, independent of the
            // solver's encoding; handing it the resynthesis' encoding frees
            // that store before the checker makes its own.
            mend_synth::verify::verify_encoded(next, &strategy, &vopts, solved.enc)
                .map_err(|e| RecoveryError::Verify(e.to_string()))?;
            timings.verify = t.elapsed();
        }
        Ok(strategy)
    }

    fn solve(&self, spec: &Spec) -> Result<mend_synth::Solved<mend_bdd::OxiddManager>, SynthError> {
        synthesize(spec, &self.config)
    }
}

/// One synthesis of a robot task the way a run makes them (its first one
/// and every resynthesis): the configured semantics, BDD settings for a
/// short fixpoint ([`one_shot_bdd_options`] unless configured), fixpoints
/// inside the reachable states (the obstacles stand where they are).
pub fn synthesize(
    spec: &Spec,
    config: &RecoveryConfig,
) -> Result<mend_synth::Solved<mend_bdd::OxiddManager>, SynthError> {
    let bdd = config.bdd.clone().unwrap_or_else(|| one_shot_bdd_options(spec));
    let options = mend_synth::SynthOptions { within_reachable: true, ..config.synth.clone() };
    mend_synth::solve::<mend_bdd::OxiddManager>(spec, options, &bdd)
}

/// BDD settings for one synthesis of a recovered spec: sized for the spec,
/// with the apply cache at most 2^16 entries. A robot task's fixpoint is
/// short (tens of milliseconds), and initialising a 2^22-entry cache took
/// longer than the whole synthesis with a small one (the paper's factory:
/// 140 ms against 60 ms).
pub fn one_shot_bdd_options(spec: &Spec) -> mend_bdd::BddOptions {
    let opts = mend_synth::bdd_options_for(spec);
    let entries = opts.apply_cache_capacity.min(1 << 16);
    opts.with_apply_cache(entries)
}

/// The skill type whose symbols name a location (`p_<object>_<location>`)
/// where an uncontrollable input changed in the step.
fn preferred_type(
    spec: &Spec,
    opts: &RepairOptions,
    t: &Triplet,
    ctrl: &Controllable,
) -> Result<Option<String>, RepairError> {
    let ctx = match &opts.context {
        Some(c) => c.clone(),
        None => SkillContext::derive(spec)?,
    };
    let location = |n: &str| n.rsplit_once('_').map(|(_, l)| l.to_string());
    let inputs = spec.vars.of_kind(VarKind::Input);
    let changed: Vec<String> = inputs
        .iter()
        .zip(t.x.iter().zip(&t.x_next))
        .filter(|(v, (a, b))| a != b && !ctrl.contains(**v))
        .filter_map(|(v, _)| location(spec.vars.name(*v)))
        .collect();
    Ok(ctx
        .types
        .iter()
        .find(|ty| ty.symbols.iter().any(|s| location(spec.vars.name(*s)).is_some_and(|l| changed.contains(&l))))
        .map(|ty| ty.name.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_add_up() {
        let t = RecoveryTimings {
            relax: Duration::from_millis(2),
            repair: Duration::from_millis(5),
            resynthesis: Duration::from_millis(3),
            ..Default::default()
        };
        assert_eq!(t.total(), Duration::from_millis(10));
    }

    #[test]
    fn the_stone_leaving_a_table_prefers_manipulation_repair() {
        let path = mend_test_support::data("fixtures/env_repair/three_violations/spec.structuredslugsplus");
        let text = std::fs::read_to_string(path).unwrap();
        let spec = mend_logic::parse_str("f", &text, mend_logic::Format::StructuredSlugsPlus).unwrap();
        let ctrl = Controllable::infer(&spec);
        let names: Vec<&str> = spec.vars.of_kind(VarKind::Input).iter().map(|v| spec.vars.name(*v)).collect();
        let stone: Vec<&str> = names.iter().copied().filter(|n| n.starts_with("p_plate_")).collect();
        assert!(stone.len() >= 2, "{names:?}");
        let mut t = Triplet::empty(&spec.vars);
        let idx = |n: &str| names.iter().position(|x| *x == n).unwrap();
        t.x[idx(stone[0])] = true;
        t.x_next[idx(stone[1])] = true;
        let got = preferred_type(&spec, &RepairOptions::default(), &t, &ctrl).unwrap();
        assert_eq!(got.as_deref(), Some("manipulation"));
        // A user input has no location: no preference.
        let mut u = Triplet::empty(&spec.vars);
        u.x_next[idx("empty")] = true;
        assert_eq!(preferred_type(&spec, &RepairOptions::default(), &u, &ctrl).unwrap(), None);
    }
}
