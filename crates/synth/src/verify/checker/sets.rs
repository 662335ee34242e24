//! The checker's BDDs: sets of valuations where enumerating them would
//! explode (the admissible next inputs of a node, the admissible initial
//! states).
//!
//! There is one BDD variable per strategy variable and no primed copies:
//! a set of current states and a set of next inputs are both sets of
//! valuations of the same variables. ρe is never built whole. A node's
//! admissible next inputs are ρe with the node's state substituted, and
//! the substitution happens while the formulas are translated (constant
//! folding, so an implication whose premise the state falsifies costs
//! nothing). ρe is split into its conjuncts: those that read only next
//! inputs are the same at every node and are translated once, those over
//! the current state alone are evaluated ([`Compiled`]), and each of the
//! others is translated once per valuation of the current-state variables
//! it reads (a static obstacle's "stays" reads one), so that states reuse
//! most of each other's work. None of this is the solver's encoding: its
//! binary location codes, primed copies and fixpoint relations play no
//! part; only the lowering of integer comparisons to bits
//! ([`Formula::lower`]) is the one the solver's encoding uses too, and
//! every edge is also judged by direct evaluation of the unlowered formulas,
//! so a wrong lowering shows as a disagreement.

use super::*;
use mend_logic::{BinOp, Formula, Lit, Node, NodeMap, NodeSet};
use std::cell::RefCell;

/// A translated sub-formula: a constant (no BDD needed) or a BDD.
#[derive(Clone)]
enum Value<B> {
    Const(bool),
    Bdd(B),
}

/// Translations of ρe's mixed conjuncts, by conjunct and the values of the
/// current-state literals it reads.
type Residuals<B> = HashMap<(usize, Vec<bool>), Value<B>>;

pub(super) struct Sets<M: BddManager> {
    pub(super) mgr: M,
    /// BDD variable of each Boolean spec variable (by [`VarId`] index): its
    /// strategy position.
    var: Vec<Option<u32>>,
    /// The inputs' BDD variables, in the strategy's order.
    pub(super) input_vars: Vec<u32>,
    /// Every BDD variable, in the strategy's order.
    pub(super) all_vars: Vec<u32>,
    /// ρe's formulas over the current state only.
    env_now: Compiled,
    /// The conjunction of ρe's formulas over the next inputs only.
    env_next: M::Bdd,
    /// ρe's conjuncts over both (lowered), substituted node by node, each
    /// with the current-state literals it reads.
    env_mixed: Vec<(Formula, Vec<Lit>)>,
    /// Each mixed conjunct's translation by the values of what it reads:
    /// most conjuncts read a few variables, so most states reuse them.
    residuals: RefCell<Residuals<M::Bdd>>,
    /// The strategy positions of the variables ρe reads in the current
    /// state: states that agree on them admit the same next inputs.
    pub(super) reads_now: Vec<usize>,
    /// Sub-formulas with more than one parent (slugsin's shared buffers):
    /// the only ones worth remembering while translating (most formulas
    /// are trees), and where chains stop being flattened (flattening
    /// through sharing can multiply the operands exponentially).
    shared: NodeSet,
    /// θe, over the current inputs.
    pub(super) init_env: M::Bdd,
    /// θs, over the current state.
    pub(super) init_sys: M::Bdd,
}

/// A section's formulas as Slugs sees them, integer comparisons lowered to
/// their bits.
fn lowered(spec: &Spec, section: Section) -> Vec<Formula> {
    spec.slugs_view(section)
        .into_iter()
        .map(|f| if f.formula.has_int() { f.formula.lower(&spec.vars) } else { f.formula.clone() })
        .collect()
}

/// The operands of `f`'s top chain of `&`, through unshared grouping.
fn conjuncts(f: &Formula, shared: &NodeSet) -> Vec<Formula> {
    let mut out = Vec::new();
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        match g.node() {
            Node::Bin(BinOp::And, a, c) if std::ptr::eq(g, f) || !shared.contains(&g.ptr()) => {
                stack.push(c);
                stack.push(a);
            }
            _ => out.push(g.clone()),
        }
    }
    out
}

/// The sub-formulas of `formulas` with more than one parent.
fn shared_nodes<'f>(formulas: impl Iterator<Item = &'f Formula>) -> NodeSet {
    let mut parents: NodeMap<usize> = NodeMap::default();
    let mut seen = NodeSet::default();
    for f in formulas {
        // A formula repeated at the top is shared too.
        *parents.entry(f.ptr()).or_default() += 1;
        f.visit_dag(|n| {
            if seen.insert(n.ptr()) {
                for c in n.children() {
                    *parents.entry(c.ptr()).or_default() += 1;
                }
            }
        });
    }
    parents.into_iter().filter(|&(_, k)| k > 1).map(|(p, _)| p).collect()
}

fn internal(what: String) -> VerifyError {
    VerifyError::Synth(SynthError::Internal(what))
}

impl<M: BddManager> Sets<M> {
    /// `perm[p]` is the spec variable at strategy position `p`; `inputs`
    /// the positions of the inputs.
    pub(super) fn new(spec: &Spec, perm: &[VarId], inputs: &[usize], bdd: &BddOptions) -> Result<Self, VerifyError> {
        let mut var = vec![None; spec.vars.len()];
        for (p, v) in perm.iter().enumerate() {
            var[v.0 as usize] = Some(p as u32);
        }
        // The strategy's order of the variables (the declaration order for
        // Slugs' and mend's strategies) keeps an object's locations together,
        // and ρe's sets never relate two states, so no search for a better
        // order pays for itself (the solver's FORCE order took longer than
        // the rest of a check of a 30 x 30 warehouse's strategy).
        let opts = BddOptions { initial_order: None, ..bdd.clone() };
        let mgr = M::new((perm.len() as u32).max(1), &opts)?;
        let mut sets = Sets {
            init_env: mgr.tt(),
            init_sys: mgr.tt(),
            env_next: mgr.tt(),
            mgr,
            var,
            input_vars: inputs.iter().map(|&p| p as u32).collect(),
            all_vars: (0..perm.len() as u32).collect(),
            env_now: Compiled::new(&Formula::tt()),
            env_mixed: Vec::new(),
            residuals: RefCell::default(),
            reads_now: Vec::new(),
            shared: NodeSet::default(),
        };
        let (init_env, init_sys, env_trans) =
            (lowered(spec, Section::EnvInit), lowered(spec, Section::SysInit), lowered(spec, Section::EnvTrans));
        sets.shared = shared_nodes(init_env.iter().chain(&init_sys).chain(&env_trans));
        sets.init_env = sets.conjoin_free(&init_env, 0)?;
        sets.init_sys = sets.conjoin_free(&init_sys, 0)?;
        let (mut now, mut next) = (Vec::new(), Vec::new());
        let mut reads_now = vec![false; perm.len()];
        // Conjuncts, not whole formulas: each reads less of the state, so
        // its translations are reused more often.
        let conjuncts: Vec<Formula> = env_trans.iter().flat_map(|f| conjuncts(f, &sets.shared)).collect();
        for f in conjuncts {
            let lits = f.lits(&spec.vars);
            if let Some(l) =
                lits.iter().find(|l| l.primes > 1 || (l.primes == 1 && spec.vars.kind(l.var) != VarKind::Input))
            {
                return Err(internal(format!(
                    "[ENV_TRANS] reads `{}` with {} primes: only next inputs may be primed there",
                    spec.vars.name(l.var),
                    l.primes
                )));
            }
            for l in lits.iter().filter(|l| l.primes == 0) {
                if let Some(p) = sets.var[l.var.0 as usize] {
                    reads_now[p as usize] = true;
                }
            }
            match (lits.iter().any(|l| l.primes == 0), lits.iter().any(|l| l.primes == 1)) {
                (true, true) => {
                    let reads = lits.iter().copied().filter(|l| l.primes == 0).collect();
                    sets.env_mixed.push((f, reads))
                }
                (true, false) => now.push(f),
                _ => next.push(f),
            }
        }
        sets.reads_now = (0..perm.len()).filter(|&p| reads_now[p]).collect();
        sets.env_now = Compiled::new(&Formula::and_all(now));
        sets.env_next = sets.conjoin_free(&next, 1)?;
        Ok(sets)
    }

    /// The BDD variable of a literal, which must be at `primes`.
    fn free(&self, l: Lit, primes: u8) -> Result<M::Bdd, VerifyError> {
        match self.var.get(l.var.0 as usize).copied().flatten() {
            Some(v) if l.primes == primes => Ok(self.mgr.var(v)?),
            _ => Err(internal(format!("a literal with {} primes where {primes} were expected", l.primes))),
        }
    }

    /// The conjunction of formulas whose every literal has `primes` primes.
    fn conjoin_free(&self, formulas: &[Formula], primes: u8) -> Result<M::Bdd, VerifyError> {
        let mut memo = NodeMap::default();
        let mut parts = Vec::with_capacity(formulas.len());
        for f in formulas {
            match self.translate(f, &|l| self.free(l, primes).map(Value::Bdd), &mut memo)? {
                Value::Const(true) => {}
                Value::Const(false) => return Ok(self.mgr.ff()),
                Value::Bdd(b) => parts.push(b),
            }
        }
        self.conjoin(parts)
    }

    /// The next inputs ρe admits at the state held (at primes 0) by `a`.
    pub(super) fn admissible(&self, spec: &Spec, a: &Assignment) -> Result<M::Bdd, VerifyError> {
        if !self.env_now.eval(&spec.vars, a) {
            return Ok(self.mgr.ff());
        }
        let leaf = |l: Lit| if l.primes == 0 { Ok(Value::Const(a.get(l))) } else { self.free(l, 1).map(Value::Bdd) };
        let mut memo = NodeMap::default();
        let mut parts = Vec::new();
        let mut residuals = self.residuals.borrow_mut();
        for (i, (f, reads)) in self.env_mixed.iter().enumerate() {
            let key = (i, reads.iter().map(|&l| a.get(l)).collect());
            let v = match residuals.get(&key) {
                Some(v) => v.clone(),
                None => {
                    let v = self.translate(f, &leaf, &mut memo)?;
                    residuals.insert(key, v.clone());
                    v
                }
            };
            match v {
                Value::Const(true) => {}
                Value::Const(false) => return Ok(self.mgr.ff()),
                Value::Bdd(b) => parts.push(b),
            }
        }
        let rest = self.conjoin(parts)?;
        Ok(self.mgr.and(&self.env_next, &rest)?)
    }

    /// The valuations of `vars` (in order) in `values`, as one set.
    pub(super) fn union_of<'v>(
        &self,
        vars: &[u32],
        values: impl IntoIterator<Item = &'v [bool]>,
    ) -> Result<M::Bdd, VerifyError> {
        let mut out = self.mgr.ff();
        for vs in values {
            let lits: Vec<(u32, bool)> = vars.iter().copied().zip(vs.iter().copied()).collect();
            out = self.mgr.or(&out, &self.mgr.cube(&lits)?)?;
        }
        Ok(out)
    }

    /// Number of input valuations in `f` (a set over the inputs only).
    pub(super) fn count_inputs(&self, f: &M::Bdd) -> f64 {
        let total = self.mgr.num_vars();
        let unused = total as usize - self.input_vars.len();
        if total < f64::MAX_EXP as u32 {
            return self.mgr.sat_count(f, total) / 2f64.powi(unused as i32);
        }
        // 2^total overflows a float (a 30 x 30 grid has 3 600 inputs): count
        // exactly and drop the unused variables' factor before converting.
        let exact = self.mgr.sat_count_exact(f, total) >> unused;
        u64::try_from(&exact).map_or(f64::INFINITY, |c| c as f64)
    }

    /// Many BDDs conjoined.
    fn conjoin(&self, parts: Vec<M::Bdd>) -> Result<M::Bdd, VerifyError> {
        self.balanced(BinOp::And, parts)
    }

    /// Many BDDs combined by `op` (`&` or `|`) as a balanced tree: one by
    /// one, an intermediate result would drag through operands unrelated to
    /// each other, and a chain of n literals would cost n^2 steps.
    fn balanced(&self, op: BinOp, mut parts: Vec<M::Bdd>) -> Result<M::Bdd, VerifyError> {
        let m = &self.mgr;
        let or = op == BinOp::Or;
        while parts.len() > 1 {
            let mut next = Vec::with_capacity(parts.len().div_ceil(2));
            for pair in parts.chunks(2) {
                next.push(match pair {
                    [a, b] if or => m.or(a, b)?,
                    [a, b] => m.and(a, b)?,
                    _ => pair[0].clone(),
                });
            }
            parts = next;
        }
        Ok(parts.pop().unwrap_or_else(|| m.constant(!or)))
    }

    /// A chain of `&` or `|` (`f`'s top operator, through any unshared
    /// grouping): its operands translated left to right until one decides
    /// the chain, the rest combined as a balanced tree (parsers keep chains
    /// of up to 256 operands left-nested, and translating those as written
    /// is quadratic).
    fn chain(
        &self,
        op: BinOp,
        f: &Formula,
        leaf: &impl Fn(Lit) -> Result<Value<M::Bdd>, VerifyError>,
        memo: &mut NodeMap<Value<M::Bdd>>,
    ) -> Result<Value<M::Bdd>, VerifyError> {
        let mut parts = Vec::new();
        if self.gather(op, f, leaf, memo, &mut parts)? {
            return Ok(Value::Const(op == BinOp::Or));
        }
        if parts.is_empty() {
            return Ok(Value::Const(op == BinOp::And));
        }
        Ok(Value::Bdd(self.balanced(op, parts)?))
    }

    /// Translates the operands of the chain of `op` under `f` into
    /// `parts`; true as soon as one decides the chain (false for `&`, true
    /// for `|`). Constants that do not decide it are left out.
    fn gather(
        &self,
        op: BinOp,
        f: &Formula,
        leaf: &impl Fn(Lit) -> Result<Value<M::Bdd>, VerifyError>,
        memo: &mut NodeMap<Value<M::Bdd>>,
        parts: &mut Vec<M::Bdd>,
    ) -> Result<bool, VerifyError> {
        if let Node::Bin(o, a, c) = f.node() {
            if *o == op {
                return Ok(self.operand(op, a, leaf, memo, parts)? || self.operand(op, c, leaf, memo, parts)?);
            }
        }
        Err(internal("a chain without its operator".into()))
    }

    /// One operand of a chain of `op` ([`Sets::gather`]).
    fn operand(
        &self,
        op: BinOp,
        g: &Formula,
        leaf: &impl Fn(Lit) -> Result<Value<M::Bdd>, VerifyError>,
        memo: &mut NodeMap<Value<M::Bdd>>,
        parts: &mut Vec<M::Bdd>,
    ) -> Result<bool, VerifyError> {
        if matches!(g.node(), Node::Bin(o, ..) if *o == op) && !self.shared.contains(&g.ptr()) {
            return self.gather(op, g, leaf, memo, parts);
        }
        Ok(match self.translate(g, leaf, memo)? {
            Value::Const(b) => b == (op == BinOp::Or),
            Value::Bdd(b) => {
                parts.push(b);
                false
            }
        })
    }

    /// Translates a lowered formula, `leaf` giving each literal's value;
    /// constants fold, so a side that cannot matter is never translated.
    /// Shared sub-formulas are translated once per `memo`.
    fn translate(
        &self,
        f: &Formula,
        leaf: &impl Fn(Lit) -> Result<Value<M::Bdd>, VerifyError>,
        memo: &mut NodeMap<Value<M::Bdd>>,
    ) -> Result<Value<M::Bdd>, VerifyError> {
        let shared = self.shared.contains(&f.ptr());
        if shared {
            if let Some(v) = memo.get(&f.ptr()) {
                return Ok(v.clone());
            }
        }
        let m = &self.mgr;
        let v = match f.node() {
            Node::Const(b) => Value::Const(*b),
            Node::Var(l) => return leaf(*l),
            Node::Not(a) => match self.translate(a, leaf, memo)? {
                Value::Const(b) => Value::Const(!b),
                Value::Bdd(b) => Value::Bdd(m.not(&b)?),
            },
            Node::Bin(op @ (BinOp::And | BinOp::Or), ..) => self.chain(*op, f, leaf, memo)?,
            Node::Bin(op, a, c) => {
                let a = self.translate(a, leaf, memo)?;
                match (&a, op) {
                    // A false premise decides an implication alone.
                    (Value::Const(false), BinOp::Implies) => Value::Const(true),
                    _ => self.combine(*op, a, self.translate(c, leaf, memo)?)?,
                }
            }
            Node::Cmp(..) => return Err(internal("an integer comparison reached the checker unlowered".into())),
        };
        if shared {
            memo.insert(f.ptr(), v.clone());
        }
        Ok(v)
    }

    /// `a op c`, folding constants.
    fn combine(&self, op: BinOp, a: Value<M::Bdd>, c: Value<M::Bdd>) -> Result<Value<M::Bdd>, VerifyError> {
        use Value::{Bdd, Const};
        let m = &self.mgr;
        let not = |v: Value<M::Bdd>| -> Result<Value<M::Bdd>, VerifyError> {
            Ok(match v {
                Const(b) => Const(!b),
                Bdd(b) => Bdd(m.not(&b)?),
            })
        };
        Ok(match (op, a, c) {
            (_, Const(x), Const(y)) => Const(match op {
                BinOp::And => x && y,
                BinOp::Or => x || y,
                BinOp::Xor => x ^ y,
                BinOp::Iff => x == y,
                BinOp::Implies => !x || y,
            }),
            (BinOp::And, Const(x), o) | (BinOp::And, o, Const(x)) => {
                if x {
                    o
                } else {
                    Const(false)
                }
            }
            (BinOp::Or, Const(x), o) | (BinOp::Or, o, Const(x)) => {
                if x {
                    Const(true)
                } else {
                    o
                }
            }
            (BinOp::Xor, Const(x), o) | (BinOp::Xor, o, Const(x)) => {
                if x {
                    not(o)?
                } else {
                    o
                }
            }
            (BinOp::Iff, Const(x), o) | (BinOp::Iff, o, Const(x)) => {
                if x {
                    o
                } else {
                    not(o)?
                }
            }
            (BinOp::Implies, Const(x), o) => {
                if x {
                    o
                } else {
                    Const(true)
                }
            }
            (BinOp::Implies, o, Const(y)) => {
                if y {
                    Const(true)
                } else {
                    not(o)?
                }
            }
            (op, Bdd(a), Bdd(c)) => Bdd(match op {
                BinOp::And => m.and(&a, &c)?,
                BinOp::Or => m.or(&a, &c)?,
                BinOp::Xor => m.xor(&a, &c)?,
                BinOp::Iff => m.iff(&a, &c)?,
                BinOp::Implies => m.imp(&a, &c)?,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_bdd::OxiddManager;

    /// Every operator, constants, a formula over the current state only,
    /// one over the next inputs only, and implications whose premise
    /// decides them at some states and not at others.
    const SPEC: &str = "[INPUT]\na\nb\nc\n\n[OUTPUT]\nd\ne\n\n[ENV_TRANS]\n\
        (a ^ b') | (d <-> c')\n\
        a -> (b' -> !c')\n\
        (d & e) | a' | (b <-> !b') | FALSE\n\
        !(c & e) -> (a' ^ c' ^ b)\n\
        (a | b | c | d) -> (a' | b' | TRUE) & (!e | !a' | c)\n\
        !(a & b & c & d & e)\n\
        a' | b' | c'\n\
        (e -> a') <-> (b ^ c')\n\
        (c' -> (a & !e)) | (b' & d)\n";

    /// The translated admissible set at every state is exactly the set of
    /// next inputs that satisfy ρe by direct evaluation.
    #[test]
    fn admissible_sets_match_direct_evaluation() {
        let spec = mend_logic::parse_str("t.structuredslugs", SPEC, mend_logic::Format::StructuredSlugs).unwrap();
        let perm: Vec<VarId> = crate::order::slugs_order(&spec);
        let inputs: Vec<usize> = (0..perm.len()).filter(|&p| spec.vars.kind(perm[p]) == VarKind::Input).collect();
        let sets = Sets::<OxiddManager>::new(&spec, &perm, &inputs, &BddOptions::small()).unwrap();
        let rho =
            Compiled::new(&Formula::and_all(spec.slugs_view(Section::EnvTrans).iter().map(|f| f.formula.clone())));
        let (mut nonempty, mut dead) = (0, 0);
        for state in 0..1u32 << perm.len() {
            let mut a = Assignment::new(spec.vars.len());
            for (p, v) in perm.iter().enumerate() {
                a.set_var(*v, 0, state >> p & 1 == 1);
            }
            let f = sets.admissible(&spec, &a).unwrap();
            let mut count = 0;
            for next in 0..1u32 << inputs.len() {
                let mut bdd_point = vec![false; perm.len()];
                for (k, &p) in inputs.iter().enumerate() {
                    a.set_var(perm[p], 1, next >> k & 1 == 1);
                    bdd_point[p] = next >> k & 1 == 1;
                }
                let direct = rho.eval(&spec.vars, &a);
                assert_eq!(sets.mgr.eval(&f, &bdd_point), direct, "state {state:05b}, next inputs {next:03b}");
                count += usize::from(direct);
            }
            assert_eq!(sets.count_inputs(&f), count as f64, "state {state:05b}");
            if count == 0 {
                dead += 1;
            } else {
                nonempty += 1;
            }
        }
        assert!(nonempty > 0 && dead > 0, "{nonempty} states with inputs, {dead} without");
    }
}
