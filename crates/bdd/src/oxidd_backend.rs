//! The oxidd backend: index-based manager, plain BDDs, direct-mapped apply
//! cache, parallel apply on `BddOptions::threads` workers once the store is
//! big.
//!
//! oxidd facts this module relies on (oxidd 0.13):
//! * A manager is created by `oxidd::bdd::new_manager(nodes, cache, threads)`
//!   and returns a reference-counted `BDDManagerRef`. The node store is a fixed
//!   array of `nodes` slots that cannot grow (reserved virtually, touched
//!   lazily: address space up front, resident memory only as nodes are
//!   made); the per-level unique tables grow as nodes are added; the apply
//!   cache is allocated and initialised at once. A failed allocation of any
//!   of them aborts the process, so [`crate::mem`] sizes the store to fit
//!   the process's limits. Each manager spawns a worker pool (`threads`
//!   workers, each with a 1 GiB stack of address space unless
//!   `OXIDD_STACK_SIZE` says otherwise) and a garbage-collection thread,
//!   which collects automatically when the store is 95% full.
//! * With the `multi-threading` feature an operation recurses in parallel
//!   down to the pool's split depth (`WorkerPool::set_split_depth`); at
//!   depth 0 it runs sequentially on the calling thread, no pool involved.
//! * Functions (`BDDFunction`) are handles holding a reference count and the
//!   manager; every operation locks the manager for shared access
//!   internally. Reordering needs exclusive access
//!   (`with_manager_exclusive`), then `Manager::reorder`.
//! * Every allocating operation returns `AllocResult`, `Err` when the node
//!   store is full. We map it to [`BddError::OutOfMemory`] (with the store's
//!   size), after one garbage collection and retry.
//! * `oxidd_reorder::level_down` (an adjacent level swap) is `unsafe` and
//!   *aborts the process* if the node store fills up during the swap; the
//!   [`reorder`] module wraps it, checking the headroom before every swap.

use std::cell::Cell;
use std::fmt;
use std::hash::BuildHasherDefault;
use std::sync::Arc;

use num_bigint::BigUint;
use oxidd::bdd::{BDDFunction, BDDManagerRef};
use oxidd::util::num::F64;
use oxidd::util::{AllocResult, FxHasher, SatCountCache};
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, Function, FunctionSubst, HasLevel, HasWorkers, InnerNode,
    Manager, ManagerRef, Node, Subst, WorkerPool,
};

use crate::{check_permutation, check_renaming, BddError, BddManager, BddOptions, SiftReport, StoreSize};

mod cache;
mod reorder;

type FxBuild = BuildHasherDefault<FxHasher>;

/// A Boolean function in an [`OxiddManager`].
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct OxiddBdd(BDDFunction);

impl OxiddBdd {
    /// The underlying oxidd function, for code that wants oxidd's full API.
    pub fn as_oxidd(&self) -> &BDDFunction {
        &self.0
    }
}

impl fmt::Debug for OxiddBdd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let id = self.0.with_manager_shared(|_, e| e.node_id());
        write!(f, "OxiddBdd(#{id})")
    }
}

/// A prepared variable set: the positive cube of the variables.
#[derive(Clone)]
pub struct OxiddVarSet {
    cube: BDDFunction,
    vars: Vec<u32>,
}

impl fmt::Debug for OxiddVarSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OxiddVarSet").field("vars", &self.vars).finish()
    }
}

/// A prepared parallel renaming. Cloning keeps the substitution id, so the
/// apply cache entries of earlier renamings stay usable.
#[derive(Clone)]
pub struct OxiddRenaming {
    subst: Arc<Subst<BDDFunction>>,
    pairs: Arc<[(u32, u32)]>,
}

impl fmt::Debug for OxiddRenaming {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OxiddRenaming").field("pairs", &self.pairs).finish()
    }
}

/// The oxidd backend (see the module docs for oxidd's constraints).
pub struct OxiddManager {
    mref: BDDManagerRef,
    num_vars: u32,
    capacity: usize,
    size: StoreSize,
    /// `vars[v]` is the function `v`
    vars: Vec<BDDFunction>,
    tt: BDDFunction,
    ff: BDDFunction,
    peak: Cell<usize>,
    /// Apply cache entries now, and the most it may grow to (the size its
    /// first growth goes to is `size.cache_entries`).
    cache_entries: Cell<usize>,
    max_cache_entries: Cell<usize>,
    threads: u32,
    parallel_from: usize,
    /// Whether operations are split across the worker threads now.
    parallel: Cell<bool>,
    went_parallel: Cell<bool>,
}

impl fmt::Debug for OxiddManager {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OxiddManager").field("num_vars", &self.num_vars).field("capacity", &self.capacity).finish()
    }
}

impl OxiddManager {
    /// The node capacity this manager was created with.
    pub fn node_capacity(&self) -> usize {
        self.capacity
    }

    /// The store's size and the limit that decided it.
    pub fn store_size(&self) -> StoreSize {
        self.size
    }

    fn full(&self) -> BddError {
        BddError::OutOfMemory(self.size)
    }

    /// The underlying oxidd manager reference.
    pub fn manager_ref(&self) -> &BDDManagerRef {
        &self.mref
    }

    fn check_var(&self, v: u32) -> Result<(), BddError> {
        if v < self.num_vars {
            Ok(())
        } else {
            Err(BddError::VarOutOfRange { var: v, num_vars: self.num_vars })
        }
    }

    fn sample_peak(&self) {
        // The approximate count includes a failed allocation, hence the min.
        let n = self.mref.with_manager_shared(|m| m.approx_num_inner_nodes()).min(self.capacity);
        if n > self.peak.get() {
            self.peak.set(n);
        }
        let entries = self.cache_entries.get();
        if n >= entries + entries / 2 && entries < self.max_cache_entries.get() {
            self.grow_cache(n);
        }
        let parallel = self.threads > 1 && n >= self.parallel_from;
        if parallel != self.parallel.get() {
            self.parallel.set(parallel);
            self.went_parallel.set(self.went_parallel.get() | parallel);
            let depth = if parallel { None } else { Some(0) };
            self.mref.with_manager_shared(|m| m.workers().set_split_depth(depth));
        }
    }

    /// Run an allocating operation; on out-of-memory collect garbage (waiting
    /// for a background collection in progress) and try once more.
    fn run(&self, op: impl Fn() -> AllocResult<BDDFunction>) -> Result<BDDFunction, BddError> {
        let res = match op() {
            Ok(f) => f,
            Err(_) => {
                self.sample_peak();
                self.gc();
                op().map_err(|_| self.full())?
            }
        };
        self.sample_peak();
        Ok(res)
    }

    fn wrap(&self, op: impl Fn() -> AllocResult<BDDFunction>) -> Result<OxiddBdd, BddError> {
        self.run(op).map(OxiddBdd)
    }

    fn level_of(&self, v: u32) -> u32 {
        self.mref.with_manager_shared(|m| m.var_to_level(v))
    }

    /// Conjunction of literals, built bottom-up so every step is O(1).
    /// Returns false for contradictory literals.
    fn cube_fn(&self, literals: &[(u32, bool)]) -> Result<BDDFunction, BddError> {
        for &(v, _) in literals {
            self.check_var(v)?;
        }
        let mut lits: Vec<(u32, u32, bool)> =
            self.mref.with_manager_shared(|m| literals.iter().map(|&(v, b)| (m.var_to_level(v), v, b)).collect());
        lits.sort_unstable();
        lits.dedup();
        if lits.windows(2).any(|w| w[0].0 == w[1].0) {
            return Ok(self.ff.clone());
        }
        self.run(|| {
            let mut acc = self.tt.clone();
            for &(_, v, b) in lits.iter().rev() {
                let lit = if b { self.vars[v as usize].clone() } else { self.vars[v as usize].not()? };
                acc = lit.and(&acc)?;
            }
            Ok(acc)
        })
    }

    /// The lexicographically smallest assignment of `vars` (in their given
    /// order) that extends to a model of `f`, or `None` if `f` is false.
    fn min_values(&self, f: &BDDFunction, vars: &[u32]) -> Result<Option<Vec<bool>>, BddError> {
        for &v in vars {
            self.check_var(v)?;
        }
        if *f == self.ff {
            return Ok(None);
        }
        // Project away everything not in `vars`: then every path of `g`
        // assigns only variables of `vars`, and a partial assignment of them
        // extends to a model of `f` iff it does to one of `g`.
        let mut listed = vec![false; self.num_vars as usize];
        for &v in vars {
            listed[v as usize] = true;
        }
        let others: Vec<u32> = (0..self.num_vars).filter(|&v| !listed[v as usize]).collect();
        let g = if others.is_empty() {
            f.clone()
        } else {
            let vs = self.varset(&others)?;
            self.run(|| f.exists(&vs.cube))?
        };

        let levels: Vec<u32> = vars.iter().map(|&v| self.level_of(v)).collect();
        let sorted = levels.windows(2).all(|w| w[0] < w[1]);
        if sorted {
            // Walk down: at every node take the 0-branch unless it is false.
            // Variables not on the path are free and get 0.
            let mut value = vec![false; self.num_vars as usize];
            g.with_manager_shared(|m, root| {
                let ff = self.ff.as_edge(m);
                let mut e = root;
                while let Node::Inner(n) = m.get_node(e) {
                    let v = m.level_to_var(n.level());
                    let lo = n.child(1);
                    if lo != ff {
                        e = lo;
                    } else {
                        value[v as usize] = true;
                        e = n.child(0);
                    }
                }
            });
            Ok(Some(vars.iter().map(|&v| value[v as usize]).collect()))
        } else {
            // General order: successive cofactors of the projection.
            let mut cur = g;
            let mut out = Vec::with_capacity(vars.len());
            for &v in vars {
                let neg = self.run(|| self.vars[v as usize].not())?;
                let c0 = self.run(|| cur.restrict(&neg))?;
                if c0 != self.ff {
                    cur = c0;
                    out.push(false);
                } else {
                    cur = self.run(|| cur.restrict(&self.vars[v as usize]))?;
                    out.push(true);
                }
            }
            Ok(Some(out))
        }
    }
}

impl BddManager for OxiddManager {
    type Bdd = OxiddBdd;
    type VarSet = OxiddVarSet;
    type Renaming = OxiddRenaming;

    const BACKEND: &'static str = "oxidd";

    fn new(num_vars: u32, opts: &BddOptions) -> Result<Self, BddError> {
        if u64::from(num_vars) >= crate::mem::MAX_CAPACITY {
            return Err(BddError::TooManyVars(num_vars));
        }
        if let Some(order) = &opts.initial_order {
            check_permutation(order, num_vars)?;
        }
        let size = opts.store_size()?;
        let capacity = size.nodes;
        let threads = opts.threads.max(1);
        let mref = oxidd::bdd::new_manager(capacity, size.start_cache_entries, threads);
        // Sequential until the store is big enough (see `sample_peak`, which
        // switches as the store crosses `parallel_from_nodes`).
        mref.with_manager_shared(|m| m.workers().set_split_depth(Some(0)));
        mref.with_manager_exclusive(|m| {
            m.add_vars(num_vars);
            if let Some(order) = &opts.initial_order {
                // No nodes exist yet, so this only permutes empty levels.
                oxidd_reorder::set_var_order_seq(m, order);
            }
        });
        let (tt, ff, vars) = mref.with_manager_shared(|m| {
            let vars: AllocResult<Vec<BDDFunction>> = (0..num_vars).map(|v| BDDFunction::var(m, v)).collect();
            (BDDFunction::t(m), BDDFunction::f(m), vars)
        });
        let vars = vars.map_err(|_| BddError::OutOfMemory(size))?;
        Ok(OxiddManager {
            mref,
            num_vars,
            capacity,
            size,
            vars,
            tt,
            ff,
            peak: Cell::new(num_vars as usize),
            cache_entries: Cell::new(size.start_cache_entries),
            max_cache_entries: Cell::new(size.max_cache_entries),
            threads,
            parallel_from: opts.parallel_from_nodes,
            parallel: Cell::new(false),
            went_parallel: Cell::new(false),
        })
    }

    fn num_vars(&self) -> u32 {
        self.num_vars
    }

    fn tt(&self) -> OxiddBdd {
        OxiddBdd(self.tt.clone())
    }

    fn ff(&self) -> OxiddBdd {
        OxiddBdd(self.ff.clone())
    }

    fn var(&self, v: u32) -> Result<OxiddBdd, BddError> {
        self.check_var(v)?;
        Ok(OxiddBdd(self.vars[v as usize].clone()))
    }

    fn not_var(&self, v: u32) -> Result<OxiddBdd, BddError> {
        self.check_var(v)?;
        self.wrap(|| self.vars[v as usize].not())
    }

    fn cube(&self, literals: &[(u32, bool)]) -> Result<OxiddBdd, BddError> {
        self.cube_fn(literals).map(OxiddBdd)
    }

    fn not(&self, f: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.not())
    }

    fn and(&self, f: &OxiddBdd, g: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.and(&g.0))
    }

    fn or(&self, f: &OxiddBdd, g: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.or(&g.0))
    }

    fn xor(&self, f: &OxiddBdd, g: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.xor(&g.0))
    }

    fn iff(&self, f: &OxiddBdd, g: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.equiv(&g.0))
    }

    fn imp(&self, f: &OxiddBdd, g: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.imp(&g.0))
    }

    fn ite(&self, c: &OxiddBdd, t: &OxiddBdd, e: &OxiddBdd) -> Result<OxiddBdd, BddError> {
        self.wrap(|| c.0.ite(&t.0, &e.0))
    }

    fn varset(&self, vars: &[u32]) -> Result<OxiddVarSet, BddError> {
        let lits: Vec<(u32, bool)> = vars.iter().map(|&v| (v, true)).collect();
        let cube = self.cube_fn(&lits)?;
        let mut vars = vars.to_vec();
        vars.sort_unstable();
        vars.dedup();
        Ok(OxiddVarSet { cube, vars })
    }

    fn exists(&self, f: &OxiddBdd, vars: &OxiddVarSet) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.exists(&vars.cube))
    }

    fn forall(&self, f: &OxiddBdd, vars: &OxiddVarSet) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.forall(&vars.cube))
    }

    fn and_exists(&self, f: &OxiddBdd, g: &OxiddBdd, vars: &OxiddVarSet) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.apply_exists(BooleanOperator::And, &g.0, &vars.cube))
    }

    fn imp_forall(&self, f: &OxiddBdd, g: &OxiddBdd, vars: &OxiddVarSet) -> Result<OxiddBdd, BddError> {
        self.wrap(|| f.0.apply_forall(BooleanOperator::Imp, &g.0, &vars.cube))
    }

    fn renaming(&self, pairs: &[(u32, u32)]) -> Result<OxiddRenaming, BddError> {
        check_renaming(pairs, self.num_vars)?;
        let pairs: Vec<(u32, u32)> = pairs.iter().copied().filter(|(a, b)| a != b).collect();
        let from: Vec<u32> = pairs.iter().map(|p| p.0).collect();
        let to: Vec<BDDFunction> = pairs.iter().map(|p| self.vars[p.1 as usize].clone()).collect();
        Ok(OxiddRenaming { subst: Arc::new(Subst::new(from, to)), pairs: pairs.into() })
    }

    fn rename(&self, f: &OxiddBdd, renaming: &OxiddRenaming) -> Result<OxiddBdd, BddError> {
        if renaming.pairs.is_empty() {
            return Ok(f.clone());
        }
        self.wrap(|| f.0.substitute(&*renaming.subst))
    }

    fn restrict(&self, f: &OxiddBdd, literals: &[(u32, bool)]) -> Result<OxiddBdd, BddError> {
        let cube = self.cube_fn(literals)?;
        if cube == self.ff {
            return Ok(self.ff());
        }
        self.wrap(|| f.0.restrict(&cube))
    }

    fn is_false(&self, f: &OxiddBdd) -> bool {
        f.0 == self.ff
    }

    fn is_true(&self, f: &OxiddBdd) -> bool {
        f.0 == self.tt
    }

    fn sat_count(&self, f: &OxiddBdd, num_vars: u32) -> f64 {
        let mut cache: SatCountCache<F64, FxBuild> = SatCountCache::default();
        f.0.sat_count(num_vars, &mut cache).0
    }

    fn sat_count_exact(&self, f: &OxiddBdd, num_vars: u32) -> BigUint {
        let mut cache: SatCountCache<BigUint, FxBuild> = SatCountCache::default();
        f.0.sat_count(num_vars, &mut cache)
    }

    fn pick_min_cube(&self, f: &OxiddBdd, vars: &[u32]) -> Result<OxiddBdd, BddError> {
        let Some(values) = self.min_values(&f.0, vars)? else {
            return Ok(self.ff());
        };
        let lits: Vec<(u32, bool)> = vars.iter().copied().zip(values).collect();
        let cube = self.cube_fn(&lits)?;
        self.wrap(|| f.0.and(&cube))
    }

    fn cube_values(&self, f: &OxiddBdd, vars: &[u32]) -> Result<Option<Vec<bool>>, BddError> {
        self.min_values(&f.0, vars)
    }

    fn eval(&self, f: &OxiddBdd, assignment: &[bool]) -> bool {
        f.0.eval((0..self.num_vars).map(|v| (v, assignment.get(v as usize).copied().unwrap_or(false))))
    }

    fn support(&self, f: &OxiddBdd) -> Vec<u32> {
        let mut seen_level = vec![false; self.num_vars as usize];
        f.0.with_manager_shared(|m, root| {
            let mut visited = std::collections::HashSet::<usize, FxBuild>::default();
            let mut stack = vec![root];
            while let Some(e) = stack.pop() {
                if let Node::Inner(n) = m.get_node(e) {
                    if visited.insert(e.node_id()) {
                        seen_level[n.level() as usize] = true;
                        stack.push(n.child(0));
                        stack.push(n.child(1));
                    }
                }
            }
            let mut vars: Vec<u32> =
                (0..self.num_vars).filter(|&l| seen_level[l as usize]).map(|l| m.level_to_var(l)).collect();
            vars.sort_unstable();
            vars
        })
    }

    fn node_count(&self, f: &OxiddBdd) -> usize {
        if f.0 == self.ff || f.0 == self.tt {
            0
        } else {
            // oxidd counts the two terminals a non-constant BDD reaches
            f.0.node_count() - 2
        }
    }

    fn live_nodes(&self) -> usize {
        let n = self.mref.with_manager_shared(|m| m.num_inner_nodes());
        if n > self.peak.get() {
            self.peak.set(n);
        }
        n
    }

    fn store_capacity(&self) -> usize {
        self.capacity
    }

    fn apply_cache_entries(&self) -> usize {
        self.cache_entries.get()
    }

    fn went_parallel(&self) -> bool {
        self.went_parallel.get()
    }

    fn peak_nodes(&self) -> usize {
        self.peak.get()
    }

    fn gc(&self) -> usize {
        // Exclusive access waits for a collection oxidd's background thread
        // may be running (with shared access it would return 0 at once and
        // the caller could run out of memory right after).
        self.mref.with_manager_exclusive(|m| m.gc())
    }

    fn order(&self) -> Vec<u32> {
        self.mref.with_manager_shared(|m| (0..m.num_levels()).map(|l| m.level_to_var(l)).collect())
    }

    fn set_order(&mut self, order: &[u32]) -> Result<(), BddError> {
        check_permutation(order, self.num_vars)?;
        let capacity = self.capacity;
        let full = self.full();
        let res = self
            .mref
            .with_manager_exclusive(|m| reorder::set_order(m, capacity, order))
            .map_err(|reorder::NoHeadroom| full);
        self.sample_peak();
        res
    }

    fn supports_reordering(&self) -> bool {
        true
    }

    fn reorder_sift(&mut self, groups: &[Vec<u32>], max_growth: f64) -> Result<SiftReport, BddError> {
        reorder::check_groups(groups, self.num_vars)?;
        let capacity = self.capacity;
        let report = self.mref.with_manager_exclusive(|m| reorder::sift(m, capacity, groups, max_growth));
        self.sample_peak();
        Ok(report)
    }
}
