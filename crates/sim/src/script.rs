//! The disturbance script at run time, with the trigger semantics of
//! `mend_world::script`: every given condition must hold (the named skill
//! is being executed, at its start only if `at_start`; the base is in
//! `robot_in`; `condition` holds in the current input state); a disturbance
//! fires on the `occurrence`-th time they start holding together (and on
//! each later time if `repeat`), `delay` seconds after that, whether or not
//! they still hold then.

use mend_logic::eval::eval;
use mend_logic::{Assignment, Formula, Section, Symbol, VarTable};
use mend_world::{InputState, Scenario};

use crate::error::SimError;

/// A `when.condition` compiled against the scenario's propositions.
#[derive(Clone, Debug)]
pub(crate) struct Condition {
    vars: VarTable,
    formula: Formula,
}

impl Condition {
    /// Read by [`Scenario::condition_spec`], as the scenario loader
    /// reads it, so both accept the same formulas.
    pub fn compile(scen: &Scenario, formula: &str) -> Result<Condition, String> {
        let spec = scen.condition_spec(formula)?;
        let formula = Formula::and_all(spec.formulas(Section::EnvInit).map(|f| f.formula.clone()));
        Ok(Condition { vars: spec.vars, formula })
    }

    pub fn holds(&self, state: &InputState) -> bool {
        let mut a = Assignment::new(self.vars.len());
        for name in &state.true_inputs {
            if let Some(Symbol::Bool(v)) = self.vars.lookup(name) {
                a.set_var(v, 0, true);
            }
        }
        eval(&self.formula, &self.vars, &a)
    }
}

/// What the triggers look at, taken at the start of a step.
pub(crate) struct Moment<'a> {
    /// The skill being executed.
    pub running: Option<&'a str>,
    /// Whether it started since the previous step.
    pub fresh: bool,
    /// Which execution it is: each start is a new one, so a skill stopped
    /// and started again between two steps still starts holding anew.
    pub execution: u64,
    /// The floor regions the base is in.
    pub base_in: &'a [&'a str],
    pub state: &'a InputState,
}

#[derive(Clone, Debug)]
struct Entry {
    condition: Option<Condition>,
    /// How many times the trigger has started holding.
    count: u32,
    holding: bool,
    /// The execution the trigger last held in.
    execution: u64,
    /// Times at which firings are due.
    pending: Vec<f64>,
}

#[derive(Clone, Debug)]
pub(crate) struct Script {
    entries: Vec<Entry>,
}

impl Script {
    /// Compiles the conditions and checks every name the script uses.
    pub fn new(scen: &Scenario) -> Result<Script, SimError> {
        let mut entries = Vec::new();
        for d in &scen.disturbances {
            let bad = |message: String| SimError::Disturbance { disturbance: d.name.clone(), message };
            let t = &d.trigger;
            if let Some(r) = &t.robot_in {
                if scen.region(r).is_none() {
                    return Err(bad(format!("region `{r}` is not defined")));
                }
            }
            if t.occurrence == 0 {
                return Err(bad("occurrence counts from 1".into()));
            }
            if !(t.delay.is_finite() && t.delay >= 0.0) {
                return Err(bad("delay must be a number of seconds >= 0".into()));
            }
            for e in &d.effects {
                match e {
                    mend_world::Effect::Move { object, to } => {
                        if scen.object(object).is_none() {
                            return Err(bad(format!("object `{object}` is not defined")));
                        }
                        match to {
                            mend_world::Target::Region(r) if scen.region(r).is_none() => {
                                return Err(bad(format!("region `{r}` is not defined")))
                            }
                            mend_world::Target::Pose(p) if p.is_empty() || p.iter().any(|c| !c.is_finite()) => {
                                return Err(bad(format!("pose {p:?} must be finite coordinates")))
                            }
                            _ => {}
                        }
                    }
                    mend_world::Effect::Set { input, .. } => {
                        if scen.user_input(input).is_none() {
                            return Err(bad(format!("`{input}` is not a user input")));
                        }
                    }
                }
            }
            let condition = match &t.condition {
                Some(c) => Some(Condition::compile(scen, c).map_err(|m| bad(format!("condition `{c}`: {m}")))?),
                None => None,
            };
            entries.push(Entry { condition, count: 0, holding: false, execution: 0, pending: Vec::new() });
        }
        Ok(Script { entries })
    }

    /// Evaluates every trigger at `now` and returns the disturbances due
    /// (script order; one entry per firing, so a repeating disturbance
    /// triggered twice within its delay fires twice).
    pub fn due(&mut self, scen: &Scenario, now: f64, at: &Moment<'_>, tolerance: f64) -> Vec<usize> {
        let mut out = Vec::new();
        for (i, (e, d)) in self.entries.iter_mut().zip(&scen.disturbances).enumerate() {
            let t = &d.trigger;
            let holds = t.skill.as_deref().is_none_or(|s| at.running == Some(s))
                && (!t.at_start || (at.running.is_some() && at.fresh))
                && t.robot_in.as_deref().is_none_or(|r| at.base_in.contains(&r))
                && e.condition.as_ref().is_none_or(|c| c.holds(at.state));
            let again = t.skill.is_some() && e.execution != at.execution;
            if holds && (!e.holding || again) {
                e.count = e.count.saturating_add(1);
                if e.count == t.occurrence || (d.repeat && e.count > t.occurrence) {
                    e.pending.push(now + t.delay);
                }
            }
            e.holding = holds;
            e.execution = at.execution;
            let before = e.pending.len();
            e.pending.retain(|&due| due > now + tolerance);
            out.extend(std::iter::repeat_n(i, before - e.pending.len()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_test_support::scenarios::CORRIDOR;

    /// The corridor with a user input and three disturbances: one on the
    /// second entry into `b`, one a second after a condition holds, one at
    /// the start of a skill.
    fn scen_text() -> String {
        format!(
            r#"{CORRIDOR}[inputs]
go = false
[skills]
go_b = "a -> b"
[task]
goals = ["p_base_b"]
[[disturbances]]
name = "second time in b"
when = {{ robot_in = "b", occurrence = 2 }}
set = {{ go = true }}
[[disturbances]]
name = "go, later, every time"
when = {{ condition = "go & !p_base_a", delay = 1.0 }}
set = {{ go = false }}
repeat = true
[[disturbances]]
name = "start"
when = {{ skill = "go_b", at = "start" }}
set = {{ go = true }}
"#
        )
    }

    fn scen() -> Scenario {
        mend_world::parse_scenario("s.toml", &scen_text()).unwrap()
    }

    fn moment<'a>(base_in: &'a [&'a str], state: &'a InputState, running: Option<&'a str>, fresh: bool) -> Moment<'a> {
        Moment { running, fresh, execution: 1, base_in, state }
    }

    #[test]
    fn conditions_are_formulas_over_the_inputs() {
        let s = scen();
        let c = Condition::compile(&s, "go & !p_base_a").unwrap();
        assert!(c.holds(&InputState::from_true(["go", "p_base_b"])));
        assert!(!c.holds(&InputState::from_true(["go", "p_base_a"])));
        assert!(Condition::compile(&s, "go & nothing").is_err());
        assert!(Condition::compile(&s, "go'").is_err(), "no next-state variables in a condition");
    }

    #[test]
    fn occurrences_count_rising_edges_and_delays_postpone() {
        let s = scen();
        let mut sc = Script::new(&s).unwrap();
        let st = InputState::new();
        let tol = 1e-9;
        let mut fired = Vec::new();
        // In b, out, in b again: the second entry fires, staying does not.
        for (t, at) in [(0.0, "b"), (0.1, "b"), (0.2, "a"), (0.3, "b"), (0.4, "b")] {
            fired.push(sc.due(&s, t, &moment(&[at], &st, None, false), tol));
        }
        assert_eq!(fired, vec![vec![], vec![], vec![], vec![0], vec![]]);

        let mut sc = Script::new(&s).unwrap();
        let on = InputState::from_true(["go", "p_base_b"]);
        let off = InputState::from_true(["p_base_b"]);
        assert_eq!(sc.due(&s, 0.0, &moment(&["b"], &on, None, false), tol), Vec::<usize>::new());
        assert_eq!(sc.due(&s, 0.5, &moment(&["b"], &off, None, false), tol), Vec::<usize>::new());
        // Due one second after it started holding, though it no longer holds.
        assert_eq!(sc.due(&s, 1.0, &moment(&["b"], &off, None, false), tol), vec![1]);
        // Repeats on the next rising edge.
        assert!(sc.due(&s, 2.0, &moment(&["b"], &on, None, false), tol).is_empty());
        assert_eq!(sc.due(&s, 3.0, &moment(&["b"], &on, None, false), tol), vec![1]);
    }

    #[test]
    fn at_start_holds_only_in_the_first_step_of_the_skill() {
        let s = scen();
        let mut sc = Script::new(&s).unwrap();
        let st = InputState::new();
        let m = |fresh, execution| Moment { execution, ..moment(&["a"], &st, Some("go_b"), fresh) };
        assert_eq!(sc.due(&s, 0.0, &m(true, 1), 1e-9), vec![2]);
        assert!(sc.due(&s, 0.1, &m(false, 1), 1e-9).is_empty());
        // Started again: once is all it fires (no `repeat`).
        assert!(sc.due(&s, 0.2, &m(true, 2), 1e-9).is_empty());
        assert!(sc.due(&s, 0.3, &moment(&["a"], &st, Some("other"), true), 1e-9).is_empty());
    }

    #[test]
    fn a_restart_between_two_steps_is_a_new_occurrence() {
        let mut s = scen();
        s.disturbances[2].trigger.at_start = false;
        s.disturbances[2].repeat = true;
        let mut sc = Script::new(&s).unwrap();
        let st = InputState::new();
        let m = |execution| Moment { execution, ..moment(&["a"], &st, Some("go_b"), false) };
        assert_eq!(sc.due(&s, 0.0, &m(1), 1e-9), vec![2]);
        assert!(sc.due(&s, 0.1, &m(1), 1e-9).is_empty(), "still the same execution");
        assert_eq!(sc.due(&s, 0.2, &m(2), 1e-9), vec![2]);
    }

    #[test]
    fn unknown_names_in_a_hand_built_script_are_errors() {
        let mut s = scen();
        s.disturbances[0].effects = vec![mend_world::Effect::Set { input: "nope".into(), value: true }];
        assert!(matches!(Script::new(&s), Err(SimError::Disturbance { .. })));
        let mut s = scen();
        s.disturbances[1].trigger.condition = Some("go &".into());
        assert!(Script::new(&s).is_err());
    }
}
