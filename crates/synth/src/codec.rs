//! How the solver's BDD variables ("slots") stand for the spec's
//! propositions.
//!
//! Plainly, each proposition is a slot of its own. An exactly-one
//! location group of many places (`crate::one_hot::binary_groups`) is
//! instead a binary code: with one slot per place, every relation between
//! two objects (one object per region, frame axioms) needs BDDs that grow
//! with the places of both, however the slots are ordered; as a code over
//! ceil(log2 n) bits it is a comparison of two short integers. A member
//! proposition becomes the minterm of its code; codes of no member stand
//! for no state of the spec (the groups chosen are those whose states
//! breaking exactly-one are never initial nor entered), and every set of
//! states the solver enumerates is cut to the valid codes
//! ([`crate::Encoding::valid`]).
//!
//! Members of different groups that share a place (one formula relates
//! just the two of them: `!(p_robot_c1 & p_cone_c1)`) get the same code,
//! so that such relations are equalities of codes.

use mend_logic::{Spec, VarId, VarKind};
use std::collections::HashMap;

/// Where a spec proposition lives among the slots.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Place {
    /// A slot of its own.
    Slot(u32),
    /// Member of binary group `group`, holding when the group's bits spell
    /// `code`.
    Member {
        /// Index into [`Codec::groups`].
        group: usize,
        /// The member's code.
        code: u32,
    },
}

/// The slots of the groups encoded in binary.
#[derive(Clone, Debug)]
pub(crate) struct BinaryGroup {
    /// The group's bit slots, most significant first.
    pub(crate) bits: Vec<u32>,
    /// The spec positions of the members, with their codes.
    pub(crate) members: Vec<(usize, u32)>,
}

/// The map between spec positions (declaration order) and slots.
#[derive(Clone, Debug)]
pub(crate) struct Codec {
    /// Per spec position.
    pub(crate) places: Vec<Place>,
    /// The binary groups.
    pub(crate) groups: Vec<BinaryGroup>,
    /// Input or output, per slot.
    pub(crate) slot_kinds: Vec<VarKind>,
}

impl Codec {
    /// One slot per proposition, slot `k` for position `k`.
    pub(crate) fn plain(kinds: &[VarKind]) -> Codec {
        Codec {
            places: (0..kinds.len() as u32).map(Place::Slot).collect(),
            groups: Vec::new(),
            slot_kinds: kinds.to_vec(),
        }
    }

    /// Binary codes for `groups` (inputs, each of two or more members),
    /// one slot for every other proposition. Slots follow the declaration
    /// order, a group's bits where its first member is declared.
    pub(crate) fn binary(spec: &Spec, order: &[VarId], kinds: &[VarKind], groups: &[Vec<VarId>]) -> Codec {
        if groups.is_empty() {
            return Codec::plain(kinds);
        }
        let position: HashMap<VarId, usize> = order.iter().enumerate().map(|(k, v)| (*v, k)).collect();
        let codes = shared_codes(spec, groups);
        let width = codes.values().max().map_or(1, |c| (u32::BITS - c.leading_zeros()).max(1));
        let mut group_of: HashMap<VarId, usize> = HashMap::new();
        for (g, members) in groups.iter().enumerate() {
            for v in members {
                group_of.insert(*v, g);
            }
        }
        let mut places = Vec::with_capacity(order.len());
        let mut out: Vec<BinaryGroup> = vec![BinaryGroup { bits: Vec::new(), members: Vec::new() }; groups.len()];
        let mut slot_kinds = Vec::new();
        for (k, v) in order.iter().enumerate() {
            match group_of.get(v) {
                None => {
                    places.push(Place::Slot(slot_kinds.len() as u32));
                    slot_kinds.push(kinds[k]);
                }
                Some(&g) => {
                    if out[g].bits.is_empty() {
                        out[g].bits = (0..width).map(|b| slot_kinds.len() as u32 + b).collect();
                        slot_kinds.extend((0..width).map(|_| kinds[k]));
                    }
                    let code = codes[v];
                    out[g].members.push((position[v], code));
                    places.push(Place::Member { group: g, code });
                }
            }
        }
        Codec { places, groups: out, slot_kinds }
    }

    /// Number of slots.
    pub(crate) fn slots(&self) -> u32 {
        self.slot_kinds.len() as u32
    }

    /// Whether every proposition is a slot of its own.
    pub(crate) fn is_plain(&self) -> bool {
        self.groups.is_empty()
    }

    /// Values by spec position from values by slot (`None`: unknown; a
    /// member is unknown unless all its group's bits are known).
    pub(crate) fn decode(&self, slot_values: &[Option<bool>]) -> Vec<Option<bool>> {
        let codes: Vec<Option<u32>> = self
            .groups
            .iter()
            .map(|g| {
                g.bits.iter().try_fold(0u32, |acc, s| {
                    slot_values.get(*s as usize).copied().flatten().map(|b| acc << 1 | u32::from(b))
                })
            })
            .collect();
        self.places
            .iter()
            .map(|p| match p {
                Place::Slot(s) => slot_values.get(*s as usize).copied().flatten(),
                Place::Member { group, code } => codes[*group].map(|c| c == *code),
            })
            .collect()
    }

    /// The slot values of a group member's code (most significant first).
    pub(crate) fn code_bits(&self, group: usize, code: u32) -> Vec<(u32, bool)> {
        let bits = &self.groups[group].bits;
        let w = bits.len();
        bits.iter().enumerate().map(|(i, s)| (*s, (code >> (w - 1 - i)) & 1 == 1)).collect()
    }
}

/// A code for each member of `groups`: members of different groups that
/// one formula relates on its own share their place's code, the rest of
/// a group take the codes of places its group does not use yet.
fn shared_codes(spec: &Spec, groups: &[Vec<VarId>]) -> HashMap<VarId, u32> {
    let mut codes: HashMap<VarId, u32> = HashMap::new();
    let mut used: Vec<std::collections::HashSet<u32>> = vec![Default::default(); groups.len()];
    let mut group_of: HashMap<VarId, usize> = HashMap::new();
    for (g, members) in groups.iter().enumerate() {
        for v in members {
            group_of.insert(*v, g);
        }
    }
    for (place, unit) in crate::one_hot::places(spec, groups).into_iter().enumerate() {
        for v in &unit {
            codes.insert(*v, place as u32);
            used[group_of[v]].insert(place as u32);
        }
    }
    for (g, members) in groups.iter().enumerate() {
        let mut free = 0u32;
        for v in members {
            if codes.contains_key(v) {
                continue;
            }
            while used[g].contains(&free) {
                free += 1;
            }
            codes.insert(*v, free);
            used[g].insert(free);
        }
    }
    codes
}
