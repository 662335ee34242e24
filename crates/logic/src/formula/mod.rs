//! The formula AST shared by every format. Sub-formulas are reference
//! counted so that slugsin memory buffers (`$ n ...` / `? i`) and lowered
//! integer arithmetic stay DAGs instead of exploding into trees.

use crate::vars::{IntId, VarId, VarTable};
use rustc_hash::FxHasher;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::hash::BuildHasherDefault;
use std::sync::Arc;

mod lower;

/// A variable occurrence: `v` (primes 0), `v'` (1) or `v''` (2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Lit {
    /// The variable.
    pub var: VarId,
    /// How many steps ahead: 0 now, 1 next (`v'`), 2 the step after (`v''`).
    pub primes: u8,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// The binary Boolean operators.
pub enum BinOp {
    /// `a & b`.
    And,
    /// `a | b`.
    Or,
    /// `a ^ b`, exclusive or.
    Xor,
    /// `a -> b`.
    Implies,
    /// `a <-> b`.
    Iff,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// Comparisons of integer expressions (unsigned, exact).
pub enum CmpOp {
    /// `=`.
    Eq,
    /// `!=`.
    Ne,
    /// `<`.
    Lt,
    /// `<=`.
    Le,
    /// `>`.
    Gt,
    /// `>=`.
    Ge,
}

impl CmpOp {
    /// The operator as structuredslugs writes it.
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Eq => "=",
            CmpOp::Ne => "!=",
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }

    /// Whether `a op b` holds.
    pub fn holds(self, a: u64, b: u64) -> bool {
        match self {
            CmpOp::Eq => a == b,
            CmpOp::Ne => a != b,
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
        }
    }
}

/// Integer expressions of structuredslugs: variables (value = bits + min),
/// literals and exact (non-wrapping) addition.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum IntExpr {
    /// An integer variable's value at a time point.
    Var {
        /// The variable.
        int: IntId,
        /// 0 for its current value, 1 for the next, 2 for the one after.
        primes: u8,
    },
    /// A constant.
    Lit(u64),
    /// The exact sum of two expressions.
    Add(Box<IntExpr>, Box<IntExpr>),
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
/// One node of a formula DAG.
pub enum Node {
    /// TRUE or FALSE.
    Const(bool),
    /// A Boolean variable occurrence.
    Var(Lit),
    /// Negation.
    Not(Formula),
    /// A binary operator and its left and right operands.
    Bin(BinOp, Formula, Formula),
    /// An integer comparison (removed by [`Formula::lower`]).
    Cmp(CmpOp, IntExpr, IntExpr),
}

/// Longest chain of one operator (`a & b & ...`) kept left-nested, as
/// written; longer chains are balanced ([`Formula::chain`]). Above every
/// chain in Slugs' examples and the paper's specs, so those keep their
/// exact trees (and their printed and slugsin forms), and below the
/// parsers' depth limit, so a left-nested chain alone never reaches it.
pub const MAX_LEFT_CHAIN: usize = 256;

/// A map keyed by the address of a formula node: the memo of every walk
/// over a DAG-shared formula. Addresses need no keyed hashing (they come
/// from our own allocator, not from input), and a generated robot spec has
/// millions of nodes, where SipHash took a quarter of the encoding time.
pub type NodeMap<V> = HashMap<*const Node, V, BuildHasherDefault<FxHasher>>;

/// The set of formula nodes a walk has seen; see [`NodeMap`].
pub type NodeSet = HashSet<*const Node, BuildHasherDefault<FxHasher>>;

/// A formula: a cheap-to-clone handle on a shared node.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Formula(Arc<Node>);

impl fmt::Debug for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl Formula {
    /// The node at the top of the formula.
    pub fn node(&self) -> &Node {
        &self.0
    }

    /// The operands of the top operator, left to right: none for a
    /// constant, a variable or a comparison (whose integer expressions are
    /// not formulas), one for `!`, two for a binary operator.
    pub fn children(&self) -> impl DoubleEndedIterator<Item = &Formula> {
        let (a, b) = match self.node() {
            Node::Not(a) => (Some(a), None),
            Node::Bin(_, a, b) => (Some(a), Some(b)),
            Node::Const(_) | Node::Var(_) | Node::Cmp(..) => (None, None),
        };
        a.into_iter().chain(b)
    }

    /// Identity of the shared node, for DAG-aware traversals.
    pub fn ptr(&self) -> *const Node {
        Arc::as_ptr(&self.0)
    }

    /// A formula whose top node is `node`.
    pub fn new(node: Node) -> Self {
        Formula(Arc::new(node))
    }

    /// TRUE.
    pub fn tt() -> Self {
        Self::new(Node::Const(true))
    }

    /// FALSE.
    pub fn ff() -> Self {
        Self::new(Node::Const(false))
    }

    /// TRUE or FALSE as `b` says.
    pub fn constant(b: bool) -> Self {
        Self::new(Node::Const(b))
    }

    /// The occurrence of `var` with `primes` primes.
    pub fn lit(var: VarId, primes: u8) -> Self {
        Self::new(Node::Var(Lit { var, primes }))
    }

    #[allow(clippy::should_implement_trait)]
    /// `!f`.
    pub fn not(f: Formula) -> Self {
        Self::new(Node::Not(f))
    }

    /// `a op b`.
    pub fn bin(op: BinOp, a: Formula, b: Formula) -> Self {
        Self::new(Node::Bin(op, a, b))
    }

    /// `a & b`.
    pub fn and(a: Formula, b: Formula) -> Self {
        Self::bin(BinOp::And, a, b)
    }

    /// `a | b`.
    pub fn or(a: Formula, b: Formula) -> Self {
        Self::bin(BinOp::Or, a, b)
    }

    /// `a -> b`.
    pub fn implies(a: Formula, b: Formula) -> Self {
        Self::bin(BinOp::Implies, a, b)
    }

    /// `a <-> b`.
    pub fn iff(a: Formula, b: Formula) -> Self {
        Self::bin(BinOp::Iff, a, b)
    }

    /// `a ^ b`.
    pub fn xor(a: Formula, b: Formula) -> Self {
        Self::bin(BinOp::Xor, a, b)
    }

    /// Conjunction, TRUE when empty: left-nested (how Slugs joins lines)
    /// up to [`MAX_LEFT_CHAIN`] operands, balanced beyond; see [`Formula::chain`].
    pub fn and_all<I: IntoIterator<Item = Formula>>(items: I) -> Self {
        Self::chain(BinOp::And, items.into_iter().collect())
    }

    /// Disjunction, FALSE when empty, shaped as [`Formula::and_all`].
    pub fn or_all<I: IntoIterator<Item = Formula>>(items: I) -> Self {
        Self::chain(BinOp::Or, items.into_iter().collect())
    }

    /// The operands joined by `op`, left to right: left-nested, as the
    /// parsers read `a & b & c`, when there are at most [`MAX_LEFT_CHAIN`]
    /// of them; else balanced (first half against second half), so that a
    /// conjunction of any length is a tree of logarithmic depth and no
    /// recursive walk over it (here or in the solver) can overflow the
    /// stack. Every parser and printer uses this one rule, which is what
    /// lets a printed long chain parse back to the same tree. The empty
    /// chain is `op`'s unit (TRUE for `&`, FALSE otherwise).
    pub fn chain(op: BinOp, items: Vec<Formula>) -> Self {
        if items.len() <= MAX_LEFT_CHAIN {
            return items.into_iter().reduce(|a, b| Formula::bin(op, a, b)).unwrap_or_else(|| Self::unit(op));
        }
        Self::balanced(op, &items)
    }

    fn unit(op: BinOp) -> Self {
        Self::constant(op == BinOp::And)
    }

    fn balanced(op: BinOp, items: &[Formula]) -> Self {
        match items {
            [] => Self::unit(op),
            [one] => one.clone(),
            _ => {
                let (l, r) = items.split_at(items.len() / 2);
                Formula::bin(op, Self::balanced(op, l), Self::balanced(op, r))
            }
        }
    }

    /// The operands of the chain of `op` at the top of the formula, left to
    /// right, through any grouping (`(a & b) & (c & d)` gives `a b c d`);
    /// the formula itself when its top operator is another one. `limit`
    /// stops the walk once more operands than that are found (the result
    /// then holds `limit + 1`), for callers that only need to know whether
    /// a chain is long. Iterative: chains may be arbitrarily deep.
    pub fn chain_operands(&self, op: BinOp, limit: usize) -> Vec<Formula> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f.node() {
                Node::Bin(o, a, b) if *o == op => {
                    stack.push(b);
                    stack.push(a);
                }
                _ => {
                    out.push(f.clone());
                    if out.len() > limit {
                        break;
                    }
                }
            }
        }
        out
    }

    /// The comparison `a op b`.
    pub fn cmp(op: CmpOp, a: IntExpr, b: IntExpr) -> Self {
        Self::new(Node::Cmp(op, a, b))
    }

    /// Visits every distinct node once (shared nodes are not revisited).
    pub fn visit_dag(&self, mut f: impl FnMut(&Formula)) {
        let mut seen = NodeSet::default();
        let mut stack = vec![self.clone()];
        while let Some(n) = stack.pop() {
            if !seen.insert(n.ptr()) {
                continue;
            }
            f(&n);
            // Pushed right to left, so the left operand is visited first.
            stack.extend(n.children().rev().cloned());
        }
    }

    /// Every Boolean variable occurrence, including the bits of integer
    /// variables used in comparisons.
    pub fn lits(&self, vars: &VarTable) -> Vec<Lit> {
        let mut out = Vec::new();
        self.visit_dag(|n| match n.node() {
            Node::Var(l) => out.push(*l),
            Node::Cmp(_, a, b) => {
                for e in [a, b] {
                    e.visit_vars(&mut |int, primes| {
                        for &var in &vars.int_var(int).bits {
                            out.push(Lit { var, primes });
                        }
                    });
                }
            }
            _ => {}
        });
        out.sort();
        out.dedup();
        out
    }

    /// Largest number of primes on any occurrence (0 for a constant).
    pub fn max_primes(&self) -> u8 {
        let mut m = 0;
        self.visit_dag(|n| match n.node() {
            Node::Var(l) => m = m.max(l.primes),
            Node::Cmp(_, a, b) => {
                a.visit_vars(&mut |_, p| m = m.max(p));
                b.visit_vars(&mut |_, p| m = m.max(p));
            }
            _ => {}
        });
        m
    }

    /// Whether any integer comparison is left (none after [`Formula::lower`]).
    pub fn has_int(&self) -> bool {
        let mut found = false;
        self.visit_dag(|n| found |= matches!(n.node(), Node::Cmp(..)));
        found
    }

    /// Number of distinct nodes.
    pub fn dag_size(&self) -> usize {
        let mut n = 0;
        self.visit_dag(|_| n += 1);
        n
    }

    /// Adds `by` primes to every occurrence (the `next(...)` operator).
    pub fn primed(&self, by: u8) -> Formula {
        let mut memo = NodeMap::default();
        self.map_lits(&mut memo, &mut |l| Lit { var: l.var, primes: l.primes + by }, by)
    }

    fn map_lits(&self, memo: &mut NodeMap<Formula>, f: &mut impl FnMut(Lit) -> Lit, int_primes: u8) -> Formula {
        if let Some(done) = memo.get(&self.ptr()) {
            return done.clone();
        }
        let out = match self.node() {
            Node::Const(_) => self.clone(),
            Node::Var(l) => Formula::new(Node::Var(f(*l))),
            Node::Not(a) => Formula::not(a.map_lits(memo, f, int_primes)),
            Node::Bin(op, a, b) => {
                let a = a.map_lits(memo, f, int_primes);
                let b = b.map_lits(memo, f, int_primes);
                Formula::bin(*op, a, b)
            }
            Node::Cmp(op, a, b) => Formula::cmp(*op, a.primed(int_primes), b.primed(int_primes)),
        };
        memo.insert(self.ptr(), out.clone());
        out
    }
}

impl Formula {
    /// The formula using only the operators slugsin has (`! & | ^`), as
    /// the slugsin writer emits it: `a -> b` is `!a | b`, `a <-> b` is
    /// `!(a ^ b)`. Used to compare a spec with its slugsin conversion.
    pub fn slugs_normal(&self) -> Formula {
        let mut memo = NodeMap::default();
        self.slugs_normal_rec(&mut memo)
    }

    fn slugs_normal_rec(&self, memo: &mut NodeMap<Formula>) -> Formula {
        if let Some(done) = memo.get(&self.ptr()) {
            return done.clone();
        }
        let out = match self.node() {
            Node::Const(_) | Node::Var(_) | Node::Cmp(..) => self.clone(),
            Node::Not(a) => Formula::not(a.slugs_normal_rec(memo)),
            Node::Bin(op, a, b) => {
                let (a, b) = (a.slugs_normal_rec(memo), b.slugs_normal_rec(memo));
                match op {
                    BinOp::Implies => Formula::or(Formula::not(a), b),
                    BinOp::Iff => Formula::not(Formula::xor(a, b)),
                    _ => Formula::bin(*op, a, b),
                }
            }
        };
        memo.insert(self.ptr(), out.clone());
        out
    }
}

impl IntExpr {
    /// Calls `f` with every integer variable occurrence and its primes.
    pub fn visit_vars(&self, f: &mut impl FnMut(IntId, u8)) {
        match self {
            IntExpr::Var { int, primes } => f(*int, *primes),
            IntExpr::Lit(_) => {}
            IntExpr::Add(a, b) => {
                a.visit_vars(f);
                b.visit_vars(f);
            }
        }
    }

    /// Adds `by` primes to every variable (the `next(...)` operator).
    pub fn primed(&self, by: u8) -> IntExpr {
        match self {
            IntExpr::Var { int, primes } => IntExpr::Var { int: *int, primes: primes + by },
            IntExpr::Lit(v) => IntExpr::Lit(*v),
            IntExpr::Add(a, b) => IntExpr::Add(Box::new(a.primed(by)), Box::new(b.primed(by))),
        }
    }

    /// Value under a lookup of bit values; `None` on overflow of u64.
    pub fn value(&self, vars: &VarTable, bit: &impl Fn(Lit) -> bool) -> Option<u64> {
        match self {
            IntExpr::Lit(v) => Some(*v),
            IntExpr::Var { int, primes } => {
                let iv = vars.int_var(*int);
                let mut v = 0u64;
                for (i, &b) in iv.bits.iter().enumerate() {
                    if bit(Lit { var: b, primes: *primes }) {
                        v |= 1 << i;
                    }
                }
                v.checked_add(iv.min)
            }
            IntExpr::Add(a, b) => a.value(vars, bit)?.checked_add(b.value(vars, bit)?),
        }
    }
}
