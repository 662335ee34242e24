//! Growing the oxidd backend's apply cache with its store.
//!
//! oxidd makes a manager's direct-mapped apply cache once, at a fixed
//! size; [`OxiddManager::grow_cache`] swaps in a bigger, empty one under
//! exclusive access. This is sound because the cache holds borrowed edges
//! only (see [`replace_apply_cache`]).

use oxidd::{Manager, ManagerRef};
use oxidd_core::HasApplyCache;

use super::OxiddManager;

impl OxiddManager {
    /// Replaces the apply cache, once the store holds half again as many
    /// nodes as it has entries, by an empty one of the size planned for
    /// the spec or, past that, of two to four entries a node (at most the
    /// store's cache budget). A store grown far past its cache thrashes
    /// it: moving_obstacle 128x128 (53 million nodes at its peak) took
    /// 84 s with 2^23 entries, 46 s grown to 2^25 at 8.4 million nodes,
    /// 45 s at 12.6 million, 49 s at 16.8 million.
    /// Growing is not free, so it waits for a store well past the cache:
    /// the new cache starts empty, and the old one's results, which the
    /// fixpoint's passes reuse, are recomputed (factory_assembly 7x5_2_11,
    /// 11.8 million nodes at its peak, 4.9 s with 2^23 entries, 8.3 s grown
    /// to 2^25 at 8.4 million nodes; moving_obstacle 64x64_28, 4.6 s, and
    /// 5.0 s grown at 6.3 million). A small spec keeps its small cache,
    /// cheap to set up; a big one loses little when it first grows, at
    /// 393 216 nodes, straight to its planned size (over the generators'
    /// specs but the 96x96 and 128x128 ones, 45.1 s in all with the
    /// planned size from the start, 47.5 s growing from 2^18 by the node
    /// count alone, 40.6 s so).
    pub(super) fn grow_cache(&self, nodes: usize) {
        let entries = (2 * nodes).next_power_of_two().max(self.size.cache_entries).min(self.max_cache_entries.get());
        let bytes = entries as u64 * crate::mem::BYTES_PER_CACHE_ENTRY;
        if !crate::mem::can_reserve(bytes) {
            // The system will not give it (strict overcommit): stay as is.
            self.max_cache_entries.set(self.cache_entries.get());
            return;
        }
        self.mref.with_manager_exclusive(|m| replace_apply_cache(m.apply_cache_mut(), entries));
        self.cache_entries.set(entries);
    }
}

/// Swaps in an empty direct-mapped cache of `entries` entries. Needs the
/// manager exclusively (no operation running).
fn replace_apply_cache<M, O, H, const ARITY: usize>(
    cache: &mut oxidd_cache::direct::DMApplyCache<M, O, H, ARITY>,
    entries: usize,
) where
    M: Manager,
    O: Copy + Eq + std::hash::Hash,
    H: std::hash::Hasher + Default,
{
    // SAFETY: the cache goes into the manager the old one was in, which
    // wraps every node deletion in `pre_gc`/`post_gc` (the condition of
    // `with_capacity`). The old cache holds borrowed edges only, so
    // dropping it releases nothing but its memory (oxidd's own `DropWith`
    // for it is a plain drop).
    let fresh = unsafe { oxidd_cache::direct::DMApplyCache::with_capacity(entries) };
    drop(std::mem::replace(cache, fresh));
}
