//! Plain-words explanations of unrealizability: which system goal the
//! environment can keep the system from, from which initial states, and the
//! formulas in the way.

use crate::Semantics;
use mend_logic::print::formula_to_structured;
use mend_logic::{Origin, Section, Spec};
use std::fmt::{self, Write};

mod analysis;

pub use analysis::explain_unrealizability;

/// A valuation of the unprimed variables, integers shown as numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Valuation {
    /// Input names and values, in declaration order.
    pub inputs: Vec<(String, u64)>,
    /// Output names and values, in declaration order.
    pub outputs: Vec<(String, u64)>,
}

impl Valuation {
    /// `a=1, b=0, x=0`: inputs, then outputs.
    pub fn assignments(&self) -> String {
        self.inputs.iter().chain(&self.outputs).map(|(n, x)| format!("{n}={x}")).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for Valuation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[(String, u64)]| v.iter().map(|(n, x)| format!("{n}={x}")).collect::<Vec<_>>().join(", ");
        match (self.inputs.is_empty(), self.outputs.is_empty()) {
            (false, false) => write!(f, "inputs {}; outputs {}", list(&self.inputs), list(&self.outputs)),
            (false, true) => write!(f, "inputs {}", list(&self.inputs)),
            (true, false) => write!(f, "outputs {}", list(&self.outputs)),
            (true, true) => f.write_str("no variables"),
        }
    }
}

/// A formula of the spec, as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormulaRef {
    /// The section it is in (as Slugs sees it: hard transition sections
    /// count as `[ENV_TRANS]` / `[SYS_TRANS]`).
    pub section: Section,
    /// Position in the section.
    pub index: usize,
    /// 1-based source line, when it was read from a file.
    pub line: Option<u32>,
    /// Its source text (or the formula, when it has none).
    pub text: String,
}

impl FormulaRef {
    fn new(spec: &Spec, section: Section, index: usize, f: &mend_logic::SpecFormula) -> FormulaRef {
        let (line, text) = match &f.origin {
            Origin::Source { line, text } => (Some(*line), text.trim().to_string()),
            // Range limits of integers and generated formulas: the formula.
            _ => (None, formula_to_structured(&f.formula, &spec.vars)),
        };
        FormulaRef { section, index, line, text }
    }
}

impl fmt::Display for FormulaRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l} (`{}`)", self.text),
            None => write!(f, "{} formula {} (`{}`)", self.section, self.index + 1, self.text),
        }
    }
}

/// A system liveness guarantee.
pub type GoalRef = FormulaRef;

/// What makes a spec unrealizable.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// For some initial input allowed by `[ENV_INIT]` no output values
    /// satisfy `[SYS_INIT]` (standard semantics).
    InitialCondition {
        /// A few such inputs.
        inputs: Vec<Valuation>,
        /// How many there are.
        count: f64,
    },
    /// The environment can force the system into a state where some legal
    /// next input leaves it no move allowed by `[SYS_TRANS]`.
    Safety {
        /// A play the environment forces from the first start shown: the
        /// states visited, the last one being where the deadlock happens.
        trace: Vec<Valuation>,
        /// The next inputs that leave the system stuck after the last state.
        deadlock_inputs: Valuation,
        /// A smallest set of `[SYS_TRANS]` formulas that together leave the
        /// system no move there (no formula can be dropped from it).
        conflict: Vec<FormulaRef>,
    },
    /// The system can stay safe, but the environment can keep it from a
    /// liveness goal forever while meeting its own assumptions.
    Liveness {
        /// The goal the environment blocks.
        goal: GoalRef,
        /// Whether this goal cannot be reached even on its own (the other
        /// goals dropped); if not, the goals cannot all be met together.
        alone: bool,
        /// Other goals that cannot be reached on their own either.
        others: Vec<GoalRef>,
        /// Number of environment liveness assumptions written in the spec.
        env_assumptions: usize,
    },
}

/// Why a spec is unrealizable, for robotics users. `Display` gives a short
/// paragraph.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// The initial semantics the spec was judged under.
    pub semantics: Semantics,
    /// What makes it unrealizable.
    pub cause: Cause,
    /// A few of the losing initial states (for the initial-condition cause:
    /// empty).
    pub starts: Vec<Valuation>,
    /// Number of losing initial states.
    pub losing_starts: f64,
    /// Number of initial states allowed by both initial conditions.
    pub admissible_starts: f64,
    /// Whether any admissible initial state is winning for the system.
    pub any_winning_start: bool,
}

/// How many examples an explanation shows.
pub(crate) const EXAMPLES: usize = 3;

fn count_text(x: f64) -> String {
    if x < 9.0e15 {
        format!("{}", x as u64)
    } else {
        format!("{x:.3e}")
    }
}

fn plural(x: f64, one: &str, many: &str) -> String {
    format!("{} {}", count_text(x), if x == 1.0 { one } else { many })
}

impl Explanation {
    /// "all 4 initial states allowed by ...", "3 of the 8 ...", with examples.
    fn starts_phrase(&self) -> String {
        let mut out = if self.losing_starts == self.admissible_starts {
            if self.admissible_starts == 1.0 {
                "the only initial state allowed by [ENV_INIT] and [SYS_INIT]".to_string()
            } else if self.admissible_starts == 2.0 {
                "both initial states allowed by [ENV_INIT] and [SYS_INIT]".to_string()
            } else {
                format!(
                    "all {} initial states allowed by [ENV_INIT] and [SYS_INIT]",
                    count_text(self.admissible_starts)
                )
            }
        } else {
            format!(
                "{} of the {} allowed by [ENV_INIT] and [SYS_INIT]",
                count_text(self.losing_starts),
                plural(self.admissible_starts, "initial state", "initial states")
            )
        };
        out.push_str(if self.losing_starts == 1.0 { ": " } else { ", e.g. " });
        out.push_str(&examples_text(&self.starts, self.losing_starts));
        out
    }
}

fn examples_text(list: &[Valuation], total: f64) -> String {
    if list.len() == 1 && total == 1.0 {
        return list[0].to_string();
    }
    let mut out = list.iter().map(|v| format!("({v})")).collect::<Vec<_>>().join(", ");
    if total > list.len() as f64 {
        let _ = write!(out, " and {} more", count_text(total - list.len() as f64));
    }
    out
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.cause {
            Cause::InitialCondition { inputs, count } => self.write_initial_condition(f, inputs, *count)?,
            Cause::Safety { trace, deadlock_inputs, conflict } => {
                self.write_safety(f, trace, deadlock_inputs, conflict)?
            }
            Cause::Liveness { goal, alone, others, env_assumptions } => {
                self.write_liveness(f, goal, *alone, others, *env_assumptions)?
            }
        }
        if !self.any_winning_start && self.admissible_starts > 0.0 && self.losing_starts < self.admissible_starts {
            f.write_str(" No initial state allowed by [ENV_INIT] and [SYS_INIT] is winning for the system.")?;
        }
        Ok(())
    }
}

impl Explanation {
    /// " under the robotics semantics (...)", or nothing.
    fn robotics_note(&self) -> &'static str {
        if self.semantics == Semantics::Robotics {
            " under the robotics semantics (every allowed initial state must be winning)"
        } else {
            ""
        }
    }

    /// Under the standard semantics the environment picks the initial
    /// inputs and the system the outputs: said when not every start loses.
    fn inputs_note(&self) -> &'static str {
        if self.semantics == Semantics::Standard && self.losing_starts < self.admissible_starts {
            " There the environment chooses the initial inputs, and no initial output allowed with them saves the \
             system."
        } else {
            ""
        }
    }

    fn write_initial_condition(&self, f: &mut fmt::Formatter<'_>, inputs: &[Valuation], count: f64) -> fmt::Result {
        write!(
            f,
            "The specification is unrealizable because of its initial condition: for {} allowed by [ENV_INIT], \
             {}, no output values satisfy [SYS_INIT].",
            plural(count, "initial input", "initial inputs"),
            examples_text(inputs, count)
        )?;
        if self.admissible_starts == 0.0 {
            f.write_str(" No initial state satisfies both [ENV_INIT] and [SYS_INIT].")?;
        }
        Ok(())
    }

    fn write_safety(
        &self,
        f: &mut fmt::Formatter<'_>,
        trace: &[Valuation],
        deadlock_inputs: &Valuation,
        conflict: &[FormulaRef],
    ) -> fmt::Result {
        let (robotics, inputs_note) = (self.robotics_note(), self.inputs_note());
        write!(
            f,
            "The specification is unrealizable{robotics} because of a safety problem: the environment can force a \
             deadlock, a state where one of its legal moves leaves the system no move allowed by [SYS_TRANS], \
             whatever the system does (so the liveness goals do not matter). It can do so from {}.{inputs_note}",
            self.starts_phrase()
        )?;
        let (Some(last), false) = (trace.last(), deadlock_inputs.inputs.is_empty()) else { return Ok(()) };
        let sets = deadlock_inputs.assignments();
        match trace.len() - 1 {
            0 => write!(f, " For instance, at ({last}) it can set {sets} next")?,
            k => write!(
                f,
                " For instance, from the first one it reaches ({last}) in {}; there it sets {sets} next",
                plural(k as f64, "step", "steps")
            )?,
        }
        match conflict.len() {
            0 => f.write_str(", and no output satisfies [SYS_TRANS]."),
            1 => write!(f, ", and then {} allows no output at all.", conflict[0]),
            _ => {
                let list = conflict.iter().map(|c| c.to_string()).collect::<Vec<_>>();
                let (last, rest) = list.split_last().expect("two or more");
                write!(f, ", and then no output satisfies {} and {last} together.", rest.join(", "))
            }
        }
    }

    fn write_liveness(
        &self,
        f: &mut fmt::Formatter<'_>,
        goal: &GoalRef,
        alone: bool,
        others: &[GoalRef],
        env_assumptions: usize,
    ) -> fmt::Result {
        let (robotics, inputs_note) = (self.robotics_note(), self.inputs_note());
        let keeping = if env_assumptions == 0 {
            "without violating its safety assumptions (it has no liveness assumptions)".to_string()
        } else {
            format!(
                "while satisfying its safety assumptions and its {}",
                plural(env_assumptions as f64, "liveness assumption", "liveness assumptions")
            )
        };
        if alone {
            write!(
                f,
                "The specification is unrealizable{robotics}: the system cannot be sure to reach its goal on {goal}. \
                 This is a liveness problem, not a safety one: the system can always avoid getting stuck, but the \
                 environment can keep it from this goal forever, {keeping}."
            )?;
        } else {
            write!(
                f,
                "The specification is unrealizable{robotics}: the system cannot reach all its goals again and again, \
                 although it can reach each one on its own. This is a liveness problem, not a safety one: the \
                 system can always avoid getting stuck, but the environment can keep it from the goal on {goal} \
                 whenever it pursues the others, {keeping}."
            )?;
        }
        if !others.is_empty() {
            let list = others.iter().map(|g| g.to_string()).collect::<Vec<_>>().join("; ");
            write!(f, " The same holds for the goals on {list}.")?;
        }
        write!(f, " This happens from {}.{inputs_note}", self.starts_phrase())
    }
}
