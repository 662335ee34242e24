//! The progress watchdog: how long a skill may take (from the scenario),
//! whether the skill the strategy wants is on its way, has done one leg of
//! several, or has failed without saying so (a `finished` whose final state
//! does not hold, no progress in its time); and the guard against a run in
//! which nothing moves.
//!
//! A robot's word alone never keeps the run waiting: a skill that makes no
//! progress fails and goes through the retries and then the violation of
//! its own assumption, and a run in which nothing is observed to change
//! and no goal is met for longer than the slowest skill takes ends
//! [`RunStatus::Stalled`], saying where the strategy is and what it waits
//! for. While the strategy asks for a skill the guard waits longer, for
//! every retry of it and one more try after the violation its failure is
//! taken for: a robot that never moves would otherwise be recovered from
//! again and again.

use super::control::{controllable_differ, goal_texts, names, tracker, wanted, Control, Started};
use super::{Loop, RunError, RunOptions, RunStatus};
use crate::events::EventKind;
use crate::robot::{Robot, SkillStatus};
use mend_logic::VarKind;
use mend_world::{InputState, Object, Scenario, Skill, State};
use std::collections::BTreeMap;

/// A skill may take this many times its expected duration...
pub const PROGRESS_MARGIN: f64 = 3.0;
/// ... plus this many seconds (starting up, sensor latency, a slow arm).
pub const PROGRESS_SLACK: f64 = 5.0;

/// Successor changes the stall event lists at most.
const WAITS_SHOWN: usize = 4;

/// What the watchdog knows of the skill last started.
#[derive(Clone, Debug, Default)]
pub(super) struct Leg {
    /// Robot time of its start or of the last change of the controllable
    /// inputs since.
    progress_at: f64,
    /// The reading it was (re)started from.
    from: Vec<bool>,
    /// The reading seen last.
    last: Vec<bool>,
    /// Readings in a row on which the robot said it finished while none of
    /// its final states held.
    finished_short: u32,
    /// Executions for the strategy's one request: a skill that picks and
    /// then places is started once for each.
    legs: usize,
}

/// The stall guard's memory: when the run last moved.
#[derive(Clone, Debug, Default)]
pub(super) struct Quiet {
    /// The strategy's inputs when last seen: a change is the run moving
    /// (a new node with the same inputs is not: recoveries make those).
    x: Option<Vec<bool>>,
    since: f64,
    /// Since when the strategy has asked for no skill (with no change).
    idle_since: Option<f64>,
    /// The slowest skill's budget, for how many skills.
    slowest: Option<(usize, f64)>,
    /// Distinct system goals, after how many violations.
    goals: Option<(usize, usize)>,
}

/// What the skill the strategy still wants is doing.
enum Verdict {
    /// On its way, or done and waiting for the strategy.
    Going,
    /// Done with one leg and at the start of the next one.
    NextLeg,
    /// Failed: the robot said so (empty reason) or the watchdog did.
    Failed(String),
}

/// Seconds `skill` may go without progress: `--progress-timeout`, else
/// [`PROGRESS_MARGIN`] times its expected duration plus [`PROGRESS_SLACK`].
pub(super) fn budget(scenario: &Scenario, skill: &Skill, options: &RunOptions) -> f64 {
    options.progress_timeout.unwrap_or_else(|| PROGRESS_MARGIN * expected_seconds(scenario, skill) + PROGRESS_SLACK)
}

/// How long `skill` takes along its longest way through its transitions:
/// the base at the scenario's `base_speed` between region centres, the arm
/// `arm_duration` a pick or place.
pub fn expected_seconds(scenario: &Scenario, skill: &Skill) -> f64 {
    let mut memo = BTreeMap::new();
    skill.steps.iter().map(|st| longest_from(scenario, skill, &st.pre, &mut memo, &mut Vec::new())).fold(0.0, f64::max)
}

/// The longest way on from `state` (a state met again on the way ends it).
fn longest_from<'s>(
    scenario: &Scenario,
    skill: &'s Skill,
    state: &'s State,
    memo: &mut BTreeMap<&'s State, f64>,
    on_way: &mut Vec<&'s State>,
) -> f64 {
    if let Some(t) = memo.get(state) {
        return *t;
    }
    if on_way.contains(&state) {
        return 0.0;
    }
    on_way.push(state);
    let mut best = 0.0f64;
    for st in skill.steps.iter().filter(|st| st.pre == *state) {
        for post in &st.posts {
            let t = transition_seconds(scenario, state, post) + longest_from(scenario, skill, post, memo, on_way);
            best = best.max(t);
        }
    }
    on_way.pop();
    memo.insert(state, best);
    best
}

fn transition_seconds(scenario: &Scenario, pre: &State, post: &State) -> f64 {
    let set = &scenario.simulator;
    let base = scenario.robot().map(|r| r.name.as_str());
    let centre = |r: &str| scenario.region(r).and_then(|r| r.aabb()).map(|b| b.center());
    scenario
        .objects
        .iter()
        .filter_map(|o| Some((o, location_in(o, pre)?, location_in(o, post)?)))
        .filter(|(_, a, b)| a != b)
        .map(|(o, a, b)| {
            if Some(o.name.as_str()) != base {
                return set.arm_duration;
            }
            // Regions without a box: a metre, the order of a room.
            let metres = match (centre(a), centre(b)) {
                (Some(p), Some(q)) => p.iter().zip(&q).take(2).map(|(u, v)| (u - v) * (u - v)).sum::<f64>().sqrt(),
                _ => 1.0,
            };
            metres / set.base_speed
        })
        .fold(0.0, f64::max)
}

/// The one location a (partial) state puts `object` in.
fn location_in<'a>(object: &'a Object, state: &State) -> Option<&'a str> {
    let mut it = object.locations.iter().filter(|l| state.get(&object.prop(l)) == Some(true));
    match (it.next(), it.next()) {
        (Some(l), None) => Some(l.as_str()),
        _ => None,
    }
}

fn input_state(c: &Control, bits: &[bool]) -> InputState {
    InputState::from_true(names(&c.spec, VarKind::Input, bits))
}

impl Leg {
    fn new(now: f64, reading: &[bool]) -> Leg {
        Leg { progress_at: now, from: reading.to_vec(), last: reading.to_vec(), finished_short: 0, legs: 1 }
    }

    /// Started again for the same request (a retry or its next leg).
    fn restart(&mut self, now: f64, reading: &[bool]) {
        self.progress_at = now;
        self.from = reading.to_vec();
        self.finished_short = 0;
    }
}

/// Judges the skill the strategy asks for again, started last as `skill`.
fn judge(c: &mut Control, skill: &Skill, status: &SkillStatus, fresh: bool, now: f64, budget: f64) -> Verdict {
    let about_it = |name: &str| name == skill.name;
    match status {
        SkillStatus::Failed { .. } => Verdict::Failed(String::new()),
        SkillStatus::Finished(name) if about_it(name) => {
            let here = input_state(c, &c.leg.last);
            if skill.finals.iter().any(|f| f.holds_in(&here)) {
                c.leg.finished_short = 0;
                return Verdict::Going;
            }
            if !fresh {
                return Verdict::Going;
            }
            // A robot may report the status a reading before the poses.
            c.leg.finished_short += 1;
            if c.leg.finished_short < 2 {
                return Verdict::Going;
            }
            let moved = controllable_differ(c, &c.leg.from, &c.leg.last);
            if moved && c.leg.legs < skill.steps.len() && skill.steps.iter().any(|s| s.pre.holds_in(&here)) {
                return Verdict::NextLeg;
            }
            Verdict::Failed("the robot said it finished, but none of its final states holds".into())
        }
        _ if now - c.leg.progress_at > budget => {
            let idle = if matches!(status, SkillStatus::Idle) { ", the robot idle" } else { "" };
            Verdict::Failed(format!("no progress in {budget:.1} s{idle}"))
        }
        _ => Verdict::Going,
    }
}

impl<R: Robot> Loop<'_, R> {
    /// Starts the skill the strategy wants unless it runs; restarts it when
    /// it failed (or made no progress, or said it finished short of its
    /// final states) and starts its next leg when it did one of several.
    /// [`Started::GaveUp`] once the retries are used up.
    pub(super) fn start_wanted_skill(&mut self) -> Result<Started, RunError> {
        let Some(want) = wanted(&self.c)? else {
            self.c.started = None;
            return Ok(Started::Fine);
        };
        if self.c.pending.is_some() {
            // A violation may be on its way: act once it is confirmed or gone.
            return Ok(Started::Fine);
        }
        let skill = self
            .skills
            .get(&want)
            .ok_or_else(|| RunError::Other(format!("the strategy asks for `{want}`, which no skill defines")))?;
        let (now, status) = (self.robot.now(), self.robot.finished());
        let c = &mut self.c;
        if controllable_differ(c, &c.leg.last, &self.last_reading) {
            c.leg.progress_at = now;
        }
        c.leg.last.clone_from(&self.last_reading);
        let again = c.started.as_deref() == Some(want.as_str());
        if again {
            let budget = budget(self.scenario, skill, self.options);
            match judge(c, skill, &status, self.bad_readings == 0, now, budget) {
                Verdict::Going => return Ok(Started::Fine),
                Verdict::NextLeg => c.leg.legs += 1,
                Verdict::Failed(why) => {
                    if c.retries >= self.options.max_retries {
                        return Ok(Started::GaveUp);
                    }
                    c.retries += 1;
                    let why = if why.is_empty() { why } else { format!(": {why}") };
                    let reason = format!("retrying {want} ({}){why}", c.retries);
                    (self.emit)(now, EventKind::ReadingSkipped { reason });
                }
            }
        } else if let SkillStatus::Running(old) = &status {
            // The previous skill still finishes its motion (the step that
            // completed it was observed on the way), unless it is stuck.
            let stuck = self.skills.get(old).map(|s| budget(self.scenario, s, self.options));
            if stuck.is_none_or(|b| now - c.leg.progress_at <= b) {
                return Ok(Started::Fine);
            }
        }
        self.robot.execute(skill)?;
        let c = &mut self.c;
        if again {
            c.leg.restart(now, &self.last_reading);
        } else {
            c.leg = Leg::new(now, &self.last_reading);
        }
        c.started = Some(want);
        Ok(Started::Fine)
    }

    /// [`RunStatus::Stalled`] (and its event) once no input changed while
    /// some goal does not hold (a robot whose every goal holds waits for
    /// the world, which is not a stall), either with no skill asked for
    /// for longer than the slowest skill may take, or at all for every try
    /// of it and one more (the retries, the violation, the new strategy's
    /// first attempt).
    pub(super) fn stalled(&mut self) -> Result<Option<RunStatus>, RunError> {
        let now = self.robot.now();
        let all_hold = self.c.goals_holding.len() >= self.goal_count();
        let q = &mut self.c.quiet;
        if q.x.as_ref() != Some(&self.c.x) || all_hold {
            q.x = Some(self.c.x.clone());
            q.since = now;
            q.idle_since = None;
            return Ok(None);
        }
        let idle_since = if wanted(&self.c)?.is_some() { None } else { Some(self.c.quiet.idle_since.unwrap_or(now)) };
        self.c.quiet.idle_since = idle_since;
        let slowest = self.slowest_budget();
        let seconds = now - self.c.quiet.since;
        let tries = f64::from(self.options.max_retries) + 2.0;
        if idle_since.is_none_or(|t| now - t <= slowest) && seconds <= tries * slowest {
            return Ok(None);
        }
        let event = self.stall_event(seconds)?;
        let lines = crate::timeline::describe(&crate::events::Event::new(now, event.clone()));
        let reason = lines.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ");
        self.say(event);
        Ok(Some(RunStatus::Stalled(reason)))
    }

    /// The number of distinct system goals (recounted only after a
    /// recovery, which may change the spec).
    fn goal_count(&mut self) -> usize {
        if let Some((v, n)) = self.c.quiet.goals {
            if v == self.violations {
                return n;
            }
        }
        let n = goal_texts(&self.c.spec).into_iter().collect::<std::collections::BTreeSet<_>>().len();
        self.c.quiet.goals = Some((self.violations, n));
        n
    }

    /// The largest budget of any skill the run knows (recomputed only when
    /// a repair added skills).
    fn slowest_budget(&mut self) -> f64 {
        let n = self.skills.len();
        if let Some((k, b)) = self.c.quiet.slowest {
            if k == n {
                return b;
            }
        }
        let b = self.skills.values().map(|s| budget(self.scenario, s, self.options)).fold(PROGRESS_SLACK, f64::max);
        self.c.quiet.slowest = Some((n, b));
        b
    }

    /// Where the strategy is, the skill it wants, what the robot says and
    /// the input changes the strategy waits for (one per successor).
    fn stall_event(&self, seconds: f64) -> Result<EventKind, RunError> {
        let c = &self.c;
        let t = tracker(c);
        let mut waits: Vec<String> = Vec::new();
        for &next in &t.strategy().nodes.get(c.node).map(|n| n.trans.clone()).unwrap_or_default() {
            let x = t.inputs(next)?;
            let changed = crate::timeline::input_changes(
                &names(&c.spec, VarKind::Input, &c.x),
                &names(&c.spec, VarKind::Input, &x),
            );
            let w = changed.join(" ");
            if !waits.contains(&w) {
                waits.push(w);
            }
        }
        // Staying put is what the run does already; it is named only when
        // the strategy expects nothing else.
        if waits.len() > 1 {
            waits.retain(|w| !w.is_empty());
        }
        if let [w] = &mut waits[..] {
            if w.is_empty() {
                *w = "no change".into();
            }
        }
        let more = waits.len().saturating_sub(WAITS_SHOWN);
        waits.truncate(WAITS_SHOWN);
        if more > 0 {
            waits.push(format!("{more} more"));
        }
        let robot = match self.robot.finished() {
            SkillStatus::Idle => "idle".to_string(),
            SkillStatus::Running(s) => format!("running {s}"),
            SkillStatus::Finished(s) => format!("finished {s}"),
            SkillStatus::Failed { skill, reason } => format!("failed {skill}: {reason}"),
        };
        Ok(EventKind::Stalled { node: c.node as u64, skill: wanted(c)?, robot, waiting_for: waits, seconds })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_test_support::scenarios::CORRIDOR;

    fn corridor() -> Scenario {
        let text = format!(
            "{CORRIDOR}[skills]\ngo = \"a -> b -> c\"\npick = \"pick cup from shelf\"\n[task]\ngoals = [\"p_base_c\"]\n\
             [simulator]\nbase_speed = 0.5\narm_duration = 3.0\n"
        );
        mend_world::parse_scenario("c.toml", &text).unwrap()
    }

    #[test]
    fn a_skill_is_expected_to_take_its_path_at_the_base_speed_or_the_arm_time() {
        let s = corridor();
        // a -> b -> c: two metres between room centres at 0.5 m/s.
        assert!((expected_seconds(&s, s.skill("go").unwrap()) - 4.0).abs() < 1e-9);
        assert!((expected_seconds(&s, s.skill("pick").unwrap()) - 3.0).abs() < 1e-9);
        let options = RunOptions::default();
        let go = budget(&s, s.skill("go").unwrap(), &options);
        assert!((go - (PROGRESS_MARGIN * 4.0 + PROGRESS_SLACK)).abs() < 1e-9, "{go}");
        let flagged = RunOptions { progress_timeout: Some(7.5), ..RunOptions::default() };
        assert_eq!(budget(&s, s.skill("go").unwrap(), &flagged), 7.5);
    }
}
