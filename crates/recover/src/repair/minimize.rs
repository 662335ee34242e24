//! Minimization: the paper drops each new skill and keeps it dropped if the
//! spec stays realizable; mend then also shortens the remaining skills from
//! either end while that holds, so the answer has the fewest skills and,
//! among those, few transitions.

use super::game::{Drafts, Game};
use super::RepairError;
use mend_bdd::BddManager;

/// Whether the drafts make the spec realizable (cooperative semantics).
pub(crate) fn realizable<M: BddManager>(game: &mut Game<M>, drafts: &Drafts) -> Result<bool, RepairError> {
    game.realizable(drafts)
}

/// Drops each new skill the spec stays realizable without (the paper's
/// minimization).
pub(crate) fn drop_unneeded<M: BddManager>(
    game: &mut Game<M>,
    mut drafts: Drafts,
    checks: &mut usize,
) -> Result<Drafts, RepairError> {
    for i in 0..drafts.len() {
        if drafts[i].is_none() {
            continue;
        }
        let kept = drafts[i].take();
        *checks += 1;
        if !realizable(game, &drafts)? {
            drafts[i] = kept;
        }
    }
    Ok(drafts)
}

pub(crate) fn minimize<M: BddManager>(
    game: &mut Game<M>,
    drafts: Drafts,
    checks: &mut usize,
) -> Result<Drafts, RepairError> {
    let mut drafts = drop_unneeded(game, drafts, checks)?;
    loop {
        let mut improved = false;
        'slots: for i in 0..drafts.len() {
            let Some(d) = &drafts[i] else { continue };
            for shorter in shortenings(&d.shape) {
                let mut trial = drafts.clone();
                if let Some(t) = trial[i].as_mut() {
                    t.shape = shorter;
                }
                *checks += 1;
                if realizable(game, &trial)? {
                    drafts = trial;
                    improved = true;
                    break 'slots;
                }
            }
        }
        if !improved {
            return Ok(drafts);
        }
    }
}

/// The skill without its first step (starting one waypoint later) or
/// without a last step (ending one waypoint earlier).
fn shortenings(shape: &super::skills::Shape) -> Vec<super::skills::Shape> {
    let mut out = Vec::new();
    if shape.num_transitions() <= 1 {
        return out;
    }
    for i in &shape.init {
        let mut s = shape.clone();
        if let Some(posts) = s.trans.remove(i) {
            s.init.remove(i);
            for p in posts {
                if s.trans.contains_key(&p) {
                    s.init.insert(p);
                }
            }
            s.prune();
            if !s.is_empty() {
                out.push(s);
            }
        }
    }
    for (p, q) in shape.transitions() {
        if shape.trans.contains_key(q) {
            continue;
        }
        let mut s = shape.clone();
        if let Some(posts) = s.trans.get_mut(p) {
            posts.remove(q);
        }
        s.prune();
        if !s.is_empty() && s.finals().len() <= shape.finals().len() {
            out.push(s);
        }
    }
    out
}
