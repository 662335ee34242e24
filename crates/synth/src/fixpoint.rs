//! The GR(1) fixpoints, computed exactly as Slugs computes them (same loop
//! order, same stored layers), so strategies extracted from the stored
//! layers match Slugs' node for node.

use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;

/// What strategy extraction needs from a solved game.
pub struct Solution<B> {
    /// The winning positions W (over x, y).
    pub winning: B,
    /// Stored layers `(goal, transitions)` of the last outer iteration, in
    /// the order Slugs pushes them.
    pub dump: Vec<(usize, B)>,
    /// The goal list strategies cycle through: the system goals, then (in
    /// cooperative mode) one goal per environment liveness assumption.
    pub goals: Vec<B>,
    pub outer_iterations: usize,
    pub realizable: bool,
    /// A condition on the current state every stored layer is conjoined
    /// with (`None`: none). The cooperative fixpoint keeps the system's
    /// current-state safety here instead of in each layer.
    pub layer_guard: Option<B>,
}

impl<M: BddManager> Encoding<M> {
    /// Collects garbage between outer iterations, but only once the store
    /// holds enough dead nodes to matter: a collection also clears the
    /// apply cache, which small specs would pay for on every pass.
    pub(crate) fn collect_garbage(&self) {
        if self.mgr.live_nodes() > 1 << 22 {
            self.mgr.gc();
        }
    }

    /// `f` inside the care set (see [`Encoding::care`]).
    pub(crate) fn within_care(&self, f: M::Bdd) -> Result<M::Bdd, SynthError> {
        match &self.care {
            Some(c) => Ok(self.mgr.and(&f, c)?),
            None => Ok(f),
        }
    }

    /// cox(sys_now & T) given `some_output` = exists y'. T, with `env_dead`
    /// the states where the environment has no legal move: there the
    /// universal quantifier holds vacuously, elsewhere `sys_now` must hold
    /// too, as it does not depend on the next state. Inside the care set.
    pub(crate) fn cox_now(&self, env_dead: &M::Bdd, some_output: &M::Bdd) -> Result<M::Bdd, SynthError> {
        let m = &self.mgr;
        let all = m.imp_forall(&self.safety_env, some_output, &self.post_in)?;
        if m.is_true(&self.sys_now) {
            // Where the environment cannot move, `all` holds already.
            return self.within_care(all);
        }
        self.within_care(m.or(env_dead, &m.and(&self.sys_now, &all)?)?)
    }

    /// The outer greatest fixpoint. If an inner step asks for reordering,
    /// the run stops with [`SynthError::Reorder`] carrying the current
    /// iterate, so the caller can sift and resume exactly where it was.
    fn outer_fixpoint(
        &self,
        start: M::Bdd,
        outer0: usize,
        mut step: impl FnMut(&M::Bdd) -> Result<M::Bdd, SynthError>,
    ) -> Result<M::Bdd, SynthError> {
        let mut value = start;
        let mut passes = outer0;
        loop {
            self.check_deadline()?;
            let next = match step(&value) {
                Ok(n) => n,
                Err(SynthError::ReorderWanted) => {
                    *self.interrupted.borrow_mut() = Some(value);
                    return Err(SynthError::Reorder { outer: passes });
                }
                Err(e) => return Err(e),
            };
            passes += 1;
            if next == value {
                return Ok(value);
            }
            value = next;
        }
    }

    pub(crate) fn check_deadline(&self) -> Result<(), SynthError> {
        if let Some(d) = self.deadline {
            if std::time::Instant::now() > d {
                return Err(SynthError::Timeout);
            }
        }
        Ok(())
    }

    /// Between inner iterations: once the store (live nodes plus garbage)
    /// passes the check point, collect garbage and see whether what is
    /// really live has grown past the reorder limit. Check points are far
    /// apart because a collection also clears the apply cache.
    fn between_steps(&self) -> Result<(), SynthError> {
        let check_at = self.reorder_at.get();
        if self.mgr.live_nodes() <= check_at {
            return Ok(());
        }
        self.mgr.gc();
        let live = self.mgr.live_nodes();
        let base = self.reorder_base.get();
        if live > 4 * base && self.reorders_left.get() > 0 {
            return Err(SynthError::ReorderWanted);
        }
        self.reorder_at.set(live + (8 * base).max(1 << 22));
        Ok(())
    }

    /// Runs `step` until its result equals the previous value (Slugs'
    /// `BFFixedPoint`: the last, confirming pass also runs the body).
    /// Gives up with [`SynthError::Timeout`] once the deadline has passed.
    pub(crate) fn fixpoint<B: PartialEq + Clone>(
        &self,
        start: B,
        mut step: impl FnMut(&B) -> Result<B, SynthError>,
    ) -> Result<B, SynthError> {
        let mut value = start;
        loop {
            self.check_deadline()?;
            self.between_steps()?;
            let next = step(&value)?;
            if next == value {
                return Ok(value);
            }
            value = next;
        }
    }
}

impl<M: BddManager> Encoding<M> {
    /// nu Z. /\_j mu Y. \/_i nu X. cox(G_j & Z' | Y' | !A_i & X'), transition based.
    pub fn solve_standard(&self) -> Result<Solution<M::Bdd>, SynthError> {
        self.solve_standard_from(self.mgr.tt(), 0)
    }

    /// The standard fixpoint, starting the outer iteration from `z0` (TRUE,
    /// or an iterate of an interrupted run: the sequence goes on unchanged).
    pub fn solve_standard_from(&self, z0: M::Bdd, outer0: usize) -> Result<Solution<M::Bdd>, SynthError> {
        let m = &self.mgr;
        // rho_s is `now & sys_step` (see `solve_cooperative_from`).
        let env_dead = m.not(&m.exists(&self.safety_env, &self.post)?)?;
        let now = &self.sys_now;
        let within = |f: M::Bdd| self.within_care(f);
        let cox_found = |found: &M::Bdd| self.cox_now(&env_dead, &m.exists(found, &self.post_out)?);
        let z0 = within(z0)?;
        let mut dump = Vec::new();
        let mut outer = outer0;
        let winning = self.outer_fixpoint(z0, outer0, |z| {
            outer += 1;
            dump.clear();
            let z_post = self.swap(z)?;
            let mut next_z = m.tt();
            for (j, goal) in self.sys_goals.iter().enumerate() {
                let mut live = m.and(goal, &z_post)?;
                let y = self.fixpoint(m.ff(), |y| {
                    live = m.or(&live, &self.swap(y)?)?;
                    let mut good = y.clone();
                    for assumption in &self.env_goals {
                        let not_a = m.not(assumption)?;
                        let mut found = m.tt();
                        let x = if m.is_false(&not_a) {
                            // A TRUE assumption: X converges after one step.
                            found = m.and(&live, &self.sys_step)?;
                            cox_found(&found)?
                        } else {
                            self.fixpoint(m.tt(), |x| {
                                let stay = m.and(&self.swap(x)?, &not_a)?;
                                found = m.and(&m.or(&live, &stay)?, &self.sys_step)?;
                                cox_found(&found)
                            })?
                        };
                        good = m.or(&good, &x)?;
                        dump.push((j, found));
                    }
                    Ok::<_, SynthError>(good)
                })?;
                next_z = m.and(&next_z, &y)?;
            }
            self.collect_garbage();
            Ok::<_, SynthError>(next_z)
        })?;
        Ok(Solution {
            winning,
            dump,
            goals: self.sys_goals.clone(),
            outer_iterations: outer,
            realizable: false,
            layer_guard: Some(now.clone()),
        })
    }

    /// The cooperative fixpoint from an outer iterate (see
    /// [`Self::solve_standard_from`]).
    pub fn solve_cooperative_from(&self, z0: M::Bdd, outer0: usize) -> Result<Solution<M::Bdd>, SynthError> {
        let m = &self.mgr;
        // Slugs' nonDead is `now & non_dead_rest` and nonDead & rho_e is
        // `now & step`, with `now` the system safety over the current state
        // (see `Encoding::sys_now`): it stays out of the relations and the
        // stored layers and is put on the strategy at the end
        // (`Solution::layer_guard`). The values are Slugs' all the same.
        let env_moves = m.exists(&self.safety_env, &self.post)?;
        let env_dead = m.not(&env_moves)?;
        let now = &self.sys_now;
        let non_dead_rest = m.and(&self.sys_step, &self.swap(&env_moves)?)?;
        let step = m.and(&non_dead_rest, &self.safety_env)?;
        let within = |f: M::Bdd| self.within_care(f);
        // cox(now & found) for `found` inside `step`.
        let cox_found = |found: &M::Bdd| self.cox_now(&env_dead, &m.exists(found, &self.post_out)?);
        let z0 = within(z0)?;
        let n = self.sys_goals.len();
        let mut towards: Vec<M::Bdd> = vec![m.ff(); self.env_goals.len()];
        let mut dump = Vec::new();
        let mut outer = outer0;
        let winning = self.outer_fixpoint(z0, outer0, |z| {
            outer += 1;
            dump.clear();
            let z_post = self.swap(z)?;
            let mut next_z = m.tt();
            for (j, goal) in self.sys_goals.iter().enumerate() {
                let mut live = m.and(goal, &z_post)?;
                let y = self.fixpoint(m.ff(), |y| {
                    live = m.or(&live, &self.swap(y)?)?;
                    let mut good = y.clone();
                    for assumption in &self.env_goals {
                        let not_a = m.not(assumption)?;
                        let mut found = m.tt();
                        let mut progress: Vec<M::Bdd> = Vec::new();
                        let x = if m.is_false(&not_a) {
                            // A TRUE assumption: C and X converge after one
                            // step, and Slugs records T twice (its C loop
                            // runs once more to see it stable).
                            found = m.and(&live, &step)?;
                            progress.extend([live.clone(), found.clone(), found.clone()]);
                            cox_found(&found)?
                        } else {
                            self.fixpoint(m.tt(), |x| {
                                progress.clear();
                                progress.push(live.clone());
                                self.fixpoint(m.ff(), |coop| {
                                    let stay = m.and(&self.swap(&m.and(x, coop)?)?, &not_a)?;
                                    found = m.and(&m.or(&live, &stay)?, &step)?;
                                    progress.push(found.clone());
                                    within(m.and(now, &m.exists(&found, &self.post)?)?)
                                })?;
                                cox_found(&found)
                            })?
                        };
                        good = m.or(&good, &x)?;
                        for p in &progress {
                            dump.push((j, m.and(&found, p)?));
                        }
                    }
                    Ok::<_, SynthError>(good)
                })?;
                next_z = m.and(&next_z, &y)?;
            }
            for (k, assumption) in self.env_goals.iter().enumerate() {
                let next_z_post = self.swap(&next_z)?;
                let base = m.and(&step, &m.and(now, &next_z)?)?;
                let mut good = m.and(&m.and(assumption, &base)?, &next_z_post)?;
                self.fixpoint(m.ff(), |reach| {
                    dump.push((n + k, good.clone()));
                    let states = within(m.exists(&good, &self.post)?)?;
                    good = m.or(&good, &m.and(&self.swap(&states)?, &base)?)?;
                    Ok::<_, SynthError>(m.or(&states, reach)?)
                })
                .and_then(|reach| {
                    next_z = m.and(&next_z, &reach)?;
                    Ok(())
                })?;
                towards[k] = good.clone();
                // Fallback transitions when the environment does not head for its goal.
                dump.push((n + k, m.and(&non_dead_rest, &z_post)?));
            }
            self.collect_garbage();
            Ok::<_, SynthError>(next_z)
        })?;
        let mut goals = self.sys_goals.clone();
        for t in &towards {
            // Once the environment leaves the paths towards its goal, the
            // appended goal counts as met.
            goals.push(m.or(&self.env_goals[goals.len() - n], &m.not(t)?)?);
        }
        Ok(Solution {
            winning,
            dump,
            goals,
            outer_iterations: outer,
            realizable: false,
            layer_guard: Some(now.clone()),
        })
    }

    /// Whether every admissible initial input has a winning start.
    pub fn check_initial(&self, winning: &M::Bdd, semantics: Semantics) -> Result<bool, SynthError> {
        let m = &self.mgr;
        let result = match semantics {
            Semantics::Standard => {
                let some_start = m.and_exists(winning, &self.init_sys, &self.pre_out)?;
                m.imp_forall(&self.init_env, &some_start, &self.pre_in)?
            }
            Semantics::Robotics => {
                let init = m.and(&self.init_env, &self.init_sys)?;
                let all = m.imp_forall(&init, winning, &self.pre_out)?;
                m.forall(&all, &self.pre_in)?
            }
        };
        if m.is_true(&result) {
            Ok(true)
        } else if m.is_false(&result) {
            Ok(false)
        } else {
            Err(SynthError::Internal("could not establish realizability: the initial check is not constant".into()))
        }
    }
}
