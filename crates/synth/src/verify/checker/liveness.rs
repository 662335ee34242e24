//! The checker's graph part: which nodes are reachable, which cycles lose
//! a system goal while meeting every environment goal, and (cooperative)
//! whether every environment goal stays reachable.

use super::*;

impl<M: BddManager> Checker<'_, M> {
    /// The nodes reachable from `initial`.
    pub(super) fn reachable(&self, initial: &[usize]) -> Vec<bool> {
        let mut reachable = vec![false; self.s.nodes.len()];
        let mut queue: VecDeque<usize> = initial.iter().copied().collect();
        for &u in initial {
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
        reachable
    }

    /// Cooperative: no reachable node is without successors.
    pub(super) fn check_no_reachable_dead_end(&self, reachable: &[bool]) -> Result<(), VerifyError> {
        match (0..reachable.len()).find(|&u| reachable[u] && self.node(u).trans.is_empty()) {
            Some(u) => Err(VerifyError::DeadEnd { node: u, state: self.valuation(&self.node(u).state) }),
            None => Ok(()),
        }
    }

    /// For each goal, which edges (by CSR index) satisfy it.
    pub(super) fn goal_edges(&self, goals: &[(Compiled, Place)]) -> Vec<Vec<bool>> {
        let spec = self.spec;
        let mut out = vec![vec![false; self.succ.len()]; goals.len()];
        let mut a = Assignment::new(spec.vars.len());
        for u in 0..self.s.nodes.len() {
            self.load(&mut a, &self.node(u).state, 0);
            for e in self.edges(u) {
                self.load(&mut a, &self.node(self.succ[e]).state, 1);
                for (g, (c, _)) in goals.iter().enumerate() {
                    out[g][e] = c.eval(&spec.vars, &a);
                }
            }
        }
        out
    }

    /// No reachable cycle avoids the system goal at `place` (its edges
    /// `sys_sat`) while meeting every environment goal. Returns the number
    /// of components with an internal edge examined.
    pub(super) fn check_goal_cycles(
        &self,
        reachable: &[bool],
        sys_sat: &[bool],
        env_sat: &[Vec<bool>],
        place: Place,
    ) -> Result<usize, VerifyError> {
        let n = self.s.nodes.len();
        let keep = |e: usize| !sys_sat[e];
        let (comp, count) = self.sccs(reachable, &keep);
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
        for sat in env_sat {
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
        if let Some(c) = (0..count).find(|&c| internal[c] && all_env[c]) {
            let cycle = self.witness_cycle(&comp, c, &witness[c], &keep);
            let states = cycle.iter().map(|&u| self.valuation(&self.node(u).state)).collect();
            return Err(VerifyError::LosingCycle { goal: place, cycle, states });
        }
        Ok(internal.iter().filter(|&&b| b).count())
    }

    /// Cooperative: every environment goal can be reached from every
    /// reachable node.
    pub(super) fn check_env_goals_reachable(
        &self,
        reachable: &[bool],
        env_goals: &[(Compiled, Place)],
        env_sat: &[Vec<bool>],
    ) -> Result<(), VerifyError> {
        let n = self.s.nodes.len();
        let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
        for u in (0..n).filter(|&u| reachable[u]) {
            for &v in &self.succ[self.edges(u)] {
                pred[v].push(u);
            }
        }
        for ((_, place), sat) in env_goals.iter().zip(env_sat) {
            let mut can = vec![false; n];
            let mut queue = VecDeque::new();
            for u in (0..n).filter(|&u| reachable[u]) {
                if self.edges(u).any(|e| sat[e]) {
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
        Ok(())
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
