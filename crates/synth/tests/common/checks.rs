//! Independent checks of strategy properties for the checker's tests,
//! written with mend-logic's tree-walking `eval`, not the checker's code.

use mend_logic::{Assignment, Formula, Section, Spec};
use mend_synth::Strategy;

/// The witness is a cycle of the strategy on which no edge satisfies system
/// goal `goal` and every environment goal is met by some edge (evaluated
/// here with mend-logic's tree-walking `eval`, not the checker's code).
pub fn check_witness(spec: &Spec, s: &Strategy, cycle: &[usize], goal: usize) {
    assert!(!cycle.is_empty());
    let env: Vec<Formula> = spec.formulas(Section::EnvLiveness).map(|f| f.formula.clone()).collect();
    let env = if env.is_empty() { vec![Formula::tt()] } else { env };
    let sys: Vec<Formula> = spec.formulas(Section::SysLiveness).map(|f| f.formula.clone()).collect();
    let sys = if sys.is_empty() { Formula::tt() } else { sys[goal].clone() };
    let mut met = vec![false; env.len()];
    for k in 0..cycle.len() {
        let (u, v) = (cycle[k], cycle[(k + 1) % cycle.len()]);
        assert!(s.nodes[u].trans.contains(&v), "{u} -> {v} is not an edge");
        let mut a = Assignment::new(spec.vars.len());
        for (p, name) in s.variables.iter().enumerate() {
            let Some(mend_logic::Symbol::Bool(id)) = spec.vars.lookup(name) else { panic!("{name}") };
            a.set_var(id, 0, s.nodes[u].state[p]);
            a.set_var(id, 1, s.nodes[v].state[p]);
        }
        assert!(!mend_logic::eval::eval(&sys, &spec.vars, &a), "edge {u} -> {v} satisfies the goal");
        for (i, f) in env.iter().enumerate() {
            met[i] |= mend_logic::eval::eval(f, &spec.vars, &a);
        }
    }
    assert!(met.iter().all(|&m| m), "the cycle misses an environment goal");
}

/// With environment liveness TRUE, a strategy wins iff for each system goal
/// the part reachable from node 0 without that goal's edges is acyclic:
/// checked here by Kahn's algorithm (not the checker's SCCs).
pub fn no_goal_free_cycle(spec: &Spec, s: &Strategy) -> bool {
    let n = s.nodes.len();
    let mut reach = vec![false; n];
    let mut todo = vec![0];
    reach[0] = true;
    while let Some(u) = todo.pop() {
        for &v in &s.nodes[u].trans {
            if !reach[v] {
                reach[v] = true;
                todo.push(v);
            }
        }
    }
    let ids: Vec<mend_logic::VarId> = s
        .variables
        .iter()
        .map(|name| match spec.vars.lookup(name) {
            Some(mend_logic::Symbol::Bool(id)) => id,
            _ => panic!("{name}"),
        })
        .collect();
    spec.formulas(Section::SysLiveness).all(|goal| {
        let kept = |u: usize, v: usize| {
            let mut a = Assignment::new(spec.vars.len());
            for (p, &id) in ids.iter().enumerate() {
                a.set_var(id, 0, s.nodes[u].state[p]);
                a.set_var(id, 1, s.nodes[v].state[p]);
            }
            !mend_logic::eval::eval(&goal.formula, &spec.vars, &a)
        };
        let mut indegree = vec![0; n];
        for u in (0..n).filter(|&u| reach[u]) {
            for &v in &s.nodes[u].trans {
                if kept(u, v) {
                    indegree[v] += 1;
                }
            }
        }
        let mut ready: Vec<usize> = (0..n).filter(|&u| reach[u] && indegree[u] == 0).collect();
        let mut removed = 0;
        while let Some(u) = ready.pop() {
            removed += 1;
            for &v in &s.nodes[u].trans {
                if kept(u, v) {
                    indegree[v] -= 1;
                    if indegree[v] == 0 {
                        ready.push(v);
                    }
                }
            }
        }
        removed == reach.iter().filter(|&&r| r).count()
    })
}
