//! Explicit strategies (Definition 1 of the paper) extracted from the stored
//! fixpoint layers exactly as Slugs does, and written in Slugs' JSON and
//! text layouts.

use crate::encode::Encoding;
use crate::fixpoint::Solution;
use crate::SynthError;
use mend_bdd::BddManager;
use std::collections::{HashMap, VecDeque};
use std::fmt::Write;

/// One strategy node: a full valuation of the unprimed variables and the
/// goal it pursues.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StrategyNode {
    /// The goal (index into [`crate::Solution::goals`]) the node pursues.
    pub rank: usize,
    /// Values in [`Strategy::variables`] order.
    pub state: Vec<bool>,
    /// Successor node numbers, one per admissible next input.
    pub trans: Vec<usize>,
}

/// An explicit strategy of the system: a Mealy machine over full states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Strategy {
    /// The unprimed variables, in declaration order.
    pub variables: Vec<String>,
    /// Nodes by number, in the order Slugs numbers them.
    pub nodes: Vec<StrategyNode>,
}

/// Extraction settings (Slugs' flags).
#[derive(Clone, Copy, Debug, Default)]
pub struct ExtractOptions {
    /// `--simpleRecovery`: initial nodes ignore the environment's initial
    /// condition and successors ignore its safety.
    pub simple_recovery: bool,
}

impl<M: BddManager> Encoding<M> {
    /// The positional strategy of each goal: the first stored layer that
    /// answers a (state, next input) wins, with all its outputs kept.
    fn goal_strategies(&self, sol: &Solution<M::Bdd>) -> Result<Vec<M::Bdd>, SynthError> {
        let m = &self.mgr;
        let mut out = Vec::with_capacity(sol.goals.len());
        for g in 0..sol.goals.len() {
            let mut covered = m.ff();
            let mut strategy = m.ff();
            for (goal, layer) in &sol.dump {
                if *goal != g {
                    continue;
                }
                let cases = m.and(&m.exists(layer, &self.post_out)?, &m.not(&covered)?)?;
                strategy = m.or(&strategy, &m.and(&cases, layer)?)?;
                covered = m.or(&covered, &cases)?;
            }
            if let Some(guard) = &sol.layer_guard {
                strategy = m.and(&strategy, guard)?;
            }
            out.push(strategy);
        }
        Ok(out)
    }

    /// Slugs' explicit strategy from the stored layers of a solved game,
    /// node for node as Slugs extracts it.
    pub fn extract_strategy(&self, sol: &Solution<M::Bdd>, opts: ExtractOptions) -> Result<Strategy, SynthError> {
        let m = &self.mgr;
        let strategies = self.goal_strategies(sol)?;
        let mut nodes: Vec<StrategyNode> = Vec::new();
        let mut cubes: Vec<M::Bdd> = Vec::new();
        let mut lookup: HashMap<(Vec<bool>, usize), usize> = HashMap::new();
        let mut todo: VecDeque<usize> = VecDeque::new();

        let mut init = m.and(&m.and(&sol.winning, &self.init_sys)?, &self.valid)?;
        if !opts.simple_recovery {
            init = m.and(&init, &self.init_env)?;
        }
        while !m.is_false(&init) {
            let cube = m.pick_min_cube(&init, &self.pre_vars)?;
            let state = self.state(&cube)?;
            init = m.and(&init, &m.not(&cube)?)?;
            lookup.insert((state.clone(), 0), nodes.len());
            todo.push_back(nodes.len());
            nodes.push(StrategyNode { rank: 0, state, trans: Vec::new() });
            cubes.push(cube);
        }

        let goals = sol.goals.len();
        while let Some(id) = todo.pop_front() {
            let rank = nodes[id].rank;
            let here = m.and(&cubes[id], &strategies[rank])?;
            let mut remaining = if opts.simple_recovery { here } else { self.env.and(m, &here)? };
            let mut trans = Vec::new();
            while !m.is_false(&remaining) {
                let step = m.pick_min_cube(&remaining, &self.post_vars)?;
                // Skip past every goal this transition satisfies.
                let mut next = rank;
                let mut first = true;
                while (next != rank || first) && !m.is_false(&m.and(&sol.goals[next], &step)?) {
                    next = (next + 1) % goals;
                    first = false;
                }
                let input = m.exists(&step, &self.post_out)?;
                remaining = m.and(&remaining, &m.not(&input)?)?;
                let target = self.swap(&m.exists(&step, &self.pre)?)?;
                let state = self.state(&target)?;
                let key = (state, next);
                let tn = match lookup.get(&key) {
                    Some(&t) => t,
                    None => {
                        let t = nodes.len();
                        lookup.insert(key.clone(), t);
                        nodes.push(StrategyNode { rank: next, state: key.0, trans: Vec::new() });
                        cubes.push(target);
                        todo.push_back(t);
                        t
                    }
                };
                trans.push(tn);
            }
            nodes[id].trans = trans;
        }
        Ok(Strategy { variables: self.names.clone(), nodes })
    }

    /// The spec's propositions in a state cube, by position.
    fn state(&self, cube: &M::Bdd) -> Result<Vec<bool>, SynthError> {
        let empty = || SynthError::Internal("strategy extraction reached an empty state".into());
        let values = self.mgr.cube_values(cube, &self.pre_vars)?.ok_or_else(empty)?;
        self.decode(&self.pre_vars, &values).into_iter().map(|v| v.ok_or_else(empty)).collect()
    }
}

impl Strategy {
    /// Slugs' `--explicitStrategy --jsonOutput` layout, byte for byte.
    pub fn to_json(&self) -> String {
        let mut out = String::with_capacity(64 + self.nodes.len() * (48 + 3 * self.variables.len()));
        out.push_str("{\"version\": 0,\n \"slugs\": \"0.0.1\",\n\n \"variables\": [");
        for (i, v) in self.variables.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            write_json_string(&mut out, v);
        }
        out.push_str("],\n\n \"nodes\": {\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let _ = write!(out, "\"{i}\": {{\n\t\"rank\": {},\n\t\"state\": [", n.rank);
            for (k, b) in n.state.iter().enumerate() {
                if k > 0 {
                    out.push_str(", ");
                }
                out.push(if *b { '1' } else { '0' });
            }
            out.push_str("],\n\t\"trans\": [");
            for (k, t) in n.trans.iter().enumerate() {
                if k > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{t}");
            }
            out.push_str("]\n}");
            out.push_str(if i + 1 < self.nodes.len() { ",\n\n" } else { "\n\n" });
        }
        out.push_str("}}\n");
        out
    }

    /// Slugs' `--explicitStrategy` text layout.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for (i, n) in self.nodes.iter().enumerate() {
            let _ = write!(out, "State {i} with rank {} -> <", n.rank);
            for (k, (name, b)) in self.variables.iter().zip(&n.state).enumerate() {
                if k > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{name}:{}", u8::from(*b));
            }
            out.push_str(">\n\tWith successors : ");
            for (k, t) in n.trans.iter().enumerate() {
                if k > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{t}");
            }
            out.push('\n');
        }
        out
    }
}

fn write_json_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}
