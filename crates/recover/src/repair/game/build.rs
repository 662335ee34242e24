//! Building the repair game: the spec with spare slots, its relations and
//! renamings encoded once, the care set, and the existing skills as graphs.

use super::{Controls, Game, Slot};
use crate::repair::context::SkillContext;
use crate::repair::skills::{add_skills, Addition, Shape};
use crate::repair::RepairError;
use mend_bdd::{BddManager, BddOptions};
use mend_logic::NodeMap;
use mend_logic::{Formula, Section, Spec, VarId, VarKind};
use mend_synth::{Encoding, OrderChoice};

impl<M: BddManager> Game<M> {
    /// Encodes `spec` with `slots_per_type` spare skills per type. `cc` and
    /// `nar` are the repair constraints over (x, x') (the caller has already
    /// dropped the lines it replaces by the repair type's own); `codes`:
    /// large location groups are binary codes (see [`coded_groups`]).
    pub fn new(
        spec: &Spec,
        ctx: &SkillContext,
        slots_per_type: usize,
        cc: &[Formula],
        nar: &[Formula],
        bdd: &BddOptions,
        codes: bool,
    ) -> Result<Self, RepairError> {
        let (aug, slots) = with_slots(spec, ctx, slots_per_type)?;
        let groups = if codes { coded_groups(&aug, ctx) } else { Vec::new() };
        let enc: Encoding<M> = Encoding::without_safety(&aug, bdd, &OrderChoice::Heuristic, &groups)?;
        let originals = spec.vars.of_kind(VarKind::Output);
        let outputs = aug.vars.of_kind(VarKind::Output);
        let bv = |v: VarId, p: u8| enc.bdd_var(mend_logic::Lit { var: v, primes: p });
        let controls = Controls::new(&enc, &ctx.controllable)?;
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
            controls,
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
            cooperative: true,
            slot_cache: Default::default(),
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

    /// An existing skill as an explicit graph: where its assumption
    /// constrains the next state, the outcomes it allows (within the hard
    /// assumptions, so frame axioms fix what it does not move), and where it
    /// can be selected while no skill runs.
    fn extract_shape(&self, skill: VarId) -> Result<Shape, RepairError> {
        let m = self.m();
        let ys = self.only(skill, 0)?;
        let base = m.and(&ys, &self.env_hard)?;
        let constrained = m.and(&base, &m.not(&self.env_nh0)?)?;
        let pres = self.cstates(&constrained, 0, usize::MAX)?;
        // The allowed steps over the controllable inputs only, projected
        // once: a pre-state's outcomes are then a cofactor of a small BDD.
        let both: Vec<u32> = self.c(0).iter().chain(self.c(1)).copied().collect();
        let allowed = self.project(&m.and(&base, &self.env_nh0)?, &both)?;
        let sel = m.and(&m.and(&self.none_active(0)?, &self.only(skill, 1)?)?, &self.sys_nh0)?;
        let selectable = self.project(&sel, self.c(1))?;
        let c0 = self.m().varset(self.c(0))?;
        let mut shape = Shape::default();
        for p in pres {
            let from = m.and_exists(&allowed, &self.cstate(&p, 0)?, &c0)?;
            let posts = self.cstates(&from, 1, usize::MAX)?;
            if posts.is_empty() {
                continue;
            }
            if !m.is_false(&m.and(&selectable, &self.cstate(&p, 1)?)?) {
                shape.init.insert(p.clone());
            }
            shape.trans.insert(p, posts.into_iter().collect());
        }
        Ok(shape)
    }
}

/// The location groups the game holds as binary codes: those the solver
/// would code (`mend_synth::binary_groups`) whose members are all
/// controllable or all not, since a controllable state lists the
/// controllable members one by one.
fn coded_groups(aug: &Spec, ctx: &SkillContext) -> Vec<Vec<VarId>> {
    let ctl: std::collections::BTreeSet<VarId> = ctx.controllable.iter().copied().collect();
    mend_synth::binary_groups(aug)
        .into_iter()
        .filter(|g| g.iter().all(|v| ctl.contains(v)) || g.iter().all(|v| !ctl.contains(v)))
        .collect()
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
pub(super) fn conjoin_formulas<'f, M: BddManager>(
    enc: &Encoding<M>,
    fs: impl IntoIterator<Item = &'f Formula>,
    memo: &mut NodeMap<M::Bdd>,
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
        let mut memo = NodeMap::default();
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
        // Inputs by the slots that hold them (a location group's code bits).
        let inputs = enc.slots_of(&aug.vars.of_kind(VarKind::Input));
        let sv = |s: &u32, p: u32| s * mend_synth::COPIES + p;
        let ren = |pairs: Vec<(u32, u32)>| m.renaming(&pairs);
        Ok(Renamings {
            up: ren(inputs.iter().flat_map(|s| [(sv(s, 0), sv(s, 1)), (sv(s, 1), sv(s, 2))]).collect())?,
            one_two: ren(inputs.iter().map(|s| (sv(s, 1), sv(s, 2))).collect())?,
            zero_two: ren(inputs.iter().map(|s| (sv(s, 0), sv(s, 2))).collect())?,
            state_to_two: ren(inputs
                .iter()
                .map(|s| (sv(s, 0), sv(s, 2)))
                .chain(outputs.iter().map(|v| (bv(*v, 0), bv(*v, 1))))
                .collect())?,
        })
    }
}
