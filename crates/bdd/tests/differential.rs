//! Differential test: random "programs" of BDD operations over 8 variables
//! run on both backends must give the same functions, and the same as a
//! third, BDD-free oracle that runs the program on 256-row truth tables.

mod common;

use common::{min_values, table};
use mend_bdd::{BddError, BddManager, BddOptions, BiodivineManager, OxiddManager};
use proptest::prelude::*;
use proptest::sample::Index;

const N: u32 = 8;
const ROWS: usize = 1 << N;

/// An operand: an earlier result, either one of the last few (to grow deep
/// functions) or any (to reach the variables).
#[derive(Clone, Debug)]
struct Arg(bool, Index);

impl Arg {
    fn resolve(&self, len: usize) -> usize {
        if self.0 {
            len - 1 - self.1.index(len.min(6))
        } else {
            self.1.index(len)
        }
    }
}

/// One step; operands are earlier results.
#[derive(Clone, Debug)]
enum Op {
    Const(bool),
    Not(Arg),
    And(Arg, Arg),
    Or(Arg, Arg),
    Xor(Arg, Arg),
    Iff(Arg, Arg),
    Imp(Arg, Arg),
    Ite(Arg, Arg, Arg),
    Exists(Vec<u32>, Arg),
    Forall(Vec<u32>, Arg),
    AndExists(Vec<u32>, Arg, Arg),
    ImpForall(Vec<u32>, Arg, Arg),
    Rename(Vec<(u32, u32)>, Arg),
    Restrict(Vec<(u32, bool)>, Arg),
    PickMinCube(Vec<u32>, Arg),
}

/// A program: results `0..N` are the variables, then one result per op.
#[derive(Clone, Debug)]
struct Program(Vec<Op>);

type Table = Vec<bool>;

fn bit(i: usize, v: u32) -> bool {
    (i >> v) & 1 == 1
}

fn with_bit(i: usize, v: u32, b: bool) -> usize {
    if b {
        i | (1 << v)
    } else {
        i & !(1 << v)
    }
}

fn quant(t: &Table, vars: &[u32], universal: bool) -> Table {
    let mut vars = vars.to_vec();
    vars.sort_unstable();
    vars.dedup();
    (0..ROWS)
        .map(|i| {
            let mut vals = (0..1usize << vars.len()).map(|m| {
                let j = vars.iter().enumerate().fold(i, |j, (k, &v)| with_bit(j, v, bit(m, k as u32)));
                t[j]
            });
            if universal {
                vals.all(|b| b)
            } else {
                vals.any(|b| b)
            }
        })
        .collect()
}

fn zip(a: &Table, b: &Table, f: impl Fn(bool, bool) -> bool) -> Table {
    a.iter().zip(b).map(|(&x, &y)| f(x, y)).collect()
}

impl Program {
    /// The oracle: every result as a truth table.
    fn tables(&self) -> Vec<Table> {
        let mut ts: Vec<Table> = (0..N).map(|v| (0..ROWS).map(|i| bit(i, v)).collect()).collect();
        for op in &self.0 {
            let get = |ix: &Arg| ts[ix.resolve(ts.len())].clone();
            let t = match op {
                Op::Const(b) => vec![*b; ROWS],
                Op::Not(a) => get(a).iter().map(|b| !b).collect(),
                Op::And(a, b) => zip(&get(a), &get(b), |x, y| x && y),
                Op::Or(a, b) => zip(&get(a), &get(b), |x, y| x || y),
                Op::Xor(a, b) => zip(&get(a), &get(b), |x, y| x != y),
                Op::Iff(a, b) => zip(&get(a), &get(b), |x, y| x == y),
                Op::Imp(a, b) => zip(&get(a), &get(b), |x, y| !x || y),
                Op::Ite(c, t, e) => {
                    let (c, t, e) = (get(c), get(t), get(e));
                    (0..ROWS).map(|i| if c[i] { t[i] } else { e[i] }).collect()
                }
                Op::Exists(vs, a) => quant(&get(a), vs, false),
                Op::Forall(vs, a) => quant(&get(a), vs, true),
                Op::AndExists(vs, a, b) => quant(&zip(&get(a), &get(b), |x, y| x && y), vs, false),
                Op::ImpForall(vs, a, b) => quant(&zip(&get(a), &get(b), |x, y| !x || y), vs, true),
                Op::Rename(pairs, a) => {
                    let t = get(a);
                    (0..ROWS).map(|i| t[pairs.iter().fold(i, |j, &(from, to)| with_bit(j, from, bit(i, to)))]).collect()
                }
                Op::Restrict(lits, a) => {
                    let t = get(a);
                    let contradictory = lits.iter().any(|&(v, x)| lits.iter().any(|&(w, y)| v == w && x != y));
                    (0..ROWS)
                        .map(|i| !contradictory && t[lits.iter().fold(i, |j, &(v, b)| with_bit(j, v, b))])
                        .collect()
                }
                Op::PickMinCube(vs, a) => {
                    let t = get(a);
                    let min = min_values(&t, N, vs);
                    (0..ROWS)
                        .map(|i| t[i] && min.as_ref().is_some_and(|m| vs.iter().zip(m).all(|(&v, &b)| bit(i, v) == b)))
                        .collect()
                }
            };
            ts.push(t);
        }
        ts
    }

    /// Run the program through a backend.
    fn run<M: BddManager>(&self, m: &M) -> Result<Vec<M::Bdd>, BddError> {
        let mut fs: Vec<M::Bdd> = (0..N).map(|v| m.var(v)).collect::<Result<_, _>>()?;
        for op in &self.0 {
            let get = |ix: &Arg| fs[ix.resolve(fs.len())].clone();
            let f = match op {
                Op::Const(b) => m.constant(*b),
                Op::Not(a) => m.not(&get(a))?,
                Op::And(a, b) => m.and(&get(a), &get(b))?,
                Op::Or(a, b) => m.or(&get(a), &get(b))?,
                Op::Xor(a, b) => m.xor(&get(a), &get(b))?,
                Op::Iff(a, b) => m.iff(&get(a), &get(b))?,
                Op::Imp(a, b) => m.imp(&get(a), &get(b))?,
                Op::Ite(c, t, e) => m.ite(&get(c), &get(t), &get(e))?,
                Op::Exists(vs, a) => m.exists(&get(a), &m.varset(vs)?)?,
                Op::Forall(vs, a) => m.forall(&get(a), &m.varset(vs)?)?,
                Op::AndExists(vs, a, b) => m.and_exists(&get(a), &get(b), &m.varset(vs)?)?,
                Op::ImpForall(vs, a, b) => m.imp_forall(&get(a), &get(b), &m.varset(vs)?)?,
                Op::Rename(pairs, a) => m.rename(&get(a), &m.renaming(pairs)?)?,
                Op::Restrict(lits, a) => m.restrict(&get(a), lits)?,
                Op::PickMinCube(vs, a) => m.pick_min_cube(&get(a), vs)?,
            };
            fs.push(f);
        }
        Ok(fs)
    }
}

fn vars() -> impl Strategy<Value = Vec<u32>> {
    prop::collection::vec(0..N, 0..4)
}

/// Distinct variables in random order (for pick_min_cube).
fn distinct_vars() -> impl Strategy<Value = Vec<u32>> {
    prop::collection::vec(0..N, 0..=N as usize).prop_map(|mut vs| {
        let mut seen = [false; N as usize];
        vs.retain(|&v| !std::mem::replace(&mut seen[v as usize], true));
        vs
    })
}

fn pairs() -> impl Strategy<Value = Vec<(u32, u32)>> {
    prop::collection::vec((0..N, 0..N), 0..5).prop_map(|ps| {
        let mut seen = [false; N as usize];
        ps.into_iter().filter(|&(from, _)| !std::mem::replace(&mut seen[from as usize], true)).collect()
    })
}

fn op() -> impl Strategy<Value = Op> {
    let ix = || (any::<bool>(), any::<Index>()).prop_map(|(r, i)| Arg(r, i));
    prop_oneof![
        1 => any::<bool>().prop_map(Op::Const),
        2 => ix().prop_map(Op::Not),
        4 => (ix(), ix()).prop_map(|(a, b)| Op::And(a, b)),
        4 => (ix(), ix()).prop_map(|(a, b)| Op::Or(a, b)),
        3 => (ix(), ix()).prop_map(|(a, b)| Op::Xor(a, b)),
        2 => (ix(), ix()).prop_map(|(a, b)| Op::Iff(a, b)),
        2 => (ix(), ix()).prop_map(|(a, b)| Op::Imp(a, b)),
        2 => (ix(), ix(), ix()).prop_map(|(c, t, e)| Op::Ite(c, t, e)),
        1 => (vars(), ix()).prop_map(|(v, a)| Op::Exists(v, a)),
        1 => (vars(), ix()).prop_map(|(v, a)| Op::Forall(v, a)),
        1 => (vars(), ix(), ix()).prop_map(|(v, a, b)| Op::AndExists(v, a, b)),
        1 => (vars(), ix(), ix()).prop_map(|(v, a, b)| Op::ImpForall(v, a, b)),
        1 => (pairs(), ix()).prop_map(|(p, a)| Op::Rename(p, a)),
        1 => (prop::collection::vec((0..N, any::<bool>()), 0..3), ix()).prop_map(|(l, a)| Op::Restrict(l, a)),
        1 => (distinct_vars(), ix()).prop_map(|(v, a)| Op::PickMinCube(v, a)),
    ]
}

fn program() -> impl Strategy<Value = Program> {
    prop::collection::vec(op(), 1..48).prop_map(Program)
}

/// A permutation of `0..N`.
fn order() -> impl Strategy<Value = Vec<u32>> {
    Just((0..N).collect::<Vec<u32>>()).prop_shuffle()
}

fn opts(order: &[u32]) -> BddOptions {
    BddOptions::small().with_initial_order(order.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn backends_agree_with_each_other_and_the_oracle(p in program(), ord in order()) {
        let ox = OxiddManager::new(N, &opts(&ord)).unwrap();
        let bio = BiodivineManager::new(N, &opts(&ord)).unwrap();
        let want = p.tables();
        let fo = p.run(&ox).unwrap();
        let fb = p.run(&bio).unwrap();
        for (i, t) in want.iter().enumerate() {
            let (o, b) = (&fo[i], &fb[i]);
            prop_assert_eq!(&table(&ox, o), t, "oxidd result {}", i);
            prop_assert_eq!(&table(&bio, b), t, "biodivine result {}", i);
            let count = t.iter().filter(|&&x| x).count();
            prop_assert_eq!(ox.sat_count(o, N), count as f64);
            prop_assert_eq!(bio.sat_count(b, N), count as f64);
            prop_assert_eq!(ox.sat_count_exact(o, N + 70), bio.sat_count_exact(b, N + 70));
            // same order, reduced BDDs: same size and support
            prop_assert_eq!(ox.node_count(o), bio.node_count(b));
            prop_assert_eq!(ox.support(o), bio.support(b));
            prop_assert_eq!(ox.is_false(o), count == 0);
            prop_assert_eq!(bio.is_true(b), count == ROWS);
        }
        // equality is semantic: compare the last result with every other
        let last = want.len() - 1;
        for i in 0..want.len() {
            let same = want[i] == want[last];
            prop_assert_eq!(fo[i] == fo[last], same);
            prop_assert_eq!(fb[i] == fb[last], same);
        }
    }

    #[test]
    fn cube_values_agree(p in program(), pick in distinct_vars(), ord in order()) {
        let ox = OxiddManager::new(N, &opts(&ord)).unwrap();
        let bio = BiodivineManager::new(N, &opts(&ord)).unwrap();
        let t = p.tables().pop().unwrap();
        let fo = p.run(&ox).unwrap().pop().unwrap();
        let fb = p.run(&bio).unwrap().pop().unwrap();
        let want = min_values(&t, N, &pick);
        prop_assert_eq!(ox.cube_values(&fo, &pick).unwrap(), want.clone());
        prop_assert_eq!(bio.cube_values(&fb, &pick).unwrap(), want);
    }
}

#[test]
fn programs_are_not_trivial() {
    // guard against a generator that only makes constants and literals
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let m = OxiddManager::new(N, &BddOptions::small()).unwrap();
    let mut sizes: Vec<usize> = (0..200)
        .map(|_| {
            let p = program().new_tree(&mut runner).unwrap().current();
            p.run(&m).unwrap().iter().map(|f| m.node_count(f)).max().unwrap()
        })
        .collect();
    sizes.sort_unstable();
    assert!(sizes[100] >= 5, "median of the largest BDD per program: {}", sizes[100]);
    assert!(sizes[180] >= 12, "90th percentile of the largest BDD per program: {}", sizes[180]);
}
