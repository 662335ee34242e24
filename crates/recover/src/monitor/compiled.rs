//! The compiled form of a monitor's assumptions: each assumption is a
//! word program ([`Root`]) or, for large shared DAGs, a postfix
//! [`Compiled`] formula, and the assumptions of one kind are sorted into
//! [`Group`]s by how a check evaluates them (whole words of one-word
//! clauses, at-most-one sets, other programs, the slow rest).

use crate::program::{Program, Root};
use mend_logic::Compiled;
use std::collections::{BTreeMap, BTreeSet};

/// How one assumption is evaluated.
pub(super) enum Eval {
    Fast(Root),
    /// Large shared DAGs keep the postfix evaluator, which keeps sharing.
    Slow(Compiled),
}

/// One-word clauses on one word of the state, as parallel arrays: a
/// branch-free loop the compiler can vectorise.
struct WordClauses {
    word: usize,
    masks: Vec<u64>,
    vals: Vec<u64>,
    ids: Vec<u32>,
}

/// Mutual exclusions `!(a & b)` for every pair of a set of bits of one word
/// (an object's locations at one time point): together "at most one of
/// these bits", one test for all of them.
struct AtMostOne {
    word: usize,
    mask: u64,
    /// Each pair's mask and its assumption.
    members: Vec<(u64, u32)>,
}

impl WordClauses {
    /// Takes out the complete sets of pairwise exclusions.
    fn take_at_most_one(&mut self) -> Vec<AtMostOne> {
        let n = self.masks.len();
        let is_pair = |k: usize| self.vals[k] == 0 && self.masks[k].count_ones() == 2;
        let mut parent: [u8; 64] = std::array::from_fn(|i| i as u8);
        fn find(p: &mut [u8; 64], mut x: u8) -> u8 {
            while p[x as usize] != x {
                p[x as usize] = p[p[x as usize] as usize];
                x = p[x as usize];
            }
            x
        }
        for k in (0..n).filter(|&k| is_pair(k)) {
            let m = self.masks[k];
            let (a, b) = (m.trailing_zeros() as u8, 63 - m.leading_zeros() as u8);
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            parent[ra as usize] = rb;
        }
        let mut components: BTreeMap<u8, (u64, Vec<usize>)> = Default::default();
        for k in (0..n).filter(|&k| is_pair(k)) {
            let root = find(&mut parent, self.masks[k].trailing_zeros() as u8);
            let c = components.entry(root).or_default();
            c.0 |= self.masks[k];
            c.1.push(k);
        }
        let mut taken = vec![false; n];
        let mut out = Vec::new();
        for (bits, members) in components.into_values() {
            let nb = bits.count_ones() as usize;
            let distinct: BTreeSet<u64> = members.iter().map(|&k| self.masks[k]).collect();
            // Only a complete set says "at most one"; three bits with two
            // exclusions allow two of them.
            if nb >= 3 && distinct.len() == nb * (nb - 1) / 2 {
                for &k in &members {
                    taken[k] = true;
                }
                let members = members.iter().map(|&k| (self.masks[k], self.ids[k])).collect();
                out.push(AtMostOne { word: self.word, mask: bits, members });
            }
        }
        retain_untaken(&mut self.masks, &taken);
        retain_untaken(&mut self.vals, &taken);
        retain_untaken(&mut self.ids, &taken);
        out
    }
}

/// Keeps the elements of `v` whose position is not `taken`.
fn retain_untaken<T>(v: &mut Vec<T>, taken: &[bool]) {
    let mut k = 0;
    v.retain(|_| {
        k += 1;
        !taken[k - 1]
    });
}

/// Assumptions of one kind, sorted by how they are evaluated.
#[derive(Default)]
pub(super) struct Group {
    at_most_one: Vec<AtMostOne>,
    /// One-word clauses (most assumptions: mutual exclusion, static
    /// obstacles), grouped by word.
    words: Vec<WordClauses>,
    /// The other compiled shapes.
    roots: Vec<(Root, u32)>,
    slow: Vec<u32>,
}

impl Group {
    /// Files assumption `i`, evaluated by `eval`, where it belongs.
    pub(super) fn add(&mut self, eval: &Eval, i: u32) {
        match eval {
            Eval::Fast(Root::Clause(t)) => {
                let word = t.word as usize;
                let wc = match self.words.iter().position(|w| w.word == word) {
                    Some(k) => &mut self.words[k],
                    None => {
                        self.words.push(WordClauses { word, masks: Vec::new(), vals: Vec::new(), ids: Vec::new() });
                        let last = self.words.len() - 1;
                        &mut self.words[last]
                    }
                };
                wc.masks.push(t.mask);
                wc.vals.push(t.val);
                wc.ids.push(i);
            }
            Eval::Fast(root) => self.roots.push((*root, i)),
            Eval::Slow(_) => self.slow.push(i),
        }
    }

    /// Sorts the one-word clauses into at-most-one sets once every
    /// assumption is added.
    pub(super) fn finish(&mut self) {
        for wc in &mut self.words {
            let amo = wc.take_at_most_one();
            self.at_most_one.extend(amo);
        }
        self.words.retain(|w| !w.ids.is_empty());
    }

    /// Calls `violated` with each assumption of the group that is false in
    /// the packed state `s`, group by group (the order of I before it is
    /// sorted). `slow_holds` evaluates the assumptions `program` cannot.
    #[inline]
    pub(super) fn violations(
        &self,
        s: &[u64],
        program: &Program,
        slow_holds: impl Fn(u32) -> bool,
        mut violated: impl FnMut(u32),
    ) {
        for amo in &self.at_most_one {
            let x = s[amo.word] & amo.mask;
            if x & x.wrapping_sub(1) != 0 {
                for &(m, i) in &amo.members {
                    if s[amo.word] & m == m {
                        violated(i);
                    }
                }
            }
        }
        for wc in &self.words {
            let sw = s[wc.word];
            let broken = |(m, v): (&u64, &u64)| !(sw ^ v) & m == 0;
            // Violations are rare: find out whether there is one without
            // branching, and only then which.
            if wc.masks.iter().zip(&wc.vals).fold(false, |acc, mv| acc | broken(mv)) {
                for (mv, &i) in wc.masks.iter().zip(&wc.vals).zip(&wc.ids) {
                    if broken(mv) {
                        violated(i);
                    }
                }
            }
        }
        for &(root, i) in &self.roots {
            if !program.eval_root(root, s) {
                violated(i);
            }
        }
        for &i in &self.slow {
            if !slow_holds(i) {
                violated(i);
            }
        }
    }
}
