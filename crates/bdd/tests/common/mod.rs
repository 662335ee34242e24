//! Helpers shared by the integration tests: truth tables and an independent
//! formula evaluator used as the oracle.
#![allow(dead_code)]

use mend_bdd::{BddError, BddManager};

/// `assignment[v]` for the `i`-th row of a truth table over `n` variables.
pub fn row(i: u64, n: u32) -> Vec<bool> {
    (0..n).map(|v| (i >> v) & 1 == 1).collect()
}

/// The truth table of `f` over all the manager's variables.
pub fn table<M: BddManager>(m: &M, f: &M::Bdd) -> Vec<bool> {
    let n = m.num_vars();
    (0..1u64 << n).map(|i| m.eval(f, &row(i, n))).collect()
}

/// The truth table of a closure.
pub fn table_of(n: u32, f: impl Fn(&[bool]) -> bool) -> Vec<bool> {
    (0..1u64 << n).map(|i| f(&row(i, n))).collect()
}

/// A small formula language, evaluated directly (the oracle) and built into
/// BDDs through the trait.
#[derive(Clone, Debug)]
pub enum Expr {
    Const(bool),
    Var(u32),
    Not(Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    Xor(Box<Expr>, Box<Expr>),
    Iff(Box<Expr>, Box<Expr>),
    Imp(Box<Expr>, Box<Expr>),
    Ite(Box<Expr>, Box<Expr>, Box<Expr>),
    Exists(Vec<u32>, Box<Expr>),
    Forall(Vec<u32>, Box<Expr>),
    AndExists(Vec<u32>, Box<Expr>, Box<Expr>),
    ImpForall(Vec<u32>, Box<Expr>, Box<Expr>),
    /// parallel renaming `(from, to)`
    Rename(Vec<(u32, u32)>, Box<Expr>),
    Restrict(Vec<(u32, bool)>, Box<Expr>),
}

fn quantify(vars: &[u32], a: &[bool], universal: bool, f: &dyn Fn(&[bool]) -> bool) -> bool {
    let mut vars = vars.to_vec();
    vars.sort_unstable();
    vars.dedup();
    let mut b = a.to_vec();
    for bits in 0..1u64 << vars.len() {
        for (i, &v) in vars.iter().enumerate() {
            b[v as usize] = (bits >> i) & 1 == 1;
        }
        let r = f(&b);
        if universal && !r {
            return false;
        }
        if !universal && r {
            return true;
        }
    }
    universal
}

impl Expr {
    pub fn eval(&self, a: &[bool]) -> bool {
        use Expr::*;
        match self {
            Const(b) => *b,
            Var(v) => a[*v as usize],
            Not(f) => !f.eval(a),
            And(f, g) => f.eval(a) && g.eval(a),
            Or(f, g) => f.eval(a) || g.eval(a),
            Xor(f, g) => f.eval(a) != g.eval(a),
            Iff(f, g) => f.eval(a) == g.eval(a),
            Imp(f, g) => !f.eval(a) || g.eval(a),
            Ite(c, t, e) => {
                if c.eval(a) {
                    t.eval(a)
                } else {
                    e.eval(a)
                }
            }
            Exists(vs, f) => quantify(vs, a, false, &|b| f.eval(b)),
            Forall(vs, f) => quantify(vs, a, true, &|b| f.eval(b)),
            AndExists(vs, f, g) => quantify(vs, a, false, &|b| f.eval(b) && g.eval(b)),
            ImpForall(vs, f, g) => quantify(vs, a, true, &|b| !f.eval(b) || g.eval(b)),
            Rename(pairs, f) => {
                // f[from := to] at a is f at the point where from reads a[to]
                let mut b = a.to_vec();
                for &(from, to) in pairs {
                    b[from as usize] = a[to as usize];
                }
                f.eval(&b)
            }
            Restrict(lits, f) => {
                // contradictory literals restrict to false
                if lits.iter().any(|&(v, x)| lits.iter().any(|&(w, y)| v == w && x != y)) {
                    return false;
                }
                let mut b = a.to_vec();
                for &(v, val) in lits {
                    b[v as usize] = val;
                }
                f.eval(&b)
            }
        }
    }

    pub fn build<M: BddManager>(&self, m: &M) -> Result<M::Bdd, BddError> {
        use Expr::*;
        Ok(match self {
            Const(b) => m.constant(*b),
            Var(v) => m.var(*v)?,
            Not(f) => m.not(&f.build(m)?)?,
            And(f, g) => m.and(&f.build(m)?, &g.build(m)?)?,
            Or(f, g) => m.or(&f.build(m)?, &g.build(m)?)?,
            Xor(f, g) => m.xor(&f.build(m)?, &g.build(m)?)?,
            Iff(f, g) => m.iff(&f.build(m)?, &g.build(m)?)?,
            Imp(f, g) => m.imp(&f.build(m)?, &g.build(m)?)?,
            Ite(c, t, e) => m.ite(&c.build(m)?, &t.build(m)?, &e.build(m)?)?,
            Exists(vs, f) => m.exists(&f.build(m)?, &m.varset(vs)?)?,
            Forall(vs, f) => m.forall(&f.build(m)?, &m.varset(vs)?)?,
            AndExists(vs, f, g) => m.and_exists(&f.build(m)?, &g.build(m)?, &m.varset(vs)?)?,
            ImpForall(vs, f, g) => m.imp_forall(&f.build(m)?, &g.build(m)?, &m.varset(vs)?)?,
            Rename(pairs, f) => m.rename(&f.build(m)?, &m.renaming(pairs)?)?,
            Restrict(lits, f) => m.restrict(&f.build(m)?, lits)?,
        })
    }
}

/// The lexicographically smallest assignment of `vars` (in that order) that
/// extends to a row where `t` is true.
pub fn min_values(t: &[bool], n: u32, vars: &[u32]) -> Option<Vec<bool>> {
    (0..1u64 << n)
        .filter(|&i| t[i as usize])
        .map(|i| {
            let r = row(i, n);
            vars.iter().map(|&v| r[v as usize]).collect::<Vec<bool>>()
        })
        .min()
}

/// `x == y` over `k`-bit vectors, where `x[i]` is variable `xs[i]` and
/// `y[i]` is `ys[i]`.
pub fn equal_vectors<M: BddManager>(m: &M, xs: &[u32], ys: &[u32]) -> Result<M::Bdd, BddError> {
    let mut acc = m.tt();
    for (&x, &y) in xs.iter().zip(ys) {
        let e = m.iff(&m.var(x)?, &m.var(y)?)?;
        acc = m.and(&acc, &e)?;
    }
    Ok(acc)
}

/// The product bits of an `n` x `n` multiplier, a = vars 0, 2, 4, ..., b =
/// vars 1, 3, 5, ... (LSB first); the middle bits blow up for every order.
pub fn multiplier<M: BddManager>(m: &M, n: u32) -> Result<Vec<M::Bdd>, BddError> {
    let a: Vec<M::Bdd> = (0..n).map(|i| m.var(2 * i)).collect::<Result<_, _>>()?;
    let b: Vec<M::Bdd> = (0..n).map(|i| m.var(2 * i + 1)).collect::<Result<_, _>>()?;
    let mut acc: Vec<M::Bdd> = vec![m.ff(); 2 * n as usize];
    for (i, bi) in b.iter().enumerate() {
        let mut carry = m.ff();
        for (j, aj) in a.iter().enumerate() {
            let p = m.and(aj, bi)?;
            let s = &acc[i + j];
            let sp = m.xor(s, &p)?;
            let sum = m.xor(&sp, &carry)?;
            carry = m.or(&m.and(s, &p)?, &m.and(&carry, &sp)?)?;
            acc[i + j] = sum;
        }
        acc[i + n as usize] = carry;
    }
    Ok(acc)
}
