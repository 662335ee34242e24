//! Lowering integer comparisons to Boolean circuits over the integers'
//! bits, as Slugs' compiler does: ripple-carry addition and unsigned
//! comparison, with constant folding.

use super::{BinOp, CmpOp, Formula, IntExpr, Node};
use crate::vars::VarTable;
use crate::NodeMap;

impl Formula {
    /// Replaces every integer comparison by its Boolean circuit over the
    /// integer's bits, with the same semantics as Slugs' compiler: a variable
    /// counts as bits + min, `+` is exact (one bit wider, no wrap-around),
    /// comparisons are unsigned. Shared sub-circuits stay shared.
    pub fn lower(&self, vars: &VarTable) -> Formula {
        let mut memo = NodeMap::default();
        self.lower_rec(vars, &mut memo)
    }

    fn lower_rec(&self, vars: &VarTable, memo: &mut NodeMap<Formula>) -> Formula {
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

impl IntExpr {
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
    use crate::formula::Lit;
    use crate::vars::{VarKind, VarTable};
    use std::collections::HashMap;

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
