//! How a repair is configured.

use super::context::SkillContext;
use super::moves::AllowedMoves;
use mend_bdd::BddOptions;
use mend_logic::Spec;
use std::time::Instant;

/// Settings. `Default` is what the recovery pipeline uses.
#[derive(Clone, Debug)]
pub struct RepairOptions {
    /// Controllable inputs and skill types; `None`: derived from the frame
    /// axioms ([`SkillContext::derive`]).
    pub context: Option<SkillContext>,
    /// Seed of the first attempt; attempt `k` uses `seed + k`.
    pub seed: u64,
    /// Independent attempts; the best minimized one wins.
    pub attempts: usize,
    /// Modifications per attempt (env_repair's `max_repair_cnt`).
    pub max_modifications: usize,
    /// New skills per type an attempt may create.
    pub max_new_skills: usize,
    /// Start each attempt with Modify-Postconditions (env_repair's `post_first`);
    /// odd rounds of attempts start with the other one.
    pub post_first: bool,
    /// The repair type tried first (env_repair's `mobile_repair`: `"mobile"`);
    /// `None`: the types in the context's order.
    pub prefer_type: Option<String>,
    /// Alternate the repair type between attempts (env_repair's `switch_repair`).
    pub switch_types: bool,
    /// Rounds of feasibility checking.
    pub max_feasibility_rounds: usize,
    /// Candidates listed per modification at most.
    pub candidate_cap: usize,
    /// BDD settings; `None`: sized for the spec ([`game_bdd_options`]).
    pub bdd: Option<BddOptions>,
    /// Check the answer by a full cooperative synthesis of the repaired
    /// spec. A caller that resynthesizes it anyway (the recovery pipeline)
    /// turns this off rather than pay for the same synthesis twice.
    pub verify: bool,
    /// Longest one-skill path tried breadth first before the attempts
    /// (0: none; see `bridge`).
    pub shortest_path_len: usize,
    /// Realizability checks the breadth-first search may spend.
    pub shortest_path_checks: usize,
    /// Start each check's least fixpoints from those of the game it adds
    /// skills to (sound, and several times faster; off only to compare).
    pub warm_start: bool,
    /// The steps a new skill may take (the workspace's adjacency and where
    /// each pick and place can be done from); `None`: every step the hard
    /// constraints allow. Given, repair searches detours of any length
    /// over them and makes no Modify rounds (their edits need not be moves).
    pub moves: Option<AllowedMoves>,
    /// Paths of the detour search tried per goal and skill type (0: no
    /// detour search; see `detour`).
    pub detour_candidates: usize,
    /// Realizable means cooperatively realizable (Slugs'
    /// `--cooperativeGR1Strategy`, what the recovery pipeline runs); false:
    /// realizable in the standard GR(1) sense, as the original repair
    /// tool's repaired specs are.
    pub cooperative: bool,
    /// Hold large location groups as binary codes inside the game, as the
    /// solver does (`mend_synth::Encoding::compact`); false: one BDD
    /// variable per proposition (only to compare the two).
    pub binary_codes: bool,
    /// Stop starting attempts after this instant (the best found so far is
    /// returned; with none, [`RepairError::Timeout`](super::RepairError::Timeout)).
    pub deadline: Option<Instant>,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            context: None,
            seed: 42,
            attempts: 8,
            max_modifications: 40,
            max_new_skills: 3,
            post_first: false,
            prefer_type: None,
            switch_types: true,
            max_feasibility_rounds: 10,
            candidate_cap: 4096,
            shortest_path_len: 3,
            shortest_path_checks: 600,
            warm_start: true,
            bdd: None,
            verify: true,
            deadline: None,
            moves: None,
            detour_candidates: 64,
            cooperative: true,
            binary_codes: true,
        }
    }
}

/// BDD settings for the repair game: sized for the spec, with the apply
/// cache at most 2^18 entries. The game's one manager serves every check
/// of a repair, which a cache of 2^16 slowed down several times when
/// repair made hundreds of checks; now that it makes tens (the paper's
/// Violation 3: 51), initialising 2^20 entries cost more than it saved
/// (Violation 3's whole recovery: 88 ms with 2^20, 80 ms with 2^18).
pub fn game_bdd_options(spec: &Spec) -> BddOptions {
    let opts = mend_synth::bdd_options_for(spec);
    let entries = opts.apply_cache_capacity.min(1 << 18);
    opts.with_apply_cache(entries)
}
