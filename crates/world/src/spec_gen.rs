//! Generating the structuredslugsplus spec of Sections II-B and IV from a
//! scenario, with the same semantics as env_repair's generated specs
//! (`notes/skill-repair.md` section 1). The spec is written as text, one
//! formula per line, and parsed back with mend-logic: the text is what
//! `mend compile` writes, the parse checks the user's formulas, and every
//! formula keeps its line.

use crate::error::{ErrorKind, SourceRef, WorldError};
use crate::model::{InputState, Prop, RegionType, Scenario, Skill, State, UserFormula};
use mend_logic::{Format, Spec};
use std::collections::HashMap;
use text::{at_most_one, changed, exclusion_lines, primed, stay};

mod text;

/// A generated spec: the parsed [`Spec`] and the text it was parsed from.
#[derive(Clone, Debug)]
pub struct CompiledSpec {
    /// The spec.
    pub spec: Spec,
    /// The structuredslugsplus text it was parsed from.
    pub text: String,
}

/// The spec of a scenario with `[ENV_INIT]` set to the scenario's initial
/// input state.
pub fn compile(scenario: &Scenario) -> Result<CompiledSpec, WorldError> {
    let init = scenario.initial_state()?;
    compile_at(scenario, &init)
}

/// The spec of a scenario with `[ENV_INIT]` set to any input state (the
/// current one, when resuming after a violation).
pub fn compile_at(scenario: &Scenario, init: &InputState) -> Result<CompiledSpec, WorldError> {
    let (text, origins, meant) = spec_text(scenario, init)?;
    let file = spec_file_name(scenario);
    match mend_logic::parse_str(&file, &text, Format::StructuredSlugsPlus) {
        Ok(spec) => {
            check_sections(&spec, &meant)?;
            Ok(CompiledSpec { spec, text })
        }
        Err(e) => Err(match origins.get(e.line).and_then(|o| o.as_ref()) {
            Some((src, formula)) => WorldError::at(
                ErrorKind::Formula,
                src,
                format!(
                    "`{}`: {} (column {} of the formula)",
                    crate::error::quoted(formula, formula_offset(formula, e.column), e.len),
                    e.message,
                    e.column
                ),
            ),
            None => WorldError::new(
                ErrorKind::Invalid,
                format!(
                    "internal error: the generated spec does not parse: {e} (line: {})",
                    mend_logic::excerpt(&text, e.offset, e.len).text
                ),
            ),
        }),
    }
}

/// Byte offset of 1-based character `column` of `formula`.
fn formula_offset(formula: &str, column: usize) -> usize {
    formula.char_indices().nth(column.saturating_sub(1)).map_or(formula.len(), |(i, _)| i)
}

fn spec_file_name(s: &Scenario) -> String {
    format!("{}.structuredslugsplus", s.name)
}

/// Per output line (index = 1-based line number), the user formula it came from.
type Origins = Vec<Option<(SourceRef, String)>>;

/// Per section header, the number of lines (declarations or formulas)
/// the generator wrote there.
type Meant = Vec<(&'static str, usize)>;

/// The spec read back has, section by section, as many declarations and
/// formulas as were written: text that slipped into the spec from a name
/// (a newline and a section header in a constraint's name once made the
/// safety constraints after it vanish) is caught here at the latest.
fn check_sections(spec: &mend_logic::Spec, meant: &Meant) -> Result<(), WorldError> {
    for (header, wrote) in meant {
        let read = match *header {
            "[INPUT]" => spec.vars.of_kind(mend_logic::VarKind::Input).len(),
            "[OUTPUT]" => spec.vars.of_kind(mend_logic::VarKind::Output).len(),
            h => match mend_logic::Section::from_header(h) {
                Some(sec) => spec.formulas(sec).count(),
                None => continue,
            },
        };
        if read != *wrote {
            return Err(WorldError::new(
                ErrorKind::Invalid,
                format!(
                    "internal error: the generated spec's {header} reads back with {read} lines, {wrote} were written"
                ),
            ));
        }
    }
    Ok(())
}

/// A comment as one line: control characters (a newline above all, which
/// would start a line of its own) become spaces.
fn comment_line(text: &str) -> String {
    let one: String = text.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    format!("# {one}")
}

enum Line {
    Comment(String),
    Formula(String),
    User(String, Option<SourceRef>),
}

/// Objects with at least this many places have their locations spelled
/// compactly (see [`Gen::state`] and [`text::exclusion_lines`]), so that the
/// spec grows near-linearly with the regions instead of with their square.
/// Smaller groups keep env_repair's own spelling, so that the paper's
/// factory (at most 7 places per object) and the env_repair fixtures
/// compile to exactly the specs env_repair writes.
const COMPACT_GROUP: usize = 8;

struct Gen<'a> {
    scen: &'a Scenario,
    props: Vec<Prop>,
    index: HashMap<String, usize>,
    /// The object (index into the scenario's objects) of each location
    /// proposition whose object is spelled compactly, and its group size.
    compact: HashMap<String, (usize, usize)>,
}

/// The spec as structuredslugsplus text, which lines hold user formulas,
/// and how many lines each section was given.
fn spec_text(scenario: &Scenario, init: &InputState) -> Result<(String, Origins, Meant), WorldError> {
    spec_text_with(scenario, init, COMPACT_GROUP)
}

/// [`spec_text`], spelling compactly the objects with at least
/// `compact_from` places (tests compare both spellings).
fn spec_text_with(
    scenario: &Scenario,
    init: &InputState,
    compact_from: usize,
) -> Result<(String, Origins, Meant), WorldError> {
    let props = scenario.propositions();
    let index = props.iter().enumerate().map(|(i, p)| (p.name.clone(), i)).collect::<HashMap<_, _>>();
    for name in &init.true_inputs {
        if !index.contains_key(name) {
            return Err(WorldError::new(
                ErrorKind::UnknownName,
                format!("the initial input state names `{name}`, which is not an input of the scenario"),
            ));
        }
    }
    let g = Gen { scen: scenario, compact: compact_groups(scenario, &props, compact_from), props, index };
    let sections: Vec<(&str, Vec<Line>)> = vec![
        ("[INPUT]", g.props.iter().map(|p| Line::Formula(p.name.clone())).collect()),
        ("[OUTPUT]", scenario.skills.iter().map(|s| Line::Formula(s.name.clone())).collect()),
        ("[ENV_INIT]", g.env_init(init)),
        ("[SYS_INIT]", g.sys_init()),
        ("[ENV_TRANS]", g.env_trans()),
        ("[ENV_TRANS_HARD]", g.env_trans_hard()),
        ("[SYS_TRANS]", g.sys_trans()),
        ("[SYS_TRANS_HARD]", g.sys_trans_hard()),
        ("[ENV_LIVENESS]", user_lines(&scenario.task.env_goals)),
        ("[SYS_LIVENESS]", user_lines(&scenario.task.goals)),
        ("[CHANGE_CONS]", g.change_cons()),
        ("[NOT_ALLOWED_REPAIR]", g.not_allowed_repair()),
    ];
    let mut text = String::new();
    let mut origins: Origins = vec![None];
    let mut meant: Meant = Vec::with_capacity(sections.len());
    let push = |text: &mut String, origins: &mut Origins, line: &str, origin: Option<(SourceRef, String)>| {
        text.push_str(line);
        text.push('\n');
        origins.push(origin);
    };
    for (header, lines) in sections {
        push(&mut text, &mut origins, header, None);
        meant.push((header, lines.iter().filter(|l| !matches!(l, Line::Comment(_))).count()));
        for l in lines {
            match l {
                Line::Comment(c) => push(&mut text, &mut origins, &comment_line(&c), None),
                Line::Formula(f) => push(&mut text, &mut origins, &f, None),
                Line::User(f, src) => {
                    // A formula spanning lines or starting a comment would
                    // silently change the spec: refuse it here, where the
                    // user's entry is known.
                    let trimmed = f.trim();
                    if trimmed.is_empty() || trimmed.contains('\n') || trimmed.starts_with('#') {
                        return Err(WorldError::maybe_at(
                            ErrorKind::Formula,
                            src.as_ref(),
                            format!("`{f}`: a formula must be one non-empty line"),
                        ));
                    }
                    let origin = src.map(|s| (s, trimmed.to_string()));
                    push(&mut text, &mut origins, trimmed, origin);
                }
            }
        }
        push(&mut text, &mut origins, "", None);
    }
    Ok((text, origins, meant))
}

fn user_lines(fs: &[UserFormula]) -> Vec<Line> {
    let mut out = Vec::new();
    for f in fs {
        if let Some(n) = &f.name {
            out.push(Line::Comment(n.clone()));
        }
        out.push(Line::User(f.formula.clone(), f.source.clone()));
    }
    out
}

/// For every location proposition of an object with at least
/// `compact_from` places: the object's index and its number of places.
fn compact_groups(scen: &Scenario, props: &[Prop], compact_from: usize) -> HashMap<String, (usize, usize)> {
    let mut out = HashMap::new();
    for (i, o) in scen.objects.iter().enumerate() {
        let own: Vec<&Prop> = props.iter().filter(|p| p.at.as_ref().is_some_and(|(n, _)| *n == o.name)).collect();
        if own.len() >= compact_from {
            out.extend(own.iter().map(|p| (p.name.clone(), (i, own.len()))));
        }
    }
    out
}

impl Gen<'_> {
    fn select(&self, f: impl Fn(&Prop) -> bool) -> Vec<String> {
        self.props.iter().filter(|p| p.at.is_some() && f(p)).map(|p| p.name.clone()).collect()
    }

    fn controllable(&self) -> Vec<String> {
        self.select(|p| p.controllable)
    }

    fn controllable_of(&self, kind: RegionType) -> Vec<String> {
        self.select(|p| p.controllable && p.kind == Some(kind))
    }

    fn object_props(&self, object: &str) -> Vec<String> {
        self.select(|p| p.at.as_ref().is_some_and(|(o, _)| o == object))
    }

    /// A state as a conjunction, literals in input order. An object with
    /// a compact group that the state puts in exactly one place, every
    /// place spelled, is written as that one positive literal: under the
    /// exactly-one constraints `p_i` means `p_i & !p_j & ...` (see
    /// [`exclusion_lines`] for why the game and the monitor agree).
    fn state(&self, s: &State, next: bool) -> String {
        let mut places: HashMap<usize, (usize, usize)> = HashMap::new();
        for (p, v) in &s.0 {
            if let Some(&(object, _)) = self.compact.get(p) {
                let e = places.entry(object).or_default();
                e.0 += 1;
                e.1 += usize::from(*v);
            }
        }
        let implied =
            |p: &str| self.compact.get(p).is_some_and(|&(object, size)| places.get(&object) == Some(&(size, 1)));
        let mut lits: Vec<(usize, String)> =
            s.0.iter()
                .filter(|(p, v)| **v || !implied(p))
                .map(|(p, v)| {
                    let pos = self.index.get(p).copied().unwrap_or(usize::MAX);
                    (pos, if *v { primed(p, next) } else { format!("!{}", primed(p, next)) })
                })
                .collect();
        lits.sort();
        if lits.is_empty() {
            return "TRUE".into();
        }
        lits.into_iter().map(|(_, l)| l).collect::<Vec<_>>().join(" & ")
    }

    fn env_init(&self, init: &InputState) -> Vec<Line> {
        self.props
            .iter()
            .map(|p| Line::Formula(if init.is_true(&p.name) { p.name.clone() } else { format!("!{}", p.name) }))
            .collect()
    }

    fn sys_init(&self) -> Vec<Line> {
        let active = &self.scen.task.initially_active;
        self.scen
            .skills
            .iter()
            .map(|s| Line::Formula(if active.contains(&s.name) { s.name.clone() } else { format!("!{}", s.name) }))
            .collect()
    }

    /// Skill assumptions: from each intermediate state, the skill ends up in
    /// one of its postconditions.
    fn env_trans(&self) -> Vec<Line> {
        let mut out = vec![Line::Comment("Skill postconditions (skill assumptions)".into())];
        for s in &self.scen.skills {
            for st in &s.steps {
                let posts: Vec<String> = st.posts.iter().map(|p| format!("({})", self.state(p, true))).collect();
                out.push(Line::Formula(format!(
                    "{} & {} -> ({})",
                    s.name,
                    self.state(&st.pre, false),
                    posts.join(" | ")
                )));
            }
        }
        out
    }

    fn mutual_exclusion_of_objects(&self, out: &mut Vec<Line>) {
        out.push(Line::Comment("Objects mutual exclusion: each object in exactly one location".into()));
        for o in &self.scen.objects {
            let ps = self.object_props(&o.name);
            for next in [false, true] {
                if ps.first().is_some_and(|p| self.compact.contains_key(p)) {
                    let ps: Vec<String> = ps.iter().map(|p| primed(p, next)).collect();
                    exclusion_lines(&ps, out);
                    continue;
                }
                for i in 0..ps.len() {
                    for j in i + 1..ps.len() {
                        out.push(Line::Formula(format!("!({} & {})", primed(&ps[i], next), primed(&ps[j], next))));
                    }
                }
            }
            if !ps.is_empty() {
                for next in [false, true] {
                    let any: Vec<String> = ps.iter().map(|p| primed(p, next)).collect();
                    out.push(Line::Formula(format!("({})", any.join(" | "))));
                }
            }
        }
    }

    /// `!(a & b)` and `!(a' & b')` for every pair of objects that can both be
    /// in `location`.
    fn location_exclusion(&self, location: &str, out: &mut Vec<Line>) {
        let ps: Vec<String> = self
            .scen
            .objects
            .iter()
            .filter(|o| o.locations.iter().any(|l| l == location))
            .map(|o| o.prop(location))
            .collect();
        for i in 0..ps.len() {
            for j in i + 1..ps.len() {
                out.push(Line::Formula(format!("!({} & {})", ps[i], ps[j])));
                out.push(Line::Formula(format!("!({}' & {}')", ps[i], ps[j])));
            }
        }
    }

    fn skills_of(&self, kind: RegionType) -> Vec<&Skill> {
        self.scen.skills.iter().filter(|s| s.kind == kind).collect()
    }

    /// `(!s1 & !s2) -> body`, or `body` alone when there is no such skill.
    fn without(skills: &[&Skill], body: String) -> String {
        if skills.is_empty() {
            return body;
        }
        let none: Vec<String> = skills.iter().map(|s| format!("!{}", s.name)).collect();
        format!("({}) -> {body}", none.join(" & "))
    }

    fn env_trans_hard(&self) -> Vec<Line> {
        let mut out = vec![Line::Comment("User environment assumptions".into())];
        out.extend(user_lines(&self.scen.task.assumptions));
        self.mutual_exclusion_of_objects(&mut out);
        out.push(Line::Comment("Location mutual exclusion for the end effector".into()));
        for r in self.scen.regions.iter().filter(|r| r.is_end_effector()) {
            self.location_exclusion(&r.name, &mut out);
        }

        let mobile = self.controllable_of(RegionType::Mobile);
        let manip = self.controllable_of(RegionType::Manipulation);
        let all = self.controllable();
        if !mobile.is_empty() && !manip.is_empty() {
            out.push(Line::Comment(
                "Controllable mobile objects change => controllable manipulation objects stay".into(),
            ));
            out.push(Line::Formula(format!("{} -> {}", changed(&mobile), stay(&manip))));
            out.push(Line::Comment(
                "Controllable manipulation objects change => controllable mobile objects stay".into(),
            ));
            out.push(Line::Formula(format!("{} -> {}", changed(&manip), stay(&mobile))));
        }
        let manip_objects: Vec<_> =
            self.scen.objects.iter().filter(|o| o.controllable() && o.kind == RegionType::Manipulation).collect();
        out.push(Line::Comment(
            "A controllable manipulation object changes => all other controllable objects stay".into(),
        ));
        for o in &manip_objects {
            let own = self.object_props(&o.name);
            let others: Vec<String> = all.iter().filter(|p| !own.contains(p)).cloned().collect();
            if !others.is_empty() {
                out.push(Line::Formula(format!("{} -> {}", changed(&own), stay(&others))));
            }
        }
        out.push(Line::Comment("An object in the end effector => other controllable manipulation objects stay".into()));
        for o in &manip_objects {
            let own = self.object_props(&o.name);
            let others: Vec<String> = manip.iter().filter(|p| !own.contains(p)).cloned().collect();
            if others.is_empty() {
                continue;
            }
            for l in &o.locations {
                if self.scen.region(l).is_some_and(|r| r.is_end_effector()) {
                    out.push(Line::Formula(format!("{} -> {}", o.prop(l), stay(&others))));
                }
            }
        }
        out.push(Line::Comment("Inactivity without skills".into()));
        if !mobile.is_empty() {
            out.push(Line::Formula(Self::without(&self.skills_of(RegionType::Mobile), stay(&mobile))));
        }
        if !manip.is_empty() {
            out.push(Line::Formula(Self::without(&self.skills_of(RegionType::Manipulation), stay(&manip))));
        }
        if !all.is_empty() {
            let every: Vec<&Skill> = self.scen.skills.iter().collect();
            let line = Self::without(&every, stay(&all));
            // With one kind of object only, this is the line before it
            // word for word (Example 1 had it twice).
            if !out.iter().any(|l| matches!(l, Line::Formula(f) if *f == line)) {
                out.push(Line::Formula(line));
            }
        }
        if !self.scen.skills.is_empty() {
            out.push(Line::Comment("Skills mutual exclusion".into()));
            out.push(Line::Formula(at_most_one(&self.skill_names(), false)));
        }
        out
    }

    fn skill_names(&self) -> Vec<String> {
        self.scen.skills.iter().map(|s| s.name.clone()).collect()
    }

    /// Preconditions and "keep running until a final postcondition".
    fn sys_trans(&self) -> Vec<Line> {
        let mut out = vec![Line::Comment(
            "A skill starts only at an initial precondition, or continues where it is mid-way".into(),
        )];
        for s in &self.scen.skills {
            let mut terms = Vec::new();
            for st in &s.steps {
                for post in &st.posts {
                    if *post != st.pre && s.is_pre(post) {
                        terms.push(self.move_term(s, &st.pre, post));
                    }
                }
            }
            for init in &s.initial {
                terms.push(format!("({})", self.state(init, true)));
            }
            let line = if terms.is_empty() {
                format!("!{}'", s.name)
            } else {
                format!("!({}) -> !{}'", terms.join(" | "), s.name)
            };
            out.push(Line::Formula(line));
        }
        out.push(Line::Comment("A skill keeps running until it reaches a final postcondition".into()));
        for s in &self.scen.skills {
            for st in &s.steps {
                for post in &st.posts {
                    if !s.is_final(post) {
                        out.push(Line::Formula(format!("{} -> {}'", self.move_term(s, &st.pre, post), s.name)));
                    }
                }
            }
        }
        out
    }

    fn move_term(&self, s: &Skill, pre: &State, post: &State) -> String {
        format!("({} & {} & {})", self.state(pre, false), s.name, self.state(post, true))
    }

    fn sys_trans_hard(&self) -> Vec<Line> {
        let mut out = vec![Line::Comment("User safety constraints".into())];
        out.extend(user_lines(&self.scen.task.constraints));
        if self.scen.task.one_object_per_region {
            out.push(Line::Comment("Location mutual exclusion: one object per location".into()));
            for r in &self.scen.regions {
                self.location_exclusion(&r.name, &mut out);
            }
        }
        if !self.scen.skills.is_empty() {
            out.push(Line::Comment("Skills mutual exclusion".into()));
            out.push(Line::Formula(at_most_one(&self.skill_names(), true)));
        }
        out
    }

    /// The "other type of symbols must not change" line of repair.
    fn repair_type_line(&self) -> Option<(String, String)> {
        let (comment, props) = if self.scen.repair.mobile_repair {
            ("Manipulation symbols must not change", self.controllable_of(RegionType::Manipulation))
        } else {
            ("Mobile symbols must not change", self.controllable_of(RegionType::Mobile))
        };
        (!props.is_empty()).then(|| (comment.to_string(), stay(&props)))
    }

    fn change_cons(&self) -> Vec<Line> {
        let mut out = Vec::new();
        if let Some((c, f)) = self.repair_type_line() {
            out.push(Line::Comment(c));
            out.push(Line::Formula(f));
        }
        let unctrl = self.select(|p| !p.controllable);
        if !unctrl.is_empty() {
            out.push(Line::Comment("Uncontrollable symbols must not change".into()));
            out.push(Line::Formula(stay(&unctrl)));
        }
        self.mutual_exclusion_of_objects(&mut out);
        let all = self.controllable();
        if !all.is_empty() {
            out.push(Line::Comment("Some controllable inputs must change".into()));
            out.push(Line::Formula(format!("!{}", stay(&all))));
        }
        out
    }

    fn not_allowed_repair(&self) -> Vec<Line> {
        let mut out = Vec::new();
        if self.scen.repair.not_allowed_frame {
            if let Some((c, f)) = self.repair_type_line() {
                out.push(Line::Comment(c));
                out.push(Line::Formula(f));
            }
        }
        out.extend(user_lines(&self.scen.repair.not_allowed));
        out
    }
}

#[cfg(test)]
mod tests;
