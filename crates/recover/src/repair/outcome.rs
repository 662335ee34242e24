//! What a repair hands back: the new skills in words, the outcome, the
//! statistics, and why a spec may be beyond repair.

use super::skills::Shape;
use mend_logic::{Section, Spec};
use mend_synth::SynthError;
use std::fmt;
use std::time::Duration;

/// Why a repair could not run to an answer (as opposed to an
/// [`Unrecoverable`] spec, which is an answer).
#[derive(Debug, thiserror::Error)]
pub enum RepairError {
    /// The spec could not be encoded or checked.
    #[error(transparent)]
    Synth(#[from] SynthError),
    /// The BDD backend failed (out of nodes, a deadline).
    #[error(transparent)]
    Bdd(#[from] mend_bdd::BddError),
    /// No skill types or controllable inputs could be read from the spec.
    #[error("skill context: {0}")]
    Context(String),
    /// A `[CHANGE_CONS]` or `[NOT_ALLOWED_REPAIR]` line repair cannot use.
    #[error("repair constraint {section} `{text}`: {why}")]
    Constraint {
        /// The section the line is in.
        section: Section,
        /// The line, printed back.
        text: String,
        /// What about it is not supported.
        why: String,
    },
    /// [`RepairOptions::deadline`](super::RepairOptions::deadline) passed
    /// before any attempt succeeded.
    #[error("gave up: the time limit was reached before any repair was found")]
    Timeout,
    /// A check that must agree with another did not: a bug in mend.
    #[error("internal error: {0}")]
    Internal(String),
}

/// A state over the controllable inputs: `(name, value)` for each.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct State(pub Vec<(String, bool)>);

impl State {
    /// The inputs that are true.
    pub fn true_inputs(&self) -> Vec<&str> {
        self.0.iter().filter(|(_, v)| *v).map(|(n, _)| n.as_str()).collect()
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{{{}}}", self.true_inputs().join(", "))
    }
}

/// One transition of a new skill, in words and as states.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Step {
    /// Where the step starts (a waypoint or an initial precondition).
    pub pre: State,
    /// Where it ends.
    pub post: State,
    /// `base: x2 -> x4`, `block: ee -> k0`.
    pub description: String,
}

/// A new skill, in env_repair's skill format plus a readable path.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct NewSkill {
    /// Its output variable in the repaired spec.
    pub name: String,
    /// `mobile`, `manipulation`, ... (the type of the skill it derives from).
    pub skill_type: String,
    /// The existing skill it was derived from.
    pub derived_from: String,
    /// `movebase`, `pickup`, `dropoff`, ...
    pub primitive: String,
    /// The states the skill may be started in.
    pub initial_preconditions: Vec<State>,
    /// Each waypoint and where the skill may go from it.
    pub intermediate_states: Vec<(State, Vec<State>)>,
    /// The states where the skill ends.
    pub final_postconditions: Vec<State>,
    /// Every transition, in the order the robot makes them (breadth first
    /// from the initial preconditions).
    pub steps: Vec<Step>,
    /// The skill as a graph over the controllable inputs.
    #[serde(skip)]
    pub shape: Shape,
}

impl NewSkill {
    /// The path, one step per line: `base: x2 -> x4`.
    pub fn path(&self) -> Vec<&str> {
        self.steps.iter().map(|s| s.description.as_str()).collect()
    }

    /// How many transitions the skill makes (the size repair minimises
    /// after the number of skills).
    pub fn num_transitions(&self) -> usize {
        self.steps.len()
    }
}

impl fmt::Display for NewSkill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({} {}, from {}): {}",
            self.name,
            self.skill_type,
            self.primitive,
            self.derived_from,
            self.path().join("; ")
        )
    }
}

/// What a repair did, summed over its feasibility rounds.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RepairStats {
    /// Edit attempts started.
    pub attempts: usize,
    /// Attempts (and breadth-first path searches) that found a repair.
    pub successful_attempts: usize,
    /// Modify-Preconditions / Modify-Postconditions edits made.
    pub modifications: usize,
    /// Realizability checks of candidate repairs.
    pub realizability_checks: usize,
    /// Rounds of proposing skills and asking the [`Feasibility`](super::Feasibility) hook.
    pub feasibility_rounds: usize,
    /// Transitions the hook rejected (each a new repair constraint).
    pub rejected_transitions: usize,
    /// Wall time of the whole repair.
    #[serde(skip)]
    pub elapsed: Duration,
    /// Time until the spec as given was known to be (un)realizable: the
    /// repair game's encoding and its first check.
    #[serde(skip)]
    pub first_check: Duration,
}

/// Why no skill can repair the spec (the paper's unrecoverable cases).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Unrecoverable {
    /// The current state already violates hard safety constraints: no new
    /// skill can undo that.
    ViolatesSafety {
        /// The violated lines, printed.
        formulas: Vec<String>,
        /// One initial state, as its true inputs.
        state: Vec<String>,
    },
    /// No combination of edits found made this goal reachable.
    GoalUnreachable {
        /// Its position among the system liveness goals.
        goal_index: usize,
        /// The goal, printed.
        goal: String,
        /// Some states it cannot be forced from, as their true inputs.
        from_states: Vec<Vec<String>>,
    },
    /// Every goal is reachable somewhere, but not from the initial states.
    InitialNotWinning {
        /// Some losing initial states, as their true inputs.
        from_states: Vec<Vec<String>>,
    },
}

impl fmt::Display for Unrecoverable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let states =
            |s: &[Vec<String>]| s.iter().map(|x| format!("{{{}}}", x.join(", "))).collect::<Vec<_>>().join(", ");
        match self {
            Unrecoverable::ViolatesSafety { formulas, state } => write!(
                f,
                "the current state {{{}}} already violates the hard safety constraint(s) {}; no new skill can repair that",
                state.join(", "),
                formulas.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
            ),
            Unrecoverable::GoalUnreachable { goal_index, goal, from_states } => write!(
                f,
                "system liveness #{goal_index} `{goal}` stays unreachable (no new skill found for it) from {}",
                states(from_states)
            ),
            Unrecoverable::InitialNotWinning { from_states } => {
                write!(f, "no new skill found that wins from the initial state(s) {}", states(from_states))
            }
        }
    }
}

/// The answer of a repair.
#[derive(Clone, Debug)]
pub enum RepairOutcome {
    /// The spec with the new skills added as outputs (realizable). No
    /// skills if the spec was realizable already.
    Repaired {
        /// The new skills, in the order of their outputs.
        skills: Vec<NewSkill>,
        /// The spec with them added.
        spec: Box<Spec>,
        /// What the repair did.
        stats: RepairStats,
    },
    /// No skill found repairs the spec.
    Unrecoverable {
        /// Why, for the user.
        reason: Unrecoverable,
        /// What the repair tried.
        stats: RepairStats,
    },
}
