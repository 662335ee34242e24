//! The repair game on one BDD manager: the spec is encoded once with spare
//! output variables ("slots") for the skills repair may add, so editing a
//! skill only rebuilds its few formulas, never the encoding.
//!
//! The game is env_repair's, not Slugs': the controllable predecessor also
//! demands that the environment have a legal move, the outer fixpoint
//! updates Z after every goal, and it stops at the first goal that cannot
//! be reached at all (that goal is what repair works on).

use super::context::SkillContext;
use super::skills::{env_lines, sys_lines, CState, Shape};
use super::RepairError;
use mend_bdd::BddManager;
use mend_logic::{Formula, Spec, VarId, VarKind};
use mend_synth::decide::Iterates;
use mend_synth::{Encoding, EnvRelation, Semantics};
use std::collections::BTreeSet;

mod build;
mod controls;

use build::conjoin_formulas;
use controls::Controls;

/// A spare output for a new skill of one type.
#[derive(Clone, Debug)]
pub(crate) struct Slot {
    pub var: VarId,
    pub type_idx: usize,
}

/// A new skill under construction in a slot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Draft {
    pub template: VarId,
    pub shape: Shape,
}

pub(crate) type Drafts = Vec<Option<Draft>>;

/// Controllable states listed at most before they are put in order (see
/// [`Game::cstates`]).
const MAX_LISTED: usize = 1 << 16;

/// Translated slot relations (assumption, system lines) by slot and shape.
type SlotCache<B> = std::collections::HashMap<(usize, Shape), (B, B)>;

/// Slot translations kept at most (see [`Game::slot_relations`]).
const MAX_CACHED_SLOTS: usize = 512;

/// A game's relations: T_env, and T_sys as `now & step`.
pub(crate) struct Parts<B> {
    pub env: B,
    pub now: B,
    pub step: B,
}

/// Result of the repair game.
pub(crate) struct GameResult<B> {
    pub z: B,
    /// The first goal no state can reach (env_repair's "need repair").
    pub failed_goal: Option<usize>,
}

pub(crate) struct Game<M: BddManager> {
    pub enc: Encoding<M>,
    pub spec: Spec,
    pub ctx: SkillContext,
    pub slots: Vec<Slot>,
    pub originals: Vec<VarId>,
    pub outputs: Vec<VarId>,
    /// How the controllable inputs are held (see [`Game::c`]).
    controls: Controls,
    pub y0: Vec<u32>,
    pub env_hard: M::Bdd,
    pub sys_hard: M::Bdd,
    /// `sys_hard` as the lines over the current state only and the rest
    /// (see `Encoding::sys_now`).
    sys_hard_now: M::Bdd,
    sys_hard_step: M::Bdd,
    env_nh0: M::Bdd,
    sys_nh0: M::Bdd,
    pub cc: M::Bdd,
    pub nar: M::Bdd,
    pub goals: Vec<M::Bdd>,
    pub env_goals: Vec<M::Bdd>,
    pub init: M::Bdd,
    /// x -> x', x' -> x'' on inputs.
    pub up: M::Renaming,
    /// x' -> x'' on inputs.
    pub one_two: M::Renaming,
    /// x -> x'' on inputs.
    pub zero_two: M::Renaming,
    /// x -> x'' on inputs, y -> y' on outputs.
    pub state_to_two: M::Renaming,
    pub original_shapes: Vec<Shape>,
    /// The system goal the last failed cooperative check stopped at.
    last_failed_goal: Option<usize>,
    /// The iterates of the spec without new skills (see [`Game::decide_floor`]).
    floor: Option<Iterates<M::Bdd>>,
    /// Realizability is cooperative (else standard GR(1); see
    /// `RepairOptions::cooperative`).
    pub cooperative: bool,
    /// Translated slot relations, by slot and shape (see
    /// [`Game::slot_relations`]).
    slot_cache: std::cell::RefCell<SlotCache<M::Bdd>>,
}

impl<M: BddManager> Game<M> {
    pub fn m(&self) -> &M {
        &self.enc.mgr
    }

    pub fn var(&self, v: VarId, primes: u8) -> u32 {
        self.enc.bdd_var(mend_logic::Lit { var: v, primes })
    }

    /// `skill` on, every other output off.
    pub fn only(&self, skill: VarId, primes: u8) -> Result<M::Bdd, RepairError> {
        let lits: Vec<(u32, bool)> = self.outputs.iter().map(|o| (self.var(*o, primes), *o == skill)).collect();
        Ok(self.m().cube(&lits)?)
    }

    /// BDD variables of every input, copy `primes`.
    pub fn inputs(&self, primes: u8) -> Vec<u32> {
        let slots = self.enc.slots_of(&self.spec.vars.of_kind(VarKind::Input));
        slots.iter().map(|s| s * mend_synth::COPIES + u32::from(primes)).collect()
    }

    /// The BDD variables that hold the controllable inputs, copy `copy`
    /// (x, x', x''): one per input, or a location group's code bits.
    pub fn c(&self, copy: usize) -> &[u32] {
        &self.controls.vars[copy]
    }

    pub fn none_active(&self, primes: u8) -> Result<M::Bdd, RepairError> {
        let lits: Vec<(u32, bool)> = self.outputs.iter().map(|o| (self.var(*o, primes), false)).collect();
        Ok(self.m().cube(&lits)?)
    }

    /// The BDD of controllable state `s` over copy `copy`.
    pub fn cstate(&self, s: &CState, copy: usize) -> Result<M::Bdd, RepairError> {
        match self.controls.literals(s, copy) {
            Some(lits) => Ok(self.m().cube(&lits)?),
            None => Ok(self.m().ff()),
        }
    }

    /// The controllable states (over copy `copy`) some model of `f` has,
    /// in the order of their values (`false` first, the context's order
    /// of inputs), at most `cap`: the order one BDD variable per input
    /// lists them in, also where location groups are codes.
    pub fn cstates(&self, f: &M::Bdd, copy: usize, cap: usize) -> Result<Vec<CState>, RepairError> {
        let vars = self.c(copy);
        let here = self.project(f, vars)?;
        if !self.controls.has_codes() {
            return Ok(self.minterms(&here, vars, cap)?.into_iter().map(CState).collect());
        }
        let all = self.minterms(&here, vars, cap.max(MAX_LISTED))?;
        let mut out: Vec<CState> = all.iter().filter_map(|v| self.controls.decode(v)).collect();
        out.sort();
        out.truncate(cap);
        Ok(out)
    }

    /// A controllable state from values of [`Game::c`] (any copy).
    pub fn decode(&self, values: &[bool]) -> Option<CState> {
        self.controls.decode(values)
    }

    /// `forall/exists` helper: quantifies every variable not in `keep`.
    pub fn project(&self, f: &M::Bdd, keep: &[u32]) -> Result<M::Bdd, RepairError> {
        let keep: BTreeSet<u32> = keep.iter().copied().collect();
        let drop: Vec<u32> = (0..self.m().num_vars()).filter(|v| !keep.contains(v)).collect();
        let vs = self.m().varset(&drop)?;
        Ok(self.m().exists(f, &vs)?)
    }

    /// All assignments of `vars` extending to a model of `f`, smallest
    /// first in the order of `vars` (never in hash or BDD level order), at
    /// most `cap`.
    pub fn minterms(&self, f: &M::Bdd, vars: &[u32], cap: usize) -> Result<Vec<Vec<bool>>, RepairError> {
        let m = self.m();
        let mut rest = f.clone();
        let mut out = Vec::new();
        while out.len() < cap {
            let Some(vals) = m.cube_values(&rest, vars)? else { break };
            let lits: Vec<(u32, bool)> = vars.iter().copied().zip(vals.iter().copied()).collect();
            let c = m.cube(&lits)?;
            rest = m.and(&rest, &m.not(&c)?)?;
            out.push(vals);
        }
        Ok(out)
    }

    fn formula_bdd(&self, fs: &[Formula]) -> Result<M::Bdd, RepairError> {
        conjoin_formulas(&self.enc, fs, &mut mend_logic::NodeMap::default())
    }

    /// The full environment and system transition relations with the
    /// drafts in their slots (an empty slot can never be selected).
    pub fn transitions(&self, drafts: &Drafts) -> Result<(M::Bdd, M::Bdd), RepairError> {
        let (env, sys_nh) = self.skill_relations(drafts)?;
        let m = self.m();
        Ok((m.and(&env, &self.env_hard)?, m.and(&sys_nh, &self.sys_hard)?))
    }

    /// [`Game::transitions`] with the system relation as `now & step`
    /// (`now` the hard constraints over the current state).
    pub fn transitions_parts(&self, drafts: &Drafts) -> Result<Parts<M::Bdd>, RepairError> {
        let (env, sys_nh) = self.skill_relations(drafts)?;
        let m = self.m();
        Ok(Parts {
            env: m.and(&env, &self.env_hard)?,
            now: self.sys_hard_now.clone(),
            step: m.and(&sys_nh, &self.sys_hard_step)?,
        })
    }

    /// The skill parts only: the skill assumptions and the skills' system
    /// lines, without the hard constraints.
    pub fn skill_relations(&self, drafts: &Drafts) -> Result<(M::Bdd, M::Bdd), RepairError> {
        let m = self.m();
        let mut env = self.env_nh0.clone();
        let mut sys = self.sys_nh0.clone();
        let empty = Shape::default();
        for (k, d) in drafts.iter().enumerate().take(self.slots.len()) {
            let shape = d.as_ref().map_or(&empty, |d| &d.shape);
            let (e, s) = self.slot_relations(k, shape)?;
            env = m.and(&env, &e)?;
            sys = m.and(&sys, &s)?;
        }
        Ok((env, sys))
    }

    /// The skill assumption and system lines of slot `k` holding `shape`.
    /// A search checks many drafts that differ in one slot, so each slot's
    /// translations are kept (spelling every controllable input of every
    /// state, they cost more than a realizability check of a large grid).
    fn slot_relations(&self, k: usize, shape: &Shape) -> Result<(M::Bdd, M::Bdd), RepairError> {
        let key = (k, shape.clone());
        if let Some(r) = self.slot_cache.borrow().get(&key) {
            return Ok(r.clone());
        }
        let var = self.slots[k].var;
        let env = self.formula_bdd(&env_lines(&self.ctx, var, shape))?;
        let sys = self.formula_bdd(&sys_lines(&self.ctx, var, shape))?;
        let mut cache = self.slot_cache.borrow_mut();
        if cache.len() >= MAX_CACHED_SLOTS {
            cache.clear();
        }
        cache.insert(key, (env.clone(), sys.clone()));
        Ok((env, sys))
    }

    /// States where the environment has a legal move.
    pub fn env_moves(&self, tenv: &M::Bdd) -> Result<M::Bdd, RepairError> {
        Ok(self.m().exists(tenv, &self.enc.post_in)?)
    }

    /// cox(S) = [forall x'. T_env -> exists y'. T_sys & S'] & [exists x'. T_env]
    /// for T_sys = `sys_hard_now & tsys`: the hard constraints over the
    /// current state are put on the result instead of the relation, so
    /// `tsys` may be the whole relation or only its `step` part.
    pub fn cox(&self, tenv: &M::Bdd, tsys: &M::Bdd, moves: &M::Bdd, s: &M::Bdd) -> Result<M::Bdd, RepairError> {
        let m = self.m();
        let sp = self.enc.swap(s)?;
        let some = m.and_exists(tsys, &sp, &self.enc.post_out)?;
        let all = m.imp_forall(tenv, &some, &self.enc.post_in)?;
        let out = m.and(&m.and(&all, moves)?, &self.sys_hard_now)?;
        // The game never leaves the care set (see `reachable_somehow`).
        match &self.enc.care {
            Some(c) => Ok(m.and(&out, c)?),
            None => Ok(out),
        }
    }

    /// The GR(1) fixpoint of env_repair (see the module comment).
    pub fn solve(&self, tenv: &M::Bdd, tsys: &M::Bdd) -> Result<GameResult<M::Bdd>, RepairError> {
        let m = self.m();
        let moves = self.env_moves(tenv)?;
        let not_a: Vec<M::Bdd> = self.env_goals.iter().map(|a| m.not(a)).collect::<Result<_, _>>()?;
        let mut z = self.enc.care.clone().unwrap_or_else(|| m.tt());
        loop {
            let z_start = z.clone();
            for (j, goal) in self.goals.iter().enumerate() {
                let live = m.and(goal, &self.cox(tenv, tsys, &moves, &z)?)?;
                if m.is_false(&live) {
                    return Ok(GameResult { z, failed_goal: Some(j) });
                }
                let mut y = m.ff();
                loop {
                    let start = m.or(&live, &self.cox(tenv, tsys, &moves, &y)?)?;
                    let mut next = m.ff();
                    for na in &not_a {
                        let mut x = z.clone();
                        loop {
                            let stay = m.and(na, &self.cox(tenv, tsys, &moves, &x)?)?;
                            let xn = m.or(&start, &stay)?;
                            if xn == x {
                                break;
                            }
                            x = xn;
                        }
                        next = m.or(&next, &x)?;
                    }
                    if next == y {
                        break;
                    }
                    y = next;
                }
                z = y;
            }
            if z == z_start {
                return Ok(GameResult { z, failed_goal: None });
            }
        }
    }

    /// Least fixpoint of W | cox(W) from `z`.
    pub fn attractor(&self, tenv: &M::Bdd, tsys: &M::Bdd, z: &M::Bdd) -> Result<M::Bdd, RepairError> {
        let m = self.m();
        let moves = self.env_moves(tenv)?;
        let mut w = z.clone();
        loop {
            let next = m.or(&w, &self.cox(tenv, tsys, &moves, &w)?)?;
            if next == w {
                return Ok(w);
            }
            w = next;
        }
    }

    /// For each system goal, the states that can force a visit to it with
    /// the drafts (the attractor of env_repair's game, from the goal), with
    /// the system relation kept apart as `sys_hard_now & step`.
    pub fn goal_attractors(&self, drafts: &Drafts) -> Result<Vec<M::Bdd>, RepairError> {
        let parts = self.transitions_parts(drafts)?;
        self.goals.iter().map(|goal| self.attractor(&parts.env, &parts.step, goal)).collect()
    }

    /// The attractor of system goal `j` alone (see [`Game::goal_attractors`]).
    pub fn goal_attractor(&self, drafts: &Drafts, j: usize) -> Result<M::Bdd, RepairError> {
        let parts = self.transitions_parts(drafts)?;
        let goal = self.goals.get(j).ok_or_else(|| RepairError::Internal(format!("no system goal #{j}")))?;
        self.attractor(&parts.env, &parts.step, goal)
    }

    /// Whether every admissible initial input has a winning start in `z`.
    pub fn covers_init(&self, z: &M::Bdd) -> Result<bool, RepairError> {
        Ok(self.enc.check_initial(z, Semantics::Standard)?)
    }

    /// Slugs' cooperative realizability (what the recovery pipeline
    /// resynthesizes with) with the drafts in their slots, on this manager.
    pub fn realizable(&mut self, drafts: &Drafts) -> Result<bool, RepairError> {
        self.with_floor(|g, floor| g.realizable_above(drafts, floor, None))
    }

    /// Runs `f` with the floor's iterates (see [`Game::decide_floor`]).
    fn with_floor<T>(&mut self, f: impl FnOnce(&mut Self, Option<&Iterates<M::Bdd>>) -> T) -> T {
        let floor = self.floor.take();
        let r = f(self, floor.as_ref());
        self.floor = floor;
        r
    }

    /// [`Game::realizable`] with the fixpoints started from the iterates of
    /// a game with at most these drafts (`below`; see
    /// `Encoding::decide_cooperative_above`), writing this game's to `record`.
    pub fn realizable_above(
        &mut self,
        drafts: &Drafts,
        below: Option<&Iterates<M::Bdd>>,
        record: Option<&mut Iterates<M::Bdd>>,
    ) -> Result<bool, RepairError> {
        let (env, sys_nh) = self.skill_relations(drafts)?;
        let m = self.m();
        let tenv = m.and(&env, &self.env_hard)?;
        let step = m.and(&sys_nh, &self.sys_hard_step)?;
        let now = self.sys_hard_now.clone();
        self.cooperative_parts(&tenv, &now, &step, below, record)
    }

    /// Decides the spec without new skills and keeps its iterates as the
    /// starting point of every later check (each has at least its options).
    pub fn decide_floor(&mut self) -> Result<bool, RepairError> {
        let mut floor = Iterates::default();
        let empty: Drafts = vec![None; self.slots.len()];
        let r = self.realizable_above(&empty, None, Some(&mut floor))?;
        self.floor = Some(floor);
        Ok(r)
    }

    /// The iterates of the game with `drafts` (for checks of additions to them).
    pub fn iterates(&mut self, drafts: &Drafts) -> Result<Iterates<M::Bdd>, RepairError> {
        let mut out = Iterates::default();
        self.with_floor(|g, floor| g.realizable_above(drafts, floor, Some(&mut out)))?;
        Ok(out)
    }

    /// [`Game::realizable`] of relations `solve` has seen already.
    pub fn cooperative(&mut self, tenv: &M::Bdd, tsys: &M::Bdd) -> Result<bool, RepairError> {
        let now = self.sys_hard_now.clone();
        self.with_floor(|g, floor| g.cooperative_parts(tenv, &now, tsys, floor, None))
    }

    /// The system relation is `now & step`. Candidates that fail mostly
    /// fail on the same goal, so the goal that failed last is tried first
    /// (this changes only how soon a "no" is known).
    fn cooperative_parts(
        &mut self,
        tenv: &M::Bdd,
        now: &M::Bdd,
        step: &M::Bdd,
        below: Option<&Iterates<M::Bdd>>,
        record: Option<&mut Iterates<M::Bdd>>,
    ) -> Result<bool, RepairError> {
        let relation = EnvRelation::single(tenv.clone(), &self.enc.post_in);
        let env = std::mem::replace(&mut self.enc.env, relation);
        let sys_now = std::mem::replace(&mut self.enc.sys_now, now.clone());
        let sys_step = std::mem::replace(&mut self.enc.sys_step, step.clone());
        let d = if self.cooperative {
            self.enc.decide_cooperative_above(Semantics::Standard, self.last_failed_goal, below, record)
        } else {
            // The standard game keeps no iterates to warm-start from.
            self.enc.solve_standard().and_then(|sol| {
                let realizable = self.enc.check_initial(&sol.winning, Semantics::Standard)?;
                Ok(mend_synth::decide::Decision { realizable, failed_goal: None })
            })
        };
        self.enc.env = env;
        self.enc.sys_now = sys_now;
        self.enc.sys_step = sys_step;
        let d = d?;
        if d.failed_goal.is_some() {
            self.last_failed_goal = d.failed_goal;
        }
        Ok(d.realizable)
    }

    /// The shape a skill (original or slot) has under `drafts`.
    pub fn shape_of<'a>(&'a self, skill: VarId, drafts: &'a Drafts) -> Option<&'a Shape> {
        if let Some(i) = self.originals.iter().position(|o| *o == skill) {
            return Some(&self.original_shapes[i]);
        }
        let i = self.slots.iter().position(|s| s.var == skill)?;
        drafts[i].as_ref().map(|d| &d.shape)
    }

    /// Skills that may be edited in a repair of type `t`: originals of the
    /// type while a slot of the type is free, and the drafts of the type.
    pub fn modifiable(&self, t: usize, drafts: &Drafts) -> Vec<VarId> {
        let free = self.slots.iter().zip(drafts).any(|(s, d)| s.type_idx == t && d.is_none());
        let mut out: Vec<VarId> = if free {
            self.originals.iter().copied().filter(|o| self.ctx.type_of(*o) == Some(t)).collect()
        } else {
            Vec::new()
        };
        out.extend(self.slots.iter().zip(drafts).filter(|(s, d)| s.type_idx == t && d.is_some()).map(|(s, _)| s.var));
        out
    }

    /// `/\ (v_a <-> v_b)` over controllable inputs outside type `t`'s
    /// symbols (`None`: all controllable inputs).
    pub fn stays(&self, t: Option<usize>, a: usize, b: usize) -> Result<M::Bdd, RepairError> {
        let ctl = &self.ctx.controllable;
        let kept = |k: usize| !t.is_some_and(|t| self.ctx.types[t].symbols.contains(&ctl[k]));
        self.controls.equal(&self.enc, ctl, kept, a, b)
    }

    /// [`Controls::equal`] on this game's encoding.
    pub(crate) fn controls_equal(
        &self,
        kept: impl Fn(usize) -> bool,
        a: usize,
        b: usize,
    ) -> Result<M::Bdd, RepairError> {
        self.controls.equal(&self.enc, &self.ctx.controllable, kept, a, b)
    }

    /// The binary group holding controllable input `k`, if any.
    pub(crate) fn control_group(&self, k: usize) -> Option<usize> {
        self.controls.group_of(k)
    }

    /// Decodes the active output of a candidate.
    pub fn active(&self, ys: &[bool]) -> Option<VarId> {
        let mut on = self.outputs.iter().zip(ys).filter(|(_, b)| **b).map(|(o, _)| *o);
        let first = on.next()?;
        on.next().is_none().then_some(first)
    }

    /// The text of a formula of the original spec.
    pub fn text(&self, f: &Formula) -> String {
        mend_logic::print::formula_to_structured(f, &self.spec.vars)
    }

    /// Satisfying states of `f` over (x, y) as lists of true inputs.
    pub fn example_states(&self, f: &M::Bdd, cap: usize) -> Result<Vec<Vec<String>>, RepairError> {
        let vars = self.inputs(0);
        let valid = self.m().and(f, &self.enc.valid)?;
        let states = self.minterms(&self.project(&valid, &vars)?, &vars, cap)?;
        Ok(states
            .into_iter()
            .map(|s| {
                let values = self.enc.decode(&vars, &s);
                self.enc
                    .order
                    .iter()
                    .zip(values)
                    .filter(|(v, b)| *b == Some(true) && self.spec.vars.kind(**v) == VarKind::Input)
                    .map(|(v, _)| self.spec.vars.name(*v).to_string())
                    .collect()
            })
            .collect())
    }

    /// Whether some transition of `shape` breaks `[NOT_ALLOWED_REPAIR]`
    /// for every value of the uncontrollable inputs.
    pub fn breaks_nar(&self, shape: &Shape) -> Result<bool, RepairError> {
        let m = self.m();
        for (p, q) in shape.transitions() {
            let t = m.and(&self.cstate(p, 0)?, &self.cstate(q, 1)?)?;
            if m.is_false(&m.and(&t, &self.nar)?) {
                return Ok(true);
            }
        }
        Ok(false)
    }
}
