//! Encoding a [`Spec`] into BDDs: variable numbering, the formula
//! translation, and the prepared variable sets and renamings every fixpoint
//! needs.

use crate::codec::{Codec, Place};
use crate::env_relation::{EnvRelation, CLUSTER_NODES};
use crate::order::{slugs_order, variable_order, OrderChoice};
use crate::SynthError;
use mend_bdd::{BddManager, BddOptions};
use mend_logic::NodeMap;
use mend_logic::{BinOp, Formula, Lit, Node, Section, Spec, VarId, VarKind};
use std::collections::HashMap;

mod reach;

/// BDD variables per Boolean spec variable: x, x' and x'' (the last is
/// used by repair; unused variables cost no nodes).
pub const COPIES: u32 = 3;

/// A spec encoded over one BDD manager.
pub struct Encoding<M: BddManager> {
    /// The manager every BDD of the encoding lives in.
    pub mgr: M,
    /// Spec variables in Slugs' declaration order (slugsin: file order;
    /// structured formats: inputs, then outputs, as Slugs' compiler writes
    /// them): the spec positions. In a plain encoding ([`Encoding::new`])
    /// position `k` is slot `k`; slot `s` owns BDD variables `3s`, `3s+1`,
    /// `3s+2`. [`Encoding::compact`] gives large location groups binary
    /// codes over a few slots instead (`crate::codec`).
    pub order: Vec<VarId>,
    /// Spec variable names, by position.
    pub names: Vec<String>,
    /// Input or output, by position.
    pub kinds: Vec<VarKind>,
    position: HashMap<VarId, u32>,
    pub(crate) codec: Codec,
    /// The states whose binary group codes are all some member's (TRUE in
    /// a plain encoding): sets of states are cut to it before their states
    /// are listed.
    pub valid: M::Bdd,
    /// Every x (current state).
    pub pre: M::VarSet,
    /// The current inputs.
    pub pre_in: M::VarSet,
    /// The current outputs.
    pub pre_out: M::VarSet,
    /// Every x' (next state).
    pub post: M::VarSet,
    /// The next inputs.
    pub post_in: M::VarSet,
    /// The next outputs.
    pub post_out: M::VarSet,
    /// Swaps x <-> x' for every variable.
    pub swap: M::Renaming,
    /// The BDD variables of x, by slot.
    pub pre_vars: Vec<u32>,
    /// The BDD variables of x', by slot.
    pub post_vars: Vec<u32>,
    /// theta_e, `[ENV_INIT]`.
    pub init_env: M::Bdd,
    /// theta_s, `[SYS_INIT]`.
    pub init_sys: M::Bdd,
    /// rho_e, `[ENV_TRANS]`, as clusters (see [`EnvRelation`]); the
    /// product itself is [`Encoding::safety_env`].
    pub env: EnvRelation<M>,
    /// The system safety rho_s as `sys_now & sys_step`: the formulas over
    /// the current state only, and the others. In the interleaved order a
    /// function of x times a function of x' can be as big as their sizes'
    /// product (the factory: 350 and 500 nodes, 26 000 together, and 3 ms
    /// to build), so the fixpoints keep the two apart and only
    /// [`Encoding::safety_sys`] multiplies them.
    pub sys_now: M::Bdd,
    /// The system safety formulas that read the next state.
    pub sys_step: M::Bdd,
    /// The environment liveness assumptions A_i (TRUE when there are none).
    pub env_goals: Vec<M::Bdd>,
    /// The system liveness guarantees G_j (TRUE when there are none).
    pub sys_goals: Vec<M::Bdd>,
    /// Fixpoints stop with a timeout error after this instant.
    pub deadline: Option<std::time::Instant>,
    /// The standard fixpoint's steps use `sys_step` whole, never split by
    /// the next outputs it determines (`crate::step_split`): the same
    /// results, for measuring the split.
    pub whole_step: bool,
    /// Live-node count above which a fixpoint asks to be interrupted for
    /// sifting (usize::MAX: never).
    pub(crate) reorder_at: std::cell::Cell<usize>,
    /// Live nodes after encoding or after the last sift.
    pub(crate) reorder_base: std::cell::Cell<usize>,
    /// How many more sifts a run may do.
    pub(crate) reorders_left: std::cell::Cell<u32>,
    /// A set of states closed under the transition relations that contains
    /// every initial state: the fixpoints (standard, cooperative and
    /// [`Encoding::decide_cooperative`]) compute inside it only (`None`: all
    /// states).
    pub care: Option<M::Bdd>,
    /// The BDDs of binary group members' literals made so far, by group,
    /// code and copy: a formula names a member many times (every skill
    /// state spells all of an object's places), and each cube costs a
    /// walk through the manager.
    member_literals: std::cell::RefCell<HashMap<(usize, u32, u8), M::Bdd>>,
}

/// Where a spec proposition lives among the BDD variables
/// ([`Encoding::holder`]); slot `s` owns BDD variables `COPIES * s + primes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holder {
    /// A slot of its own.
    Slot(u32),
    /// A member of binary group `group`: true when the group's bits spell
    /// `code` (most significant first).
    Member {
        /// The group (see [`Encoding::group_slots`]).
        group: usize,
        /// The member's code.
        code: u32,
    },
}

/// Apply cache entries at most for an encoding with binary groups.
const CODED_MAX_CACHE_ENTRIES: usize = 1 << 18;

/// Largest `sys_now` (in nodes) that is folded into `sys_step`.
const SMALL_NOW_NODES: usize = 16;

impl<M: BddManager> Encoding<M> {
    /// Encodes a spec, every variable a BDD variable of its own (with its
    /// primed copies); `levels` chooses the BDD variable order (x, x', x''
    /// of a variable always stay adjacent).
    pub fn new(spec: &Spec, opts: &BddOptions, levels: &OrderChoice) -> Result<Self, SynthError> {
        Self::with_binary_groups(spec, opts, levels, &[])
    }

    /// Encodes a spec as [`Encoding::new`] does, except that the large
    /// exactly-one location groups the spec's constraints allow it for are
    /// binary codes (`crate::codec`): the same game over the states that
    /// keep exactly one location per object, with far smaller BDDs.
    /// Valuations leave the encoding as the spec's own propositions
    /// (strategies, counterstrategies, explanations), but
    /// [`Encoding::bdd_var`] answers only for propositions outside the
    /// groups: see [`Encoding::is_plain`].
    pub fn compact(spec: &Spec, opts: &BddOptions, levels: &OrderChoice) -> Result<Self, SynthError> {
        Self::with_binary_groups(spec, opts, levels, &crate::binary_groups(spec))
    }

    /// [`Encoding::compact`] with the binary groups given: inputs only,
    /// each an exactly-one group that the spec keeps in every next state
    /// and starts in, as [`crate::binary_groups_of`] finds them (other
    /// groups give another game).
    pub fn with_binary_groups(
        spec: &Spec,
        opts: &BddOptions,
        levels: &OrderChoice,
        groups: &[Vec<VarId>],
    ) -> Result<Self, SynthError> {
        Self::build(spec, opts, levels, groups, true)
    }

    /// [`Encoding::with_binary_groups`] with the initial conditions and the
    /// liveness formulas only: the safety relations stay TRUE, for a caller
    /// that builds its own from the spec's lines (repair's game, which
    /// keeps the hard lines and the skills' apart; translating them twice
    /// cost a 10 x 10 warehouse's repair 25 ms).
    pub fn without_safety(
        spec: &Spec,
        opts: &BddOptions,
        levels: &OrderChoice,
        groups: &[Vec<VarId>],
    ) -> Result<Self, SynthError> {
        Self::build(spec, opts, levels, groups, false)
    }

    fn build(
        spec: &Spec,
        opts: &BddOptions,
        levels: &OrderChoice,
        groups: &[Vec<VarId>],
        safety: bool,
    ) -> Result<Self, SynthError> {
        let order = slugs_order(spec);
        let position: HashMap<VarId, u32> = order.iter().enumerate().map(|(i, v)| (*v, i as u32)).collect();
        let kinds: Vec<VarKind> = order.iter().map(|v| spec.vars.kind(*v)).collect();
        let codec = Codec::binary(spec, &order, &kinds, groups);
        let n = codec.slots();
        let mut opts = opts.clone();
        if !codec.is_plain() {
            // A workspace whose location groups are codes has few BDD
            // variables and small BDDs whatever its number of propositions
            // (a 10 x 10 warehouse spent 0.25 s of a 0.35 s synthesis
            // initialising 2^22 entries). Decided here, where the groups
            // are known, so they are found once.
            opts.apply_cache_capacity = opts.apply_cache_capacity.min(CODED_MAX_CACHE_ENTRIES);
        }
        if n > 0 {
            opts.initial_order = Some(Self::level_order(spec, levels, &position, &codec)?);
        }
        let mgr = M::new((n * COPIES).max(1), &opts)?;
        let names: Vec<String> = order.iter().map(|v| spec.vars.name(*v).to_string()).collect();
        let slot_kinds = &codec.slot_kinds;
        let sel = |copy: u32, kind: Option<VarKind>| -> Vec<u32> {
            (0..n).filter(|k| kind.is_none_or(|kd| slot_kinds[*k as usize] == kd)).map(|k| k * COPIES + copy).collect()
        };
        let pre_vars = sel(0, None);
        let post_vars = sel(1, None);
        let swap_pairs: Vec<(u32, u32)> =
            (0..n).flat_map(|k| [(k * COPIES, k * COPIES + 1), (k * COPIES + 1, k * COPIES)]).collect();
        let mut enc = Encoding {
            pre: mgr.varset(&pre_vars)?,
            pre_in: mgr.varset(&sel(0, Some(VarKind::Input)))?,
            pre_out: mgr.varset(&sel(0, Some(VarKind::Output)))?,
            post: mgr.varset(&post_vars)?,
            post_in: mgr.varset(&sel(1, Some(VarKind::Input)))?,
            post_out: mgr.varset(&sel(1, Some(VarKind::Output)))?,
            swap: mgr.renaming(&swap_pairs)?,
            init_env: mgr.tt(),
            init_sys: mgr.tt(),
            env: EnvRelation::single(mgr.tt(), &mgr.varset(&sel(1, Some(VarKind::Input)))?),
            sys_now: mgr.tt(),
            sys_step: mgr.tt(),
            env_goals: Vec::new(),
            sys_goals: Vec::new(),
            deadline: None,
            whole_step: false,
            reorder_at: std::cell::Cell::new(usize::MAX),
            reorders_left: std::cell::Cell::new(0),
            reorder_base: std::cell::Cell::new(0),
            care: None,
            member_literals: Default::default(),
            valid: mgr.tt(),
            pre_vars,
            post_vars,
            order,
            names,
            kinds,
            position,
            codec,
            mgr,
        };
        enc.valid = enc.valid_codes()?;
        enc.encode_sections(spec, safety)?;
        Ok(enc)
    }

    /// The BDD levels for `levels`: each slot's x, x', x'' in a row, the
    /// slots in the chosen order of their variables; the binary groups'
    /// bits where the first member comes, interleaved across the groups,
    /// most significant first (codes are compared with each other).
    fn level_order(
        spec: &Spec,
        levels: &OrderChoice,
        position: &HashMap<VarId, u32>,
        codec: &Codec,
    ) -> Result<Vec<u32>, SynthError> {
        let level_vars = variable_order(spec, levels)?;
        let mut slots = Vec::with_capacity(codec.slots() as usize);
        let mut groups_placed = false;
        for v in &level_vars {
            match codec.places[position[v] as usize] {
                Place::Slot(s) => slots.push(s),
                Place::Member { .. } if !groups_placed => {
                    groups_placed = true;
                    let width = codec.groups.iter().map(|g| g.bits.len()).max().unwrap_or(0);
                    for b in 0..width {
                        slots.extend(codec.groups.iter().filter_map(|g| g.bits.get(b)));
                    }
                }
                Place::Member { .. } => {}
            }
        }
        Ok(slots.iter().flat_map(|s| (0..COPIES).map(move |c| s * COPIES + c)).collect())
    }

    /// [`Encoding::valid`]: each group's code one of its members'.
    fn valid_codes(&self) -> Result<M::Bdd, SynthError> {
        let mut parts = Vec::with_capacity(self.codec.groups.len());
        for (g, group) in self.codec.groups.iter().enumerate() {
            let codes =
                group.members.iter().map(|(_, code)| self.code_cube(g, *code, 0)).collect::<Result<Vec<_>, _>>()?;
            parts.push(balanced(&self.mgr, codes, |a, b| self.mgr.or(a, b))?);
        }
        self.conjoin(parts)
    }

    /// The minterm of `code` over group `g`'s bits (copy `primes`).
    fn code_cube(&self, g: usize, code: u32, primes: u8) -> Result<M::Bdd, SynthError> {
        let lits: Vec<(u32, bool)> =
            self.codec.code_bits(g, code).into_iter().map(|(s, b)| (s * COPIES + primes as u32, b)).collect();
        Ok(self.mgr.cube(&lits)?)
    }

    /// Whether every variable is a BDD variable of its own, as
    /// [`Encoding::new`] makes them.
    pub fn is_plain(&self) -> bool {
        self.codec.is_plain()
    }

    /// The BDDs of the spec's sections, as Slugs' view of them has them.
    fn encode_sections(&mut self, spec: &Spec, safety: bool) -> Result<(), SynthError> {
        let lowered = spec.lowered();
        let mut memo = NodeMap::default();
        let mut conj = |enc: &Self, s: Section| -> Result<M::Bdd, SynthError> {
            let parts = lowered
                .slugs_view(s)
                .into_iter()
                .map(|f| enc.formula(&f.formula, &mut memo))
                .collect::<Result<_, _>>()?;
            enc.conjoin(parts)
        };
        self.init_env = conj(self, Section::EnvInit)?;
        self.init_sys = conj(self, Section::SysInit)?;
        if safety {
            self.encode_safety(&lowered, &mut memo)?;
        }
        self.env_goals = self.goals(&lowered, Section::EnvLiveness, &mut memo)?;
        self.sys_goals = self.goals(&lowered, Section::SysLiveness, &mut memo)?;
        Ok(())
    }

    /// The safety relations, as Slugs' view of the sections has them.
    fn encode_safety(&mut self, lowered: &Spec, memo: &mut NodeMap<M::Bdd>) -> Result<(), SynthError> {
        let parts = lowered
            .slugs_view(Section::EnvTrans)
            .into_iter()
            .map(|f| self.formula(&f.formula, memo))
            .collect::<Result<_, _>>()?;
        let post_in_vars = self.post_in_vars();
        self.env = EnvRelation::new(&self.mgr, parts, &post_in_vars, &self.post_in, CLUSTER_NODES)?;
        let (mut now, mut step) = (Vec::new(), Vec::new());
        for f in lowered.slugs_view(Section::SysTrans) {
            let b = self.formula(&f.formula, memo)?;
            if f.formula.max_primes() == 0 {
                now.push(b);
            } else {
                step.push(b);
            }
        }
        self.sys_now = self.conjoin(now)?;
        self.sys_step = self.conjoin(step)?;
        // A small `sys_now` cannot blow the product up: one relation is
        // cheaper in every step than two.
        if self.mgr.node_count(&self.sys_now) <= SMALL_NOW_NODES {
            self.sys_step = self.mgr.and(&self.sys_now, &self.sys_step)?;
            self.sys_now = self.mgr.tt();
        }
        Ok(())
    }

    /// The liveness formulas of a section; Slugs adds one TRUE goal to a
    /// side without liveness.
    fn goals(&self, lowered: &Spec, section: Section, memo: &mut NodeMap<M::Bdd>) -> Result<Vec<M::Bdd>, SynthError> {
        let mut goals = Vec::new();
        for f in lowered.formulas(section) {
            goals.push(self.formula(&f.formula, memo)?);
        }
        if goals.is_empty() {
            goals.push(self.mgr.tt());
        }
        Ok(goals)
    }

    /// The conjunction of many small BDDs, as a balanced tree: conjoining
    /// them one by one drags an intermediate product through constraints
    /// that are unrelated to each other (the factory's system relation
    /// peaked at 8x its final size that way). The result is the same BDD
    /// either way.
    pub fn conjoin(&self, parts: Vec<M::Bdd>) -> Result<M::Bdd, SynthError> {
        if parts.is_empty() {
            return Ok(self.mgr.tt());
        }
        balanced(&self.mgr, parts, |a, b| self.mgr.and(a, b))
    }

    /// rho_e, the conjunction of every environment safety formula (built
    /// on first use where the fixpoints keep it in clusters).
    pub fn safety_env(&self) -> Result<M::Bdd, SynthError> {
        self.env.whole(&self.mgr)
    }

    /// The BDD variables of the next-state inputs.
    pub fn post_in_vars(&self) -> Vec<u32> {
        (0..self.codec.slots())
            .filter(|k| self.codec.slot_kinds[*k as usize] == VarKind::Input)
            .map(|k| k * COPIES + 1)
            .collect()
    }

    /// rho_s, the conjunction of every system safety formula.
    pub fn safety_sys(&self) -> Result<M::Bdd, SynthError> {
        Ok(self.mgr.and(&self.sys_now, &self.sys_step)?)
    }

    /// Spec variable names from the top BDD level down (one per variable;
    /// its primed copies sit right below it; a binary group's members in
    /// code order where its first bit is).
    pub fn level_names(&self) -> Vec<String> {
        let mut owners: Vec<Vec<usize>> = vec![Vec::new(); self.codec.slots() as usize];
        for (k, p) in self.codec.places.iter().enumerate() {
            if let Place::Slot(s) = p {
                owners[*s as usize].push(k);
            }
        }
        for g in &self.codec.groups {
            let mut members = g.members.clone();
            members.sort_by_key(|(_, code)| *code);
            if let Some(first) = g.bits.first() {
                owners[*first as usize] = members.into_iter().map(|(k, _)| k).collect();
            }
        }
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        for v in self.mgr.order() {
            let s = (v / COPIES) as usize;
            if s < owners.len() && seen.insert(s) {
                out.extend(owners[s].iter().map(|k| self.names[*k].clone()));
            }
        }
        out
    }

    /// Number of Boolean spec variables.
    pub fn num_vars(&self) -> usize {
        self.order.len()
    }

    /// Number of slots: the BDD state variables (each with its primed
    /// copies); [`Encoding::num_vars`] in a plain encoding.
    pub fn num_slots(&self) -> usize {
        self.codec.slots() as usize
    }

    /// BDD variable of a spec variable occurrence. Only for variables
    /// that are a BDD variable of their own: every one in a plain encoding
    /// ([`Encoding::is_plain`]).
    ///
    /// # Panics
    /// On a member of a binary group of [`Encoding::compact`].
    pub fn bdd_var(&self, lit: Lit) -> u32 {
        match self.codec.places[self.position[&lit.var] as usize] {
            Place::Slot(s) => s * COPIES + lit.primes as u32,
            Place::Member { .. } => panic!("bdd_var of a variable encoded in a binary group"),
        }
    }

    /// The BDD of a spec variable occurrence (a member of a binary group:
    /// the minterm of its code).
    pub fn literal(&self, lit: Lit) -> Result<M::Bdd, SynthError> {
        match self.codec.places[self.position[&lit.var] as usize] {
            Place::Slot(s) => Ok(self.mgr.var(s * COPIES + lit.primes as u32)?),
            Place::Member { group, code } => {
                let key = (group, code, lit.primes);
                if let Some(b) = self.member_literals.borrow().get(&key) {
                    return Ok(b.clone());
                }
                let b = self.code_cube(group, code, lit.primes)?;
                self.member_literals.borrow_mut().insert(key, b.clone());
                Ok(b)
            }
        }
    }

    /// Where spec variable `v` is held: a slot of its own, or a code of a
    /// binary group ([`Encoding::group_slots`] gives the group's bits).
    pub fn holder(&self, v: VarId) -> Holder {
        match self.codec.places[self.position[&v] as usize] {
            Place::Slot(s) => Holder::Slot(s),
            Place::Member { group, code } => Holder::Member { group, code },
        }
    }

    /// The slots of binary group `group`'s bits, most significant first.
    pub fn group_slots(&self, group: usize) -> &[u32] {
        &self.codec.groups[group].bits
    }

    /// The slots that hold `vars` (a slot of its own, or every bit of a
    /// group a member of which is listed), each once, in order of first
    /// appearance.
    pub fn slots_of(&self, vars: &[VarId]) -> Vec<u32> {
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        for v in vars {
            let slots: &[u32] = match &self.codec.places[self.position[v] as usize] {
                Place::Slot(s) => std::slice::from_ref(s),
                Place::Member { group, .. } => &self.codec.groups[*group].bits,
            };
            out.extend(slots.iter().filter(|s| seen.insert(**s)));
        }
        out
    }

    /// The values of a cube's variables by spec position (`None`: not
    /// fixed by the cube), from its values over slot copy `vars` (pre or
    /// post, any subset, in slot order).
    pub fn decode(&self, vars: &[u32], values: &[bool]) -> Vec<Option<bool>> {
        let mut by_slot = vec![None; self.num_slots()];
        for (v, b) in vars.iter().zip(values) {
            by_slot[(*v / COPIES) as usize] = Some(*b);
        }
        self.codec.decode(&by_slot)
    }

    /// Number of states in `f` (over x, or over x, y: `f` must not read
    /// the primed copies) that keep every binary group at a member's code,
    /// counted as valuations of the spec's propositions. On a plain
    /// encoding the same count is [`Encoding::count_states`] of `f` and
    /// every group's exactly-one constraint.
    pub fn count_states(&self, f: &M::Bdd) -> Result<f64, SynthError> {
        let total = self.mgr.num_vars();
        let g = self.mgr.and(f, &self.valid)?;
        Ok(self.mgr.sat_count(&g, total) / 2f64.powi(total as i32 - self.num_slots() as i32))
    }

    /// Translates a formula whose integer comparisons have been lowered.
    /// Shared sub-formulas are translated once.
    pub fn formula(&self, f: &Formula, memo: &mut NodeMap<M::Bdd>) -> Result<M::Bdd, SynthError> {
        if let Some(b) = memo.get(&f.ptr()) {
            return Ok(b.clone());
        }
        let m = &self.mgr;
        let b = match f.node() {
            Node::Const(v) => m.constant(*v),
            Node::Var(l) => self.literal(*l)?,
            Node::Not(a) => {
                let a = self.formula(a, memo)?;
                m.not(&a)?
            }
            Node::Bin(op, a, c) => {
                let a = self.formula(a, memo)?;
                let c = self.formula(c, memo)?;
                match op {
                    BinOp::And => m.and(&a, &c)?,
                    BinOp::Or => m.or(&a, &c)?,
                    BinOp::Xor => m.xor(&a, &c)?,
                    BinOp::Implies => m.imp(&a, &c)?,
                    BinOp::Iff => m.iff(&a, &c)?,
                }
            }
            Node::Cmp(..) => {
                return Err(SynthError::Internal("an integer comparison reached the BDD encoder unlowered".into()))
            }
        };
        memo.insert(f.ptr(), b.clone());
        Ok(b)
    }

    /// Rudell sifting with each variable's x, x', x'' moved as one block
    /// (CUDD's pair grouping in Slugs), growth bound 1.2 as in Slugs.
    pub fn sift(&mut self) -> Result<mend_bdd::SiftReport, SynthError> {
        let groups: Vec<Vec<u32>> =
            (0..self.codec.slots()).map(|k| (0..COPIES).map(|c| k * COPIES + c).collect()).collect();
        Ok(self.mgr.reorder_sift(&groups, 1.2)?)
    }

    /// Lets fixpoints ask for a sift once the live BDDs have grown to four
    /// times their present size (and at least [`Self::MIN_REORDER_NODES`]).
    pub(crate) fn arm_reordering(&self, sifts_left: u32) {
        let base = self.mgr.live_nodes().max(Self::MIN_REORDER_NODES / 4);
        self.reorder_base.set(base);
        self.reorders_left.set(sifts_left);
        self.reorder_at.set((4 * base).max(1 << 22));
    }

    /// Below this many live nodes sifting never pays for itself.
    pub(crate) const MIN_REORDER_NODES: usize = 1 << 20;

    /// x -> x' (and x' -> x): Slugs' SwapVariables.
    pub fn swap(&self, f: &M::Bdd) -> Result<M::Bdd, SynthError> {
        Ok(self.mgr.rename(f, &self.swap)?)
    }

    /// The enforceable predecessor: forall x'. (rho_e -> exists y'. T).
    pub fn cox(&self, t: &M::Bdd) -> Result<M::Bdd, SynthError> {
        let some_output = self.mgr.exists(t, &self.post_out)?;
        self.env.forall_next(&self.mgr, &some_output)
    }
}

/// `parts` combined pairwise as a balanced tree by `op` (FALSE for none).
pub(crate) fn balanced<M: BddManager>(
    mgr: &M,
    mut parts: Vec<M::Bdd>,
    op: impl Fn(&M::Bdd, &M::Bdd) -> Result<M::Bdd, mend_bdd::BddError>,
) -> Result<M::Bdd, SynthError> {
    while parts.len() > 1 {
        let mut next = Vec::with_capacity(parts.len().div_ceil(2));
        for pair in parts.chunks(2) {
            next.push(match pair {
                [a, b] => op(a, b)?,
                [a] => a.clone(),
                _ => mgr.tt(),
            });
        }
        parts = next;
    }
    Ok(parts.pop().unwrap_or_else(|| mgr.ff()))
}
