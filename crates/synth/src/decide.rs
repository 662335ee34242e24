//! Realizability as a yes/no answer, for callers that issue many checks and
//! need no strategy (repair's candidate search).
//!
//! The cooperative fixpoint is computed by the same body as in `fixpoint`,
//! without the stored layers, and stops as soon as the answer is known to
//! be "no": the outer iterates Z_0 = TRUE, Z_1, ... of the greatest
//! fixpoint only shrink, and so does the conjunction of the goals' Y sets
//! within one iteration, which contains the next iterate. The initial check
//! is monotone in the winning set, so once a partial iterate fails it the
//! final winning region fails it too. Almost every candidate repair is
//! rejected, most of them after the first goal or two.
//!
//! The goals of one outer iteration all read the same Z, so the order in
//! which they are computed does not change any iterate: the caller may
//! name a goal to start with (the one that failed last time), which only
//! changes how soon a "no" is found.

use crate::encode::Encoding;
use crate::fixpoint::{CoopPolicy, CoopTrace, Halt};
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;

/// A yes/no answer and, for "no", the system goal whose Y set made the
/// initial check fail (`None`: the environment goals or the fixpoint).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decision {
    /// Whether the cooperative game is won from every admissible start.
    pub realizable: bool,
    /// For "no": the system goal after whose Y set the partial iterate
    /// failed the initial check (`None`: after an environment goal).
    pub failed_goal: Option<usize>,
}

/// The Y sets a decision computed, per outer iteration and system goal (up
/// to where it stopped).
#[derive(Clone, Debug)]
pub struct Iterates<B> {
    ys: Vec<Vec<Option<B>>>,
}

impl<B: Clone> Default for Iterates<B> {
    fn default() -> Self {
        Iterates { ys: Vec::new() }
    }
}

impl<B: Clone> Iterates<B> {
    fn get(&self, outer: usize, goal: usize) -> Option<&B> {
        self.ys.get(outer)?.get(goal)?.as_ref()
    }

    pub(crate) fn set(&mut self, outer: usize, goal: usize, y: B) {
        if self.ys.len() <= outer {
            self.ys.resize(outer + 1, Vec::new());
        }
        let row = &mut self.ys[outer];
        if row.len() <= goal {
            row.resize(goal + 1, None);
        }
        row[goal] = Some(y);
    }
}

/// The decision policy: `first_goal` first in every pass, Y sets started
/// from `below`'s, and a stop as soon as a partial iterate fails the
/// initial check under `semantics`.
struct Deciding<'a, B> {
    semantics: Semantics,
    first_goal: Option<usize>,
    below: Option<&'a Iterates<B>>,
}

// By hand: a derive would ask for `B: Copy`, and only a reference is held.
impl<B> Clone for Deciding<'_, B> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<B> Copy for Deciding<'_, B> {}

impl<M: BddManager> CoopPolicy<M> for Deciding<'_, M::Bdd> {
    const STORES_LAYERS: bool = false;

    fn goal_order(self, goals: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..goals).collect();
        if let Some(f) = self.first_goal.filter(|f| *f < goals) {
            order.retain(|j| *j != f);
            order.insert(0, f);
        }
        order
    }

    fn y_start(self, outer: usize, goal: usize) -> Option<M::Bdd> {
        self.below.and_then(|b| b.get(outer, goal)).cloned()
    }

    fn settles_no(self, enc: &Encoding<M>, partial: &M::Bdd) -> Result<bool, SynthError> {
        Ok(!enc.check_initial(partial, self.semantics)?)
    }
}

impl<M: BddManager> Encoding<M> {
    /// Whether [`Encoding::solve_cooperative`] followed by
    /// [`Encoding::check_initial`] says realizable, computed with early exit.
    /// `first_goal` is computed first in every outer iteration (speed only).
    pub fn decide_cooperative(&self, semantics: Semantics, first_goal: Option<usize>) -> Result<Decision, SynthError> {
        self.decide_cooperative_above(semantics, first_goal, None, None)
    }

    /// [`Encoding::decide_cooperative`], with each least fixpoint Y started
    /// from the same Y of `below` instead of FALSE, and the Y sets computed
    /// written to `record`.
    ///
    /// `below` must come from a game in which the system has at most the
    /// options it has here, over the same care set: the same spec with
    /// fewer skills (a skill no one can select adds transitions and only
    /// restricts the environment where it runs). Every operator of the
    /// fixpoint is monotone in those options, so each iterate Z_k here
    /// contains the one there, and so does each Y_kj: a least fixpoint
    /// iterated from below its value still reaches it, in the few steps the
    /// new options add (repair's candidates: one or two instead of ten).
    ///
    /// A decision cannot sift (it borrows the encoding shared): on an
    /// encoding [`crate::solve`] armed for reordering
    /// ([`crate::SynthOptions::reorder`]), a run that asks for a sift fails
    /// with [`SynthError::Internal`].
    pub fn decide_cooperative_above(
        &self,
        semantics: Semantics,
        first_goal: Option<usize>,
        below: Option<&Iterates<M::Bdd>>,
        record: Option<&mut Iterates<M::Bdd>>,
    ) -> Result<Decision, SynthError> {
        let policy = Deciding { semantics, first_goal, below };
        let mut trace = CoopTrace { ys: record, ..CoopTrace::default() };
        match self.cooperative(policy, self.mgr.tt(), 0, &mut trace) {
            // Every partial iterate of the last pass passed the check, the
            // winning region among them.
            Ok(_) => Ok(Decision { realizable: true, failed_goal: None }),
            Err(Halt::Losing(failed_goal)) => Ok(Decision { realizable: false, failed_goal }),
            Err(h) => Err(h.into_error()),
        }
    }
}
