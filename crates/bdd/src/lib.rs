//! mend-bdd: a small BDD trait and its backends (oxidd, biodivine-lib-bdd).
//!
//! The GR(1) solver in `mend-synth` is written against the [`BddManager`]
//! trait. Two backends implement it:
//!
//! * [`OxiddManager`] (the default): oxidd 0.13 with the index-based manager,
//!   plain BDDs (no complement edges), a direct-mapped apply cache and one
//!   thread. It is the fast one: fused and-exists / imp-forall, cached parallel
//!   substitution, explicit variable reordering ([`BddManager::set_order`]) and
//!   group sifting ([`BddManager::reorder_sift`]).
//! * [`BiodivineManager`]: biodivine-lib-bdd 0.6, an independent
//!   implementation (every BDD is an owned vector, no shared node table). It is
//!   slower, and exists so that tests can cross-check the oxidd backend.
//!
//! Variables are numbered by the caller, `0..num_vars`. The initial variable
//! order (top to bottom) is the numbering unless [`BddOptions::initial_order`]
//! says otherwise. Every operation that may allocate returns
//! `Result<_, BddError>`; running out of the fixed node store is reported as
//! [`BddError::OutOfMemory`] (naming the store's size and the limit that
//! set it), never as a panic. The store is sized from the process's memory
//! limits ([`mem`]).
//!
//! ```
//! use mend_bdd::{BddManager, BddOptions, OxiddManager};
//!
//! // x is variable 0, its next-state copy x' is variable 1 (interleaved)
//! let m = OxiddManager::new(2, &BddOptions::small())?;
//! let x = m.var(0)?;
//! let t = m.iff(&m.var(1)?, &m.not(&x)?)?; // transition: x' = !x
//! let primed = m.varset(&[1])?; // prepared once, reused
//! let prime = m.renaming(&[(0, 1)])?; // x -> x'
//! // predecessors of {x}: exists x'. T & x'
//! let pre = m.and_exists(&t, &m.rename(&x, &prime)?, &primed)?;
//! assert_eq!(pre, m.not(&x)?);
//! assert_eq!(m.sat_count(&pre, 1), 1.0);
//! # Ok::<(), mend_bdd::BddError>(())
//! ```

#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

mod biodivine_backend;
pub mod mem;
mod oxidd_backend;

use std::fmt::Debug;
use std::hash::Hash;

pub use biodivine_backend::{BiodivineBdd, BiodivineManager, BiodivineRenaming, BiodivineVarSet};
pub use mem::{
    human_bytes, process_memory_limit, set_process_memory_limit, LimitSource, MemorySize, MemorySizeError, StoreSize,
};
pub use num_bigint::BigUint;
pub use oxidd_backend::{OxiddBdd, OxiddManager, OxiddRenaming, OxiddVarSet};

/// The default backend.
pub type DefaultManager = OxiddManager;

/// Errors of BDD operations.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BddError {
    /// The manager's fixed-capacity node store is full, even after a garbage
    /// collection. Give it more memory ([`BddOptions::max_memory`], the
    /// process's limits) or improve the variable order.
    #[error("the BDD store reached its limit of {0}")]
    OutOfMemory(StoreSize),
    /// Not even the smallest node store (and its worker thread's stack) could
    /// be reserved under the process's memory limits.
    #[error("no BDD store could be made: the memory limits leave less than the {} the smallest one needs", human_bytes(*.0))]
    NoRoomForStore(u64),
    /// A variable number is not below the manager's number of variables.
    #[error("BDD variable {var} out of range (the manager has {num_vars} variables)")]
    VarOutOfRange {
        /// the offending variable
        var: u32,
        /// the manager's variable count
        num_vars: u32,
    },
    /// An order given to [`BddManager::set_order`] or in
    /// [`BddOptions::initial_order`] is not a permutation of all variables.
    #[error("invalid variable order: {0}")]
    InvalidOrder(String),
    /// A renaming maps some variable twice.
    #[error("invalid renaming: {0}")]
    InvalidRenaming(String),
    /// Sifting groups overlap or name unknown variables.
    #[error("invalid reordering groups: {0}")]
    InvalidGroups(String),
    /// The backend cannot do this (e.g. reordering on biodivine).
    #[error("operation not supported by the {backend} backend: {what}")]
    Unsupported {
        /// backend name
        backend: &'static str,
        /// the operation
        what: &'static str,
    },
    /// The backend cannot hold that many variables.
    #[error("too many BDD variables: {0}")]
    TooManyVars(u32),
}

/// Settings for creating a manager.
///
/// `Default` sizes the oxidd node store from the memory the process may use
/// ([`mem`]: the smallest of [`Self::max_memory`], the process-wide
/// `--max-memory`, `ulimit -v`, the cgroup's limit and a share of
/// `MemAvailable`) and asks for an apply cache of 2^22 entries, as the real
/// solver needs. Tests should use [`BddOptions::small`], which makes a
/// manager in well under a millisecond.
#[derive(Debug, Clone, PartialEq)]
pub struct BddOptions {
    /// Maximum number of inner BDD nodes (oxidd only). `None`: computed from
    /// the memory limits. The node store is reserved virtually and touched
    /// lazily, so a large value costs little resident memory until it is used.
    pub node_capacity: Option<usize>,
    /// The most memory the store may take (with its unique tables and apply
    /// cache, and counting what the process holds already), when
    /// `node_capacity` is `None`; the tighter of this and
    /// [`set_process_memory_limit`] applies.
    pub max_memory: Option<MemorySize>,
    /// Fraction of the memory available on the machine (and in the cgroup)
    /// the node store may use when `node_capacity` is `None`.
    pub memory_fraction: f64,
    /// Number of apply-cache entries asked for (oxidd only; rounded up to a
    /// power of two, and halved while it would take more than an eighth of
    /// the store's budget). Unless `node_capacity` fixes the store's size,
    /// the cache starts with at most 2^18 entries, cheap to make, grows to
    /// this size once the store holds half again as many nodes as the
    /// cache has entries, and from there with the store, within that
    /// eighth. A fixed store's cache is this size from the start.
    pub apply_cache_capacity: usize,
    /// Initial variable order, top level first: a permutation of
    /// `0..num_vars`. `None`: the numbering.
    pub initial_order: Option<Vec<u32>>,
    /// Worker threads for oxidd's parallel apply (1: all on the calling
    /// thread). Results are the same BDDs for any count.
    pub threads: u32,
    /// Store size (inner nodes, garbage included) from which operations are
    /// split across the threads: on small BDDs splitting costs more than it
    /// gains (two to four times the time of one thread on specs solved in
    /// milliseconds).
    pub parallel_from_nodes: usize,
}

/// The default of [`BddOptions::parallel_from_nodes`]: on moving_obstacle
/// 64x64 (2 cores) splitting from 2^16 nodes took 7.9 s, from 2^18 9.5 s,
/// always 8.4 s, never 15.0 s.
pub const PARALLEL_FROM_NODES: usize = 1 << 16;

/// `--threads` for every manager this process makes (0: not set).
static PROCESS_THREADS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

/// Sets the worker threads of every BDD store this process makes from now
/// on (`--threads`): meant for a binary, once at start-up. `None` goes back
/// to [`default_threads`]' choice.
pub fn set_process_threads(threads: Option<u32>) {
    PROCESS_THREADS.store(threads.map_or(0, |t| t.max(1)), std::sync::atomic::Ordering::Relaxed);
}

/// The count [`set_process_threads`] set, if any.
pub fn process_threads() -> Option<u32> {
    match PROCESS_THREADS.load(std::sync::atomic::Ordering::Relaxed) {
        0 => None,
        t => Some(t),
    }
}

/// The default of [`BddOptions::threads`]: what [`set_process_threads`]
/// set, else the cores this process may use, at most 4 (the recursion
/// splits in two at each level, and past a few workers the shared unique
/// table is the limit).
pub fn default_threads() -> u32 {
    process_threads().unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get().min(4) as u32))
}

impl Default for BddOptions {
    fn default() -> Self {
        BddOptions {
            node_capacity: None,
            max_memory: None,
            memory_fraction: 0.5,
            apply_cache_capacity: 1 << 22,
            initial_order: None,
            threads: default_threads(),
            parallel_from_nodes: PARALLEL_FROM_NODES,
        }
    }
}

impl BddOptions {
    /// Small, cheap-to-create managers for tests and tiny problems: 2^20
    /// nodes (reserved lazily), 2^12 cache entries.
    pub fn small() -> Self {
        BddOptions { node_capacity: Some(1 << 20), apply_cache_capacity: 1 << 12, ..BddOptions::default() }
    }

    /// Set the node capacity.
    pub fn with_node_capacity(mut self, nodes: usize) -> Self {
        self.node_capacity = Some(nodes);
        self
    }

    /// Set the memory limit of the store.
    pub fn with_max_memory(mut self, limit: MemorySize) -> Self {
        self.max_memory = Some(limit);
        self
    }

    /// Set the apply cache capacity.
    pub fn with_apply_cache(mut self, entries: usize) -> Self {
        self.apply_cache_capacity = entries;
        self
    }

    /// Set the initial variable order (top level first).
    pub fn with_initial_order(mut self, order: Vec<u32>) -> Self {
        self.initial_order = Some(order);
        self
    }

    /// The store the oxidd backend would make now: its node capacity, apply
    /// cache and the limit that decided them. Reads the system's limits.
    pub fn store_size(&self) -> Result<StoreSize, BddError> {
        let req = mem::Request {
            node_capacity: self.node_capacity,
            max_memory: self.max_memory,
            memory_fraction: self.memory_fraction,
            cache_entries: self.apply_cache_capacity,
        };
        mem::store_size(&req).ok_or(BddError::NoRoomForStore(mem::smallest_store_bytes()))
    }

    /// The node capacity the oxidd backend would use now ([`Self::store_size`]).
    pub fn effective_node_capacity(&self) -> usize {
        self.store_size().map_or(0, |s| s.nodes)
    }
}

/// What a sifting run did ([`BddManager::reorder_sift`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SiftReport {
    /// live nodes before (after an initial garbage collection)
    pub nodes_before: usize,
    /// live nodes after
    pub nodes_after: usize,
    /// adjacent level swaps performed
    pub swaps: usize,
    /// true if sifting stopped early because the node store lacked the
    /// headroom for another swap. Functions are preserved regardless, and a
    /// block move cut short is undone, so groups stay contiguous, unless the
    /// initial step that gathers each group's variables together is what ran
    /// out of room.
    pub stopped_for_memory: bool,
}

/// Check that `order` is a permutation of `0..num_vars`.
pub(crate) fn check_permutation(order: &[u32], num_vars: u32) -> Result<(), BddError> {
    if order.len() != num_vars as usize {
        return Err(BddError::InvalidOrder(format!(
            "order has {} entries, the manager has {} variables",
            order.len(),
            num_vars
        )));
    }
    let mut seen = vec![false; num_vars as usize];
    for &v in order {
        if v >= num_vars {
            return Err(BddError::InvalidOrder(format!("variable {v} out of range")));
        }
        if std::mem::replace(&mut seen[v as usize], true) {
            return Err(BddError::InvalidOrder(format!("variable {v} occurs twice")));
        }
    }
    Ok(())
}

/// Check a renaming: every `from` at most once, all in range.
pub(crate) fn check_renaming(pairs: &[(u32, u32)], num_vars: u32) -> Result<(), BddError> {
    let mut seen = vec![false; num_vars as usize];
    for &(from, to) in pairs {
        for v in [from, to] {
            if v >= num_vars {
                return Err(BddError::VarOutOfRange { var: v, num_vars });
            }
        }
        if std::mem::replace(&mut seen[from as usize], true) {
            return Err(BddError::InvalidRenaming(format!("variable {from} is renamed twice")));
        }
    }
    Ok(())
}

/// A BDD manager: owns the variables and (for oxidd) the shared node store.
///
/// All functions (`Self::Bdd`) are handles; they stay valid while the manager
/// lives (for oxidd even after, since they keep the store alive), and across
/// [`Self::set_order`] / [`Self::reorder_sift`]. Operations take `&self`;
/// only reordering needs `&mut self`.
pub trait BddManager: Sized {
    /// A Boolean function. `==` is semantic equality (O(1) for oxidd).
    type Bdd: Clone + PartialEq + Eq + Hash + Debug;
    /// A prepared set of variables to quantify over, built once per set and
    /// reused (for oxidd the cube BDD, which then hits the apply cache).
    type VarSet: Clone + Debug;
    /// A prepared parallel renaming (e.g. x' -> x), built once and reused so
    /// that oxidd's substitution cache hits across calls.
    type Renaming: Clone + Debug;

    /// Short backend name, for reports and error messages.
    const BACKEND: &'static str;

    /// A manager for variables `0..num_vars`.
    fn new(num_vars: u32, opts: &BddOptions) -> Result<Self, BddError>;

    /// Number of variables.
    fn num_vars(&self) -> u32;

    /// The constant true (O(1), never allocates).
    fn tt(&self) -> Self::Bdd;
    /// The constant false (O(1), never allocates).
    fn ff(&self) -> Self::Bdd;
    /// A constant.
    fn constant(&self, value: bool) -> Self::Bdd {
        if value {
            self.tt()
        } else {
            self.ff()
        }
    }

    /// The function `v`.
    fn var(&self, v: u32) -> Result<Self::Bdd, BddError>;
    /// The function `!v`.
    fn not_var(&self, v: u32) -> Result<Self::Bdd, BddError>;
    /// `v` if `value`, else `!v`.
    fn literal(&self, v: u32, value: bool) -> Result<Self::Bdd, BddError> {
        if value {
            self.var(v)
        } else {
            self.not_var(v)
        }
    }
    /// The conjunction of literals `(var, value)`: encodes a (partial) state,
    /// e.g. the current position when extracting a strategy. A variable given
    /// with both values yields false.
    fn cube(&self, literals: &[(u32, bool)]) -> Result<Self::Bdd, BddError> {
        let mut acc = self.tt();
        for &(v, value) in literals {
            let l = self.literal(v, value)?;
            acc = self.and(&acc, &l)?;
        }
        Ok(acc)
    }

    /// `!f`.
    fn not(&self, f: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `f & g`.
    fn and(&self, f: &Self::Bdd, g: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `f | g`.
    fn or(&self, f: &Self::Bdd, g: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `f ^ g`.
    fn xor(&self, f: &Self::Bdd, g: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `f <-> g`.
    fn iff(&self, f: &Self::Bdd, g: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `f -> g`.
    fn imp(&self, f: &Self::Bdd, g: &Self::Bdd) -> Result<Self::Bdd, BddError>;
    /// `if c then t else e`, in one pass.
    fn ite(&self, c: &Self::Bdd, t: &Self::Bdd, e: &Self::Bdd) -> Result<Self::Bdd, BddError>;

    /// Prepare a set of variables for quantification (duplicates allowed).
    fn varset(&self, vars: &[u32]) -> Result<Self::VarSet, BddError>;
    /// `exists vars. f`.
    fn exists(&self, f: &Self::Bdd, vars: &Self::VarSet) -> Result<Self::Bdd, BddError>;
    /// `forall vars. f`.
    fn forall(&self, f: &Self::Bdd, vars: &Self::VarSet) -> Result<Self::Bdd, BddError>;
    /// `exists vars. (f & g)` in one fused pass (the relational product; the
    /// inner step of every controllable-predecessor computation), without
    /// building `f & g`.
    fn and_exists(&self, f: &Self::Bdd, g: &Self::Bdd, vars: &Self::VarSet) -> Result<Self::Bdd, BddError>;
    /// `forall vars. (f -> g)` in one fused pass (the outer step of
    /// `cox(T) = forall x'. (rho_e -> exists y'. ...)`).
    fn imp_forall(&self, f: &Self::Bdd, g: &Self::Bdd, vars: &Self::VarSet) -> Result<Self::Bdd, BddError>;

    /// Prepare a parallel renaming: each `from` variable is replaced by its
    /// `to` variable, simultaneously (so swapping `x <-> x'` works). Each
    /// `from` may occur once.
    fn renaming(&self, pairs: &[(u32, u32)]) -> Result<Self::Renaming, BddError>;
    /// Apply a renaming (parallel substitution `f[from := to]`).
    fn rename(&self, f: &Self::Bdd, renaming: &Self::Renaming) -> Result<Self::Bdd, BddError>;
    /// The cofactor of `f` for the partial assignment `literals` (each
    /// variable fixed to its value, then gone from the support). Used to fix
    /// the current state when walking a strategy. Contradictory literals
    /// (a variable with both values) give false.
    fn restrict(&self, f: &Self::Bdd, literals: &[(u32, bool)]) -> Result<Self::Bdd, BddError>;

    /// `f == false`, O(1).
    fn is_false(&self, f: &Self::Bdd) -> bool;
    /// `f == true`, O(1).
    fn is_true(&self, f: &Self::Bdd) -> bool;

    /// Number of satisfying assignments of `f` over a domain of `num_vars`
    /// variables. `num_vars` must be at least the number of variables `f`
    /// depends on (typically it is the size of the domain `f` lives in, e.g.
    /// the number of unprimed variables for a state set).
    fn sat_count(&self, f: &Self::Bdd, num_vars: u32) -> f64;
    /// Exact version of [`Self::sat_count`] (to cross-check backends and for
    /// counts beyond 2^53).
    fn sat_count_exact(&self, f: &Self::Bdd, num_vars: u32) -> BigUint;

    /// Slugs' `determinize`: for each variable of `vars` in the given order,
    /// keep the `var = 0` half of `f` if it is non-empty, else the `var = 1`
    /// half. Returns `f` conjoined with the chosen literals; variables not
    /// listed stay free. `f == false` gives false. The oxidd backend walks the
    /// BDD instead of doing `|vars|` conjunctions.
    fn pick_min_cube(&self, f: &Self::Bdd, vars: &[u32]) -> Result<Self::Bdd, BddError>;
    /// The values [`Self::pick_min_cube`] chooses for `vars`: the
    /// lexicographically smallest (in the order of `vars`, false < true)
    /// assignment of `vars` that extends to a model of `f`. `None` iff `f` is
    /// false.
    fn cube_values(&self, f: &Self::Bdd, vars: &[u32]) -> Result<Option<Vec<bool>>, BddError>;
    /// Evaluate `f`; `assignment[v]` is the value of variable `v` (variables
    /// beyond the slice read as false).
    fn eval(&self, f: &Self::Bdd, assignment: &[bool]) -> bool;
    /// The variables `f` depends on, ascending.
    fn support(&self, f: &Self::Bdd) -> Vec<u32>;

    /// Number of decision (inner) nodes of `f`; constants have 0.
    fn node_count(&self, f: &Self::Bdd) -> usize;
    /// Inner nodes currently stored by the manager, including garbage not yet
    /// collected (call [`Self::gc`] first for the live count). 0 for
    /// biodivine, which has no shared store.
    fn live_nodes(&self) -> usize;
    /// Largest node count observed: oxidd samples the store after every
    /// operation; biodivine reports the largest BDD it produced.
    fn peak_nodes(&self) -> usize;
    /// How many inner nodes the store can hold (`usize::MAX`: no fixed
    /// store, as biodivine's).
    fn store_capacity(&self) -> usize {
        usize::MAX
    }
    /// Entries of the apply cache now (0: no fixed-size cache, as
    /// biodivine's). oxidd's grows with the store, up to its budget.
    fn apply_cache_entries(&self) -> usize {
        0
    }
    /// Whether operations were ever split across worker threads (see
    /// [`BddOptions::parallel_from_nodes`]).
    fn went_parallel(&self) -> bool {
        false
    }
    /// Collect garbage (dead nodes; clears oxidd's apply cache). Call it
    /// between outer fixpoint iterations. Returns the number of nodes freed.
    fn gc(&self) -> usize;

    /// The variables from the top level to the bottom.
    fn order(&self) -> Vec<u32>;
    /// Reorder to `order` (top first, a permutation of all variables),
    /// keeping every existing function (handles, var sets and renamings stay
    /// valid). If the node store lacks room for a level swap this returns
    /// [`BddError::OutOfMemory`] with the order partly changed; the functions
    /// are intact either way. Biodivine: unsupported after construction (use
    /// [`BddOptions::initial_order`]).
    fn set_order(&mut self, order: &[u32]) -> Result<(), BddError>;
    /// Whether [`Self::set_order`] and [`Self::reorder_sift`] work.
    fn supports_reordering(&self) -> bool {
        false
    }
    /// Rudell sifting of variable *groups*: every group (e.g. a variable with
    /// its primed copies) is kept contiguous in its given relative order and
    /// moved as a block; variables in no group are blocks of their own. A
    /// block's move in one direction stops once the node count exceeds
    /// `max_growth` times the best count seen for it (Slugs/CUDD use 1.2).
    /// Call it between fixpoint iterations, never inside an operation.
    fn reorder_sift(&mut self, groups: &[Vec<u32>], max_growth: f64) -> Result<SiftReport, BddError> {
        let _ = (groups, max_growth);
        Err(BddError::Unsupported { backend: Self::BACKEND, what: "reorder_sift" })
    }
}
