//! One-hot location groups, for the variable order.
//!
//! A robot spec names each place of an object with its own proposition
//! (`p_robot_c0_0`, `p_robot_c1_0`, ...) and says that exactly one of them
//! holds: pairwise exclusions `!(a & b)` and one disjunction `a | b | ...`
//! over the current state. Relations between two objects are stated per
//! place (`!(p_robot_c1_0 & p_cone_c1_0)`: one object per region). With
//! each object's propositions kept together, such a relation is a BDD
//! exponential in the number of places until the one-hot constraints cut
//! it; with the propositions of one place next to each other it is linear.
//! So the order puts, for each place, every group's proposition of that
//! place side by side.
//!
//! Groups and places are found from the spec's own formulas, not from
//! names: a group is a disjunction of unprimed inputs that are pairwise
//! excluded, and two members of different groups belong to one place when
//! one formula relates just the two of them.

use mend_logic::{BinOp, Formula, Lit, Node, Section, Spec, VarId, VarKind};
use std::collections::{HashMap, HashSet};

/// Below this many places per object the objects' blocks are no worse:
/// measured on generated two-row grids, peak nodes with and without the
/// interleaving cross at 8 cells (6 cells: 6 800 against 5 800; 12 cells:
/// 20 000 against 35 000), and the paper's factory (at most 7 places an
/// object) needs half the nodes without it.
pub(crate) const MIN_PLACES: usize = 8;

/// Sets of variables that the order should keep side by side, each listed
/// in the order of the groups (first group first), and only sets of at
/// least two variables. Every variable is in at most one set.
pub(crate) fn place_units(spec: &Spec) -> Vec<Vec<VarId>> {
    let groups = exactly_one_groups(spec);
    if groups.iter().all(|g| g.len() < MIN_PLACES) {
        return Vec::new();
    }
    places(spec, &groups)
}

/// The places of `groups`: members of different groups that one formula
/// relates, joined.
pub(crate) fn places(spec: &Spec, groups: &[Vec<VarId>]) -> Vec<Vec<VarId>> {
    if groups.len() < 2 {
        return Vec::new();
    }
    let mut group_of: HashMap<VarId, usize> = HashMap::new();
    for (g, members) in groups.iter().enumerate() {
        for v in members {
            group_of.insert(*v, g);
        }
    }
    // Union-find over grouped variables; a merge never puts two members of
    // one group into the same place.
    let mut joined = Places::new(groups);
    for s in Section::SLUGS {
        for f in spec.slugs_view(s) {
            if let Some((a, b)) = binary_support(&f.formula) {
                if let (Some(&ga), Some(&gb)) = (group_of.get(&a), group_of.get(&b)) {
                    if ga != gb {
                        joined.merge(a, b);
                    }
                }
            }
        }
    }
    joined.units(groups)
}

/// Disjunctions of unprimed input literals (at least two) whose members
/// are pairwise excluded by unprimed exclusions (see [`exclusion`]), in
/// spec order; a variable joins only the first group it is found in.
fn exactly_one_groups(spec: &Spec) -> Vec<Vec<VarId>> {
    let mut facts = Facts::default();
    for s in Section::SLUGS {
        facts.add(spec.slugs_view(s).into_iter().map(|f| &f.formula));
    }
    let mut taken: HashSet<VarId> = HashSet::new();
    let mut out = Vec::new();
    for (members, primes) in facts.disjunctions {
        let inputs = members.iter().all(|v| spec.vars.kind(*v) == VarKind::Input);
        if primes != 0 || members.len() < 2 || !inputs {
            continue;
        }
        if facts.excluded.pairwise(&members, 0) && members.iter().all(|v| !taken.contains(v)) {
            taken.extend(members.iter().copied());
            out.push(members);
        }
    }
    out
}

/// The groups the solver may encode as binary integers
/// (`crate::codec`): exactly-one groups of at least `min_places`
/// members whose exactly-one constraint the environment must keep in every
/// next state (`[ENV_TRANS]`, primed) and holds initially (`[ENV_INIT]`:
/// the same constraint, or pins). Then no state that breaks it is ever
/// reached or initial, and the game over the other states is the game over
/// the group's codes.
pub(crate) fn binary_groups(spec: &Spec, min_places: usize) -> Vec<Vec<VarId>> {
    let groups: Vec<Vec<VarId>> = exactly_one_groups(spec).into_iter().filter(|g| g.len() >= min_places).collect();
    if groups.is_empty() {
        return groups;
    }
    let facts_of = |s: Section| {
        let mut f = Facts::default();
        f.add(spec.slugs_view(s).into_iter().map(|f| &f.formula));
        f
    };
    let (trans, init) = (facts_of(Section::EnvTrans), facts_of(Section::EnvInit));
    groups.into_iter().filter(|g| trans.exactly_one(g, 1) && init.holds_initially(g)).collect()
}

/// What a section says about exactly-one groups: its disjunctions, its
/// exclusions, and its pins (formulas that are one unprimed literal).
#[derive(Default)]
struct Facts {
    disjunctions: Vec<(Vec<VarId>, u8)>,
    excluded: Exclusions,
    pins: HashMap<VarId, bool>,
}

impl Facts {
    fn add<'a>(&mut self, formulas: impl Iterator<Item = &'a Formula>) {
        for f in formulas {
            if let Some((left, right, primes)) = exclusion(f) {
                self.excluded.add(&left, &right, primes);
            } else if let Some(d) = positive_disjunction(f) {
                if let ([v], 0) = (&d.0[..], d.1) {
                    self.pins.insert(*v, true);
                }
                self.disjunctions.push(d);
            } else if let Node::Not(inner) = f.node() {
                if let Some(v) = unprimed_var(inner) {
                    self.pins.insert(v, false);
                }
            }
        }
    }

    /// Whether the section holds the whole exactly-one constraint of
    /// `group` at `primes`.
    fn exactly_one(&self, group: &[VarId], primes: u8) -> bool {
        let members: HashSet<VarId> = group.iter().copied().collect();
        let at_least_one = self
            .disjunctions
            .iter()
            .any(|(d, p)| *p == primes && d.len() == members.len() && d.iter().all(|v| members.contains(v)));
        at_least_one && self.excluded.pairwise(group, primes)
    }

    /// Whether an initial section makes exactly one member of `group` true.
    fn holds_initially(&self, group: &[VarId]) -> bool {
        let pinned_true = group.iter().filter(|v| self.pins.get(v) == Some(&true)).count();
        let open = group.iter().filter(|v| self.pins.get(v) != Some(&false)).count();
        let at_most_one = open <= 1 || self.excluded.pairwise(group, 0);
        let at_least_one = pinned_true >= 1 || self.exactly_one(group, 0);
        at_least_one && at_most_one
    }
}

/// Exclusion lines: every member of a line's left side excludes every
/// member of its right side. Kept as lines, indexed by variable: the pairs
/// they stand for are quadratic in a group's size.
#[derive(Default)]
struct Exclusions {
    lines: Vec<(Vec<VarId>, Vec<VarId>, u8)>,
    by_var: HashMap<VarId, Vec<usize>>,
}

impl Exclusions {
    fn add(&mut self, left: &[VarId], right: &[VarId], primes: u8) {
        let id = self.lines.len();
        for v in left.iter().chain(right) {
            self.by_var.entry(*v).or_default().push(id);
        }
        self.lines.push((left.to_vec(), right.to_vec(), primes));
    }

    /// Whether every two of `members` (distinct) are excluded at `primes`:
    /// each member's excluded partners as a bit row over the members, from
    /// the lines that mention it.
    fn pairwise(&self, members: &[VarId], primes: u8) -> bool {
        let n = members.len();
        let index: HashMap<VarId, usize> = members.iter().enumerate().map(|(i, v)| (*v, i)).collect();
        let words = n.div_ceil(64);
        let mut rows = vec![0u64; n * words];
        let mut done = HashSet::new();
        for v in members {
            for &id in self.by_var.get(v).into_iter().flatten() {
                let (left, right, p) = &self.lines[id];
                if *p != primes || !done.insert(id) {
                    continue;
                }
                let (l, r) = (inside(left, &index), inside(right, &index));
                for (from, to) in [(&l, &r), (&r, &l)] {
                    let mut bits = vec![0u64; words];
                    for b in to {
                        bits[b / 64] |= 1 << (b % 64);
                    }
                    for a in from {
                        for (w, x) in rows[a * words..(a + 1) * words].iter_mut().zip(&bits) {
                            *w |= x;
                        }
                    }
                }
            }
        }
        rows.chunks(words.max(1)).all(|row| row.iter().map(|w| w.count_ones() as usize).sum::<usize>() == n - 1)
    }
}

/// The positions in `index` of the variables it holds.
fn inside(vars: &[VarId], index: &HashMap<VarId, usize>) -> Vec<usize> {
    vars.iter().filter_map(|v| index.get(v).copied()).collect()
}

fn unprimed_var(f: &Formula) -> Option<VarId> {
    match f.node() {
        Node::Var(Lit { var, primes: 0 }) => Some(*var),
        _ => None,
    }
}

/// `!(A & B)` where `A` and `B` are disjunctions of variables, all with the
/// same primes (`!(a & b)`, or the compact form `!((a | b) & (c | d | e))`
/// a compiler writes for large groups): every member of `A` excludes every
/// member of `B`. Gives `A`, `B` and the primes.
fn exclusion(f: &Formula) -> Option<(Vec<VarId>, Vec<VarId>, u8)> {
    let Node::Not(inner) = f.node() else { return None };
    let Node::Bin(BinOp::And, x, y) = inner.node() else { return None };
    let (left, pl) = positive_disjunction(x)?;
    let (right, pr) = positive_disjunction(y)?;
    let disjoint = left.iter().all(|v| !right.contains(v));
    (pl == pr && disjoint).then_some((left, right, pl))
}

/// `a | b | ...` over distinct variables with the same primes, in the
/// order written (a single variable is a disjunction of one).
fn positive_disjunction(f: &Formula) -> Option<(Vec<VarId>, u8)> {
    let mut out = Vec::new();
    let mut primes = None;
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        match g.node() {
            Node::Bin(BinOp::Or, x, y) => {
                stack.push(y);
                stack.push(x);
            }
            Node::Var(l) if primes.is_none_or(|p| p == l.primes) => {
                primes = Some(l.primes);
                out.push(l.var);
            }
            _ => return None,
        }
    }
    let distinct: HashSet<VarId> = out.iter().copied().collect();
    (distinct.len() == out.len()).then_some((out, primes?))
}

/// The two variables of a formula over exactly two variables (any primes).
fn binary_support(f: &Formula) -> Option<(VarId, VarId)> {
    let mut vars: Vec<VarId> = Vec::with_capacity(2);
    let mut too_many = false;
    f.visit_dag(|n| {
        if let Node::Var(l) = n.node() {
            if !vars.contains(&l.var) {
                too_many |= vars.len() == 2;
                vars.push(l.var);
            }
        }
    });
    match (too_many, &vars[..]) {
        (false, &[a, b]) => Some((a, b)),
        _ => None,
    }
}

/// Union-find whose classes remember which groups they hold.
struct Places {
    parent: HashMap<VarId, VarId>,
    groups_in: HashMap<VarId, HashSet<usize>>,
}

impl Places {
    fn new(groups: &[Vec<VarId>]) -> Self {
        let mut parent = HashMap::new();
        let mut groups_in = HashMap::new();
        for (g, members) in groups.iter().enumerate() {
            for v in members {
                parent.insert(*v, *v);
                groups_in.insert(*v, HashSet::from([g]));
            }
        }
        Places { parent, groups_in }
    }

    fn find(&mut self, v: VarId) -> VarId {
        let mut root = v;
        while self.parent[&root] != root {
            root = self.parent[&root];
        }
        let mut c = v;
        while self.parent[&c] != root {
            let next = self.parent[&c];
            self.parent.insert(c, root);
            c = next;
        }
        root
    }

    fn merge(&mut self, a: VarId, b: VarId) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb || !self.groups_in[&ra].is_disjoint(&self.groups_in[&rb]) {
            return;
        }
        let moved = self.groups_in.remove(&ra).unwrap_or_default();
        self.groups_in.entry(rb).or_default().extend(moved);
        self.parent.insert(ra, rb);
    }

    /// The classes of two or more variables, members in group order, classes
    /// in the order of their first member within the first group.
    fn units(mut self, groups: &[Vec<VarId>]) -> Vec<Vec<VarId>> {
        let mut by_root: HashMap<VarId, Vec<VarId>> = HashMap::new();
        let mut roots = Vec::new();
        for v in groups.iter().flatten() {
            let r = self.find(*v);
            let class = by_root.entry(r).or_default();
            if class.is_empty() {
                roots.push(r);
            }
            class.push(*v);
        }
        roots.into_iter().filter_map(|r| by_root.remove(&r)).filter(|c| c.len() >= 2).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Spec {
        mend_logic::parse_str("t", text, mend_logic::Format::StructuredSlugsPlus).unwrap()
    }

    fn names(spec: &Spec, units: &[Vec<VarId>]) -> Vec<Vec<String>> {
        units.iter().map(|u| u.iter().map(|v| spec.vars.name(*v).to_string()).collect()).collect()
    }

    const TWO_OBJECTS: &str = "[INPUT]\nr_a\nr_b\nr_c\no_a\no_b\no_c\n[OUTPUT]\ngo\n[ENV_TRANS_HARD]\n\
        !(r_a & r_b)\n!(r_a & r_c)\n!(r_b & r_c)\n(r_a | r_b | r_c)\n\
        !(o_a & o_b)\n!(o_a & o_c)\n!(o_b & o_c)\n(o_a | o_b | o_c)\n\
        [SYS_TRANS_HARD]\n!(r_a & o_a)\n!(r_a' & o_a')\n!(r_c & o_c)\n";

    #[test]
    fn places_pair_the_groups_members_that_one_formula_relates() {
        let s = spec(TWO_OBJECTS);
        assert_eq!(exactly_one_groups(&s).len(), 2);
        assert_eq!(names(&s, &places(&s, &exactly_one_groups(&s))), [["r_a", "o_a"], ["r_c", "o_c"]]);
        // Three places an object: the objects' own blocks order as well.
        assert!(place_units(&s).is_empty());
    }

    #[test]
    fn a_disjunction_without_all_exclusions_is_no_group() {
        let s = spec(&TWO_OBJECTS.replace("!(o_b & o_c)\n", ""));
        assert_eq!(exactly_one_groups(&s).len(), 1);
        assert!(places(&s, &exactly_one_groups(&s)).is_empty());
    }

    /// The exclusions of an 8-place group in the divide-and-conquer form:
    /// each line excludes every member on its left from every member on
    /// its right.
    fn compact_exclusions(members: &[String], out: &mut String) {
        if members.len() < 2 {
            return;
        }
        let (l, r) = members.split_at(members.len() / 2);
        *out += &format!("!(({}) & ({}))\n", l.join(" | "), r.join(" | "));
        compact_exclusions(l, out);
        compact_exclusions(r, out);
    }

    fn eight_places(drop_line: Option<usize>) -> Spec {
        let names: Vec<String> = (0..8).map(|i| format!("r_{i}")).collect();
        let primed: Vec<String> = names.iter().map(|n| format!("{n}'")).collect();
        let mut t = format!("[INPUT]\n{}\n[OUTPUT]\ngo\n[ENV_INIT]\nr_0\n", names.join("\n"));
        for n in &names[1..] {
            t += &format!("!{n}\n");
        }
        t += &format!("[ENV_TRANS]\n({})\n({})\n", names.join(" | "), primed.join(" | "));
        let mut lines = String::new();
        compact_exclusions(&names, &mut lines);
        compact_exclusions(&primed, &mut lines);
        let kept: Vec<&str> =
            lines.lines().enumerate().filter(|(i, _)| Some(*i) != drop_line).map(|(_, l)| l).collect();
        t += &kept.join("\n");
        spec(&format!("{t}\n"))
    }

    #[test]
    fn groups_are_found_from_divide_and_conquer_exclusions() {
        let s = eight_places(None);
        assert_eq!(exactly_one_groups(&s).len(), 1);
        assert_eq!(binary_groups(&s, MIN_PLACES).len(), 1);
        // `!((r_0 | r_1) & (r_2 | r_3))` gone: r_0 and r_2 may hold together.
        let s = eight_places(Some(1));
        assert!(exactly_one_groups(&s).is_empty());
        // The primed top line gone: the environment may break the group.
        let s = eight_places(Some(7));
        assert_eq!(exactly_one_groups(&s).len(), 1);
        assert!(binary_groups(&s, MIN_PLACES).is_empty());
    }

    #[test]
    fn a_group_must_start_exactly_one_hot_to_be_binary() {
        let open = eight_places(None);
        let text = mend_logic::print(&open, mend_logic::Format::StructuredSlugsPlus).unwrap().replace("\n!r_3\n", "\n");
        let s = spec(&text);
        assert_eq!(exactly_one_groups(&s).len(), 1);
        assert!(binary_groups(&s, MIN_PLACES).is_empty(), "r_0 and r_3 may start together");
    }

    #[test]
    fn a_place_never_holds_two_members_of_one_group() {
        // o_a is related to r_a and to r_b: it joins r_a's place only.
        let s = spec(&format!("{TWO_OBJECTS}!(r_b & o_a)\n"));
        assert_eq!(names(&s, &places(&s, &exactly_one_groups(&s))), [["r_a", "o_a"], ["r_c", "o_c"]]);
    }
}
