//! Sizing the oxidd node store from the memory the process may use.
//!
//! oxidd's node store is one array of a capacity fixed when the manager is
//! made; it cannot grow. The array is reserved virtually and its pages are
//! touched only as nodes are made, so a large capacity costs no resident
//! memory until a spec needs it, but it does cost address space, and the
//! unique tables and the apply cache are ordinary allocations whose failure
//! aborts the process. So the capacity is the smallest of what each limit
//! allows ([`store_size`]): `--max-memory` ([`set_process_memory_limit`] or
//! [`crate::BddOptions::max_memory`]), the address-space limit
//! (`ulimit -v`), the cgroup's memory limit and a share of `MemAvailable`;
//! a full store then ends in [`crate::BddError::OutOfMemory`] before any
//! allocation outside it fails.

mod probe;
mod size;

pub use size::{grouped, human_bytes, MemorySize, MemorySizeError, MAX_MEMORY_SIZE, MIN_MEMORY_SIZE};

use probe::Probe;
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes a node slot takes in oxidd's index manager (two children, level,
/// reference count; measured: a store of 360 008 704 nodes maps
/// 5 760 139 264 bytes).
pub(crate) const BYTES_PER_SLOT: u64 = 16;
/// Bytes one inner node may cost in all: its slot plus its unique-table
/// entry. A level's table has 8-byte entries at most 3/4 full, so up to
/// 8/3 entries a node after it doubled, and while it doubles the old and the
/// new table live together: 16 + 8 * (4/3 + 8/3) = 48.
pub const BYTES_PER_NODE: u64 = 48;
/// Bytes per direct-mapped apply cache entry (measured: 2^19 entries map
/// 12 587 008 bytes).
pub(crate) const BYTES_PER_CACHE_ENTRY: u64 = 24;

/// No store is made smaller than this (a few small specs' worth).
const MIN_NODES: u64 = 1 << 12;
/// oxidd's index manager cannot address more slots than this.
pub(crate) const MAX_CAPACITY: u64 = (1 << 32) - 16;
/// No store sized from the limits is larger (96 GiB of nodes).
const MAX_NODES: u64 = 1 << 31;
/// Used when no limit can be read at all.
const FALLBACK_NODES: u64 = 1 << 24;
/// The apply cache may take at most this share (1/n) of the store's budget.
const CACHE_SHARE: u64 = 8;
/// The smallest apply cache.
const MIN_CACHE_ENTRIES: u64 = 1 << 10;
/// The largest apply cache a store may grow (3 GiB).
const MAX_CACHE_ENTRIES: u64 = 1 << 27;
/// The most entries a cache that can grow starts with (6 MiB, made in a
/// few milliseconds; 2^22 entries took 40 to 110 ms, more than a small
/// spec's whole synthesis).
const START_CACHE_ENTRIES: u64 = 1 << 18;

/// The stack oxidd gives its worker thread (`OXIDD_STACK_SIZE`, 1 GiB by
/// default): mapped when the manager is made, and making the manager
/// panics if it cannot be.
fn worker_stack() -> u64 {
    std::env::var("OXIDD_STACK_SIZE").ok().and_then(|s| s.trim().parse::<u64>().ok()).unwrap_or(1 << 30)
}

/// Address space each oxidd manager maps besides its store: the worker's
/// stack, and the malloc arenas of its two threads (64 MiB each, which
/// malloc does without when it cannot map them) with the garbage
/// collector's stack.
fn manager_address_space() -> u64 {
    worker_stack() + (160 << 20)
}

/// Address space that must be free to make a manager at all: the worker's
/// stack and the collector's.
fn manager_must_map() -> u64 {
    worker_stack() + (8 << 20)
}

/// Memory kept back for the rest of the process (spec, formulas, strategy,
/// thread stacks) out of `room` bytes it may still take: 32 MiB plus 1/16.
fn rest_of_process(room: u64) -> u64 {
    (32 << 20) + room / 16
}

/// `--max-memory` for every manager this process makes (0: none).
static PROCESS_LIMIT: AtomicU64 = AtomicU64::new(0);

/// Caps every BDD store this process makes from now on (`--max-memory`):
/// meant for a binary, once at start-up. `None` lifts the cap.
pub fn set_process_memory_limit(limit: Option<MemorySize>) {
    PROCESS_LIMIT.store(limit.map_or(0, MemorySize::bytes), Ordering::Relaxed);
}

/// The cap set by [`set_process_memory_limit`].
pub fn process_memory_limit() -> Option<MemorySize> {
    MemorySize::from_bytes(PROCESS_LIMIT.load(Ordering::Relaxed)).ok()
}

/// Which limit decided a store's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// The caller fixed the node capacity ([`crate::BddOptions::node_capacity`]).
    NodeCapacity,
    /// `--max-memory` (or [`crate::BddOptions::max_memory`]).
    MaxMemory(MemorySize),
    /// The soft address-space limit (`ulimit -v`, `RLIMIT_AS`), in bytes.
    AddressSpace(u64),
    /// The memory limit of the process's cgroup (`memory.max`), in bytes.
    Cgroup(u64),
    /// A share of `MemAvailable` (bytes available when the store was made).
    MemAvailable(u64),
    /// The system would not reserve more address space than this.
    Reservation,
    /// No limit could be read; a fixed default.
    Default,
}

impl fmt::Display for LimitSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LimitSource::NodeCapacity => write!(f, "the node capacity set by the caller"),
            LimitSource::MaxMemory(m) => write!(f, "--max-memory {m}"),
            LimitSource::AddressSpace(b) => write!(f, "the address-space limit (ulimit -v) of {}", human_bytes(*b)),
            LimitSource::Cgroup(b) => write!(f, "the cgroup memory limit of {}", human_bytes(*b)),
            LimitSource::MemAvailable(b) => write!(f, "a share of the {} of memory available", human_bytes(*b)),
            LimitSource::Reservation => write!(f, "the largest block the system would reserve"),
            LimitSource::Default => write!(f, "a default (the available memory could not be read)"),
        }
    }
}

/// How big a BDD store is, and which limit made it so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StoreSize {
    /// Node capacity.
    pub nodes: usize,
    /// Apply cache entries the store is expected to need (a power of two):
    /// the cache's first growth goes straight to this size.
    pub cache_entries: usize,
    /// Apply cache entries it starts with (a power of two, at most
    /// `cache_entries`): small where the cache can grow.
    pub start_cache_entries: usize,
    /// Apply cache entries the cache may grow to as the store fills (a
    /// power of two, at least `cache_entries`): its share of the budget,
    /// kept free of nodes from the start.
    pub max_cache_entries: usize,
    /// What decided `nodes`.
    pub source: LimitSource,
}

impl StoreSize {
    /// The memory a full store may take: [`BYTES_PER_NODE`] a node.
    pub fn bytes(&self) -> u64 {
        self.nodes as u64 * BYTES_PER_NODE
    }

    /// Address space the store may map: the node slots and the apply cache
    /// at its largest.
    pub(crate) fn reserved_bytes(&self) -> u64 {
        self.nodes as u64 * BYTES_PER_SLOT + self.max_cache_entries as u64 * BYTES_PER_CACHE_ENTRY
    }
}

/// `12 345 678 nodes (1.9 GiB, from --max-memory 2G)`.
impl fmt::Display for StoreSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} nodes ({}, from {})", grouped(self.nodes as u64), human_bytes(self.bytes()), self.source)
    }
}

/// What a store is asked to be.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Request {
    pub node_capacity: Option<usize>,
    pub max_memory: Option<MemorySize>,
    pub memory_fraction: f64,
    pub cache_entries: usize,
}

/// The bytes each limit leaves the store, tightest first.
fn budgets(probe: &Probe, max_memory: Option<MemorySize>, fraction: f64) -> Vec<(u64, LimitSource)> {
    let fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 0.5 };
    let mut out = Vec::new();
    if let Some(m) = max_memory {
        // What is resident now (the spec, earlier stores' used nodes) counts.
        let room = m.bytes().saturating_sub(probe.vm_rss.unwrap_or(0));
        out.push((room.saturating_sub(rest_of_process(room)), LimitSource::MaxMemory(m)));
    }
    if let Some(limit) = probe.address_space_limit {
        // Address space already mapped counts, reserved or not, and so do
        // the manager's own threads.
        let room = limit.saturating_sub(probe.vm_size.unwrap_or(0)).saturating_sub(manager_address_space());
        out.push((room.saturating_sub(rest_of_process(room)), LimitSource::AddressSpace(limit)));
    }
    // The machine's and the cgroup's memory are shared with other
    // processes: the store may fill only a share of what is free.
    if let Some(c) = probe.cgroup {
        let room = c.limit.saturating_sub(c.working_set);
        out.push(((room as f64 * fraction) as u64, LimitSource::Cgroup(c.limit)));
    }
    if let Some(avail) = probe.mem_available {
        out.push(((avail as f64 * fraction) as u64, LimitSource::MemAvailable(avail)));
    }
    out.sort_by_key(|&(bytes, _)| bytes);
    out
}

/// The store for `req` under the limits `probe` reports (the min rule;
/// pure, for tests).
pub(crate) fn size_for(req: &Request, probe: &Probe) -> StoreSize {
    let wanted_cache = (req.cache_entries.max(2) as u64).next_power_of_two();
    let fixed = |nodes: u64, source| StoreSize {
        nodes: nodes as usize,
        cache_entries: wanted_cache as usize,
        start_cache_entries: wanted_cache as usize,
        max_cache_entries: wanted_cache as usize,
        source,
    };
    if let Some(n) = req.node_capacity {
        return fixed((n.max(1) as u64).min(MAX_CAPACITY), LimitSource::NodeCapacity);
    }
    let Some(&(budget, source)) = budgets(probe, req.max_memory, req.memory_fraction).first() else {
        return fixed(FALLBACK_NODES, LimitSource::Default);
    };
    let fits = |entries: u64| entries * BYTES_PER_CACHE_ENTRY <= budget / CACHE_SHARE;
    let mut cache = wanted_cache;
    while cache > MIN_CACHE_ENTRIES && !fits(cache) {
        cache /= 2;
    }
    let mut max_cache = cache;
    while max_cache < MAX_CACHE_ENTRIES && fits(2 * max_cache) {
        max_cache *= 2;
    }
    let nodes = (budget.saturating_sub(max_cache * BYTES_PER_CACHE_ENTRY) / BYTES_PER_NODE).clamp(MIN_NODES, MAX_NODES);
    StoreSize {
        nodes: nodes as usize,
        cache_entries: cache as usize,
        start_cache_entries: cache.min(START_CACHE_ENTRIES) as usize,
        max_cache_entries: max_cache as usize,
        source,
    }
}

/// Address space the smallest store needs, with its manager's threads.
pub(crate) fn smallest_store_bytes() -> u64 {
    MIN_NODES * BYTES_PER_SLOT + MIN_CACHE_ENTRIES * BYTES_PER_CACHE_ENTRY + manager_must_map()
}

/// Whether the system would reserve `bytes` of address space now (an
/// allocation that is given back at once and never touched).
pub(crate) fn can_reserve(bytes: u64) -> bool {
    let Ok(bytes) = usize::try_from(bytes) else { return false };
    Vec::<u8>::new().try_reserve_exact(bytes).is_ok()
}

/// The store for `req` on this system: the min rule over the limits read
/// now, then halved while the system refuses to reserve it (strict
/// overcommit, or a limit nothing reported). `None`: not even the smallest
/// store can be reserved.
pub(crate) fn store_size(req: &Request) -> Option<StoreSize> {
    let max_memory = match (req.max_memory, process_memory_limit()) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    let mut size = size_for(&Request { max_memory, ..*req }, &Probe::read());
    let mut halved = false;
    while !can_reserve(size.reserved_bytes() + manager_must_map()) {
        if size.nodes as u64 <= MIN_NODES && size.cache_entries as u64 <= MIN_CACHE_ENTRIES {
            return None;
        }
        size.nodes = (size.nodes / 2).max(MIN_NODES as usize);
        size.cache_entries = (size.cache_entries / 2).max(MIN_CACHE_ENTRIES as usize);
        size.start_cache_entries = size.start_cache_entries.min(size.cache_entries);
        size.max_cache_entries = (size.max_cache_entries / 2).max(size.cache_entries);
        halved = true;
    }
    if halved && size.source != LimitSource::NodeCapacity {
        size.source = LimitSource::Reservation;
    }
    Some(size)
}

#[cfg(test)]
mod tests;
