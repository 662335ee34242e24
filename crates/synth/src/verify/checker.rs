//! The checker proper: edges, successors, initial cover and liveness of
//! one explicit strategy against one spec.

use super::*;
use crate::encode::{Encoding, COPIES};
use crate::order::OrderChoice;
use crate::strategy::{Strategy, StrategyNode};
use crate::{Semantics, SynthError};
use mend_bdd::{BddManager, BddOptions};
use mend_logic::{Assignment, Compiled, Lit, Section, Spec, VarId, VarKind};
use std::collections::{HashMap, HashSet, VecDeque};
use std::time::Duration;

pub(super) struct Checker<'a, M: BddManager> {
    spec: &'a Spec,
    s: &'a Strategy,
    /// Spec variable of each strategy variable.
    perm: Vec<VarId>,
    /// Strategy positions of the inputs.
    inputs: Vec<usize>,
    enc: Encoding<M>,
    /// CSR edges: node u's successors are `succ[start[u]..start[u + 1]]`.
    start: Vec<usize>,
    succ: Vec<usize>,
}

impl<'a, M: BddManager> Checker<'a, M> {
    pub(super) fn new(spec: &'a Spec, s: &'a Strategy, bdd: &BddOptions) -> Result<Self, VerifyError> {
        let enc = Encoding::new(spec, bdd, &OrderChoice::default())?;
        Self::with_encoding(spec, s, enc)
    }

    /// On an encoding of `spec` made earlier (the variable order does not
    /// matter: the checker reads BDD variables through the encoding).
    pub(super) fn with_encoding(spec: &'a Spec, s: &'a Strategy, enc: Encoding<M>) -> Result<Self, VerifyError> {
        let mut perm = Vec::with_capacity(s.variables.len());
        let mut seen = HashSet::new();
        for name in &s.variables {
            if !seen.insert(name.as_str()) {
                return Err(VerifyError::DuplicateVariable { name: name.clone() });
            }
            match spec.vars.lookup(name) {
                Some(mend_logic::Symbol::Bool(id)) => perm.push(id),
                _ => return Err(VerifyError::UnknownVariable { name: name.clone() }),
            }
        }
        if let Some((_, v)) = spec.vars.bools().find(|(_, v)| !seen.contains(v.name.as_str())) {
            return Err(VerifyError::MissingVariable { name: v.name.clone() });
        }
        let inputs = (0..perm.len()).filter(|&p| spec.vars.kind(perm[p]) == VarKind::Input).collect();
        let n = s.nodes.len();
        let mut start = Vec::with_capacity(n + 1);
        let mut succ = Vec::new();
        for (u, node) in s.nodes.iter().enumerate() {
            if node.state.len() != perm.len() {
                return Err(VerifyError::Malformed {
                    node: u,
                    what: format!("state has {} values for {} variables", node.state.len(), perm.len()),
                });
            }
            if let Some(t) = node.trans.iter().find(|&&t| t >= n) {
                return Err(VerifyError::Malformed {
                    node: u,
                    what: format!("successor {t} does not exist (the strategy has {n} nodes)"),
                });
            }
            start.push(succ.len());
            succ.extend_from_slice(&node.trans);
        }
        start.push(succ.len());
        Ok(Checker { spec, s, perm, inputs, enc, start, succ })
    }

    fn node(&self, u: usize) -> &StrategyNode {
        &self.s.nodes[u]
    }

    fn valuation(&self, state: &[bool]) -> Valuation {
        Valuation(self.s.variables.iter().cloned().zip(state.iter().copied()).collect())
    }

    fn input_valuation(&self, values: impl IntoIterator<Item = bool>) -> Valuation {
        Valuation(self.inputs.iter().map(|&p| self.s.variables[p].clone()).zip(values).collect())
    }

    fn load(&self, a: &mut Assignment, state: &[bool], primes: u8) {
        for (p, &v) in state.iter().enumerate() {
            a.set_var(self.perm[p], primes, v);
        }
    }

    fn bdd_var(&self, p: usize, primes: u8) -> u32 {
        self.enc.bdd_var(Lit { var: self.perm[p], primes })
    }

    fn edges(&self, u: usize) -> std::ops::Range<usize> {
        self.start[u]..self.start[u + 1]
    }

    pub(super) fn run(&self, opts: &VerifyOptions) -> Result<VerifyReport, VerifyError> {
        let spec = self.spec;
        let n = self.s.nodes.len();
        let mut a = Assignment::new(spec.vars.len());

        // 1. Initial nodes.
        let env_init = Conditions::new(spec, Section::EnvInit);
        let sys_init = Conditions::new(spec, Section::SysInit);
        let mut initial = Vec::new();
        match opts.initial {
            InitialNodes::Inferred => {
                for u in 0..n {
                    self.load(&mut a, &self.node(u).state, 0);
                    if self.node(u).rank == 0
                        && env_init.violated(spec, &a).is_none()
                        && sys_init.violated(spec, &a).is_none()
                    {
                        initial.push(u);
                    }
                }
            }
            InitialNodes::Prefix(k) => {
                if k > n {
                    return Err(VerifyError::InitialCount { asked: k, nodes: n });
                }
                for u in 0..k {
                    self.load(&mut a, &self.node(u).state, 0);
                    for c in [&env_init, &sys_init] {
                        if let Some(place) = c.violated(spec, &a) {
                            let place = place.unwrap_or(Place { section: Section::EnvInit, index: 0, line: None });
                            return Err(VerifyError::InitialViolates {
                                node: u,
                                place,
                                state: self.valuation(&self.node(u).state),
                            });
                        }
                    }
                    initial.push(u);
                }
            }
        }
        self.check_coverage(&initial, opts.semantics)?;

        // 2 and 3, node by node.
        let env_trans = Conditions::new(spec, Section::EnvTrans);
        let sys_trans = Conditions::new(spec, Section::SysTrans);
        let mut admissible_cache: HashMap<&[bool], f64> = HashMap::new();
        let mut dead_ends = 0;
        for u in 0..n {
            let node = self.node(u);
            self.load(&mut a, &node.state, 0);
            let mut by_input: HashMap<Vec<bool>, usize> = HashMap::new();
            for &v in &node.trans {
                let target = &self.node(v).state;
                self.load(&mut a, target, 1);
                if let Some(place) = env_trans.violated(spec, &a) {
                    return Err(VerifyError::InputNotAdmissible {
                        node: u,
                        successor: v,
                        place,
                        from: self.valuation(&node.state),
                        to: self.valuation(target),
                    });
                }
                let input: Vec<bool> = self.inputs.iter().map(|&p| target[p]).collect();
                if let Some(&first) = by_input.get(&input) {
                    return Err(VerifyError::DuplicateInput {
                        node: u,
                        first,
                        second: v,
                        inputs: self.input_valuation(input),
                    });
                }
                by_input.insert(input, v);
            }
            let admissible = match admissible_cache.get(node.state.as_slice()) {
                Some(c) => *c,
                None => {
                    let c = self.admissible_count(&node.state)?;
                    admissible_cache.insert(&node.state, c);
                    c
                }
            };
            if admissible == 0.0 {
                dead_ends += 1;
            }
            if admissible != node.trans.len() as f64 {
                return Err(self.missing_input(u, admissible, &by_input)?);
            }
            for &v in &node.trans {
                let target = &self.node(v).state;
                self.load(&mut a, target, 1);
                if let Some(place) = sys_trans.violated(spec, &a) {
                    let place = place.unwrap_or(Place { section: Section::SysTrans, index: 0, line: None });
                    return Err(VerifyError::SysSafety {
                        node: u,
                        successor: v,
                        place,
                        from: self.valuation(&node.state),
                        to: self.valuation(target),
                    });
                }
            }
        }

        // Reachable part.
        let mut reachable = vec![false; n];
        let mut queue: VecDeque<usize> = initial.iter().copied().collect();
        for &u in &initial {
            reachable[u] = true;
        }
        while let Some(u) = queue.pop_front() {
            for &v in &self.succ[self.edges(u)] {
                if !reachable[v] {
                    reachable[v] = true;
                    queue.push_back(v);
                }
            }
        }
        if opts.cooperative {
            if let Some(u) = (0..n).find(|&u| reachable[u] && self.node(u).trans.is_empty()) {
                return Err(VerifyError::DeadEnd { node: u, state: self.valuation(&self.node(u).state) });
            }
        }

        // 4. Goals on edges.
        let env_goals = goals(spec, Section::EnvLiveness);
        let sys_goals = goals(spec, Section::SysLiveness);
        let eval_goals = |gs: &[(Compiled, Place)]| -> Vec<Vec<bool>> {
            let mut out = vec![vec![false; self.succ.len()]; gs.len()];
            let mut a = Assignment::new(spec.vars.len());
            for u in 0..n {
                self.load(&mut a, &self.node(u).state, 0);
                for e in self.edges(u) {
                    self.load(&mut a, &self.node(self.succ[e]).state, 1);
                    for (g, (c, _)) in gs.iter().enumerate() {
                        out[g][e] = c.eval(&spec.vars, &a);
                    }
                }
            }
            out
        };
        let env_sat = eval_goals(&env_goals);
        let sys_sat = eval_goals(&sys_goals);
        let mut sccs_examined = 0;
        for (j, (_, place)) in sys_goals.iter().enumerate() {
            let keep = |e: usize| !sys_sat[j][e];
            let (comp, count) = self.sccs(&reachable, &keep);
            // Components with an internal edge, and which env goals their internal edges meet.
            let mut internal = vec![false; count];
            let mut all_env = vec![true; count];
            let mut witness: Vec<Vec<usize>> = vec![Vec::new(); count];
            for u in (0..n).filter(|&u| reachable[u]) {
                for e in self.edges(u) {
                    if keep(e) && comp[self.succ[e]] == comp[u] {
                        internal[comp[u]] = true;
                    }
                }
            }
            for sat in &env_sat {
                let mut met = vec![None; count];
                for u in (0..n).filter(|&u| reachable[u]) {
                    for e in self.edges(u) {
                        if keep(e) && sat[e] && comp[self.succ[e]] == comp[u] && met[comp[u]].is_none() {
                            met[comp[u]] = Some(e);
                        }
                    }
                }
                for c in 0..count {
                    match met[c] {
                        Some(e) => witness[c].push(e),
                        None => all_env[c] = false,
                    }
                }
            }
            sccs_examined += internal.iter().filter(|&&b| b).count();
            if let Some(c) = (0..count).find(|&c| internal[c] && all_env[c]) {
                let cycle = self.witness_cycle(&comp, c, &witness[c], &keep);
                let states = cycle.iter().map(|&u| self.valuation(&self.node(u).state)).collect();
                return Err(VerifyError::LosingCycle { goal: *place, cycle, states });
            }
        }

        // Cooperative: every environment goal reachable from every reachable node.
        if opts.cooperative {
            let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
            for u in (0..n).filter(|&u| reachable[u]) {
                for &v in &self.succ[self.edges(u)] {
                    pred[v].push(u);
                }
            }
            for (i, (_, place)) in env_goals.iter().enumerate() {
                let mut can = vec![false; n];
                let mut queue = VecDeque::new();
                for u in (0..n).filter(|&u| reachable[u]) {
                    if self.edges(u).any(|e| env_sat[i][e]) {
                        can[u] = true;
                        queue.push_back(u);
                    }
                }
                while let Some(v) = queue.pop_front() {
                    for &u in &pred[v] {
                        if !can[u] {
                            can[u] = true;
                            queue.push_back(u);
                        }
                    }
                }
                if let Some(u) = (0..n).find(|&u| reachable[u] && !can[u]) {
                    return Err(VerifyError::EnvGoalUnreachable {
                        node: u,
                        goal: *place,
                        state: self.valuation(&self.node(u).state),
                    });
                }
            }
        }

        Ok(VerifyReport {
            nodes: n,
            edges: self.succ.len(),
            initial_nodes: initial.len(),
            reachable_nodes: reachable.iter().filter(|&&r| r).count(),
            dead_ends,
            env_goals: env_goals.len(),
            sys_goals: sys_goals.len(),
            sccs_examined,
            elapsed: Duration::ZERO,
        })
    }

    /// The initial nodes' states as a BDD over the unprimed variables.
    fn check_coverage(&self, initial: &[usize], semantics: Semantics) -> Result<(), VerifyError> {
        let m = &self.enc.mgr;
        let mut init = m.ff();
        for &u in initial {
            let lits: Vec<(u32, bool)> =
                self.node(u).state.iter().enumerate().map(|(p, &v)| (self.bdd_var(p, 0), v)).collect();
            init = m.or(&init, &m.cube(&lits)?)?;
        }
        match semantics {
            Semantics::Standard => {
                let covered = m.exists(&init, &self.enc.pre_out)?;
                let bad = m.and(&self.enc.init_env, &m.not(&covered)?)?;
                let vars: Vec<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 0)).collect();
                if let Some(values) = m.cube_values(&bad, &vars)? {
                    return Err(VerifyError::InputNotCovered { inputs: self.input_valuation(values) });
                }
            }
            Semantics::Robotics => {
                let both = m.and(&self.enc.init_env, &self.enc.init_sys)?;
                let bad = m.and(&both, &m.not(&init)?)?;
                let vars: Vec<u32> = (0..self.perm.len()).map(|p| self.bdd_var(p, 0)).collect();
                if let Some(values) = m.cube_values(&bad, &vars)? {
                    return Err(VerifyError::StateNotCovered { state: self.valuation(&values) });
                }
            }
        }
        Ok(())
    }

    /// ρe with the current state fixed, over the next inputs only.
    fn next_inputs(&self, state: &[bool]) -> Result<M::Bdd, VerifyError> {
        let m = &self.enc.mgr;
        let lits: Vec<(u32, bool)> = state.iter().enumerate().map(|(p, &v)| (self.bdd_var(p, 0), v)).collect();
        let fixed = m.restrict(&self.enc.safety_env, &lits)?;
        let post_in: HashSet<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 1)).collect();
        let others: Vec<u32> = (0..m.num_vars()).filter(|v| !post_in.contains(v)).collect();
        Ok(m.exists(&fixed, &m.varset(&others)?)?)
    }

    /// Number of x' with ρe(x, y, x') for the node state (x, y).
    fn admissible_count(&self, state: &[bool]) -> Result<f64, VerifyError> {
        let m = &self.enc.mgr;
        let f = self.next_inputs(state)?;
        let total = m.num_vars();
        debug_assert_eq!(total as usize, self.perm.len() * COPIES as usize);
        Ok(m.sat_count(&f, total) / 2f64.powi((total as usize - self.inputs.len()) as i32))
    }

    /// The error for a node whose successors do not cover its admissible inputs.
    fn missing_input(
        &self,
        u: usize,
        admissible: f64,
        by_input: &HashMap<Vec<bool>, usize>,
    ) -> Result<VerifyError, VerifyError> {
        let m = &self.enc.mgr;
        let node = self.node(u);
        let f = self.next_inputs(&node.state)?;
        let mut answered = m.ff();
        for (input, &v) in by_input {
            let lits: Vec<(u32, bool)> =
                self.inputs.iter().zip(input).map(|(&p, &b)| (self.bdd_var(p, 1), b)).collect();
            let cube = m.cube(&lits)?;
            if m.is_false(&m.and(&f, &cube)?) {
                // Admissible by direct evaluation, not by the BDD: report it.
                return Ok(VerifyError::InputNotAdmissible {
                    node: u,
                    successor: v,
                    place: None,
                    from: self.valuation(&node.state),
                    to: self.valuation(&self.node(v).state),
                });
            }
            answered = m.or(&answered, &cube)?;
        }
        let vars: Vec<u32> = self.inputs.iter().map(|&p| self.bdd_var(p, 1)).collect();
        let values = m.cube_values(&m.and(&f, &m.not(&answered)?)?, &vars)?.ok_or_else(|| {
            SynthError::Internal(format!(
                "node {u}: {admissible} admissible inputs counted, {} answered, but none is missing",
                node.trans.len()
            ))
        })?;
        Ok(VerifyError::MissingInput {
            node: u,
            inputs: self.input_valuation(values),
            admissible,
            successors: node.trans.len(),
            state: self.valuation(&node.state),
        })
    }

    /// Tarjan's SCCs (iterative) of the active nodes over the kept edges.
    /// Returns each node's component (usize::MAX when inactive) and the count.
    fn sccs(&self, active: &[bool], keep: &impl Fn(usize) -> bool) -> (Vec<usize>, usize) {
        let n = active.len();
        const NONE: usize = usize::MAX;
        let mut index = vec![NONE; n];
        let mut low = vec![0; n];
        let mut on_stack = vec![false; n];
        let mut comp = vec![NONE; n];
        let mut stack = Vec::new();
        let mut calls: Vec<(usize, usize)> = Vec::new();
        let mut next_index = 0;
        let mut count = 0;
        for root in (0..n).filter(|&u| active[u]) {
            if index[root] != NONE {
                continue;
            }
            calls.push((root, self.start[root]));
            index[root] = next_index;
            low[root] = next_index;
            next_index += 1;
            stack.push(root);
            on_stack[root] = true;
            while let Some(&mut (u, ref mut e)) = calls.last_mut() {
                if *e < self.start[u + 1] {
                    let edge = *e;
                    *e += 1;
                    if !keep(edge) {
                        continue;
                    }
                    let v = self.succ[edge];
                    if index[v] == NONE {
                        index[v] = next_index;
                        low[v] = next_index;
                        next_index += 1;
                        stack.push(v);
                        on_stack[v] = true;
                        calls.push((v, self.start[v]));
                    } else if on_stack[v] {
                        low[u] = low[u].min(index[v]);
                    }
                } else {
                    calls.pop();
                    if let Some(&(parent, _)) = calls.last() {
                        low[parent] = low[parent].min(low[u]);
                    }
                    if low[u] == index[u] {
                        while let Some(w) = stack.pop() {
                            on_stack[w] = false;
                            comp[w] = count;
                            if w == u {
                                break;
                            }
                        }
                        count += 1;
                    }
                }
            }
        }
        (comp, count)
    }

    /// A cycle inside component `c` over kept edges through every edge of
    /// `through` (nodes in order; the last node leads back to the first).
    fn witness_cycle(&self, comp: &[usize], c: usize, through: &[usize], keep: &impl Fn(usize) -> bool) -> Vec<usize> {
        let source = |e: usize| self.start.partition_point(|&s| s <= e) - 1;
        let first = source(through[0]);
        let mut cycle = vec![first];
        let mut at = first;
        for &e in through {
            let path = self.path(comp, c, at, source(e), keep);
            cycle.extend_from_slice(&path[1..]);
            at = self.succ[e];
            cycle.push(at);
        }
        let back = self.path(comp, c, at, first, keep);
        cycle.extend_from_slice(&back[1..]);
        cycle.pop(); // the first node again
        cycle
    }

    /// Shortest path from `from` to `to` inside component `c` (both ends included).
    fn path(&self, comp: &[usize], c: usize, from: usize, to: usize, keep: &impl Fn(usize) -> bool) -> Vec<usize> {
        let mut prev: HashMap<usize, usize> = HashMap::new();
        let mut queue = VecDeque::from([from]);
        prev.insert(from, from);
        while let Some(u) = queue.pop_front() {
            if u == to {
                break;
            }
            for e in self.edges(u) {
                let v = self.succ[e];
                if keep(e) && comp[v] == c && !prev.contains_key(&v) {
                    prev.insert(v, u);
                    queue.push_back(v);
                }
            }
        }
        let mut path = vec![to];
        let mut at = to;
        while at != from {
            at = prev[&at];
            path.push(at);
        }
        path.reverse();
        path
    }
}
