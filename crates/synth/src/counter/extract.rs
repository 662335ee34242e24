//! Slugs' explicit counterstrategy, read off the environment's stored
//! layers: states in the order Slugs visits them, breadth first from the
//! losing starts, each deadlock pseudo-state made when a state first leads
//! to it.

use super::{CounterNode, CounterStrategy, EnvSolution};
use crate::encode::Encoding;
use crate::SynthError;
use mend_bdd::BddManager;
use mend_logic::VarKind;
use std::collections::HashMap;

impl<M: BddManager> Encoding<M> {
    /// Slugs' explicit counterstrategy, from the layers of [`Self::solve_env`].
    pub fn extract_counterstrategy(&self, sol: &EnvSolution<M::Bdd>) -> Result<CounterStrategy, SynthError> {
        let mut build = Extraction::new(self, sol)?;
        build.add_initial_states(&sol.winning)?;
        let mut next_todo = 0;
        while next_todo < build.todo.len() {
            let id = build.todo[next_todo];
            next_todo += 1;
            build.expand(id)?;
        }
        Ok(CounterStrategy {
            variables: self.names.clone(),
            is_input: self.kinds.iter().map(|k| *k == VarKind::Input).collect(),
            nodes: build.nodes,
        })
    }

    /// The positional strategy of the environment for each pair (i, j): the
    /// first stored layer that contains a state wins, with all its next
    /// inputs kept.
    pub(crate) fn counter_layers(&self, sol: &EnvSolution<M::Bdd>) -> Result<Vec<Vec<M::Bdd>>, SynthError> {
        let m = &self.mgr;
        let n = self.sys_goals.len();
        let mut strategies = vec![vec![m.ff(); n]; self.env_goals.len()];
        let mut covered = vec![vec![m.ff(); n]; self.env_goals.len()];
        for (i, j, layer) in &sol.dump {
            let (i, j) = (*i, *j);
            let new = m.and(layer, &m.not(&covered[i][j])?)?;
            strategies[i][j] = m.or(&strategies[i][j], &new)?;
            covered[i][j] = m.or(&covered[i][j], &m.exists(layer, &self.post_in)?)?;
        }
        Ok(strategies)
    }

    /// The guarantee the environment's strategy for its first assumption
    /// blocks first from `state`: the first `j` whose layers hold it (0 if
    /// none does).
    pub(crate) fn first_blocked_goal(&self, strategies: &[Vec<M::Bdd>], state: &M::Bdd) -> Result<usize, SynthError> {
        for (j, s) in strategies.first().into_iter().flatten().enumerate() {
            if !self.mgr.is_false(&self.mgr.and(state, s)?) {
                return Ok(j);
            }
        }
        Ok(0)
    }

    /// The BDD variables of `vars` (pre or post copies, by slot) that
    /// belong to variables of `kind`.
    pub(crate) fn kind_vars(&self, vars: &[u32], kind: VarKind) -> Vec<u32> {
        vars.iter().zip(&self.codec.slot_kinds).filter(|(_, k)| **k == kind).map(|(v, _)| *v).collect()
    }

    /// The values of `vars` (BDD variables) in a cube.
    pub(crate) fn slot_values(&self, cube: &M::Bdd, vars: &[u32]) -> Result<Vec<bool>, SynthError> {
        self.mgr
            .cube_values(cube, vars)?
            .ok_or_else(|| SynthError::Internal("counterstrategy extraction reached an empty state".into()))
    }

    /// The spec's propositions (of `kind`, or all) in a cube over `vars`,
    /// in declaration order: a counterstrategy state.
    fn counter_values(&self, cube: &M::Bdd, vars: &[u32], kind: Option<VarKind>) -> Result<Vec<bool>, SynthError> {
        let values = self.slot_values(cube, vars)?;
        self.decode(vars, &values)
            .into_iter()
            .zip(&self.kinds)
            .filter(|(_, k)| kind.is_none_or(|kd| **k == kd))
            .map(|(v, _)| v.ok_or_else(|| SynthError::Internal("counterstrategy state misses a variable".into())))
            .collect()
    }

    /// The first of `goals`, from `start` on and cyclically, that `step`
    /// does not satisfy: Slugs skips past every goal a transition meets (all
    /// of them met: back at `start`).
    fn skip_satisfied(&self, goals: &[M::Bdd], start: usize, step: &M::Bdd) -> Result<usize, SynthError> {
        let m = &self.mgr;
        let mut next = start;
        let mut first = true;
        while (next != start || first) && !m.is_false(&m.and(&goals[next], step)?) {
            next = (next + 1) % goals.len();
            first = false;
        }
        Ok(next)
    }
}

/// An explicit counterstrategy being built: the relations extraction reads
/// and the nodes found so far.
struct Extraction<'e, M: BddManager> {
    enc: &'e Encoding<M>,
    safety_sys: M::Bdd,
    strategies: Vec<Vec<M::Bdd>>,
    post_in_vars: Vec<u32>,
    post_out_vars: Vec<u32>,
    pre_in_vars: Vec<u32>,
    pre_and_post_out: M::VarSet,
    /// Where some next input leaves the system without a legal move.
    stuck: M::Bdd,
    nodes: Vec<CounterNode>,
    cubes: Vec<M::Bdd>,
    lookup: HashMap<(M::Bdd, (usize, usize)), usize>,
    /// Nodes to expand, in the order they were found.
    todo: Vec<usize>,
}

impl<'e, M: BddManager> Extraction<'e, M> {
    fn new(enc: &'e Encoding<M>, sol: &EnvSolution<M::Bdd>) -> Result<Self, SynthError> {
        let m = &enc.mgr;
        let safety_sys = enc.safety_sys()?;
        let post_out_vars = enc.kind_vars(&enc.post_vars, VarKind::Output);
        let mut drop_vars: Vec<u32> = enc.pre_vars.clone();
        drop_vars.extend(&post_out_vars);
        Ok(Extraction {
            strategies: enc.counter_layers(sol)?,
            post_in_vars: enc.kind_vars(&enc.post_vars, VarKind::Input),
            pre_in_vars: enc.kind_vars(&enc.pre_vars, VarKind::Input),
            post_out_vars,
            pre_and_post_out: m.varset(&drop_vars)?,
            stuck: m.forall(&m.not(&safety_sys)?, &enc.post_out)?,
            safety_sys,
            nodes: Vec::new(),
            cubes: Vec::new(),
            lookup: HashMap::new(),
            todo: Vec::new(),
            enc,
        })
    }

    /// The node of `cube` at `rank`, added if new (and queued for expansion
    /// unless it is a deadlock pseudo-state, whose state holds the inputs
    /// only).
    fn node(&mut self, cube: M::Bdd, rank: (usize, usize), deadlock: bool) -> Result<usize, SynthError> {
        let key = (cube, rank);
        if let Some(&t) = self.lookup.get(&key) {
            return Ok(t);
        }
        let t = self.nodes.len();
        let (vars, kind) =
            if deadlock { (&self.pre_in_vars, Some(VarKind::Input)) } else { (&self.enc.pre_vars, None) };
        let state = self.enc.counter_values(&key.0, vars, kind)?;
        self.lookup.insert(key.clone(), t);
        self.nodes.push(CounterNode { rank, state, successors: Vec::new(), deadlock, forces_deadlock: false });
        self.cubes.push(key.0);
        if !deadlock {
            self.todo.push(t);
        }
        Ok(t)
    }

    /// One node per losing start, smallest cube first, each heading for the
    /// first assumption and the first guarantee it blocks.
    fn add_initial_states(&mut self, winning: &M::Bdd) -> Result<(), SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        let mut init = m.and(&m.and(&m.and(winning, &enc.init_env)?, &enc.init_sys)?, &enc.valid)?;
        while !m.is_false(&init) {
            let cube = m.pick_min_cube(&init, &enc.pre_vars)?;
            let j0 = enc.first_blocked_goal(&self.strategies, &cube)?;
            init = m.and(&init, &m.not(&cube)?)?;
            self.node(cube, (0, j0), false)?;
        }
        Ok(())
    }

    /// Finds the successors of node `id`: a forced deadlock if there is
    /// one, else every legal answer of the system to one next input.
    fn expand(&mut self, id: usize) -> Result<(), SynthError> {
        let cube = self.cubes[id].clone();
        let rank = self.nodes[id].rank;
        if let Some(t) = self.deadlock_successor(&cube, rank)? {
            self.nodes[id].successors = vec![t];
            self.nodes[id].forces_deadlock = true;
            return Ok(());
        }
        self.nodes[id].successors = self.move_successors(&cube, rank)?;
        Ok(())
    }

    /// The deadlock pseudo-state the environment can force from `cube`
    /// (the smallest next input that leaves the system no legal move).
    fn deadlock_successor(&mut self, cube: &M::Bdd, rank: (usize, usize)) -> Result<Option<usize>, SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        let deadlock = m.and(&enc.env.and(m, cube)?, &self.stuck)?;
        if m.is_false(&deadlock) {
            return Ok(None);
        }
        let pick = m.pick_min_cube(&deadlock, &enc.post_vars)?;
        let target = enc.swap(&m.exists(&pick, &self.pre_and_post_out)?)?;
        self.node(target, rank, true).map(Some)
    }

    /// Every legal answer of the system to the environment's one next
    /// input from `cube`, as nodes ranked by the goals each transition
    /// moves past.
    fn move_successors(&mut self, cube: &M::Bdd, (i, j): (usize, usize)) -> Result<Vec<usize>, SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        let j = self.goal_holding(cube, i, j)?;
        let here = m.and(cube, &self.strategies[i][j])?;
        // Fix one next input; every legal answer of the system is a successor.
        let mut remaining = m.pick_min_cube(&here, &self.post_in_vars)?;
        let mut successors = Vec::new();
        loop {
            let safe = m.and(&remaining, &self.safety_sys)?;
            if m.is_false(&safe) {
                return Ok(successors);
            }
            let step = m.pick_min_cube(&safe, &self.post_out_vars)?;
            let next_i = enc.skip_satisfied(&enc.env_goals, i, &step)?;
            let next_j = enc.skip_satisfied(&enc.sys_goals, j, &step)?;
            remaining = m.and(&remaining, &m.not(&step)?)?;
            let target = enc.swap(&m.exists(&step, &enc.pre)?)?;
            successors.push(self.node(target, (next_i, next_j), false)?);
        }
    }

    /// Moves on from guarantee `j` to the first one whose layers (for
    /// assumption `i`) hold `cube`.
    fn goal_holding(&self, cube: &M::Bdd, i: usize, mut j: usize) -> Result<usize, SynthError> {
        let m = &self.enc.mgr;
        let n = self.enc.sys_goals.len();
        let mut tries = 0;
        while m.is_false(&m.and(cube, &self.strategies[i][j])?) {
            tries += 1;
            if tries > n {
                return Err(SynthError::Internal(
                    "counterstrategy extraction reached a state outside the environment's layers".into(),
                ));
            }
            j = (j + 1) % n;
        }
        Ok(j)
    }
}
