//! The repair game on one BDD manager: the spec is encoded once with spare
//! output variables ("slots") for the skills repair may add, so editing a
//! skill only rebuilds its few formulas, never the encoding.
//!
//! The game is env_repair's, not Slugs': the controllable predecessor also
//! demands that the environment have a legal move, the outer fixpoint
//! updates Z after every goal, and it stops at the first goal that cannot
//! be reached at all (that goal is what repair works on).

use super::context::SkillContext;
use super::skills::{add_skills, env_lines, sys_lines, Addition, CState, Shape};
use super::RepairError;
use mend_bdd::{BddManager, BddOptions};
use mend_logic::{Formula, Node, Section, Spec, VarId, VarKind};
use mend_synth::decide::Iterates;
use mend_synth::{Encoding, OrderChoice, Semantics};
use std::collections::{BTreeSet, HashMap};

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
    /// BDD variables of the controllable inputs, per copy (x, x', x'').
    pub c: [Vec<u32>; 3],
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
}

impl<M: BddManager> Game<M> {
    /// Encodes `spec` with `slots_per_type` spare skills per type. `cc` and
    /// `nar` are the repair constraints over (x, x') (the caller has already
    /// dropped the lines it replaces by the repair type's own).
    pub fn new(
        spec: &Spec,
        ctx: &SkillContext,
        slots_per_type: usize,
        cc: &[Formula],
        nar: &[Formula],
        bdd: &BddOptions,
    ) -> Result<Self, RepairError> {
        let (aug, slots) = with_slots(spec, ctx, slots_per_type)?;
        let enc: Encoding<M> = Encoding::new(&aug, bdd, &OrderChoice::Heuristic)?;
        let originals = spec.vars.of_kind(VarKind::Output);
        let outputs = aug.vars.of_kind(VarKind::Output);
        let bv = |v: VarId, p: u8| enc.bdd_var(mend_logic::Lit { var: v, primes: p });
        let c = [0u8, 1, 2].map(|p| ctx.controllable.iter().map(|v| bv(*v, p)).collect::<Vec<u32>>());
        let y0 = outputs.iter().map(|v| bv(*v, 0)).collect();
        let rel = Relations::encode(&enc, &aug, spec, cc, nar)?;
        let ren = Renamings::new(&enc, &aug, &outputs)?;
        let init = enc.mgr.and(&enc.init_env, &enc.init_sys)?;
        let mut g = Game {
            spec: aug,
            ctx: ctx.clone(),
            slots,
            originals,
            outputs,
            c,
            y0,
            sys_hard: enc.mgr.and(&rel.sys_hard_now, &rel.sys_hard_step)?,
            env_hard: rel.env_hard,
            sys_hard_now: rel.sys_hard_now,
            sys_hard_step: rel.sys_hard_step,
            env_nh0: rel.env_nh0,
            sys_nh0: rel.sys_nh0,
            cc: rel.cc,
            nar: rel.nar,
            goals: enc.sys_goals.clone(),
            env_goals: enc.env_goals.clone(),
            init,
            up: ren.up,
            one_two: ren.one_two,
            zero_two: ren.zero_two,
            state_to_two: ren.state_to_two,
            original_shapes: Vec::new(),
            last_failed_goal: None,
            floor: None,
            enc,
        };
        g.enc.care = g.reachable_somehow(mend_synth::REACHABLE_MAX_NODES)?;
        g.original_shapes = g.originals.clone().iter().map(|s| g.extract_shape(*s)).collect::<Result<_, _>>()?;
        Ok(g)
    }

    /// The states reachable from the initial ones when any output may be
    /// on and the controllable inputs may change in any way the hard
    /// assumptions and constraints allow: every transition of every draft
    /// lies in that relation, so the game never leaves this set, whatever
    /// skills are added. Fixpoints computed inside it stay small: outside
    /// it the obstacles stand anywhere, inside only where they are now.
    /// Given up on (`None`) past `max_nodes` nodes.
    fn reachable_somehow(&self, max_nodes: usize) -> Result<Option<M::Bdd>, RepairError> {
        let trans = self.m().and(&self.env_hard, &self.sys_hard_step)?;
        self.enc.reach_forward(&self.init, &self.sys_hard_now, &trans, max_nodes, |_| Ok::<_, RepairError>(true))
    }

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
        self.spec.vars.of_kind(VarKind::Input).iter().map(|v| self.var(*v, primes)).collect()
    }

    pub fn none_active(&self, primes: u8) -> Result<M::Bdd, RepairError> {
        let lits: Vec<(u32, bool)> = self.outputs.iter().map(|o| (self.var(*o, primes), false)).collect();
        Ok(self.m().cube(&lits)?)
    }

    pub fn cstate(&self, s: &CState, copy: usize) -> Result<M::Bdd, RepairError> {
        let lits: Vec<(u32, bool)> = self.c[copy].iter().copied().zip(s.0.iter().copied()).collect();
        Ok(self.m().cube(&lits)?)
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
        conjoin_formulas(&self.enc, fs, &mut HashMap::new())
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
        for (slot, d) in self.slots.iter().zip(drafts) {
            let shape = d.as_ref().map_or(&empty, |d| &d.shape);
            env = m.and(&env, &self.formula_bdd(&env_lines(&self.ctx, slot.var, shape))?)?;
            sys = m.and(&sys, &self.formula_bdd(&sys_lines(&self.ctx, slot.var, shape))?)?;
        }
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
        let env = std::mem::replace(&mut self.enc.safety_env, tenv.clone());
        let sys_now = std::mem::replace(&mut self.enc.sys_now, now.clone());
        let sys_step = std::mem::replace(&mut self.enc.sys_step, step.clone());
        let d = self.enc.decide_cooperative_above(Semantics::Standard, self.last_failed_goal, below, record);
        self.enc.safety_env = env;
        self.enc.sys_now = sys_now;
        self.enc.sys_step = sys_step;
        let d = d?;
        if d.failed_goal.is_some() {
            self.last_failed_goal = d.failed_goal;
        }
        Ok(d.realizable)
    }

    fn to_cstate(v: Vec<bool>) -> CState {
        CState(v)
    }

    /// An existing skill as an explicit graph: where its assumption
    /// constrains the next state, the outcomes it allows (within the hard
    /// assumptions, so frame axioms fix what it does not move), and where it
    /// can be selected while no skill runs.
    fn extract_shape(&self, skill: VarId) -> Result<Shape, RepairError> {
        let m = self.m();
        let ys = self.only(skill, 0)?;
        let base = m.and(&ys, &self.env_hard)?;
        let constrained = m.and(&base, &m.not(&self.env_nh0)?)?;
        let pres = self.minterms(&self.project(&constrained, &self.c[0])?, &self.c[0], usize::MAX)?;
        // The allowed steps over the controllable inputs only, projected
        // once: a pre-state's outcomes are then a cofactor of a small BDD.
        let both: Vec<u32> = self.c[0].iter().chain(&self.c[1]).copied().collect();
        let allowed = self.project(&m.and(&base, &self.env_nh0)?, &both)?;
        let sel = m.and(&m.and(&self.none_active(0)?, &self.only(skill, 1)?)?, &self.sys_nh0)?;
        let selectable = self.project(&sel, &self.c[1])?;
        let c0 = self.m().varset(&self.c[0])?;
        let mut shape = Shape::default();
        for p in pres {
            let p = Self::to_cstate(p);
            let from = m.and_exists(&allowed, &self.cstate(&p, 0)?, &c0)?;
            let posts = self.minterms(&from, &self.c[1], usize::MAX)?;
            if posts.is_empty() {
                continue;
            }
            if !m.is_false(&m.and(&selectable, &self.cstate(&p, 1)?)?) {
                shape.init.insert(p.clone());
            }
            shape.trans.insert(p, posts.into_iter().map(Self::to_cstate).collect());
        }
        Ok(shape)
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
        let m = self.m();
        let mut acc = m.tt();
        for (i, v) in self.ctx.controllable.iter().enumerate() {
            if t.is_some_and(|t| self.ctx.types[t].symbols.contains(v)) {
                continue;
            }
            let e = m.iff(&m.var(self.c[a][i])?, &m.var(self.c[b][i])?)?;
            acc = m.and(&acc, &e)?;
        }
        Ok(acc)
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
        let inputs = self.spec.vars.of_kind(VarKind::Input);
        let vars: Vec<u32> = inputs.iter().map(|v| self.var(*v, 0)).collect();
        let states = self.minterms(&self.project(f, &vars)?, &vars, cap)?;
        Ok(states
            .into_iter()
            .map(|s| {
                inputs.iter().zip(s).filter(|(_, b)| *b).map(|(v, _)| self.spec.vars.name(*v).to_string()).collect()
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

/// `spec` with `slots_per_type` empty new skills of each type that has a
/// skill to copy, and those slots.
fn with_slots(spec: &Spec, ctx: &SkillContext, slots_per_type: usize) -> Result<(Spec, Vec<Slot>), RepairError> {
    let empty = Shape::default();
    let mut names = Vec::new();
    let mut plan = Vec::new();
    for (t, ty) in ctx.types.iter().enumerate() {
        let Some(template) = ty.skills.first() else { continue };
        for k in 0..slots_per_type {
            names.push(format!("mend_repair_slot_{t}_{k}"));
            plan.push((t, *template));
        }
    }
    let adds: Vec<Addition> =
        names.iter().zip(&plan).map(|(n, (_, tpl))| Addition { name: n, template: *tpl, shape: &empty }).collect();
    let (aug, slot_vars) = add_skills(spec, ctx, &adds)?;
    let slots = slot_vars.iter().zip(&plan).map(|(v, (t, _))| Slot { var: *v, type_idx: *t }).collect();
    Ok((aug.lowered(), slots))
}

/// The conjunction of `fs` on `enc` (`memo` shares subformulas between
/// calls).
fn conjoin_formulas<'f, M: BddManager>(
    enc: &Encoding<M>,
    fs: impl IntoIterator<Item = &'f Formula>,
    memo: &mut HashMap<*const Node, M::Bdd>,
) -> Result<M::Bdd, RepairError> {
    let mut parts = Vec::new();
    for f in fs {
        parts.push(enc.formula(f, memo)?);
    }
    Ok(enc.conjoin(parts)?)
}

/// The game's fixed relations: the hard parts of the spec with the slots,
/// the skill parts of the spec without them, and the repair constraints.
struct Relations<B> {
    env_hard: B,
    sys_hard_now: B,
    sys_hard_step: B,
    env_nh0: B,
    sys_nh0: B,
    cc: B,
    nar: B,
}

impl<B> Relations<B> {
    /// `aug` is `spec` with the slots, lowered.
    fn encode<M: BddManager<Bdd = B>>(
        enc: &Encoding<M>,
        aug: &Spec,
        spec: &Spec,
        cc: &[Formula],
        nar: &[Formula],
    ) -> Result<Self, RepairError> {
        let mut memo = HashMap::new();
        let lowered_orig = spec.lowered();
        let sys_hard = lines(aug, Section::SysTransHard);
        Ok(Relations {
            env_hard: conjoin_formulas(enc, lines(aug, Section::EnvTransHard), &mut memo)?,
            sys_hard_now: conjoin_formulas(enc, sys_hard.iter().copied().filter(|f| f.max_primes() == 0), &mut memo)?,
            sys_hard_step: conjoin_formulas(enc, sys_hard.iter().copied().filter(|f| f.max_primes() > 0), &mut memo)?,
            env_nh0: conjoin_formulas(enc, lines(&lowered_orig, Section::EnvTrans), &mut memo)?,
            sys_nh0: conjoin_formulas(enc, lines(&lowered_orig, Section::SysTrans), &mut memo)?,
            cc: conjoin_formulas(enc, cc, &mut memo)?,
            nar: conjoin_formulas(enc, nar, &mut memo)?,
        })
    }
}

/// The formulas of one section of `spec`.
fn lines(spec: &Spec, sec: Section) -> Vec<&Formula> {
    spec.formulas(sec).map(|f| &f.formula).collect()
}

/// The renamings between the copies x, x', x'' of the inputs.
struct Renamings<R> {
    up: R,
    one_two: R,
    zero_two: R,
    state_to_two: R,
}

impl<R> Renamings<R> {
    fn new<M: BddManager<Renaming = R>>(enc: &Encoding<M>, aug: &Spec, outputs: &[VarId]) -> Result<Self, RepairError> {
        let m = &enc.mgr;
        let bv = |v: VarId, p: u8| enc.bdd_var(mend_logic::Lit { var: v, primes: p });
        let inputs = aug.vars.of_kind(VarKind::Input);
        let ren = |pairs: Vec<(u32, u32)>| m.renaming(&pairs);
        Ok(Renamings {
            up: ren(inputs.iter().flat_map(|v| [(bv(*v, 0), bv(*v, 1)), (bv(*v, 1), bv(*v, 2))]).collect())?,
            one_two: ren(inputs.iter().map(|v| (bv(*v, 1), bv(*v, 2))).collect())?,
            zero_two: ren(inputs.iter().map(|v| (bv(*v, 0), bv(*v, 2))).collect())?,
            state_to_two: ren(inputs
                .iter()
                .map(|v| (bv(*v, 0), bv(*v, 2)))
                .chain(outputs.iter().map(|v| (bv(*v, 0), bv(*v, 1))))
                .collect())?,
        })
    }
}
