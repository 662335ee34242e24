//! The two hooks a repair calls back into: a [`Feasibility`] judge of
//! proposed transitions and a [`Progress`] sink. Library code never
//! prints; a caller that wants progress bars implements [`Progress`].

use super::outcome::{NewSkill, Step};

/// Accepts or rejects each transition of a proposed skill (the simulator
/// answers with a motion planner).
pub trait Feasibility {
    /// Whether the robot can make `step` of `skill`. A rejected step
    /// becomes a `[NOT_ALLOWED_REPAIR]` constraint for the next round.
    fn feasible(&mut self, skill: &NewSkill, step: &Step) -> bool;
}

/// Every transition is feasible.
pub struct AcceptAll;

impl Feasibility for AcceptAll {
    fn feasible(&mut self, _: &NewSkill, _: &Step) -> bool {
        true
    }
}

/// What repair is doing, for progress bars.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProgressEvent {
    /// An edit attempt starts.
    Attempt {
        /// The feasibility round (0 first).
        round: usize,
        /// The attempt within the round (0 first).
        attempt: usize,
        /// Attempts the round makes at most.
        of: usize,
    },
    /// An attempt made its `count`-th edit.
    Modification {
        /// The attempt within the round.
        attempt: usize,
        /// Edits made so far in it.
        count: usize,
    },
    /// An attempt found a repair and is removing what it does not need.
    Minimizing {
        /// The attempt within the round.
        attempt: usize,
    },
    /// A round's proposal was judged.
    Feasibility {
        /// The feasibility round (0 first).
        round: usize,
        /// Transitions the hook rejected.
        rejected: usize,
    },
    /// Trying one-skill paths of up to `max_len` transitions.
    ShortestPaths {
        /// The longest path tried.
        max_len: usize,
    },
    /// Searching detours of any length over the allowed moves.
    Detours,
    /// The answer is being written out (and checked, if asked).
    Verifying,
}

/// Receives the [`ProgressEvent`]s of a repair.
pub trait Progress {
    /// Called at each event, in order.
    fn event(&mut self, e: &ProgressEvent);
}

/// Ignores every event.
pub struct NoProgress;

impl Progress for NoProgress {
    fn event(&mut self, _: &ProgressEvent) {}
}
