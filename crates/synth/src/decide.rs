//! Realizability as a yes/no answer, for callers that issue many checks and
//! need no strategy (repair's candidate search).
//!
//! The cooperative fixpoint is computed as in `fixpoint`, without the stored
//! layers, and stops as soon as the answer is known to be "no": the outer
//! iterates Z_0 = TRUE, Z_1, ... of the greatest fixpoint only shrink, and
//! so does the conjunction of the goals' Y sets within one iteration, which
//! contains the next iterate. The initial check is monotone in the winning
//! set, so once a partial iterate fails it the final winning region fails it
//! too. Almost every candidate repair is rejected, most of them after the
//! first goal or two.
//!
//! The goals of one outer iteration all read the same Z, so the order in
//! which they are computed does not change any iterate: the caller may
//! name a goal to start with (the one that failed last time), which only
//! changes how soon a "no" is found.

use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;

/// A yes/no answer and, for "no", the system goal whose Y set made the
/// initial check fail (`None`: the environment goals or the fixpoint).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decision {
    pub realizable: bool,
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

    fn set(&mut self, outer: usize, goal: usize, y: B) {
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
    pub fn decide_cooperative_above(
        &self,
        semantics: Semantics,
        first_goal: Option<usize>,
        below: Option<&Iterates<M::Bdd>>,
        mut record: Option<&mut Iterates<M::Bdd>>,
    ) -> Result<Decision, SynthError> {
        let m = &self.mgr;
        // Slugs' nonDead & rho_e is `now & step`: `now` (system safety over
        // the current state) is kept out of every relation and put back on
        // the state sets, where it is small.
        let env_moves = m.exists(&self.safety_env, &self.post)?;
        let env_dead = m.not(&env_moves)?;
        let now = &self.sys_now;
        let step = m.and(&m.and(&self.sys_step, &self.swap(&env_moves)?)?, &self.safety_env)?;
        // cox(now & step & t), inside the care set.
        let cox_now = |t: &M::Bdd| self.cox_now(&env_dead, &m.and_exists(&step, t, &self.post_out)?);
        let not_assumptions: Vec<M::Bdd> = self.env_goals.iter().map(|a| m.not(a)).collect::<Result<_, _>>()?;
        let n = self.sys_goals.len();
        let mut order: Vec<usize> = (0..n).collect();
        if let Some(f) = first_goal.filter(|f| *f < n) {
            order.retain(|j| *j != f);
            order.insert(0, f);
        }
        let no = |failed_goal| Ok(Decision { realizable: false, failed_goal });
        let care = self.care.clone().unwrap_or_else(|| m.tt());
        let within = |f: M::Bdd| self.within_care(f);
        let mut z = care.clone();
        let mut outer = 0;
        loop {
            self.check_deadline()?;
            let z_post = self.swap(&z)?;
            let mut next_z = m.tt();
            for &j in &order {
                let mut live = m.and(&self.sys_goals[j], &z_post)?;
                let y0 = below.and_then(|b| b.get(outer, j)).cloned().unwrap_or_else(|| m.ff());
                let y = self.fixpoint(y0, |y| {
                    live = m.or(&live, &self.swap(y)?)?;
                    let mut good = y.clone();
                    for not_a in &not_assumptions {
                        let x = if m.is_false(not_a) {
                            // A TRUE assumption: nothing to wait in, so C
                            // and X converge after one step each.
                            cox_now(&live)?
                        } else {
                            self.fixpoint(care.clone(), |x| {
                                // C := exists post. (rho_e & T) with
                                // T = (L | (X & C)' & !A) & nonDead & rho_e;
                                // T itself is only needed once C is stable.
                                let target = |coop: &M::Bdd| -> Result<M::Bdd, SynthError> {
                                    Ok(m.or(&live, &m.and(&self.swap(&m.and(x, coop)?)?, not_a)?)?)
                                };
                                let coop = self.fixpoint(m.ff(), |coop| {
                                    within(m.and(now, &m.and_exists(&step, &target(coop)?, &self.post)?)?)
                                })?;
                                cox_now(&target(&coop)?)
                            })?
                        };
                        good = m.or(&good, &x)?;
                    }
                    Ok::<_, SynthError>(good)
                })?;
                next_z = m.and(&next_z, &y)?;
                if let Some(r) = record.as_deref_mut() {
                    r.set(outer, j, y);
                }
                if !self.check_initial(&next_z, semantics)? {
                    return no(Some(j));
                }
            }
            for assumption in &self.env_goals {
                let next_z_post = self.swap(&next_z)?;
                let here = m.and(now, &next_z)?;
                let base = m.and(&step, &here)?;
                let mut good = m.and(&m.and(assumption, &base)?, &next_z_post)?;
                let reach = self.fixpoint(m.ff(), |reach| {
                    let states = within(m.exists(&good, &self.post)?)?;
                    good = m.or(&good, &m.and(&self.swap(&states)?, &base)?)?;
                    Ok::<_, SynthError>(m.or(&states, reach)?)
                })?;
                next_z = m.and(&next_z, &reach)?;
                if !self.check_initial(&next_z, semantics)? {
                    return no(None);
                }
            }
            self.collect_garbage();
            if next_z == z {
                return Ok(Decision { realizable: true, failed_goal: None });
            }
            z = next_z;
            outer += 1;
        }
    }
}
