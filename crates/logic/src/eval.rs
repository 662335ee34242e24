//! Direct evaluation of formulas on assignments held as bit vectors, for
//! the runtime monitor: no BDDs, no allocation per check.

use crate::formula::{BinOp, CmpOp, Formula, IntExpr, Lit, Node};
use crate::vars::{VarId, VarTable};
use crate::NodeMap;

/// Slots per variable: current, next, next-next.
const TIMES: usize = 3;

/// Values of every variable at the three time points (x, x', x'').
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Assignment {
    words: Vec<u64>,
}

impl Assignment {
    /// All variables false at all three time points, for `num_vars` Boolean
    /// variables.
    pub fn new(num_vars: usize) -> Self {
        Assignment { words: vec![0; (num_vars * TIMES).div_ceil(64).max(1)] }
    }

    #[inline]
    fn slot(l: Lit) -> usize {
        l.var.0 as usize * TIMES + l.primes as usize
    }

    #[inline]
    /// The value of one occurrence (`false` for a variable beyond the table).
    pub fn get(&self, l: Lit) -> bool {
        let s = Self::slot(l);
        self.words.get(s >> 6).is_some_and(|w| (w >> (s & 63)) & 1 == 1)
    }

    #[inline]
    /// Sets the value of one occurrence (ignored beyond the table).
    pub fn set(&mut self, l: Lit, value: bool) {
        let s = Self::slot(l);
        if let Some(w) = self.words.get_mut(s >> 6) {
            if value {
                *w |= 1 << (s & 63);
            } else {
                *w &= !(1 << (s & 63));
            }
        }
    }

    /// Sets variable `var` at time `primes` (0, 1 or 2).
    pub fn set_var(&mut self, var: VarId, primes: u8, value: bool) {
        self.set(Lit { var, primes }, value)
    }

    /// Sets an integer variable's bits to `value - min`. Returns false (and
    /// changes nothing) when the value is out of its range.
    pub fn set_int(&mut self, vars: &VarTable, int: crate::vars::IntId, primes: u8, value: u64) -> bool {
        let iv = vars.int_var(int);
        if value < iv.min || value > iv.max {
            return false;
        }
        let raw = value - iv.min;
        for (i, &b) in iv.bits.iter().enumerate() {
            self.set(Lit { var: b, primes }, raw >> i & 1 == 1);
        }
        true
    }
}

/// Tree-walking evaluation; fine for one-off checks. Use [`Compiled`] in
/// loops.
pub fn eval(f: &Formula, vars: &VarTable, a: &Assignment) -> bool {
    match f.node() {
        Node::Const(b) => *b,
        Node::Var(l) => a.get(*l),
        Node::Not(x) => !eval(x, vars, a),
        Node::Bin(op, x, y) => {
            let x = eval(x, vars, a);
            match op {
                BinOp::And => x && eval(y, vars, a),
                BinOp::Or => x || eval(y, vars, a),
                BinOp::Implies => !x || eval(y, vars, a),
                BinOp::Xor => x ^ eval(y, vars, a),
                BinOp::Iff => x == eval(y, vars, a),
            }
        }
        Node::Cmp(op, x, y) => cmp(*op, x, y, vars, a),
    }
}

fn cmp(op: CmpOp, x: &IntExpr, y: &IntExpr, vars: &VarTable, a: &Assignment) -> bool {
    let get = |l: Lit| a.get(l);
    // Values only overflow u64 for absurd sums; Slugs' adders never wrap, so
    // a saturated value compares as "very large", which is what it is.
    let xv = x.value(vars, &get).unwrap_or(u64::MAX);
    let yv = y.value(vars, &get).unwrap_or(u64::MAX);
    op.holds(xv, yv)
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(bool),
    Lit(usize),
    Not,
    And,
    Or,
    Xor,
    Iff,
    Implies,
    /// Value of a memoised shared sub-formula.
    Load(usize),
    Store(usize),
    /// Integer comparison, kept as a tree (rare in robot specs).
    Cmp(usize),
}

/// A formula flattened to a postfix program over bit slots: evaluating it
/// is a tight loop with a small fixed stack. Shared sub-formulas (DAGs from
/// slugsin buffers) are evaluated once per check.
#[derive(Clone, Debug)]
pub struct Compiled {
    ops: Vec<Op>,
    cmps: Vec<(CmpOp, IntExpr, IntExpr)>,
    memo_slots: usize,
    max_stack: usize,
}

impl Compiled {
    /// Compiles a formula; shared sub-formulas get one memo slot each.
    pub fn new(f: &Formula) -> Self {
        let mut uses: NodeMap<usize> = NodeMap::default();
        f.visit_dag(|n| {
            for c in n.children() {
                *uses.entry(c.ptr()).or_default() += 1;
            }
        });
        let mut c = Compiled { ops: Vec::new(), cmps: Vec::new(), memo_slots: 0, max_stack: 0 };
        let mut slots = NodeMap::default();
        c.emit(f, &uses, &mut slots);
        let mut depth = 0usize;
        for op in &c.ops {
            match op {
                Op::Const(_) | Op::Lit(_) | Op::Load(_) | Op::Cmp(_) => depth += 1,
                Op::And | Op::Or | Op::Xor | Op::Iff | Op::Implies => depth -= 1,
                Op::Not | Op::Store(_) => {}
            }
            c.max_stack = c.max_stack.max(depth);
        }
        c
    }

    fn emit(&mut self, f: &Formula, uses: &NodeMap<usize>, slots: &mut NodeMap<usize>) {
        if let Some(&s) = slots.get(&f.ptr()) {
            self.ops.push(Op::Load(s));
            return;
        }
        match f.node() {
            Node::Const(b) => self.ops.push(Op::Const(*b)),
            Node::Var(l) => self.ops.push(Op::Lit(Assignment::slot(*l))),
            Node::Not(a) => {
                self.emit(a, uses, slots);
                self.ops.push(Op::Not);
            }
            Node::Bin(op, a, b) => {
                self.emit(a, uses, slots);
                self.emit(b, uses, slots);
                self.ops.push(match op {
                    BinOp::And => Op::And,
                    BinOp::Or => Op::Or,
                    BinOp::Xor => Op::Xor,
                    BinOp::Iff => Op::Iff,
                    BinOp::Implies => Op::Implies,
                });
            }
            Node::Cmp(op, a, b) => {
                self.cmps.push((*op, a.clone(), b.clone()));
                self.ops.push(Op::Cmp(self.cmps.len() - 1));
            }
        }
        let shared = uses.get(&f.ptr()).copied().unwrap_or(0) > 1;
        if shared && !matches!(f.node(), Node::Const(_) | Node::Var(_)) {
            let s = self.memo_slots;
            self.memo_slots += 1;
            slots.insert(f.ptr(), s);
            self.ops.push(Op::Store(s));
        }
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether there are no instructions (never for a compiled formula).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The formula's value under `a`, as [`eval`] computes it.
    pub fn eval(&self, vars: &VarTable, a: &Assignment) -> bool {
        // Small formulas (the common case) use a stack buffer.
        if self.max_stack <= 64 && self.memo_slots <= 64 {
            let mut stack = [false; 64];
            let mut memo = [false; 64];
            self.run(vars, a, &mut stack, &mut memo)
        } else {
            let mut stack = vec![false; self.max_stack.max(1)];
            let mut memo = vec![false; self.memo_slots];
            self.run(vars, a, &mut stack, &mut memo)
        }
    }

    #[inline]
    fn run(&self, vars: &VarTable, a: &Assignment, stack: &mut [bool], memo: &mut [bool]) -> bool {
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(b) => {
                    stack[sp] = b;
                    sp += 1;
                }
                Op::Lit(s) => {
                    stack[sp] = a.words.get(s >> 6).is_some_and(|w| (w >> (s & 63)) & 1 == 1);
                    sp += 1;
                }
                Op::Not => stack[sp - 1] = !stack[sp - 1],
                Op::And | Op::Or | Op::Xor | Op::Iff | Op::Implies => {
                    let y = stack[sp - 1];
                    let x = stack[sp - 2];
                    sp -= 1;
                    stack[sp - 1] = match *op {
                        Op::And => x && y,
                        Op::Or => x || y,
                        Op::Xor => x ^ y,
                        Op::Iff => x == y,
                        _ => !x || y,
                    };
                }
                Op::Load(s) => {
                    stack[sp] = memo[s];
                    sp += 1;
                }
                Op::Store(s) => memo[s] = stack[sp - 1],
                Op::Cmp(i) => {
                    let (op, x, y) = &self.cmps[i];
                    stack[sp] = cmp(*op, x, y, vars, a);
                    sp += 1;
                }
            }
        }
        sp == 1 && stack[0]
    }
}
