//! Modify-Postconditions and the paper's Modify-Preconditions.
//!
//! Both compute a candidate set symbolically over (x, y, x', y', x''),
//! project it onto (skill, controllable x, x', x'') — which quantifies the
//! uncontrollable inputs away, so an edit holds whatever the environment's
//! own inputs are — and pick one candidate: edits of new skills first
//! (fewer new skills), then uniformly with the seeded generator over the
//! candidates in variable order.

use super::game::{Draft, Drafts, Game};
use super::skills::{CState, Shape};
use super::RepairError;
use mend_bdd::BddManager;
use mend_logic::VarId;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Pre,
    Post,
}

/// One symbolic edit: skill, old state, other end, new state.
#[derive(Clone, Debug)]
struct Candidate {
    skill: VarId,
    x: CState,
    x1: CState,
    x2: CState,
}

/// The sets both modifications are computed from.
struct Basis<B> {
    /// The skills of the repair type that may be edited.
    skills: Vec<VarId>,
    /// The attractor `w` over the next state.
    wp: B,
    /// Environment steps out of states some step reaches.
    r: B,
    /// The skills' own outcomes (see `Sets::outcome`).
    outcome: B,
}

pub(crate) struct Sets<'a, M: BddManager> {
    pub game: &'a Game<M>,
    pub tenv: M::Bdd,
    pub tsys: M::Bdd,
    /// The system relation without the hard constraints.
    pub tsys_nh: M::Bdd,
    /// The attractor of the current winning iterate.
    pub w: M::Bdd,
    pub type_idx: usize,
    pub cap: usize,
}

impl<M: BddManager> Sets<'_, M> {
    fn union_over_skills(
        &self,
        drafts: &Drafts,
        skills: &[VarId],
        f: impl Fn(&Shape) -> Result<M::Bdd, RepairError>,
    ) -> Result<M::Bdd, RepairError> {
        let g = self.game;
        let m = g.m();
        let mut acc = m.ff();
        for s in skills {
            if let Some(shape) = g.shape_of(*s, drafts) {
                let part = m.and(&g.only(*s, 0)?, &f(shape)?)?;
                acc = m.or(&acc, &part)?;
            }
        }
        Ok(acc)
    }

    /// (x, y, x'): y is at one of its waypoints x and x' is an outcome it
    /// describes.
    fn outcome(&self, drafts: &Drafts, skills: &[VarId]) -> Result<M::Bdd, RepairError> {
        let g = self.game;
        let m = g.m();
        self.union_over_skills(drafts, skills, |sh| {
            let mut acc = m.ff();
            for (p, q) in sh.transitions() {
                acc = m.or(&acc, &m.and(&g.cstate(p, 0)?, &g.cstate(q, 1)?)?)?;
            }
            Ok(acc)
        })
    }

    fn states_of(&self, drafts: &Drafts, skills: &[VarId], copy: usize, used: bool) -> Result<M::Bdd, RepairError> {
        let g = self.game;
        let m = g.m();
        self.union_over_skills(drafts, skills, |sh| {
            let set = if used { sh.used() } else { sh.trans.keys().cloned().collect() };
            let mut acc = m.ff();
            for s in &set {
                acc = m.or(&acc, &g.cstate(s, copy)?)?;
            }
            Ok(acc)
        })
    }

    fn any_of(&self, skills: &[VarId]) -> Result<M::Bdd, RepairError> {
        let m = self.game.m();
        let mut acc = m.ff();
        for s in skills {
            acc = m.or(&acc, &self.game.only(*s, 0)?)?;
        }
        Ok(acc)
    }

    /// States reached by some step (env_repair's one-step image). The hard
    /// system constraints are left out on purpose: a waypoint that is only
    /// entered through a forbidden state is exactly what repair must fix.
    fn reached(&self) -> Result<M::Bdd, RepairError> {
        let g = self.game;
        let m = g.m();
        let step = m.and(&self.tsys_nh, &self.tenv)?;
        let img = m.exists(&step, &g.enc.pre)?;
        Ok(g.enc.swap(&img)?)
    }

    /// What both modifications start from (`None`: no skill of the type
    /// may be edited).
    fn basis(&self, drafts: &Drafts) -> Result<Option<Basis<M::Bdd>>, RepairError> {
        let g = self.game;
        let skills = g.modifiable(self.type_idx, drafts);
        if skills.is_empty() {
            return Ok(None);
        }
        let wp = g.enc.swap(&self.w)?;
        let r = g.m().and(&self.tenv, &self.reached()?)?;
        let outcome = self.outcome(drafts, &skills)?;
        Ok(Some(Basis { skills, wp, r, outcome }))
    }

    /// `f` and every one of `parts`.
    fn and_all(&self, mut f: M::Bdd, parts: &[M::Bdd]) -> Result<M::Bdd, RepairError> {
        let m = self.game.m();
        for p in parts {
            f = m.and(&f, p)?;
        }
        Ok(f)
    }

    fn candidates(&self, cand: &M::Bdd) -> Result<Vec<Candidate>, RepairError> {
        let g = self.game;
        let n = g.c(0).len();
        let mut keep: Vec<u32> = g.y0.clone();
        for copy in 0..3 {
            keep.extend(g.c(copy));
        }
        let proj = g.project(cand, &keep)?;
        let mut out = Vec::new();
        for mt in g.minterms(&proj, &keep, self.cap)? {
            let (ys, rest) = mt.split_at(g.y0.len());
            let Some(skill) = g.active(ys) else { continue };
            let (Some(x), Some(x1), Some(x2)) =
                (g.decode(&rest[..n]), g.decode(&rest[n..2 * n]), g.decode(&rest[2 * n..]))
            else {
                continue;
            };
            out.push(Candidate { skill, x, x1, x2 });
        }
        Ok(out)
    }

    /// Redirect a losing step of a skill to a new, winning outcome.
    fn post_candidates(&self, drafts: &Drafts) -> Result<Vec<Candidate>, RepairError> {
        let g = self.game;
        let m = g.m();
        let Some(Basis { skills, wp, r, outcome }) = self.basis(drafts)? else { return Ok(Vec::new()) };
        let t = Some(self.type_idx);
        let f = m.and(&m.and(&self.tsys_nh, &r)?, &outcome)?;
        let f = m.and(&f, &m.and(&m.not(&self.w)?, &m.not(&wp)?)?)?;
        let is_pre2 = m.rename(&self.states_of(drafts, &skills, 0, false)?, &g.zero_two)?;
        let is_out2 = m.rename(&outcome, &g.one_two)?;
        let parts = [
            m.rename(&g.cc, &g.up)?,
            m.rename(&g.nar, &g.one_two)?,
            g.stays(t, 1, 2)?,
            g.stays(t, 0, 2)?,
            m.not(&g.stays(None, 0, 2)?)?,
            m.not(&g.stays(None, 1, 2)?)?,
            m.or(&m.not(&is_pre2)?, &is_out2)?,
            m.rename(&self.tsys, &g.one_two)?,
            m.rename(&g.env_hard, &g.one_two)?,
            m.rename(&self.w, &g.state_to_two)?,
        ];
        self.candidates(&self.and_all(f, &parts)?)
    }

    /// Move the waypoint before a winning step of a skill to a new state.
    fn pre_candidates(&self, drafts: &Drafts) -> Result<Vec<Candidate>, RepairError> {
        let g = self.game;
        let m = g.m();
        let Some(Basis { skills, wp, r, outcome }) = self.basis(drafts)? else { return Ok(Vec::new()) };
        let t = Some(self.type_idx);
        let can_win = m.and_exists(&self.tsys_nh, &wp, &g.enc.post_out)?;
        let c1 = m.varset(g.c(1))?;
        let always = m.forall(&m.or(&m.not(&self.tenv)?, &can_win)?, &c1)?;
        let always = m.and(&always, &self.any_of(&skills)?)?;
        // Without the hard system constraints: a winning step out of a
        // forbidden waypoint is the one whose waypoint must move.
        let l4 = m.and(&m.and(&always, &r)?, &m.and(&wp, &self.tsys_nh)?)?;
        let l4 = m.and(&l4, &outcome)?;
        let used2 = self.states_of(drafts, &skills, 2, true)?;
        let parts = [
            m.rename(&g.cc, &g.one_two)?,
            m.rename(&g.nar, &g.zero_two)?,
            g.stays(t, 0, 2)?,
            g.stays(t, 2, 1)?,
            m.not(&used2)?,
            m.rename(&g.sys_hard, &g.zero_two)?,
            m.rename(&g.env_hard, &g.zero_two)?,
            m.not(&m.rename(&l4, &g.zero_two)?)?,
            m.not(&g.stays(None, 1, 2)?)?,
        ];
        let f = self.and_all(l4, &parts)?;
        // Moving a waypoint the robot already wins from changes nothing
        // that matters; waypoints outside the winning region go first.
        let losing = self.candidates(&m.and(&f, &m.not(&self.w)?)?)?;
        if !losing.is_empty() {
            return Ok(losing);
        }
        self.candidates(&f)
    }

    /// Tries one modification of `kind`; true if the drafts changed.
    pub fn modify(&self, kind: Kind, drafts: &mut Drafts, rng: &mut ChaCha8Rng) -> Result<bool, RepairError> {
        let g = self.game;
        let cands = match kind {
            Kind::Post => self.post_candidates(drafts)?,
            Kind::Pre => self.pre_candidates(drafts)?,
        };
        let on_draft: Vec<&Candidate> = cands.iter().filter(|c| !g.originals.contains(&c.skill)).collect();
        let pool: Vec<&Candidate> = if on_draft.is_empty() { cands.iter().collect() } else { on_draft };
        let mut order: Vec<usize> = (0..pool.len()).collect();
        // A candidate can turn out to be a no-op on the explicit skill (its
        // step is not reachable from a start); try the others then.
        let mut tried = 0;
        while !order.is_empty() && tried < 64 {
            let k = order.swap_remove(rng.gen_range(0..order.len()));
            tried += 1;
            if apply(g, kind, pool[k], drafts) {
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// Applies an edit to the explicit skills; false if nothing changed.
fn apply<M: BddManager>(g: &Game<M>, kind: Kind, c: &Candidate, drafts: &mut Drafts) -> bool {
    let (slot, mut draft) = if let Some(i) = g.slots.iter().position(|s| s.var == c.skill) {
        match &drafts[i] {
            Some(d) => (i, d.clone()),
            None => return false,
        }
    } else {
        let Some(oi) = g.originals.iter().position(|o| *o == c.skill) else { return false };
        let Some(t) = g.ctx.type_of(c.skill) else { return false };
        let Some(i) = g.slots.iter().zip(drafts.iter()).position(|(s, d)| s.type_idx == t && d.is_none()) else {
            return false;
        };
        (i, Draft { template: c.skill, shape: g.original_shapes[oi].component(&c.x) })
    };
    let before = draft.shape.clone();
    let sh = &mut draft.shape;
    match kind {
        Kind::Post => {
            let Some(posts) = sh.trans.get_mut(&c.x) else { return false };
            if !posts.remove(&c.x1) {
                return false;
            }
            posts.insert(c.x2.clone());
        }
        Kind::Pre => {
            if !sh.trans.get(&c.x).is_some_and(|q| q.contains(&c.x1)) {
                return false;
            }
            // The paper's improvement: the waypoint moves, the steps into
            // the old one are redirected, so the old one is disconnected.
            for posts in sh.trans.values_mut() {
                if posts.remove(&c.x) {
                    posts.insert(c.x2.clone());
                }
            }
            sh.trans.remove(&c.x);
            sh.trans.insert(c.x2.clone(), [c.x1.clone()].into());
            if sh.init.remove(&c.x) {
                sh.init.insert(c.x2.clone());
            }
        }
    }
    sh.prune();
    if *sh == before || sh.is_empty() {
        return false;
    }
    drafts[slot] = Some(draft);
    true
}
