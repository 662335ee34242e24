//! The GR(1) fixpoints, computed exactly as Slugs computes them (same loop
//! order, same stored layers), so strategies extracted from the stored
//! layers match Slugs' node for node.
//!
//! Every loop here runs through `Encoding::until_stable` (the deadline)
//! and the inner ones through `Encoding::fixpoint` (garbage collection
//! and the reorder limit); the outer loop turns a wanted reorder into a
//! resumable stop (`Halt::Reorder`). The cooperative fixpoint has one body
//! for strategies and decisions (`cooperative`).

mod cooperative;

pub(crate) use cooperative::{CoopPolicy, CoopTrace};

use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::{BddError, BddManager};
use std::time::{Duration, Instant};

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
    /// Passes of the outer fixpoint, the last (confirming) one included.
    pub outer_iterations: usize,
    /// Left `false` by the fixpoints, which do not judge the initial
    /// states: the verdict is [`crate::Solved::realizable`].
    pub realizable: bool,
    /// A condition on the current state every stored layer is conjoined
    /// with (`None`: none). The cooperative fixpoint keeps the system's
    /// current-state safety here instead of in each layer.
    pub layer_guard: Option<B>,
    /// How many cases each controllable predecessor was split into by the
    /// next outputs the system's step determines (0: not split; see
    /// `step_split`).
    pub step_cases: usize,
}

/// Why a fixpoint run stopped before its end. Only the solver sees these:
/// the public entry points turn each into a result or a [`SynthError`].
pub(crate) enum Halt<B> {
    /// A real error (the deadline, a BDD failure): the run is lost.
    Failed(SynthError),
    /// An inner step found the store grown past the reorder limit; the
    /// outer loop turns this into [`Halt::Reorder`].
    ReorderWanted,
    /// The outer fixpoint stopped for sifting at iterate `z` after `outer`
    /// passes: resumed from there, it computes the same sequence.
    Reorder { z: B, outer: usize },
    /// A decision knows the answer is "no": a partial iterate failed the
    /// initial check after the Y set of this system goal (`None`: after an
    /// environment goal).
    Losing(Option<usize>),
}

impl<B> From<SynthError> for Halt<B> {
    fn from(e: SynthError) -> Self {
        Halt::Failed(e)
    }
}

impl<B> From<BddError> for Halt<B> {
    fn from(e: BddError) -> Self {
        Halt::Failed(e.into())
    }
}

impl<B> Halt<B> {
    /// The error an entry point that cannot resume reports for this stop.
    pub(crate) fn into_error(self) -> SynthError {
        match self {
            Halt::Failed(e) => e,
            Halt::ReorderWanted | Halt::Reorder { .. } => {
                SynthError::Internal("reordering requested outside a resumable fixpoint".into())
            }
            Halt::Losing(_) => SynthError::Internal("a fixpoint stopped early outside a decision".into()),
        }
    }
}

impl<M: BddManager> Encoding<M> {
    /// Collects garbage between outer iterations, but only once the store
    /// is half full: a collection also clears the apply cache, whose
    /// entries (dead nodes included, which a hit revives) carry results
    /// from pass to pass, and the next pass has to recompute them. Small
    /// specs would pay for it on every pass, big ones too (moving_obstacle
    /// 96x96: collecting from 2^22 nodes took 23.7 s, from 2^24 20.3 s,
    /// never, 21 million nodes at most, 15.7 s; 128x128: from an eighth of
    /// the store, 31 million nodes of which 1.4 million live, 52 s, never,
    /// 53 million at most, 46 s).
    pub(crate) fn collect_garbage(&self) {
        let threshold = (self.mgr.store_capacity() / 2).max(1 << 22);
        if self.mgr.live_nodes() > threshold {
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
        let all = self.env.forall_next(&self.mgr, some_output)?;
        self.cox_now_from(env_dead, all)
    }

    /// [`Self::cox_now`] given `all` = forall x'. (rho_e -> exists y'. T).
    pub(crate) fn cox_now_from(&self, env_dead: &M::Bdd, all: M::Bdd) -> Result<M::Bdd, SynthError> {
        let m = &self.mgr;
        if m.is_true(&self.sys_now) {
            // Where the environment cannot move, `all` holds already.
            return self.within_care(all);
        }
        self.within_care(m.or(env_dead, &m.and(&self.sys_now, &all)?)?)
    }

    /// Gives up with [`SynthError::Timeout`] once the deadline has passed, or
    /// [`SynthError::Interrupted`] once the caller asked.
    pub(crate) fn check_deadline(&self) -> Result<(), SynthError> {
        if crate::interrupt::interrupted() {
            return Err(SynthError::Interrupted);
        }
        if let Some(d) = self.deadline {
            if Instant::now() > d {
                return Err(SynthError::Timeout);
            }
        }
        Ok(())
    }

    /// Runs `step` until its result equals the previous value (Slugs'
    /// `BFFixedPoint`: the last, confirming pass also runs the body),
    /// checking the deadline before every pass. Every fixpoint loop of the
    /// solver is this one.
    pub(crate) fn until_stable<B: PartialEq, E: From<SynthError>>(
        &self,
        start: B,
        mut step: impl FnMut(&B) -> Result<B, E>,
    ) -> Result<B, E> {
        let mut value = start;
        loop {
            self.check_deadline()?;
            let next = step(&value)?;
            if next == value {
                return Ok(value);
            }
            value = next;
        }
    }

    /// Between inner iterations: once the store (live nodes plus garbage)
    /// passes the check point, collect garbage and see whether what is
    /// really live has grown past the reorder limit. Check points are far
    /// apart because a collection also clears the apply cache.
    fn between_steps(&self) -> Result<(), Halt<M::Bdd>> {
        let check_at = self.reorder_at.get();
        if self.mgr.live_nodes() <= check_at {
            return Ok(());
        }
        self.mgr.gc();
        let live = self.mgr.live_nodes();
        let base = self.reorder_base.get();
        if live > 4 * base && self.reorders_left.get() > 0 {
            return Err(Halt::ReorderWanted);
        }
        self.reorder_at.set(live + (8 * base).max(1 << 22));
        Ok(())
    }

    /// An inner fixpoint of the game: [`Self::until_stable`], collecting
    /// garbage and asking for a sift between passes when the store has grown
    /// (see [`Self::between_steps`]).
    pub(crate) fn fixpoint<B: PartialEq>(
        &self,
        start: B,
        mut step: impl FnMut(&B) -> Result<B, Halt<M::Bdd>>,
    ) -> Result<B, Halt<M::Bdd>> {
        self.until_stable(start, |value| {
            self.between_steps()?;
            step(value)
        })
    }

    /// The outer greatest fixpoint from iterate `start` after `outer0`
    /// passes; `step` gets each pass's number (counted from the first
    /// iterate, TRUE) with its iterate. If an inner step asks for
    /// reordering, the run stops with [`Halt::Reorder`] carrying the current
    /// iterate, so the caller can sift and resume exactly where it was.
    /// Returns the fixpoint and the number of passes.
    fn outer_fixpoint(
        &self,
        start: M::Bdd,
        outer0: usize,
        mut step: impl FnMut(usize, &M::Bdd) -> Result<M::Bdd, Halt<M::Bdd>>,
    ) -> Result<(M::Bdd, usize), Halt<M::Bdd>> {
        let mut passes = outer0;
        let value = self.until_stable(start, |z| match step(passes, z) {
            Ok(next) => {
                passes += 1;
                Ok(next)
            }
            Err(Halt::ReorderWanted) => Err(Halt::Reorder { z: z.clone(), outer: passes }),
            Err(e) => Err(e),
        })?;
        Ok((value, passes))
    }

    /// The system goal's least fixpoint `mu Y. \/_i X_i` shared by the
    /// standard and the cooperative game: each pass widens the target
    /// `live = G & Z' | Y'` and asks `x_for(live, !A_i, dump)` for each
    /// X_i, which pushes what that X keeps for the stored layers to `dump`.
    ///
    /// Early fixed-point detection: a pass whose target equals the last
    /// pass's computes the same X_i (each is a function of the target), so
    /// Y is already stable and the pass is not computed; its layers, the
    /// last pass's over again, are copied instead, so the dump is the one
    /// the full pass would have left. This saves the confirming pass
    /// wherever Y is reached in one step, as in a spec whose only system
    /// goal is TRUE (a safety game: each outer pass then costs one
    /// controllable-predecessor step instead of two).
    ///
    /// `target_fixed` says the caller knows the target cannot grow past the
    /// first pass's (see [`Self::solve_standard_from`]): the second pass is
    /// then the confirming one without comparing targets.
    #[allow(clippy::too_many_arguments)]
    fn goal_fixpoint(
        &self,
        goal: &M::Bdd,
        z_post: &M::Bdd,
        y0: M::Bdd,
        not_assumptions: &[M::Bdd],
        target_fixed: bool,
        dump: &mut Vec<(usize, M::Bdd)>,
        mut x_for: impl FnMut(&M::Bdd, &M::Bdd, &mut Vec<(usize, M::Bdd)>) -> Result<M::Bdd, Halt<M::Bdd>>,
    ) -> Result<M::Bdd, Halt<M::Bdd>> {
        let m = &self.mgr;
        let mut live = m.and(goal, z_post)?;
        // The last pass's target and where its layers start in `dump`.
        let mut last: Option<(M::Bdd, usize)> = None;
        self.fixpoint(y0, |y| {
            if let Some((last_live, from)) = &last {
                let unchanged = target_fixed || {
                    live = m.or(&live, &self.swap(y)?)?;
                    *last_live == live
                };
                if unchanged {
                    dump.extend_from_within(*from..);
                    return Ok(y.clone());
                }
            } else {
                live = m.or(&live, &self.swap(y)?)?;
            }
            last = Some((live.clone(), dump.len()));
            let mut good = y.clone();
            for not_a in not_assumptions {
                good = m.or(&good, &x_for(&live, not_a, dump)?)?;
            }
            Ok(good)
        })
    }

    /// The negated environment goals, `!A_i`, in order.
    fn not_assumptions(&self) -> Result<Vec<M::Bdd>, SynthError> {
        Ok(self.env_goals.iter().map(|a| self.mgr.not(a)).collect::<Result<_, _>>()?)
    }
}

impl<M: BddManager> Encoding<M> {
    /// nu Z. /\_j mu Y. \/_i nu X. cox(G_j & Z' | Y' | !A_i & X'), transition based.
    pub fn solve_standard(&self) -> Result<Solution<M::Bdd>, SynthError> {
        self.solve_standard_from(self.mgr.tt(), 0).map_err(Halt::into_error)
    }

    /// Slugs' `--cooperativeGR1Strategy` fixpoint with its stored layers.
    pub fn solve_cooperative(&self) -> Result<Solution<M::Bdd>, SynthError> {
        self.solve_cooperative_from(self.mgr.tt(), 0).map_err(Halt::into_error)
    }

    /// The standard fixpoint, starting the outer iteration from `z0` (TRUE,
    /// or an iterate of an interrupted run: the sequence goes on unchanged).
    pub(crate) fn solve_standard_from(&self, z0: M::Bdd, outer0: usize) -> Result<Solution<M::Bdd>, Halt<M::Bdd>> {
        let m = &self.mgr;
        // rho_s is `now & sys_step` (see `Encoding::sys_now`).
        let env_dead = m.not(&self.env.exists_next(m, &m.tt())?)?;
        // cox of `target & rho_s`, without building the product: only the
        // last pass's layers need it, made once the fixpoint is known.
        let split = if self.whole_step { None } else { self.step_split()? };
        let cox_to = |target: &M::Bdd| match &split {
            Some(split) => self.cox_now_from(&env_dead, self.split_forall(split, target)?),
            None => self.cox_now(&env_dead, &m.and_exists(target, &self.sys_step, &self.post_out)?),
        };
        let not_assumptions = self.not_assumptions()?;
        // One system goal, TRUE: every Y of a pass lies inside its Z (the
        // iterates shrink from TRUE, Z_k+1 = Y(Z_k) is inside Y(Z_k-1) = Z_k,
        // and each Y pass is inside the last), so the target Z' | Y' is Z'
        // on every pass and the Y fixpoint is reached after one pass. A
        // safety game then skips a union of two BDDs the size of Z a pass.
        let target_fixed = matches!(self.sys_goals.as_slice(), [g] if m.is_true(g));
        let z0 = self.within_care(z0)?;
        // Per X: its goal and the target of its last pass.
        let mut targets = Vec::new();
        let (winning, outer) = self.outer_fixpoint(z0, outer0, |_, z| {
            targets.clear();
            let z_post = self.swap(z)?;
            let mut next_z = m.tt();
            for (j, goal) in self.sys_goals.iter().enumerate() {
                let y = self.goal_fixpoint(
                    goal,
                    &z_post,
                    m.ff(),
                    &not_assumptions,
                    target_fixed,
                    &mut targets,
                    |live, not_a, targets| {
                        let mut target = live.clone();
                        let x = if m.is_false(not_a) {
                            // A TRUE assumption: X converges after one step.
                            cox_to(live)?
                        } else {
                            self.fixpoint(m.tt(), |x| {
                                target = m.or(live, &m.and(&self.swap(x)?, not_a)?)?;
                                Ok(cox_to(&target)?)
                            })?
                        };
                        targets.push((j, target));
                        Ok(x)
                    },
                )?;
                next_z = m.and(&next_z, &y)?;
            }
            self.collect_garbage();
            Ok(next_z)
        })?;
        // Slugs' stored layers: each last target with the system's moves.
        let dump = targets
            .into_iter()
            .map(|(j, target)| Ok((j, m.and(&target, &self.sys_step)?)))
            .collect::<Result<_, SynthError>>()?;
        Ok(Solution {
            winning,
            dump,
            goals: self.sys_goals.clone(),
            outer_iterations: outer,
            realizable: false,
            layer_guard: Some(self.sys_now.clone()),
            step_cases: split.as_ref().map_or(0, |s| s.cases()),
        })
    }

    /// The standard or the cooperative fixpoint, sifting the variable order
    /// whenever a run stops for it (see [`Encoding::arm_reordering`]) and
    /// resuming from the iterate where it stopped. Returns the solution and
    /// the time spent sifting.
    pub(crate) fn solve_resuming(&mut self, cooperative: bool) -> Result<(Solution<M::Bdd>, Duration), SynthError> {
        let mut sift_time = Duration::ZERO;
        let mut z = self.mgr.tt();
        let mut outer = 0;
        loop {
            let run =
                if cooperative { self.solve_cooperative_from(z, outer) } else { self.solve_standard_from(z, outer) };
            match run {
                Ok(s) => return Ok((s, sift_time)),
                Err(Halt::Reorder { z: zk, outer: o }) => {
                    let t = Instant::now();
                    self.sift()?;
                    sift_time += t.elapsed();
                    self.arm_reordering(self.reorders_left.get() - 1);
                    z = zk;
                    outer = o;
                }
                Err(h) => return Err(h.into_error()),
            }
        }
    }

    /// The value of an initial check, a closed formula; `what` names what
    /// it establishes for the error when it is not constant.
    pub(crate) fn initial_verdict(&self, result: &M::Bdd, what: &str) -> Result<bool, SynthError> {
        if self.mgr.is_true(result) {
            Ok(true)
        } else if self.mgr.is_false(result) {
            Ok(false)
        } else {
            Err(SynthError::Internal(format!("could not establish {what}: the initial check is not constant")))
        }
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
        self.initial_verdict(&result, "realizability")
    }
}
