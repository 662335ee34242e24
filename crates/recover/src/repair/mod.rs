//! Skill repair (Section IV-C of the paper): find new skills that make an
//! unrealizable (relaxed) spec realizable.
//!
//! The search is env_repair's, made deterministic and minimal:
//!
//! * one BDD manager for the whole repair ([`game`]): the spec is encoded
//!   once, with spare outputs for new skills; env_repair's game (the
//!   controllable predecessor with the "environment must have a legal move"
//!   conjunct, sequential Z update, early exit at the first unreachable
//!   goal) decides where to edit;
//! * Modify-Postconditions and the paper's Modify-Preconditions
//!   ([`modify`]), which moves a waypoint instead of adding a branch, so the
//!   new skill is deterministic;
//! * new skills start as copies of the chain of an existing skill that an
//!   edit touches and never replace it (env_repair's backup copies);
//! * several attempts (seeded `rand_chacha` choices over candidates listed
//!   in variable order, alternating the repair type and which modification
//!   goes first), each minimized ([`minimize`]); the answer is the attempt
//!   with the fewest new skills, then the fewest transitions;
//! * the answer is checked by resynthesizing the spec with the skills added
//!   (cooperative semantics), and a [`Feasibility`] hook may reject
//!   transitions, which become `[NOT_ALLOWED_REPAIR]` constraints for
//!   another round.
//!
//! Library code never prints: progress goes to a [`Progress`].

mod bridge;
pub mod context;
mod describe;
mod detour;
mod game;
mod hooks;
mod minimize;
mod modify;
mod moves;
mod options;
mod outcome;
mod search;
pub mod skills;

pub use context::{SkillContext, SkillType};
pub use hooks::{AcceptAll, Feasibility, NoProgress, Progress, ProgressEvent};
pub use moves::{AllowedMoves, Move};
pub use options::{game_bdd_options, RepairOptions};
pub use outcome::{NewSkill, RepairError, RepairOutcome, RepairStats, State, Step, Unrecoverable};
pub use skills::{CState, Shape};

use describe::path_order;
use mend_bdd::{BddManager, OxiddManager};
use mend_logic::{Formula, Origin, Section, Spec};
use search::{search, Search};
use std::time::Instant;

/// Repairs `spec` with the default oxidd backend (see [`repair_with`]).
pub fn repair(
    spec: &Spec,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
) -> Result<RepairOutcome, RepairError> {
    repair_with::<OxiddManager>(spec, opts, feasibility, progress)
}

/// Repairs on any BDD backend: rounds of searching for new skills and
/// asking `feasibility` about their transitions, until one round's skills
/// are all accepted.
pub fn repair_with<M: BddManager>(
    spec: &Spec,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
) -> Result<RepairOutcome, RepairError> {
    let start = Instant::now();
    let ctx = match &opts.context {
        Some(c) => c.clone(),
        None => SkillContext::derive(spec)?,
    };
    let mut stats = RepairStats::default();
    let mut work = spec.clone();
    for round in 0..opts.max_feasibility_rounds.max(1) {
        stats.feasibility_rounds = round + 1;
        let out = search::<M>(&work, &ctx, opts, feasibility, progress, &mut stats, round)?;
        let (skills, repaired) = match out {
            Search::Done(skills, spec) => (skills, spec),
            Search::Unrecoverable(reason) => {
                stats.elapsed = start.elapsed();
                return Ok(RepairOutcome::Unrecoverable { reason, stats });
            }
        };
        let rejected = infeasible_transitions(&ctx, &skills, feasibility);
        progress.event(&ProgressEvent::Feasibility { round, rejected: rejected.len() });
        if rejected.is_empty() {
            stats.elapsed = start.elapsed();
            return Ok(RepairOutcome::Repaired { skills, spec: Box::new(repaired), stats });
        }
        stats.rejected_transitions += rejected.len();
        for f in rejected {
            work.push(
                Section::NotAllowedRepair,
                f,
                Origin::Generated("repair: physically infeasible transition".into()),
            );
        }
    }
    Err(RepairError::Internal(format!(
        "every proposed repair had infeasible transitions after {} rounds",
        opts.max_feasibility_rounds
    )))
}

/// The transitions of `skills` the hook rejects, each as the
/// `[NOT_ALLOWED_REPAIR]` line that forbids it.
fn infeasible_transitions(ctx: &SkillContext, skills: &[NewSkill], feasibility: &mut dyn Feasibility) -> Vec<Formula> {
    let mut rejected = Vec::new();
    for s in skills {
        for (step, (p, q)) in s.steps.iter().zip(path_order(&s.shape)) {
            if !feasibility.feasible(s, step) {
                rejected.push(skills::forbid(ctx, p, q));
            }
        }
    }
    rejected
}
