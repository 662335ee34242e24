//! The monitor's evaluator: environment safety formulas compiled to word
//! tests over a packed (X, Y, X') bit state.
//!
//! A robot spec's assumptions are mostly clauses (`!(a & b)`, `a -> a'`),
//! implications between cubes (skill postconditions) and frame axioms over
//! `v <-> v'` pairs. After pushing negations to the literals, conjunctions
//! of literals become one cube test and disjunctions one clause test (a
//! mask and a value per 64-bit word), and `v <-> v'` becomes a literal on a
//! precomputed "changed" bit. Most assumptions then cost one or two word
//! operations, which is what keeps a full check of ~180 assumptions well
//! under a microsecond; a generic postfix interpreter costs ten times that.

use mend_logic::{BinOp, Formula, Lit, Node};
use std::collections::BTreeMap;

/// The three slots of a variable in a packed state: its value at X (and
/// Y), its value at X', and `value ^ value'`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Region {
    Current = 0,
    Next = 1,
    Changed = 2,
}

/// Bit positions of a packed state. Each variable has a nibble (current,
/// next, changed, unused), sixteen variables to a word: `v` and `v'` of one
/// variable, and neighbouring variables (one object's locations), share a
/// word, so most assumptions are a single word test, and the changed bits
/// are two shifts away.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub words: usize,
}

/// Bit 0 of every nibble.
const LOW_BITS: u64 = 0x1111_1111_1111_1111;

impl Layout {
    pub fn new(num_vars: usize) -> Self {
        Layout { words: num_vars.div_ceil(16).max(1) }
    }

    pub fn total_words(&self) -> usize {
        self.words
    }

    /// (word, bit) of a variable's slot.
    #[inline]
    pub fn position(&self, region: Region, var: u32) -> (usize, u32) {
        ((var >> 4) as usize, (var & 15) * 4 + region as u32)
    }

    /// Fills the changed slots from the current and next ones.
    #[inline]
    pub fn fill_changed(s: &mut [u64]) {
        for w in s {
            *w |= ((*w ^ (*w >> 1)) & LOW_BITS) << 2;
        }
    }
}

/// One word of a cube or clause: the bits in `mask` are compared with the
/// same bits of `val`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Test {
    pub word: u32,
    pub mask: u64,
    pub val: u64,
}

impl Test {
    /// Every masked bit equals `val` (a conjunction of literals).
    #[inline]
    pub fn cube(&self, s: &[u64]) -> bool {
        s[self.word as usize] & self.mask == self.val
    }

    /// Some masked bit equals `val` (a disjunction of literals).
    #[inline]
    pub fn clause(&self, s: &[u64]) -> bool {
        !(s[self.word as usize] ^ self.val) & self.mask != 0
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(bool),
    /// All tests `tests[start..start+len]` hold as cubes.
    Cube(u32, u32),
    /// Some test of `tests[start..start+len]` holds as a clause.
    Clause(u32, u32),
    /// All children `kids[start..start+len]` hold.
    And(u32, u32),
    /// Some child holds.
    Or(u32, u32),
    /// The two ops agree (`want == true`) or differ (`want == false`).
    Eq(u32, u32, bool),
}

/// Intermediate negation normal form.
enum B {
    Const(bool),
    /// (region, var, value the literal requires)
    Lit(Region, u32, bool),
    And(Vec<B>),
    Or(Vec<B>),
    Eq(Box<B>, Box<B>, bool),
}

/// How a compiled formula is evaluated at the top level: the common shapes
/// without recursion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Root {
    /// One cube word test.
    Cube(Test),
    /// One clause word test.
    Clause(Test),
    /// A cube or clause over several words (`leaves[i]`).
    Leaf(u32),
    /// A disjunction (`or`) or conjunction of cubes and clauses
    /// (`leaves[start..start+len]`): skill postconditions `pre -> post'`,
    /// frame axioms, exactly-one constraints.
    Leaves { or: bool, start: u32, len: u32 },
    /// Anything else: an op of the program.
    Op(u32),
}

/// A cube (`clause == false`) or clause over `tests[start..start+len]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Leaf {
    clause: bool,
    start: u32,
    len: u32,
}

/// Formulas whose written-out tree is larger than this (heavily shared
/// DAGs from slugsin buffers) are left to [`mend_logic::Compiled`], which
/// keeps the sharing; expanding them here could be exponential.
pub(crate) const MAX_TREE: u128 = 4096;

#[derive(Clone, Debug, Default)]
pub(crate) struct Program {
    ops: Vec<Op>,
    tests: Vec<Test>,
    kids: Vec<u32>,
    leaves: Vec<Leaf>,
}

impl Program {
    /// Compiles a Boolean formula (integer comparisons must be lowered
    /// first) whose literals have at most one prime. Returns `None` if the
    /// formula has a comparison or a double prime, or is too large.
    pub fn compile(&mut self, f: &Formula, layout: Layout) -> Option<Root> {
        if mend_logic::print::tree_size(f) > MAX_TREE {
            return None;
        }
        let b = nnf(f, false)?;
        let op = self.finish(b, layout);
        let leaf = |op: &Op| match *op {
            Op::Cube(start, len) => Some(Leaf { clause: false, start, len }),
            Op::Clause(start, len) => Some(Leaf { clause: true, start, len }),
            _ => None,
        };
        let top = self.ops[op as usize];
        if let Some(l) = leaf(&top) {
            let t = self.tests[l.start as usize];
            return Some(match (l.len, l.clause) {
                (1, false) => Root::Cube(t),
                (1, true) => Root::Clause(t),
                _ => {
                    self.leaves.push(l);
                    Root::Leaf(self.leaves.len() as u32 - 1)
                }
            });
        }
        Some(match top {
            Op::And(ks, kl) | Op::Or(ks, kl) => {
                let kids: Option<Vec<Leaf>> =
                    self.kids[ks as usize..(ks + kl) as usize].iter().map(|&k| leaf(&self.ops[k as usize])).collect();
                match kids {
                    Some(kids) => {
                        let start = self.leaves.len() as u32;
                        self.leaves.extend(kids);
                        Root::Leaves { or: matches!(top, Op::Or(..)), start, len: kl }
                    }
                    None => Root::Op(op),
                }
            }
            _ => Root::Op(op),
        })
    }

    /// Evaluates a root. The common shapes are evaluated without
    /// short-circuiting: each is a handful of word tests whose outcome
    /// varies from step to step, and a mispredicted branch costs more than
    /// the tests it would skip.
    #[inline]
    pub fn eval_root(&self, root: Root, s: &[u64]) -> bool {
        match root {
            Root::Cube(t) => t.cube(s),
            Root::Clause(t) => t.clause(s),
            Root::Leaf(i) => self.leaf(self.leaves[i as usize], s),
            Root::Leaves { or: true, start, len } => {
                self.leaves[start as usize..(start + len) as usize].iter().fold(false, |acc, l| acc | self.leaf(*l, s))
            }
            Root::Leaves { or: false, start, len } => {
                self.leaves[start as usize..(start + len) as usize].iter().fold(true, |acc, l| acc & self.leaf(*l, s))
            }
            Root::Op(op) => self.eval(op, s),
        }
    }

    #[inline]
    fn leaf(&self, l: Leaf, s: &[u64]) -> bool {
        let tests = &self.tests[l.start as usize..(l.start + l.len) as usize];
        if l.clause {
            tests.iter().fold(false, |acc, t| acc | t.clause(s))
        } else {
            tests.iter().fold(true, |acc, t| acc & t.cube(s))
        }
    }

    fn eval(&self, op: u32, s: &[u64]) -> bool {
        match self.ops[op as usize] {
            Op::Const(b) => b,
            Op::Cube(start, len) => self.tests[start as usize..(start + len) as usize].iter().all(|t| t.cube(s)),
            Op::Clause(start, len) => self.tests[start as usize..(start + len) as usize].iter().any(|t| t.clause(s)),
            Op::And(start, len) => self.kids[start as usize..(start + len) as usize].iter().all(|&k| self.eval(k, s)),
            Op::Or(start, len) => self.kids[start as usize..(start + len) as usize].iter().any(|&k| self.eval(k, s)),
            Op::Eq(a, b, want) => (self.eval(a, s) == self.eval(b, s)) == want,
        }
    }

    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        (self.ops.len() - 1) as u32
    }

    fn finish(&mut self, b: B, layout: Layout) -> u32 {
        match b {
            B::Const(v) => self.push(Op::Const(v)),
            B::Lit(region, var, value) => {
                let (start, len) = self.push_tests(&[(region, var, value)], layout);
                self.push(Op::Cube(start, len))
            }
            B::Eq(a, b, want) => {
                let a = self.finish(*a, layout);
                let b = self.finish(*b, layout);
                self.push(Op::Eq(a, b, want))
            }
            B::And(items) => self.finish_nary(items, true, layout),
            B::Or(items) => self.finish_nary(items, false, layout),
        }
    }

    /// An n-ary conjunction (`and`) or disjunction: nested ones of the same
    /// kind are flattened, literals merged into one cube or clause that is
    /// tested before the other children (it is the cheapest).
    fn finish_nary(&mut self, items: Vec<B>, and: bool, layout: Layout) -> u32 {
        let mut lits: Vec<(Region, u32, bool)> = Vec::new();
        let mut rest: Vec<B> = Vec::new();
        let mut stack = items;
        stack.reverse();
        while let Some(b) = stack.pop() {
            match b {
                B::Const(v) if v == and => {}
                B::Const(v) => return self.push(Op::Const(v)),
                B::Lit(r, v, val) => lits.push((r, v, val)),
                B::And(inner) if and => stack.extend(inner.into_iter().rev()),
                B::Or(inner) if !and => stack.extend(inner.into_iter().rev()),
                other => rest.push(other),
            }
        }
        lits.sort_by_key(|&(r, v, _)| layout.position(r, v));
        lits.dedup();
        // Both polarities of one bit: the conjunction is false, the
        // disjunction true.
        if lits.windows(2).any(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1) {
            return self.push(Op::Const(!and));
        }
        let leaf = if lits.is_empty() {
            None
        } else {
            let (start, len) = self.push_tests(&lits, layout);
            Some(if and { Op::Cube(start, len) } else { Op::Clause(start, len) })
        };
        if rest.is_empty() {
            return match leaf {
                Some(op) => self.push(op),
                None => self.push(Op::Const(and)),
            };
        }
        if rest.len() == 1 && leaf.is_none() {
            let only = rest.pop().map(|b| self.finish(b, layout));
            return only.unwrap_or_else(|| self.push(Op::Const(and)));
        }
        let mut children: Vec<u32> = Vec::with_capacity(rest.len() + 1);
        if let Some(op) = leaf {
            children.push(self.push(op));
        }
        for b in rest {
            let k = self.finish(b, layout);
            children.push(k);
        }
        let start = self.kids.len() as u32;
        let len = children.len() as u32;
        self.kids.extend(children);
        self.push(if and { Op::And(start, len) } else { Op::Or(start, len) })
    }

    fn push_tests(&mut self, lits: &[(Region, u32, bool)], layout: Layout) -> (u32, u32) {
        let mut words: BTreeMap<usize, (u64, u64)> = BTreeMap::new();
        for &(r, v, val) in lits {
            let (w, bit) = layout.position(r, v);
            let e = words.entry(w).or_default();
            e.0 |= 1 << bit;
            if val {
                e.1 |= 1 << bit;
            }
        }
        let start = self.tests.len() as u32;
        for (w, (mask, val)) in words {
            self.tests.push(Test { word: w as u32, mask, val });
        }
        (start, self.tests.len() as u32 - start)
    }
}

fn lit(l: Lit, value: bool) -> Option<B> {
    let region = match l.primes {
        0 => Region::Current,
        1 => Region::Next,
        _ => return None,
    };
    Some(B::Lit(region, l.var.0, value))
}

/// A literal, possibly under negations: (literal, polarity).
fn as_literal(f: &Formula) -> Option<(Lit, bool)> {
    match f.node() {
        Node::Var(l) => Some((*l, true)),
        Node::Not(a) => as_literal(a).map(|(l, p)| (l, !p)),
        _ => None,
    }
}

/// `a <-> b` (or, with `equal == false`, `a ^ b`) between `v` and `v'`
/// of one variable, as a literal on the changed bit. With polarity `p`
/// meaning "the literal is `v`" (true) or "`!v`" (false), the two literals
/// are equal iff `v ^ v' == (pa != pb)`.
fn change_literal(a: &Formula, b: &Formula, equal: bool, neg: bool) -> Option<B> {
    let (la, pa) = as_literal(a)?;
    let (lb, pb) = as_literal(b)?;
    if la.var != lb.var || la.primes + lb.primes != 1 {
        return None;
    }
    let changed_when_equal = pa != pb;
    let want = changed_when_equal == (equal != neg);
    Some(B::Lit(Region::Changed, la.var.0, want))
}

/// Negation normal form of `f` (or of `!f` when `neg`).
fn nnf(f: &Formula, neg: bool) -> Option<B> {
    Some(match f.node() {
        Node::Const(b) => B::Const(*b != neg),
        Node::Var(l) => lit(*l, !neg)?,
        Node::Not(a) => nnf(a, !neg)?,
        Node::Cmp(..) => return None,
        Node::Bin(op, a, b) => match (op, neg) {
            (BinOp::And, false) | (BinOp::Or, true) => B::And(vec![nnf(a, neg)?, nnf(b, neg)?]),
            (BinOp::Or, false) | (BinOp::And, true) => B::Or(vec![nnf(a, neg)?, nnf(b, neg)?]),
            (BinOp::Implies, false) => B::Or(vec![nnf(a, true)?, nnf(b, false)?]),
            (BinOp::Implies, true) => B::And(vec![nnf(a, false)?, nnf(b, true)?]),
            (BinOp::Iff | BinOp::Xor, _) => {
                let equal = matches!(op, BinOp::Iff);
                match change_literal(a, b, equal, neg) {
                    Some(l) => l,
                    None => B::Eq(Box::new(nnf(a, false)?), Box::new(nnf(b, false)?), equal != neg),
                }
            }
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_logic::{Assignment, Format, VarId};

    /// Packs an assignment (values at primes 0 and 1) into the layout.
    fn pack(a: &Assignment, n: usize, layout: Layout) -> Vec<u64> {
        let mut s = vec![0u64; layout.total_words()];
        for v in 0..n as u32 {
            for (region, primes) in [(Region::Current, 0), (Region::Next, 1)] {
                let (w, bit) = layout.position(region, v);
                if a.get(Lit { var: VarId(v), primes }) {
                    s[w] |= 1 << bit;
                }
            }
        }
        Layout::fill_changed(&mut s);
        s
    }

    #[test]
    fn agrees_with_tree_evaluation_on_every_assignment() {
        let text = "[INPUT]\na\nb\nc\n[OUTPUT]\ny\n[ENV_TRANS]\n\
            !(a & b)\na -> a'\n(a <-> !a') | (b <-> b') -> (c <-> c')\n!(a' <-> a) ^ (y & !c)\n\
            y & a & !b -> (b' & !a')\n(a | TRUE) & (b | FALSE)\na & !a | c & !c\n(a <-> b) <-> (c ^ y)\n";
        let spec = mend_logic::parse_str("t", text, Format::StructuredSlugsPlus).unwrap();
        let n = spec.vars.len();
        let layout = Layout::new(n);
        let mut p = Program::default();
        let formulas: Vec<_> = spec.formulas(mend_logic::Section::EnvTrans).map(|f| f.formula.clone()).collect();
        let roots: Vec<Root> = formulas.iter().map(|f| p.compile(f, layout).unwrap()).collect();
        assert!(matches!(roots[0], Root::Clause(_)), "{:?}", roots[0]);
        assert!(matches!(roots[1], Root::Clause(_)), "{:?}", roots[1]);
        for bits in 0u32..(1 << (2 * n)) {
            let mut a = Assignment::new(n);
            for v in 0..n as u32 {
                a.set_var(VarId(v), 0, bits >> v & 1 == 1);
                a.set_var(VarId(v), 1, bits >> (v + n as u32) & 1 == 1);
            }
            let s = pack(&a, n, layout);
            for (f, r) in formulas.iter().zip(&roots) {
                assert_eq!(p.eval_root(*r, &s), mend_logic::eval::eval(f, &spec.vars, &a), "{f:?} at {bits:b}");
            }
        }
    }

    #[test]
    fn refuses_double_primes() {
        let spec = mend_logic::parse_str("t", "[INPUT]\na\n[CHANGE_CONS]\na''\n", Format::StructuredSlugsPlus).unwrap();
        let f = spec.formulas(mend_logic::Section::ChangeCons).next().unwrap().formula.clone();
        assert!(Program::default().compile(&f, Layout::new(1)).is_none());
    }
}
