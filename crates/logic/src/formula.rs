//! The formula AST shared by every format. Sub-formulas are reference
//! counted so that slugsin memory buffers (`$ n ...` / `? i`) and lowered
//! integer arithmetic stay DAGs instead of exploding into trees.

use crate::vars::{IntId, VarId, VarTable};
use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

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

    /// Left-nested conjunction, TRUE when empty (how Slugs joins lines).
    pub fn and_all<I: IntoIterator<Item = Formula>>(items: I) -> Self {
        items.into_iter().reduce(Formula::and).unwrap_or_else(Formula::tt)
    }

    /// Left-nested disjunction, FALSE when empty.
    pub fn or_all<I: IntoIterator<Item = Formula>>(items: I) -> Self {
        items.into_iter().reduce(Formula::or).unwrap_or_else(Formula::ff)
    }

    /// The comparison `a op b`.
    pub fn cmp(op: CmpOp, a: IntExpr, b: IntExpr) -> Self {
        Self::new(Node::Cmp(op, a, b))
    }

    /// Visits every distinct node once (shared nodes are not revisited).
    pub fn visit_dag(&self, mut f: impl FnMut(&Formula)) {
        let mut seen = std::collections::HashSet::new();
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
        let mut memo = HashMap::new();
        self.map_lits(&mut memo, &mut |l| Lit { var: l.var, primes: l.primes + by }, by)
    }

    fn map_lits(
        &self,
        memo: &mut HashMap<*const Node, Formula>,
        f: &mut impl FnMut(Lit) -> Lit,
        int_primes: u8,
    ) -> Formula {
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

    /// Replaces every integer comparison by its Boolean circuit over the
    /// integer's bits, with the same semantics as Slugs' compiler: a variable
    /// counts as bits + min, `+` is exact (one bit wider, no wrap-around),
    /// comparisons are unsigned. Shared sub-circuits stay shared.
    pub fn lower(&self, vars: &VarTable) -> Formula {
        let mut memo = HashMap::new();
        self.lower_rec(vars, &mut memo)
    }

    fn lower_rec(&self, vars: &VarTable, memo: &mut HashMap<*const Node, Formula>) -> Formula {
        if let Some(done) = memo.get(&self.ptr()) {
            return done.clone();
        }
        let out = match self.node() {
            Node::Const(_) | Node::Var(_) => self.clone(),
            Node::Not(a) => {
                let la = a.lower_rec(vars, memo);
                if la.ptr() == a.ptr() {
                    self.clone()
                } else {
                    Formula::not(la)
                }
            }
            Node::Bin(op, a, b) => {
                let la = a.lower_rec(vars, memo);
                let lb = b.lower_rec(vars, memo);
                if la.ptr() == a.ptr() && lb.ptr() == b.ptr() {
                    self.clone()
                } else {
                    Formula::bin(*op, la, lb)
                }
            }
            Node::Cmp(op, a, b) => {
                let x = a.to_bits(vars);
                let y = b.to_bits(vars);
                compare_bits(*op, &x, &y)
            }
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
        let mut memo = HashMap::new();
        self.slugs_normal_rec(&mut memo)
    }

    fn slugs_normal_rec(&self, memo: &mut HashMap<*const Node, Formula>) -> Formula {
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

    /// The expression as a little-endian vector of bit formulas.
    pub fn to_bits(&self, vars: &VarTable) -> Vec<Formula> {
        match self {
            IntExpr::Lit(v) => const_bits(*v),
            IntExpr::Var { int, primes } => {
                let iv = vars.int_var(*int);
                let raw: Vec<Formula> = iv.bits.iter().map(|&b| Formula::lit(b, *primes)).collect();
                if iv.min == 0 {
                    raw
                } else {
                    add_bits(&raw, &const_bits(iv.min))
                }
            }
            IntExpr::Add(a, b) => add_bits(&a.to_bits(vars), &b.to_bits(vars)),
        }
    }
}

fn const_bits(mut v: u64) -> Vec<Formula> {
    let mut out = Vec::new();
    while v > 0 {
        out.push(Formula::constant(v & 1 == 1));
        v >>= 1;
    }
    out
}

fn is_const(f: &Formula) -> Option<bool> {
    match f.node() {
        Node::Const(b) => Some(*b),
        _ => None,
    }
}

// Constant folding keeps lowered literals and `+ 1` small and readable.
fn and2(a: &Formula, b: &Formula) -> Formula {
    fold_and_or(BinOp::And, a, b)
}

fn or2(a: &Formula, b: &Formula) -> Formula {
    fold_and_or(BinOp::Or, a, b)
}

/// `a & b` or `a | b` (`op`), folding a constant operand: the absorbing
/// one (FALSE for `&`, TRUE for `|`) decides the result, the other drops.
fn fold_and_or(op: BinOp, a: &Formula, b: &Formula) -> Formula {
    let absorbing = op == BinOp::Or;
    match (is_const(a), is_const(b)) {
        (Some(x), _) if x == absorbing => Formula::constant(absorbing),
        (_, Some(y)) if y == absorbing => Formula::constant(absorbing),
        (Some(_), _) => b.clone(),
        (_, Some(_)) => a.clone(),
        _ => Formula::bin(op, a.clone(), b.clone()),
    }
}

fn not1(a: &Formula) -> Formula {
    match is_const(a) {
        Some(b) => Formula::constant(!b),
        None => Formula::not(a.clone()),
    }
}

fn xor2(a: &Formula, b: &Formula) -> Formula {
    match (is_const(a), is_const(b)) {
        (Some(x), Some(y)) => Formula::constant(x ^ y),
        (Some(false), _) => b.clone(),
        (_, Some(false)) => a.clone(),
        (Some(true), _) => not1(b),
        (_, Some(true)) => not1(a),
        _ => Formula::xor(a.clone(), b.clone()),
    }
}

fn iff2(a: &Formula, b: &Formula) -> Formula {
    not1(&xor2(a, b))
}

fn bit_at(v: &[Formula], i: usize) -> Formula {
    v.get(i).cloned().unwrap_or_else(Formula::ff)
}

/// Exact ripple-carry addition: the result is one bit wider than the wider operand.
fn add_bits(a: &[Formula], b: &[Formula]) -> Vec<Formula> {
    let n = a.len().max(b.len());
    let mut out = Vec::with_capacity(n + 1);
    let mut carry = Formula::ff();
    for i in 0..n {
        let x = bit_at(a, i);
        let y = bit_at(b, i);
        let x_xor_y = xor2(&x, &y);
        out.push(xor2(&x_xor_y, &carry));
        carry = or2(&and2(&x, &y), &and2(&carry, &x_xor_y));
    }
    out.push(carry);
    out
}

/// Unsigned comparison over zero-extended operands.
fn compare_bits(op: CmpOp, a: &[Formula], b: &[Formula]) -> Formula {
    let n = a.len().max(b.len());
    let eq = || {
        let mut acc = Formula::tt();
        for i in 0..n {
            acc = and2(&acc, &iff2(&bit_at(a, i), &bit_at(b, i)));
        }
        acc
    };
    // lt: scanning from the LSB, a < b on bits 0..=i iff (!a_i & b_i) | (a_i <-> b_i) & lt_{i-1}.
    let lt = |a: &[Formula], b: &[Formula]| {
        let mut acc = Formula::ff();
        for i in 0..n {
            let x = bit_at(a, i);
            let y = bit_at(b, i);
            acc = or2(&and2(&not1(&x), &y), &and2(&iff2(&x, &y), &acc));
        }
        acc
    };
    match op {
        CmpOp::Eq => eq(),
        CmpOp::Ne => not1(&eq()),
        CmpOp::Lt => lt(a, b),
        CmpOp::Gt => lt(b, a),
        CmpOp::Le => not1(&lt(b, a)),
        CmpOp::Ge => not1(&lt(a, b)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::VarKind;

    fn eval_lowered(f: &Formula, bits: &HashMap<Lit, bool>) -> bool {
        match f.node() {
            Node::Const(b) => *b,
            Node::Var(l) => bits[l],
            Node::Not(a) => !eval_lowered(a, bits),
            Node::Bin(op, a, b) => {
                let (x, y) = (eval_lowered(a, bits), eval_lowered(b, bits));
                match op {
                    BinOp::And => x && y,
                    BinOp::Or => x || y,
                    BinOp::Xor => x ^ y,
                    BinOp::Implies => !x || y,
                    BinOp::Iff => x == y,
                }
            }
            Node::Cmp(..) => unreachable!("lowered formulas have no comparisons"),
        }
    }

    #[test]
    fn lowering_matches_arithmetic() {
        let mut t = VarTable::new();
        let x = t.add_int("x", VarKind::Input, 2, 6, 1).unwrap();
        let y = t.add_int("y", VarKind::Output, 0, 3, 2).unwrap();
        let xs = t.int_var(x).bits.clone();
        let ys = t.int_var(y).bits.clone();
        let ops = [CmpOp::Eq, CmpOp::Ne, CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge];
        for op in ops {
            for rhs in [
                IntExpr::Var { int: y, primes: 0 },
                IntExpr::Add(Box::new(IntExpr::Var { int: y, primes: 0 }), Box::new(IntExpr::Lit(1))),
                IntExpr::Lit(5),
                IntExpr::Lit(100),
            ] {
                let f = Formula::cmp(op, IntExpr::Var { int: x, primes: 0 }, rhs.clone());
                let low = f.lower(&t);
                assert!(!low.has_int());
                for xv in 0..8u64 {
                    for yv in 0..4u64 {
                        let mut bits = HashMap::new();
                        for (i, b) in xs.iter().enumerate() {
                            bits.insert(Lit { var: *b, primes: 0 }, xv >> i & 1 == 1);
                        }
                        for (i, b) in ys.iter().enumerate() {
                            bits.insert(Lit { var: *b, primes: 0 }, yv >> i & 1 == 1);
                        }
                        let r = match &rhs {
                            IntExpr::Var { .. } => yv,
                            IntExpr::Add(..) => yv + 1,
                            IntExpr::Lit(v) => *v,
                        };
                        assert_eq!(eval_lowered(&low, &bits), op.holds(xv + 2, r), "{op:?} x={xv} rhs={r}");
                    }
                }
            }
        }
    }
}
