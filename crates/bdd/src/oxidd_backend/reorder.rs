//! Variable reordering for the oxidd backend: explicit orders and group
//! sifting, both built on oxidd-reorder's adjacent level swap.
//!
//! `oxidd_reorder::level_down` is `unsafe` (it must run inside
//! `Manager::reorder`, with exclusive access) and aborts the process when the
//! node store fills up during a swap. [`Swapper`] is the only place that
//! calls it: it is created inside `reorder` from the exclusive reference, and
//! before every swap it checks that the store has room for the nodes the swap
//! can create, collecting garbage first if needed. When there is no room it
//! refuses the swap, so reordering stops early instead of aborting; the
//! functions stay intact either way.
//!
//! How much a swap can create: all nodes it creates end up on the new lower
//! level, and each node of the upper level creates at most two. So a fresh
//! swap needs `2 * |upper|` free slots, and a swap whose result we have seen
//! before (undoing or replaying a recorded swap) needs only the recorded size
//! of the resulting lower level. Sifting records the swaps of every block
//! move, so moving back to the best position, or undoing a block move that
//! ran out of room halfway, has exact bounds.

use std::collections::HashMap;

use oxidd::{HasLevel, LevelNo, Manager};
use oxidd_core::LevelView;

use crate::SiftReport;

/// Slots kept free beyond the bound of a swap.
const MARGIN: usize = 64;

/// The node store has no room for another swap.
#[derive(Debug)]
pub(super) struct NoHeadroom;

/// One level swap at `level`, from state "before" to state "after": the
/// sizes of levels `level` and `level + 1` in both.
#[derive(Clone, Copy, Debug)]
struct SwapRec {
    level: LevelNo,
    before: (usize, usize),
    after: (usize, usize),
}

impl SwapRec {
    fn reversed(self) -> SwapRec {
        SwapRec { level: self.level, before: self.after, after: self.before }
    }
}

struct Swapper<'a, M: Manager>
where
    M::InnerNode: HasLevel,
{
    m: &'a M,
    capacity: usize,
    /// nodes per level
    sizes: Vec<usize>,
    /// sum of `sizes`
    total: usize,
    swaps: usize,
}

impl<'a, M: Manager> Swapper<'a, M>
where
    M::InnerNode: HasLevel,
{
    /// Collects garbage and measures the levels.
    ///
    /// # Safety
    ///
    /// `m` must be the manager passed to the closure of
    /// [`Manager::reorder`] (reborrowed from its `&mut M`), and the swapper
    /// must only be used inside that closure, on that thread.
    unsafe fn new(m: &'a M, capacity: usize) -> Self {
        let mut s = Swapper { m, capacity, sizes: Vec::new(), total: 0, swaps: 0 };
        s.collect();
        s
    }

    fn collect(&mut self) {
        self.m.gc();
        self.sizes = self.m.levels().map(|l| l.len()).collect();
        self.total = self.sizes.iter().sum();
    }

    fn has_room(&self, need: usize) -> bool {
        self.capacity.saturating_sub(self.total) >= need + MARGIN
    }

    /// Swap level `upper` with the level below, if `need` more nodes fit.
    fn swap(&mut self, upper: LevelNo, need: usize) -> Result<SwapRec, NoHeadroom> {
        let u = upper as usize;
        debug_assert!(u + 1 < self.sizes.len());
        if !self.has_room(need) {
            self.collect();
            if !self.has_room(need) {
                return Err(NoHeadroom);
            }
        }
        let before = (self.sizes[u], self.sizes[u + 1]);
        // SAFETY: `new`'s contract: we are inside `Manager::reorder` with a
        // manager derived from its `&mut M`, on one thread, so nothing else
        // touches any level. `upper + 1 < num_levels` holds (`level_down`
        // asserts it too). The headroom check above guarantees that the swap
        // cannot run out of node slots, so oxidd's abort path is not taken.
        unsafe { oxidd_reorder::level_down(self.m, upper) };
        let after = (self.m.level(upper).len(), self.m.level(upper + 1).len());
        self.total = self.total - before.0 - before.1 + after.0 + after.1;
        self.sizes[u] = after.0;
        self.sizes[u + 1] = after.1;
        self.swaps += 1;
        Ok(SwapRec { level: upper, before, after })
    }

    /// A swap we know nothing about.
    fn swap_fresh(&mut self, upper: LevelNo) -> Result<SwapRec, NoHeadroom> {
        let need = 2 * self.sizes[upper as usize];
        self.swap(upper, need)
    }

    /// Redo a recorded swap from its "before" state. (Should the levels not
    /// look like that state, fall back to the fresh bound.)
    fn swap_known(&mut self, rec: SwapRec) -> Result<(), NoHeadroom> {
        let u = rec.level as usize;
        let fresh = 2 * self.sizes[u];
        let need = if (self.sizes[u], self.sizes[u + 1]) == rec.before { rec.after.1.min(fresh) } else { fresh };
        self.swap(rec.level, need).map(|_| ())
    }

    /// Replay recorded swaps in order; if one does not fit, undo the ones
    /// done (best effort) and fail.
    fn replay(&mut self, recs: &[SwapRec]) -> Result<(), NoHeadroom> {
        for (i, &r) in recs.iter().enumerate() {
            if self.swap_known(r).is_err() {
                for &d in recs[..i].iter().rev() {
                    if self.swap_known(d.reversed()).is_err() {
                        break;
                    }
                }
                return Err(NoHeadroom);
            }
        }
        Ok(())
    }

    fn levels_to_vars(&self) -> Vec<u32> {
        (0..self.m.num_levels()).map(|l| self.m.level_to_var(l)).collect()
    }

    /// Bring the levels into `order` (top first, a permutation) with the
    /// minimum number of adjacent swaps.
    fn apply_order(&mut self, order: &[u32]) -> Result<(), NoHeadroom> {
        let mut at = self.levels_to_vars();
        for (p, &v) in order.iter().enumerate() {
            let c = p + at[p..].iter().position(|&x| x == v).expect("order is a permutation");
            for k in (p..c).rev() {
                self.swap_fresh(k as LevelNo)?;
                at.swap(k, k + 1);
            }
        }
        Ok(())
    }
}

/// Reorder to `order` (validated by the caller). On `Err` the order is
/// partly applied; all functions are intact.
pub(super) fn set_order<M: Manager>(m: &mut M, capacity: usize, order: &[u32]) -> Result<(), NoHeadroom>
where
    M::InnerNode: HasLevel,
{
    let current: Vec<u32> = (0..m.num_levels()).map(|l| m.level_to_var(l)).collect();
    if current == order {
        return Ok(());
    }
    m.reorder(|m| {
        // SAFETY: inside `reorder`, derived from its `&mut M`, used here only.
        let mut sw = unsafe { Swapper::new(&*m, capacity) };
        sw.apply_order(order)
    })
}

/// Groups must be disjoint and name existing variables.
pub(super) fn check_groups(groups: &[Vec<u32>], num_vars: u32) -> Result<(), crate::BddError> {
    let mut seen = vec![false; num_vars as usize];
    for g in groups {
        for &v in g {
            if v >= num_vars {
                return Err(crate::BddError::InvalidGroups(format!("variable {v} out of range")));
            }
            if std::mem::replace(&mut seen[v as usize], true) {
                return Err(crate::BddError::InvalidGroups(format!("variable {v} is in two groups")));
            }
        }
    }
    Ok(())
}

/// Blocks of variables in level order.
struct Blocks {
    /// the blocks top to bottom; each lists its variables top to bottom
    blocks: Vec<Vec<u32>>,
}

impl Blocks {
    fn start_level(&self, i: usize) -> usize {
        self.blocks[..i].iter().map(Vec::len).sum()
    }

    fn nodes<M: Manager>(&self, sw: &Swapper<'_, M>, i: usize) -> usize
    where
        M::InnerNode: HasLevel,
    {
        let s = self.start_level(i);
        sw.sizes[s..s + self.blocks[i].len()].iter().sum()
    }

    /// Exchange blocks `i` and `i + 1` with fresh swaps: every variable of
    /// the lower block moves up past the whole upper block. Returns the swaps
    /// done. If the store runs out of room halfway, the swaps are undone
    /// (exact bounds), so blocks stay contiguous.
    fn exchange<M: Manager>(&mut self, sw: &mut Swapper<'_, M>, i: usize) -> Result<Vec<SwapRec>, NoHeadroom>
    where
        M::InnerNode: HasLevel,
    {
        let s = self.start_level(i);
        let a = self.blocks[i].len();
        let b = self.blocks[i + 1].len();
        let mut done: Vec<SwapRec> = Vec::with_capacity(a * b);
        for j in 0..b {
            for k in (0..a).rev() {
                match sw.swap_fresh((s + j + k) as LevelNo) {
                    Ok(r) => done.push(r),
                    Err(e) => {
                        let undo: Vec<SwapRec> = done.iter().rev().map(|r| r.reversed()).collect();
                        let _ = sw.replay(&undo); // best effort
                        return Err(e);
                    }
                }
            }
        }
        self.blocks.swap(i, i + 1);
        Ok(done)
    }
}

/// Sifting of one block: moves between neighbouring positions, remembering
/// the swaps of each transition so that revisits have exact bounds.
struct Sifter {
    /// `moves[p]`: swaps taking the block from position `p` to `p + 1`
    moves: HashMap<usize, Vec<SwapRec>>,
}

impl Sifter {
    /// Move the block at `pos` one position down (`down`) or up.
    fn step<M: Manager>(
        &mut self,
        bl: &mut Blocks,
        sw: &mut Swapper<'_, M>,
        pos: usize,
        down: bool,
    ) -> Result<usize, NoHeadroom>
    where
        M::InnerNode: HasLevel,
    {
        let p = if down { pos } else { pos - 1 }; // transition p <-> p + 1
        if let Some(recs) = self.moves.get(&p) {
            if down {
                sw.replay(recs)?;
            } else {
                let rev: Vec<SwapRec> = recs.iter().rev().map(|r| r.reversed()).collect();
                sw.replay(&rev)?;
            }
            bl.blocks.swap(p, p + 1);
        } else {
            let done = bl.exchange(sw, p)?;
            let recs = if down { done } else { done.into_iter().rev().map(SwapRec::reversed).collect() };
            self.moves.insert(p, recs);
        }
        Ok(if down { pos + 1 } else { pos - 1 })
    }
}

/// Rudell sifting of groups (validated by the caller).
pub(super) fn sift<M: Manager>(m: &mut M, capacity: usize, groups: &[Vec<u32>], max_growth: f64) -> SiftReport
where
    M::InnerNode: HasLevel,
{
    let max_growth = if max_growth.is_finite() && max_growth >= 1.0 { max_growth } else { 1.0 };
    let num_levels = m.num_levels() as usize;
    m.reorder(|m| {
        // SAFETY: inside `reorder`, derived from its `&mut M`, used here only.
        let mut sw = unsafe { Swapper::new(&*m, capacity) };
        let mut report = SiftReport { nodes_before: sw.total, ..SiftReport::default() };
        let finish = |sw: &Swapper<'_, M>, mut report: SiftReport, stopped: bool| {
            report.swaps = sw.swaps;
            report.nodes_after = sw.total;
            report.stopped_for_memory = stopped;
            report
        };
        if num_levels < 2 {
            return finish(&sw, report, false);
        }

        let blocks = blocks_in_order(groups, &sw, num_levels);
        let target: Vec<u32> = blocks.iter().flatten().copied().collect();
        if sw.apply_order(&target).is_err() {
            return finish(&sw, report, true);
        }
        let mut bl = Blocks { blocks };

        // Sift the biggest blocks first; identify blocks by their first var.
        let mut todo: Vec<(usize, u32)> = (0..bl.blocks.len()).map(|i| (bl.nodes(&sw, i), bl.blocks[i][0])).collect();
        todo.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));

        for &(_, first) in &todo {
            if sift_block(&mut bl, &mut sw, first, max_growth).is_err() {
                return finish(&sw, report, true);
            }
        }
        report.swaps = sw.swaps;
        finish(&sw, report, false)
    })
}

/// The blocks in the current order: a group sits where its topmost member
/// is, members in the group's given order; an ungrouped variable is a block
/// of its own.
fn blocks_in_order<M: Manager>(groups: &[Vec<u32>], sw: &Swapper<'_, M>, num_levels: usize) -> Vec<Vec<u32>>
where
    M::InnerNode: HasLevel,
{
    let mut group_of = vec![usize::MAX; num_levels];
    for (gi, g) in groups.iter().enumerate() {
        for &v in g {
            group_of[v as usize] = gi;
        }
    }
    let mut placed = vec![false; groups.len()];
    let mut blocks = Vec::new();
    for v in sw.levels_to_vars() {
        match group_of[v as usize] {
            usize::MAX => blocks.push(vec![v]),
            gi if !placed[gi] => {
                placed[gi] = true;
                blocks.push(groups[gi].clone());
            }
            _ => {}
        }
    }
    blocks
}

/// Sifts the block whose first variable is `first`: through every position,
/// the nearer end first, each direction given up once the store grows past
/// `max_growth` times the best size seen, then back to the best position.
/// `Err` when the store ran out of room (the block is left at its best
/// position seen if it could be moved back).
fn sift_block<M: Manager>(
    bl: &mut Blocks,
    sw: &mut Swapper<'_, M>,
    first: u32,
    max_growth: f64,
) -> Result<(), NoHeadroom>
where
    M::InnerNode: HasLevel,
{
    let nb = bl.blocks.len();
    let mut pos = bl.blocks.iter().position(|b| b[0] == first).expect("block exists");
    let mut best = sw.total;
    let mut best_pos = pos;
    let mut sifter = Sifter { moves: HashMap::new() };
    let down_first = nb - 1 - pos <= pos;
    let mut stopped = false;
    'phases: for phase in 0..2 {
        let down = (phase == 0) == down_first;
        while if down { pos + 1 < nb } else { pos > 0 } {
            match sifter.step(bl, sw, pos, down) {
                Ok(p) => pos = p,
                Err(NoHeadroom) => {
                    stopped = true;
                    break 'phases;
                }
            }
            if sw.total < best {
                best = sw.total;
                best_pos = pos;
            } else if sw.total as f64 > best as f64 * max_growth {
                break;
            }
        }
    }
    // Back to the best position seen (every transition on the way is
    // recorded, so the bounds are exact).
    while pos != best_pos {
        pos = sifter.step(bl, sw, pos, pos < best_pos)?;
    }
    if stopped {
        return Err(NoHeadroom);
    }
    Ok(())
}
