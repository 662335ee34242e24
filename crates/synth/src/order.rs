//! Static variable ordering. The order decides BDD sizes (15-500x on Slugs'
//! own benchmarks), while mend's answers never depend on it: strategies are
//! read off in declaration order whatever the levels are.
//!
//! The heuristic is FORCE (Aloul, Markov, Sakallah 2003) over "units": a
//! Boolean variable, a cluster of integer variables compared with each
//! other, whose bits are interleaved most significant first, or the
//! propositions of one place of several one-hot location groups (one per
//! object, `crate::one_hot`). A variable's x, x' and x'' always stay
//! adjacent.

use mend_logic::{Formula, IntExpr, IntId, Node, Section, Spec, VarId, VarKind};
use std::collections::HashMap;

/// How to order BDD variables.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum OrderChoice {
    /// Declaration order.
    Declared,
    /// The FORCE heuristic (default).
    #[default]
    Heuristic,
    /// Given names, top first (every Boolean variable exactly once).
    Explicit(Vec<String>),
}

/// Why an explicit variable order cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OrderError {
    /// A name that is no Boolean variable of the spec.
    #[error("order file line {line}: unknown variable `{name}`")]
    Unknown {
        /// The line (1-based) it is on.
        line: usize,
        /// The name.
        name: String,
    },
    /// A variable named twice.
    #[error("order file line {line}: variable `{name}` appears twice")]
    Twice {
        /// The line (1-based) of the second mention.
        line: usize,
        /// The name.
        name: String,
    },
    /// Variables the order leaves out.
    #[error("order file misses {count} variable(s), e.g. `{example}`: every variable must appear once")]
    Missing {
        /// How many.
        count: usize,
        /// One of them.
        example: String,
    },
}

/// Parses an order file: one unprimed variable name per line (`#` comments
/// and blank lines ignored).
pub fn parse_order_file(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .map(|(i, l)| (i, l.to_string()))
        .collect()
}

/// The variables in the order Slugs allocates them (the declaration
/// order: [`OrderChoice::Declared`], and the numbering of
/// [`crate::Encoding::order`]).
pub fn slugs_order(spec: &Spec) -> Vec<VarId> {
    let mut ids: Vec<(VarId, VarKind)> = spec.vars.bools().map(|(id, v)| (id, v.kind)).collect();
    if spec.format != mend_logic::Format::Slugsin {
        ids.sort_by_key(|(_, k)| *k);
    }
    ids.into_iter().map(|(id, _)| id).collect()
}

/// The variables, top level first.
pub fn variable_order(spec: &Spec, choice: &OrderChoice) -> Result<Vec<VarId>, OrderError> {
    match choice {
        OrderChoice::Declared => Ok(slugs_order(spec)),
        OrderChoice::Heuristic => Ok(force_order(spec)),
        OrderChoice::Explicit(names) => {
            let mut out = Vec::new();
            let mut seen = std::collections::HashSet::new();
            for (i, name) in names.iter().enumerate() {
                let id = match spec.vars.lookup(name) {
                    Some(mend_logic::Symbol::Bool(id)) => id,
                    _ => return Err(OrderError::Unknown { line: i + 1, name: name.clone() }),
                };
                if !seen.insert(id) {
                    return Err(OrderError::Twice { line: i + 1, name: name.clone() });
                }
                out.push(id);
            }
            let missing: Vec<VarId> = spec.vars.bools().map(|(id, _)| id).filter(|id| !seen.contains(id)).collect();
            if let Some(first) = missing.first() {
                return Err(OrderError::Missing { count: missing.len(), example: spec.vars.name(*first).to_string() });
            }
            Ok(out)
        }
    }
}

fn int_vars_of(e: &IntExpr, out: &mut Vec<IntId>) {
    e.visit_vars(&mut |i, _| out.push(i));
}

/// Union-find over integer variables compared with each other.
fn int_clusters(spec: &Spec) -> Vec<Vec<IntId>> {
    let n = spec.vars.num_ints();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        let mut c = x;
        while p[c] != r {
            let next = p[c];
            p[c] = r;
            c = next;
        }
        r
    }
    for s in Section::ALL {
        for f in spec.formulas(s) {
            f.formula.visit_dag(|n| {
                if let Node::Cmp(_, a, b) = n.node() {
                    let mut ints = Vec::new();
                    int_vars_of(a, &mut ints);
                    int_vars_of(b, &mut ints);
                    ints.sort();
                    ints.dedup();
                    // Interleaving pays off for two integers compared with each
                    // other (x = y, x' <= y + 1); a long sum of many integers
                    // is better served by keeping each integer's bits together.
                    if ints.len() != 2 {
                        return;
                    }
                    for w in ints.windows(2) {
                        let (x, y) = (find(&mut parent, w[0].0 as usize), find(&mut parent, w[1].0 as usize));
                        parent[x] = y;
                    }
                }
            });
        }
    }
    // slugsin has no comparisons left, only their bit circuits: there, a
    // largest sub-formula over the bits of exactly two integers is a
    // comparison of those two.
    if !has_comparisons(spec) {
        let mut counts = HashMap::new();
        for s in Section::SLUGS {
            for f in spec.slugs_view(s) {
                int_pairs_in_circuit(&f.formula, spec, &mut counts);
            }
        }
        let mut pairs: Vec<((IntId, IntId), usize)> = counts.into_iter().collect();
        pairs.sort();
        // One gate could be a coincidence; a circuit has one per bit.
        for ((a, b), n) in pairs {
            if n >= 2 {
                let (x, y) = (find(&mut parent, a.0 as usize), find(&mut parent, b.0 as usize));
                parent[x] = y;
            }
        }
    }
    let mut groups: HashMap<usize, Vec<IntId>> = HashMap::new();
    for i in 0..n {
        let r = find(&mut parent, i);
        groups.entry(r).or_default().push(IntId(i as u32));
    }
    let mut out: Vec<Vec<IntId>> = groups.into_values().collect();
    out.sort();
    out
}

fn has_comparisons(spec: &Spec) -> bool {
    Section::SLUGS.iter().any(|s| spec.slugs_view(*s).iter().any(|f| f.formula.has_int()))
}

/// Pairs of integers whose bits meet in a gate of an adder or comparator:
/// a binary node whose two operands each read a single bit, of two
/// different integers (`x_i ^ y_i`, `!x_i & y_i`). Counted per pair.
fn int_pairs_in_circuit(f: &Formula, spec: &Spec, counts: &mut HashMap<(IntId, IntId), usize>) {
    let single_bit = |g: &Formula| -> Option<IntId> {
        let mut g = g;
        while let Node::Not(inner) = g.node() {
            g = inner;
        }
        match g.node() {
            Node::Var(l) => spec.vars.bool_var(l.var).int_bit.map(|(i, _)| i),
            _ => None,
        }
    };
    f.visit_dag(|n| {
        if let Node::Bin(_, a, b) = n.node() {
            if let (Some(x), Some(y)) = (single_bit(a), single_bit(b)) {
                if x != y {
                    *counts.entry((x.min(y), x.max(y))).or_default() += 1;
                }
            }
        }
    });
}

fn support(f: &Formula, spec: &Spec) -> Vec<VarId> {
    let mut v: Vec<VarId> = f.lits(&spec.vars).into_iter().map(|l| l.var).collect();
    v.sort();
    v.dedup();
    v
}

/// FORCE: repeatedly move every unit to the mean centre of gravity of the
/// formulas it occurs in, keeping the order with the smallest total span.
pub fn force_order(spec: &Spec) -> Vec<VarId> {
    let (units, edges, forced) = force_stage(spec);
    let sizes: Vec<usize> = units.iter().map(Vec::len).collect();
    bridges_between(selectors_first(forced, &edges), &edges, &sizes).iter().flat_map(|u| units[*u].clone()).collect()
}

/// FORCE's units, its hyperedges and its placement of the units, before
/// the selector and bridge rules.
fn force_stage(spec: &Spec) -> (Vec<Vec<VarId>>, Vec<Vec<usize>>, Vec<usize>) {
    let declared = slugs_order(spec);
    let (units, unit_of) = units(spec, &declared);
    let placement = declared_placement(&units, &unit_of, &declared);
    let edges = unit_edges(spec, &unit_of);
    let forced = if edges.is_empty() || units.len() < 3 { placement } else { force_placement(placement, &edges) };
    (units, edges, forced)
}

/// `placement` with the bridges of its first bridged pair moved between
/// the two. Units A and B next to each other are bridged by the units
/// smaller than both (in variables) whose every constraint with other
/// units reads A, B and otherwise only such units: moving_obstacle's
/// `obsmove` and `glitches` counter, read only together with the
/// obstacle's x and y (`(obsmove | obsx = obsx') & (obsmove | obsy =
/// obsy') | glitches' > glitches`). FORCE keeps A and B together, as
/// their own small constraints ask; with the bridges between them the
/// winning region's BDD is the smaller (moving_obstacle 64x64: 5.5 s ->
/// 3.0 s, 96x96: 49 s -> 39 s). A unit that also meets a third unit is no
/// bridge (factory_assembly's parts, whose constraints read the arms, the
/// operations and the neighbouring part: moved between the arms and the
/// operations, 7x5_2_10errors took three times as long).
fn bridges_between(placement: Vec<usize>, edges: &[Vec<usize>], sizes: &[usize]) -> Vec<usize> {
    let mut placement = placement;
    for i in 0..placement.len().saturating_sub(1) {
        let (a, b) = (placement[i], placement[i + 1]);
        let mut bridges: Vec<usize> = placement
            .iter()
            .copied()
            .filter(|&u| u != a && u != b && sizes[u] < sizes[a].min(sizes[b]))
            .filter(|&u| {
                let mut own = edges.iter().filter(|e| e.contains(&u)).peekable();
                own.peek().is_some() && own.all(|e| e.contains(&a) && e.contains(&b))
            })
            .collect();
        // Drop the candidates that meet a unit outside the pair and the
        // candidates, until none does.
        loop {
            let before = bridges.len();
            let inside = |v: &usize| *v == a || *v == b || bridges.contains(v);
            let keep: Vec<usize> = bridges
                .iter()
                .copied()
                .filter(|&u| edges.iter().filter(|e| e.contains(&u)).all(|e| e.iter().all(inside)))
                .collect();
            bridges = keep;
            if bridges.len() == before {
                break;
            }
        }
        if !bridges.is_empty() {
            placement.retain(|u| !bridges.contains(u));
            let at = placement.iter().position(|u| *u == b).unwrap_or(placement.len());
            placement.splice(at..at, bridges);
            return placement;
        }
    }
    placement
}

/// Largest edge (in units) that counts towards a selector's partners.
const SELECTOR_EDGE_UNITS: usize = 3;

/// Fewest partners a selector has.
const SELECTOR_PARTNERS: usize = 4;

/// `placement` with its selectors moved to the top (in their order there).
/// A selector is a unit that small constraints tie to many different
/// units, at least [`SELECTOR_PARTNERS`] and half of all the others: the
/// index choosing which of several parts a constraint is about
/// (Cinderella's `e`, the bucket emptied: `e = i -> y_i' = x_i'` for every
/// bucket i). FORCE puts such a unit in the middle of its partners, where
/// every function below it is a product of the cases above and below;
/// at the top it splits the function into its cases instead
/// (cinderella_stepmother n6c1_14: 3.4 s -> 0.5 s, n6c1_29 over a minute
/// -> 4.6 s).
fn selectors_first(placement: Vec<usize>, edges: &[Vec<usize>]) -> Vec<usize> {
    let units = placement.len();
    if units < 3 {
        return placement;
    }
    let mut partners: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); units];
    for e in edges.iter().filter(|e| e.len() <= SELECTOR_EDGE_UNITS) {
        for u in e {
            partners[*u].extend(e.iter().filter(|v| *v != u));
        }
    }
    let wanted = SELECTOR_PARTNERS.max((units - 1).div_ceil(2));
    let is_selector = |u: &usize| partners[*u].len() >= wanted;
    let (mut top, rest): (Vec<usize>, Vec<usize>) = placement.into_iter().partition(is_selector);
    top.extend(rest);
    top
}

/// FORCE's units: one per integer cluster (its integers' bits interleaved,
/// most significant first), then one per remaining Boolean variable; and
/// each variable's unit.
fn units(spec: &Spec, declared: &[VarId]) -> (Vec<Vec<VarId>>, HashMap<VarId, usize>) {
    let mut unit_of: HashMap<VarId, usize> = HashMap::new();
    let mut units: Vec<Vec<VarId>> = Vec::new();
    for cluster in int_clusters(spec) {
        let bits: Vec<&Vec<VarId>> = cluster.iter().map(|i| &spec.vars.int_var(*i).bits).collect();
        let width = bits.iter().map(|b| b.len()).max().unwrap_or(0);
        let mut unit = Vec::new();
        for level in (0..width).rev() {
            for b in &bits {
                if let Some(v) = b.get(level) {
                    unit.push(*v);
                }
            }
        }
        if unit.is_empty() {
            continue;
        }
        for v in &unit {
            unit_of.insert(*v, units.len());
        }
        units.push(unit);
    }
    // One unit per place of the one-hot location groups: see crate::one_hot.
    for unit in crate::one_hot::place_units(spec) {
        if unit.iter().any(|v| unit_of.contains_key(v)) {
            continue;
        }
        for v in &unit {
            unit_of.insert(*v, units.len());
        }
        units.push(unit);
    }
    for v in declared {
        if !unit_of.contains_key(v) {
            unit_of.insert(*v, units.len());
            units.push(vec![*v]);
        }
    }
    (units, unit_of)
}

/// The units in the order of their first declared variable.
fn declared_placement(units: &[Vec<VarId>], unit_of: &HashMap<VarId, usize>, declared: &[VarId]) -> Vec<usize> {
    let mut first_decl: HashMap<usize, usize> = HashMap::new();
    for (i, v) in declared.iter().enumerate() {
        first_decl.entry(unit_of[v]).or_insert(i);
    }
    let mut placement: Vec<usize> = (0..units.len()).collect();
    placement.sort_by_key(|u| first_decl.get(u).copied().unwrap_or(usize::MAX));
    placement
}

/// FORCE's hyperedges: the units each formula of the solver's sections
/// reads, where there are two or more. Only what the solver builds BDDs
/// of: repair metadata must not pull the order around.
fn unit_edges(spec: &Spec, unit_of: &HashMap<VarId, usize>) -> Vec<Vec<usize>> {
    let mut edges: Vec<Vec<usize>> = Vec::new();
    for s in Section::SLUGS {
        for f in spec.slugs_view(s) {
            let mut e: Vec<usize> = support(&f.formula, spec).iter().map(|v| unit_of[v]).collect();
            e.sort();
            e.dedup();
            if e.len() >= 2 {
                edges.push(e);
            }
        }
    }
    edges
}

/// What an edge's span is divided by, and its weight the inverse: small
/// constraints (mutual exclusions, frame axioms) decide BDD sizes far more
/// than big ones that span everything anyway.
fn edge_scale(e: &[usize]) -> f64 {
    ((e.len() - 1) * (e.len() - 1)) as f64
}

/// The weighted span of every edge under positions `pos` (what FORCE
/// lowers).
fn total_span(edges: &[Vec<usize>], pos: &[f64]) -> f64 {
    edges
        .iter()
        .map(|e| {
            let (lo, hi) = e.iter().fold((f64::MAX, f64::MIN), |(lo, hi), u| (lo.min(pos[*u]), hi.max(pos[*u])));
            (hi - lo) / edge_scale(e)
        })
        .sum()
}

/// Each unit's position in `placement`.
fn positions(placement: &[usize]) -> Vec<f64> {
    let mut pos = vec![0.0; placement.len()];
    for (i, u) in placement.iter().enumerate() {
        pos[*u] = i as f64;
    }
    pos
}

/// FORCE's iterations from `placement`: every unit moves to the weighted
/// centre of gravity of its edges, until nothing moves (at most 100
/// rounds); the placement of least span seen wins.
fn force_placement(placement: Vec<usize>, edges: &[Vec<usize>]) -> Vec<usize> {
    let units = placement.len();
    let mut best = placement.clone();
    let mut best_span = total_span(edges, &positions(&best));
    let mut current = placement;
    for _ in 0..100 {
        let pos = positions(&current);
        let mut sum = vec![0.0; units];
        let mut weight = vec![0.0f64; units];
        for e in edges {
            let cog = e.iter().map(|u| pos[*u]).sum::<f64>() / e.len() as f64;
            let w = 1.0 / edge_scale(e);
            for u in e {
                sum[*u] += w * cog;
                weight[*u] += w;
            }
        }
        let target: Vec<f64> = (0..units).map(|u| if weight[u] == 0.0 { pos[u] } else { sum[u] / weight[u] }).collect();
        let mut next: Vec<usize> = (0..units).collect();
        // Ties keep the current relative order, so the result is deterministic.
        next.sort_by(|a, b| target[*a].total_cmp(&target[*b]).then(pos[*a].total_cmp(&pos[*b])));
        let s = total_span(edges, &positions(&next));
        if next == current {
            break;
        }
        if s < best_span {
            best_span = s;
            best = next.clone();
        }
        current = next;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Spec {
        mend_logic::parse_str("t.structuredslugs", text, mend_logic::Format::StructuredSlugs).unwrap()
    }

    /// A structured spec: `inputs` and `outputs` declared one per line,
    /// then `[SYS_TRANS]` with `trans`.
    fn spec_of(inputs: &[String], outputs: &[String], trans: &[String]) -> Spec {
        let text = format!(
            "[INPUT]\n{}\n[OUTPUT]\n{}\n[SYS_TRANS]\n{}\n",
            inputs.join("\n"),
            outputs.join("\n"),
            trans.join("\n")
        );
        spec(&text)
    }

    fn names(spec: &Spec) -> Vec<String> {
        force_order(spec).iter().map(|v| spec.vars.name(*v).to_string()).collect()
    }

    /// Cinderella in small: `e` picks the bucket emptied, every bucket's
    /// constraints read it, and it goes to the top.
    #[test]
    fn a_selector_goes_first() {
        let inputs: Vec<String> = (0..5).map(|i| format!("x{i}:0...3")).collect();
        let mut outputs: Vec<String> = (0..5).map(|i| format!("y{i}:0...7")).collect();
        outputs.push("e:0...4".into());
        let trans: Vec<String> =
            (0..5).map(|i| format!("e != {i} -> y{i}' = y{i} + x{i}'\ne = {i} -> y{i}' = x{i}'")).collect();
        let s = spec_of(&inputs, &outputs, &trans);
        let order = names(&s);
        let e_bits: Vec<&String> = order.iter().take_while(|n| n.starts_with("e@")).collect();
        assert_eq!(e_bits.len(), 3, "e's bits first: {order:?}");
    }

    /// A chain of pairwise constraints has no selector: no unit meets half
    /// of the others in small constraints, and FORCE's order stands.
    #[test]
    fn a_chain_has_no_selector() {
        let inputs: Vec<String> = (0..8).map(|i| format!("a{i}")).collect();
        let mut trans: Vec<String> = (0..7).map(|i| format!("a{i} -> a{}'", i + 1)).collect();
        trans.push("b' -> a0".into());
        let s = spec_of(&inputs, &["b".into()], &trans);
        let (_, edges, forced) = force_stage(&s);
        assert_eq!(selectors_first(forced.clone(), &edges), forced);
    }

    fn corpus(name: &str) -> Spec {
        let path = mend_test_support::data("benchmarks/slugs-generators").join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        mend_logic::parse_str(name, &text, mend_logic::Format::StructuredSlugs).unwrap()
    }

    /// moving_obstacle: `obsmove` and `glitches` go between the obstacle's
    /// x unit and its y unit.
    #[test]
    fn bridges_go_between_the_units_they_bridge() {
        let order = names(&corpus("moving_obstacle_8x8_1glitches.structuredslugs"));
        let at = |prefix: &str| order.iter().position(|n| n.starts_with(prefix)).unwrap();
        let (x_last, y_first) = (order.iter().rposition(|n| n.starts_with("movx")).unwrap(), at("obsy"));
        assert!(x_last < at("obsmove") && at("obsmove") < y_first, "{order:?}");
        assert!(x_last < at("glitches") && at("glitches") < y_first, "{order:?}");
    }

    /// factory_assembly's parts read the arms and the operations but also
    /// their neighbours: no bridges, FORCE's order with selectors stands.
    #[test]
    fn units_that_meet_a_third_are_no_bridges() {
        let s = corpus("factory_assembly_5x3_1_0errors.structuredslugs");
        let (units, edges, forced) = force_stage(&s);
        let sizes: Vec<usize> = units.iter().map(Vec::len).collect();
        let placed = selectors_first(forced, &edges);
        assert_eq!(bridges_between(placed.clone(), &edges, &sizes), placed);
    }
}
