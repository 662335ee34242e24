//! How the controllable inputs sit among the game's BDD variables.
//!
//! Repair reasons about controllable states ([`CState`]: one value per
//! controllable input, in the skill context's order). The game's encoding
//! may hold a large location group as a binary code (`Encoding::compact`),
//! so a controllable state is a valuation of the group's few bits rather
//! than of one variable per place: this module converts between the two
//! and builds the relations that compare controllable inputs.

use crate::repair::skills::CState;
use crate::repair::RepairError;
use mend_bdd::BddManager;
use mend_logic::{Lit, VarId};
use mend_synth::{Encoding, Holder, COPIES};
use std::collections::HashMap;

/// Where one controllable input is held.
#[derive(Clone, Copy, Debug)]
enum At {
    /// Its own BDD variable: `vars[copy][k]`.
    Own(usize),
    /// A member of `groups[group]`, true when the group's bits spell `code`.
    Member { group: usize, code: u32 },
}

/// A binary location group all of whose members are controllable.
#[derive(Clone, Debug)]
struct Group {
    /// Indices into `vars[copy]` of the group's bits, most significant first.
    bits: Vec<usize>,
    /// The controllable input (index into the context's list) of each code.
    by_code: HashMap<u32, usize>,
}

/// The controllable inputs' BDD variables and the map between their
/// valuations and controllable states.
#[derive(Clone, Debug)]
pub(crate) struct Controls {
    /// The BDD variables that hold the controllable inputs, per copy (x,
    /// x', x''): own variables and group bits, in the order the inputs
    /// first need them.
    pub vars: [Vec<u32>; 3],
    at: Vec<At>,
    groups: Vec<Group>,
}

impl Controls {
    /// The controllable inputs `controllable` (in the context's order) as
    /// `enc` holds them. Every member of a binary group that holds one of
    /// them must be controllable too (the game encodes only such groups).
    pub(crate) fn new<M: BddManager>(enc: &Encoding<M>, controllable: &[VarId]) -> Result<Self, RepairError> {
        let mut slots: Vec<u32> = Vec::new();
        let mut at = Vec::with_capacity(controllable.len());
        let mut groups: Vec<Group> = Vec::new();
        let mut local: HashMap<usize, usize> = HashMap::new();
        for (k, v) in controllable.iter().enumerate() {
            match enc.holder(*v) {
                Holder::Slot(s) => {
                    at.push(At::Own(slots.len()));
                    slots.push(s);
                }
                Holder::Member { group, code } => {
                    let g = *local.entry(group).or_insert_with(|| {
                        let bits = enc.group_slots(group);
                        let first = slots.len();
                        slots.extend(bits);
                        groups.push(Group { bits: (first..first + bits.len()).collect(), by_code: HashMap::new() });
                        groups.len() - 1
                    });
                    if groups[g].by_code.insert(code, k).is_some() {
                        return Err(RepairError::Internal("two controllable inputs share a code".into()));
                    }
                    at.push(At::Member { group: g, code });
                }
            }
        }
        let vars = [0u32, 1, 2].map(|p| slots.iter().map(|s| s * COPIES + p).collect());
        Ok(Controls { vars, at, groups })
    }

    /// The group holding controllable input `k` (an index into the
    /// context's list), if it is held in a code.
    pub(crate) fn group_of(&self, k: usize) -> Option<usize> {
        match self.at[k] {
            At::Own(_) => None,
            At::Member { group, .. } => Some(group),
        }
    }

    /// Whether some controllable input is held in a binary code.
    pub(crate) fn has_codes(&self) -> bool {
        !self.groups.is_empty()
    }

    /// The controllable state a valuation of `vars[copy]` (any copy) spells,
    /// `None` when a group's bits spell no member's code.
    pub(crate) fn decode(&self, values: &[bool]) -> Option<CState> {
        let mut codes = Vec::with_capacity(self.groups.len());
        for g in &self.groups {
            let code = g.bits.iter().fold(0u32, |acc, i| acc << 1 | u32::from(values[*i]));
            codes.push(*g.by_code.get(&code)?);
        }
        let out = self
            .at
            .iter()
            .enumerate()
            .map(|(k, a)| match a {
                At::Own(i) => values[*i],
                At::Member { group, .. } => codes[*group] == k,
            })
            .collect();
        Some(CState(out))
    }

    /// The literals over `vars[copy]` of the cube of `s`, `None` when `s`
    /// sets no member or several members of a group (no state is such).
    pub(crate) fn literals(&self, s: &CState, copy: usize) -> Option<Vec<(u32, bool)>> {
        let vars = &self.vars[copy];
        let mut lits = Vec::with_capacity(vars.len());
        let mut set: Vec<Option<u32>> = vec![None; self.groups.len()];
        for (a, value) in self.at.iter().zip(&s.0) {
            match *a {
                At::Own(i) => lits.push((vars[i], *value)),
                At::Member { group, code } if *value => {
                    if set[group].replace(code).is_some() {
                        return None;
                    }
                }
                At::Member { .. } => {}
            }
        }
        for (g, code) in self.groups.iter().zip(set) {
            let code = code?;
            let w = g.bits.len();
            lits.extend(g.bits.iter().enumerate().map(|(b, i)| (vars[*i], (code >> (w - 1 - b)) & 1 == 1)));
        }
        Some(lits)
    }

    /// `/\ (v_a <-> v_b)` over the controllable inputs `v` (by index) that
    /// `kept` selects. A group whose members are all kept is compared bit
    /// by bit; where only some are, each kept member's code is compared.
    pub(crate) fn equal<M: BddManager>(
        &self,
        enc: &Encoding<M>,
        controllable: &[VarId],
        kept: impl Fn(usize) -> bool,
        a: usize,
        b: usize,
    ) -> Result<M::Bdd, RepairError> {
        let m = &enc.mgr;
        let mut parts = Vec::new();
        let mut whole = vec![true; self.groups.len()];
        for (k, at) in self.at.iter().enumerate() {
            if let At::Member { group, .. } = at {
                whole[*group] &= kept(k);
            }
        }
        for (g, group) in self.groups.iter().enumerate() {
            if whole[g] {
                for i in &group.bits {
                    parts.push(m.iff(&m.var(self.vars[a][*i])?, &m.var(self.vars[b][*i])?)?);
                }
            }
        }
        for (k, at) in self.at.iter().enumerate() {
            if !kept(k) {
                continue;
            }
            match *at {
                At::Own(i) => parts.push(m.iff(&m.var(self.vars[a][i])?, &m.var(self.vars[b][i])?)?),
                At::Member { group, .. } if !whole[group] => {
                    let lit = |p: usize| enc.literal(Lit { var: controllable[k], primes: p as u8 });
                    parts.push(m.iff(&lit(a)?, &lit(b)?)?);
                }
                At::Member { .. } => {}
            }
        }
        Ok(enc.conjoin(parts)?)
    }
}
