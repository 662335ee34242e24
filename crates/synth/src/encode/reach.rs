//! Forward reachability over an encoding: the care set the fixpoints may
//! compute inside (`Encoding::care`), and the searches repair runs over
//! its game.

use super::Encoding;
use crate::SynthError;
use mend_bdd::BddManager;

impl<M: BddManager> Encoding<M> {
    /// The states reachable from the initial ones (either semantics'
    /// initial states are among `init_env & init_sys`), or `None` once the
    /// set needs more than `max_nodes` BDD nodes: combinatorial specs
    /// (Cinderella) reach a set whose image costs more than the whole
    /// synthesis, while a robot's set, with its obstacles where they stand,
    /// stays small.
    pub fn reachable(&self, max_nodes: usize) -> Result<Option<M::Bdd>, SynthError> {
        let trans = self.mgr.and(&self.safety_env()?, &self.sys_step)?;
        let init = self.mgr.and(&self.init_env, &self.init_sys)?;
        self.reach_forward(&init, &self.sys_now, &trans, max_nodes, |_| Ok::<_, SynthError>(true))
    }

    /// Forward reachability from `start` under the relation `now & trans`
    /// (`now` over the current state, kept apart as in [`Encoding::sys_now`]),
    /// breadth first: `layer` sees each new frontier and may stop the search
    /// (`false`: the states found so far are returned). `None` once the set
    /// or a frontier needs more than `max_nodes` nodes.
    pub fn reach_forward<E: From<SynthError> + From<mend_bdd::BddError>>(
        &self,
        start: &M::Bdd,
        now: &M::Bdd,
        trans: &M::Bdd,
        max_nodes: usize,
        mut layer: impl FnMut(&M::Bdd) -> Result<bool, E>,
    ) -> Result<Option<M::Bdd>, E> {
        let m = &self.mgr;
        let mut seen = start.clone();
        let mut frontier = start.clone();
        loop {
            self.check_deadline()?;
            if m.node_count(&seen) > max_nodes || m.node_count(&frontier) > max_nodes {
                return Ok(None);
            }
            if !layer(&frontier)? {
                return Ok(Some(seen));
            }
            let next = self.swap(&m.and_exists(&m.and(&frontier, now)?, trans, &self.pre)?)?;
            let new = m.and(&next, &m.not(&seen)?)?;
            if m.is_false(&new) {
                return Ok(Some(seen));
            }
            seen = m.or(&seen, &new)?;
            frontier = new;
        }
    }
}
