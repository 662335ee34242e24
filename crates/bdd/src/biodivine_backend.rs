//! The biodivine-lib-bdd backend: an independent implementation used to
//! cross-check the oxidd backend in tests.
//!
//! biodivine BDDs are owned vectors over `BddVariable`s `0..n`, and the
//! variable order is the index order, fixed for good. We map our variable
//! `v` to biodivine position `pos_of[v]`, so [`BddOptions::initial_order`]
//! works; reordering after construction does not. Operations never fail
//! (biodivine has no fixed-capacity store). Where this backend could reuse
//! its oxidd counterpart's clever path (e.g. `pick_min_cube`), it uses the
//! plain textbook algorithm instead, so the two backends check each other.

use std::cell::Cell;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

use biodivine_lib_bdd::{op_function, Bdd, BddNode, BddPointer, BddValuation, BddVariable, BddVariableSet};
use num_bigint::BigUint;

use crate::{check_permutation, check_renaming, BddError, BddManager, BddOptions};

/// A Boolean function of a [`BiodivineManager`].
///
/// Equality is semantic: biodivine's node vectors are canonical only up to
/// the order of the nodes, so `==` compares sizes, then vectors, then falls
/// back to `xor == false`; the hash covers only order-independent data.
#[derive(Clone, Debug)]
pub struct BiodivineBdd(Bdd);

impl BiodivineBdd {
    /// The underlying biodivine BDD (over biodivine positions, see the
    /// module docs).
    pub fn as_biodivine(&self) -> &Bdd {
        &self.0
    }
}

impl PartialEq for BiodivineBdd {
    fn eq(&self, other: &Self) -> bool {
        self.0.size() == other.0.size()
            && self.0.num_vars() == other.0.num_vars()
            && (self.0 == other.0 || self.0.xor(&other.0).is_false())
    }
}

impl Eq for BiodivineBdd {}

impl Hash for BiodivineBdd {
    fn hash<H: Hasher>(&self, state: &mut H) {
        // Nodes per variable: identical for all (reduced) BDDs of a function.
        let mut per_var = vec![0u32; self.0.num_vars() as usize];
        for p in self.0.pointers() {
            if !p.is_terminal() {
                per_var[self.0.var_of(p).to_index()] += 1;
            }
        }
        self.0.size().hash(state);
        per_var.hash(state);
    }
}

/// A prepared variable set (biodivine positions).
#[derive(Clone, Debug)]
pub struct BiodivineVarSet(Vec<BddVariable>);

/// A prepared renaming: `map[p]` is the new position of position `p`.
#[derive(Clone, Debug)]
pub struct BiodivineRenaming {
    map: Vec<u16>,
    identity: bool,
}

/// The biodivine backend.
#[derive(Debug)]
pub struct BiodivineManager {
    set: BddVariableSet,
    num_vars: u32,
    /// position of each of our variables
    pos_of: Vec<u16>,
    /// our variable at each position
    var_at: Vec<u32>,
    peak: Cell<usize>,
}

impl BiodivineManager {
    fn pos(&self, v: u32) -> Result<BddVariable, BddError> {
        if v < self.num_vars {
            Ok(BddVariable::from_index(self.pos_of[v as usize] as usize))
        } else {
            Err(BddError::VarOutOfRange { var: v, num_vars: self.num_vars })
        }
    }

    fn out(&self, b: Bdd) -> Result<BiodivineBdd, BddError> {
        if b.size() > self.peak.get() {
            self.peak.set(b.size());
        }
        Ok(BiodivineBdd(b))
    }

    fn lit(&self, p: BddVariable, value: bool) -> Bdd {
        self.set.mk_literal(p, value)
    }

    /// `f[p := map[p]]` for every position at once, by composition:
    /// bottom-up, node `(p, lo, hi)` becomes `ite(map[p], hi', lo')`.
    fn compose(&self, f: &Bdd, map: &[u16]) -> Bdd {
        fn go(mgr: &BiodivineManager, f: &Bdd, map: &[u16], p: BddPointer, memo: &mut Vec<Option<Bdd>>) -> Bdd {
            if let Some(b) = p.as_bool() {
                return if b { mgr.set.mk_true() } else { mgr.set.mk_false() };
            }
            if let Some(done) = &memo[p.to_index()] {
                return done.clone();
            }
            let lo = go(mgr, f, map, f.low_link_of(p), memo);
            let hi = go(mgr, f, map, f.high_link_of(p), memo);
            let var = mgr.set.mk_var(BddVariable::from_index(map[f.var_of(p).to_index()] as usize));
            let r = Bdd::if_then_else(&var, &hi, &lo);
            memo[p.to_index()] = Some(r.clone());
            r
        }
        let mut memo = vec![None; f.size()];
        go(self, f, map, f.root_pointer(), &mut memo)
    }

    /// Relabel nodes in place when that is a valid BDD: the map must be
    /// injective on the support and keep every edge pointing downwards.
    fn relabel(&self, f: &Bdd, map: &[u16]) -> Option<Bdd> {
        let support = f.support_set();
        let mut targets: Vec<u16> = support.iter().map(|v| map[v.to_index()]).collect();
        targets.sort_unstable();
        targets.dedup();
        if targets.len() != support.len() {
            return None;
        }
        let new_var = |p: BddPointer| -> Option<u16> { (!p.is_terminal()).then(|| map[f.var_of(p).to_index()]) };
        for p in f.pointers() {
            let Some(v) = new_var(p) else { continue };
            for c in [f.low_link_of(p), f.high_link_of(p)] {
                if let Some(cv) = new_var(c) {
                    if cv <= v {
                        return None;
                    }
                }
            }
        }
        let nodes: Vec<BddNode> = f
            .clone()
            .to_nodes()
            .into_iter()
            .enumerate()
            .map(|(i, mut n)| {
                if i >= 2 {
                    n.var = BddVariable::from_index(map[n.var.to_index()] as usize);
                }
                n
            })
            .collect();
        Bdd::from_nodes(&nodes).ok()
    }

    /// Slugs' determinize, literally: one conjunction per variable.
    fn determinize(&self, f: &Bdd, vars: &[u32]) -> Result<(Bdd, Vec<bool>), BddError> {
        let mut cur = f.clone();
        let mut values = Vec::with_capacity(vars.len());
        for &v in vars {
            let p = self.pos(v)?;
            let neg = cur.and(&self.lit(p, false));
            if neg.is_false() {
                cur = cur.and(&self.lit(p, true));
                values.push(true);
            } else {
                cur = neg;
                values.push(false);
            }
        }
        Ok((cur, values))
    }
}

impl BddManager for BiodivineManager {
    type Bdd = BiodivineBdd;
    type VarSet = BiodivineVarSet;
    type Renaming = BiodivineRenaming;

    const BACKEND: &'static str = "biodivine";

    fn new(num_vars: u32, opts: &BddOptions) -> Result<Self, BddError> {
        if num_vars > u16::MAX as u32 - 1 {
            return Err(BddError::TooManyVars(num_vars));
        }
        let var_at: Vec<u32> = match &opts.initial_order {
            Some(order) => {
                check_permutation(order, num_vars)?;
                order.clone()
            }
            None => (0..num_vars).collect(),
        };
        let mut pos_of = vec![0u16; num_vars as usize];
        for (p, &v) in var_at.iter().enumerate() {
            pos_of[v as usize] = p as u16;
        }
        Ok(BiodivineManager {
            set: BddVariableSet::new_anonymous(num_vars as u16),
            num_vars,
            pos_of,
            var_at,
            peak: Cell::new(0),
        })
    }

    fn num_vars(&self) -> u32 {
        self.num_vars
    }

    fn tt(&self) -> BiodivineBdd {
        BiodivineBdd(self.set.mk_true())
    }

    fn ff(&self) -> BiodivineBdd {
        BiodivineBdd(self.set.mk_false())
    }

    fn var(&self, v: u32) -> Result<BiodivineBdd, BddError> {
        let p = self.pos(v)?;
        self.out(self.lit(p, true))
    }

    fn not_var(&self, v: u32) -> Result<BiodivineBdd, BddError> {
        let p = self.pos(v)?;
        self.out(self.lit(p, false))
    }

    fn not(&self, f: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.not())
    }

    fn and(&self, f: &BiodivineBdd, g: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.and(&g.0))
    }

    fn or(&self, f: &BiodivineBdd, g: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.or(&g.0))
    }

    fn xor(&self, f: &BiodivineBdd, g: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.xor(&g.0))
    }

    fn iff(&self, f: &BiodivineBdd, g: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.iff(&g.0))
    }

    fn imp(&self, f: &BiodivineBdd, g: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.imp(&g.0))
    }

    fn ite(&self, c: &BiodivineBdd, t: &BiodivineBdd, e: &BiodivineBdd) -> Result<BiodivineBdd, BddError> {
        self.out(Bdd::if_then_else(&c.0, &t.0, &e.0))
    }

    fn varset(&self, vars: &[u32]) -> Result<BiodivineVarSet, BddError> {
        let mut ps = vars.iter().map(|&v| self.pos(v)).collect::<Result<Vec<_>, _>>()?;
        ps.sort_unstable();
        ps.dedup();
        Ok(BiodivineVarSet(ps))
    }

    fn exists(&self, f: &BiodivineBdd, vars: &BiodivineVarSet) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.exists(&vars.0))
    }

    fn forall(&self, f: &BiodivineBdd, vars: &BiodivineVarSet) -> Result<BiodivineBdd, BddError> {
        self.out(f.0.for_all(&vars.0))
    }

    fn and_exists(&self, f: &BiodivineBdd, g: &BiodivineBdd, vars: &BiodivineVarSet) -> Result<BiodivineBdd, BddError> {
        self.out(Bdd::binary_op_with_exists(&f.0, &g.0, op_function::and, &vars.0))
    }

    fn imp_forall(&self, f: &BiodivineBdd, g: &BiodivineBdd, vars: &BiodivineVarSet) -> Result<BiodivineBdd, BddError> {
        self.out(Bdd::binary_op_with_for_all(&f.0, &g.0, op_function::imp, &vars.0))
    }

    fn renaming(&self, pairs: &[(u32, u32)]) -> Result<BiodivineRenaming, BddError> {
        check_renaming(pairs, self.num_vars)?;
        let mut map: Vec<u16> = (0..self.num_vars as u16).collect();
        for &(from, to) in pairs {
            map[self.pos_of[from as usize] as usize] = self.pos_of[to as usize];
        }
        let identity = map.iter().enumerate().all(|(i, &p)| i == p as usize);
        Ok(BiodivineRenaming { map, identity })
    }

    fn rename(&self, f: &BiodivineBdd, r: &BiodivineRenaming) -> Result<BiodivineBdd, BddError> {
        if r.identity || f.0.support_set().iter().all(|v| r.map[v.to_index()] as usize == v.to_index()) {
            return Ok(f.clone());
        }
        let out = match self.relabel(&f.0, &r.map) {
            Some(b) => b,
            None => self.compose(&f.0, &r.map),
        };
        self.out(out)
    }

    fn restrict(&self, f: &BiodivineBdd, literals: &[(u32, bool)]) -> Result<BiodivineBdd, BddError> {
        let mut lits: HashMap<BddVariable, bool> = HashMap::new();
        for &(v, b) in literals {
            let p = self.pos(v)?;
            if lits.insert(p, b).is_some_and(|old| old != b) {
                return Ok(self.ff());
            }
        }
        let lits: Vec<(BddVariable, bool)> = lits.into_iter().collect();
        self.out(f.0.restrict(&lits))
    }

    fn is_false(&self, f: &BiodivineBdd) -> bool {
        f.0.is_false()
    }

    fn is_true(&self, f: &BiodivineBdd) -> bool {
        f.0.is_true()
    }

    fn sat_count(&self, f: &BiodivineBdd, num_vars: u32) -> f64 {
        // biodivine counts over all its variables
        f.0.cardinality() * 2f64.powi(num_vars as i32 - self.num_vars as i32)
    }

    fn sat_count_exact(&self, f: &BiodivineBdd, num_vars: u32) -> BigUint {
        let all = f.0.exact_cardinality();
        if num_vars >= self.num_vars {
            all << (num_vars - self.num_vars)
        } else {
            all >> (self.num_vars - num_vars)
        }
    }

    fn pick_min_cube(&self, f: &BiodivineBdd, vars: &[u32]) -> Result<BiodivineBdd, BddError> {
        let (g, _) = self.determinize(&f.0, vars)?;
        self.out(g)
    }

    fn cube_values(&self, f: &BiodivineBdd, vars: &[u32]) -> Result<Option<Vec<bool>>, BddError> {
        if f.0.is_false() {
            // still validate the variables
            for &v in vars {
                self.pos(v)?;
            }
            return Ok(None);
        }
        let (_, values) = self.determinize(&f.0, vars)?;
        Ok(Some(values))
    }

    fn eval(&self, f: &BiodivineBdd, assignment: &[bool]) -> bool {
        let values: Vec<bool> =
            self.var_at.iter().map(|&v| assignment.get(v as usize).copied().unwrap_or(false)).collect();
        f.0.eval_in(&BddValuation::new(values))
    }

    fn support(&self, f: &BiodivineBdd) -> Vec<u32> {
        let mut vars: Vec<u32> = f.0.support_set().into_iter().map(|p| self.var_at[p.to_index()]).collect();
        vars.sort_unstable();
        vars
    }

    fn node_count(&self, f: &BiodivineBdd) -> usize {
        if f.0.is_false() || f.0.is_true() {
            0
        } else {
            f.0.size() - 2
        }
    }

    fn live_nodes(&self) -> usize {
        0
    }

    fn peak_nodes(&self) -> usize {
        self.peak.get()
    }

    fn gc(&self) -> usize {
        0
    }

    fn order(&self) -> Vec<u32> {
        self.var_at.clone()
    }

    fn set_order(&mut self, order: &[u32]) -> Result<(), BddError> {
        check_permutation(order, self.num_vars)?;
        if order == self.var_at.as_slice() {
            Ok(())
        } else {
            Err(BddError::Unsupported { backend: Self::BACKEND, what: "set_order after construction" })
        }
    }
}
