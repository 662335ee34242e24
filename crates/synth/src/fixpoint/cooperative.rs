//! The cooperative fixpoint (Slugs' `--cooperativeGR1Strategy`), one body
//! for both of its uses, told apart by a [`CoopPolicy`] (in the spirit of
//! oxidd's recursor policies): strategy extraction keeps Slugs' stored
//! layers ([`InOrder`], for its last pass), a yes/no decision stops early, orders its
//! goals and warm-starts its Y sets (`crate::decide`). The iterates are the
//! same under every policy.

use super::{Halt, Solution};
use crate::decide::Iterates;
use crate::encode::Encoding;
use crate::SynthError;
use mend_bdd::BddManager;

/// How one run of the cooperative fixpoint uses its iterates. A policy
/// changes what is kept and when the run may stop, never an iterate.
pub(crate) trait CoopPolicy<M: BddManager>: Copy {
    /// Whether Slugs' stored layers are kept (strategies are extracted from
    /// them; a decision needs none, and so never builds the products).
    const STORES_LAYERS: bool;

    /// The system goals in the order an outer pass computes them. The goals
    /// of a pass all read the same Z, so the order changes no iterate.
    fn goal_order(self, goals: usize) -> Vec<usize>;

    /// Where the Y set of `goal` starts in pass `outer` (`None`: FALSE).
    fn y_start(self, outer: usize, goal: usize) -> Option<M::Bdd>;

    /// Whether `partial`, an upper bound of the winning region found during
    /// a pass, already settles the answer as "no" (the run then stops with
    /// [`Halt::Losing`]).
    fn settles_no(self, enc: &Encoding<M>, partial: &M::Bdd) -> Result<bool, SynthError>;
}

/// Slugs' own run: every goal in order, from FALSE, no early stop; the
/// stored layers kept when `LAYERS` is set. A strategy run iterates
/// without them and keeps them for its last, confirming pass only: they
/// are the last pass's anyway, and the environment goals' part needs no
/// product without them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InOrder<const LAYERS: bool>;

impl<M: BddManager, const LAYERS: bool> CoopPolicy<M> for InOrder<LAYERS> {
    const STORES_LAYERS: bool = LAYERS;

    fn goal_order(self, goals: usize) -> Vec<usize> {
        (0..goals).collect()
    }

    fn y_start(self, _outer: usize, _goal: usize) -> Option<M::Bdd> {
        None
    }

    fn settles_no(self, _enc: &Encoding<M>, _partial: &M::Bdd) -> Result<bool, SynthError> {
        Ok(false)
    }
}

/// What a run of the cooperative fixpoint writes down as it goes.
pub(crate) struct CoopTrace<'r, B> {
    /// Slugs' stored layers of the last outer pass (policies that store
    /// layers only).
    pub(crate) dump: Vec<(usize, B)>,
    /// Per environment goal, the transitions that head towards it in the
    /// last pass (policies that store layers only).
    pub(crate) towards: Vec<B>,
    /// Where each Y set computed goes, by pass and goal (`None`: nowhere).
    pub(crate) ys: Option<&'r mut Iterates<B>>,
}

impl<B> Default for CoopTrace<'_, B> {
    fn default() -> Self {
        CoopTrace { dump: Vec::new(), towards: Vec::new(), ys: None }
    }
}

/// The relations every pass of the cooperative fixpoint reads.
struct CoopParts<B> {
    /// States where the environment has no legal move.
    env_dead: B,
    /// Slugs' nonDead without `now`: `sys_step & (exists x'. rho_e)'`.
    non_dead_rest: B,
    /// Slugs' `nonDead & rho_e` without `now`.
    step: B,
    /// `!A_i` per environment goal.
    not_assumptions: Vec<B>,
}

impl<M: BddManager> Encoding<M> {
    /// The cooperative fixpoint with its stored layers, from an outer
    /// iterate (see [`Self::solve_standard_from`]): iterated to the
    /// fixpoint without layers, then one more pass there keeps the layers
    /// Slugs' confirming pass leaves.
    pub(crate) fn solve_cooperative_from(&self, z0: M::Bdd, outer0: usize) -> Result<Solution<M::Bdd>, Halt<M::Bdd>> {
        let m = &self.mgr;
        let (fixed, passes) = self.cooperative(InOrder::<false>, z0, outer0, &mut CoopTrace::default())?;
        let mut trace = CoopTrace::default();
        let (winning, outer) = self.cooperative(InOrder::<true>, fixed, passes, &mut trace)?;
        let mut goals = self.sys_goals.clone();
        for (assumption, towards) in self.env_goals.iter().zip(&trace.towards) {
            // Once the environment leaves the paths towards its goal, the
            // appended goal counts as met.
            goals.push(m.or(assumption, &m.not(towards)?)?);
        }
        Ok(Solution {
            winning,
            dump: trace.dump,
            goals,
            outer_iterations: outer,
            realizable: false,
            layer_guard: Some(self.sys_now.clone()),
            step_cases: 0,
        })
    }

    /// The cooperative fixpoint from iterate `z0` after `outer0` passes,
    /// under `policy`: the winning region and the number of passes.
    ///
    /// Slugs' nonDead is `now & non_dead_rest` and nonDead & rho_e is
    /// `now & step`, with `now` the system safety over the current state
    /// (see `Encoding::sys_now`): it stays out of the relations and the
    /// stored layers and is put on the strategy at the end
    /// (`Solution::layer_guard`). The values are Slugs' all the same.
    pub(crate) fn cooperative<P: CoopPolicy<M>>(
        &self,
        policy: P,
        z0: M::Bdd,
        outer0: usize,
        trace: &mut CoopTrace<'_, M::Bdd>,
    ) -> Result<(M::Bdd, usize), Halt<M::Bdd>> {
        let m = &self.mgr;
        let safety_env = self.safety_env()?;
        let env_moves = m.exists(&safety_env, &self.post)?;
        let non_dead_rest = m.and(&self.sys_step, &self.swap(&env_moves)?)?;
        let parts = CoopParts {
            env_dead: m.not(&env_moves)?,
            step: m.and(&non_dead_rest, &safety_env)?,
            non_dead_rest,
            not_assumptions: self.not_assumptions()?,
        };
        let order = policy.goal_order(self.sys_goals.len());
        trace.towards = vec![m.ff(); self.env_goals.len()];
        let z0 = self.within_care(z0)?;
        self.outer_fixpoint(z0, outer0, |pass, z| {
            trace.dump.clear();
            let z_post = self.swap(z)?;
            let next_z = self.coop_system_goals(policy, &parts, &order, pass, &z_post, trace)?;
            let next_z = self.coop_environment_goals(policy, &parts, next_z, &z_post, trace)?;
            self.collect_garbage();
            Ok(next_z)
        })
    }

    /// One pass's conjunction of the system goals' Y sets, each recorded in
    /// `trace.ys`.
    fn coop_system_goals<P: CoopPolicy<M>>(
        &self,
        policy: P,
        parts: &CoopParts<M::Bdd>,
        order: &[usize],
        pass: usize,
        z_post: &M::Bdd,
        trace: &mut CoopTrace<'_, M::Bdd>,
    ) -> Result<M::Bdd, Halt<M::Bdd>> {
        let m = &self.mgr;
        let mut next_z = m.tt();
        for &j in order {
            let y0 = policy.y_start(pass, j).unwrap_or_else(|| m.ff());
            let y = self.goal_fixpoint(
                &self.sys_goals[j],
                z_post,
                y0,
                &parts.not_assumptions,
                false,
                &mut trace.dump,
                |live, not_a, dump| self.coop_x::<P>(parts, live, not_a, j, dump),
            )?;
            next_z = m.and(&next_z, &y)?;
            if let Some(record) = trace.ys.as_deref_mut() {
                record.set(pass, j, y);
            }
            if policy.settles_no(self, &next_z)? {
                return Err(Halt::Losing(Some(j)));
            }
        }
        Ok(next_z)
    }

    /// `exists vars. (step & target)`; with `keep`, the product itself is
    /// stored there (a layer to record), otherwise it is never built.
    fn coop_image(
        &self,
        step: &M::Bdd,
        target: &M::Bdd,
        vars: &M::VarSet,
        keep: Option<&mut M::Bdd>,
    ) -> Result<M::Bdd, SynthError> {
        let m = &self.mgr;
        Ok(match keep {
            Some(found) => {
                *found = m.and(target, step)?;
                m.exists(found, vars)?
            }
            None => m.and_exists(step, target, vars)?,
        })
    }

    /// X = nu X. cox(T) for one assumption, with the cooperative set
    /// C = mu C. exists x'. (now & T) and
    /// T = (live | (X & C)' & !A) & nonDead & rho_e; T itself is only needed
    /// once C is stable, or as a layer. The layers of goal `j` go to `dump`.
    fn coop_x<P: CoopPolicy<M>>(
        &self,
        parts: &CoopParts<M::Bdd>,
        live: &M::Bdd,
        not_a: &M::Bdd,
        j: usize,
        dump: &mut Vec<(usize, M::Bdd)>,
    ) -> Result<M::Bdd, Halt<M::Bdd>> {
        let m = &self.mgr;
        let stores = P::STORES_LAYERS;
        // T of the last pass, and the sets Slugs conjoins it with to store.
        let mut found = m.tt();
        let mut progress: Vec<M::Bdd> = Vec::new();
        let x = if m.is_false(not_a) {
            // A TRUE assumption: C and X converge after one step, and Slugs
            // records T twice (its C loop runs once more to see it stable).
            let out = self.coop_image(&parts.step, live, &self.post_out, stores.then_some(&mut found))?;
            if stores {
                progress.extend([live.clone(), found.clone(), found.clone()]);
            }
            self.cox_now(&parts.env_dead, &out)?
        } else {
            self.fixpoint(m.tt(), |x| {
                if stores {
                    progress.clear();
                    progress.push(live.clone());
                }
                let target = |coop: &M::Bdd| -> Result<M::Bdd, SynthError> {
                    Ok(m.or(live, &m.and(&self.swap(&m.and(x, coop)?)?, not_a)?)?)
                };
                let coop = self.fixpoint(m.ff(), |coop| {
                    let keep = stores.then_some(&mut found);
                    let moves = self.coop_image(&parts.step, &target(coop)?, &self.post, keep)?;
                    if stores {
                        progress.push(found.clone());
                    }
                    Ok(self.within_care(m.and(&self.sys_now, &moves)?)?)
                })?;
                // With layers, `found` is already T of the stable C.
                let out = if stores {
                    m.exists(&found, &self.post_out)?
                } else {
                    self.coop_image(&parts.step, &target(&coop)?, &self.post_out, None)?
                };
                Ok(self.cox_now(&parts.env_dead, &out)?)
            })?
        };
        for p in &progress {
            dump.push((j, m.and(&found, p)?));
        }
        Ok(x)
    }

    /// The environment goals' part of a pass: `next_z` narrowed to the
    /// states from which the play can be led to each assumption while
    /// staying in `next_z`. With layers, keeps the paths towards each
    /// assumption and the fallback transitions.
    fn coop_environment_goals<P: CoopPolicy<M>>(
        &self,
        policy: P,
        parts: &CoopParts<M::Bdd>,
        mut next_z: M::Bdd,
        z_post: &M::Bdd,
        trace: &mut CoopTrace<'_, M::Bdd>,
    ) -> Result<M::Bdd, Halt<M::Bdd>> {
        let m = &self.mgr;
        let n = self.sys_goals.len();
        for (k, assumption) in self.env_goals.iter().enumerate() {
            let next_z_post = self.swap(&next_z)?;
            let reach = if P::STORES_LAYERS {
                let base = m.and(&parts.step, &m.and(&self.sys_now, &next_z)?)?;
                let mut good = m.and(&m.and(assumption, &base)?, &next_z_post)?;
                let reach = self.fixpoint(m.ff(), |reach| {
                    trace.dump.push((n + k, good.clone()));
                    let states = self.within_care(m.exists(&good, &self.post)?)?;
                    good = m.or(&good, &m.and(&self.swap(&states)?, &base)?)?;
                    Ok(m.or(&states, reach)?)
                })?;
                trace.towards[k] = good;
                reach
            } else {
                self.coop_reach(parts, &next_z, &m.and(assumption, &next_z_post)?)?
            };
            next_z = m.and(&next_z, &reach)?;
            if P::STORES_LAYERS {
                // Fallback transitions when the environment does not head for its goal.
                trace.dump.push((n + k, m.and(&parts.non_dead_rest, z_post)?));
            }
            if policy.settles_no(self, &next_z)? {
                return Err(Halt::Losing(None));
            }
        }
        Ok(next_z)
    }

    /// The states of `inside` from which the play can be led, cooperatively
    /// and within `inside`, to a transition into `first` (over both
    /// states): the environment goals' reach set without the products the
    /// layers need. `exists post. (X' & step)` distributes over unions of
    /// X, so each pass takes only the states the last one added.
    fn coop_reach(&self, parts: &CoopParts<M::Bdd>, inside: &M::Bdd, first: &M::Bdd) -> Result<M::Bdd, Halt<M::Bdd>> {
        let m = &self.mgr;
        let now_inside = m.and(&self.sys_now, inside)?;
        let pre = |target: &M::Bdd| -> Result<M::Bdd, SynthError> {
            self.within_care(m.and(&now_inside, &m.and_exists(&parts.step, target, &self.post)?)?)
        };
        let start = pre(first)?;
        let (reach, _) = self.fixpoint((start.clone(), start), |(reach, added)| {
            let more = pre(&self.swap(added)?)?;
            let added = m.and(&more, &m.not(reach)?)?;
            Ok((m.or(reach, &added)?, added))
        })?;
        Ok(reach)
    }
}
